"""Under-, critically and over-damped free vibration (Housner & Hudson 5.5): the declaration of
``damping_regimes``; the family's shared helpers are in ``labs.vibration.common``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from analytic import vibration as theory
from labs.engine.overlays import Ghost
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import BOUND, SAFETY, roundoff_over_run, run_duration
from labs.vibration.common import (
    STEPS_PER_PERIOD,
    AccuracyStep,
    _mass,
    _period,
    _set_oscillator,
    _stiffness,
    _wn,
    rk4_response_error,
)

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory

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
        0.1, unit="m", min=1e-4, max=1.0, description="$x(0)$ of all three masses"
    )
    initial_velocity: float = param(
        0.0, unit="m/s", min=-10.0, max=10.0, description="$\\dot x(0)$ of all three masses"
    )
    periods: float = param(
        3.0, unit="1", min=0.5, max=20.0, description="undamped natural periods simulated"
    )


def _regime_ratio(p: RegimeParams, case: str) -> float:
    return {"under": p.underdamped_ratio, "critical": 1.0, "over": p.overdamped_ratio}[case]


def _regime_scale(p: RegimeParams) -> float:
    """The displacement scale the errors are divided by: max(|x0|, |v0|/w_n)."""
    return max(abs(p.initial_displacement), abs(p.initial_velocity) / _wn(p))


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
        times = np.linspace(0, run_duration(p), 4001)
        ex, _ = rk4_response_error(
            times, p.initial_displacement, p.initial_velocity, _wn(p), _regime_ratio(p, case), dt
        )
        # plus the state's round-off over the run, not FLOOR: the fast over-damped root
        # sets one step for all three masses, so the other two are resolved far past
        # 1e-10 (errors 1e-12 at an over-damped ratio of 11, 108x under FLOOR)
        return SAFETY * float(np.max(np.abs(ex))) / _regime_scale(p) + roundoff_over_run(p, dt)

    return tolerance


@register
class DampingRegimes(AccuracyStep, System):
    name = "damping_regimes"
    title = "Under-, critically and over-damped free vibration"
    section = "5.5"
    run_covers = "periods natural periods, over which each regime's response is compared"
    tags = ("vibration", "course", "damping")
    model_file = "vibration/regimes.xml"
    Params = RegimeParams
    named_elements = tuple(
        f"{kind}_{case}" for case in REGIMES for kind in ("mass", "x", "x_rate", "spring")
    )
    notes = (
        "Three equal masses on equal springs released together with three dashpots: "
        "under-damped (oscillates in a decaying envelope), critically damped "
        "($c = 2 \\sqrt{k m}$, the quickest return without crossing for $v_0 = 0$) and "
        "over-damped (creeps back). Each response is compared with its closed form "
        "over the whole run; the error is RK4's, $(t h^4/120) A^5 e^{tA} s_0$ to leading "
        "order. At critical damping the two real roots merge and the closed form "
        "changes shape ($t e^{-\\omega t}$); the simulation has no such special case."
    )
    quantities = tuple(
        Quantity(
            f"response_error_{case}",
            "1",
            f"$\\max |x - x_{{exact}}(t)| / \\max(|x_0|, |v_0|/\\omega_n)$, {case}-damped",
            "absolute",
            _regime_tolerance(case),
            "RK4's leading-order error $(t h^4/120) A^5 e^{tA} s_0$, its maximum, x5, plus "
            f"the state's round-off $4 \\epsilon N$ over the N steps: {BOUND} where the "
            "fast over-damped root sets a step far finer than this mass needs, RK4's error "
            "falls under the rounding, which adds as $\\sqrt{N}$ but is bounded by N ulps",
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

    def reference_step(self, p: RegimeParams) -> float:
        # the over-damped mass's fast root -w_n (zeta + sqrt(zeta^2 - 1)) sets the step:
        # RK4's error goes as (|s| h)^4 with the largest |s|
        fast = _wn(p) * (p.overdamped_ratio + math.sqrt(p.overdamped_ratio**2 - 1))
        return min(_period(p), 2 * math.pi / fast) / STEPS_PER_PERIOD

    error_model_reason = (
        "RK4 on the over-damped fast root s: tolerance/error 3.2-3.3 at 8x its T/100 "
        "step (|s| h = 0.5, 13 points measured); RK4 is unstable past |s| h = 2.785"
    )

    def error_model_steps(self, p: RegimeParams) -> tuple[float, float]:
        return 0.0, 8 * self.reference_step(p)

    #: its default step may be as coarse as the 8x its error model was checked at
    coarsest_reference = 8.0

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
        return {f"response_error_{case}": (traj.time, traj.sensor(f"x_{case}")) for case in REGIMES}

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
