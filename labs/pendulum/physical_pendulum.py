"""Physical (compound) pendulum (Housner & Hudson 7.10): the declaration of
``physical_pendulum``; the family's shared helpers are in ``labs.pendulum.common``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import pendulum as theory
from labs.engine import measure
from labs.engine.overlays import Ghost, Trail, Vector
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import (
    BOUND,
    DEFAULT_ACCURACY,
    EPS,
    FLOOR,
    SAFETY,
    rk4_phase_error,
    step_meeting,
)
from labs.pendulum.common import (
    BarParams,
    SimpleParams,
    _bar_inertia_pivot,
    _check_bar,
    _edit_bar,
    _simple_period_terms,
)

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory


@dataclass(frozen=True)
class PhysicalParams(BarParams):
    amplitude: float = param(
        0.5, unit="rad", min=0.001, max=3.0, description="release angle $\\theta_0$", state=True
    )
    periods: float = param(
        4.0,
        unit="1",
        min=1.0,
        max=50.0,
        description="number of periods simulated",
        state=True,
        run_length=True,
    )


def _physical_omega(p: PhysicalParams) -> float:
    length = theory.equivalent_length(_bar_inertia_pivot(p), p.mass, p.pivot_offset)
    return math.sqrt(p.g / length) * max(1.0, 2 * math.sin(p.amplitude / 2))


def _physical_period_tolerance(p: PhysicalParams, dt: float) -> float:
    """SAFETY x RK4's phase error at the swing's fastest rate, plus the decay term of the
    equivalent simple pendulum (the same equation, theta'' = -(g/L_eq) sin theta):
    the period shift of the amplitude RK4's energy loss removes, which dominates near pi
    (at 3 rad it was 3.75e-5 against a phase-only tolerance of 1.03e-5)."""
    phase, decay = _physical_period_terms(p, dt)
    return SAFETY * phase + decay + FLOOR


def _physical_period_terms(p: PhysicalParams, dt: float) -> tuple[float, float]:
    """The period's two estimated errors (relative, no safety factor): RK4's phase error
    (w h)^4/120 at the swing's fastest rate, and the equivalent simple pendulum's decay
    term (:func:`labs.pendulum.common._simple_period_terms`)."""
    length = theory.equivalent_length(_bar_inertia_pivot(p), p.mass, p.pivot_offset)
    equivalent = SimpleParams(length=length, amplitude=p.amplitude, g=p.g, periods=p.periods)
    _, decay = _simple_period_terms(equivalent, dt)
    return rk4_phase_error(_physical_omega(p), dt), decay


def physical_timestep(p: PhysicalParams, accuracy: float) -> float:
    """The step at which the period's estimated error, phase + decay
    (:func:`_physical_period_terms`), equals ``accuracy`` (bisection in log h), at most
    1/20 of the small-angle period. At the defaults (0.5 rad) 1/60 of it (the phase
    term alone: (2 pi/60)^4/120 = 1e-6), against 1/100 before."""
    period = theory.physical_period(_bar_inertia_pivot(p), p.mass, p.pivot_offset, p.g)
    return step_meeting(
        lambda h: sum(_physical_period_terms(p, h)), accuracy, period * 1e-7, period / 20
    )


@register
class PhysicalPendulum(System):
    name = "physical_pendulum"
    title = "Physical (compound) pendulum"
    section = "7.10"
    tags = ("pendulum", "core", "conservative", "rigid body")
    model_file = "pendulum/physical.xml"
    Params = PhysicalParams
    named_elements = ("bar", "pivot", "theta", "theta_rate", "cm")
    notes = (
        "A bar swings as a simple pendulum of length L_eq = I_O/(m d); "
        "MuJoCo's compiler computes I from the box geom, the prediction from the formula."
    )
    quantities = (
        Quantity(
            "period",
            "s",
            "period of the swing",
            "relative",
            _physical_period_tolerance,
            "RK4 frequency error $(\\omega h)^4/120$ at the equivalent pendulum's rate, x SAFETY "
            "(5), "
            "plus the period shift of the amplitude RK4's energy loss removes, "
            "$|d\\ln T/d\\theta_0|\\, d\\theta_0$, as for the simple pendulum",
        ),
        Quantity(
            "equivalent_length",
            "m",
            "$L_{eq} = g (T / 4K(k))^2$ from the measured period",
            "relative",
            lambda p, dt: 2 * _physical_period_tolerance(p, dt),
            "$L_{eq}$ goes as $T^2$: twice the period's relative tolerance",
        ),
        Quantity(
            "inertia_about_pivot",
            "kg m^2",
            "MuJoCo's compiled $I_{cm} + m d^2$",
            "relative",
            8 * EPS,
            f"{BOUND} compiler arithmetic on a box, a few float64 operations: "
            "$8 \\epsilon$ (measured exact)",
        ),
    )
    convergence = Convergence("period", factors=(4.0, 2.0, 1.0, 0.5), expected_order=4.0)
    overlays = (
        Trail(
            "cm",
            name="cm_trail",
            role="body_secondary",
            description="the path of the centre of mass",
        ),
        Ghost(
            "exact_ghost",
            qpos="analytic_qpos",
            role="marker",
            opacity=0.3,
            description="the exact swing of the equivalent simple pendulum",
        ),
        Vector(
            "angular_velocity",
            at="pivot",
            kind="angular_velocity",
            body="bar",
            scale=lambda p: (
                0.3
                * p.bar_length
                * math.sqrt(p.mass * p.pivot_offset / (p.g * _bar_inertia_pivot(p)))
            ),
            unit="rad/s",
            description="the bar's angular velocity; sqrt(g/L_eq) draws 0.3 l",
        ),
    )

    def check(self, p: PhysicalParams) -> None:
        _check_bar(p)

    def edit(self, spec: mujoco.MjSpec, p: PhysicalParams) -> None:
        _edit_bar(spec, p)

    #: the period's estimated error the default step is chosen for (relative)
    accuracy = DEFAULT_ACCURACY

    def timestep(self, p: PhysicalParams) -> float:
        # from the period's error model (phase at the swing's fastest rate + the
        # equivalent pendulum's decay term), as the simple pendulum's: was 1/100 of the
        # small-angle period whatever the amplitude
        return physical_timestep(p, DEFAULT_ACCURACY)

    def timestep_for(self, p: PhysicalParams, accuracy: float | None) -> float:
        return physical_timestep(p, DEFAULT_ACCURACY if accuracy is None else accuracy)

    def duration(self, p: PhysicalParams) -> float:
        return p.periods * theory.physical_period(
            _bar_inertia_pivot(p), p.mass, p.pivot_offset, p.g, p.amplitude
        )

    def initial_states(self, data: mujoco.MjData, p: PhysicalParams) -> Iterator[None]:
        data.joint("pivot").qpos = p.amplitude
        yield

    def measure(self, trajectories: list[Trajectory], p: PhysicalParams) -> dict[str, float]:
        traj = trajectories[0]
        model = traj.model
        theta, rate = traj.sensor("theta"), traj.sensor("theta_rate")
        period = measure.period(measure.crossings(traj.time, theta, rate), per_crossing=0.5)
        k = math.sin(p.amplitude / 2)
        from scipy import special

        body = model.body("bar")
        inertia = float(body.inertia[1]) + float(body.mass[0]) * p.pivot_offset**2
        return {
            "period": period,
            "equivalent_length": p.g * (period / (4 * special.ellipk(k * k))) ** 2,
            "inertia_about_pivot": inertia,
        }

    def predict(self, p: PhysicalParams) -> dict[str, float]:
        inertia = _bar_inertia_pivot(p)
        return {
            "period": theory.physical_period(inertia, p.mass, p.pivot_offset, p.g, p.amplitude),
            "equivalent_length": theory.equivalent_length(inertia, p.mass, p.pivot_offset),
            "inertia_about_pivot": inertia,
        }

    def analytic_qpos(self, p: PhysicalParams, t: np.ndarray) -> np.ndarray:
        """The exact swing of the equivalent simple pendulum L_eq = I_O/(m d), (n, 1)."""
        length = theory.equivalent_length(_bar_inertia_pivot(p), p.mass, p.pivot_offset)
        return theory.exact_angle(length, p.g, p.amplitude, t)[:, None]
