"""The projectile: drag-free and with linear drag, launched from the ground.

Housner & Hudson, *Applied Mechanics: Dynamics*, 4.2 (motion of a particle under gravity;
the resisting medium of 4.1 applied to the projectile). SI units, the launch angle
``angle`` in radians above the horizontal, gravity g along -z, launch at the origin.

Linear drag F = -c v on a mass m gives each velocity component a rate k = c/m (1/s):
``v_x = v_x0 e^{-kt}``, ``v_z = (v_z0 + g/k) e^{-kt} - g/k``; ``v_t = g/k`` is the terminal
speed. The landing time solves ``beta (1 - e^{-kT}) = kT``, beta = 1 + k v_z0/g, whose
nonzero root is ``kT = beta + W_0(-beta e^{-beta})`` (W_0 the principal Lambert W).
"""

from __future__ import annotations

import numpy as np


def _components(speed: float, angle: float) -> tuple[float, float]:
    return speed * np.cos(angle), speed * np.sin(angle)


def range_free(speed: float, angle: float, g: float) -> float:
    """Drag-free range on level ground R = v0^2 sin(2 alpha)/g  [m] (4.2)."""
    return float(speed**2 * np.sin(2 * angle) / g)


def flight_time_free(speed: float, angle: float, g: float) -> float:
    """Drag-free time of flight T = 2 v0 sin(alpha)/g  [s] (4.2)."""
    return float(2 * speed * np.sin(angle) / g)


def apex_free(speed: float, angle: float, g: float) -> float:
    """Drag-free greatest height H = v0^2 sin^2(alpha)/(2 g)  [m] (4.2)."""
    return float((speed * np.sin(angle)) ** 2 / (2 * g))


def _rate(drag: float, mass: float) -> float:
    return drag / mass


def _chi(u: np.ndarray | float) -> np.ndarray:
    """(e^{-u} - 1 + u)/u^2, by its series 1/2 - u/6 + u^2/24 - u^3/120 + u^4/720 below
    u = 1e-3 (truncation 2e-19; the direct form cancels there)."""
    u = np.asarray(u, dtype=float)
    small = np.abs(u) < 1e-3
    safe = np.where(small, 1.0, u)
    direct = (np.expm1(-safe) + safe) / safe**2
    series = 1 / 2 - u / 6 + u**2 / 24 - u**3 / 120 + u**4 / 720
    return np.where(small, series, direct)


def _psi(u: float) -> float:
    """(e^{-u} - 1 + u)/u."""
    return float(u * _chi(u))


def flight_time(speed: float, angle: float, g: float, drag: float, mass: float) -> float:
    """Time of flight with linear drag c (N s/m) on mass m (kg)  [s].

    The nonzero root of beta (1 - e^{-kT}) = kT, k = c/m, beta = 1 + eps,
    eps = k v0 sin(alpha)/g: in closed form kT = beta + W_0(-beta e^{-beta}). W_0 has a
    square-root branch point at -1/e, where weak drag puts its argument, so roundoff there
    costs half the digits; the root is therefore solved (Brent, to 1e-15 relative) from
    the equivalent eps (1 - e^{-u})/u = (e^{-u} - 1 + u)/u, u = kT, which keeps every digit
    and tends to the drag-free 2 v0 sin(alpha)/g as c -> 0.
    """
    from scipy import optimize

    k = _rate(drag, mass)
    if k == 0:
        return flight_time_free(speed, angle, g)
    eps = k * speed * np.sin(angle) / g
    beta = 1 + eps

    def residual(u: float) -> float:
        return eps * (1 - _psi(u)) - _psi(u)

    if residual(beta) >= 0:
        # residual(beta) = -e^{-beta}/beta lost to roundoff: beta e^{-beta} < 1e-16, and
        # the root beta (1 - e^{-u}) = u is beta (1 - e^{-beta}) to every digit
        return float(beta * -np.expm1(-beta) / k)
    # residual(0+) = eps > 0 and residual(beta) = -e^{-beta}/beta < 0
    u = optimize.brentq(residual, 1e-300, beta, xtol=1e-300, rtol=1e-15, maxiter=500)
    return float(u / k)


def flight_time_lambert(speed: float, angle: float, g: float, drag: float, mass: float) -> float:
    """The same time of flight from the Lambert-W form (beta + W_0(-beta e^{-beta}))/k  [s]:
    an independent check, accurate only where the drag is not weak (k T above about 0.1)."""
    from scipy import special

    k = _rate(drag, mass)
    beta = 1 + k * speed * np.sin(angle) / g
    w = special.lambertw(-beta * np.exp(-beta), 0).real
    return float((beta + w) / k)


def position(
    speed: float, angle: float, g: float, drag: float, mass: float, t: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(x, z) at times t with linear drag  [m]:

    x = (v_x0/k)(1 - e^{-kt}), z = ((v_z0 + g/k)/k)(1 - e^{-kt}) - g t/k; drag-free
    (c = 0) x = v_x0 t, z = v_z0 t - g t^2/2. Written as z = v_z0 L - g t^2 chi(kt),
    L = (1 - e^{-kt})/k, chi(u) = (e^{-u} - 1 + u)/u^2, which keeps its digits as k -> 0.
    """
    t = np.asarray(t, dtype=float)
    vx, vz = _components(speed, angle)
    k = _rate(drag, mass)
    u = k * t
    lag = t * (1 - u * _chi(u))  # (1 - e^{-u})/k = t (1 - u chi(u))
    return vx * lag, vz * lag - g * t**2 * _chi(u)


def range_drag(speed: float, angle: float, g: float, drag: float, mass: float) -> float:
    """Range with linear drag: x at the landing time T, (v0 cos(alpha)/k)(1 - e^{-kT})  [m]."""
    x, _ = position(
        speed, angle, g, drag, mass, np.array([flight_time(speed, angle, g, drag, mass)])
    )
    return float(x[0])


def apex_time(speed: float, angle: float, g: float, drag: float, mass: float) -> float:
    """Time of the greatest height with linear drag, ln(1 + k v_z0/g)/k  [s]."""
    k = _rate(drag, mass)
    vz = speed * np.sin(angle)
    if k == 0:
        return float(vz / g)
    return float(np.log1p(k * vz / g) / k)


def apex(speed: float, angle: float, g: float, drag: float, mass: float) -> float:
    """Greatest height with linear drag, H = v_z0/k - (g/k^2) ln(1 + k v_z0/g)  [m].

    Written (v_z0^2/g)(eps - ln(1 + eps))/eps^2, eps = k v_z0/g, with its series
    1/2 - eps/3 + eps^2/4 - eps^3/5 + eps^4/6 below eps = 1e-3; v0^2 sin^2(alpha)/(2 g)
    without drag.
    """
    vz = speed * np.sin(angle)
    eps = _rate(drag, mass) * vz / g
    if eps < 1e-3:
        shape = 1 / 2 - eps / 3 + eps**2 / 4 - eps**3 / 5 + eps**4 / 6
    else:
        shape = (eps - np.log1p(eps)) / eps**2
    return float(vz**2 / g * shape)


def best_angle(speed: float, g: float, drag: float, mass: float) -> float:
    """The launch angle of the longest range with linear drag  [rad].

    pi/4 without drag; below it with drag. The range is flat at its maximum, so maximizing
    it directly (Brent's bounded method) stops about 1e-8 rad away (the square root of
    float64's roundoff); the maximum found is then refined as the root of the range's
    central difference dR/dalpha (step s = 1e-5 rad: its truncation, the third
    derivative times s^2/6, and roundoff shift the root by about 1e-10 rad).
    """
    from scipy import optimize

    if drag == 0:
        return float(np.pi / 4)

    def distance(a: float) -> float:
        return range_drag(speed, a, g, drag, mass)

    coarse = optimize.minimize_scalar(
        lambda a: -distance(a),
        bounds=(1e-6, np.pi / 2 - 1e-6),
        method="bounded",
        options={"xatol": 1e-10},
    ).x
    step = 1e-5

    def slope(a: float) -> float:
        return (distance(a + step) - distance(a - step)) / (2 * step)

    lower, upper = max(coarse - 1e-4, 2 * step), min(coarse + 1e-4, np.pi / 2 - 2 * step)
    if slope(lower) > 0 > slope(upper):
        return float(optimize.brentq(slope, lower, upper, xtol=1e-14))
    return float(coarse)


def terminal_speed(g: float, drag: float, mass: float) -> float:
    """Terminal speed under linear drag v_t = m g / c  [m/s] (4.1)."""
    return float(mass * g / drag)
