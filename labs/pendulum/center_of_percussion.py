"""Center of percussion of a hanging bar (Housner & Hudson 7.10): the declaration of
``center_of_percussion``; the family's shared helpers are in ``labs.pendulum.common``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import pendulum as theory
from labs.engine.errors import InputError
from labs.engine.overlays import Vector
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import (
    FLOOR,
    SAFETY,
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


#: the largest W tau, the time the blow lasts over the time the bar's new spin W = P b/I_O
#: takes to turn it a radian: the impulsive blow of 7.10 needs the blow over before the
#: bar has moved (tau << 1/W); at W tau = 1 the finite blow already shifts the pivot
#: impulse by 1.4 % of P (the turn's (W tau)^2 (1/4 - 4/(3 pi^2))/8)
MAX_BLOW_TURN = 1.0

#: steps per blow: the half-sine pulse is sampled at each step's midpoint
STEPS_PER_BLOW = 40


def _swing_rate(p: StrikeParams) -> float:
    """W = P b / I_O [rad/s], the bar's angular velocity just after the blow (7.10)."""
    return p.blow_impulse * p.strike_distance / _bar_inertia_pivot(p)


#: the half-sine blow's weights: with F = (pi P / 2 tau) sin(pi s), s = t/tau, the bar
#: turns by theta = (W tau / 2)(s - sin(pi s)/pi) during it, and
#: int F theta^2/2 dt / P = (W tau)^2 (1/4 - 4/(3 pi^2))/8,
#: int theta dt = W tau^2 (1/4 - 1/pi^2)
TURN_WEIGHT = (0.25 - 4 / (3 * math.pi**2)) / 8
GRAVITY_WEIGHT = 0.25 - 1 / math.pi**2


def _finite_blow_gap(p: StrikeParams) -> float:
    """The pivot impulse's departure (over P) from the textbook's impulsive 1 - m d b/I_O
    that a finite blow of length tau makes, to second order in the bar's turn (7.10).

    In the bar's frame (x perpendicular to it, the force sensor's), with the blow F along
    the world's x, applied at the centre of mass with the rest pose's moment F (b - d),
    I_O theta'' = F (b - d (1 - cos theta)) - m g d sin theta and
    R_x = m d theta'' - F cos theta + m g sin theta, so
    R_x = F (m d b/I_O - 1) + (1 - m d^2/I_O) [F (1 - cos theta) + m g sin theta]:
    the bar's turn during the blow, (1 - m d^2/I_O) (W tau)^2 TURN_WEIGHT, W = P b/I_O,
    and gravity's impulse, (1 - m d^2/I_O) m g int theta dt / P. Both are positive and
    the expansion over-estimates them (1 - cos theta <= theta^2/2, sin theta <= theta,
    gravity only slows the swing). The run is the blow (tau) unless --duration sets
    another length T (:func:`run_duration`): past the blow theta <= W (t - tau/2), so
    int theta dt <= W [tau^2 GRAVITY_WEIGHT + (tau/2)(T - tau) + (T - tau)^2/2].
    Measured at a 16 g bar 2.84 m long struck by 0.16 N s over 13.7 ms (W tau = 0.123):
    2.08e-4, 2.16e-4, 2.20e-4 at h = tau/40, /80, /160 against 2.247e-4 (the turn's
    2.150e-4, gravity's 9.8e-6); the sums' left-endpoint reading of theta lowers the
    measured gap by O(h/tau).
    """
    inertia = _bar_inertia_pivot(p)
    factor = 1 - p.mass * p.pivot_offset**2 / inertia
    rate = _swing_rate(p)
    tau = p.blow_duration
    after = max(run_duration(p) - tau, 0.0)
    swept = rate * (tau**2 * GRAVITY_WEIGHT + tau * after / 2 + after**2 / 2)
    turn = (rate * tau) ** 2 * TURN_WEIGHT
    return factor * (turn + p.mass * p.g * swept / p.blow_impulse)


def _ratio_tolerance(p: StrikeParams) -> float:
    return SAFETY * _finite_blow_gap(p) + FLOOR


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
        "$\\tau$: the bar turns during it and gravity acts, which add $O(\\tau^2)$ to the "
        "pivot impulse (the convergence study shrinks $\\tau$ and shows the order 2); "
        "a blow that lasts longer than $I_O/(P b)$, the time the bar's new spin takes "
        "to turn it a radian, is not impulsive (refused)."
    )
    quantities = (
        Quantity(
            "pivot_impulse_ratio",
            "1",
            "pivot impulse / blow impulse, perpendicular to the bar",
            "absolute",
            lambda p, dt: _ratio_tolerance(p),
            "the finite blow's gap, x5: the bar's turn during it, "
            "$(1 - m d^2/I) (W \\tau)^2 (1/4 - 4/(3\\pi^2))/8$, $W = P b/I$, and "
            "gravity's impulse, $(1 - m d^2/I)\\, m g b \\tau^2 (1/4 - 1/\\pi^2)/I$, "
            "at second order in the turn (an over-estimate)",
        ),
        Quantity(
            "center_of_percussion",
            "m",
            "b / (1 + R/P) from the measured pivot impulse",
            "relative",
            lambda p, dt: (
                _ratio_tolerance(p)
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
        turn = _swing_rate(p) * p.blow_duration
        if turn > MAX_BLOW_TURN:
            raise InputError(
                f"blow_duration = {p.blow_duration:g} s is not short enough for an "
                f"impulsive blow: the bar's new spin P b / I_O = {_swing_rate(p):.4g} rad/s "
                f"turns it {turn:.3g} rad within the blow's length; the textbook's impulse "
                "needs the blow over before the bar has swung a radian: blow_duration "
                f"<= {MAX_BLOW_TURN * p.blow_duration / turn:.4g} s (or a smaller "
                "blow_impulse)"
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

        The bar turns by (P b / I) tau / 2 during the blow (1.5e-5 rad at the defaults, at
        most 0.5 rad: MAX_BLOW_TURN), so the blow's direction and arm, fixed at the rest
        pose, err at second order: :func:`_finite_blow_gap` models it."""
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
