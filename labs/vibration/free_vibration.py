"""Free vibration of a damped mass and spring (Housner & Hudson 5.4-5.5): the declaration of
``free_vibration``; the family's shared helpers are in ``labs.vibration.common``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import vibration as theory
from labs.engine import measure
from labs.engine.overlays import Ghost
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import FLOOR, SAFETY, run_scale
from labs.vibration.common import (
    HERMITE,
    STEPS_PER_PERIOD,
    AccuracyStep,
    _mass,
    _period,
    _set_oscillator,
    _stiffness,
    _wn,
    interval_accelerations,
    maxima,
    peak_reading_error,
    rk4_response_error,
)

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory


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


@dataclass(frozen=True)
class FreeParams:
    mass: float = _mass()
    stiffness: float = _stiffness()
    damping_ratio: float = param(
        0.05, unit="1", min=0.0, max=0.5, description="damping ratio $\\zeta = c / (2 \\sqrt{k m})$"
    )
    initial_displacement: float = param(
        0.1, unit="m", min=1e-4, max=1.0, description="$x(0)$, from the spring's rest length"
    )
    initial_velocity: float = param(
        0.0, unit="m/s", min=-10.0, max=10.0, description="$\\dot x(0)$"
    )
    periods: float = param(
        6.0,
        unit="1",
        min=2.0,
        max=50.0,
        description="damped periods simulated",
        state=True,
        run_length=True,
    )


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


def rk4_natural_error(natural: float, damping_ratio: float, timestep: float) -> tuple[float, float]:
    """RK4's signed relative error of w_n as the lab measures it, through order h^5, and the
    size of the order-h^6 term it leaves out: (e4 + e5, |e6|), dimensionless.

    The lab reads w_n = w_d sqrt(1 + (delta/2 pi)^2) (5.4-5.5) from the fitted w_d and the
    log decrement delta = 2 pi sigma/w_d, so d ln w_n = d ln w_d + delta/(4 pi^2 +
    delta^2) d delta = (w_d dw_d + sigma dsigma)/w_n^2 = Re(e conj(lambda))/|lambda|^2,
    with e = lambda_h - lambda RK4's shift of the root lambda = w_n e^{i theta}, theta =
    acos(-zeta). From ln T4(z) = z - z^5/120 + z^6/144 - z^7/336 + ... (z = h lambda):
    e4 = -(w h)^4 cos(4 theta)/120, e5 = (w h)^5 cos(5 theta)/144, e6 = -(w h)^6
    cos(6 theta)/336. The w_d and delta terms cancel in e4 at zeta = cos(3 pi/8) = 0.383
    (seeded points at zeta 0.41 read 3e-8 against 5e-6, a tolerance from the terms'
    magnitudes); there e5 is the error (3.1e-7 of a measured 3.2e-7 at w h = 0.137), and
    where e4 + e5 cancel (zeta 0.4035 at its step, w h = 0.126) |e6| = 9.5e-9 keeps the
    estimate from collapsing below the error (1.4e-8 there, tolerance 1.4e-7)."""
    theta = math.acos(-damping_ratio)
    wh = natural * timestep
    e4 = -(wh**4) * math.cos(4 * theta) / 120
    e5 = wh**5 * math.cos(5 * theta) / 144
    e6 = -(wh**6) * math.cos(6 * theta) / 336
    return e4 + e5, abs(e6)


def fit_weight(crossings: int) -> float:
    """The most a least-squares slope of t_k against k moves per unit bound E on each
    t_k's error: sum |k - kbar| / sum (k - kbar)^2 <= 3 n/(n^2 - 1) over n points
    (3/n when n is odd), so a fitted half period is off by at most that times E."""
    n = max(2, crossings)
    return 3 * n / (n * n - 1)


def _free_crossings(p: FreeParams) -> int:
    """The fewest zero crossings in the run: one every half damped period."""
    return math.floor(2 * p.periods * run_scale(p) + 1e-9)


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
    # crossing times carry the cubic interpolant's error over the slope w A: (w h)^4/384
    # / w, relative to a half period pi / w_d; peaks carry the quintic reading's error
    # relative to their amplitude, twice in a log ratio
    crossing = interp / math.pi
    reading = peak_reading_error(w, p.damping_ratio, dt)
    decrement = SAFETY * (_free_decrement_error(p, dt) + 2 * reading) + FLOOR
    delta = theory.log_decrement(p.damping_ratio)
    zeta_per_delta = 4 * math.pi**2 / (4 * math.pi**2 + delta**2) ** 1.5
    combined, next_order = rk4_natural_error(w, p.damping_ratio, dt)
    times = np.linspace(0, p.periods * run_scale(p) * 2 * math.pi / wd, 4001)
    ex, _ = rk4_response_error(
        times, p.initial_displacement, p.initial_velocity, w, p.damping_ratio, dt
    )
    return {
        "damped_frequency": SAFETY * abs(wd_h - wd) / wd + crossing + FLOOR,
        # w_n = w_d sqrt(1 + (delta/2 pi)^2): RK4's signed errors of w_d and delta
        # combined (they cancel in part), the crossings' reading through the fit over the
        # run's crossings (damped_frequency keeps one crossing's: it sets the default
        # step) and the peaks' (through d ln w_n / d delta = delta/(4 pi^2 + delta^2))
        "natural_frequency": SAFETY * (abs(combined) + next_order)
        + crossing * fit_weight(_free_crossings(p))
        + delta / (4 * math.pi**2 + delta**2) * SAFETY * 2 * reading
        + FLOOR,
        "log_decrement": decrement,
        "damping_ratio": zeta_per_delta * decrement,
        "response_error": SAFETY * float(np.max(np.abs(ex))) / _free_amplitude(p) + FLOOR,
    }


def _free_tol(name: str):
    return lambda p, dt: _free_tolerances(p, dt)[name]


@register
class FreeVibration(AccuracyStep, System):
    name = "free_vibration"
    title = "Free vibration of a damped mass and spring"
    section = "5.4-5.5"
    run_covers = "periods damped periods, over which the decrement and the frequency are fitted"
    tags = ("vibration", "course", "damping")
    model_file = "vibration/oscillator.xml"
    Params = FreeParams
    named_elements = ("mass", "x", "x_rate", "acceleration", "center", "spring", "force")
    notes = (
        "A mass on a spring (the slide joint's stiffness) and a viscous dashpot (its "
        "damping) released from $x_0$, $v_0$. The damped frequency comes from the zero "
        "crossings, the logarithmic decrement from the maxima (velocity crossings), "
        "the natural frequency and damping ratio from the two. RK4 keeps a damping "
        "ratio to about $(\\omega_n h)^4/120$; the first-order integrators do not: at "
        "$h = T/100$ Euler lowers $\\zeta = 0.05$ by 0.17 % and the discrete integrator adds about "
        "$\\omega_n h/2 = 0.031$ to it (+62 %), so the vibration labs use RK4."
    )
    quantities = (
        Quantity(
            "damped_frequency",
            "rad/s",
            "$\\omega_d = 2 \\pi / T_d$ from the zero crossings",
            "relative",
            _free_tol("damped_frequency"),
            "RK4's effective $\\omega_d$ ($\\ln T_4(h \\lambda)/h$) against the exact one, x5, "
            "plus "
            "the Hermite crossing error $(\\omega h)^4/(384 \\pi)$",
        ),
        Quantity(
            "natural_frequency",
            "rad/s",
            "$\\omega_n = \\omega_d \\sqrt{1 + (\\delta/2 \\pi)^2}$",
            "relative",
            _free_tol("natural_frequency"),
            "RK4's signed errors of $\\omega_d$ and $\\delta$ combined through "
            "$d \\ln \\omega_n = d \\ln \\omega_d + \\delta/(4 \\pi^2 + \\delta^2) d \\delta$ "
            "(they cancel in part: $-(\\omega h)^4 \\cos 4\\theta/120 + (\\omega h)^5 "
            "\\cos 5\\theta/144$, $\\theta = \\arccos(-\\zeta)$) plus the size of the next "
            "term $(\\omega h)^6 \\cos 6\\theta/336$, x5, plus the Hermite crossing error "
            "$(\\omega h)^4/(384 \\pi)$ through the least-squares fit over the run's $n$ "
            "crossings ($3 n/(n^2 - 1)$ of it) and the peak reading's through $\\delta$",
            presented=lambda p, raw: (
                raw[0] / math.sqrt(1 - theory.damping_ratio_from_decrement(raw[1]) ** 2)
            ),
        ),
        Quantity(
            "log_decrement",
            "1",
            "$\\delta = \\ln(x_n / x_{n+1})$, least squares over the maxima",
            "absolute",
            _free_tol("log_decrement"),
            "RK4's effective decrement against $2 \\pi \\zeta/\\sqrt{1 - \\zeta^2}$ plus "
            "twice the quintic peak reading's error, x5",
        ),
        Quantity(
            "damping_ratio",
            "1",
            "$\\zeta = \\delta / \\sqrt{4 \\pi^2 + \\delta^2}$",
            "absolute",
            _free_tol("damping_ratio"),
            "the decrement's tolerance times $d\\zeta/d\\delta$",
            presented=lambda p, decrement: theory.damping_ratio_from_decrement(decrement),
        ),
        Quantity(
            "response_error",
            "1",
            "$\\max |x - x_{exact}(t)|$ / initial amplitude, $x_{exact}$ the closed form",
            "absolute",
            _free_tol("response_error"),
            "RK4's leading-order error $(t h^4/120) A^5 e^{tA} s_0$, its maximum, x5",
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

    def reference_step(self, p: FreeParams) -> float:
        # T/100; the default step is where the damped frequency's estimate meets 1e-6
        return _period(p) / STEPS_PER_PERIOD

    def duration(self, p: FreeParams) -> float:
        return p.periods * 2 * math.pi / _free_wd(p)

    def initial_states(self, data: mujoco.MjData, p: FreeParams) -> Iterator[None]:
        data.joint("x").qpos = p.initial_displacement
        data.joint("x").qvel = p.initial_velocity
        yield

    def measure(self, trajectories: list[Trajectory], p: FreeParams) -> dict[str, float]:
        traj = trajectories[0]
        t, x, v = traj.time, traj.sensor("x"), traj.sensor("x_rate")
        a, a_end = interval_accelerations(traj)
        period = measure.period(measure.crossings(t, x, v), per_crossing=0.5)
        wd = 2 * math.pi / period
        _, peaks = maxima(t, x, v, a, a_end)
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
            traj.time, p.initial_displacement, p.initial_velocity, _wn(p), p.damping_ratio
        )
        return {
            "x": {"time": traj.time, "simulated": traj.sensor("x"), "predicted": exact, "unit": "m"}
        }
