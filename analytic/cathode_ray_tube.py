"""The cathode-ray tube: a charged particle deflected by a plate field, then drifting.

Housner & Hudson, *Applied Mechanics: Dynamics*, 4.9-4.11 (the motion of electrons; the
cathode-ray tube's electrostatic deflection). SI units: charge-to-mass ratio q/m (C/kg),
accelerating voltage V_a (V), plate voltage V_d (V), plate length l (m), plate gap d (m),
the screen at L (m) beyond the plates' centre.

The gun gives the particle the speed v0 = sqrt(2 (q/m) V_a) (q V_a = m v0^2/2) along x.
Between the plates the field E = V_d/d along y pulls it across at (q/m) E: a parabola, and
at the plates' end (x = l) the book's deflection y1 = (q/m) E l^2/(2 v0^2) = V_d l^2/(4 d V_a)
and slope tan(theta) = (q/m) E l/v0^2 = V_d l/(2 d V_a). Beyond, a straight line that
extends back to the plates' centre, so the spot on the screen is displaced by

    D = L tan(theta) = l L V_d/(2 d V_a),

the CRT's deflection formula: linear in V_d and free of q/m (an electron and an ion
through the same voltages land on the same spot).

Fringes. Real plates' field does not stop at their edges: it falls off over about a gap.
The lab's field rises over a width w centred on each edge with the polynomial step
S(u) = 35 u^4 - 84 u^5 + 70 u^6 - 20 u^7 (u from 0 to 1 across the fringe; S, S', S'', S'''
are 0 and 1, 0, 0, 0 at the ends, and S(u) + S(1 - u) = 1). The slope after the field is
(q/m) integral(E dx)/v0^2 and the line's intercept with the axis sits at the field's
centroid; the antisymmetric step keeps the integral E l and the centroid at l/2, so
tan(theta) and D are the sharp plates' values exactly, for any w. The deflection at the
plates' end is not: y(l) = y1 + (q/m) E w^2 c/v0^2, c = 1/4 - int_0^1 u S du +
int_0^1/2 (1 - S)(1/2 - u) du, which vanishes as w^2.
"""

from __future__ import annotations

import numpy as np
from numpy.polynomial import Polynomial

#: the fringe's step S(u) = 35 u^4 - 84 u^5 + 70 u^6 - 20 u^7 on 0 <= u <= 1
FRINGE_STEP = Polynomial([0, 0, 0, 0, 35, -84, 70, -20])


def launch_speed(charge_to_mass: float, accelerating_voltage: float) -> float:
    """v0 = sqrt(2 (q/m) V_a)  [m/s], from q V_a = m v0^2/2."""
    return float(np.sqrt(2 * charge_to_mass * accelerating_voltage))


def plate_field(plate_voltage: float, gap: float) -> float:
    """E = V_d/d  [V/m] between parallel plates."""
    return float(plate_voltage / gap)


def exit_slope(
    plate_voltage: float, accelerating_voltage: float, length: float, gap: float
) -> float:
    """tan(theta) = V_d l/(2 d V_a)  [1], the path's slope after the plates (any fringe)."""
    return float(plate_voltage * length / (2 * gap * accelerating_voltage))


def screen_deflection(
    plate_voltage: float, accelerating_voltage: float, length: float, gap: float, screen: float
) -> float:
    """D = l L V_d/(2 d V_a)  [m], L the screen's distance from the plates' centre."""
    return float(screen * exit_slope(plate_voltage, accelerating_voltage, length, gap))


def sharp_exit_deflection(
    plate_voltage: float, accelerating_voltage: float, length: float, gap: float
) -> float:
    """The book's y1 = V_d l^2/(4 d V_a)  [m] at the end of sharp-edged plates."""
    return float(plate_voltage * length**2 / (4 * gap * accelerating_voltage))


def fringe_constant() -> float:
    """c = 1/4 - int_0^1 u S du + int_0^1/2 (1 - S)(1/2 - u) du  [1] (module docstring)."""
    u = Polynomial([0, 1])
    first_moment = (u * FRINGE_STEP).integ()
    falling = ((1 - FRINGE_STEP) * (0.5 - u)).integ()
    return float(0.25 - (first_moment(1) - first_moment(0)) + falling(0.5) - falling(0))


def fringe_exit_deflection(
    plate_voltage: float, accelerating_voltage: float, length: float, gap: float, fringe: float
) -> float:
    """y(l) = V_d l^2/(4 d V_a) + V_d w^2 c/(2 d V_a)  [m] with fringes of width w = ``fringe``.

    (q/m) E/v0^2 = V_d/(2 d V_a); c from :func:`fringe_constant`; w <= l (the two fringes
    do not overlap).
    """
    scale = plate_voltage / (2 * gap * accelerating_voltage)
    return float(
        sharp_exit_deflection(plate_voltage, accelerating_voltage, length, gap)
        + scale * fringe**2 * fringe_constant()
    )


def field_profile(x: np.ndarray, length: float, fringe: float) -> np.ndarray:
    """E(x)/E  [1]: the step S rising over [-w/2, w/2] and falling over [l - w/2, l + w/2]."""
    x = np.asarray(x, dtype=float)
    rise = FRINGE_STEP(np.clip((x + fringe / 2) / fringe, 0.0, 1.0))
    fall = FRINGE_STEP(np.clip((x - length + fringe / 2) / fringe, 0.0, 1.0))
    return rise - fall


def deflection_along(
    x: np.ndarray,
    plate_voltage: float,
    accelerating_voltage: float,
    length: float,
    gap: float,
    fringe: float,
) -> np.ndarray:
    """y(x)  [m] with fringes of width w, from y'' = V_d/(d V_a) E(x)/E ... integrated:
    y(x) = V_d/(2 d V_a) int_{-w/2}^x E(s)/E (x - s) ds, evaluated piecewise exactly."""
    x = np.atleast_1d(np.asarray(x, dtype=float))
    scale = plate_voltage / (2 * gap * accelerating_voltage)
    w, l = fringe, length
    step = FRINGE_STEP
    u = Polynomial([0, 1])
    # over the rising fringe s = -w/2 + w u: int S(u) (x + w/2 - w u) w du
    rise_0 = step.integ()
    rise_1 = (u * step).integ()
    # over the falling fringe s = l - w/2 + w u: int (1 - S(u)) (x - l + w/2 - w u) w du
    fall_0 = (1 - step).integ()
    fall_1 = (u * (1 - step)).integ()
    out = np.empty_like(x)
    for i, xi in enumerate(x):
        a = min(max((xi + w / 2) / w, 0.0), 1.0)
        total = w * ((xi + w / 2) * rise_0(a) - w * rise_1(a))
        lo, hi = w / 2, min(xi, l - w / 2)
        if hi > lo:  # the full field between the fringes: int (x - s) ds
            total += ((xi - lo) ** 2 - (xi - hi) ** 2) / 2
        b = min(max((xi - l + w / 2) / w, 0.0), 1.0)
        if b > 0:
            total += w * ((xi - l + w / 2) * fall_0(b) - w * fall_1(b))
        out[i] = scale * total
    return out


def sharp_deflection_along(
    x: np.ndarray, plate_voltage: float, accelerating_voltage: float, length: float, gap: float
) -> np.ndarray:
    """The book's path y(x)  [m] with sharp-edged plates: 0 before x = 0, the parabola
    V_d x^2/(4 d V_a) between the plates, then the straight line of slope tan(theta)."""
    x = np.asarray(x, dtype=float)
    scale = plate_voltage / (4 * gap * accelerating_voltage)
    inside = np.clip(x, 0.0, length)
    slope = exit_slope(plate_voltage, accelerating_voltage, length, gap)
    return scale * inside**2 + slope * np.clip(x - length, 0.0, None)
