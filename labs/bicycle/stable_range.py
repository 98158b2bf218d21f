"""The benchmark bicycle's self-stable speed range, v_w < v < v_c, from the simulation.

Meijaard et al. (2007), section 6: the uncontrolled benchmark bicycle is asymptotically
stable between the weave speed v_w = 4.292382 m/s (below it the weave oscillation grows)
and the capsize speed v_c = 6.024262 m/s (above it the capsize root is positive and the
bicycle slowly leans over). Both ends are found here by root finding on the measured
eigenvalues: MuJoCo's linearization (mjd_transitionFD) of steady upright rolling, whose
velocities are carried to each speed (straight upright rolling is the same state at
every speed but for its velocities, all proportional to v).

The scan over speed that brackets each root is a grid of the lab's parameters, not of
the closed form; the root is where the largest real part of the four eigenvalues
crosses zero (brentq to 1e-7 m/s).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import bicycle as theory
from labs.bicycle import common
from labs.engine.errors import InputError
from labs.engine.system import Convergence, Quantity, System, param, register

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory

#: the speed of the upright run whose settled state is linearized (m/s); any speed
#: serves: the upright loads are static and every velocity scales with v
REFERENCE_SPEED = 5.0
#: brentq's tolerance on the speed (m/s)
SPEED_TOLERANCE = 1e-7


@dataclass(frozen=True)
class StableRangeParams:
    contact_timeconst: float = param(
        0.002, unit="s", min=2e-4, max=0.004, description="contact time constant tc (solref[0])"
    )
    scan_low: float = param(
        0.5,
        unit="m/s",
        min=0.1,
        max=4.0,
        description="lowest speed of the bracketing scan",
        state=True,
    )
    scan_high: float = param(
        10.0,
        unit="m/s",
        min=6.5,
        max=20.0,
        description="highest speed of the bracketing scan",
        state=True,
    )
    scan_step: float = param(
        0.5, unit="m/s", min=0.05, max=1.0, description="step of the bracketing scan", state=True
    )


def _growth_rate(model: mujoco.MjModel, qpos: np.ndarray, qvel: np.ndarray, speed: float) -> float:
    """The largest real part (1/s) of the measured eigenvalues at ``speed``."""
    velocities = common.at_speed(qvel, REFERENCE_SPEED, speed)
    return float(common.lateral_eigenvalues(model, qpos, velocities).real.max())


def stability_crossings(
    model: mujoco.MjModel, qpos: np.ndarray, qvel: np.ndarray, speeds: np.ndarray
) -> tuple[list[float], list[float]]:
    """Speeds (m/s) where the largest real part crosses zero downward (stability gained)
    and upward (lost), each bracketed by the scan ``speeds`` and refined by brentq."""
    from scipy import optimize

    rates = [_growth_rate(model, qpos, qvel, v) for v in speeds]
    gained, lost = [], []
    for i in range(len(speeds) - 1):
        (v0, r0), (v1, r1) = (speeds[i], rates[i]), (speeds[i + 1], rates[i + 1])
        if r0 * r1 > 0 or r0 == r1:
            continue
        root = optimize.brentq(
            lambda v: _growth_rate(model, qpos, qvel, v), v0, v1, xtol=SPEED_TOLERANCE
        )
        (gained if r0 > r1 else lost).append(float(root))
    return gained, lost


#: relative error of v_w and v_c per second of contact time constant, and its part
#: that does not shrink with tc, from the ladder tc = 2, 1, 0.5, 0.25 ms:
#: v_w +1.71e-3, +8.42e-4, +4.14e-4, +2.01e-4 (0.80 to 0.85 tc/s: order 1);
#: v_c -1.8e-5, -4.2e-5, -4.8e-5, -4.9e-5 (-5.2e-5 + 0.017 tc/s: the capsize root's
#: rim floor, moved to v_c through the root's slope of 0.16 1/s per m/s)
SPEED_SLOPE = {"weave_speed": 0.86, "capsize_speed": 0.017}
SPEED_FLOOR = {"weave_speed": 0.0, "capsize_speed": 5.2e-5}


def _speed_tolerance(name: str):
    return lambda p, dt: (
        common.CONTACT_MARGIN * (SPEED_SLOPE[name] * p.contact_timeconst + SPEED_FLOOR[name])
    )


@register
class BicycleStableRange(System):
    name = "bicycle_stable_range"
    title = "Whipple bicycle: the self-stable speed range v_w < v < v_c"
    section = "7.16"
    tags = ("bicycle", "rolling", "contact", "stability", "linearization")
    model_file = "bicycle/stable_range.xml"
    Params = StableRangeParams
    integrator = "implicitfast"
    named_elements = ("rear_frame", "steer", "rear_wheel", "front_wheel", "floor")
    notes = (
        "Benchmark: v_w = 4.292382 m/s, v_c = 6.024262 m/s. Measured by root finding on "
        "the linearization's eigenvalues. v_c is ill-conditioned: the capsize root "
        "changes by only about 0.16 1/s per m/s there, so an eigenvalue error of 1e-4 "
        "1/s moves v_c by 0.6 mm/s."
    )
    quantities = (
        Quantity(
            "weave_speed",
            "m/s",
            "$v_w$: the lowest speed of self-stability (the weave's real part crosses zero)",
            "relative",
            _speed_tolerance("weave_speed"),
            "the weave root's contact error (first order in $t_c$) moves the crossing: "
            "$k\\,t_c$, $k$ measured over $t_c$ = 2 to 0.25 ms; tolerance $1.5\\,k\\,t_c$",
        ),
        Quantity(
            "capsize_speed",
            "m/s",
            "$v_c$: the highest speed of self-stability (the capsize root crosses zero)",
            "relative",
            _speed_tolerance("capsize_speed"),
            "the capsize root's contact error $k\\,t_c + e_0$ (its floor $e_0$ the "
            "rounded rim's) over its slope in speed; tolerance $1.5\\,(k\\,t_c + e_0)$",
        ),
    )
    convergence = Convergence(
        "weave_speed",
        factors=(1.0, 0.5, 0.25, 0.125),
        expected_order=1.0,
        parameter="contact_timeconst",
    )

    def check(self, p: StableRangeParams) -> None:
        if p.scan_high - p.scan_low < 2 * p.scan_step:
            raise InputError(
                f"the scan [{p.scan_low:g}, {p.scan_high:g}] m/s needs at least two steps of "
                f"scan_step = {p.scan_step:g} m/s"
            )

    def edit(self, spec: mujoco.MjSpec, p: StableRangeParams) -> None:
        common.set_contact(spec, p.contact_timeconst)

    def timestep(self, p: StableRangeParams) -> float:
        return common.timestep(p.contact_timeconst)

    def duration(self, p: StableRangeParams) -> float:
        return 1.5 * common.SETTLE_TIMECONSTS * p.contact_timeconst

    def initial_states(self, data: mujoco.MjData, p: StableRangeParams) -> Iterator[None]:
        common.start_rolling(data, REFERENCE_SPEED, 0.0)
        yield

    def measure(self, trajectories: list[Trajectory], p: StableRangeParams) -> dict[str, float]:
        (upright,) = trajectories
        steady = common.settled_index(upright, p.contact_timeconst)
        speeds = np.arange(p.scan_low, p.scan_high + 0.5 * p.scan_step, p.scan_step)
        gained, lost = stability_crossings(
            upright.model, upright.qpos[steady], upright.qvel[steady], speeds
        )
        if len(gained) != 1 or len(lost) != 1 or not gained[0] < lost[0]:
            raise ValueError(
                f"the scan {p.scan_low:g}-{p.scan_high:g} m/s found stability gained at "
                f"{gained} and lost at {lost} m/s, not one stable range"
            )
        return {"weave_speed": gained[0], "capsize_speed": lost[0]}

    def predict(self, p: StableRangeParams) -> dict[str, float]:
        return {"weave_speed": theory.weave_speed(), "capsize_speed": theory.capsize_speed()}
