"""The rocket: a body that throws its own mass backwards, with and without gravity.

Housner & Hudson, *Applied Mechanics: Dynamics*, 4.7-4.8 (variable mass; jet propulsion).
SI units: exhaust speed relative to the rocket u (m/s), burn rate mu (kg/s), launch mass
m0 (kg), burnout mass m1 = m0/r (kg) for the mass ratio r, gravity g (m/s^2) along -z.

Momentum over dt, the exhaust leaving at u backwards: m dv = u mu dt - m g dt, with
m(t) = m0 - mu t until the burnout at t_b = (m0 - m1)/mu. Hence

    v(t) = u ln(m0/m(t)) - g t,   z(t) = u (t - (m(t)/mu) ln(m0/m(t))) - g t^2/2,

the burnout speed u ln r - g t_b (the rocket equation, dv = u ln(m0/m1), less gravity's
loss g t_b), and after it a coast to the apex z_b + v_b^2/(2 g).
"""

from __future__ import annotations

import numpy as np


def burnout_time(burn_rate: float, launch_mass: float, mass_ratio: float) -> float:
    """t_b = (m0 - m1)/mu = m0 (1 - 1/r)/mu  [s]."""
    return float(launch_mass * (1 - 1 / mass_ratio) / burn_rate)


def rocket_equation(exhaust_speed: float, mass_ratio: float) -> float:
    """dv = u ln(m0/m1)  [m/s], the speed gained free of gravity."""
    return float(exhaust_speed * np.log(mass_ratio))


def speed(
    exhaust_speed: float, burn_rate: float, launch_mass: float, g: float, t: np.ndarray
) -> np.ndarray:
    """v(t) = u ln(m0/(m0 - mu t)) - g t  [m/s] during the burn."""
    t = np.asarray(t, dtype=float)
    return exhaust_speed * np.log(launch_mass / (launch_mass - burn_rate * t)) - g * t


def height(
    exhaust_speed: float, burn_rate: float, launch_mass: float, g: float, t: np.ndarray
) -> np.ndarray:
    """z(t) = u (t - (m/mu) ln(m0/m)) - g t^2/2, m = m0 - mu t  [m] during the burn."""
    t = np.asarray(t, dtype=float)
    mass = launch_mass - burn_rate * t
    return exhaust_speed * (t - mass / burn_rate * np.log(launch_mass / mass)) - g * t**2 / 2


def burnout_speed(
    exhaust_speed: float, burn_rate: float, launch_mass: float, mass_ratio: float, g: float
) -> float:
    """v_b = u ln r - g t_b  [m/s]."""
    t_b = burnout_time(burn_rate, launch_mass, mass_ratio)
    return float(rocket_equation(exhaust_speed, mass_ratio) - g * t_b)


def burnout_height(
    exhaust_speed: float, burn_rate: float, launch_mass: float, mass_ratio: float, g: float
) -> float:
    """z_b = u (t_b - (m1/mu) ln r) - g t_b^2/2  [m]."""
    t_b = burnout_time(burn_rate, launch_mass, mass_ratio)
    return float(height(exhaust_speed, burn_rate, launch_mass, g, t_b))


def apex(
    exhaust_speed: float, burn_rate: float, launch_mass: float, mass_ratio: float, g: float
) -> float:
    """z_b + v_b^2/(2 g)  [m], the coast's top (g > 0)."""
    args = (exhaust_speed, burn_rate, launch_mass, mass_ratio, g)
    return float(burnout_height(*args) + burnout_speed(*args) ** 2 / (2 * g))


def trajectory(
    exhaust_speed: float,
    burn_rate: float,
    launch_mass: float,
    mass_ratio: float,
    g: float,
    t: np.ndarray,
) -> np.ndarray:
    """z(t)  [m] through the burn and the coast after it."""
    t = np.asarray(t, dtype=float)
    t_b = burnout_time(burn_rate, launch_mass, mass_ratio)
    burning = np.minimum(t, t_b)
    z = height(exhaust_speed, burn_rate, launch_mass, g, burning)
    v_b = burnout_speed(exhaust_speed, burn_rate, launch_mass, mass_ratio, g)
    after = np.maximum(t - t_b, 0.0)
    return z + v_b * after - g * after**2 / 2
