"""Scattering of a particle by a fixed sphere: hard, and as MuJoCo's soft contact makes it.

Housner & Hudson, *Applied Mechanics: Dynamics*, 4.5 (scattering; the deflection against
the impact parameter and the cross-section). SI units: the sum of the radii R = R1 + R2
(m), the impact parameter b (m), the arrival speed v0 (m/s).

Hard spheres. The particle meets the sphere at the angle asin(b/R) from the line of
centres and leaves as a mirror does: it is turned through theta = 2 acos(b/R) (pi head-on,
0 at a grazing b = R). Since b = R cos(theta/2), db = -(R/2) sin(theta/2) dtheta and
dsigma/dOmega = b |db/dtheta|/sin(theta) = R^2/4: the scattering is isotropic, and the
whole cross-section is pi R^2.

Soft spheres. MuJoCo's frictionless contact with ``solref = (-k, 0)`` (undamped) pushes
along the line of centres with k times the overlap per unit mass, k = (pi/t_c)^2 (1/s^2),
t_c the half period of the contact's oscillation: the potential per unit mass is
U(r) = k (R - r)^2/2 inside r < R and 0 outside. With angular momentum b v0 and energy
v0^2/2 per unit mass, the radial speed is r' = v0 sqrt(g(r)), g = 1 - b^2/r^2 - k (R - r)^2/v0^2,
and the particle turns back at the root r_min of g in (b, R). The deflection is

    theta = pi - 2 asin(b/R) - 2 int_{r_min}^R b dr/(r^2 sqrt(g(r))),

and the time inside the sphere 2 int_{r_min}^R dr/(v0 sqrt(g(r))); both tend to the hard
sphere's (theta -> 2 acos(b/R), the time -> 0) as t_c -> 0.
"""

from __future__ import annotations

import math

import numpy as np


def hard_sphere_deflection(impact: float, radius: float) -> float:
    """theta = 2 acos(b/R)  [rad] for b < R (0 for b >= R: no contact)."""
    if impact >= radius:
        return 0.0
    return float(2 * math.acos(impact / radius))


def hard_sphere_cross_section(radius: float) -> float:
    """dsigma/dOmega = R^2/4  [m^2/sr], the same at every angle."""
    return float(radius**2 / 4)


def stiffness(contact_time: float) -> float:
    """k = (pi/t_c)^2  [1/s^2], the contact's stiffness per unit mass."""
    return float((math.pi / contact_time) ** 2)


def _radial(impact: float, radius: float, speed: float, k: float):  # noqa: ANN202
    def g(r: float) -> float:
        return 1 - (impact / r) ** 2 - k * (radius - r) ** 2 / speed**2

    return g


def soft_closest_approach(impact: float, radius: float, speed: float, contact_time: float) -> float:
    """r_min  [m]: the root of g in (b, R) (module docstring); R - v0/sqrt(k) head-on."""
    from scipy import optimize

    k = stiffness(contact_time)
    if impact == 0:
        return float(radius - speed / math.sqrt(k))
    g = _radial(impact, radius, speed, k)
    return float(optimize.brentq(g, impact * (1 + 1e-15), radius, xtol=1e-16, rtol=1e-15))


def _inside(impact: float, radius: float, speed: float, contact_time: float, weight) -> float:  # noqa: ANN001
    """int_{r_min}^R weight(r) dr/sqrt(g(r)). With r = r_min + (R - r_min) s^2 and
    g(r) = g(r) - g(r_min) = (r - r_min) Q(r), Q = b^2 (r + r_min)/(r^2 r_min^2)
    + k (2 R - r - r_min)/v0^2, the integrand 2 sqrt(R - r_min) weight(r)/sqrt(Q(r)) is
    smooth on 0 <= s <= 1 (no inverse square root, no cancellation near r_min)."""
    from scipy import integrate

    k = stiffness(contact_time)
    r_min = soft_closest_approach(impact, radius, speed, contact_time)
    span = radius - r_min

    def integrand(s: float) -> float:
        r = r_min + span * s * s
        q = (
            impact**2 * (r + r_min) / (r * r * r_min * r_min)
            + k * (2 * radius - r - r_min) / speed**2
        )
        return 2 * math.sqrt(span) * weight(r) / math.sqrt(q)

    value, _ = integrate.quad(integrand, 0.0, 1.0, epsabs=0.0, epsrel=1e-13, limit=200)
    return float(value)


def soft_sphere_deflection(
    impact: float, radius: float, speed: float, contact_time: float
) -> float:
    """theta  [rad] through MuJoCo's undamped linear contact (module docstring)."""
    if impact >= radius:
        return 0.0
    turned = _inside(impact, radius, speed, contact_time, lambda r: impact / r**2)
    return float(math.pi - 2 * math.asin(impact / radius) - 2 * turned)


def soft_contact_duration(impact: float, radius: float, speed: float, contact_time: float) -> float:
    """Time inside the sphere, 2 int_{r_min}^R dr/(v0 sqrt(g))  [s]; t_c head-on."""
    if impact >= radius:
        return 0.0
    return float(2 * _inside(impact, radius, speed, contact_time, lambda r: 1.0) / speed)


def deflection_curve(impacts: np.ndarray, radius: float) -> np.ndarray:
    """theta(b) = 2 acos(b/R) over an array of impact parameters  [rad]."""
    b = np.clip(np.asarray(impacts, dtype=float) / radius, -1.0, 1.0)
    return 2 * np.arccos(b)
