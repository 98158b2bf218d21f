"""A charged particle in a uniform magnetic field, alone or crossed with an electric field.

Housner & Hudson, *Applied Mechanics: Dynamics*, 4.9-4.11 (the motion of charged particles;
the Lorentz force F = q (E + v x B)). SI units: charge q (C), mass m (kg), B (T) along z,
E (V/m) along y, the launch speed v0 (m/s) along x at the origin.

With E = 0 the particle circles at the cyclotron rate w = q B/m (rad/s) with radius
m v0/(q B) and period 2 pi m/(q B), whatever its speed. With E along y the guiding centre
drifts along E x B, i.e. +x, at u = E/B, and the particle circles about it with the
speed |v0 - u| left over: radius m |v0 - u|/(q B), the same period.
x(t) = u t + ((v0 - u)/w) sin(w t), y(t) = ((v0 - u)/w)(cos(w t) - 1) for q > 0.
"""

from __future__ import annotations

import numpy as np


def cyclotron_rate(charge: float, mass: float, field: float) -> float:
    """w = q B/m  [rad/s]."""
    return float(charge * field / mass)


def cyclotron_period(charge: float, mass: float, field: float) -> float:
    """T = 2 pi m/(q B)  [s]: independent of the speed."""
    return float(2 * np.pi * mass / (charge * field))


def drift_speed(electric: float, field: float) -> float:
    """The E x B drift u = E/B  [m/s], the same for every charge and mass."""
    return float(electric / field)


def gyration_radius(
    charge: float, mass: float, field: float, speed: float, electric: float = 0.0
) -> float:
    """Radius m |v0 - E/B|/(q B) of the circle about the guiding centre  [m]; m v0/(q B)
    with E = 0."""
    return float(mass * abs(speed - drift_speed(electric, field)) / (charge * field))


def position(
    charge: float, mass: float, field: float, speed: float, electric: float, t: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(x, y) at times t  [m] (see the module docstring)."""
    w = cyclotron_rate(charge, mass, field)
    u = drift_speed(electric, field)
    t = np.asarray(t, dtype=float)
    amplitude = (speed - u) / w
    return u * t + amplitude * np.sin(w * t), amplitude * (np.cos(w * t) - 1)
