"""Two beads pulled inward along a freely spinning rod: the moment of momentum is kept.

Housner & Hudson 6.4 (moment of momentum of a system of particles) with 7.10's rotation
about a fixed axis. A rod of moment of inertia I_rod (kg m^2) about a vertical axis turns
freely; two beads of mass m (kg) each slide on it at the same radius r (m) on either side,
each pulled toward the radius r_s (m) by a spring of stiffness k (N/m). The springs and
the rod's push on the beads are internal to the system and have no moment about the
axis, so H = (I_rod + 2 m r^2) w (kg m^2/s) stays constant: as the beads move in the rod
spins up, w = H/(I_rod + 2 m r^2). The energy
E = (I_rod + 2 m r^2) w^2/2 + m r'^2 + k (r - r_s)^2 (J) is kept too, so the innermost
radius is where the radial motion stops: E = H^2/(2 (I_rod + 2 m r^2)) + k (r - r_s)^2.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np


def moment_of_inertia(rod_inertia: float, mass: float, radius: float) -> float:
    """I = I_rod + 2 m r^2 (kg m^2): the rod and its two beads at radius r (m) (7.4)."""
    return rod_inertia + 2 * mass * radius**2


def angular_momentum(rod_inertia: float, mass: float, radius: float, spin: float) -> float:
    """H = (I_rod + 2 m r^2) w (kg m^2/s) at radius r (m) and spin w (rad/s) (6.4)."""
    return moment_of_inertia(rod_inertia, mass, radius) * spin


def spin_rate(
    rod_inertia: float, mass: float, start_radius: float, start_spin: float, radius: float
) -> float:
    """w(r) = H/(I_rod + 2 m r^2) (rad/s): the spin when the beads are at r (m), H from the
    start at r0 (m), w0 (rad/s) (6.4)."""
    momentum = angular_momentum(rod_inertia, mass, start_radius, start_spin)
    return momentum / moment_of_inertia(rod_inertia, mass, radius)


def energy(
    rod_inertia: float,
    mass: float,
    stiffness: float,
    rest_radius: float,
    start_radius: float,
    start_spin: float,
) -> float:
    """E = I(r0) w0^2/2 + k (r0 - r_s)^2 (J): released at r0 (m) with no radial speed,
    both springs (k N/m each, rest radius r_s m) stretched alike."""
    inertia = moment_of_inertia(rod_inertia, mass, start_radius)
    return 0.5 * inertia * start_spin**2 + stiffness * (start_radius - rest_radius) ** 2


def radial_force(
    rod_inertia: float,
    mass: float,
    stiffness: float,
    rest_radius: float,
    start_radius: float,
    start_spin: float,
) -> float:
    """The net outward force on a bead at release (N): m w0^2 r0 - k (r0 - r_s); negative
    when the spring pulls the beads in."""
    return mass * start_spin**2 * start_radius - stiffness * (start_radius - rest_radius)


def innermost_radius(
    rod_inertia: float,
    mass: float,
    stiffness: float,
    rest_radius: float,
    start_radius: float,
    start_spin: float,
) -> float:
    """r_min (m): the radius where the inward slide stops, the root below r0 of
    E = H^2/(2 (I_rod + 2 m r^2)) + k (r - r_s)^2 (energy and H kept, 6.4).

    Raises ValueError when the beads would reach the axis (no root in (0, r0)).
    """
    from scipy import optimize

    h = angular_momentum(rod_inertia, mass, start_radius, start_spin)
    e = energy(rod_inertia, mass, stiffness, rest_radius, start_radius, start_spin)

    def radial_energy(r: Any) -> Any:
        return (
            e
            - h**2 / (2 * moment_of_inertia(rod_inertia, mass, r))
            - stiffness * (r - rest_radius) ** 2
        )

    grid = np.linspace(start_radius, 0.0, 4001)[1:]
    values = radial_energy(grid)  # the grid at once: the same arithmetic, element by element
    below = np.nonzero(values < 0)[0]
    if below.size == 0:
        raise ValueError("the beads reach the axis: no turning point inside r0")
    first = int(below[0])
    outer = start_radius if first == 0 else grid[first - 1]
    return float(optimize.brentq(radial_energy, grid[first], outer, xtol=1e-15, rtol=1e-15))


def radial_period(
    rod_inertia: float,
    mass: float,
    stiffness: float,
    rest_radius: float,
    start_radius: float,
    start_spin: float,
) -> float:
    """T_r (s): the beads' in-and-out period, 2 times the integral of dr/r' from r_min to
    r0, r' = sqrt(Q(r)/(2 m I(r))) (energy and H kept, 6.4; :func:`_cycle_quadrature`)."""
    args = (rod_inertia, mass, stiffness, rest_radius, start_radius, start_spin)
    return _cycle_quadrature(args, lambda r, inertia: 1.0, epsrel=1e-13)


def cycle_integral(
    rod_inertia: float,
    mass: float,
    stiffness: float,
    rest_radius: float,
    start_radius: float,
    start_spin: float,
    power: float,
) -> float:
    """The integral over one in-and-out cycle of w_f(t)^n dt (rad^n/s^(n-1)), with
    w_f = sqrt(k/m + 3 w(r)^2) the motion's fastest local rate (the beads' radial
    stiffness k/m plus the centrifugal barrier's 3 w^2) and w(r) = H/I(r) (6.4): a
    numerical integrator's error summed along the cycle (:func:`_cycle_quadrature`)."""
    args = (rod_inertia, mass, stiffness, rest_radius, start_radius, start_spin)
    momentum = angular_momentum(rod_inertia, mass, start_radius, start_spin)

    def rate_power(r: float, inertia: float) -> float:
        return np.sqrt(stiffness / mass + 3 * (momentum / inertia) ** 2) ** power

    return _cycle_quadrature(args, rate_power, epsrel=1e-12)


def _cycle_quadrature(
    args: tuple[float, ...], weight: Callable[[float, float], float], epsrel: float
) -> float:
    """2 times the integral from r_min to r0 of weight(r, I(r)) dr/r' (the integral of the
    weight over one in-and-out cycle), by scipy's quad on a smooth integrand.

    The energy E = I w^2/2 + m r'^2 + k (r - r_s)^2 with w = H/I gives
    2 m I(r) r'^2 = Q(r) = 2 I(r) (E - k (r - r_s)^2) - H^2, a quartic in r (I = I_rod +
    2 m r^2) whose roots r_min and r0 are the turning points: Q(r) = (r0 - r)(r - r_min)
    P(r), with P = -Q[r0, r_min, r] the second divided difference, a quadratic positive
    on [r_min, r0] (:func:`_turning_quotient`). With r = c - d cos(u) (c, d the middle and
    half of [r_min, r0]), dr = d sin(u) du and (r0 - r)(r - r_min) = d^2 sin^2(u), so

        dt = dr/r' = sqrt(2 m I(r)/P(r)) du,

    smooth over [0, pi], with neither the turning points' 1/sqrt singularities nor the
    cancellation of E - H^2/(2 I) - k (r - r_s)^2 near them. The unfactored integrand
    d sin(u)/r' read that difference of nearly equal energies: quad reported round-off
    (IntegrationWarning) at 13 of 74 in-range points sampled (400 seeded draws, those the
    lab accepts), and the period erred by up to 1.6e-8 against a 50-digit quadrature;
    this one by 7.1e-16 at most over 41 points (tests/test_masses_on_spinning_rod.py)."""
    from scipy import integrate

    rod_inertia, mass = args[0], args[1]
    start_radius = args[4]
    inner = innermost_radius(*args)
    quotient = _turning_quotient(args, inner)
    middle, half = 0.5 * (start_radius + inner), 0.5 * (start_radius - inner)

    def integrand(u: float) -> float:
        r = middle - half * np.cos(u)
        inertia = moment_of_inertia(rod_inertia, mass, r)
        return weight(r, inertia) * np.sqrt(2 * mass * inertia / quotient(r))

    value, _ = integrate.quad(integrand, 0.0, np.pi, epsabs=0.0, epsrel=epsrel, limit=200)
    return 2 * float(value)


def _turning_quotient(args: tuple[float, ...], inner: float) -> Callable[[float], float]:
    """P(r) = Q(r)/((r0 - r)(r - r_min)) (J kg), Q(r) = 2 I(r) (E - k (r - r_s)^2)
    - H^2 = c0 + c1 r + ... + c4 r^4 (:func:`_cycle_quadrature`), as the negated second
    divided difference over (r0, r_min, r): the divided difference of r^j is the complete
    symmetric polynomial h_(j-2) of the three radii, so
    P(r) = -(c2 + c3 (r0 + r_min + r) + c4 (r0^2 + r_min^2 + r^2 + r0 r_min + r0 r + r_min r)),
    with I = a + b r^2 (a = I_rod, b = 2 m) and E - k (r - r_s)^2 = f0 + f1 r + f2 r^2
    (f0 = E - k r_s^2, f1 = 2 k r_s, f2 = -k): c2 = 2 (a f2 + b f0), c3 = 2 b f1,
    c4 = 2 b f2. Exact where Q(r0) = Q(r_min) = 0 (c0 and c1 drop out)."""
    rod_inertia, mass, stiffness, rest_radius, start_radius, _ = args
    e = energy(*args)
    b = 2 * mass
    f0, f1, f2 = e - stiffness * rest_radius**2, 2 * stiffness * rest_radius, -stiffness
    c2, c3, c4 = 2 * (rod_inertia * f2 + b * f0), 2 * b * f1, 2 * b * f2
    outer = start_radius

    def quotient(r: float) -> float:
        s1 = outer + inner + r
        s2 = outer**2 + inner**2 + r**2 + outer * inner + outer * r + inner * r
        return -(c2 + c3 * s1 + c4 * s2)

    return quotient
