"""The Foucault pendulum: the swing plane turns at Omega sin(latitude).

Housner & Hudson, *Applied Mechanics: Dynamics*, 2.3 (motion relative to the rotating
Earth). SI units; latitude in radians (north positive), Omega the Earth's rate (rad/s).

In the Earth's frame the Coriolis force -2 m Omega x v has a horizontal part from the
local vertical component Omega sin(lambda) alone; for small swings of a pendulum of
length L it turns the swing plane clockwise (seen from above, northern hemisphere) at
Omega sin(lambda), in a time 2 pi/(Omega sin(lambda)): 31.8 h at Paris. A swing of
amplitude theta0 released at rest relative to the Earth also traces a thin ellipse, whose
own (Airy) precession, (3/8) theta0^2 times the rate, slows the plane's turn.
"""

from __future__ import annotations

import numpy as np

#: the Earth's sidereal rate 2 pi/(86 164.1 s)  [rad/s]
EARTH_RATE = 7.2921159e-5


def precession_rate(earth_rate: float, latitude: float) -> float:
    """The swing plane's rate Omega sin(lambda)  [rad/s] (clockwise seen from above when
    positive)."""
    return float(earth_rate * np.sin(latitude))


def precession_period(earth_rate: float, latitude: float) -> float:
    """The time for the plane to turn once, 2 pi/(Omega sin(lambda))  [s]."""
    return float(2 * np.pi / precession_rate(earth_rate, latitude))


def airy_corrected_rate(earth_rate: float, latitude: float, amplitude: float) -> float:
    """Omega sin(lambda) (1 - (3/8) theta0^2): the plane's rate with the Airy precession of
    the thin ellipse a release at rest traces (semi-axes a = L theta0 and
    b = a Omega sin(lambda)/w0, precessing at (3/8) w0 a b/L^2 against the turn)  [rad/s]."""
    return float(precession_rate(earth_rate, latitude) * (1 - 3 / 8 * amplitude**2))
