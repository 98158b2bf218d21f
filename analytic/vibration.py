"""Vibrating systems with one degree of freedom: free, forced, base-excited, transient.

Housner & Hudson, *Applied Mechanics: Dynamics*, chapter 5: free vibration (5.4), damped
free vibration (5.5), forced vibration (5.6), vibration isolation (5.7),
vibration-measuring instruments (5.8) and non-periodic forces (5.9).

One mass m on a spring k with a viscous dashpot c, displacement x from the spring's rest
position (SI units: m, kg, N/m, N s/m, rad, s):

    m x'' + c x' + k x = F(t),   w_n = sqrt(k/m),   zeta = c / (2 sqrt(k m)),
    w_d = w_n sqrt(1 - zeta^2),  r = Omega / w_n  (forcing over natural frequency).

numpy and scipy only: these predictions never import the simulator they check.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

# ---- free vibration (5.4-5.5) ------------------------------------------------------------


def natural_frequency(stiffness: float, mass: float) -> float:
    """Undamped natural angular frequency w_n = sqrt(k/m)  [rad/s] (5.4)."""
    return math.sqrt(stiffness / mass)


def damping_coefficient(damping_ratio: float, stiffness: float, mass: float) -> float:
    """Dashpot constant for a damping ratio, c = 2 zeta sqrt(k m)  [N s/m] (5.5);
    c_c = 2 sqrt(k m) is the critical damping."""
    return 2 * damping_ratio * math.sqrt(stiffness * mass)


def damped_frequency(natural: float, damping_ratio: float) -> float:
    """Damped natural angular frequency w_d = w_n sqrt(1 - zeta^2)  [rad/s], zeta < 1 (5.5)."""
    if not 0 <= damping_ratio < 1:
        raise ValueError(
            f"damping_ratio must be in [0, 1) for a damped frequency, got {damping_ratio}"
        )
    return natural * math.sqrt(1 - damping_ratio**2)


def log_decrement(damping_ratio: float) -> float:
    """Logarithmic decrement, the log of the ratio of successive maxima (5.5):

    delta = ln(x_n / x_{n+1}) = zeta w_n T_d = 2 pi zeta / sqrt(1 - zeta^2)  [1].
    """
    if not 0 <= damping_ratio < 1:
        raise ValueError(f"damping_ratio must be in [0, 1), got {damping_ratio}")
    return 2 * math.pi * damping_ratio / math.sqrt(1 - damping_ratio**2)


def damping_ratio_from_decrement(decrement: float) -> float:
    """The inverse of :func:`log_decrement`: zeta = delta / sqrt(4 pi^2 + delta^2)  [1]."""
    return decrement / math.sqrt(4 * math.pi**2 + decrement**2)


def free_response(
    t: np.ndarray, x0: float, v0: float, natural: float, damping_ratio: float
) -> tuple[np.ndarray, np.ndarray]:
    """Displacement [m] and velocity [m/s] of free vibration from x(0) = x0, x'(0) = v0
    (5.4-5.5), for every damping ratio zeta >= 0, sigma = zeta w_n:

    * under-damped (zeta < 1): x = e^{-sigma t} (x0 cos w_d t + (v0 + sigma x0)/w_d sin w_d t);
    * critically damped (zeta = 1): x = e^{-w_n t} (x0 + (v0 + w_n x0) t);
    * over-damped (zeta > 1): x = (A e^{s1 t} - B e^{s2 t}), s1,2 = -w_n (zeta -+ sqrt(zeta^2 - 1)),
      A = (v0 - s2 x0)/(s1 - s2), B = (v0 - s1 x0)/(s1 - s2).
    """
    t = np.asarray(t, dtype=float)
    w, z = natural, damping_ratio
    sigma = z * w
    if z < 1:
        wd = w * math.sqrt(1 - z * z)
        decay = np.exp(-sigma * t)
        b = (v0 + sigma * x0) / wd
        cos, sin = np.cos(wd * t), np.sin(wd * t)
        x = decay * (x0 * cos + b * sin)
        v = decay * ((b * wd - sigma * x0) * cos - (x0 * wd + sigma * b) * sin)
        return x, v
    if z == 1:
        decay = np.exp(-w * t)
        b = v0 + w * x0
        return decay * (x0 + b * t), decay * (b - w * (x0 + b * t))
    root = w * math.sqrt(z * z - 1)
    s1, s2 = -sigma + root, -sigma - root
    a = (v0 - s2 * x0) / (s1 - s2)
    b = (v0 - s1 * x0) / (s1 - s2)
    e1, e2 = np.exp(s1 * t), np.exp(s2 * t)
    return a * e1 - b * e2, a * s1 * e1 - b * s2 * e2


# ---- forced vibration (5.6) -------------------------------------------------------------


def amplitude_ratio(frequency_ratio: float, damping_ratio: float) -> float:
    """Steady-state magnification X / (F0/k) under F0 sin(Omega t) (5.6):

    X k / F0 = 1 / sqrt((1 - r^2)^2 + (2 zeta r)^2)  [1].
    """
    r, z = frequency_ratio, damping_ratio
    return 1 / math.sqrt((1 - r * r) ** 2 + (2 * z * r) ** 2)


def phase_angle(frequency_ratio: float, damping_ratio: float) -> float:
    """Phase lag phi of the steady response X sin(Omega t - phi) behind the force (5.6):

    tan phi = 2 zeta r / (1 - r^2),  phi in [0, pi]  [rad]; pi/2 at resonance for any zeta.
    """
    r, z = frequency_ratio, damping_ratio
    return math.atan2(2 * z * r, 1 - r * r)


def harmonic_response_from_rest(
    t: np.ndarray, static: float, natural: float, damping_ratio: float, frequency_ratio: float
) -> np.ndarray:
    """Complete response of x'' + 2 zeta w_n x' + w_n^2 x = w_n^2 x_st sin(Omega t) from
    x(0) = x'(0) = 0 (5.6): the steady state x_st A sin(Omega t - phi) plus the free
    vibration that cancels its starting displacement and velocity  [m].

    ``static`` is x_st (F0/k for a force; r^2 Y for the relative motion under a base
    motion Y sin(Omega t), whose equation has -y'' = Omega^2 Y sin(Omega t) on the right).
    """
    t = np.asarray(t, dtype=float)
    r, z = frequency_ratio, damping_ratio
    omega = r * natural
    amplitude = static * amplitude_ratio(r, z)
    phi = phase_angle(r, z)
    steady = amplitude * np.sin(omega * t - phi)
    free, _ = free_response(
        t, amplitude * math.sin(phi), -amplitude * omega * math.cos(phi), natural, z
    )
    return steady + free


def resonant_frequency_ratio(damping_ratio: float) -> float:
    """Frequency ratio of the largest magnification, r = sqrt(1 - 2 zeta^2), zeta < 1/sqrt 2,
    where X k / F0 = 1 / (2 zeta sqrt(1 - zeta^2)) (5.6)."""
    return math.sqrt(1 - 2 * damping_ratio**2)


def transient_bound(frequency_ratio: float, damping_ratio: float) -> float:
    """Bound on the starting amplitude of the free (transient) part when the harmonic
    force starts on a mass at rest, relative to the steady amplitude X (5.6):

    from x(0) = x'(0) = 0 the free part starts at -X sin(phi) with rate -X Omega cos(phi);
    its amplitude is at most X (1 + (r + zeta) / sqrt(1 - zeta^2)) for zeta < 1  [1].
    """
    r, z = frequency_ratio, damping_ratio
    return 1 + (r + z) / math.sqrt(1 - z * z)


def settling_time(
    frequency_ratio: float, damping_ratio: float, natural: float, residual: float
) -> float:
    """Time after which the transient is below ``residual`` times the steady amplitude [s]:

    the free part decays as e^{-zeta w_n t}, so t_s = ln(B / residual) / (zeta w_n),
    B = :func:`transient_bound`. Light damping settles slowly: at resonance zeta = 0.01
    needs ln(2e9)/0.01 = 2140 radians of natural motion (341 periods) for 1e-9 (5.6).
    """
    if damping_ratio <= 0:
        raise ValueError("an undamped system never settles to a steady state")
    bound = transient_bound(frequency_ratio, damping_ratio)
    return math.log(bound / residual) / (damping_ratio * natural)


# ---- base excitation and isolation (5.7) ------------------------------------------------


def transmissibility(frequency_ratio: float, damping_ratio: float) -> float:
    """Transmissibility X / Y of a mass on a spring and dashpot whose base moves as
    Y sin(Omega t) (equally, transmitted force over applied force) (5.7):

    T = sqrt(1 + (2 zeta r)^2) / sqrt((1 - r^2)^2 + (2 zeta r)^2)  [1];
    T = 1 at r = sqrt(2) for every zeta; isolation (T < 1) only above it.
    """
    r, z = frequency_ratio, damping_ratio
    return math.sqrt(1 + (2 * z * r) ** 2) * amplitude_ratio(r, z)


def transmissibility_phase(frequency_ratio: float, damping_ratio: float) -> float:
    """Phase lag of the mass's absolute motion behind the base motion (5.7):

    x / y = (1 + 2 i zeta r) / (1 - r^2 + 2 i zeta r)  =>
    tan psi = 2 zeta r^3 / (1 - r^2 + (2 zeta r)^2),  psi in [0, pi)  [rad].
    """
    r, z = frequency_ratio, damping_ratio
    return math.atan2(2 * z * r**3, 1 - r * r + (2 * z * r) ** 2)


# ---- vibration-measuring instruments (5.8) ----------------------------------------------


def seismometer_ratio(frequency_ratio: float, damping_ratio: float) -> float:
    """Seismometer: the relative motion z = x - y of the mass in its case, read as -z,
    over the case's displacement amplitude Y (5.8):

    Z / Y = r^2 / sqrt((1 - r^2)^2 + (2 zeta r)^2)  [1],  -> 1 for r >> 1.
    """
    return frequency_ratio**2 * amplitude_ratio(frequency_ratio, damping_ratio)


def seismometer_phase_lead(frequency_ratio: float, damping_ratio: float) -> float:
    """How far the seismometer's reading -z leads the case displacement y (5.8):

    z = (Z) sin(Omega t - phi)  =>  -z = Z sin(Omega t - phi + pi): lead pi - phi  [rad],
    -> 0 for r >> 1 (about 2 zeta / r there).
    """
    return math.pi - phase_angle(frequency_ratio, damping_ratio)


def accelerometer_ratio(frequency_ratio: float, damping_ratio: float) -> float:
    """Accelerometer: the reading -w_n^2 z over the case's acceleration amplitude
    Omega^2 Y (5.8):  1 / sqrt((1 - r^2)^2 + (2 zeta r)^2)  [1],  -> 1 for r << 1;
    zeta near 0.7 keeps it within a few per cent up to r of about 0.4."""
    return amplitude_ratio(frequency_ratio, damping_ratio)


def accelerometer_phase_lag(frequency_ratio: float, damping_ratio: float) -> float:
    """Phase lag phi of the accelerometer's reading behind the case acceleration (5.8):
    tan phi = 2 zeta r / (1 - r^2)  [rad]; about 2 zeta r for small r, a time delay
    phi / Omega = 2 zeta / w_n that is the same for every frequency (no distortion)."""
    return phase_angle(frequency_ratio, damping_ratio)


# ---- non-periodic forces (5.9) -----------------------------------------------------------


def step_response(
    t: np.ndarray, force: float, stiffness: float, natural: float, damping_ratio: float
) -> np.ndarray:
    """Response to a force F0 applied suddenly at t = 0 to a mass at rest (5.9):

    x = (F0/k) (1 - g(t)),  g the free response from x(0) = 1, x'(0) = 0 (Duhamel's
    integral of a constant force)  [m]; the undamped peak is 2 F0/k.
    """
    t = np.asarray(t, dtype=float)
    g, _ = free_response(np.maximum(t, 0.0), 1.0, 0.0, natural, damping_ratio)
    return np.where(t >= 0, force / stiffness * (1 - g), 0.0)


def step_overshoot(damping_ratio: float) -> float:
    """Overshoot of the step response, (x_max - F0/k)/(F0/k) = exp(-pi zeta/sqrt(1 - zeta^2))
    [1] (5.9), reached at t = pi / w_d; 1 when undamped."""
    z = damping_ratio
    return math.exp(-math.pi * z / math.sqrt(1 - z * z))


def step_peak_time(natural: float, damping_ratio: float) -> float:
    """Time of the step response's first maximum, t_p = pi / w_d  [s] (5.9)."""
    return math.pi / damped_frequency(natural, damping_ratio)


def impulse_response(
    t: np.ndarray, impulse: float, mass: float, natural: float, damping_ratio: float
) -> np.ndarray:
    """Response to an impulse I at t = 0 on a mass at rest: the free vibration from
    x(0) = 0, x'(0) = I/m (5.9):  x = (I/(m w_d)) e^{-zeta w_n t} sin(w_d t)  [m]."""
    t = np.asarray(t, dtype=float)
    x, _ = free_response(np.maximum(t, 0.0), 0.0, impulse / mass, natural, damping_ratio)
    return np.where(t >= 0, x, 0.0)


def impulse_peak(
    impulse: float, mass: float, natural: float, damping_ratio: float
) -> tuple[float, float]:
    """Time [s] and value [m] of the impulse response's maximum (5.9):

    x' = 0 at tan(w_d t) = sqrt(1 - zeta^2)/zeta  =>  t_p = atan2(sqrt(1 - zeta^2), zeta)/w_d,
    x_max = (I/(m w_n)) exp(-zeta w_n t_p)  (= I/(m w_n) when undamped, at a quarter period).
    """
    z = damping_ratio
    wd = damped_frequency(natural, z)
    time = math.atan2(math.sqrt(1 - z * z), z) / wd
    return time, impulse / (mass * natural) * math.exp(-z * natural * time)


def rectangular_pulse_response(
    t: np.ndarray,
    force: float,
    duration: float,
    stiffness: float,
    natural: float,
    damping_ratio: float,
) -> np.ndarray:
    """Response to a rectangular pulse F0 for 0 < t < t1, by Duhamel's integral (5.9):
    the pulse is a step F0 at 0 and a step -F0 at t1, so
    x = x_step(t) - x_step(t - t1) (x_step = 0 before its start)  [m]."""
    t = np.asarray(t, dtype=float)
    return step_response(t, force, stiffness, natural, damping_ratio) - step_response(
        t - duration, force, stiffness, natural, damping_ratio
    )


def shock_spectrum_undamped(pulse_ratio: float) -> float:
    """Peak of the undamped response to a rectangular pulse over F0/k, as a function of
    the pulse length over the natural period, t1/T (5.9):

    2 sin(pi t1/T) for t1/T < 1/2 (the peak comes after the pulse: the residual vibration
    x_st (cos w(t - t1) - cos w t) has amplitude 2 x_st sin(w t1/2)); 2 for t1/T >= 1/2
    (the peak of the step response, reached during the pulse at T/2)  [1].
    """
    if pulse_ratio >= 0.5:
        return 2.0
    return 2 * math.sin(math.pi * pulse_ratio)


def shock_spectrum(pulse_ratio: float, damping_ratio: float) -> float:
    """Largest displacement over F0/k of a damped oscillator under a rectangular pulse of
    length t1 = pulse_ratio * T, T = 2 pi / w_n (5.9)  [1], zeta < 1.

    During the pulse the step response rises to its first maximum at pi / w_d, so the
    largest value there is x_step(min(t1, pi/w_d)). After it the motion is free,
    x = e^{-sigma s} (a cos w_d s + b sin w_d s) with s = t - t1 and (a, b) from the state
    at t1; its maxima lie where tan(w_d s + beta) = ... (x' = 0), the first of which for
    s >= 0 is the largest (the amplitude decays). Unit natural frequency and F0/k = 1
    are used (the ratio depends on t1/T and zeta only).
    """
    z = damping_ratio
    w = 1.0
    wd = damped_frequency(w, z)
    t1 = pulse_ratio * 2 * math.pi / w
    sigma = z * w
    during = float(step_response(np.array(min(t1, math.pi / wd)), 1.0, 1.0, w, z))
    # state at the end of the pulse (step response from rest, unit static deflection)
    g, gdot = free_response(np.array(t1), 1.0, 0.0, w, z)
    x1, v1 = 1.0 - float(g), -float(gdot)
    # free motion about 0 from (x1, v1): x = e^{-sigma s} R cos(w_d s - psi)
    b = (v1 + sigma * x1) / wd
    amplitude, psi = math.hypot(x1, b), math.atan2(b, x1)
    # x' = 0:  -sigma cos(u) - w_d sin(u) = 0, u = w_d s - psi  =>  u = -atan(sigma/w_d) + n pi
    u_max = -math.atan2(sigma, wd)  # maxima of R e^{-sigma s} cos(u): u = u_max + 2 n pi
    s = (u_max + psi) / wd
    s = s % (2 * math.pi / wd)  # first maximum at or after the end of the pulse
    after = amplitude * math.exp(-sigma * s) * math.cos(wd * s - psi)
    return max(during, after, x1)


def duhamel_integral(
    t: float,
    force: Callable[[float], float],
    mass: float,
    natural: float,
    damping_ratio: float,
    breakpoints: tuple[float, ...] = (),
) -> float:
    """x(t) = (1/(m w_d)) int_0^t F(tau) e^{-zeta w_n (t - tau)} sin(w_d (t - tau)) d tau  [m],
    Duhamel's integral for a mass starting at rest (5.9), by adaptive quadrature.

    An independent check of the closed forms above: ``breakpoints`` name the force's
    discontinuities (the end of a pulse) so the quadrature splits there. zeta < 1.
    """
    from scipy import integrate

    wd = damped_frequency(natural, damping_ratio)
    sigma = damping_ratio * natural

    def integrand(tau: float) -> float:
        return force(tau) * math.exp(-sigma * (t - tau)) * math.sin(wd * (t - tau))

    points = [b for b in breakpoints if 0 < b < t]
    value, _ = integrate.quad(
        integrand, 0.0, t, points=points or None, limit=200, epsabs=1e-14, epsrel=1e-12
    )
    return value / (mass * wd)
