"""Planetary motion: the Kepler orbit of a particle about a fixed centre of attraction.

Housner & Hudson, *Applied Mechanics: Dynamics*, 4.3 (central-force motion, the inverse
square law and Kepler's laws). SI units: ``mu`` = G M (m^3/s^2), the semi-major axis ``a`` (m),
the eccentricity ``e`` (0 <= e < 1 for an ellipse); per unit mass of the orbiting particle.

r = a (1 - e^2)/(1 + e cos(theta)), theta from the perihelion; perihelion a (1 - e),
aphelion a (1 + e); period T = 2 pi sqrt(a^3/mu) (Kepler's third law); energy
E = v^2/2 - mu/r = -mu/(2 a) and angular momentum h = r^2 theta' = sqrt(mu a (1 - e^2)),
both constant. Escape: E >= 0, i.e. v >= sqrt(2 mu/r) (e >= 1).
"""

from __future__ import annotations

import numpy as np


def period(mu: float, a: float) -> float:
    """T = 2 pi sqrt(a^3/mu)  [s]."""
    return float(2 * np.pi * np.sqrt(a**3 / mu))


def perihelion(a: float, e: float) -> float:
    """Nearest distance a (1 - e)  [m]."""
    return float(a * (1 - e))


def aphelion(a: float, e: float) -> float:
    """Farthest distance a (1 + e)  [m] (an ellipse only: e < 1)."""
    if not 0 <= e < 1:
        raise ValueError(f"an ellipse needs 0 <= e < 1, got {e}")
    return float(a * (1 + e))


def perihelion_speed(mu: float, a: float, e: float) -> float:
    """Speed at the perihelion, sqrt(mu (1 + e)/(a (1 - e)))  [m/s] (vis-viva)."""
    return float(np.sqrt(mu * (1 + e) / (a * (1 - e))))


def energy(mu: float, a: float) -> float:
    """Energy per unit mass E = -mu/(2 a)  [J/kg]."""
    return float(-mu / (2 * a))


def angular_momentum(mu: float, a: float, e: float) -> float:
    """Angular momentum per unit mass h = sqrt(mu a (1 - e^2))  [m^2/s]."""
    return float(np.sqrt(mu * a * (1 - e * e)))


def escape_speed(mu: float, r: float) -> float:
    """The least speed that escapes from distance r, sqrt(2 mu/r)  [m/s]."""
    return float(np.sqrt(2 * mu / r))


def eccentric_anomaly(mean_anomaly: np.ndarray, e: float) -> np.ndarray:
    """E solving Kepler's equation M = E - e sin(E) (Newton from E = M + e sin M; 1e-15)."""
    m = np.asarray(mean_anomaly, dtype=float)
    anomaly = m + e * np.sin(m)
    for _ in range(50):
        step = (anomaly - e * np.sin(anomaly) - m) / (1 - e * np.cos(anomaly))
        anomaly = anomaly - step
        if np.all(np.abs(step) < 1e-15):
            break
    return anomaly


def position(mu: float, a: float, e: float, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(x, y) at times t from the perihelion on +x, moving towards +y  [m]:
    x = a (cos E - e), y = a sqrt(1 - e^2) sin E, E from Kepler's equation at M = n t,
    n = 2 pi/T."""
    n = 2 * np.pi / period(mu, a)
    anomaly = eccentric_anomaly(n * np.asarray(t, dtype=float), e)
    return a * (np.cos(anomaly) - e), a * np.sqrt(1 - e * e) * np.sin(anomaly)


def hyperbolic_excess_speed(mu: float, r: float, speed: float) -> float:
    """Speed left at infinity, v_inf = sqrt(v^2 - 2 mu/r)  [m/s] (energy; v >= escape)."""
    return float(np.sqrt(speed**2 - 2 * mu / r))


def hyperbola_eccentricity(mu: float, r_p: float, v_p: float) -> float:
    """Eccentricity of an orbit launched at its pericentre r_p with speed v_p (tangential):
    e = r_p v_p^2/mu - 1 (> 1 a hyperbola, 1 a parabola)."""
    return float(r_p * v_p**2 / mu - 1)


def asymptote_angle(e: float) -> float:
    """The angle of the outgoing asymptote from the pericentre direction, arccos(-1/e)
    [rad] (e > 1)."""
    return float(np.arccos(-1 / e))


def semi_latus_rectum(mu: float, r_p: float, v_p: float) -> float:
    """p = h^2/mu = (r_p v_p)^2/mu  [m], for a launch at the pericentre r_p with speed v_p."""
    return float((r_p * v_p) ** 2 / mu)


def true_anomaly_at(mu: float, r_p: float, v_p: float, r: float) -> float:
    """The polar angle from the pericentre where the orbit reaches distance r on the way out,
    theta = arccos((p/r - 1)/e), from r = p/(1 + e cos theta)  [rad]."""
    e = hyperbola_eccentricity(mu, r_p, v_p)
    p = semi_latus_rectum(mu, r_p, v_p)
    return float(np.arccos(np.clip((p / r - 1) / e, -1.0, 1.0)))


def time_to_distance(mu: float, r_p: float, v_p: float, r: float) -> float:
    """Time from the pericentre to distance r, by the area law dt = r^2 dtheta/h  [s].

    t = (1/h) int_0^theta (p/(1 + e cos phi))^2 dphi with h = r_p v_p, for any conic
    (ellipse, parabola or hyperbola alike): the integrand is smooth, and the integral is
    evaluated by adaptive Gauss-Kronrod quadrature to 1e-13 relative.
    """
    from scipy import integrate

    e = hyperbola_eccentricity(mu, r_p, v_p)
    p = semi_latus_rectum(mu, r_p, v_p)
    h = r_p * v_p
    theta = true_anomaly_at(mu, r_p, v_p, r)
    value, _ = integrate.quad(
        lambda phi: (p / (1 + e * np.cos(phi))) ** 2,
        0.0,
        theta,
        epsabs=0.0,
        epsrel=1e-13,
        limit=200,
    )
    return float(value / h)


def speed_at(mu: float, r_p: float, v_p: float, r: float) -> float:
    """Speed at distance r by the energy: sqrt(v_p^2 - 2 mu/r_p + 2 mu/r)  [m/s]."""
    return float(np.sqrt(v_p**2 - 2 * mu / r_p + 2 * mu / r))


def hyperbolic_time_to_distance(mu: float, r_p: float, v_p: float, r: float) -> float:
    """The same time for a hyperbola (e > 1) from the hyperbolic Kepler equation, an
    independent check: r = a (e cosh F - 1), t = sqrt(a^3/mu)(e sinh F - F), a = mu/v_inf^2."""
    e = hyperbola_eccentricity(mu, r_p, v_p)
    a = mu / hyperbolic_excess_speed(mu, r_p, v_p) ** 2
    anomaly = np.arccosh((r / a + 1) / e)
    return float(np.sqrt(a**3 / mu) * (e * np.sinh(anomaly) - anomaly))


def parabolic_time_to_distance(mu: float, r_p: float, r: float) -> float:
    """The same time for the parabola (launch at the escape speed) by Barker's equation,
    t = sqrt(p^3/mu) (D + D^3/3)/2, D = tan(theta/2), p = 2 r_p, r = p/(1 + cos theta)."""
    p = 2 * r_p
    d = np.sqrt(r / r_p - 1)  # tan(theta/2) from r = r_p (1 + D^2)
    return float(np.sqrt(p**3 / mu) * (d + d**3 / 3) / 2)
