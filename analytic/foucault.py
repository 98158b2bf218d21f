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


#: points per unit of w0/W of the midpoint rule over the radial cycle in
#: :func:`coriolis_pendulum_rate`: the integrand's nearest pole lies 2 W/w0 from the real
#: axis in psi (the thin ellipse's 2 b/a), so the rule errs as exp(-4 N W/w0): exp(-40)
#: at N = 10 w0/W
RADIAL_POINTS_PER_RATIO = 10


def coriolis_pendulum_rate(
    earth_rate: float, latitude: float, amplitude: float, swing_rate: float
) -> float:
    """The exact rate [rad/s] of the swing plane of a spherical pendulum (w0 = sqrt(g/L)
    [rad/s]) under the Coriolis force of the vertical Earth rate W = Omega sin(lambda)
    alone, with no centrifugal force, released at rest at theta0 = ``amplitude`` [rad]:
    W - w_p, w_p the apsidal precession.

    In axes turning at W against the Earth (Larmor's theorem: the Coriolis force
    -2 m W x v is the Lorentz force of a field whose Larmor rate is W) the pendulum
    swings with the extra potential (1/2) m W^2 rho^2, rho = L sin(theta), and the release
    gives it the angular momentum l = W sin^2(theta0) (per m L^2) about the vertical and
    the energy E = W^2 sin^2(theta0) + w0^2 (1 - cos(theta0)). With s = 1 - cos(theta),
    s'^2 = f(s) = s (2 - s) (2 E - 2 (w0^2 + W^2) s + W^2 s^2) - l^2; over one radial cycle
    (between f's roots s1 and s2 = 1 - cos(theta0)) the time is T_r = 2 int ds/sqrt(f)
    and the azimuth turns by dphi = 2 int l ds/(s (2 - s) sqrt(f)), which a thin ellipse
    centred on the vertical makes pi: w_p = (dphi - pi)/T_r. Both integrals by the
    midpoint rule in psi, s = s1 + (s2 - s1) cos^2(psi/2) (spectral: the integrand is smooth and
    periodic in psi).

    Expanded (first-order averaging over the ellipse of semi-axes a, b, l = w a b, with
    the Hamiltonian's perturbation l^2/6 from sin^2(theta) and the quartic term
    -(w0^2/24 + W^2/6) theta^4 of the potential), w_p = l (3/8 + W^2/(8 w0^2)): Airy's
    (3/8) w0 a b, and W (1 - (3/8) sin^2(theta0) - (W/w0)^2 theta0^2/8) to that order;
    the next amplitude terms, of order theta0^4, come from second order."""
    w, w0, a = earth_rate * np.sin(latitude), swing_rate, amplitude
    if w == 0.0:
        return 0.0
    ell = abs(w) * np.sin(a) ** 2
    # f(s) = phi(s) - phi(s2), phi = (2 s - s^2) P(s), P(s) = 2 E - 2 (w0^2 + W^2) s + W^2 s^2
    # and P(s2) = W^2 sin^2(theta0): f = (s - s2) D(s), D = d0 + d1 s + d2 s^2 + d3 s^3
    # written without the cancellation of E's w0^2 (1 - cos) against P's w0^2 s
    s2 = 2 * np.sin(a / 2) ** 2
    rim = w**2 * np.sin(a) ** 2
    stiffness = 2 * (w0**2 + w**2)
    d0, d1 = rim * (2 - s2), 2 * (w**2 * s2 - stiffness) - rim
    d2, d3 = 2 * w**2 - w**2 * s2 + stiffness, -(w**2)
    s1 = -d0 / d1
    for _ in range(50):  # Newton on D from its small root's leading order
        step = (d0 + s1 * (d1 + s1 * (d2 + s1 * d3))) / (d1 + s1 * (2 * d2 + 3 * s1 * d3))
        s1 -= step
        if abs(step) <= 1e-16 * s1:
            break
    points = max(64, int(np.ceil(RADIAL_POINTS_PER_RATIO * w0 / abs(w))))
    psi = (np.arange(points) + 0.5) * np.pi / points
    s = s1 + (s2 - s1) * np.cos(psi / 2) ** 2  # not m + d cos(psi): s1 without cancellation
    # f = (s - s1)(s2 - s) g: g = -(D(s) - D(s1))/(s - s1), a divided difference
    g = -(d1 + d2 * (s + s1) + d3 * (s**2 + s * s1 + s1**2))
    radial_period = 2 * np.pi * np.mean(1 / np.sqrt(g))
    turn = 2 * np.pi * np.mean(ell / (s * (2 - s) * np.sqrt(g)))
    return float(np.sign(w) * (abs(w) - (turn - np.pi) / radial_period))
