"""A pendulum in a car of constant acceleration: D'Alembert's inertial force.

Housner & Hudson 7.17. In the car's frame, which accelerates at a (m/s^2) along x, every
particle feels the inertial force -m a besides its weight: the two add into a uniform
effective gravity of size g_eff = sqrt(g^2 + a^2) (m/s^2), tilted back from the vertical
by atan(a/g). A simple pendulum of length L (m) in the car is a simple pendulum in g_eff.
"""

from __future__ import annotations

import math

from analytic import pendulum


def effective_gravity(g: float, a: float) -> float:
    """g_eff = sqrt(g^2 + a^2) (m/s^2): weight and inertial force per unit mass."""
    return math.hypot(g, a)


def equilibrium_angle(g: float, a: float) -> float:
    """theta_e = atan(a/g) (rad): the pendulum's rest angle, back from the car's vertical."""
    return math.atan2(a, g)


def small_oscillation_period(length: float, g: float, a: float) -> float:
    """T0 = 2 pi sqrt(L / sqrt(g^2 + a^2)) (s): small oscillations about theta_e."""
    return 2 * math.pi * math.sqrt(length / effective_gravity(g, a))


def period(length: float, g: float, a: float, amplitude: float) -> float:
    """T = 4 sqrt(L/g_eff) K(sin^2(A/2)) (s): the swing of amplitude A (rad) about theta_e,
    the simple pendulum's exact period in the effective gravity."""
    return pendulum.period(length, effective_gravity(g, a), amplitude)
