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
from labs.engine.tolerance import FLOOR, SAFETY
from labs.vibration.common import (
    HERMITE,
    _mass,
    _period,
    _pulse_controls,
    _pulse_steps,
    _rk4_step_error,
    _set_oscillator,
    _stiffness,
    _wn,
    maxima,
    step_times,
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
        "A force $F_0$ for $0 < t < t_1$ (the motor actuator; the pulse spans a whole number "
        "of steps, so the held control reproduces it exactly). By Duhamel's integral "
        "the response is the step response minus the step response delayed by $t_1$. "
        "The largest displacement over $F_0/k$ against $t_1/T$ is the shock spectrum: "
        "$2 \\sin(\\pi t_1/T)$ for short pulses (the peak comes after the pulse), 2 for "
        "$t_1 \\ge T/2$ when undamped. `dynlab sweep rectangular_pulse --vary "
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
