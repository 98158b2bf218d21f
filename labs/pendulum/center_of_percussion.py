"""Center of percussion of a hanging bar (Housner & Hudson 7.10): the declaration of
``center_of_percussion``; the family's shared helpers are in ``labs.pendulum.common``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import pendulum as theory
from labs.engine.errors import InputError
from labs.engine.overlays import Vector
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import (
    FLOOR,
    run_duration,
)
from labs.pendulum.common import BarParams, _bar_inertia_pivot, _check_bar, _edit_bar

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory


@dataclass(frozen=True)
class StrikeParams(BarParams):
    strike_distance: float = param(
        0.5,
        unit="m",
        min=0.05,
        max=5.0,
        description="distance b from the pivot to the blow, along the bar",
    )
    blow_impulse: float = param(
        0.01,
        unit="N s",
        min=1e-4,
        max=1.0,
        description="impulse P of the blow (perpendicular to the bar)",
    )
    blow_duration: float = param(
        0.002,
        unit="s",
        min=1e-4,
        max=0.05,
        description="duration $\\tau$ of the half-sine force pulse",
    )


#: steps per blow: the half-sine pulse is sampled at each step's midpoint
STEPS_PER_BLOW = 40


def _gravity_impulse_bound(p: StrikeParams) -> float:
    """Bound on the pivot impulse (over P) that gravity adds during a blow of length tau.

    In the bar's frame, F_pivot,x = F (m d b / I - 1) + m g sin(theta) (1 - m d^2 / I):
    the first term is the textbook's; the second integrates to at most
    m g |1 - m d^2/I| theta_max tau with theta_max <= w_max tau = P b tau / I. The run
    is the blow (tau) unless --duration sets another length T (:func:`run_duration`):
    the impulse is then summed over T, and theta <= w_max t still (gravity only slows the
    swing), so the bound is the same with T for tau.
    """
    inertia = _bar_inertia_pivot(p)
    factor = abs(1 - p.mass * p.pivot_offset**2 / inertia)
    return p.mass * p.g * factor * p.strike_distance * run_duration(p) ** 2 / inertia


@register
class CenterOfPercussion(System):
    name = "center_of_percussion"
    title = "Center of percussion of a hanging bar"
    section = "7.10"
    tags = ("pendulum", "core", "impulse", "rigid body")
    model_file = "pendulum/physical.xml"
    Params = StrikeParams
    named_elements = ("bar", "pivot", "strike", "pivot_force", "theta")
    notes = (
        "A blow P at distance b from the pivot: the pivot's impulse is "
        "$P (1 - m d b / I_O)$, zero at the center of percussion $b = I_O/(m d)$. The "
        "textbook's blow is instantaneous; here it is a half-sine pulse of length "
        "$\\tau$, and gravity adds $O(\\tau^2)$ to the pivot impulse (the convergence "
        "study shrinks $\\tau$ and shows the order 2)."
    )
    quantities = (
        Quantity(
            "pivot_impulse_ratio",
            "1",
            "pivot impulse / blow impulse, perpendicular to the bar",
            "absolute",
            lambda p, dt: 2 * _gravity_impulse_bound(p) + FLOOR,
            "gravity's impulse during the blow, $m g |1 - m d^2/I|\\, b \\tau^2/I$, x2",
        ),
        Quantity(
            "center_of_percussion",
            "m",
            "b / (1 + R/P) from the measured pivot impulse",
            "relative",
            lambda p, dt: (
                (2 * _gravity_impulse_bound(p) + FLOOR)
                * theory.center_of_percussion(_bar_inertia_pivot(p), p.mass, p.pivot_offset)
                / p.strike_distance
            ),
            "the ratio's tolerance carried through $q = b/(1 + R/P)$",
        ),
    )
    convergence = Convergence(
        "pivot_impulse_ratio",
        factors=(4.0, 2.0, 1.0, 0.5),
        expected_order=2.0,
        parameter="blow_duration",
    )
    overlays = (
        Vector(
            "angular_velocity",
            at="pivot",
            kind="angular_velocity",
            body="bar",
            scale=lambda p: (
                0.3 * p.bar_length * _bar_inertia_pivot(p) / (p.blow_impulse * p.strike_distance)
            ),
            unit="rad/s",
            description="the spin the blow gives, P b / I_O draws 0.3 l",
        ),
    )

    def check(self, p: StrikeParams) -> None:
        _check_bar(p)
        reach = p.pivot_offset + p.bar_length / 2
        if p.strike_distance > reach:
            raise InputError(
                f"strike_distance = {p.strike_distance:g} m is beyond the bar's "
                f"end ({reach:g} m from the pivot)"
            )

    def edit(self, spec: mujoco.MjSpec, p: StrikeParams) -> None:
        _edit_bar(spec, p)
        spec.site("strike").pos = [0, 0, -p.strike_distance]

    def timestep(self, p: StrikeParams) -> float:
        return p.blow_duration / STEPS_PER_BLOW

    def duration(self, p: StrikeParams) -> float:
        return p.blow_duration

    control_spec = "mjSTATE_XFRC_APPLIED"

    def controls(self, model: mujoco.MjModel, p: StrikeParams, nstep: int) -> np.ndarray:
        """xfrc_applied per step: the blow F(t) along x at the strike point, as a force and
        its moment about the bar's centre of mass (where MuJoCo applies xfrc_applied).

        The bar turns by at most P b tau / I (about 1e-5 rad) during the blow, so the
        blow's direction and arm, fixed at the rest pose, err only at second order."""
        dt = model.opt.timestep
        midpoints = (np.arange(nstep) + 0.5) * dt
        force = np.where(
            midpoints < p.blow_duration,
            np.pi
            * p.blow_impulse
            / (2 * p.blow_duration)
            * np.sin(np.pi * midpoints / p.blow_duration),
            0.0,
        )
        arm = np.array([0.0, 0.0, -(p.strike_distance - p.pivot_offset)])  # strike - cm
        body = model.body("bar").id
        wrench = np.zeros((nstep, model.nbody, 6))
        wrench[:, body, 0] = force
        wrench[:, body, 3:] = np.cross(arm, np.array([1.0, 0.0, 0.0])) * force[:, None]
        return wrench.reshape(1, nstep, model.nbody * 6)

    def measure(self, trajectories: list[Trajectory], p: StrikeParams) -> dict[str, float]:
        traj = trajectories[0]
        dt = traj.timestep
        # the force sensor reads the pivot's force on the bar (static check: +m g up) in the
        # pivot site's frame, the bar's: x is perpendicular to the bar, the blow's direction
        steps = slice(0, traj.time.size - 1)
        body = traj.model.body("bar").id
        blow = float(np.sum(traj.ctrl[steps, 6 * body]) * dt)
        pivot = float(np.sum(traj.sensor("pivot_force")[steps, 0]) * dt)
        ratio = pivot / blow
        return {
            "pivot_impulse_ratio": ratio,
            "center_of_percussion": p.strike_distance / (1 + ratio),
        }

    def predict(self, p: StrikeParams) -> dict[str, float]:
        inertia = _bar_inertia_pivot(p)
        return {
            "pivot_impulse_ratio": theory.pivot_impulse_ratio(
                inertia, p.mass, p.pivot_offset, p.strike_distance
            ),
            "center_of_percussion": theory.center_of_percussion(inertia, p.mass, p.pivot_offset),
        }
