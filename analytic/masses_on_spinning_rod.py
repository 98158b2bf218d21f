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
    r0, r' = sqrt((E - H^2/(2 I(r)) - k (r - r_s)^2)/m) (energy and H kept, 6.4).

    With r = c - d cos(u) (c, d the middle and half of [r_min, r0]) the integrand
    d sin(u)/r' stays finite at both turning points; scipy's quad integrates it.
    """
    from scipy import integrate

    h = angular_momentum(rod_inertia, mass, start_radius, start_spin)
    e = energy(rod_inertia, mass, stiffness, rest_radius, start_radius, start_spin)
    inner = innermost_radius(rod_inertia, mass, stiffness, rest_radius, start_radius, start_spin)
    middle, half = 0.5 * (start_radius + inner), 0.5 * (start_radius - inner)

    def integrand(u: float) -> float:
        r = middle - half * np.cos(u)
        radial = e - h**2 / (2 * moment_of_inertia(rod_inertia, mass, r))
        radial -= stiffness * (r - rest_radius) ** 2
        if radial <= 0:
            # at a turning point: the limit of d sin(u)/sqrt(radial/m) from its slope
            return 0.0
        return half * np.sin(u) / np.sqrt(radial / mass)

    value, _ = integrate.quad(integrand, 0.0, np.pi, epsabs=0.0, epsrel=1e-13, limit=200)
    return 2 * float(value)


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
    numerical integrator's error summed along the cycle. Same substitution as
    :func:`radial_period`."""
    from scipy import integrate

    h = angular_momentum(rod_inertia, mass, start_radius, start_spin)
    e = energy(rod_inertia, mass, stiffness, rest_radius, start_radius, start_spin)
    inner = innermost_radius(rod_inertia, mass, stiffness, rest_radius, start_radius, start_spin)
    middle, half = 0.5 * (start_radius + inner), 0.5 * (start_radius - inner)

    def integrand(u: float) -> float:
        r = middle - half * np.cos(u)
        inertia = moment_of_inertia(rod_inertia, mass, r)
        radial = e - h**2 / (2 * inertia) - stiffness * (r - rest_radius) ** 2
        if radial <= 0:
            return 0.0
        rate = np.sqrt(stiffness / mass + 3 * (h / inertia) ** 2)
        return rate**power * half * np.sin(u) / np.sqrt(radial / mass)

    value, _ = integrate.quad(integrand, 0.0, np.pi, epsabs=0.0, epsrel=1e-12, limit=200)
    return 2 * float(value)
