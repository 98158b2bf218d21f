"""Simple pendulum at any amplitude (Housner & Hudson 7.10): the declaration of
``simple_pendulum``; the family's shared helpers are in ``labs.pendulum.common``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import TYPE_CHECKING

import numpy as np

from analytic import closed_form_cache
from analytic import pendulum as theory
from labs.engine import measure
from labs.engine.overlays import Ghost, Trail, Vector
from labs.engine.system import Convergence, Quantity, System, register
from labs.engine.tolerance import (
    DEFAULT_ACCURACY,
    FLOOR,
    SAFETY,
    rk4_energy_drift,
    step_meeting,
)
from labs.pendulum.common import (
    SimpleParams,
    _simple_nstep,
    _simple_period_model,
    _simple_period_terms,
    edit_simple_pendulum,
)

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory


def _simple_energy_tolerance(p: SimpleParams, dt: float) -> float:
    """SAFETY x N (w h)^6 / 72, w = sqrt(g/L): RK4's energy loss over the run."""
    omega = math.sqrt(p.g / p.length)
    return SAFETY * rk4_energy_drift(omega, dt, _simple_nstep(p, dt)) + FLOOR


def _simple_period_tolerance(p: SimpleParams, dt: float) -> float:
    """SAFETY times the phase term, plus the decay term (already an upper estimate, so no
    safety factor), plus the measurement floor: :func:`_simple_period_terms`."""
    phase, decay = _simple_period_terms(p, dt)
    return SAFETY * phase + decay + FLOOR


@closed_form_cache(maxsize=4096)
def simple_timestep(p: SimpleParams, accuracy: float) -> float:
    """The step at which the estimated period error, phase + decay
    (:func:`_simple_period_terms`), equals ``accuracy``: bisection in log h (the estimate
    grows monotonically with h, as h^4 or h^5), at most 1/20 of the small-angle period.
    A closed form of the point alone, kept per point (a search is 61 evaluations)."""
    period = theory.small_angle_period(p.length, p.g)
    terms = _simple_period_model(p)  # the step-free parts once, not at each of 60 halvings
    return step_meeting(lambda h: sum(terms(h)), accuracy, period * 1e-7, period / 20)


def _measured_period(traj: Trajectory) -> float:
    """The swing's period [s]: crossings of theta = 0 in both directions are half a
    period apart."""
    theta, rate = traj.sensor("theta"), traj.sensor("theta_rate")
    return measure.period(measure.crossings(traj.time, theta, rate), per_crossing=0.5)


@register
class SimplePendulum(System):
    name = "simple_pendulum"
    title = "Simple pendulum at any amplitude"
    section = "7.10"
    tags = ("pendulum", "core", "conservative")
    model_file = "pendulum/simple.xml"
    Params = SimpleParams
    named_elements = ("pendulum", "pivot", "rod", "bob", "theta", "theta_rate", "bob_pos")
    notes = (
        "The exact period $4 \\sqrt{L/g}\\, K(k)$, $k = \\sin(\\theta_0/2)$, against the "
        "small-angle $2 \\pi \\sqrt{L/g}$: at 2.5 rad the swing takes 1.64x as long. Above "
        "about 2 rad RK4's period error falls as $h^5$, not $h^4$: its energy loss ($h^5$ "
        "per unit time) "
        "shrinks the amplitude, and there the period depends steeply on it; the "
        "convergence study runs at the default 1 rad, where the order is 4."
    )
    quantities = (
        Quantity(
            "period",
            "s",
            "period of the swing",
            "relative",
            lambda p, dt: _simple_period_tolerance(p, dt),
            "RK4 phase error $5 (\\omega h)^4/120$, plus the period shift of the amplitude "
            "RK4's energy loss removes, $|d\\ln T/d\\theta_0|\\, d\\theta_0$",
        ),
        Quantity(
            "period_ratio",
            "1",
            "$T / T_0$, exact over small-angle period",
            "relative",
            lambda p, dt: _simple_period_tolerance(p, dt),
            "as the period: $T_0$ is exact, so the ratio carries the period's error",
            presented=lambda p, period: period / theory.small_angle_period(p.length, p.g),
        ),
        Quantity(
            "energy_drift",
            "1",
            "$\\max |E - E_0| / (m g L (1 - \\cos\\theta_0))$",
            "absolute",
            lambda p, dt: _simple_energy_tolerance(p, dt),
            "RK4 energy loss $N (\\omega h)^6/72$ after N steps, $\\omega = \\sqrt{g/L}$, x SAFETY "
            "(5)",
        ),
    )
    convergence = Convergence("period", factors=(1.0, 0.5, 0.25, 0.125), expected_order=4.0)
    overlays = (
        Trail("bob", name="bob_trail", role="bob", description="the path of the bob"),
        Ghost(
            "exact_ghost",
            qpos="analytic_qpos",
            role="marker",
            opacity=0.3,
            description="the exact swing, sin(theta/2) = k sn(K - w0 t, k)",
        ),
        Ghost(
            "small_angle_ghost",
            qpos="small_angle_qpos",
            role="bob_secondary",
            opacity=0.4,
            description="the small-angle swing theta0 cos(w0 t)",
        ),
        Vector(
            "gravity_torque",
            at="pendulum",
            kind="gravity_torque",
            body="pendulum",
            scale=lambda p: 0.4 / (p.mass * p.g),
            unit="N m",
            description="moment of gravity about the pivot; m g L draws 0.4 L",
        ),
    )
    #: the report's sweep: period against amplitude, from near-harmonic to near the top
    report_sweep = ("amplitude", 0.1, 3.0, 12)

    def edit(self, spec: mujoco.MjSpec, p: SimpleParams) -> None:
        edit_simple_pendulum(spec, p.length, p.mass, p.g)

    #: the period's estimated error the default step is chosen for (relative)
    accuracy = DEFAULT_ACCURACY

    def timestep(self, p: SimpleParams) -> float:
        # from the period's own error model (phase and decay, simple_timestep): the
        # amplitude matters, since near pi the decay term dominates. Was 1/50 of the
        # small-angle period whatever the amplitude: 1.1e-6 at 1 rad but 3.6e-5 at 2.9
        # rad and 2.0e-4 at 3.05 rad (measured)
        return simple_timestep(p, DEFAULT_ACCURACY)

    def timestep_for(self, p: SimpleParams, accuracy: float | None) -> float:
        return simple_timestep(p, DEFAULT_ACCURACY if accuracy is None else accuracy)

    def duration(self, p: SimpleParams) -> float:
        return p.periods * theory.period(p.length, p.g, p.amplitude)

    def initial_states(self, data: mujoco.MjData, p: SimpleParams) -> Iterator[None]:
        data.joint("pivot").qpos = p.amplitude
        yield

    def measure(self, trajectories: list[Trajectory], p: SimpleParams) -> dict[str, float]:
        traj = trajectories[0]
        rate = traj.sensor("theta_rate")
        period = _measured_period(traj)
        height = traj.sensor("bob_pos")[:, 2] + p.length
        energy = p.mass * p.g * height + 0.5 * p.mass * p.length**2 * rate**2
        scale = p.mass * p.g * p.length * (1 - math.cos(p.amplitude))
        return {
            "period": period,
            "period_ratio": period,  # presented as T / T0 by the quantity
            "energy_drift": float(np.max(np.abs(energy - energy[0])) / scale),
        }

    def measure_study(self, trajectories: list[Trajectory], p: SimpleParams) -> dict[str, float]:
        """The convergence study's period alone (:meth:`measure`'s; the energy drift is
        not read at the rungs: the study's four measurements 1209 -> 955 us, load 14)."""
        return {"period": _measured_period(trajectories[0])}

    def predict(self, p: SimpleParams) -> dict[str, float]:
        return {
            "period": theory.period(p.length, p.g, p.amplitude),
            "period_ratio": theory.period_ratio(p.amplitude),
            "energy_drift": 0.0,
        }

    def analytic_qpos(self, p: SimpleParams, t: np.ndarray) -> np.ndarray:
        """The exact swing (Jacobi sn) as the pivot's qpos, (n, 1)."""
        return theory.exact_angle(p.length, p.g, p.amplitude, t)[:, None]

    def small_angle_qpos(self, p: SimpleParams, t: np.ndarray) -> np.ndarray:
        """The small-angle swing theta0 cos(w0 t) as the pivot's qpos, (n, 1)."""
        return theory.small_angle_angle(p.length, p.g, p.amplitude, t)[:, None]
