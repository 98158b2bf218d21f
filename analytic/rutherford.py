"""Rutherford scattering: a particle deflected by a repulsive inverse-square force.

Housner & Hudson, *Applied Mechanics: Dynamics*, 4.5 (scattering; central forces of 4.3).
SI units: the force k/r^2 (k in N m^2, k > 0 repulsive) on a mass m arriving at speed v0
with impact parameter b (m).

From infinity the deflection theta obeys tan(theta/2) = k/(m v0^2 b), so the cross-section
is Rutherford's dsigma/dOmega = (k/(2 m v0^2))^2 / sin^4(theta/2). A particle that starts
at a finite distance r0 (at its offset b from the axis, moving along it) follows the
hyperbola of its own energy E = v0^2/2 + mu/r0 and angular momentum h = b v0 per unit mass,
mu = k/m: r = p/(e cos f - 1), p = h^2/mu, e = sqrt(1 + 2 E h^2/mu^2); at the true anomaly
f the velocity has the radial part (mu/h) e sin f and the transverse part
(mu/h)(e cos f - 1). The deflection between its velocity at r0 coming in and at r0 going
out follows from the two symmetric points f = -+arccos((p/r0 + 1)/e).
"""

from __future__ import annotations

import numpy as np


def rutherford_angle(strength: float, mass: float, speed: float, impact: float) -> float:
    """The deflection from infinity, 2 arctan(k/(m v0^2 b))  [rad]."""
    return float(2 * np.arctan(strength / (mass * speed**2 * impact)))


def cross_section(strength: float, mass: float, speed: float, angle: float) -> float:
    """Rutherford's dsigma/dOmega = (k/(2 m v0^2))^2/sin^4(theta/2)  [m^2/sr]."""
    return float((strength / (2 * mass * speed**2)) ** 2 / np.sin(angle / 2) ** 4)


def _elements(
    strength: float, mass: float, speed: float, impact: float, start: float
) -> tuple[float, float, float, float]:
    """(mu, h, p, e) per unit mass of the hyperbola through the start."""
    mu = strength / mass
    h = impact * speed
    energy = speed**2 / 2 + mu / start
    p = h * h / mu
    e = np.sqrt(1 + 2 * energy * h * h / mu**2)
    return mu, h, p, e


def _anomaly_at(p: float, e: float, r: float) -> float:
    return float(np.arccos(np.clip((p / r + 1) / e, -1.0, 1.0)))


def _velocity_angle(mu: float, h: float, e: float, f: float) -> float:
    radial, transverse = mu / h * e * np.sin(f), mu / h * (e * np.cos(f) - 1)
    return float(f + np.arctan2(transverse, radial))


def deflection_between(
    strength: float, mass: float, speed: float, impact: float, start: float
) -> float:
    """The angle between the velocity at distance ``start`` coming in and going out  [rad]
    (tends to the Rutherford angle as start -> infinity)."""
    mu, h, p, e = _elements(strength, mass, speed, impact, start)
    f = _anomaly_at(p, e, start)
    turn = _velocity_angle(mu, h, e, f) - _velocity_angle(mu, h, e, -f)
    turn = abs(turn)
    return float(2 * np.pi - turn if turn > np.pi else turn)


def closest_approach(
    strength: float, mass: float, speed: float, impact: float, start: float
) -> float:
    """The least distance p/(e - 1)  [m], with e - 1 = x/(sqrt(1 + x) + 1),
    x = 2 E h^2/mu^2 (the direct form cancels for a nearly head-on approach)."""
    mu, h, p, _ = _elements(strength, mass, speed, impact, start)
    energy = speed**2 / 2 + mu / start
    x = 2 * energy * h * h / mu**2
    return float(p / (x / (np.sqrt(1 + x) + 1)))


def transit_time(strength: float, mass: float, speed: float, impact: float, start: float) -> float:
    """The time from ``start`` in to ``start`` out, 2 (1/h) int_0^f r^2 df by the area law
    (adaptive Gauss-Kronrod to 1e-13)  [s]."""
    from scipy import integrate

    mu, h, p, e = _elements(strength, mass, speed, impact, start)
    f = _anomaly_at(p, e, start)
    value, _ = integrate.quad(
        lambda g: (p / (e * np.cos(g) - 1)) ** 2, 0.0, f, epsabs=0.0, epsrel=1e-13, limit=200
    )
    return float(2 * value / h)
