"""The projectile: drag-free and with linear drag, launched from the ground.

Housner & Hudson, *Applied Mechanics: Dynamics*, 4.2 (motion of a particle under gravity;
the resisting medium of 4.1 applied to the projectile). SI units, the launch angle
``angle`` in radians above the horizontal, gravity g along -z, launch at the origin.

Linear drag F = -c v on a mass m gives each velocity component a rate k = c/m (1/s):
``v_x = v_x0 e^{-kt}``, ``v_z = (v_z0 + g/k) e^{-kt} - g/k``; ``v_t = g/k`` is the terminal
speed. The landing time solves ``beta (1 - e^{-kT}) = kT``, beta = 1 + k v_z0/g, whose
nonzero root is ``kT = beta + W_0(-beta e^{-beta})`` (W_0 the principal Lambert W).
"""

from __future__ import annotations

import math

import numpy as np


def _components(speed: float, angle: float) -> tuple[float, float]:
    return speed * np.cos(angle), speed * np.sin(angle)


def range_free(speed: float, angle: float, g: float) -> float:
    """Drag-free range on level ground R = v0^2 sin(2 alpha)/g  [m] (4.2)."""
    return float(speed**2 * np.sin(2 * angle) / g)


def flight_time_free(speed: float, angle: float, g: float) -> float:
    """Drag-free time of flight T = 2 v0 sin(alpha)/g  [s] (4.2)."""
    return float(2 * speed * np.sin(angle) / g)


def apex_free(speed: float, angle: float, g: float) -> float:
    """Drag-free greatest height H = v0^2 sin^2(alpha)/(2 g)  [m] (4.2)."""
    return float((speed * np.sin(angle)) ** 2 / (2 * g))


def _rate(drag: float, mass: float) -> float:
    return drag / mass


#: chi's Taylor coefficients (-1)^n/(n+2)!, n = 0..19, summed below u = 1: the first left
#: out, 1/22!, is 2.4e-21 of chi(1) = 1/e
_CHI_SERIES = np.array([(-1) ** n / math.factorial(n + 2) for n in range(20)])
#: below it chi is its series; above it (e^{-u} - 1 + u)/u^2 directly, where the sum
#: e^{-u} - 1 + u holds at least e^{-1} of its terms' size (about 2 ulps lost)
_CHI_SERIES_BELOW = 1.0


def _chi(u: np.ndarray | float) -> np.ndarray:
    """(e^{-u} - 1 + u)/u^2 for u = k t >= 0: its Taylor series sum (-u)^n/(n+2)! below
    u = 1, the direct form above.

    The direct form cancels as u -> 0: expm1(-u) + u keeps u^2/2 of terms of size u, so it
    loses eps/u relative (1e-13 at u = 1e-3, where the series used to stop: the time of
    flight of a 3 ms flight at k T = 1.1e-3 was off by 6.2e-14); from u = 1 on it loses
    about 2 ulps, and so does the series below it (its terms sum to at most twice it).
    """
    u = np.asarray(u, dtype=float)
    small = np.abs(u) < _CHI_SERIES_BELOW
    safe = np.where(small, 1.0, u)
    direct = (np.expm1(-safe) + safe) / safe**2
    series = np.polynomial.polynomial.polyval(u, _CHI_SERIES)
    return np.where(small, series, direct)


def _lag(u: np.ndarray) -> np.ndarray:
    """(1 - e^{-u})/u, 1 at u = 0: -expm1(-u)/u keeps every digit at any u >= 0 (the
    form 1 - u chi(u) cancels at large u, 20 ulps at u = 21)."""
    safe = np.where(u == 0, 1.0, u)
    return np.where(u == 0, 1.0, -np.expm1(-safe) / safe)


def _psi(u: float) -> float:
    """(e^{-u} - 1 + u)/u."""
    return float(u * _chi(u))


def flight_time(speed: float, angle: float, g: float, drag: float, mass: float) -> float:
    """Time of flight with linear drag c (N s/m) on mass m (kg)  [s].

    The nonzero root of beta (1 - e^{-kT}) = kT, k = c/m, beta = 1 + eps,
    eps = k v0 sin(alpha)/g: in closed form kT = beta + W_0(-beta e^{-beta}). W_0 has a
    square-root branch point at -1/e, where weak drag puts its argument, so roundoff there
    costs half the digits; the root is therefore solved (Brent, to 1e-15 relative) from
    the equivalent eps (1 - e^{-u})/u = (e^{-u} - 1 + u)/u, u = kT, which keeps every digit
    and tends to the drag-free 2 v0 sin(alpha)/g as c -> 0.
    """
    from scipy import optimize

    k = _rate(drag, mass)
    if k == 0:
        return flight_time_free(speed, angle, g)
    eps = k * speed * np.sin(angle) / g
    beta = 1 + eps

    def residual(u: float) -> float:
        # 1 - psi(u) = (1 - e^{-u})/u
        return eps * float(_lag(np.asarray(u))) - _psi(u)

    if residual(beta) >= 0:
        # residual(beta) = -e^{-beta}/beta lost to roundoff: beta e^{-beta} < 1e-16, and
        # the root beta (1 - e^{-u}) = u is beta (1 - e^{-beta}) to every digit
        return float(beta * -np.expm1(-beta) / k)
    # residual(0+) = eps > 0 and residual(beta) = -e^{-beta}/beta < 0
    u = optimize.brentq(residual, 1e-300, beta, xtol=1e-300, rtol=1e-15, maxiter=500)
    return float(u / k)


def flight_time_lambert(speed: float, angle: float, g: float, drag: float, mass: float) -> float:
    """The same time of flight from the Lambert-W form (beta + W_0(-beta e^{-beta}))/k  [s]:
    an independent check, accurate only where the drag is not weak (k T above about 0.1)."""
    from scipy import special

    k = _rate(drag, mass)
    beta = 1 + k * speed * np.sin(angle) / g
    w = special.lambertw(-beta * np.exp(-beta), 0).real
    return float((beta + w) / k)


def position(
    speed: float, angle: float, g: float, drag: float, mass: float, t: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(x, z) at times t with linear drag  [m]:

    x = (v_x0/k)(1 - e^{-kt}), z = ((v_z0 + g/k)/k)(1 - e^{-kt}) - g t/k; drag-free
    (c = 0) x = v_x0 t, z = v_z0 t - g t^2/2. Written as z = v_z0 L - g t^2 chi(kt),
    L = (1 - e^{-kt})/k, chi(u) = (e^{-u} - 1 + u)/u^2, which keeps its digits as k -> 0.
    """
    t = np.asarray(t, dtype=float)
    vx, vz = _components(speed, angle)
    k = _rate(drag, mass)
    u = k * t
    lag = t * _lag(u)  # (1 - e^{-u})/k
    return vx * lag, vz * lag - g * t**2 * _chi(u)


def range_drag(speed: float, angle: float, g: float, drag: float, mass: float) -> float:
    """Range with linear drag: x at the landing time T, (v0 cos(alpha)/k)(1 - e^{-kT})  [m]."""
    x, _ = position(
        speed, angle, g, drag, mass, np.array([flight_time(speed, angle, g, drag, mass)])
    )
    return float(x[0])


def apex_time(speed: float, angle: float, g: float, drag: float, mass: float) -> float:
    """Time of the greatest height with linear drag, ln(1 + k v_z0/g)/k  [s]."""
    k = _rate(drag, mass)
    vz = speed * np.sin(angle)
    if k == 0:
        return float(vz / g)
    return float(np.log1p(k * vz / g) / k)


#: the apex's shape (eps - ln(1 + eps))/eps^2 is summed in s = eps/(2 + eps) below this eps
_APEX_SERIES_BELOW = 4.0
#: 1/(2n + 3), n = 0..49: the series in s^2 <= 4/9, whose first term left out is 2e-20
_APEX_SERIES = 1.0 / (2.0 * np.arange(50) + 3.0)


def _apex_shape(eps: float) -> float:
    """(eps - ln(1 + eps))/eps^2, 1/2 at eps = 0, without the cancellation of its direct form.

    With s = eps/(2 + eps), ln(1 + eps) = 2 atanh(s) = 2 (s + s^3/3 + s^5/5 + ...) and
    eps - 2 s = eps s, so the shape is ((1 - s)/2) (1 - (1 - s) s S), S = sum s^{2n}/(2n + 3):
    no subtraction there loses a digit ((1 - s) s S <= 0.104 below eps = 4). The direct
    form loses eps_mach/eps relative (log1p's last bit against eps^2/2): 1.8e-13 at
    eps = 1.2e-3, where a series in eps used to stop (a flat 2.4-degree throw's apex was
    off by 8.9e-14); above eps = 4 it loses at most 3 ulps and is used there.
    """
    if eps >= _APEX_SERIES_BELOW:
        return float((eps - np.log1p(eps)) / eps**2)
    s = eps / (2 + eps)
    series = float(np.polynomial.polynomial.polyval(s * s, _APEX_SERIES))
    return float((1 - s) / 2 * (1 - (1 - s) * s * series))


def apex(speed: float, angle: float, g: float, drag: float, mass: float) -> float:
    """Greatest height with linear drag, H = v_z0/k - (g/k^2) ln(1 + k v_z0/g)  [m].

    Written (v_z0^2/g)(eps - ln(1 + eps))/eps^2, eps = k v_z0/g (:func:`_apex_shape`, within
    a few ulps at any eps); v0^2 sin^2(alpha)/(2 g) without drag.
    """
    vz = speed * np.sin(angle)
    eps = _rate(drag, mass) * vz / g
    return float(vz**2 / g * _apex_shape(eps))


def best_angle(speed: float, g: float, drag: float, mass: float) -> float:
    """The launch angle of the longest range with linear drag  [rad].

    pi/4 without drag; below it with drag. The range is flat at its maximum, so maximizing
    it directly (Brent's bounded method) stops about 1e-8 rad away (the square root of
    float64's roundoff); the maximum found is then refined as the root of the range's
    central difference dR/dalpha (step s = 1e-5 rad: its truncation, the third
    derivative times s^2/6, and roundoff shift the root by about 1e-10 rad).
    """
    from scipy import optimize

    if drag == 0:
        return float(np.pi / 4)

    def distance(a: float) -> float:
        return range_drag(speed, a, g, drag, mass)

    coarse = optimize.minimize_scalar(
        lambda a: -distance(a),
        bounds=(1e-6, np.pi / 2 - 1e-6),
        method="bounded",
        options={"xatol": 1e-10},
    ).x
    step = 1e-5

    def slope(a: float) -> float:
        return (distance(a + step) - distance(a - step)) / (2 * step)

    lower, upper = max(coarse - 1e-4, 2 * step), min(coarse + 1e-4, np.pi / 2 - 2 * step)
    if slope(lower) > 0 > slope(upper):
        return float(optimize.brentq(slope, lower, upper, xtol=1e-14))
    return float(coarse)


def terminal_speed(g: float, drag: float, mass: float) -> float:
    """Terminal speed under linear drag v_t = m g / c  [m/s] (4.1)."""
    return float(mass * g / drag)
