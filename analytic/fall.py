"""Fall from rest through a resisting medium: linear and quadratic drag.

Housner & Hudson, *Applied Mechanics: Dynamics*, 4.1 (rectilinear motion; resisting
media). SI units; the speed v and the distance fallen x are measured downward from the
release at rest, gravity g.

* Linear drag F = -c v (c in N s/m) on mass m: m dv/dt = m g - c v, so
  v = v_t (1 - e^{-t/tau}), x = v_t t - v_t tau (1 - e^{-t/tau}), v_t = m g/c, tau = m/c.
* Quadratic drag F = -k v |v| (k in N s^2/m^2): m dv/dt = m g - k v^2, so
  v = v_t tanh(g t/v_t), x = (v_t^2/g) ln cosh(g t/v_t), v_t = sqrt(m g/k); its time scale
  is v_t/g.
"""

from __future__ import annotations

import numpy as np


def linear_terminal_speed(mass: float, drag: float, g: float) -> float:
    """Terminal speed under linear drag v_t = m g/c  [m/s]."""
    return float(mass * g / drag)


def linear_time_constant(mass: float, drag: float) -> float:
    """Time constant of the approach to v_t under linear drag, tau = m/c  [s]."""
    return float(mass / drag)


def linear_speed(mass: float, drag: float, g: float, t: np.ndarray) -> np.ndarray:
    """v(t) = v_t (1 - e^{-t/tau}) from rest  [m/s]."""
    vt, tau = linear_terminal_speed(mass, drag, g), linear_time_constant(mass, drag)
    return vt * -np.expm1(-np.asarray(t, dtype=float) / tau)


def linear_distance(mass: float, drag: float, g: float, t: np.ndarray) -> np.ndarray:
    """x(t) = v_t t - v_t tau (1 - e^{-t/tau}) from rest  [m].

    Written v_t tau (u - 1 + e^{-u}), u = t/tau, with its series u^2/2 - u^3/6 + u^4/24
    - u^5/120 below u = 1e-3 (the direct form cancels there).
    """
    vt, tau = linear_terminal_speed(mass, drag, g), linear_time_constant(mass, drag)
    u = np.asarray(t, dtype=float) / tau
    small = u < 1e-3
    safe = np.where(small, 1.0, u)
    direct = safe + np.expm1(-safe)
    series = u**2 / 2 - u**3 / 6 + u**4 / 24 - u**5 / 120
    return vt * tau * np.where(small, series, direct)


def quadratic_terminal_speed(mass: float, drag: float, g: float) -> float:
    """Terminal speed under quadratic drag v_t = sqrt(m g/k)  [m/s]."""
    return float(np.sqrt(mass * g / drag))


def quadratic_time_scale(mass: float, drag: float, g: float) -> float:
    """The time scale v_t/g = sqrt(m/(k g)) of the approach under quadratic drag  [s]."""
    return float(quadratic_terminal_speed(mass, drag, g) / g)


def quadratic_speed(mass: float, drag: float, g: float, t: np.ndarray) -> np.ndarray:
    """v(t) = v_t tanh(g t/v_t) from rest  [m/s]."""
    vt = quadratic_terminal_speed(mass, drag, g)
    return vt * np.tanh(g * np.asarray(t, dtype=float) / vt)


def quadratic_distance(mass: float, drag: float, g: float, t: np.ndarray) -> np.ndarray:
    """x(t) = (v_t^2/g) ln cosh(g t/v_t) from rest  [m].

    ln cosh u is written log1p(2 sinh^2(u/2)) (cosh u - 1 without cancellation) up to
    u = 20 and u + log1p(e^{-2u}) - ln 2 beyond (no overflow).
    """
    vt = quadratic_terminal_speed(mass, drag, g)
    u = g * np.asarray(t, dtype=float) / vt
    near = np.minimum(u, 20.0)
    far = np.maximum(u, 20.0)
    log_cosh = np.where(
        u <= 20.0,
        np.log1p(2 * np.sinh(near / 2) ** 2),
        far + np.log1p(np.exp(-2 * far)) - np.log(2.0),
    )
    return vt**2 / g * log_cosh
