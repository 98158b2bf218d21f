"""Response to a suddenly applied constant force (Housner & Hudson 5.9): the declaration of
``step_response``; the family's shared helpers are in ``labs.vibration.common``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from analytic import vibration as theory
from labs.engine.overlays import Ghost
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import FLOOR, SAFETY
from labs.vibration.common import (
    HERMITE,
    STEPS_PER_PERIOD,
    AccuracyStep,
    PeakStudy,
    _mass,
    _period,
    _rk4_step_error,
    _set_oscillator,
    _stiffness,
    _wn,
    interval_accelerations,
    maxima,
    peak_reading_error,
    rk4_free_error,
)

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory


def _step_response_gap(p: Any, t: np.ndarray, x: np.ndarray) -> float:
    """max |x - x_exact(t)| / (F0/k): the sampled step response against the closed form."""
    exact = theory.step_response(t, p.force_amplitude, p.stiffness, _wn(p), p.damping_ratio)
    return float(np.max(np.abs(x - exact))) / (p.force_amplitude / p.stiffness)


@dataclass(frozen=True)
class StepParams:
    mass: float = _mass()
    stiffness: float = _stiffness()
    damping_ratio: float = param(
        0.1,
        unit="1",
        min=0.0,
        max=0.9,
        description="damping ratio $\\zeta$ (< 1: the response overshoots)",
    )
    force_amplitude: float = param(
        4.0, unit="N", min=1e-3, max=1e3, description="the force $F_0$ switched on at $t = 0$"
    )


def _step_tolerances(p: StepParams, dt: float) -> dict[str, float]:
    w = _wn(p)
    x_st = p.force_amplitude / p.stiffness
    peak_time = theory.step_peak_time(w, p.damping_ratio)
    times = np.linspace(
        0, peak_time + 2 * math.pi / theory.damped_frequency(w, p.damping_ratio), 4001
    )
    whole = float(np.max(_rk4_step_error(p, dt, times))) / x_st
    # the peak is stationary: to first order its value moves by RK4's error there, e(t_p)
    # (to every order in h: the undamped peak's leading-order error vanishes, and at
    # w h = 0.2 the h^5 term is 40 % of it), plus the quintic reading's of the peak's
    # distance from x_st, the overshoot; x'' = -w^2 x_st overshoot there, so a velocity
    # error dv moves its time by dv/|x''|, and the cubic crossing of v reads it
    ex, ev = rk4_free_error(np.array([peak_time]), -x_st, 0.0, w, p.damping_ratio, dt)
    overshoot = theory.step_overshoot(p.damping_ratio)
    reading = peak_reading_error(w, p.damping_ratio, dt) * overshoot
    curvature = w**2 * x_st * overshoot
    crossing = 2 * HERMITE * (w * dt) ** 4
    return {
        "overshoot": SAFETY * (float(abs(ex[0])) / x_st + reading) + FLOOR,
        "peak_time": SAFETY * float(abs(ev[0])) / curvature / peak_time
        + crossing / math.pi
        + FLOOR,
        "response_error": SAFETY * whole + FLOOR,
    }


@register
class StepResponse(PeakStudy, AccuracyStep, System):
    name = "step_response"
    title = "Response to a suddenly applied constant force"
    section = "5.9"
    run_covers = "the response's first peak and a damped period after it"
    tags = ("vibration", "course", "transient")
    model_file = "vibration/oscillator.xml"
    Params = StepParams
    named_elements = ("mass", "x", "x_rate", "acceleration", "force", "spring")
    notes = (
        "A force $F_0$ switched on at $t = 0$ (the motor actuator; a constant control is "
        "held exactly) on a mass at rest: Duhamel's integral gives "
        "$x = (F_0/k)\\left(1 - e^{-\\zeta \\omega t}\\left(\\cos \\omega_d t + "
        "\\frac{\\zeta}{\\sqrt{1 - \\zeta^2}} \\sin \\omega_d t\\right)\\right)$, "
        "twice the static deflection at the first peak when undamped, overshoot "
        "$\\exp(-\\pi \\zeta/\\sqrt{1 - \\zeta^2})$ at $t = \\pi/\\omega_d$."
    )
    quantities = (
        Quantity(
            "overshoot",
            "1",
            "$(x_{max} - F_0/k) / (F_0/k)$ at the first maximum",
            "absolute",
            lambda p, dt: _step_tolerances(p, dt)["overshoot"],
            "RK4's error at the peak time (its map $T_4(h A)^n$, every order in h) plus the "
            "quintic peak reading's, x5",
        ),
        Quantity(
            "peak_time",
            "s",
            "time of the first maximum",
            "relative",
            lambda p, dt: _step_tolerances(p, dt)["peak_time"],
            "RK4's velocity error at the peak (every order in h) over the curvature there, "
            "x5, plus the Hermite crossing error",
        ),
        Quantity(
            "response_error",
            "1",
            "$\\max |x - x_{exact}(t)| / (F_0/k)$",
            "absolute",
            lambda p, dt: _step_tolerances(p, dt)["response_error"],
            "RK4's leading-order error $(t h^4/120) A^5 e^{tA} s_0$, its maximum, x5",
            presented=lambda p, curve: _step_response_gap(p, *curve),
        ),
    )
    # The overshoot's observed order is 3.75 at the defaults, 4.99 undamped and 4.78 at
    # zeta = 0.7 (this ladder, each at its own default step; "within tolerance" above
    # 4.3). Not the step's discontinuity: the force switches on at t = 0, on a step
    # boundary, and a constant control is held exactly; the runs equal RK4's linear map
    # T4(hA) iterated in numpy to 1e-15. It is the quantity's own order: the peak is
    # stationary, so its value carries RK4's displacement error there, whose leading
    # term -(t h^4/120) [e^{tA} A^5 s0]_x vanishes undamped (A^5 s0 is a pure velocity,
    # whose free response is sin(w t_p) = 0) and is small at zeta = 0.7, so RK4's next
    # term (order 5) competes: the tolerance takes the map's error to every order
    # (rk4_free_error), which the runs' errors follow to 1 % (margins 5.00-5.15 at the
    # defaults, corners, ends and 16 seeded points). The peak is read on the quintic
    # Hermite interpolant of x, v and a: the cubic reading of x and v had added (w h)^4/384
    # times a factor that jumped with where the peak fell between two samples (-3.1e-6,
    # -6.7e-7, -1.1e-7, -8.9e-9 undamped down the ladder, against errors of 1.2e-4,
    # 4.3e-6, 2.3e-7, 1.2e-8; a seeded point read 3.64); the quintic's, 4.2e-10 at w h 0.21
    # from the exact response's samples, and its share of RK4's error (peak_reading_error)
    # are in the tolerance. Without the cubic's term the estimate meets 1e-6 at a coarser
    # default step: 84 steps, was 92.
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

    def reference_step(self, p: StepParams) -> float:
        # T/100; the default step is where the overshoot's estimate meets 1e-6
        return _period(p) / STEPS_PER_PERIOD

    def duration(self, p: StepParams) -> float:
        wd = theory.damped_frequency(_wn(p), p.damping_ratio)
        return theory.step_peak_time(_wn(p), p.damping_ratio) + 2 * math.pi / wd

    def controls(self, model: mujoco.MjModel, p: StepParams, nstep: int) -> np.ndarray:
        return np.full((1, nstep, 1), p.force_amplitude)

    def measure(self, trajectories: list[Trajectory], p: StepParams) -> dict[str, float]:
        traj = trajectories[0]
        t, x, v = traj.time, traj.sensor("x"), traj.sensor("x_rate")
        times, peaks = maxima(t, x, v, *interval_accelerations(traj))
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
            traj.time, p.force_amplitude, p.stiffness, _wn(p), p.damping_ratio
        )
        return {
            "x": {"time": traj.time, "simulated": traj.sensor("x"), "predicted": exact, "unit": "m"}
        }
