"""A bead on a frictionless rod turning at a constant rate: r0 cosh(w t) and the Coriolis push.

Housner & Hudson 2.3. The rod turns about a vertical axis at w, held by a huge armature
started at the rate (see ``models/particles/bead_on_rod.xml``); the bead slides freely
along it from rest relative to the rod. Measured at ``at_time``: its distance along the
rod and its speed along it (from the slide joint), and the rod's push across itself (the
force sensor at the bead), which is the Coriolis force 2 m w r'; and the rod's rate drift.

Tolerances. Along the rod r'' = w^2 r: a growing mode e^{wt} and a decaying one. RK4
multiplies e^{wh} by its Taylor polynomial of degree 4, short by (w h)^5/120 a step, so after
t/h steps the growing mode is low by w t (w h)^4/120 (relative), which is the relative error
of r and r' once the decaying mode has faded. The side force is read between samples by
the cubic through the four nearest samples (it is sampled, with no derivative recorded):
its error is at most (9/16) h^4 |N^(4)|/24 = (w h)^4 (9/384) N for N ~ sinh(w t), and
nothing when ``at_time`` is a sample: the default step divides it into a multiple of 8
steps, at least 64, so it is one on every rung of the convergence study.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import bead_on_rod as theory
from labs.engine.errors import InputError
from labs.engine.extrema import hermite_at
from labs.engine.overlays import Ghost, Trail, Vector
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import (
    BOUND,
    SAFETY,
    default_steps,
    roundoff,
    roundoff_over_run,
)
from labs.particles.common import set_gravity, set_mass

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory

#: steps per 1/w
STEPS_PER_RADIAN = 40
#: the fewest steps the default run takes to at_time: 16 on the convergence study's
#: coarsest rung (4x the step), where RK4's node error k (w h)^5/120 is its asymptotic
#: w t (w h)^4/120. At 1 to 8 steps (a seeded point's step was twice at_time) the study
#: read order 5.90 and 2.77: the start is exact and the reading fell between samples
STEPS_TO_READING = 64
#: the default run's steps to at_time are a multiple of this: at_time is then a sample on
#: every rung of the study ((4, 2, 1, 1/2) x the step), read with no interpolation
#: kernel, whose (w h)^4 factor jumps with where at_time falls between two samples
READING_ON_RUNGS = 8
#: the study is refused where its finest rung's estimated error is under this many times
#: the run's round-off (the cradle's rule: every rung 10x above it)
ABOVE_ROUNDOFF = 10
#: the hinge's armature (kg m^2) that holds the rate: (I + m r^2) w is kept
ARMATURE = 1e12


@dataclass(frozen=True)
class BeadParams:
    rate: float = param(1.0, unit="rad/s", min=0.1, max=100.0, description="rod's rate w")
    start: float = param(
        0.1, unit="m", min=0.01, max=1.0, description="release distance $r_0$ along the rod"
    )
    rod_length: float = param(
        2.0, unit="m", min=0.1, max=10.0, description="rod length L (the bead must stay on)"
    )
    mass: float = param(1.0, unit="kg", min=0.01, max=100.0, description="bead mass m")
    at_time: float = param(
        2.0,
        unit="s",
        min=0.001,
        max=100.0,
        description="time after release at which r, $r'$ and the side force are read",
        state=True,
    )


def _node_errors(p: BeadParams, dt: float, k: np.ndarray) -> tuple[np.ndarray, ...]:
    """RK4's leading-order errors of r, r' and r'' at samples k: RK4 lowers the growing
    mode e^{wt} and raises the decaying one by f_k = k (w h)^5/120 after k steps, so
    r = r0 (cosh w t - f_k sinh w t), r' = r0 w (sinh w t - f_k cosh w t) and
    r'' = w^2 r (the errors: minus the f_k terms)."""
    t = k * dt
    f = k * (p.rate * dt) ** 5 / 120
    dr = -p.start * f * np.sinh(p.rate * t)
    dv = -p.start * p.rate * f * np.cosh(p.rate * t)
    return dr, dv, p.rate**2 * dr


def _interpolated_rk4_error(p: BeadParams, dt: float) -> dict[str, float]:
    """RK4's errors of the three readings at ``at_time``, relative: the node errors of
    :func:`_node_errors` carried through the very interpolation the measurement uses (the
    cubic Hermite for r from (r, r'), for r' from (r', r''); the cubic through four
    samples for the force 2 m w r'). In the continuous limit this is w t (w h)^4/120
    times tanh(w t) (r) or coth(w t) (r', N); inside the first steps it is smaller (the
    start is exact), where the continuous form was 181x the speed's error at a seeded
    point 1.4e-4 of a step in."""
    s = p.at_time / dt
    k0 = min(int(math.floor(s)), default_steps(p, dt) - 1)
    u = s - k0
    nodes = np.array([k0, k0 + 1], dtype=float)
    dr, dv, da = _node_errors(p, dt, nodes)
    h00, h10 = 2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u
    h01, h11 = -2 * u**3 + 3 * u**2, u**3 - u**2
    r_error = h00 * dr[0] + h01 * dr[1] + dt * (h10 * dv[0] + h11 * dv[1])
    v_error = h00 * dv[0] + h01 * dv[1] + dt * (h10 * da[0] + h11 * da[1])
    times = _sample_times(p, dt)
    k = int(np.clip(np.searchsorted(times, p.at_time) - 2, 0, times.size - 4))
    four = np.arange(k, k + 4, dtype=float)
    weights = np.array(
        [np.prod([(s - b) / (a - b) for b in four if b != a]) for a in four], dtype=float
    )
    force_error = float(weights @ _node_errors(p, dt, four)[1])  # N = 2 m w r': relative
    t = np.array([p.at_time])
    r = float(theory.distance(p.start, p.rate, t)[0])
    v = float(theory.radial_speed(p.start, p.rate, t)[0])
    return {
        "distance": abs(float(r_error)) / r,
        "radial_speed": abs(float(v_error)) / v,
        "side_force": abs(force_error) / v,
    }


def _sample_times(p: BeadParams, dt: float) -> np.ndarray:
    """The default run's sample times, k h for k = 0..N."""
    return np.arange(default_steps(p, dt) + 1) * dt


def _hermite_kernel(p: BeadParams, dt: float) -> float:
    """(t - t_k)^2 (t_k+1 - t)^2 / (24 h^4) at t = at_time, t_k <= t < t_k+1: the cubic
    Hermite interpolant of f from values and slopes at two samples errs by f^(4)(xi) times
    this h^4 (at most 1/384, at mid-step; none on a sample; 1.4e-4 of a step in, at a
    seeded point, the worst case 1/384 was 1e4x the error)."""
    s = (p.at_time / dt) % 1.0
    s = 0.0 if min(s, 1 - s) < 1e-9 else s
    return s * s * (1 - s) ** 2 / 24


def _four_point_kernel(p: BeadParams, dt: float) -> float:
    """|prod_j (t - t_j)| / (24 h^4) at t = at_time over the four samples the side force's
    cubic goes through (as :meth:`BeadOnRod.measure` picks them): the cubic through four
    points errs by f^(4)(xi) times this h^4 (at most 9/384 between the middle two)."""
    times = _sample_times(p, dt)
    k = int(np.clip(np.searchsorted(times, p.at_time) - 2, 0, times.size - 4))
    return float(abs(np.prod(p.at_time - times[k : k + 4]))) / (24 * dt**4)


def _between_samples(p: BeadParams, dt: float, kernel: float) -> float:
    """An interpolation's error off the sample grid, kernel (w h)^4 (the fourth derivative
    of cosh or sinh over itself is w^4)."""
    return kernel * (p.rate * dt) ** 4


def _roundoff(p: BeadParams, dt: float) -> float:
    """The run's round-off and the interpolation's few operations, 4 eps (N + 4)."""
    return roundoff(default_steps(p, dt) + 4)


def _distance_tolerance(p: BeadParams, dt: float) -> float:
    """r = r0 (e^{wt} + e^{-wt})/2: RK4 lowers the growing mode and raises the decaying
    one by the same fraction, so r is off by that fraction times tanh(w t), as the
    samples carry it through the interpolation (:func:`_interpolated_rk4_error`); the cubic
    Hermite between samples adds its kernel (:func:`_hermite_kernel`) (w h)^4; x SAFETY,
    plus round-off."""
    return SAFETY * (
        _interpolated_rk4_error(p, dt)["distance"] + _between_samples(p, dt, _hermite_kernel(p, dt))
    ) + _roundoff(p, dt)


def _speed_tolerance(p: BeadParams, dt: float) -> float:
    """r' = r0 w (e^{wt} - e^{-wt})/2: off by the same fraction times coth(w t), through the
    interpolation (:func:`_interpolated_rk4_error`); the cubic
    Hermite between samples adds its kernel (w h)^4; x SAFETY, plus round-off."""
    wt, wh = p.rate * p.at_time, p.rate * dt
    # the Hermite error takes the fourth derivative anywhere in the interval: up to one
    # step later, sinh(w (t + h))/sinh(w t) times its value at t
    spread = math.sinh(wt + wh) / math.sinh(wt)
    return SAFETY * (
        _interpolated_rk4_error(p, dt)["radial_speed"]
        + spread * _between_samples(p, dt, _hermite_kernel(p, dt))
    ) + _roundoff(p, dt)


def armature_push_deficit(p: BeadParams) -> float:
    """The side force's relative shortfall on a rod whose rate the armature I holds (the
    textbook's rod turns at exactly w): the hinge keeps (I + m r^2) w, so the rod slows
    at w' = -2 m r r' w/(I + m r^2) and the bead's acceleration across the rod,
    2 r' w + r w', is 2 r' w I/(I + m r^2), short by m r^2/I; w itself has fallen by
    m (r^2 - r0^2)/I. Together m (2 r^2 - r0^2)/I, with r at at_time. 2.2e-11 at a seeded
    point (m = 31 kg, r = 0.84 m), measured 2.2232e-11 against 2.2217e-11 of m r^2/I;
    1.0e-10 at m = 100 kg, r0 = 1 m, both read early (r ~ r0), where the run's other
    errors are round-off; 1.4e-13 at the defaults."""
    r = float(theory.distance(p.start, p.rate, np.array([p.at_time]))[0])
    return p.mass * (2 * r * r - p.start**2) / ARMATURE


def _force_tolerance(p: BeadParams, dt: float) -> float:
    """N = 2 m w r': the error of r', and between samples that of the cubic through the
    four nearest, its kernel (:func:`_four_point_kernel`) (w h)^4 max N over them (at most
    9/384), and the armature's shortfall (:func:`armature_push_deficit`); x SAFETY, plus
    round-off."""
    wt, wh = p.rate * p.at_time, p.rate * dt
    # the four samples reach up to three steps past at_time (two past it, one before, in
    # the run's interior; three at its start), where N^(4) is sinh(w (t + 3h))/sinh(w t)
    # times its value at t
    spread = math.sinh(wt + 3 * wh) / math.sinh(wt)
    return SAFETY * (
        _interpolated_rk4_error(p, dt)["side_force"]
        + spread * _between_samples(p, dt, _four_point_kernel(p, dt))
        + armature_push_deficit(p)
    ) + _roundoff(p, dt)


def rate_drift_estimate(p: BeadParams, dt: float) -> float:
    """The rod's relative slowing by the run's end: the hinge keeps (I + m r^2) w, so
    w/w0 = (I + m r0^2)/(I + m r^2) and w falls by m (r^2 - r0^2)/I (I the armature, the
    rod's own inertia 1e-12 of it), with r = r0 cosh(w T) at the run's last sample T
    (r grows monotonically, so the largest drift is the last). T is the later of the
    default run's end and the end of a run at the step's own duration (an --accuracy
    run's, two of its steps past at_time): the bound covers either run."""
    own = BeadOnRod().duration_for(p, dt)
    end = max(default_steps(p, dt), math.ceil(own / dt - 1e-9)) * dt
    reach = float(theory.distance(p.start, p.rate, np.array([end]))[0])
    return p.mass * (reach**2 - p.start**2) / ARMATURE


def _rate_tolerance(p: BeadParams, dt: float) -> float:
    """SAFETY x the armature's drift, plus the round-off bound on w: each step adds
    h w' (w' ~ 1e-12 w) into w and rounds it, at most ULPS_PER_STEP ulps of w a step,
    linear in the run's steps."""
    return SAFETY * rate_drift_estimate(p, dt) + roundoff_over_run(p, dt)


_RK4_REASON = (
    "RK4 is short on the growing mode $e^{\\omega t}$ by $(\\omega h)^5/120$ a step: "
    "$\\omega t (\\omega h)^4/120$ by then; x5, plus the interpolation's kernel at the "
    f"reading time and round-off, $4 \\epsilon (N + 4)$: {BOUND} read on a sample early "
    "in a run, RK4's and the interpolation's errors vanish and the rounding, which adds "
    "as $\\sqrt{N}$, is bounded by N ulps"
)


@register
class BeadOnRod(System):
    name = "bead_on_rod"
    title = "Bead on a uniformly rotating frictionless rod"
    section = "2.3"
    run_covers = "up to at_time, where r, r' and the side force are read, and two steps past it"
    tags = ("particles", "rotating frame", "Coriolis")
    model_file = "particles/bead_on_rod.xml"
    Params = BeadParams
    named_elements = (
        "rod",
        "bead",
        "spin",
        "slide",
        "r",
        "r_rate",
        "rate",
        "rod_push",
        "post",
    )
    notes = (
        "Released at rest relative to the rod, the bead moves out as "
        "$r_0 \\cosh(\\omega t)$: no force acts along a frictionless rod, and in the rod's "
        "frame the centrifugal $m \\omega^2 r$ pushes it out. The rod pushes it sideways "
        "with the Coriolis force $2 m \\omega \\dot r$ (the "
        "force sensor at the bead). The rate is held constant by a huge armature on the "
        "rod's hinge ($10^{12}$ kg m²) started at the rate: a body moved as a mocap body "
        "carries no velocity into the dynamics, and a velocity actuator stiff enough to "
        "hold $\\omega$ to $10^{-12}$ would need a gain far beyond RK4's stability at this "
        "step. The "
        "hinge keeps $(I + m r^2) \\omega$, so $\\omega$ falls by at most "
        "$m L^2/10^{12}$. A time at which the "
        "bead would be off the end of the rod is refused."
    )
    quantities = (
        Quantity(
            "distance",
            "m",
            "r along the rod at at_time",
            "relative",
            _distance_tolerance,
            _RK4_REASON.replace("by then", "by then, times $\\tanh \\omega t$"),
        ),
        Quantity(
            "radial_speed",
            "m/s",
            "$r'$ along the rod at at_time",
            "relative",
            _speed_tolerance,
            _RK4_REASON.replace("by then", "by then, times $\\coth \\omega t$"),
        ),
        Quantity(
            "side_force",
            "N",
            "the rod's push across itself at at_time (force sensor)",
            "relative",
            _force_tolerance,
            _RK4_REASON.replace("by then", "by then, times $\\coth \\omega t$")
            + "; the cubic through four samples errs by at most $(\\omega h)^4 \\, 9/384$; "
            "the armature $I$ that holds the rate lets the rod slow as the bead moves out, "
            "so the push is short by $m (2 r^2 - r_0^2)/I$",
        ),
        Quantity(
            "rate_drift",
            "1",
            "$\\max |\\omega - \\omega_0|/\\omega_0$ of the rod over the run",
            "absolute",
            _rate_tolerance,
            "the armature $I$ keeps $(I + m r^2) \\omega$: $\\omega$ falls by "
            "$m (r^2 - r_0^2)/I$ by the run's end, x5; "
            f"{BOUND} round-off: each step adds $h \\dot\\omega$ into $\\omega$ and rounds it "
            "by at most 4 ulps, $4 \\epsilon N$ over the run's $N$ steps (a worst case: "
            "it adds as a random walk)",
        ),
    )
    convergence = Convergence("distance", factors=(4.0, 2.0, 1.0, 0.5), expected_order=4.0)
    overlays = (
        Trail("bead", name="bead_path", role="bob", description="the bead's spiral path"),
        Ghost(
            "exact_ghost",
            qpos="analytic_qpos",
            role="marker",
            opacity=0.3,
            description="the closed form r0 cosh(w t) on the rod turning at w",
        ),
        Vector(
            "rod_push",
            at="bead",
            kind="sensor",
            sensor="bead_acc",
            scale=lambda p: 0.25 * p.rod_length / (p.rate**2 * p.rod_length),
            unit="m/s^2",
            description="the bead's acceleration (the rod's push over m, with g's offset "
            "upward); ω² L draws L/4",
        ),
    )
    #: the report's sweep: the distance against the reading time, the cosh curve
    report_sweep = ("at_time", 0.2, 2.6, 13)

    def check(self, p: BeadParams) -> None:
        if p.start >= p.rod_length:
            raise InputError(
                f"start = {p.start:g} m must be less than rod_length = {p.rod_length:g} m"
            )
        leaves = theory.time_to_reach(p.start, p.rate, p.rod_length)
        if p.at_time > leaves:
            raise InputError(
                f"at_time = {p.at_time:g} s is after the bead leaves the end of the rod "
                f"(r = L at {leaves:.4g} s): choose a smaller at_time or a longer rod"
            )

    def edit(self, spec: mujoco.MjSpec, p: BeadParams) -> None:
        set_gravity(spec, 9.81)
        set_mass(spec, "bead", p.mass)
        spec.joint("spin").armature = ARMATURE
        spec.geom("rod").fromto = [0, 0, 0, p.rod_length, 0, 0]

    def timestep(self, p: BeadParams) -> float:
        """at_time / N: N steps to the reading, at least :data:`STEPS_TO_READING` and
        1/(w h) >= :data:`STEPS_PER_RADIAN`, a multiple of :data:`READING_ON_RUNGS` (at
        the defaults N = 80, h = 1/40 s, as 1/(40 w))."""
        steps = max(
            STEPS_TO_READING,
            READING_ON_RUNGS
            * math.ceil(p.at_time * p.rate * STEPS_PER_RADIAN / READING_ON_RUNGS - 1e-9),
        )
        return p.at_time / steps

    def convergence_at(self, p: BeadParams) -> Convergence:
        """The default ladder, refused where its finest rung's RK4 error of the distance
        (at_time a sample: the node error, w t (w h)^4/120 tanh(w t) relative) is under
        :data:`ABOVE_ROUNDOFF` x the run's round-off: a reading so early or a rate so slow
        that the rungs' errors are round-off (a seeded point: w t = 0.0126, 1e-13)."""
        study = super().convergence_at(p)
        finest = self.timestep(p) * min(study.factors)
        error = _interpolated_rk4_error(p, finest)["distance"]
        floor = ABOVE_ROUNDOFF * _roundoff(p, finest)
        if not error >= floor:
            raise InputError(
                f"bead_on_rod: at rate = {p.rate:g} rad/s and at_time = {p.at_time:g} s "
                f"(w t = {p.rate * p.at_time:.3g}) RK4's error of the distance on the "
                f"convergence study's finest rung, {error:.2g}, is under {ABOVE_ROUNDOFF}x "
                f"the run's round-off ({floor:.2g}): the study cannot show its order; "
                "choose a later at_time or a faster rate"
            )
        return study

    def duration(self, p: BeadParams) -> float:
        return self.duration_for(p, self.timestep(p))

    def duration_for(self, p: BeadParams, dt: float) -> float:
        # two steps past at_time at the run's own step (an --accuracy coarser than the
        # default moves it), so that the four samples around it are in the run
        return p.at_time + 2 * dt

    def initial_states(self, data: mujoco.MjData, p: BeadParams) -> Iterator[None]:
        data.joint("spin").qvel = p.rate
        data.joint("slide").qpos = p.start
        yield

    def measure(self, trajectories: list[Trajectory], p: BeadParams) -> dict[str, float]:
        traj = trajectories[0]
        t = traj.time
        r, speed, rate = traj.sensor("r"), traj.sensor("r_rate"), traj.sensor("rate")
        # along the rod the bead's acceleration is r'' = (radial part of a) + w^2 r; the
        # radial part is the rod's x-axis component of framelinacc: zero with no force
        # along a frictionless rod, and read, not assumed
        angle = traj.qpos[:, 0]
        acc = traj.sensor("bead_acc")
        along = acc[:, 0] * np.cos(angle) + acc[:, 1] * np.sin(angle)
        r_acc = along + rate**2 * r
        at = np.array([p.at_time])
        push = traj.sensor("rod_push")[:, 1]
        if t.size < 4 or t[-1] < p.at_time + traj.timestep * (1 - 1e-9):
            raise ValueError(
                "the side force is read on the four samples around at_time: the run must "
                "go at least one step past it"
            )
        k = int(np.clip(np.searchsorted(t, p.at_time) - 2, 0, t.size - 4))
        window = slice(k, k + 4)
        # in units of the step, so that the fit is well conditioned at any timestep
        coefficients = np.polyfit((t[window] - p.at_time) / traj.timestep, push[window], 3)
        return {
            "distance": float(hermite_at(t, r, speed, at)[0]),
            "radial_speed": float(hermite_at(t, speed, r_acc, at)[0]),
            "side_force": float(coefficients[-1]),
            "rate_drift": float(np.max(np.abs(rate - rate[0])) / rate[0]),
        }

    def predict(self, p: BeadParams) -> dict[str, float]:
        t = np.array([p.at_time])
        return {
            "distance": float(theory.distance(p.start, p.rate, t)[0]),
            "radial_speed": float(theory.radial_speed(p.start, p.rate, t)[0]),
            "side_force": float(theory.side_force(p.mass, p.start, p.rate, t)[0]),
            "rate_drift": 0.0,
        }

    def analytic_qpos(self, p: BeadParams, t: np.ndarray) -> np.ndarray:
        """The rod at w t and the bead at r0 cosh(w t) as (spin, slide) qpos, (n, 2)."""
        return np.column_stack([p.rate * np.asarray(t), theory.distance(p.start, p.rate, t)])
