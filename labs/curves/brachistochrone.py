"""The brachistochrone and the tautochrone: descent times along frictionless curves.

Housner & Hudson 9.13-9.14. Beads start at rest at the origin and slide to the point
(pi a, 2 a) below it: on the cycloid (the least time), a straight chute and a circular arc;
a fourth starts part way down the cycloid and arrives at the bottom at the same time as the
first (the tautochrone).

How a bead is held on its curve: each bead is one slide joint whose coordinate is the arc
length s along the curve, and the curve enters through the force along it,
m g d(depth)/ds, added at every RK4 stage through ``mjcb_passive``: the exact equation of
a bead on a frictionless curve, with no constraint to drift or stiffen. What it costs: the
curve's shape is not in the model (MuJoCo sees four particles on straight slides; the view
shows s along straight tracks, not the curves), one simulation thread, and the slope
d(depth)/ds written per curve. The end of each descent is its slide's range, the curve's
length, set in the model.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

from analytic import brachistochrone as theory
from labs.engine import measure
from labs.engine.overlays import Trail
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import BOUND, FLOOR, SAFETY, rk4_phase_error, roundoff

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory

#: steps in the cycloid's descent time: RK4's phase error (pi/100)^4/120 = 8e-9 on the
#: harmonic cycloid (w T = pi/2 at 50 steps)
STEPS_PER_DESCENT = 50
BEADS = ("cycloid", "cycloid_late", "chute", "arc")


def _curve_ends(model: mujoco.MjModel) -> tuple[float, ...]:
    """Each bead's end of descent (m of arc), its slide's upper range in ``model``, in the
    order of :data:`BEADS`: read once a model (a model's ranges never change; the binding's
    ``model.joint(name)`` is 4-8 us a call), the last model asked kept."""
    if _ENDS and _ENDS[0] is model:
        return _ENDS[1]
    ends = tuple(float(model.joint(bead).range[1]) for bead in BEADS)
    _ENDS[:] = [model, ends]
    return ends


#: the last model of :func:`_curve_ends` and its ends
_ENDS: list = []


@dataclass(frozen=True)
class BrachistochroneParams:
    a: float = param(
        1.0,
        unit="m",
        min=0.1,
        max=10.0,
        description="the cycloid's rolling radius: the end is $\\pi a$ across and $2 a$ down",
    )
    g: float = param(9.81, unit="m/s^2", min=1.0, max=30.0, description="gravity g")
    late_start: float = param(
        0.5,
        unit="1",
        min=0.0,
        max=0.95,
        description="the second cycloid bead's start, as a fraction of the arc to the bottom",
        state=True,
    )


def _slopes(p: BrachistochroneParams) -> tuple[float, float, float]:
    """(the chute's length, the arc's radius and start angle) for the callback."""
    return theory.chute_length(p.a), theory.arc_radius(p.a), theory.arc_start_angle(p.a)


def _rates(p: BrachistochroneParams) -> dict[str, float]:
    """The fastest rate in each descent (1/s): the cycloid's w = sqrt(g/(4a)); the arc's
    linearized sqrt(g/R)."""
    rate = math.sqrt(p.g / (4 * p.a))
    return {
        "cycloid_time": rate,
        "tautochrone_time": rate,
        "arc_time": math.sqrt(p.g / theory.arc_radius(p.a)),
    }


def _tolerance(name: str):  # noqa: ANN202 - a tolerance function for Quantity
    def tolerance(p: BrachistochroneParams, dt: float) -> float:
        return SAFETY * rk4_phase_error(_rates(p)[name], dt) + FLOOR

    return tolerance


def _chute_tolerance(p: BrachistochroneParams, dt: float) -> float:
    """Round-off alone: under a uniform acceleration RK4 is exact (s and v are polynomials
    of degree 2 and 1 in t) and so is the cubic Hermite crossing. Over the N steps to the
    arrival each step rounds v by at most ULPS_PER_STEP ulps (v off by 4 eps N v at most)
    and s by as many (4 eps N s), and s sums h times v's error (4 eps N s more, as
    v N h = 2 s): 8 eps N s. The crossing moves by ds/v, and s = v T/2 at the end, so T is
    off by 4 eps N relative; the slopes' error moves the root within one step by 4 eps N
    h/T = 4 eps; the crossing's own arithmetic (t_k + s h) and the closed form
    sqrt(pi^2 + 4) sqrt(a/g) add 4 ulps more."""
    arrival = math.ceil(theory.chute_time(p.a, p.g) / dt)
    return roundoff(arrival) + 2 * roundoff(1)


_CHUTE_REASON = (
    "uniform acceleration: RK4 and the cubic Hermite end crossing are exact on "
    f"$s = g \\sin\\beta \\, t^2/2$; {BOUND} round-off, each of the $N$ steps to the "
    "arrival rounds $s$ and $v$ by at most 4 ulps: $s$ off by $8 \\epsilon N s$, the "
    "arrival (at $s = v T/2$) by $4 \\epsilon N$ of $T$, plus $8 \\epsilon$ for the "
    "slopes, the crossing's arithmetic and the closed form (a worst case: round-off adds "
    "as a random walk)"
)


_REASON = (
    "RK4's phase error $(\\omega h)^4/120$ at the descent's rate ($\\omega^2 = g/(4a)$ on "
    "the cycloid, $g/R$ on the arc), x10, and "
    "the Hermite end crossing's floor $10^{-10}$"
)


@register
class Brachistochrone(System):
    name = "brachistochrone"
    title = "Brachistochrone and tautochrone: descent along curves"
    section = "9.13-9.14"
    run_covers = "the slowest bead's descent, the straight chute's, to the bottom"
    tags = ("Lagrange", "constraint", "applied force")
    model_file = "curves/brachistochrone.xml"
    Params = BrachistochroneParams
    named_elements = BEADS
    notes = (
        "Each bead is a slide joint in its curve's arc length $s$, driven by the force "
        "along the curve $m g\\, d(\\mathrm{depth})/ds$ through mjcb_passive: the curve's "
        "shape is not in the "
        "model, and the 3-D view shows s along four straight tracks (cycloid, cycloid from "
        "part way, chute, arc), not the curves. The descent ends at the slide's range, the "
        "curve's length ($4a$ on the cycloid). The cycloid is fastest ($\\pi \\sqrt{a/g}$), "
        "the arc "
        "1.2 % slower, the chute 18.5 %; from any start the cycloid bead arrives at the "
        "bottom in the same time."
    )
    quantities = (
        Quantity(
            "cycloid_time",
            "s",
            "descent along the cycloid from the cusp, $\\pi \\sqrt{a/g}$",
            "relative",
            _tolerance("cycloid_time"),
            _REASON,
        ),
        Quantity(
            "tautochrone_time",
            "s",
            "descent along the cycloid from part way down to the bottom, $\\pi \\sqrt{a/g}$",
            "relative",
            _tolerance("tautochrone_time"),
            _REASON,
        ),
        Quantity(
            "chute_time",
            "s",
            "descent down the straight chute, $\\sqrt{\\pi^2 + 4}\\, \\sqrt{a/g}$",
            "relative",
            _chute_tolerance,
            _CHUTE_REASON,
        ),
        Quantity(
            "arc_time",
            "s",
            "descent along the circular arc, $\\sqrt{R/g}\\, K(\\sin^2(\\varphi_0/2))$",
            "relative",
            _tolerance("arc_time"),
            _REASON,
        ),
    )
    convergence = Convergence("arc_time", factors=(4.0, 2.0, 1.0, 0.5), expected_order=4.0)
    overlays = tuple(
        Trail(bead, name=f"{bead}_track", role="marker", description=f"the {bead} bead's s")
        for bead in BEADS
    )
    #: the report's sweep: the tautochrone's time against its start, flat
    report_sweep = ("late_start", 0.0, 0.9, 10)

    def edit(self, spec: mujoco.MjSpec, p: BrachistochroneParams) -> None:
        lengths = {
            "cycloid": theory.cycloid_length(p.a),
            "cycloid_late": theory.cycloid_length(p.a),
            "chute": theory.chute_length(p.a),
            "arc": theory.arc_length(p.a),
        }
        for bead, length in lengths.items():
            spec.joint(bead).range = [0.0, length]

    def timestep(self, p: BrachistochroneParams) -> float:
        return theory.cycloid_time(p.a, p.g) / STEPS_PER_DESCENT

    def duration(self, p: BrachistochroneParams) -> float:
        # the slowest, the chute, and a few steps past its end
        return theory.chute_time(p.a, p.g) + 3 * self.timestep(p)

    def initial_states(self, data: mujoco.MjData, p: BrachistochroneParams) -> Iterator[None]:
        data.joint("cycloid_late").qpos = p.late_start * theory.cycloid_length(p.a)
        yield

    def passive_force(
        self, model: mujoco.MjModel, data: mujoco.MjData, p: BrachistochroneParams
    ) -> None:
        # the weight's component along each curve, m g d(depth)/ds, downhill positive
        chute, radius, start = _slopes(p)
        s = data.qpos.tolist()
        force = data.qfrc_passive
        mg = float(model.body_mass[1]) * p.g
        force[0] += mg * (1.0 - s[0] / (4.0 * p.a))
        force[1] += mg * (1.0 - s[1] / (4.0 * p.a))
        force[2] += mg * 2.0 * p.a / chute
        force[3] += mg * math.sin(start - s[3] / radius)

    def measure(self, trajectories: list[Trajectory], p: BrachistochroneParams) -> dict[str, float]:
        traj = trajectories[0]
        beads = len(BEADS)
        # each bead's first arrival at its curve's end, the four searched at once
        arrivals = measure.first_crossings(
            traj.time,
            traj.qpos[:, :beads],
            traj.qvel[:, :beads],
            _curve_ends(traj.model),
            direction=1,
        )
        times = {}
        for bead, arrival in zip(BEADS, arrivals, strict=True):
            if arrival is None:
                raise ValueError(f"the {bead} bead did not reach the end of its curve")
            times[bead] = arrival
        return {
            "cycloid_time": times["cycloid"],
            "tautochrone_time": times["cycloid_late"],
            "chute_time": times["chute"],
            "arc_time": times["arc"],
        }

    def predict(self, p: BrachistochroneParams) -> dict[str, float]:
        cycloid = theory.cycloid_time(p.a, p.g)
        return {
            "cycloid_time": cycloid,
            "tautochrone_time": cycloid,
            "chute_time": theory.chute_time(p.a, p.g),
            "arc_time": theory.arc_time(p.a, p.g),
        }
