"""A bead on a frictionless rod turning at a constant rate about a perpendicular axis.

Housner & Hudson, *Applied Mechanics: Dynamics*, 2.3 (motion relative to a rotating
frame: the Coriolis and centripetal accelerations). SI units: the rate w (rad/s), the
bead's distance r along the rod (m), released at r0 at rest relative to the rod.

In the rod's frame the only radial force is the centrifugal m w^2 r, so r'' = w^2 r and
r(t) = r0 cosh(w t), r'(t) = r0 w sinh(w t). The rod pushes the bead sideways with the
Coriolis force N = 2 m w r' (the bead's absolute acceleration across the rod is 2 w r' for
a constant w), so N = 2 m w^2 r0 sinh(w t).
"""

from __future__ import annotations

import numpy as np


def distance(r0: float, rate: float, t: np.ndarray) -> np.ndarray:
    """r(t) = r0 cosh(w t)  [m]."""
    return r0 * np.cosh(rate * np.asarray(t, dtype=float))


def radial_speed(r0: float, rate: float, t: np.ndarray) -> np.ndarray:
    """r'(t) = r0 w sinh(w t)  [m/s]."""
    return r0 * rate * np.sinh(rate * np.asarray(t, dtype=float))


def side_force(mass: float, r0: float, rate: float, t: np.ndarray) -> np.ndarray:
    """The rod's push across itself, N = 2 m w r' = 2 m w^2 r0 sinh(w t)  [N]."""
    return 2 * mass * rate * radial_speed(r0, rate, t)


def time_to_reach(r0: float, rate: float, r: float) -> float:
    """The time the bead takes from r0 to r, arccosh(r/r0)/w  [s]."""
    return float(np.arccosh(r / r0) / rate)
