"""Descent along a frictionless curve: the brachistochrone and the tautochrone.

Housner & Hudson 9.13-9.14. A bead starts at rest at the origin and slides under gravity g
(m/s^2) to the point at horizontal distance pi a and depth 2 a (a in m), the bottom of the
cycloid x = a (theta - sin theta), depth a (1 - cos theta). Lengths in m, times in s.

Along the arc length s from the cusp the cycloid's depth is 2 a (1 - (1 - s/(4a))^2), so
the bead's equation is s'' = g (1 - s/(4a)): simple harmonic about the bottom s = 4 a with
w^2 = g/(4a), whence the tautochrone: the time to the bottom is pi sqrt(a/g) from any start.
"""

from __future__ import annotations

import math


def cycloid_length(a: float) -> float:
    """The cycloid's arc from the cusp to the bottom, 4 a (m)."""
    return 4.0 * a


def cycloid_time(a: float, g: float) -> float:
    """T = pi sqrt(a/g) (s): the descent to the bottom, from the cusp or any point below it
    (the tautochrone, 9.14), and the least time between the two points (9.13)."""
    return math.pi * math.sqrt(a / g)


def cycloid_slope(a: float, s: float) -> float:
    """d(depth)/ds = 1 - s/(4a): the sine of the cycloid's slope at arc length s."""
    return 1.0 - s / (4.0 * a)


def chute_length(a: float) -> float:
    """The straight chute from the origin to (pi a, 2 a): a sqrt(pi^2 + 4) (m)."""
    return a * math.sqrt(math.pi**2 + 4.0)


def chute_time(a: float, g: float) -> float:
    """T = sqrt(pi^2 + 4) sqrt(a/g) (s): uniform acceleration g (2a)/l along the chute of
    length l = a sqrt(pi^2 + 4), l = (1/2) g (2a/l) T^2; 1.186 times the cycloid's."""
    return math.sqrt(math.pi**2 + 4.0) * math.sqrt(a / g)


def arc_radius(a: float) -> float:
    """R = a (pi^2 + 4)/4 (m): the circle through the origin whose lowest point is the end
    (pi a, 2 a), horizontal there like the cycloid."""
    return a * (math.pi**2 + 4.0) / 4.0


def arc_start_angle(a: float) -> float:
    """phi0 = asin(pi a / R) (rad): the start's angle from the circle's lowest radius."""
    return math.asin(math.pi * a / arc_radius(a))


def arc_length(a: float) -> float:
    """The arc from the start to the lowest point, R phi0 (m)."""
    return arc_radius(a) * arc_start_angle(a)


def arc_time(a: float, g: float) -> float:
    """T = sqrt(R/g) K(sin^2(phi0/2)) (s): a quarter swing of the pendulum of length R
    released at phi0 (K the complete elliptic integral of the first kind)."""
    from scipy import special

    k = math.sin(arc_start_angle(a) / 2.0)
    return math.sqrt(arc_radius(a) / g) * float(special.ellipk(k * k))
