"""Rectangular pulse and the shock spectrum (Duhamel's integral) (Housner & Hudson 5.9): the
declaration of ``rectangular_pulse``; the family's shared helpers are in
``labs.vibration.common``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from analytic import vibration as theory
from labs.engine.overlays import Ghost
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import FLOOR, SAFETY, run_duration
from labs.vibration.common import (
    COARSEST_REFERENCE,
    STEPS_PER_PERIOD,
    PeakStudy,
    _mass,
    _period,
    _pulse_controls,
    _pulse_steps,
    _set_oscillator,
    _stiffness,
    _wn,
    interval_accelerations,
    maxima,
    peak_reading_error,
    rk4_free_error,
    rk4_response_error,
)

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory


def _pulse_response_gap(p: Any, t: np.ndarray, x: np.ndarray) -> float:
    """max |x - x_exact(t)| / (F0/k): the sampled pulse response against the closed form."""
    exact = theory.rectangular_pulse_response(
        t, p.force_amplitude, _pulse_length(p), p.stiffness, _wn(p), p.damping_ratio
    )
    return float(np.max(np.abs(x - exact))) / (p.force_amplitude / p.stiffness)


@dataclass(frozen=True)
class PulseParams:
    mass: float = _mass()
    stiffness: float = _stiffness()
    damping_ratio: float = param(0.0, unit="1", min=0.0, max=0.5, description="damping ratio")
    force_amplitude: float = param(
        4.0, unit="N", min=1e-3, max=1e3, description="the pulse's force $F_0$"
    )
    pulse_ratio: float = param(
        0.3,
        unit="1",
        min=0.02,
        max=3.0,
        description="pulse length over the natural period, $t_1/T$",
    )


def _pulse_length(p: PulseParams) -> float:
    return p.pulse_ratio * _period(p)


def _pulse_rk4_error(
    p: PulseParams, dt: float, times: np.ndarray, exact: bool = False
) -> np.ndarray:
    """RK4's displacement error of the pulse response (m), signed: the pulse is a step F0
    at 0 minus a step F0 at t1, t1 a whole number of steps, and RK4 is linear, so e(t) =
    e_step(t) - e_step(t - t1) for t > t1 (e_step the free vibration about x_st from
    (-x_st, 0): to leading order, :func:`rk4_response_error`, or with ``exact`` to every
    order in h, :func:`rk4_free_error`). Short pulses cancel most of it: adding the two as
    magnitudes was 276x the peak's error at t1/T = 0.023."""
    x_st = p.force_amplitude / p.stiffness
    wn, t1 = _wn(p), _pulse_length(p)
    error_of = rk4_free_error if exact else rk4_response_error

    def step(t: np.ndarray) -> np.ndarray:
        return error_of(t, -x_st, 0.0, wn, p.damping_ratio, dt)[0]

    return step(times) - np.where(times > t1, step(np.maximum(times - t1, 0.0)), 0.0)


def _pulse_tolerances(p: PulseParams, dt: float) -> dict[str, float]:
    """SAFETY x RK4's error over F0/k: for the response, its largest size over the run
    (leading order, :func:`_pulse_rk4_error`); for the peak, its size at the closed form's
    peaks to every order in h (a peak's value moves by the error there, to first order:
    dx/dt = 0; undamped, a peak inside the pulse has no h^4 error, and its h^5 error was
    2e-6 where the leading order said 2e-10), taken over every local maximum within the
    response's error of the largest (the run may pick either), plus the quintic reading's
    error of the peak's distance D from its equilibrium (x_st inside the pulse, 0 after)."""
    x_st = p.force_amplitude / p.stiffness
    t1 = _pulse_length(p)
    times = np.linspace(0, run_duration(p), 8001)  # the run's length, a --duration's
    exact = theory.rectangular_pulse_response(
        times, p.force_amplitude, t1, p.stiffness, _wn(p), p.damping_ratio
    )
    error = _pulse_rk4_error(p, dt, times)
    whole = float(np.max(np.abs(error)))
    inner = np.flatnonzero((exact[1:-1] >= exact[:-2]) & (exact[1:-1] >= exact[2:])) + 1
    tops = np.append(inner, len(times) - 1)
    near = tops[exact[tops] >= np.max(exact) - SAFETY * whole]
    reading = peak_reading_error(_wn(p), p.damping_ratio, dt)
    # the peak between grid points: the parabola through three samples (its time error
    # (T/8000)^3 moves e by far less than e itself)
    peak_error = 0.0
    for k in near:
        if 0 < k < len(times) - 1:
            a, b, c = exact[k - 1], exact[k], exact[k + 1]
            shift = 0.5 * (a - c) / (a - 2 * b + c) if a - 2 * b + c != 0 else 0.0
            at = np.array([times[k] + shift * (times[1] - times[0])])
        else:
            at = times[k : k + 1]
        distance = abs(exact[k] - (x_st if at[0] < t1 else 0.0))
        rk4 = float(abs(_pulse_rk4_error(p, dt, at, exact=True)[0]))
        peak_error = max(peak_error, rk4 + reading * distance)
    return {
        "peak_ratio": SAFETY * peak_error / x_st + FLOOR,
        "response_error": SAFETY * whole / x_st + FLOOR,
    }


@register
class RectangularPulse(PeakStudy, System):
    name = "rectangular_pulse"
    title = "Rectangular pulse and the shock spectrum (Duhamel's integral)"
    section = "5.9"
    run_covers = "the pulse and one natural period after it"
    tags = ("vibration", "course", "transient", "shock", "sweep")
    model_file = "vibration/oscillator.xml"
    Params = PulseParams
    named_elements = ("mass", "x", "x_rate", "acceleration", "force", "spring")
    report_sweep = ("pulse_ratio", 0.02, 2.0, 34)
    notes = (
        "A force $F_0$ for $0 < t < t_1$ (the motor actuator; the pulse spans a whole number "
        "of steps, so the held control reproduces it exactly). By Duhamel's integral "
        "the response is the step response minus the step response delayed by $t_1$. "
        "The largest displacement over $F_0/k$ against $t_1/T$ is the shock spectrum: "
        "$2 \\sin(\\pi t_1/T)$ for short pulses (the peak comes after the pulse), 2 for "
        "$t_1 \\ge T/2$ when undamped. The command dynlab sweep rectangular_pulse "
        "--vary pulse_ratio=0.02:2:50 draws it."
    )
    quantities = (
        Quantity(
            "peak_ratio",
            "1",
            "$\\max x / (F_0/k)$: the shock spectrum at $t_1/T$",
            "absolute",
            lambda p, dt: _pulse_tolerances(p, dt)["peak_ratio"],
            "$5 |e(t^*)|/x_{st}$, RK4's signed error of the two steps at the peaks $t^*$ "
            "(its map $T_4(h A)^n$, every order in h), plus the quintic peak reading's, x5",
        ),
        Quantity(
            "response_error",
            "1",
            "$\\max |x - x_{Duhamel}(t)| / (F_0/k)$",
            "absolute",
            lambda p, dt: _pulse_tolerances(p, dt)["response_error"],
            "$5 \\max_t |e(t)|/x_{st}$, RK4's signed error of the two steps",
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
        # the pulse in an even number of steps: the study's 2x rung (its step twice this)
        # must end the pulse on a step boundary too; with an odd number (t1/T = 0.107 and
        # 0.25 at zeta 0.2, 11 and 25 steps) that rung ended it half a step off and read
        # 0.05 and 0.034 off the shock spectrum
        return _pulse_steps(_pulse_length(p), _period(p), multiple=2)[1]

    def step_grid(self, p: PulseParams) -> tuple[float, int]:
        return _pulse_length(p), 1  # a run needs the pulse in whole steps only

    error_model_reason = (
        "the peak's error model, RK4's map to every order in h, is checked up to T/25 "
        "(w h = 0.25): tolerance/error 5.0-5.7 at 2x and 4x the default step (pulse_ratio "
        "0.02-2, zeta 0-0.5; the leading order it replaced had fallen to 0.6-0.85 at 4.5x)"
    )

    def error_model_steps(self, p: PulseParams) -> tuple[float, float]:
        return 0.0, COARSEST_REFERENCE * _period(p) / STEPS_PER_PERIOD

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
        t, x, v = traj.time, traj.sensor("x"), traj.sensor("x_rate")
        _, peaks = maxima(t, x, v, *interval_accelerations(traj))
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
