"""Vibrating systems with one degree of freedom (Housner & Hudson, chapter 5).

Free vibration and its damping regimes (5.4-5.5), forced vibration and resonance (5.6),
vibration isolation (5.7), the seismometer and the accelerometer (5.8), and the step,
impulse and rectangular-pulse responses with the shock spectrum (5.9). The models are a
slide joint whose own stiffness and damping are the spring and the dashpot, driven by a
motor actuator (a force) or through a heavy base (a prescribed base motion); each model
file says which MuJoCo feature stands for which textbook element.

How the tolerances are derived (RK4 at h = T/100 unless said otherwise):

* RK4 on the linear system s' = A s advances by T4(hA) = 1 + hA + ... + (hA)^4/24 exactly,
  so its oscillation has the exact rate lambda_h = ln(T4(h lambda))/h instead of lambda:
  :func:`rk4_effective` gives the effective natural frequency and damping ratio, and
  frequencies and decrements measured from the simulation differ from the textbook's by
  that much (relative error about (w_n h)^4/120).
* The error over time is, to leading order, e(t) = -(t h^4/120) A^5 e^{tA} s0
  (T4(hA)^k = e^{khA}(1 - k (hA)^5/120 + ...)): :func:`rk4_response_error`.
* Prescribed forces are controls, held constant over each step (zero-order hold); the
  labs sample the force at each step's midpoint. The staircase's component at the
  forcing frequency is then F0 sinc(Omega h/2) sin(Omega t): the same phase, an
  amplitude short by (Omega h)^2/24. That is second order in h, and it is why the
  forced-vibration study converges at order 2. The staircase's harmonics, sampled at
  the steps, alias onto Omega as well; :func:`hold_error_forced` gives the whole effect
  exactly (from the exact discretization of the held system). Under a held input RK4
  adds its own O(h^4): :func:`rk4_forced_error`. A rectangular pulse whose ends fall on
  steps is held exactly (no error). The base-excited labs cancel the sinc factor,
  because the base and the mass respond to the same staircase and the ratio of the two
  motions is measured; what is left is O((Omega h)^4) (:func:`hold_error_base`), so
  they converge at RK4's order 4.
* Measurements: crossings and peaks on cubic Hermite interpolants of the samples and
  their derivatives, interpolation error at most h^4 max|x''''|/384; sinusoid fits
  against the step times k h (:func:`step_times`), not MuJoCo's accumulated clock.
* SAFETY (labs/engine/tolerance.py) over these estimates covers the next order in h.

The integrator matters for damping. Measured from the one-step map of the simulated
states at h = T/100 (tests/test_vibration.py): RK4 changes zeta = 0.05 by -3.8e-7
relative, exactly as ln T4(h lambda)/h predicts; Euler, implicit and implicitfast (one
map here) by -1.7e-3 (-9.4e-3 at zeta = 0.3), first order in h; `discrete` by +62 %
(+9.3 % at 0.3): it adds about w_n h / 2 to zeta whatever zeta is, the numerical damping
of a backward-Euler step, so it halves with h (FIDELITY.md said "doubles").
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from analytic import vibration as theory
from labs.engine import measure
from labs.engine.errors import InputError
from labs.engine.overlays import Ghost
from labs.engine.simulate import Trajectory
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import FLOOR, SAFETY

#: default steps per shortest period (natural or forcing): RK4 error (2 pi/100)^4/120 ~ 1e-7
STEPS_PER_PERIOD = 100
#: transient left at the start of the measured window, relative to the measured amplitude:
#: below the smallest error of the convergence studies (1e-8 in the base-excited labs)
RESIDUAL = 1e-9
#: base mass over the mass, for the base-excited models (the base barely feels the mass)
BASE_MASS_RATIO = 1e4
#: relative interpolation error of a cubic Hermite interpolant of an oscillation,
#: h^4 max|x''''| / 384 with max|x''''| = w^4 amplitude
HERMITE = 1 / 384


# ---- integrator error ------------------------------------------------------------------------


def rk4_amplification(z: complex) -> complex:
    """RK4's one-step factor on y' = lambda y, T4(z) = 1 + z + z^2/2 + z^3/6 + z^4/24."""
    return 1 + z + z * z / 2 + z**3 / 6 + z**4 / 24


def rk4_effective(natural: float, damping_ratio: float, timestep: float) -> tuple[float, float]:
    """The natural frequency (rad/s) and damping ratio of the oscillation RK4 computes.

    lambda = -zeta w_n + i w_n sqrt(1 - zeta^2); lambda_h = ln T4(h lambda) / h; the
    effective values are |lambda_h| and -Re(lambda_h)/|lambda_h| (zeta < 1).
    """
    lam = complex(-damping_ratio * natural, natural * math.sqrt(1 - damping_ratio**2))
    lam_h = np.log(rk4_amplification(timestep * lam)) / timestep
    return float(abs(lam_h)), float(-lam_h.real / abs(lam_h))


def rk4_response_error(
    times: np.ndarray, x0: float, v0: float, natural: float, damping_ratio: float, timestep: float
) -> tuple[np.ndarray, np.ndarray]:
    """Leading-order RK4 error of free vibration from (x0, v0), displacement and velocity.

    e(t) = -(t h^4 / 120) A^5 e^{tA} s0, A = [[0, 1], [-w^2, -2 zeta w]]; e^{tA} q is the
    free response from q, so the error is the free response from A^5 s0 scaled by t.
    """
    w, z = natural, damping_ratio
    a = np.array([[0.0, 1.0], [-w * w, -2 * z * w]])
    q = np.linalg.matrix_power(a, 5) @ np.array([x0, v0])
    ex, ev = theory.free_response(times, q[0], q[1], w, z)
    scale = -np.asarray(times) * timestep**4 / 120
    return scale * ex, scale * ev


def _rk4_step_error(p: Any, dt: float, times: np.ndarray) -> np.ndarray:
    """|e(t)| of the response to a force F0 switched on at t = 0: the free vibration
    about x_st from (-x_st, 0) (RK4 holds the static deflection exactly: its fixed point
    solves (1 - T4(hA)) s = h R4(hA) B u, and 1 - T4(z) = -z R4(z))."""
    x_st = p.force_amplitude / p.stiffness
    ex, _ = rk4_response_error(times, -x_st, 0.0, _wn(p), p.damping_ratio, dt)
    return np.abs(ex)


# ---- measurement helpers ----------------------------------------------------------------


def step_times(traj: Trajectory) -> np.ndarray:
    """t_k = t_0 + k h, the sample times as the controls were laid out (by step index).

    MuJoCo advances ``data.time`` by adding h each step, and the rounding accumulates:
    after 1.2e5 steps to t = 584 s it was 1.2e-9 s off k h (2.8e-9 s after 5e5 steps),
    which shifts a fitted phase at 13 rad/s by 4e-8 rad, ten times a phase tolerance.
    The dynamics are autonomous (the forces come by step index), so k h is the time."""
    return traj.time[0] + traj.timestep * np.arange(traj.time.size)


def hermite_value(t: np.ndarray, x: np.ndarray, dxdt: np.ndarray, at: np.ndarray) -> np.ndarray:
    """The cubic Hermite interpolant of samples x with slopes dxdt, evaluated at ``at``."""
    at = np.atleast_1d(np.asarray(at, dtype=float))
    k = np.clip(np.searchsorted(t, at, side="right") - 1, 0, t.size - 2)
    h = t[k + 1] - t[k]
    s = (at - t[k]) / h
    h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
    h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
    return h00 * x[k] + h10 * h * dxdt[k] + h01 * x[k + 1] + h11 * h * dxdt[k + 1]


def maxima(
    t: np.ndarray, x: np.ndarray, v: np.ndarray, a: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Times and values of the maxima of x: downward zero crossings of the velocity v
    (Hermite with the acceleration a as its slope, O(h^4)), x there by Hermite (x, v)."""
    times = measure.crossings(t, v, a, direction=-1)
    return times, hermite_value(t, x, v, times)


def phasor(t: np.ndarray, signal: np.ndarray, omega: float) -> complex:
    """P with signal ~ Im(P e^{i omega t}) + c0 + c1 (t - mean t): least squares.

    |P| is the amplitude and arg P the phase of the part at omega; the offset and trend
    columns keep a slow drift out of it."""
    centred = t - t.mean()
    basis = np.stack([np.sin(omega * t), np.cos(omega * t), np.ones_like(t), centred], axis=1)
    coeffs, *_ = np.linalg.lstsq(basis, signal, rcond=None)
    return complex(coeffs[0], coeffs[1])


def drive_frequency(traj: Trajectory) -> float:
    """Omega [rad/s] of the sinusoidal drive a run applied, read from its recorded controls.

    Held samples c_k = C sin(Omega t_k) on the step grid obey c_{k+1} + c_{k-1} =
    2 cos(Omega h) c_k, so cos(Omega h) = sum (c_{k+1} + c_{k-1}) c_k / (2 sum c_k^2), exact
    to rounding: the phasor fits use the frequency the run was driven at, no formula for it.
    """
    c = traj.ctrl[:-1, 0]  # the last row repeats the last control (see simulate)
    if c.size < 3 or not np.any(c):
        raise ValueError("the run carries no sinusoidal drive to read its frequency from")
    cosine = float(np.sum((c[2:] + c[:-2]) * c[1:-1]) / (2 * np.sum(c[1:-1] ** 2)))
    return math.acos(min(1.0, max(-1.0, cosine))) / traj.timestep


def _lag(ratio: complex) -> float:
    """The phase lag -arg(ratio) in [-pi/2, 3 pi/2): lags near pi do not wrap."""
    lag = -math.atan2(ratio.imag, ratio.real)
    return lag + 2 * math.pi if lag < -math.pi / 2 else lag


# ---- common parameters and edits ---------------------------------------------------------


def _mass(default: float = 1.0):
    return param(default, unit="kg", min=0.01, max=100.0, description="mass m")


def _stiffness(default: float = 4 * math.pi**2):
    return param(
        default,
        unit="N/m",
        min=0.1,
        max=1e4,
        description="spring stiffness k (default 4 pi^2: natural period 1 s at 1 kg)",
    )


def _wn(p: Any) -> float:
    return theory.natural_frequency(p.stiffness, p.mass)


def _period(p: Any) -> float:
    return 2 * math.pi / _wn(p)


def _set_oscillator(
    spec: mujoco.MjSpec,
    joint: str,
    body: str,
    mass: float,
    stiffness: float,
    damping_ratio: float,
) -> None:
    spec.body(body).mass = mass
    j = spec.joint(joint)
    j.stiffness = [stiffness, 0.0, 0.0]
    j.damping = [theory.damping_coefficient(damping_ratio, stiffness, mass), 0.0, 0.0]


# ---- free vibration (5.4-5.5) -------------------------------------------------------------


@dataclass(frozen=True)
class FreeParams:
    mass: float = _mass()
    stiffness: float = _stiffness()
    damping_ratio: float = param(
        0.05, unit="1", min=0.0, max=0.5, description="damping ratio zeta = c / (2 sqrt(k m))"
    )
    initial_displacement: float = param(
        0.1, unit="m", min=1e-4, max=1.0, description="x(0), from the spring's rest length"
    )
    initial_velocity: float = param(0.0, unit="m/s", min=-10.0, max=10.0, description="x'(0)")
    periods: float = param(6.0, unit="1", min=2.0, max=50.0, description="damped periods simulated")


def _free_wd(p: FreeParams) -> float:
    return theory.damped_frequency(_wn(p), p.damping_ratio)


def _free_amplitude(p: FreeParams) -> float:
    """Amplitude of the free vibration's envelope at t = 0, sqrt(x0^2 + ((v0 + s x0)/w_d)^2)."""
    sigma = p.damping_ratio * _wn(p)
    b = (p.initial_velocity + sigma * p.initial_displacement) / _free_wd(p)
    return math.hypot(p.initial_displacement, b)


def _free_response_gap(p: FreeParams, t: np.ndarray, x: np.ndarray) -> float:
    """max |x - x_exact(t)| over the initial amplitude: the sampled curve against the
    closed-form free vibration (the comparison, outside the measurement)."""
    exact, _ = theory.free_response(
        t, p.initial_displacement, p.initial_velocity, _wn(p), p.damping_ratio
    )
    return float(np.max(np.abs(x - exact))) / _free_amplitude(p)


def _free_decrement_error(p: FreeParams, dt: float) -> float:
    w_h, z_h = rk4_effective(_wn(p), p.damping_ratio, dt)
    return abs(theory.log_decrement(z_h) - theory.log_decrement(p.damping_ratio))


def _free_interp(p: FreeParams, dt: float) -> float:
    return HERMITE * (_wn(p) * dt) ** 4


def _free_tolerances(p: FreeParams, dt: float) -> dict[str, float]:
    w = _wn(p)
    w_h, z_h = rk4_effective(w, p.damping_ratio, dt)
    wd, wd_h = _free_wd(p), theory.damped_frequency(w_h, z_h)
    interp = _free_interp(p, dt)
    # crossing times carry the interpolant's error over the slope w A: (w h)^4/384 / w,
    # relative to a half period pi / w_d; peaks carry it relative to their amplitude,
    # twice in a log ratio
    crossing = interp / math.pi
    decrement = SAFETY * _free_decrement_error(p, dt) + 2 * interp + FLOOR
    delta = theory.log_decrement(p.damping_ratio)
    zeta_per_delta = 4 * math.pi**2 / (4 * math.pi**2 + delta**2) ** 1.5
    times = np.linspace(0, p.periods * 2 * math.pi / wd, 4001)
    ex, _ = rk4_response_error(
        times, p.initial_displacement, p.initial_velocity, w, p.damping_ratio, dt
    )
    return {
        "damped_frequency": SAFETY * abs(wd_h - wd) / wd + crossing + FLOOR,
        # w_n = w_d sqrt(1 + (delta/2 pi)^2): d ln w_n = d ln w_d + delta/(4 pi^2 + delta^2) d delta
        "natural_frequency": SAFETY * abs(w_h - w) / w
        + crossing
        + FLOOR
        + delta / (4 * math.pi**2 + delta**2) * decrement,
        "log_decrement": decrement,
        "damping_ratio": zeta_per_delta * decrement,
        "response_error": SAFETY * float(np.max(np.abs(ex))) / _free_amplitude(p) + FLOOR,
    }


def _free_tol(name: str):
    return lambda p, dt: _free_tolerances(p, dt)[name]


@register
class FreeVibration(System):
    name = "free_vibration"
    title = "Free vibration of a damped mass and spring"
    section = "5.4-5.5"
    tags = ("vibration", "course", "damping")
    model_file = "vibration/oscillator.xml"
    Params = FreeParams
    named_elements = ("mass", "x", "x_rate", "acceleration", "center", "spring", "force")
    notes = (
        "A mass on a spring (the slide joint's stiffness) and a viscous dashpot (its "
        "damping) released from x0, v0. The damped frequency comes from the zero "
        "crossings, the logarithmic decrement from the maxima (velocity crossings), "
        "the natural frequency and damping ratio from the two. RK4 keeps a damping "
        "ratio to about (w_n h)^4/120; the first-order integrators do not: at "
        "h = T/100 Euler lowers zeta = 0.05 by 0.17 % and `discrete` adds about "
        "w_n h/2 = 0.031 to it (+62 %), so the vibration labs use RK4."
    )
    quantities = (
        Quantity(
            "damped_frequency",
            "rad/s",
            "w_d = 2 pi / T_d from the zero crossings",
            "relative",
            _free_tol("damped_frequency"),
            "RK4's effective $\\omega_d$ ($\\ln T_4(h \\lambda)/h$) against the exact one, x2, "
            "plus "
            "the Hermite crossing error $(\\omega h)^4/(384 \\pi)$",
        ),
        Quantity(
            "natural_frequency",
            "rad/s",
            "w_n = w_d sqrt(1 + (delta/2 pi)^2)",
            "relative",
            _free_tol("natural_frequency"),
            "RK4's effective $|\\lambda|$ against $\\omega_n$, x2, plus the errors of $\\omega_d$ "
            "and $\\delta$",
            presented=lambda p, raw: (
                raw[0] / math.sqrt(1 - theory.damping_ratio_from_decrement(raw[1]) ** 2)
            ),
        ),
        Quantity(
            "log_decrement",
            "1",
            "delta = ln(x_n / x_n+1), least squares over the maxima",
            "absolute",
            _free_tol("log_decrement"),
            "RK4's effective decrement against $2 \\pi \\zeta/\\sqrt{1 - \\zeta^2}$, x2, plus "
            "twice the Hermite peak error $(\\omega h)^4/384$",
        ),
        Quantity(
            "damping_ratio",
            "1",
            "zeta = delta / sqrt(4 pi^2 + delta^2)",
            "absolute",
            _free_tol("damping_ratio"),
            "the decrement's tolerance times $d\\zeta/d\\delta$",
            presented=lambda p, decrement: theory.damping_ratio_from_decrement(decrement),
        ),
        Quantity(
            "response_error",
            "1",
            "max |x - x_exact(t)| / initial amplitude, x_exact the closed form",
            "absolute",
            _free_tol("response_error"),
            "RK4's leading-order error $(t h^4/120) A^5 e^{tA} s_0$, its maximum, x2",
            presented=lambda p, curve: _free_response_gap(p, *curve),
        ),
    )
    convergence = Convergence("damped_frequency", factors=(2.0, 1.0, 0.5, 0.25), expected_order=4.0)
    overlays = (
        Ghost(
            "exact_ghost",
            role="marker",
            opacity=0.3,
            description="the closed-form free vibration x(t)",
        ),
    )

    def analytic_qpos(self, p: FreeParams, t: np.ndarray) -> np.ndarray:
        x, _ = theory.free_response(
            t, p.initial_displacement, p.initial_velocity, _wn(p), p.damping_ratio
        )
        return x[:, None]

    def edit(self, spec: mujoco.MjSpec, p: FreeParams) -> None:
        _set_oscillator(spec, "x", "mass", p.mass, p.stiffness, p.damping_ratio)

    def timestep(self, p: FreeParams) -> float:
        return _period(p) / STEPS_PER_PERIOD

    def duration(self, p: FreeParams) -> float:
        return p.periods * 2 * math.pi / _free_wd(p)

    def initial_states(self, data: mujoco.MjData, p: FreeParams) -> Iterator[None]:
        data.joint("x").qpos = p.initial_displacement
        data.joint("x").qvel = p.initial_velocity
        yield

    def measure(self, trajectories: list[Trajectory], p: FreeParams) -> dict[str, float]:
        traj = trajectories[0]
        t, x, v = step_times(traj), traj.sensor("x"), traj.sensor("x_rate")
        a = traj.sensor("acceleration")[:, 0]
        period = measure.period(measure.crossings(t, x, v), per_crossing=0.5)
        wd = 2 * math.pi / period
        _, peaks = maxima(t, x, v, a)
        if peaks.size < 2:
            raise ValueError("fewer than two maxima: simulate more periods")
        decrement = -float(np.polyfit(np.arange(peaks.size), np.log(peaks), 1)[0])
        # raw measurements; the quantities present them (zeta from the decrement, w_n from
        # w_d and zeta, the largest gap of the sampled curve to the closed form)
        return {
            "damped_frequency": wd,
            "natural_frequency": (wd, decrement),
            "log_decrement": decrement,
            "damping_ratio": decrement,
            "response_error": (t, x),
        }

    def predict(self, p: FreeParams) -> dict[str, float]:
        return {
            "damped_frequency": _free_wd(p),
            "natural_frequency": _wn(p),
            "log_decrement": theory.log_decrement(p.damping_ratio),
            "damping_ratio": p.damping_ratio,
            "response_error": 0.0,
        }

    def time_history(self, trajectories: list[Trajectory], p: FreeParams) -> dict:
        traj = trajectories[0]
        exact, _ = theory.free_response(
            step_times(traj), p.initial_displacement, p.initial_velocity, _wn(p), p.damping_ratio
        )
        return {
            "x": {"time": traj.time, "simulated": traj.sensor("x"), "predicted": exact, "unit": "m"}
        }


# ---- damping regimes (5.5) ----------------------------------------------------------------

REGIMES = ("under", "critical", "over")


@dataclass(frozen=True)
class RegimeParams:
    mass: float = _mass()
    stiffness: float = _stiffness()
    underdamped_ratio: float = param(
        0.2, unit="1", min=0.01, max=0.95, description="damping ratio of the under-damped mass"
    )
    overdamped_ratio: float = param(
        2.0, unit="1", min=1.05, max=20.0, description="damping ratio of the over-damped mass"
    )
    initial_displacement: float = param(
        0.1, unit="m", min=1e-4, max=1.0, description="x(0) of all three masses"
    )
    initial_velocity: float = param(
        0.0, unit="m/s", min=-10.0, max=10.0, description="x'(0) of all three masses"
    )
    periods: float = param(
        3.0, unit="1", min=0.5, max=20.0, description="undamped natural periods simulated"
    )


def _regime_ratio(p: RegimeParams, case: str) -> float:
    return {"under": p.underdamped_ratio, "critical": 1.0, "over": p.overdamped_ratio}[case]


def _regime_scale(p: RegimeParams) -> float:
    """The displacement scale the errors are divided by: max(|x0|, |v0|/w_n)."""
    return max(abs(p.initial_displacement), abs(p.initial_velocity) / _wn(p))


def _step_response_gap(p: Any, t: np.ndarray, x: np.ndarray) -> float:
    """max |x - x_exact(t)| / (F0/k): the sampled step response against the closed form."""
    exact = theory.step_response(t, p.force_amplitude, p.stiffness, _wn(p), p.damping_ratio)
    return float(np.max(np.abs(x - exact))) / (p.force_amplitude / p.stiffness)


def _pulse_response_gap(p: Any, t: np.ndarray, x: np.ndarray) -> float:
    """max |x - x_exact(t)| / (F0/k): the sampled pulse response against the closed form."""
    exact = theory.rectangular_pulse_response(
        t, p.force_amplitude, _pulse_length(p), p.stiffness, _wn(p), p.damping_ratio
    )
    return float(np.max(np.abs(x - exact))) / (p.force_amplitude / p.stiffness)


def _regime_gap(case: str) -> Callable[[Any, Any], float]:
    """max |x - x_exact(t)| / max(|x0|, |v0|/w_n) of one damping case's sampled curve."""

    def gap(p: RegimeParams, curve: tuple[np.ndarray, np.ndarray]) -> float:
        t, x = curve
        exact, _ = theory.free_response(
            t, p.initial_displacement, p.initial_velocity, _wn(p), _regime_ratio(p, case)
        )
        return float(np.max(np.abs(x - exact))) / _regime_scale(p)

    return gap


def _regime_tolerance(case: str):
    def tolerance(p: RegimeParams, dt: float) -> float:
        times = np.linspace(0, p.periods * _period(p), 4001)
        ex, _ = rk4_response_error(
            times, p.initial_displacement, p.initial_velocity, _wn(p), _regime_ratio(p, case), dt
        )
        return SAFETY * float(np.max(np.abs(ex))) / _regime_scale(p) + FLOOR

    return tolerance


@register
class DampingRegimes(System):
    name = "damping_regimes"
    title = "Under-, critically and over-damped free vibration"
    section = "5.5"
    tags = ("vibration", "course", "damping")
    model_file = "vibration/regimes.xml"
    Params = RegimeParams
    named_elements = tuple(
        f"{kind}_{case}" for case in REGIMES for kind in ("mass", "x", "x_rate", "spring")
    )
    notes = (
        "Three equal masses on equal springs released together with three dashpots: "
        "under-damped (oscillates in a decaying envelope), critically damped "
        "(c = 2 sqrt(k m), the quickest return without crossing for v0 = 0) and "
        "over-damped (creeps back). Each response is compared with its closed form "
        "over the whole run; the error is RK4's, $(t h^4/120) A^5 e^{tA} s_0$ to leading "
        "order. At critical damping the two real roots merge and the closed form "
        "changes shape (t e^{-w t}); the simulation has no such special case."
    )
    quantities = tuple(
        Quantity(
            f"response_error_{case}",
            "1",
            f"max |x - x_exact(t)| / max(|x0|, |v0|/w_n), {case}-damped",
            "absolute",
            _regime_tolerance(case),
            "RK4's leading-order error $(t h^4/120) A^5 e^{tA} s_0$, its maximum, x2",
            presented=_regime_gap(case),
        )
        for case in REGIMES
    )
    convergence = Convergence(
        "response_error_critical", factors=(2.0, 1.0, 0.5, 0.25), expected_order=4.0
    )
    overlays = (
        Ghost(
            "exact_ghost", role="marker", opacity=0.3, description="the three closed-form responses"
        ),
    )

    def analytic_qpos(self, p: RegimeParams, t: np.ndarray) -> np.ndarray:
        return np.stack([self._exact(t, p, case) for case in REGIMES], axis=1)

    def edit(self, spec: mujoco.MjSpec, p: RegimeParams) -> None:
        for case in REGIMES:
            _set_oscillator(
                spec, f"x_{case}", f"mass_{case}", p.mass, p.stiffness, _regime_ratio(p, case)
            )

    def timestep(self, p: RegimeParams) -> float:
        # the over-damped mass's fast root -w_n (zeta + sqrt(zeta^2 - 1)) sets the step:
        # RK4's error goes as (|s| h)^4 with the largest |s|
        fast = _wn(p) * (p.overdamped_ratio + math.sqrt(p.overdamped_ratio**2 - 1))
        return min(_period(p), 2 * math.pi / fast) / STEPS_PER_PERIOD

    def duration(self, p: RegimeParams) -> float:
        return p.periods * _period(p)

    def initial_states(self, data: mujoco.MjData, p: RegimeParams) -> Iterator[None]:
        for case in REGIMES:
            data.joint(f"x_{case}").qpos = p.initial_displacement
            data.joint(f"x_{case}").qvel = p.initial_velocity
        yield

    def _exact(self, t: np.ndarray, p: RegimeParams, case: str) -> np.ndarray:
        x, _ = theory.free_response(
            t, p.initial_displacement, p.initial_velocity, _wn(p), _regime_ratio(p, case)
        )
        return x

    def measure(self, trajectories: list[Trajectory], p: RegimeParams) -> dict[str, float]:
        traj = trajectories[0]
        # the sampled curves; each quantity presents its largest gap to the closed form
        return {
            f"response_error_{case}": (step_times(traj), traj.sensor(f"x_{case}"))
            for case in REGIMES
        }

    def predict(self, p: RegimeParams) -> dict[str, float]:
        return {f"response_error_{case}": 0.0 for case in REGIMES}

    def time_history(self, trajectories: list[Trajectory], p: RegimeParams) -> dict:
        traj = trajectories[0]
        return {
            f"x_{case}": {
                "time": traj.time,
                "simulated": traj.sensor(f"x_{case}"),
                "predicted": self._exact(traj.time, p, case),
                "unit": "m",
            }
            for case in REGIMES
        }


# ---- forced vibration (5.6) -------------------------------------------------------------


@dataclass(frozen=True)
class ForcedParams:
    mass: float = _mass()
    stiffness: float = _stiffness()
    damping_ratio: float = param(
        0.05,
        unit="1",
        min=0.005,
        max=0.9,
        description="damping ratio zeta (> 0: a steady state exists)",
    )
    frequency_ratio: float = param(
        1.0,
        unit="1",
        min=0.05,
        max=10.0,
        description="forcing over natural frequency r = Omega/w_n",
    )
    force_amplitude: float = param(
        1.0, unit="N", min=1e-3, max=1e3, description="amplitude F0 of the force F0 sin(Omega t)"
    )
    window_periods: float = param(
        4.0, unit="1", min=1.0, max=50.0, description="forcing periods fitted after the transient"
    )


def _forcing(p: Any) -> float:
    return p.frequency_ratio * _wn(p)


def _harmonic_timestep(p: Any) -> float:
    """1/100 of the shorter of the natural and the forcing periods."""
    return 2 * math.pi / max(_wn(p), _forcing(p)) / STEPS_PER_PERIOD


def _transient_scale(p: Any) -> float:
    """The transient's amplitude scale over the smallest amplitude measured.

    Forced: the transient is bounded relative to the steady X itself (1). Base-excited:
    the relative motion z obeys the forced equation with F0 = m Omega^2 Y, so its
    transient is bounded relative to Z = r^2 A Y; the absolute motion x = y + z carries the
    same transient but can be much smaller than Z above resonance, X/Z =
    sqrt(1 + (2 zeta r)^2) / r^2."""
    if not isinstance(p, BaseParams):
        return 1.0
    return max(1.0, _z_over_x(p))


def _z_over_x(p: Any) -> float:
    """Relative over absolute amplitude of the base-excited mass,
    Z/X = r^2 / sqrt(1 + (2 zeta r)^2)."""
    r, z = p.frequency_ratio, p.damping_ratio
    return r * r / math.sqrt(1 + (2 * z * r) ** 2)


def _settle(p: Any) -> float:
    return theory.settling_time(
        p.frequency_ratio, p.damping_ratio, _wn(p), RESIDUAL / _transient_scale(p)
    )


def _harmonic_duration(p: Any) -> float:
    return _settle(p) + p.window_periods * 2 * math.pi / _forcing(p)


#: the most steps a harmonic run may take (about 2 s of RK4 on these models)
MAX_STEPS = 500_000


def _check_harmonic(p: Any) -> None:
    """Refuse a run whose transient would take more than MAX_STEPS to die out."""
    steps = _harmonic_duration(p) / _harmonic_timestep(p)
    if steps > MAX_STEPS:
        raise InputError(
            f"damping_ratio = {p.damping_ratio:g} at frequency_ratio = {p.frequency_ratio:g} "
            f"needs {steps:.3g} steps for the transient to decay below {RESIDUAL:g} "
            f"(limit {MAX_STEPS:g}); raise damping_ratio or lower frequency_ratio"
        )


def rk4_forced_error(
    natural: float, damping_ratio: float, omega: float, timestep: float
) -> complex:
    """Leading-order relative error of the steady displacement phasor that RK4 computes
    under a force held over each step, against the exact response to the held force.

    RK4 with a held input u advances s -> T4(hA) s + h R4(hA) B u, where
    T4 = e^{hA} - (hA)^5/120 + ... and h R4 = h phi1(hA) - h (hA)^4/120 + ... (phi1 the exact
    hold's). The steady states at z = e^{i Omega h} then differ by
    (z - e^{hA}) dS = -(h (hA)^4 / 120) (A S + B u) = -(h (hA)^4/120) i Omega S; the
    result is dX / X, X the displacement's phasor (real part: relative amplitude,
    minus the imaginary part: extra phase lag).
    """
    from scipy import linalg

    w, z = natural, damping_ratio
    a = np.array([[0.0, 1.0], [-w * w, -2 * z * w]])
    b = np.array([0.0, 1.0])
    steady = np.linalg.solve(1j * omega * np.eye(2) - a, b)
    ha4 = np.linalg.matrix_power(timestep * a, 4)
    rhs = -timestep * ha4 @ (1j * omega * steady) / 120
    ds = np.linalg.solve(np.exp(1j * omega * timestep) * np.eye(2) - linalg.expm(timestep * a), rhs)
    return complex(ds[0] / steady[0])


def _held_oscillator(
    natural: float, damping_ratio: float, omega: float, timestep: float
) -> tuple[complex, complex]:
    """Displacement phasors per unit input of the oscillator x'' + 2 zeta w x' + w^2 x = u:
    sampled at the steps under u held over each step at its midpoint value (exact
    discretization: e^{hA} and int_0^h e^{sA} ds B), and continuous."""
    from scipy import linalg

    w, z, h = natural, damping_ratio, timestep
    a = np.array([[0.0, 1.0], [-w * w, -2 * z * w]])
    b = np.array([0.0, 1.0])
    augmented = np.zeros((3, 3))
    augmented[:2, :2], augmented[:2, 2] = a, b
    block = linalg.expm(h * augmented)  # [[e^{hA}, int_0^h e^{sA} ds B], [0, 1]]
    shift = np.exp(1j * omega * h)
    held = np.linalg.solve(shift * np.eye(2) - block[:2, :2], block[:2, 2])[0]
    held *= np.exp(0.5j * omega * h)  # the input is sampled at the midpoints
    continuous = np.linalg.solve(1j * omega * np.eye(2) - a, b)[0]
    return complex(held), complex(continuous)


def hold_error_forced(
    natural: float, damping_ratio: float, omega: float, timestep: float
) -> complex:
    """dX/X that holding the force over each step (at its midpoint value) causes in the
    sampled steady state, exactly: to leading order -(Omega h)^2/24, the staircase's
    fundamental sinc(Omega h/2) (no phase), plus its harmonics aliased onto Omega."""
    held, continuous = _held_oscillator(natural, damping_ratio, omega, timestep)
    return held / continuous - 1


def hold_error_base(natural: float, damping_ratio: float, omega: float, timestep: float) -> complex:
    """d(Z/Y)/(Z/Y) that holding the base's acceleration over each step causes in the
    ratio of the sampled relative and base motions, exactly: the base integrates the held
    acceleration without error, y_k has the phasor h^2 (q + 1)/(2 (q - 1)^2) e^{i Omega h/2}
    per unit acceleration (q = e^{i Omega h}), and z responds to minus it. Both carry the
    staircase's sinc(Omega h/2), which cancels: what is left is of order (Omega h)^4."""
    held, continuous = _held_oscillator(natural, damping_ratio, omega, timestep)
    q = np.exp(1j * omega * timestep)
    base_held = timestep**2 * (q + 1) / (2 * (q - 1) ** 2) * np.exp(0.5j * omega * timestep)
    base_continuous = 1 / (1j * omega) ** 2
    return (held / base_held) / (continuous / base_continuous) - 1


def _rk4_relative(p: Any, dt: float) -> float:
    """|dX/X| of :func:`rk4_forced_error` at the lab's frequencies."""
    return abs(rk4_forced_error(_wn(p), p.damping_ratio, _forcing(p), dt))


def _forced_amplitude_tolerance(p: ForcedParams, dt: float) -> float:
    hold = hold_error_forced(_wn(p), p.damping_ratio, _forcing(p), dt)
    return SAFETY * (abs(hold.real) + _rk4_relative(p, dt)) + 2 * RESIDUAL + FLOOR


def _forced_phase_tolerance(p: ForcedParams, dt: float) -> float:
    hold = hold_error_forced(_wn(p), p.damping_ratio, _forcing(p), dt)
    return SAFETY * (abs(hold.imag) + _rk4_relative(p, dt)) + 2 * RESIDUAL + FLOOR


@register
class ForcedVibration(System):
    name = "forced_vibration"
    title = "Forced vibration: resonance curve and phase"
    section = "5.6"
    tags = ("vibration", "course", "resonance", "sweep")
    model_file = "vibration/oscillator.xml"
    Params = ForcedParams
    named_elements = ("mass", "x", "x_rate", "force", "applied_force", "spring")
    report_sweep = ("frequency_ratio", 0.1, 3.0, 30)
    notes = (
        "A force F0 sin(Omega t) (the motor actuator, its control prescribed per step) "
        "drives the mass from rest. The free part of the motion decays as "
        "e^{-zeta w_n t}; the steady amplitude and phase are fitted over the last "
        "window_periods forcing periods once that part is below 1e-9 of the steady "
        "amplitude, after t_s = ln(B/1e-9)/(zeta w_n), B = 1 + (r + zeta)/sqrt(1 - zeta^2) "
        "the largest starting transient: at zeta = 0.05 and r = 1 that is 68 s (68 "
        "natural periods); at zeta = 0.01 it is 340 s. The force is held constant over each "
        "step at its midpoint value, so the mass feels F0 sinc(Omega h/2) at the "
        "forcing frequency: the amplitude ratio is low by $(\\Omega h)^2/24$ (1.6e-4 at "
        "100 steps a period) and converges at order 2, the phase at RK4's order. "
        "`dynlab sweep forced_vibration --vary frequency_ratio=0.1:3:59` draws the "
        "resonance curve."
    )
    quantities = (
        Quantity(
            "amplitude_ratio",
            "1",
            "X k / F0, steady-state magnification",
            "relative",
            _forced_amplitude_tolerance,
            "zero-order hold (exactly; leading term $(\\Omega h)^2/24$) plus RK4's error "
            "under a held force ($h (hA)^4/120$ through the steady state), x2, plus "
            "twice the transient left",
        ),
        Quantity(
            "phase",
            "rad",
            "lag phi of x behind the force",
            "absolute",
            _forced_phase_tolerance,
            "RK4's error under a held force ($h (hA)^4/120$ through the steady state) "
            "and the hold's aliased harmonics (the midpoint hold's fundamental adds "
            "no phase), x2, plus twice the transient left",
        ),
    )
    convergence = Convergence("amplitude_ratio", factors=(2.0, 1.0, 0.5, 0.25), expected_order=2.0)
    overlays = (
        Ghost(
            "exact_ghost",
            role="marker",
            opacity=0.3,
            description="the closed-form response from rest: the steady state "
            "X sin(Omega t - phi) plus the decaying transient",
        ),
    )

    def analytic_qpos(self, p: ForcedParams, t: np.ndarray) -> np.ndarray:
        return theory.harmonic_response_from_rest(
            t, p.force_amplitude / p.stiffness, _wn(p), p.damping_ratio, p.frequency_ratio
        )[:, None]

    def check(self, p: ForcedParams) -> None:
        _check_harmonic(p)

    def edit(self, spec: mujoco.MjSpec, p: ForcedParams) -> None:
        _set_oscillator(spec, "x", "mass", p.mass, p.stiffness, p.damping_ratio)

    def timestep(self, p: ForcedParams) -> float:
        return _harmonic_timestep(p)

    def duration(self, p: ForcedParams) -> float:
        return _harmonic_duration(p)

    def controls(self, model: mujoco.MjModel, p: ForcedParams, nstep: int) -> np.ndarray:
        """F0 sin(Omega t) at each step's midpoint, held over the step."""
        midpoints = (np.arange(nstep) + 0.5) * model.opt.timestep
        force = p.force_amplitude * np.sin(_forcing(p) * midpoints)
        return force.reshape(1, nstep, 1)

    def measure(self, trajectories: list[Trajectory], p: ForcedParams) -> dict[str, float]:
        traj = trajectories[0]
        t = step_times(traj)
        omega = drive_frequency(traj)
        window = t >= t[-1] - p.window_periods * 2 * math.pi / omega - 1e-9
        response = phasor(t[window], traj.sensor("x")[window], omega)
        ratio = response / p.force_amplitude
        return {"amplitude_ratio": abs(ratio) * p.stiffness, "phase": _lag(ratio)}

    def predict(self, p: ForcedParams) -> dict[str, float]:
        return {
            "amplitude_ratio": theory.amplitude_ratio(p.frequency_ratio, p.damping_ratio),
            "phase": theory.phase_angle(p.frequency_ratio, p.damping_ratio),
        }


# ---- base excitation: isolation and instruments (5.7-5.8) -------------------------------


@dataclass(frozen=True)
class BaseParams:
    mass: float = _mass()
    stiffness: float = _stiffness()
    damping_ratio: float = param(
        0.1,
        unit="1",
        min=0.005,
        max=0.9,
        description="damping ratio zeta (> 0: a steady state exists)",
    )
    frequency_ratio: float = param(
        2.0, unit="1", min=0.05, max=10.0, description="base over natural frequency r = Omega/w_n"
    )
    base_amplitude: float = param(
        0.05,
        unit="m",
        min=1e-4,
        max=0.1,
        description="amplitude Y of the base motion Y sin(Omega t)",
    )
    window_periods: float = param(
        4.0, unit="1", min=1.0, max=50.0, description="forcing periods fitted after the transient"
    )


class _BaseExcited(System):
    """Shared by the base-excited labs: the heavy base driven by a prescribed force."""

    model_file = "vibration/base_excited.xml"
    named_elements = (
        "base",
        "base_x",
        "mass",
        "z",
        "center",
        "base_drive",
        "y",
        "y_rate",
        "z_rate",
        "x",
        "x_rate",
        "spring",
        "case",
    )

    def check(self, p: BaseParams) -> None:
        _check_harmonic(p)

    def edit(self, spec: mujoco.MjSpec, p: BaseParams) -> None:
        _set_oscillator(spec, "z", "mass", p.mass, p.stiffness, p.damping_ratio)
        spec.body("base").mass = BASE_MASS_RATIO * p.mass

    def timestep(self, p: BaseParams) -> float:
        return _harmonic_timestep(p)

    def duration(self, p: BaseParams) -> float:
        return _harmonic_duration(p)

    def initial_states(self, data: mujoco.MjData, p: BaseParams) -> Iterator[None]:
        # y = Y sin(Omega t) driven by a midpoint staircase of accelerations moves at
        # v_k = Y Omega cos(Omega t_k) / sinc(Omega h/2) (sum of sin over midpoints): start
        # there, so the base does not drift; the mass starts at rest relative to the base
        half = 0.5 * _forcing(p) * data.model.opt.timestep
        data.joint("base_x").qvel = p.base_amplitude * _forcing(p) * half / math.sin(half)
        data.joint("z").qvel = 0.0
        yield

    def controls(self, model: mujoco.MjModel, p: BaseParams, nstep: int) -> np.ndarray:
        """(M_b + m) y''(t) at each step's midpoint: the force that gives base and mass,
        moving together, the acceleration of Y sin(Omega t)."""
        midpoints = (np.arange(nstep) + 0.5) * model.opt.timestep
        omega = _forcing(p)
        total = (BASE_MASS_RATIO + 1) * p.mass
        force = -total * p.base_amplitude * omega**2 * np.sin(omega * midpoints)
        return force.reshape(1, nstep, 1)

    overlays = (
        Ghost(
            "exact_ghost",
            role="marker",
            opacity=0.3,
            description="the prescribed base motion and the closed-form relative "
            "motion from rest (steady state plus transient)",
        ),
    )

    def analytic_qpos(self, p: BaseParams, t: np.ndarray) -> np.ndarray:
        """(y, z): Y sin(Omega t) and the relative motion from rest, whose equation is the
        forced one with x_st = r^2 Y."""
        relative = theory.harmonic_response_from_rest(
            t, p.frequency_ratio**2 * p.base_amplitude, _wn(p), p.damping_ratio, p.frequency_ratio
        )
        return np.stack([p.base_amplitude * np.sin(_forcing(p) * t), relative], axis=1)

    def phasors(self, traj: Trajectory, p: BaseParams) -> dict[str, complex]:
        """Steady-state phasors of the base y, the mass x (absolute) and z = x - y."""
        t = step_times(traj)
        omega = drive_frequency(traj)
        window = t >= t[-1] - p.window_periods * 2 * math.pi / omega - 1e-9
        return {
            "y": phasor(t[window], traj.sensor("y")[window], omega),
            "x": phasor(t[window], traj.sensor("x")[window, 0], omega),
            "z": phasor(t[window], traj.sensor("z")[window], omega),
        }


def _base_tolerance(p: Any, dt: float, scale: float = 1.0) -> float:
    """RK4's error of the relative motion z, |dZ/Z| of :func:`rk4_forced_error` (the
    base's acceleration is the held input of z's equation, as M_b >> m), times ``scale``
    (how large Z is against the quantity), plus the hold's effect on the ratio
    (:func:`hold_error_base`, order (Omega h)^4: the staircase's sinc cancels between the
    base's and the mass's motions), x2, plus twice the transient left."""
    hold = abs(hold_error_base(_wn(p), p.damping_ratio, _forcing(p), dt))
    return SAFETY * (_rk4_relative(p, dt) + hold) * scale + 2 * RESIDUAL + FLOOR


@register
class VibrationIsolation(_BaseExcited):
    name = "vibration_isolation"
    title = "Vibration isolation: transmissibility of a shaken base"
    section = "5.7"
    tags = ("vibration", "course", "isolation", "sweep")
    Params = BaseParams
    report_sweep = ("frequency_ratio", 0.2, 4.0, 20)
    notes = (
        "The base moves as Y sin(Omega t) (a heavy body driven by a prescribed force); "
        "the mass rides on a spring and dashpot (the relative slide joint's own "
        "stiffness and damping, acting on z = x - y). The transmissibility X/Y is 1 at "
        "r = sqrt(2) for every damping ratio and below 1 (isolation) only above it, "
        "where more damping makes isolation worse. X and Y are both fitted from the "
        "simulation after the transient (as in forced_vibration), so the base's own "
        "small deviations (1e-4 from the reaction, the hold's sinc factor) cancel. "
        "`dynlab sweep vibration_isolation --vary frequency_ratio=0.1:4:79` draws the "
        "curve."
    )
    quantities = (
        Quantity(
            "transmissibility",
            "1",
            "X / Y, absolute motion of the mass over the base's",
            "relative",
            lambda p, dt: _base_tolerance(p, dt, _z_over_x(p)),
            "RK4's error of z under the held base acceleration and the hold's "
            "aliasing, x2, plus twice the transient left",
        ),
        Quantity(
            "phase",
            "rad",
            "lag of the mass's motion behind the base's",
            "absolute",
            lambda p, dt: _base_tolerance(p, dt, _z_over_x(p)),
            "RK4's error of z under the held base acceleration and the hold's "
            "aliasing, x2, plus twice the transient left",
        ),
    )
    convergence = Convergence("transmissibility", factors=(2.0, 1.0, 0.5, 0.25), expected_order=4.0)

    def measure(self, trajectories: list[Trajectory], p: BaseParams) -> dict[str, float]:
        ph = self.phasors(trajectories[0], p)
        ratio = ph["x"] / ph["y"]
        return {"transmissibility": abs(ratio), "phase": _lag(ratio)}

    def predict(self, p: BaseParams) -> dict[str, float]:
        return {
            "transmissibility": theory.transmissibility(p.frequency_ratio, p.damping_ratio),
            "phase": theory.transmissibility_phase(p.frequency_ratio, p.damping_ratio),
        }


@dataclass(frozen=True)
class SeismometerParams(BaseParams):
    damping_ratio: float = param(
        0.6, unit="1", min=0.005, max=0.9, description="damping ratio zeta of the instrument"
    )
    frequency_ratio: float = param(
        4.0,
        unit="1",
        min=0.05,
        max=10.0,
        description="measured over natural frequency r = Omega/w_n",
    )


@register
class Seismometer(_BaseExcited):
    name = "seismometer"
    title = "Seismometer: relative motion reproduces the base displacement above resonance"
    section = "5.8"
    tags = ("vibration", "course", "instrument", "sweep")
    Params = SeismometerParams
    report_sweep = ("frequency_ratio", 0.5, 10.0, 20)
    notes = (
        "A soft-sprung mass in a case fixed to the vibrating ground: well above its "
        "natural frequency the mass stays nearly still and the case moves past it, so "
        "the reading -z = y - x reproduces the ground displacement. Amplitude error "
        "r^2/sqrt((1 - r^2)^2 + (2 zeta r)^2) - 1 and a phase lead pi - phi that falls "
        "as 2 zeta / r; zeta about 0.6-0.7 flattens the amplitude error closest to the "
        "resonance."
    )
    quantities = (
        Quantity(
            "amplitude_error",
            "1",
            "Z/Y - 1: reading amplitude over the base's, minus 1",
            "absolute",
            lambda p, dt: _base_tolerance(
                p, dt, theory.seismometer_ratio(p.frequency_ratio, p.damping_ratio)
            ),
            "RK4's error of z under the held base acceleration and the hold's "
            "aliasing, x2, plus twice the transient left",
        ),
        Quantity(
            "phase_error",
            "rad",
            "lead of the reading -z over the base displacement",
            "absolute",
            lambda p, dt: _base_tolerance(p, dt),
            "RK4's error of z under the held base acceleration and the hold's "
            "aliasing, x2, plus twice the transient left",
        ),
    )
    convergence = Convergence("amplitude_error", factors=(2.0, 1.0, 0.5, 0.25), expected_order=4.0)

    def measure(self, trajectories: list[Trajectory], p: SeismometerParams) -> dict[str, float]:
        ph = self.phasors(trajectories[0], p)
        relative = ph["z"] / ph["y"]  # r^2 A e^{-i phi}; the reading is its negative
        return {"amplitude_error": abs(relative) - 1, "phase_error": math.pi - _lag(relative)}

    def predict(self, p: SeismometerParams) -> dict[str, float]:
        r, z = p.frequency_ratio, p.damping_ratio
        return {
            "amplitude_error": theory.seismometer_ratio(r, z) - 1,
            "phase_error": theory.seismometer_phase_lead(r, z),
        }


@dataclass(frozen=True)
class AccelerometerParams(BaseParams):
    damping_ratio: float = param(
        0.7, unit="1", min=0.005, max=0.9, description="damping ratio zeta of the instrument"
    )
    frequency_ratio: float = param(
        0.2,
        unit="1",
        min=0.05,
        max=10.0,
        description="measured over natural frequency r = Omega/w_n",
    )


@register
class Accelerometer(_BaseExcited):
    name = "accelerometer"
    title = "Accelerometer: relative motion proportional to base acceleration below resonance"
    section = "5.8"
    tags = ("vibration", "course", "instrument", "sweep")
    Params = AccelerometerParams
    report_sweep = ("frequency_ratio", 0.05, 1.0, 20)
    notes = (
        "A stiff-sprung mass in a case: well below its natural frequency the spring "
        "force k z must accelerate the mass with the case, so -w_n^2 z reads the case's "
        "acceleration. Amplitude error 1/sqrt((1 - r^2)^2 + (2 zeta r)^2) - 1 and a "
        "phase lag phi; near zeta = 0.7 the lag grows in proportion to the frequency "
        "(a pure time delay of about 2 zeta / w_n), so a waveform of many frequencies "
        "is delayed but not distorted."
    )
    quantities = (
        Quantity(
            "amplitude_error",
            "1",
            "reading -w_n^2 z over the base acceleration amplitude, minus 1",
            "absolute",
            lambda p, dt: _base_tolerance(
                p, dt, theory.accelerometer_ratio(p.frequency_ratio, p.damping_ratio)
            ),
            "RK4's error of z under the held base acceleration and the hold's "
            "aliasing, x2, plus twice the transient left",
        ),
        Quantity(
            "phase_error",
            "rad",
            "lag of the reading behind the base acceleration",
            "absolute",
            lambda p, dt: _base_tolerance(p, dt),
            "RK4's error of z under the held base acceleration and the hold's "
            "aliasing, x2, plus twice the transient left",
        ),
        Quantity(
            "time_delay",
            "s",
            "the lag as a time, phi / Omega",
            "relative",
            lambda p, dt: (
                _base_tolerance(p, dt)
                / theory.accelerometer_phase_lag(p.frequency_ratio, p.damping_ratio)
            ),
            "the phase's tolerance relative to the phase",
        ),
    )
    convergence = Convergence("amplitude_error", factors=(2.0, 1.0, 0.5, 0.25), expected_order=4.0)

    def measure(self, trajectories: list[Trajectory], p: AccelerometerParams) -> dict[str, float]:
        ph = self.phasors(trajectories[0], p)
        omega = drive_frequency(trajectories[0])
        # the base's acceleration phasor is -Omega^2 Y; the reading's -(k/m) Z (the
        # instrument's calibration: its spring over its mass)
        reading = (-(p.stiffness / p.mass) * ph["z"]) / (-(omega**2) * ph["y"])
        lag = _lag(reading)
        return {"amplitude_error": abs(reading) - 1, "phase_error": lag, "time_delay": lag / omega}

    def predict(self, p: AccelerometerParams) -> dict[str, float]:
        r, z = p.frequency_ratio, p.damping_ratio
        lag = theory.accelerometer_phase_lag(r, z)
        return {
            "amplitude_error": theory.accelerometer_ratio(r, z) - 1,
            "phase_error": lag,
            "time_delay": lag / _forcing(p),
        }


# ---- non-periodic forces (5.9) -----------------------------------------------------------


@dataclass(frozen=True)
class StepParams:
    mass: float = _mass()
    stiffness: float = _stiffness()
    damping_ratio: float = param(
        0.1,
        unit="1",
        min=0.0,
        max=0.9,
        description="damping ratio zeta (< 1: the response overshoots)",
    )
    force_amplitude: float = param(
        4.0, unit="N", min=1e-3, max=1e3, description="the force F0 switched on at t = 0"
    )


def _step_tolerances(p: StepParams, dt: float) -> dict[str, float]:
    w = _wn(p)
    x_st = p.force_amplitude / p.stiffness
    peak_time = theory.step_peak_time(w, p.damping_ratio)
    times = np.linspace(
        0, peak_time + 2 * math.pi / theory.damped_frequency(w, p.damping_ratio), 4001
    )
    whole = float(np.max(_rk4_step_error(p, dt, times))) / x_st
    ex, ev = rk4_response_error(np.array([peak_time]), -x_st, 0.0, w, p.damping_ratio, dt)
    # the peak is stationary: to first order its value moves by the error there, e(t_p);
    # x'' = -w^2 x_st overshoot there, so a velocity error dv moves it by dv/|x''|
    curvature = w**2 * x_st * theory.step_overshoot(p.damping_ratio)
    interp = 2 * HERMITE * (w * dt) ** 4
    return {
        "overshoot": SAFETY * float(abs(ex[0])) / x_st + interp + FLOOR,
        "peak_time": SAFETY * float(abs(ev[0])) / curvature / peak_time + interp / math.pi + FLOOR,
        "response_error": SAFETY * whole + FLOOR,
    }


@register
class StepResponse(System):
    name = "step_response"
    title = "Response to a suddenly applied constant force"
    section = "5.9"
    tags = ("vibration", "course", "transient")
    model_file = "vibration/oscillator.xml"
    Params = StepParams
    named_elements = ("mass", "x", "x_rate", "acceleration", "force", "spring")
    notes = (
        "A force F0 switched on at t = 0 (the motor actuator; a constant control is "
        "held exactly) on a mass at rest: Duhamel's integral gives "
        "x = (F0/k)(1 - e^{-zeta w t}(cos w_d t + zeta/sqrt(1 - zeta^2) sin w_d t)), "
        "twice the static deflection at the first peak when undamped, overshoot "
        "exp(-pi zeta/sqrt(1 - zeta^2)) at t = pi/w_d."
    )
    quantities = (
        Quantity(
            "overshoot",
            "1",
            "(x_max - F0/k) / (F0/k) at the first maximum",
            "absolute",
            lambda p, dt: _step_tolerances(p, dt)["overshoot"],
            "RK4's leading-order error at the peak time, x2, plus the Hermite peak error",
        ),
        Quantity(
            "peak_time",
            "s",
            "time of the first maximum",
            "relative",
            lambda p, dt: _step_tolerances(p, dt)["peak_time"],
            "RK4's velocity error at the peak over the curvature there, x2, plus the "
            "Hermite crossing error",
        ),
        Quantity(
            "response_error",
            "1",
            "max |x - x_exact(t)| / (F0/k)",
            "absolute",
            lambda p, dt: _step_tolerances(p, dt)["response_error"],
            "RK4's leading-order error $(t h^4/120) A^5 e^{tA} s_0$, its maximum, x2",
            presented=lambda p, curve: _step_response_gap(p, *curve),
        ),
    )
    convergence = Convergence("overshoot", factors=(2.0, 1.0, 0.5, 0.25), expected_order=4.0)
    overlays = (
        Ghost(
            "exact_ghost", role="marker", opacity=0.3, description="the closed-form step response"
        ),
    )

    def analytic_qpos(self, p: StepParams, t: np.ndarray) -> np.ndarray:
        return theory.step_response(t, p.force_amplitude, p.stiffness, _wn(p), p.damping_ratio)[
            :, None
        ]

    def edit(self, spec: mujoco.MjSpec, p: StepParams) -> None:
        _set_oscillator(spec, "x", "mass", p.mass, p.stiffness, p.damping_ratio)

    def timestep(self, p: StepParams) -> float:
        return _period(p) / STEPS_PER_PERIOD

    def duration(self, p: StepParams) -> float:
        wd = theory.damped_frequency(_wn(p), p.damping_ratio)
        return theory.step_peak_time(_wn(p), p.damping_ratio) + 2 * math.pi / wd

    def controls(self, model: mujoco.MjModel, p: StepParams, nstep: int) -> np.ndarray:
        return np.full((1, nstep, 1), p.force_amplitude)

    def measure(self, trajectories: list[Trajectory], p: StepParams) -> dict[str, float]:
        traj = trajectories[0]
        t, x, v = step_times(traj), traj.sensor("x"), traj.sensor("x_rate")
        times, peaks = maxima(t, x, v, traj.sensor("acceleration")[:, 0])
        x_st = p.force_amplitude / p.stiffness
        return {
            "overshoot": float(peaks[0]) / x_st - 1,
            "peak_time": float(times[0]),
            "response_error": (t, x),  # presented as the largest gap to the closed form
        }

    def predict(self, p: StepParams) -> dict[str, float]:
        return {
            "overshoot": theory.step_overshoot(p.damping_ratio),
            "peak_time": theory.step_peak_time(_wn(p), p.damping_ratio),
            "response_error": 0.0,
        }

    def time_history(self, trajectories: list[Trajectory], p: StepParams) -> dict:
        traj = trajectories[0]
        exact = theory.step_response(
            step_times(traj), p.force_amplitude, p.stiffness, _wn(p), p.damping_ratio
        )
        return {
            "x": {"time": traj.time, "simulated": traj.sensor("x"), "predicted": exact, "unit": "m"}
        }


def _pulse_steps(duration: float, period: float) -> tuple[int, float]:
    """Steps in the pulse and the timestep: at most period/100, at least 4 steps a pulse,
    the pulse an exact number of steps so that the held control switches off on time."""
    steps = max(4, math.ceil(duration / (period / STEPS_PER_PERIOD) - 1e-9))
    return steps, duration / steps


def _pulse_controls(model: mujoco.MjModel, force: float, pulse: float, nstep: int) -> np.ndarray:
    steps = round(pulse / model.opt.timestep)
    u = np.zeros((1, nstep, 1))
    u[0, :steps, 0] = force
    return u


@dataclass(frozen=True)
class PulseParams:
    mass: float = _mass()
    stiffness: float = _stiffness()
    damping_ratio: float = param(0.0, unit="1", min=0.0, max=0.5, description="damping ratio")
    force_amplitude: float = param(
        4.0, unit="N", min=1e-3, max=1e3, description="the pulse's force F0"
    )
    pulse_ratio: float = param(
        0.3, unit="1", min=0.02, max=3.0, description="pulse length over the natural period, t1/T"
    )


def _pulse_length(p: PulseParams) -> float:
    return p.pulse_ratio * _period(p)


def _pulse_tolerances(p: PulseParams, dt: float) -> dict[str, float]:
    """The pulse is a step at 0 minus a step at t1 (exact: t1 is a whole number of steps
    and RK4 is linear), so RK4's error is bounded by |e_step(t)| + |e_step(t - t1)|."""
    x_st = p.force_amplitude / p.stiffness
    t1 = _pulse_length(p)
    times = np.linspace(0, t1 + _period(p), 4001)
    bound = _rk4_step_error(p, dt, times) + np.where(
        times > t1, _rk4_step_error(p, dt, np.maximum(times - t1, 0)), 0.0
    )
    whole = float(np.max(bound)) / x_st
    return {
        "peak_ratio": SAFETY * whole + 2 * HERMITE * (_wn(p) * dt) ** 4 + FLOOR,
        "response_error": SAFETY * whole + FLOOR,
    }


@register
class RectangularPulse(System):
    name = "rectangular_pulse"
    title = "Rectangular pulse and the shock spectrum (Duhamel's integral)"
    section = "5.9"
    tags = ("vibration", "course", "transient", "shock", "sweep")
    model_file = "vibration/oscillator.xml"
    Params = PulseParams
    named_elements = ("mass", "x", "x_rate", "acceleration", "force", "spring")
    report_sweep = ("pulse_ratio", 0.02, 2.0, 34)
    notes = (
        "A force F0 for 0 < t < t1 (the motor actuator; the pulse spans a whole number "
        "of steps, so the held control reproduces it exactly). By Duhamel's integral "
        "the response is the step response minus the step response delayed by t1. The "
        "largest displacement over F0/k against t1/T is the shock spectrum: "
        "2 sin(pi t1/T) for short pulses (the peak comes after the pulse), 2 for "
        "t1 >= T/2 when undamped. `dynlab sweep rectangular_pulse --vary "
        "pulse_ratio=0.02:2:50` draws it."
    )
    quantities = (
        Quantity(
            "peak_ratio",
            "1",
            "max x / (F0/k): the shock spectrum at t1/T",
            "absolute",
            lambda p, dt: _pulse_tolerances(p, dt)["peak_ratio"],
            "RK4's leading-order error of the two steps, x2, plus the Hermite peak error",
        ),
        Quantity(
            "response_error",
            "1",
            "max |x - x_Duhamel(t)| / (F0/k)",
            "absolute",
            lambda p, dt: _pulse_tolerances(p, dt)["response_error"],
            "RK4's leading-order error of the two steps, x2",
            presented=lambda p, curve: _pulse_response_gap(p, *curve),
        ),
    )
    convergence = Convergence("peak_ratio", factors=(2.0, 1.0, 0.5, 0.25), expected_order=4.0)
    overlays = (
        Ghost(
            "exact_ghost",
            role="marker",
            opacity=0.3,
            description="Duhamel's closed-form pulse response",
        ),
    )

    def analytic_qpos(self, p: PulseParams, t: np.ndarray) -> np.ndarray:
        return self._exact(t, p)[:, None]

    def edit(self, spec: mujoco.MjSpec, p: PulseParams) -> None:
        _set_oscillator(spec, "x", "mass", p.mass, p.stiffness, p.damping_ratio)

    def timestep(self, p: PulseParams) -> float:
        return _pulse_steps(_pulse_length(p), _period(p))[1]

    def duration(self, p: PulseParams) -> float:
        return _pulse_length(p) + _period(p)

    def controls(self, model: mujoco.MjModel, p: PulseParams, nstep: int) -> np.ndarray:
        return _pulse_controls(model, p.force_amplitude, _pulse_length(p), nstep)

    def _exact(self, t: np.ndarray, p: PulseParams) -> np.ndarray:
        return theory.rectangular_pulse_response(
            t, p.force_amplitude, _pulse_length(p), p.stiffness, _wn(p), p.damping_ratio
        )

    def measure(self, trajectories: list[Trajectory], p: PulseParams) -> dict[str, float]:
        traj = trajectories[0]
        t, x, v = step_times(traj), traj.sensor("x"), traj.sensor("x_rate")
        _, peaks = maxima(t, x, v, traj.sensor("acceleration")[:, 0])
        x_st = p.force_amplitude / p.stiffness
        return {
            "peak_ratio": float(np.max(peaks)) / x_st,
            "response_error": (t, x),  # presented as the largest gap to the closed form
        }

    def predict(self, p: PulseParams) -> dict[str, float]:
        return {
            "peak_ratio": theory.shock_spectrum(p.pulse_ratio, p.damping_ratio),
            "response_error": 0.0,
        }

    def time_history(self, trajectories: list[Trajectory], p: PulseParams) -> dict:
        traj = trajectories[0]
        return {
            "x": {
                "time": traj.time,
                "simulated": traj.sensor("x"),
                "predicted": self._exact(traj.time, p),
                "unit": "m",
            }
        }


@dataclass(frozen=True)
class ImpulseParams:
    mass: float = _mass()
    stiffness: float = _stiffness()
    damping_ratio: float = param(0.1, unit="1", min=0.0, max=0.9, description="damping ratio")
    impulse: float = param(
        0.5, unit="N s", min=1e-4, max=100.0, description="impulse I of the blow"
    )
    pulse_ratio: float = param(
        0.01,
        unit="1",
        min=0.001,
        max=0.1,
        description="the blow's length over the natural period, tau/T "
        "(the textbook's impulse is the limit tau -> 0)",
    )


def _impulse_peak_exact(p: ImpulseParams) -> float:
    """The peak of the response to the rectangular pulse of length tau and impulse I,
    from the closed form (5.9), on a fine grid refined by the grid's parabola."""
    tau = p.pulse_ratio * _period(p)
    t_p, _ = theory.impulse_peak(p.impulse, p.mass, _wn(p), p.damping_ratio)
    times = np.linspace(0.5 * t_p, 1.5 * t_p + tau, 20001)
    x = theory.rectangular_pulse_response(
        times, p.impulse / tau, tau, p.stiffness, _wn(p), p.damping_ratio
    )
    k = int(np.argmax(x))
    a, b, c = x[k - 1], x[k], x[k + 1]
    return float(b + 0.125 * (a - c) ** 2 / (2 * b - a - c))


def _impulse_tolerance(p: ImpulseParams, dt: float) -> float:
    """The finite blow (the closed-form pulse peak against the impulse's, x2; it goes as
    tau^2: the response to a pulse is the impulse response delayed by tau/2 to first
    order, and a delay leaves the peak unchanged) plus RK4's error of the free motion
    after it, x2, and the Hermite peak error."""
    _, peak = theory.impulse_peak(p.impulse, p.mass, _wn(p), p.damping_ratio)
    blow = abs(_impulse_peak_exact(p) - peak) / peak
    times = np.linspace(0, 2 * _period(p), 2001)
    ex, _ = rk4_response_error(times, 0.0, p.impulse / p.mass, _wn(p), p.damping_ratio, dt)
    rk4 = float(np.max(np.abs(ex))) / peak
    return SAFETY * (blow + rk4) + 2 * HERMITE * (_wn(p) * dt) ** 4 + FLOOR


@register
class ImpulseResponse(System):
    name = "impulse_response"
    title = "Response to an impulse (a short blow)"
    section = "5.9"
    tags = ("vibration", "course", "transient", "impulse")
    model_file = "vibration/oscillator.xml"
    Params = ImpulseParams
    named_elements = ("mass", "x", "x_rate", "acceleration", "force", "spring")
    notes = (
        "A blow of impulse I on a mass at rest starts a free vibration with x'(0) = I/m: "
        "x = (I/(m w_d)) e^{-zeta w t} sin(w_d t). The blow here is a rectangular force "
        "I/tau for a short tau (the motor actuator, tau a whole number of steps); the "
        "peak differs from the impulse's by a relative (w tau)^2/24 when undamped (the "
        "pulse acts like the impulse delayed by tau/2, which moves the peak in time "
        "but not in height), so the convergence study shrinks tau and shows order 2."
    )
    quantities = (
        Quantity(
            "peak_ratio",
            "1",
            "x_max m w_n / I",
            "relative",
            _impulse_tolerance,
            "the finite blow's effect from the closed-form pulse response, plus RK4's "
            "error of the free motion, x2, plus the Hermite peak error",
            presented=lambda p, peak: peak * p.mass * _wn(p) / p.impulse,
        ),
    )
    convergence = Convergence(
        "peak_ratio", factors=(4.0, 2.0, 1.0, 0.5), expected_order=2.0, parameter="pulse_ratio"
    )
    overlays = (
        Ghost(
            "impulse_ghost",
            role="marker",
            opacity=0.3,
            description="the ideal impulse's response (I/(m w_d)) e^{-zeta w t} sin(w_d t)",
        ),
    )

    def analytic_qpos(self, p: ImpulseParams, t: np.ndarray) -> np.ndarray:
        return theory.impulse_response(t, p.impulse, p.mass, _wn(p), p.damping_ratio)[:, None]

    def edit(self, spec: mujoco.MjSpec, p: ImpulseParams) -> None:
        _set_oscillator(spec, "x", "mass", p.mass, p.stiffness, p.damping_ratio)

    def timestep(self, p: ImpulseParams) -> float:
        return _pulse_steps(p.pulse_ratio * _period(p), _period(p))[1]

    def duration(self, p: ImpulseParams) -> float:
        t_p, _ = theory.impulse_peak(p.impulse, p.mass, _wn(p), p.damping_ratio)
        return p.pulse_ratio * _period(p) + t_p + 0.25 * _period(p)

    def controls(self, model: mujoco.MjModel, p: ImpulseParams, nstep: int) -> np.ndarray:
        tau = p.pulse_ratio * _period(p)
        return _pulse_controls(model, p.impulse / tau, tau, nstep)

    def measure(self, trajectories: list[Trajectory], p: ImpulseParams) -> dict[str, float]:
        traj = trajectories[0]
        t, x, v = step_times(traj), traj.sensor("x"), traj.sensor("x_rate")
        _, peaks = maxima(t, x, v, traj.sensor("acceleration")[:, 0])
        return {"peak_ratio": float(peaks[0])}  # x_max [m], presented as x_max m w_n / I

    def predict(self, p: ImpulseParams) -> dict[str, float]:
        _, peak = theory.impulse_peak(p.impulse, p.mass, _wn(p), p.damping_ratio)
        return {"peak_ratio": peak * p.mass * _wn(p) / p.impulse}
