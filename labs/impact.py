"""Impacts as contact labs: bouncing ball, two spheres, oblique impact, cradle, struck rod.

Housner & Hudson 4.4 (impact, restitution) and 7.10 (a hinged body struck: the center of
percussion). The textbook's impacts are instantaneous, with a coefficient of restitution
e. MuJoCo's contact is a spring-dashpot that cannot pull (analytic/impact.py): it lasts a
time of order t_c = pi / sqrt(k), the bodies overlap by millimetres, and its e follows
from the damping ratio by a closed form that is not the textbook spring-dashpot's. Each
lab asks for e, sets ``solref = "-k -b"`` on BOTH geoms from that closed form, and
compares the simulation with the contact's own closed form (tight) and with the ideal
textbook impact (the gap reported, with its reason).

Numerics, measured and derived (RK4, the integrator of every lab here):

* Inside a contact the motion is a linear oscillator: RK4's relative error after M steps
  per force phase is about (w h)^4 / 120 per unit of w t, w = sqrt(k) (x SAFETY).
* The force switches on with a jump (the dashpot's b v at touch-down). RK4 evaluates
  contacts at its stages, so a touch-down inside a step gives an O(h) error: the stages
  after the jump carry weights 5/6 or 1/6 instead of 1 - s, off by at most 1/3 of the
  step (a plain RK4 on the same law: 0.24 at most over 41 step sizes; MuJoCo measured
  up to 0.36, its stages straddling the jump at their own positions), bounded here by
  1/2: the separating speed errs by up to (b + g/v) h / 2 of the impact speed: the
  bounces after the first one carry this. A force that ends with a jump (a light
  damper under a load leaves the overlap still pushing) costs the same, f h / 2. The
  first impact of each case starts at touch-down on the step grid (overlap 1e-12 m, in
  the closed form too), so it does not.
* The force ends with a kink (it reaches zero and stays there). A kink inside a step
  costs RK4 an O(h^2) error, at most |df/dt| h^2 / 8 in velocity (the step's quadrature
  of a function with a slope jump). The default timestep puts the first impact's
  release exactly on a step boundary (h = force time / M), so it costs nothing there
  and the convergence study sees RK4's fourth order.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from functools import lru_cache

import mujoco
import numpy as np

from analytic import impact as theory
from analytic import pendulum as pendulum_theory
from labs.engine import measure
from labs.engine.errors import InputError
from labs.engine.overlays import Ghost, Plot, Trail, Vector
from labs.engine.simulate import Trajectory
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import BOUND, FLOOR, SAFETY, rk4_phase_error, roundoff_over_run

#: the contact's impedance d, constant (solimp = "d d width midpoint power")
IMPEDANCE = 0.99
SOLIMP = (IMPEDANCE, IMPEDANCE, 0.001, 0.5, 2.0)
#: each case's first contact starts this far inside (m): touch-down on the step grid
START_OVERLAP = 1e-12
#: the share of a step by which RK4's stages can mis-weigh a jump of the contact force
#: (module docstring: 1/3 from the weights, up to 0.36 measured in MuJoCo)
JUMP_FRACTION = 0.5
#: the fewest steps per contact half period t_c = pi/sqrt(k) the labs accept (FIDELITY.md:
#: at 3 steps a bounce gave 0.891 for 0.857; too stiff a contact injected energy)
MIN_STEPS_PER_CONTACT = 30


@dataclass(frozen=True)
class ContactParams:
    restitution: float = param(
        0.7,
        unit="1",
        min=0.05,
        max=1.0,
        description="coefficient of restitution e asked of the contact "
        "(solref is computed from it)",
    )
    contact_time: float = param(
        0.01,
        unit="s",
        min=1e-3,
        max=0.05,
        description=(
            "undamped half period $t_c = \\pi/\\sqrt{k}$ of the contact spring (k per unit mass)"
        ),
    )
    steps_per_contact: float = param(
        96.0,
        unit="1",
        min=1.0,
        max=2000.0,
        description="timesteps per t_c (at least 30: a shorter contact is not resolved)",
    )


def check_contact(p: ContactParams) -> None:
    """Refuse a contact the timestep cannot resolve: pi/sqrt(k) >= 30 dt."""
    if p.steps_per_contact < MIN_STEPS_PER_CONTACT:
        raise InputError(
            f"steps_per_contact = {p.steps_per_contact:g}: a contact of $t_c = \\pi/\\sqrt{{k}}$ = "
            f"{p.contact_time:g} s needs at least {MIN_STEPS_PER_CONTACT} timesteps "
            f"(dt <= {p.contact_time / MIN_STEPS_PER_CONTACT:.3g} s); fewer and the contact "
            "is unresolved: restitution errs by percents and a stiff contact gains energy"
        )


def check_depth(depth: float, limit: float, what: str) -> None:
    """Refuse an impact whose overlap reaches ``limit``: the contact's distance is linear in
    the motion only while the bodies' centres have not crossed, and an impact that deep is
    no model of a brief collision; stiffen the contact (shorter contact_time) or slow it."""
    if depth > limit:
        raise InputError(
            f"contact_time / speed: the {what} would overlap by {1000 * depth:.3g} mm, more "
            f"than {1000 * limit:.3g} mm (half the radii it may use); lower contact_time "
            "(a stiffer contact) or the impact speed"
        )


def solref(p: ContactParams) -> tuple[float, float]:
    """MuJoCo's direct solref (-k, -b) for the asked restitution and contact time."""
    return theory.solref_for_restitution(p.restitution, p.contact_time)


def stiffness_damping(p: ContactParams) -> tuple[float, float]:
    """(k [1/s^2], b [1/s]) of the contact."""
    minus_k, minus_b = solref(p)
    return -minus_k, -minus_b


def set_contact(spec: mujoco.MjSpec, p: ContactParams, geoms: tuple[str, ...]) -> None:
    """solref and solimp on every geom named (BOTH geoms of a contact: MuJoCo mixes them)."""
    ref = list(solref(p))
    for name in geoms:
        geom = spec.geom(name)
        geom.solref = ref
        geom.solimp = list(SOLIMP)


def aligned_timestep(p: ContactParams, force_time: float) -> float:
    """h = force_time / M, M the multiple of 8 nearest steps_per_contact x force_time / t_c:
    about steps_per_contact steps per t_c, with the release of the reference impact on a
    step boundary for every factor (4, 2, 1, 1/2) of the convergence ladder."""
    steps = max(8, 8 * round(p.steps_per_contact * force_time / p.contact_time / 8))
    return force_time / steps


def rk4_contact_error(p: ContactParams, dt: float) -> float:
    """SAFETY x (w h)^4 / 120: RK4's error over one contact, relative to the impact speed
    (the scale of the contact's velocities; over an exit speed e v divide by e)."""
    k, _ = stiffness_damping(p)
    return SAFETY * rk4_phase_error(math.sqrt(k), dt) + FLOOR


def onset_error(p: ContactParams, dt: float, speed: float, load: float = 0.0) -> float:
    """Bound on the error of the separating speed, relative to the impact speed, when the
    touch-down falls inside a step: the force jumps by (b v + d g) and RK4's stages miss
    up to half the step: (b + g/v) h / 2 (module docstring)."""
    _, b = stiffness_damping(p)
    return (b + load / speed) * dt * JUMP_FRACTION


def kink_error(p: ContactParams, dt: float, speed: float, load: float = 0.0) -> float:
    """Bound on the relative error of the separating speed when the force's end falls
    inside a step: |df/dt| h^2 / 8 over the separating speed (module docstring). When the
    overlap ends while the contact still pushes (a light damper under a load), the force
    jumps instead and the bound is the touch-down's, f h / 2, on or off the grid (RK4's
    last stage may fall on either side)."""
    k, b = stiffness_damping(p)
    response = theory.contact_response(speed, k, b, impedance=IMPEDANCE, load=load)
    if response.force_at_release > 0:
        return response.force_at_release * dt * JUMP_FRACTION / response.exit_speed
    return abs(response.force_rate_at_release) * dt**2 / 8 / response.exit_speed


def _release_on_grid(response: theory.ContactResponse, dt: float) -> bool:
    """The force's end falls on a step boundary (and is a kink, not a jump)."""
    return response.force_at_release == 0 and _aligned(response.force_time, dt)


def _aligned(force_time: float, dt: float) -> bool:
    steps = force_time / dt
    return abs(steps - round(steps)) < 1e-6 * steps


# ---- bouncing ball -----------------------------------------------------------------------


@dataclass(frozen=True)
class BallParams(ContactParams):
    impact_speed: float = param(
        2.0,
        unit="m/s",
        min=0.2,
        max=10.0,
        description="speed v0 at the first touch-down (a drop from $h_0 = v_0^2/(2 g)$)",
    )
    bounces: float = param(
        4.0, unit="1", min=2.0, max=8.0, description="number of bounces followed", integer=True
    )
    g: float = param(9.81, unit="m/s^2", min=1.0, max=30.0, description="gravity g")


BALL_RADIUS = 0.05
#: the second case's impact speed, as a fraction of the first's
SLOW = 0.5
#: the largest g / (sqrt(k) v) of a bounce the lab follows: beyond it gravity during the
#: contact dominates and the ball soon stops bouncing (it rests in the soft floor)
MAX_LOAD_RATIO = 0.25


def _ball_sequence(p: BallParams, speed: float) -> theory.BounceSequence:
    k, b = stiffness_damping(p)
    return theory.bounce_sequence(speed, int(p.bounces), k, b, impedance=IMPEDANCE, g=p.g)


def _ball_response(p: BallParams, speed: float) -> theory.ContactResponse:
    k, b = stiffness_damping(p)
    return theory.contact_response(
        speed, k, b, impedance=IMPEDANCE, load=p.g, start_depth=-START_OVERLAP
    )


def _ball_first_tolerance(p: BallParams, dt: float, speed: float) -> float:
    """RK4 over the contact, plus the kink term when the release is not on the grid."""
    response = _ball_response(p, speed)
    tolerance = rk4_contact_error(p, dt) / response.restitution
    if not _release_on_grid(response, dt):
        tolerance += kink_error(p, dt, speed, p.g)
    return tolerance


def _ball_sequence_tolerance(p: BallParams, dt: float) -> float:
    """Relative error bound on the n-th apex height: twice the sum of every impact's
    separating-speed bound (height ~ v^2): the first impact's, then for each later one
    the touch-down (onset) and release (kink) terms, both inside a step."""
    seq = _ball_sequence(p, p.impact_speed)
    total = _ball_first_tolerance(p, dt, p.impact_speed)
    for v, e in zip(seq.impact_speeds[1:], seq.restitutions[1:], strict=True):
        total += (onset_error(p, dt, v, p.g) + rk4_contact_error(p, dt)) / e + kink_error(
            p, dt, v, p.g
        )
    return 2 * total


@register
class BouncingBall(System):
    name = "bouncing_ball"
    title = "Bouncing ball: MuJoCo's coefficient of restitution"
    section = "4.4"
    tags = ("impact", "core", "contact")
    model_file = "impact/ball.xml"
    Params = BallParams
    integrator = "RK4"
    named_elements = ("ball", "floor", "ball_pos", "ball_vel")
    overlays = (
        Trail("ball", name="ball_path", role="ball", description="the ball's centre"),
        Ghost(
            "ideal_ghost",
            qpos="analytic_qpos",
            role="marker",
            opacity=0.35,
            description="the textbook's ball: instantaneous impacts with the asked e",
        ),
        Vector(
            "velocity",
            at="ball",
            kind="sensor",
            sensor="ball_vel",
            scale=0.05,
            unit="m/s",
            description="the ball's velocity; 1 m/s draws 5 cm",
        ),
    )
    notes = (
        "Textbook: an instantaneous impact with e = v_out / v_in, bounce heights "
        "h_n = $e^{2n}$ h0, touch-downs 2 e^n v0 / g apart. MuJoCo: a spring-dashpot contact "
        "that cannot pull; its e depends on the damping ratio alone, "
        "e = exp(-(zeta/sqrt(1-zeta^2)) (pi - 2 asin zeta)) (zeta < 1), so the lab asks for "
        "e and solves for zeta (e = 0.7: zeta = 0.1222; the textbook spring-dashpot formula "
        "exp(-zeta pi/sqrt(1-zeta^2)) would give 0.679). Where the soft contact parts from "
        "the ideal: (1) gravity acts during the contact and the contact ends when the "
        "force reaches zero, so e is lower for slow impacts (0.6963 at 2 m/s and 0.6930 at "
        "1 m/s for e = 0.7, t_c = 10 ms) and the heights fall a little faster than $e^{2n}$; "
        "(2) the contact lasts about t_c (10.07 ms at 2 m/s), added to every flight; (3) "
        "the ball sinks into the floor (5.3 mm at 2 m/s) and rests 1 - d = 1 % of g / k "
        "deep; the heights are measured from the touching position, where the contact "
        "starts, so the sinking does not bias them. Bounces after the first touch down "
        "between steps, which costs RK4 an O(h) error bounded in the tolerances."
    )
    quantities = (
        Quantity(
            "restitution",
            "1",
            "e of the first impact at v0 (exit / impact speed)",
            "relative",
            lambda p, dt: _ball_first_tolerance(p, dt, p.impact_speed),
            "RK4 on the contact oscillator, $5 (\\omega h)^4/120$; release on a step boundary "
            "(else + $|df/dt|\\, h^2/8v$)",
        ),
        Quantity(
            "restitution_slow",
            "1",
            "e of the first impact at v0/2",
            "relative",
            lambda p, dt: _ball_first_tolerance(p, dt, SLOW * p.impact_speed),
            "RK4 on the contact, plus the release kink inside a step, $|df/dt|\\, h^2/8v$",
        ),
        Quantity(
            "gravity_shift",
            "1",
            "e at v0 minus the e asked (gravity during the contact; 0 for the ideal impact)",
            "absolute",
            lambda p, dt: p.restitution * _ball_first_tolerance(p, dt, p.impact_speed),
            "the restitution's tolerance, in absolute terms",
        ),
        Quantity(
            "max_penetration",
            "m",
            "deepest overlap of the first impact",
            "relative",
            lambda p, dt: (
                (math.sqrt(stiffness_damping(p)[0]) * dt) ** 2 / 8
                + _ball_first_tolerance(p, dt, p.impact_speed)
            ),
            "the deepest sample misses the minimum by at most $(\\omega h)^2/8$ (parabola "
            "through the samples), plus RK4's error",
        ),
        Quantity(
            "contact_duration",
            "s",
            "first contact, touch-down to lift-off",
            "relative",
            lambda p, dt: 2 * _ball_first_tolerance(p, dt, p.impact_speed),
            "lift-off from the Hermite crossing ($O(h^4)$); the exit speed's error, x2",
        ),
        Quantity(
            "height_ratio",
            "1",
            "apex after the last bounce over $h_0 = v_0^2/(2g)$",
            "relative",
            lambda p, dt: _ball_sequence_tolerance(p, dt),
            "2 x the sum over the bounces of the exit-speed bounds: RK4, touch-down "
            "$(b + g/v)\\, h/2$ and release $|df/dt|\\, h^2/8$ inside a step",
        ),
        Quantity(
            "textbook_gap",
            "1",
            "height ratio / $e^{2n}$ - 1: the distance to the ideal h_n = $e^{2n}$ h0",
            "absolute",
            lambda p, dt: (
                _ball_sequence_tolerance(p, dt)
                * _ball_sequence(p, p.impact_speed).apex_heights[-1]
                / theory.ideal_bounce_heights(1.0, p.restitution, int(p.bounces))[-1]
                * p.g
                * 2
                / p.impact_speed**2
            ),
            "the height ratio's tolerance over $e^{2n}$",
        ),
        Quantity(
            "bounce_interval",
            "s",
            "first to last touch-down",
            "relative",
            lambda p, dt: _ball_sequence_tolerance(p, dt) / 2 + 1e-9,
            "flights go as the exit speeds: half the height tolerance",
        ),
    )
    convergence = Convergence("restitution", factors=(4.0, 2.0, 1.0, 0.5), expected_order=4.0)

    def check(self, p: BallParams) -> None:
        check_contact(p)
        for speed in (p.impact_speed, SLOW * p.impact_speed):
            try:
                _ball_sequence(p, speed)
            except ValueError:
                raise InputError(
                    f"impact_speed = {p.impact_speed:g} m/s: the ball stops bouncing within "
                    f"{int(p.bounces)} bounces (g (1 - d) / k and the release overlap are "
                    "comparable to its flight); raise impact_speed or restitution"
                ) from None
        check_depth(
            _ball_response(p, p.impact_speed).max_penetration, BALL_RADIUS / 2, "ball and floor"
        )
        k, _ = stiffness_damping(p)
        last = _ball_sequence(p, SLOW * p.impact_speed).impact_speeds[-1]
        load = p.g / (math.sqrt(k) * last)
        if load > MAX_LOAD_RATIO:
            raise InputError(
                f"impact_speed / bounces: the last bounce lands at {last:.3g} m/s, where "
                f"gravity during the contact, g / (sqrt(k) v) = {load:.2f}, exceeds "
                f"{MAX_LOAD_RATIO:g}: the ball is nearly resting, not bouncing; fewer "
                "bounces, a faster drop or a stiffer contact"
            )

    def edit(self, spec: mujoco.MjSpec, p: BallParams) -> None:
        spec.option.gravity = [0.0, 0.0, -p.g]
        set_contact(spec, p, ("ball", "floor"))
        floor = spec.geom("floor")
        floor.condim = 1
        floor.friction = [0.0, 0.0, 0.0]

    def timestep(self, p: BallParams) -> float:
        return aligned_timestep(p, _ball_response(p, p.impact_speed).force_time)

    def duration(self, p: BallParams) -> float:
        # up to the apex after the last bounce, for both cases
        ends = []
        for speed in (p.impact_speed, SLOW * p.impact_speed):
            seq = _ball_sequence(p, speed)
            last = theory.contact_response(
                seq.impact_speeds[-1], *stiffness_damping(p), impedance=IMPEDANCE, load=p.g
            )
            ends.append(seq.touchdown_times[-1] + last.contact_time + 1.5 * last.exit_speed / p.g)
        return max(ends)

    def initial_states(self, data: mujoco.MjData, p: BallParams) -> Iterator[None]:
        for speed in (p.impact_speed, SLOW * p.impact_speed):
            data.joint("ball").qpos[2] = BALL_RADIUS - START_OVERLAP
            data.joint("ball").qvel[2] = -speed
            yield

    def analytic_qpos(self, p: BallParams, t: np.ndarray) -> np.ndarray:
        """The ideal ball of the first case (lands at t = 0 with v0, bounces with the asked
        e, no contact time) as the free joint's qpos, (n, 7)."""
        t = np.asarray(t, dtype=float)
        qpos = np.zeros((t.size, 7))
        qpos[:, 2] = BALL_RADIUS + theory.ideal_ball_height(t, p.impact_speed, p.restitution, p.g)
        qpos[:, 3] = 1.0
        return qpos

    def _bounces(self, traj: Trajectory, p: BallParams) -> dict[str, np.ndarray]:
        """Per bounce: impact and exit speeds from the flight invariant v^2 + 2 g z (exact
        for RK4 on a parabola), touch-down and lift-off times (Hermite crossings)."""
        z = traj.sensor("ball_pos")[:, 2] - BALL_RADIUS
        vz = traj.sensor("ball_vel")[:, 2]
        downs = np.concatenate([[0.0], measure.crossings(traj.time, z, vz, direction=-1)])
        ups = measure.crossings(traj.time, z, vz, direction=+1)
        n = int(p.bounces)
        if ups.size < n or downs.size < n:
            raise ValueError(f"saw {ups.size} lift-offs, {downs.size} touch-downs, want {n}")
        flight = z > 0
        impact, exit_ = [], []
        for j in range(n):
            if j == 0:
                impact.append(-vz[0])
            else:
                k = np.flatnonzero(flight & (traj.time < downs[j]))[-1]
                impact.append(math.sqrt(vz[k] ** 2 + 2 * p.g * z[k]))
            k = np.flatnonzero(flight & (traj.time > ups[j]))[0]
            exit_.append(math.sqrt(vz[k] ** 2 + 2 * p.g * z[k]))
        first = traj.time <= ups[0]
        return {
            "impact": np.array(impact),
            "exit": np.array(exit_),
            "downs": downs[:n],
            "ups": ups[:n],
            "depth": float(-np.min(z[first])),
        }

    def measure(self, trajectories: list[Trajectory], p: BallParams) -> dict[str, float]:
        fast = self._bounces(trajectories[0], p)
        slow = self._bounces(trajectories[1], p)
        e_fast = fast["exit"][0] / fast["impact"][0]
        height_ratio = float(fast["exit"][-1] ** 2 / fast["impact"][0] ** 2)
        ideal = p.restitution ** (2 * int(p.bounces))
        return {
            "restitution": e_fast,
            "restitution_slow": slow["exit"][0] / slow["impact"][0],
            "gravity_shift": e_fast - p.restitution,
            "max_penetration": fast["depth"],
            "contact_duration": float(fast["ups"][0]),
            "height_ratio": height_ratio,
            "textbook_gap": height_ratio / ideal - 1,
            "bounce_interval": float(fast["downs"][-1] - fast["downs"][0]),
        }

    def predict(self, p: BallParams) -> dict[str, float]:
        first = _ball_response(p, p.impact_speed)
        slow = _ball_response(p, SLOW * p.impact_speed)
        seq = _ball_sequence(p, p.impact_speed)
        height_ratio = float(seq.apex_heights[-1] * 2 * p.g / p.impact_speed**2)
        return {
            "restitution": first.restitution,
            "restitution_slow": slow.restitution,
            "gravity_shift": first.restitution - p.restitution,
            "max_penetration": first.max_penetration,
            "contact_duration": first.contact_time,
            "height_ratio": height_ratio,
            "textbook_gap": height_ratio / p.restitution ** (2 * int(p.bounces)) - 1,
            "bounce_interval": float(seq.touchdown_times[-1]),
        }


# ---- direct central impact of two spheres ------------------------------------------------


@dataclass(frozen=True)
class SpheresParams(ContactParams):
    mass1: float = param(1.0, unit="kg", min=0.01, max=100.0, description="mass m1 of sphere 1")
    mass2: float = param(3.0, unit="kg", min=0.01, max=100.0, description="mass m2 of sphere 2")
    velocity1: float = param(
        2.0,
        unit="m/s",
        min=-10.0,
        max=10.0,
        description="velocity v1 of sphere 1 along x (it is on the left)",
    )
    velocity2: float = param(
        -0.5, unit="m/s", min=-10.0, max=10.0, description="velocity v2 of sphere 2 along x"
    )


SPHERE_RADIUS = 0.05


def _spheres_response(p: SpheresParams) -> theory.ContactResponse:
    k, b = stiffness_damping(p)
    return theory.contact_response(
        p.velocity1 - p.velocity2, k, b, impedance=IMPEDANCE, start_depth=-START_OVERLAP
    )


def _spheres_tolerance(p: SpheresParams, dt: float) -> float:
    """Relative error of the separating speed: RK4 over the contact, plus the release kink
    when it is not on the step grid (no touch-down error: it starts on the grid)."""
    response = _spheres_response(p)
    tolerance = rk4_contact_error(p, dt) / response.restitution
    if not _release_on_grid(response, dt):
        tolerance += kink_error(p, dt, p.velocity1 - p.velocity2)
    return tolerance


@register
class TwoSpheres(System):
    name = "two_spheres"
    view_plot = Plot("speed", ("sphere1", "sphere2"), "speeds of the spheres")
    title = "Direct central impact of two spheres"
    section = "4.4"
    tags = ("impact", "core", "contact")
    model_file = "impact/spheres.xml"
    Params = SpheresParams
    integrator = "RK4"
    named_elements = ("sphere1", "sphere2", "sphere1_vel", "sphere2_vel")
    overlays = (
        Vector(
            "velocity1",
            at="sphere1",
            kind="sensor",
            sensor="sphere1_vel",
            scale=0.05,
            unit="m/s",
            role="ball",
            description="sphere 1's velocity; 1 m/s draws 5 cm",
        ),
        Vector(
            "velocity2",
            at="sphere2",
            kind="sensor",
            sensor="sphere2_vel",
            scale=0.05,
            unit="m/s",
            role="body_secondary",
            description="sphere 2's velocity; 1 m/s draws 5 cm",
        ),
    )
    notes = (
        "Textbook: momentum m1 v1 + m2 v2 is kept, the separating speed is e times the "
        "approach speed, and (1 - e^2) m1 m2 (v1 - v2)^2 / (2 (m1 + m2)) of kinetic energy "
        "is lost, all at one instant. MuJoCo: the contact force is internal (equal and "
        "opposite), so momentum is kept to roundoff, and it acts on the relative motion per "
        "unit effective mass, so its restitution is the closed form of the damping ratio "
        "for any masses: with gravity off the soft contact gives the textbook's final "
        "velocities exactly. What differs is time and space: the impact lasts about t_c "
        "(10.07 ms at the defaults, the ideal 0), the spheres overlap by up to "
        "(v1 - v2) / sqrt(k) (8 mm), and the energy is lost gradually in the dashpot."
    )
    quantities = (
        Quantity(
            "velocity1_final",
            "m/s",
            "sphere 1 after the impact",
            "absolute",
            lambda p, dt: (
                _spheres_tolerance(p, dt) * p.restitution * abs(p.velocity1 - p.velocity2)
            ),
            "the separating speed's relative bound (RK4 over the contact, release on "
            "the step grid) times the separating speed e (v1 - v2)",
        ),
        Quantity(
            "velocity2_final",
            "m/s",
            "sphere 2 after the impact",
            "absolute",
            lambda p, dt: (
                _spheres_tolerance(p, dt) * p.restitution * abs(p.velocity1 - p.velocity2)
            ),
            "as velocity1_final",
        ),
        Quantity(
            "restitution",
            "1",
            "separating over approach speed",
            "relative",
            lambda p, dt: _spheres_tolerance(p, dt),
            "RK4 over the contact oscillator, $5 (\\omega h)^4/120$",
        ),
        Quantity(
            "momentum_change",
            "1",
            "|p_after - p_before| / (m1 |v1| + m2 |v2|)",
            "absolute",
            lambda p, dt: roundoff_over_run(p, dt),
            f"{BOUND} internal forces: MuJoCo applies $J^T f$ to both bodies, so momentum "
            "is kept to round-off, $4 \\epsilon N$ over the $N$ steps",
        ),
        Quantity(
            "energy_loss_fraction",
            "1",
            "kinetic energy lost over the initial",
            "absolute",
            lambda p, dt: 2 * p.restitution**2 * _spheres_tolerance(p, dt) + FLOOR,
            "$(1 - e^2) m_1 m_2 (v_1 - v_2)^2 / (2 (m_1 + m_2)) / T_0$ moves by $2 e^2\\, de/e$ at "
            "most (the relative-motion energy is at most T0)",
        ),
        Quantity(
            "contact_duration",
            "s",
            "touching to parting (ideal: 0)",
            "relative",
            lambda p, dt: 2 * _spheres_tolerance(p, dt),
            "parting from the Hermite crossing of the gap, $O(h^4)$; the exit speed's error, x2",
        ),
    )
    convergence = Convergence("velocity2_final", factors=(4.0, 2.0, 1.0, 0.5), expected_order=4.0)

    def check(self, p: SpheresParams) -> None:
        check_contact(p)
        if p.velocity1 - p.velocity2 < 0.05:
            raise InputError(
                f"velocity1 - velocity2 = {p.velocity1 - p.velocity2:g} m/s: sphere 1 (on the "
                "left) must approach sphere 2 at 0.05 m/s or more"
            )
        check_depth(_spheres_response(p).max_penetration, SPHERE_RADIUS, "spheres")

    def edit(self, spec: mujoco.MjSpec, p: SpheresParams) -> None:
        set_contact(spec, p, ("sphere1", "sphere2"))
        spec.geom("sphere1").mass = p.mass1
        spec.geom("sphere2").mass = p.mass2

    def timestep(self, p: SpheresParams) -> float:
        return aligned_timestep(p, _spheres_response(p).force_time)

    def duration(self, p: SpheresParams) -> float:
        return 1.5 * _spheres_response(p).contact_time

    def initial_states(self, data: mujoco.MjData, p: SpheresParams) -> Iterator[None]:
        one, two = data.joint("sphere1"), data.joint("sphere2")
        one.qpos[0] = two.qpos[0] - 2 * SPHERE_RADIUS + START_OVERLAP
        one.qvel[0], two.qvel[0] = p.velocity1, p.velocity2
        yield

    def measure(self, trajectories: list[Trajectory], p: SpheresParams) -> dict[str, float]:
        traj = trajectories[0]
        v1 = traj.sensor("sphere1_vel")[:, 0]
        v2 = traj.sensor("sphere2_vel")[:, 0]
        x1 = traj.named.qpos["sphere1"][:, 0]
        x2 = traj.named.qpos["sphere2"][:, 0]
        gap = x2 - x1 - 2 * SPHERE_RADIUS
        parting = measure.crossings(traj.time, gap, v2 - v1, direction=+1)
        if parting.size == 0 or gap[-1] <= 0:
            raise ValueError("the spheres did not part")
        m1, m2 = p.mass1, p.mass2
        before = m1 * v1[0] + m2 * v2[0]
        after = m1 * v1[-1] + m2 * v2[-1]
        energy = 0.5 * m1 * v1**2 + 0.5 * m2 * v2**2
        return {
            "velocity1_final": float(v1[-1]),
            "velocity2_final": float(v2[-1]),
            "restitution": float((v2[-1] - v1[-1]) / (v1[0] - v2[0])),
            "momentum_change": float(abs(after - before) / (m1 * abs(v1[0]) + m2 * abs(v2[0]))),
            "energy_loss_fraction": float((energy[0] - energy[-1]) / energy[0]),
            "contact_duration": float(parting[0]),
        }

    def predict(self, p: SpheresParams) -> dict[str, float]:
        m1, m2, v1, v2, e = p.mass1, p.mass2, p.velocity1, p.velocity2, p.restitution
        w1, w2 = theory.central_impact(m1, m2, v1, v2, e)
        initial = 0.5 * m1 * v1**2 + 0.5 * m2 * v2**2
        return {
            "velocity1_final": w1,
            "velocity2_final": w2,
            "restitution": e,
            "momentum_change": 0.0,
            "energy_loss_fraction": theory.impact_energy_loss(m1, m2, v1, v2, e) / initial,
            "contact_duration": _spheres_response(p).contact_time,
        }


# ---- oblique impact on a fixed plane -----------------------------------------------------


@dataclass(frozen=True)
class ObliqueParams(ContactParams):
    normal_speed: float = param(
        1.0,
        unit="m/s",
        min=0.05,
        max=10.0,
        description="approach speed v_n along the plane's normal",
    )
    tangential_speed: float = param(
        2.0,
        unit="m/s",
        min=0.0,
        max=20.0,
        description="speed v_t along the plane (the second case runs at v_t / 4)",
    )
    friction: float = param(
        0.2, unit="1", min=0.01, max=2.0, description="Coulomb coefficient $\\mu$ of the rough ball"
    )


OBLIQUE_RADIUS = 0.05
#: the second case's tangential speed, as a fraction of the first's
SLOWER_SLIDE = 0.25


def _oblique_response(p: ObliqueParams) -> theory.ContactResponse:
    k, b = stiffness_damping(p)
    return theory.contact_response(
        p.normal_speed, k, b, impedance=IMPEDANCE, start_depth=-START_OVERLAP
    )


def _oblique_tolerance(p: ObliqueParams, dt: float) -> float:
    tolerance = rk4_contact_error(p, dt) / p.restitution
    if not _release_on_grid(_oblique_response(p), dt):
        tolerance += kink_error(p, dt, p.normal_speed)
    return tolerance


@register
class ObliqueImpact(System):
    name = "oblique_impact"
    view_plot = Plot("speed", ("smooth", "rough"), "speeds of the balls")
    title = "Oblique impact of a sphere on a plane, smooth and rough"
    section = "4.4"
    tags = ("impact", "core", "contact", "friction")
    model_file = "impact/wall.xml"
    Params = ObliqueParams
    integrator = "RK4"
    named_elements = ("smooth", "rough", "floor", "smooth_vel", "rough_vel", "rough_spin")
    overlays = (
        Trail("smooth", name="smooth_path", role="ball", description="the smooth ball"),
        Trail("rough", name="rough_path", role="body_secondary", description="the rough ball"),
        Vector(
            "smooth_velocity",
            at="smooth",
            kind="sensor",
            sensor="smooth_vel",
            scale=0.05,
            unit="m/s",
            description="1 m/s draws 5 cm",
        ),
        Vector(
            "rough_velocity",
            at="rough",
            kind="sensor",
            sensor="rough_vel",
            scale=0.05,
            unit="m/s",
            description="1 m/s draws 5 cm",
        ),
    )
    notes = (
        "Textbook, smooth plane: the tangential velocity is kept and the normal one reversed "
        "and scaled by e; MuJoCo's frictionless contact (condim 1) does exactly that, the "
        "tangential velocity to roundoff. Textbook, rough plane (Coulomb, instantaneous): "
        "the tangential impulse is min(mu J_n, J_stick), J_n = (1 + e) v_n, J_stick = "
        "2 v_t / 7 for a solid sphere, so the ball either slides throughout or leaves "
        "rolling at 5/7 v_t. MuJoCo (condim 3, elliptic cone): the tangential impulse never "
        "exceeds mu J_n (the quantity coulomb_excess), but it is much smaller than the "
        "textbook's: its friction is soft too, a dashpot on the slip velocity with the "
        "normal contact's rate b (1/s) that the cone caps at mu f_n. Inside the cone the "
        "slip decays as exp(-b t), and an impact lasts t_f ~ t_c, so b t_f = 2 zeta "
        "pi t_f / t_c (0.71 at e = 0.7) is too short to stop it. Measured at the defaults "
        "(e = 0.7, mu = 0.2, v_n = 1 m/s): v_t = 2 m/s: J_t / J_n = 0.159 against the "
        "textbook's mu = 0.2 (sliding; the cone binds only near the end, when f_n is "
        "small); v_t = 0.5 m/s: J_t / J_n = 0.044 against 0.084, and the ball leaves "
        "still slipping at 0.244 m/s instead of rolling (the textbook's 5/7 v_t = 0.357, "
        "MuJoCo's 0.426). A slip dashpot f_t = m b u (2/7) capped at mu f_n, integrated "
        "alongside the normal contact, gives 0.153 and 0.042 for these ratios: the "
        "mechanism, within 4 %, but not MuJoCo's exact soft-cone solution, so the lab "
        "reports these numbers rather than testing them. Friction also moves the normal "
        "restitution: 0.7042 and 0.7007 for 0.7 (the elliptic cone couples the normal and "
        "friction forces). impratio (1 to 100) and a pyramidal cone change these by less "
        "than 1 %."
    )
    quantities = (
        Quantity(
            "smooth_restitution",
            "1",
            "smooth ball: normal exit / approach speed",
            "relative",
            lambda p, dt: _oblique_tolerance(p, dt),
            "RK4 over the contact, $5 (\\omega h)^4/120$; release on the step grid",
        ),
        Quantity(
            "smooth_tangential_change",
            "m/s",
            "smooth ball: change of v_t (ideal 0)",
            "absolute",
            lambda p, dt: roundoff_over_run(p, dt, 1 + p.tangential_speed),
            f"{BOUND} a frictionless contact has no tangential force: round-off, "
            "$4 \\epsilon N (1 + v_t)$ over the $N$ steps",
        ),
        Quantity(
            "reflection_angle",
            "rad",
            "smooth ball: angle from the normal after the impact, atan(v_t / (e v_n))",
            "absolute",
            lambda p, dt: _oblique_tolerance(p, dt),
            "$d(\\mathrm{angle}) \\le de/e$: the restitution's bound",
        ),
        Quantity(
            "coulomb_excess",
            "1",
            "rough ball, both cases: $\\max(0, J_t/(\\mu J_n) - 1)$, "
            "the tangential impulse beyond Coulomb's limit",
            "absolute",
            1e-9,
            f"{BOUND} the cone $|f_t| \\le \\mu f_n$ holds at every step, so the impulses obey "
            "it to the solver's tolerance, 1e-9 (measured exact)",
        ),
        Quantity(
            "friction_lever_arm",
            "m",
            "rough ball: $(2/5) r^2 \\omega / J_t$, the arm of the "
            "friction impulse about the centre (textbook: r)",
            "absolute",
            lambda p, dt: _oblique_response(p).max_penetration / 4 + FLOOR,
            "MuJoCo puts the contact point midway through the overlap, so the arm is "
            "$r - \\mathrm{depth}/2$, between $r - \\mathrm{depth}_{max}/2$ and $r$: predicted the "
            "middle, "
            "tolerance half the range",
        ),
    )
    convergence = Convergence(
        "smooth_restitution", factors=(4.0, 2.0, 1.0, 0.5), expected_order=4.0
    )

    def check(self, p: ObliqueParams) -> None:
        check_contact(p)
        check_depth(_oblique_response(p).max_penetration, OBLIQUE_RADIUS / 2, "ball and plane")

    def edit(self, spec: mujoco.MjSpec, p: ObliqueParams) -> None:
        set_contact(spec, p, ("smooth", "rough", "floor"))
        floor = spec.geom("floor")
        floor.condim = 1
        floor.friction = [0.0, 0.0, 0.0]
        spec.geom("rough").friction = [p.friction, 0.0, 0.0]

    def timestep(self, p: ObliqueParams) -> float:
        return aligned_timestep(p, _oblique_response(p).force_time)

    def duration(self, p: ObliqueParams) -> float:
        return 1.5 * _oblique_response(p).contact_time

    def initial_states(self, data: mujoco.MjData, p: ObliqueParams) -> Iterator[None]:
        for fraction in (1.0, SLOWER_SLIDE):
            for ball in ("smooth", "rough"):
                joint = data.joint(ball)
                joint.qpos[2] = OBLIQUE_RADIUS - START_OVERLAP
                joint.qvel[0] = fraction * p.tangential_speed
                joint.qvel[2] = -p.normal_speed
            yield

    def measure(self, trajectories: list[Trajectory], p: ObliqueParams) -> dict[str, float]:
        first = trajectories[0]
        smooth = first.sensor("smooth_vel")
        excess, arm = 0.0, OBLIQUE_RADIUS
        for traj in trajectories:
            rough = traj.sensor("rough_vel")
            if rough[-1, 2] <= 0 or traj.sensor("smooth_vel")[-1, 2] <= 0:
                raise ValueError("a ball did not leave the plane")
            normal = rough[-1, 2] - rough[0, 2]
            tangential = rough[0, 0] - rough[-1, 0]
            excess = max(excess, tangential / (p.friction * normal) - 1)
            if tangential > 1e-9:
                spin = traj.sensor("rough_spin")[-1, 1]
                arm = 0.4 * OBLIQUE_RADIUS**2 * spin / tangential
        return {
            "smooth_restitution": float(smooth[-1, 2] / -smooth[0, 2]),
            "smooth_tangential_change": float(abs(smooth[-1, 0] - smooth[0, 0])),
            "reflection_angle": float(math.atan2(smooth[-1, 0], smooth[-1, 2])),
            "coulomb_excess": float(max(excess, 0.0)),
            "friction_lever_arm": float(arm),
        }

    def predict(self, p: ObliqueParams) -> dict[str, float]:
        normal, tangential = theory.oblique_frictionless(
            p.normal_speed, p.tangential_speed, p.restitution
        )
        return {
            "smooth_restitution": p.restitution,
            "smooth_tangential_change": 0.0,
            "reflection_angle": math.atan2(tangential, normal),
            "coulomb_excess": 0.0,
            "friction_lever_arm": OBLIQUE_RADIUS - _oblique_response(p).max_penetration / 4,
        }


# ---- Newton's cradle ---------------------------------------------------------------------


@dataclass(frozen=True)
class CradleParams(ContactParams):
    restitution: float = param(
        0.8,
        unit="1",
        min=0.3,
        max=1.0,
        description="coefficient of restitution e asked of each contact "
        "(below 0.3 the gapped row collapses into endless "
        "slow collisions)",
    )
    n_balls: float = param(
        5.0,
        unit="1",
        min=3.0,
        max=5.0,
        description="number of balls in the row (3, 4 or 5)",
        integer=True,
    )
    speed: float = param(
        1.0,
        unit="m/s",
        min=0.05,
        max=5.0,
        description="speed v0 of the first ball as it touches the second",
    )
    gap: float = param(
        0.03,
        unit="m",
        min=0.0,
        max=0.2,
        description="gap between resting neighbours in the gapped case",
    )


CRADLE_RADIUS = 0.025
CRADLE_MASS = 0.1
MAX_BALLS = 5


def _cradle_n(p: CradleParams) -> int:
    return int(p.n_balls)


def _cradle_response(p: CradleParams) -> theory.ContactResponse:
    k, b = stiffness_damping(p)
    return theory.contact_response(p.speed, k, b, impedance=IMPEDANCE, start_depth=-START_OVERLAP)


def _cradle_positions(p: CradleParams, gap: float) -> np.ndarray:
    """Ball centres: ball 1 overlapping ball 2 by START_OVERLAP, the others ``gap`` apart."""
    n = _cradle_n(p)
    x = np.zeros(n)
    x[1] = 2 * CRADLE_RADIUS - START_OVERLAP
    for i in range(2, n):
        x[i] = x[i - 1] + 2 * CRADLE_RADIUS + gap
    return x


def _cradle_duration(p: CradleParams) -> float:
    """Time for the gapped row's collisions: n - 1 contacts and the gaps at the slowest
    speed a struck ball carries, (1 + e) v0 / 2, plus the same again as margin."""
    n = _cradle_n(p)
    contact = _cradle_response(p).contact_time
    return 2 * ((n - 1) * contact + (n - 2) * p.gap / ((1 + p.restitution) * p.speed / 2))


@lru_cache(maxsize=64)
def _cradle_touching_reference(p: CradleParams) -> np.ndarray:
    k, b = stiffness_damping(p)
    n = _cradle_n(p)
    gaps = np.zeros(n - 1)
    gaps[0] = -START_OVERLAP
    velocities = np.zeros(n)
    velocities[0] = p.speed
    return theory.soft_chain_velocities(
        np.full(n, CRADLE_MASS),
        gaps,
        velocities,
        k,
        b,
        impedance=IMPEDANCE,
        duration=_cradle_duration(p),
    )


def _cradle_ideal(p: CradleParams, gap: float) -> np.ndarray:
    n = _cradle_n(p)
    velocities = np.zeros(n)
    velocities[0] = p.speed
    return theory.binary_collision_chain(
        np.full(n, CRADLE_MASS), _cradle_positions(p, gap), velocities, CRADLE_RADIUS, p.restitution
    )


def _cradle_touching_tolerance(p: CradleParams, dt: float) -> float:
    """Relative to v0: each of the contacts (at most 2 (n - 1) engagements) ends with a
    kink inside a step, |df/dt| h^2 / 8 <= k v0 h^2 / 8 over v0, i.e. (w h)^2 / 8 each,
    plus RK4 over the contacts; the reference ODE is solved to 1e-9."""
    k, _ = stiffness_damping(p)
    engagements = 2 * (_cradle_n(p) - 1)
    return engagements * (k * dt**2 / 8 + rk4_contact_error(p, dt)) + 1e-9


def _coasting_speed(velocity: np.ndarray) -> float:
    """A ball's speed while it coasts between its first and second impacts: the middle
    of the first run of samples after it has moved where its velocity stops changing (no
    contact force acts; the velocity is constant to the last bit), read from the run."""
    change = np.abs(np.diff(velocity))
    moving = np.abs(velocity[1:]) > 0.1 * np.max(np.abs(velocity))
    coasting = np.flatnonzero((change <= 1e-12 * np.max(change)) & moving)
    if coasting.size == 0:
        raise ValueError("the second ball never coasts between impacts")
    breaks = np.flatnonzero(np.diff(coasting) > 1)
    first = coasting[: breaks[0] + 1] if breaks.size else coasting
    return float(velocity[first[first.size // 2] + 1])


def _cradle_gapped_tolerance(p: CradleParams, dt: float) -> float:
    """Relative to v0: the first collision is on the step grid (RK4 only); each later one
    touches down inside a step, (b h / 2) of the approach speed (<= v0), and releases
    inside a step, (w h)^2 / 8; errors pass down the row undiminished (x the count)."""
    k, b = stiffness_damping(p)
    later = _cradle_n(p) - 2
    per = b * dt * JUMP_FRACTION + k * dt**2 / 8 + rk4_contact_error(p, dt)
    return rk4_contact_error(p, dt) + later * per * (later + 1) / 2 + 1e-12


@register
class NewtonsCradle(System):
    name = "newtons_cradle"
    #: every ball the model has (n_balls of them; the plot skips the names it lacks)
    view_plot = Plot("speed", tuple(f"ball{k}" for k in range(1, 10)), "speeds of the balls")
    #: the page offers both rows, in the order initial_states yields them
    view_cases = ("touching row", "gapped row")
    title = "Newton's cradle: touching and gapped rows of balls"
    section = "4.4"
    tags = ("impact", "core", "contact")
    model_file = "impact/cradle.xml"
    Params = CradleParams
    integrator = "RK4"
    named_elements = tuple(f"ball{i}" for i in range(1, MAX_BALLS + 1))
    notes = (
        "Textbook: the impacts pass down the row one pair at a time, each an instantaneous "
        "central impact; with e = 1 and equal balls the first stops and the last leaves "
        "with v0, with e < 1 each pair passes on (1 + e)/2 of the speed and keeps (1 - e)/2 "
        "(the later ball-ball collisions follow from the same law; analytic/impact.py "
        "binary_collision_chain). MuJoCo, gapped row (neighbours 3 cm apart, more than "
        "twice the distance a ball travels during a contact): the contacts never overlap in time, "
        "so the simulation IS the textbook's sequence of binary impacts, to the integrator's "
        "error. MuJoCo, touching row: every ball presses on its neighbours at once, and "
        "the soft contacts form a chain of springs that spreads the pulse: several balls "
        "leave moving and the first one bounces back (5 balls, e = 0.8: the last leaves at "
        "0.371 v0 against the textbook's 0.656 v0, the first at -0.441 v0 where the "
        "textbook's drifts slowly forward; 3 balls, e = 1: 0.672 v0 and -0.333 v0 against "
        "1 and 0). The reference for it is the same soft-contact law solved by scipy "
        "(soft_chain_velocities: MuJoCo's coupled soft-constraint problem, NNLS form). A "
        "real cradle's steel balls are Hertzian (force ~ x^1.5), stiffer as they press, "
        "and come nearer the ideal than linear springs. The strings are left out: in the "
        "milliseconds of the impacts they exert nothing along the row."
    )
    quantities = (
        Quantity(
            "touching_last_speed",
            "1",
            "touching row: last ball's speed / v0",
            "absolute",
            lambda p, dt: _cradle_touching_tolerance(p, dt),
            "each contact's release kink inside a step, $(\\omega h)^2/8$, x $2(n-1)$ engagements, "
            "plus RK4",
        ),
        Quantity(
            "touching_first_speed",
            "1",
            "touching row: first ball's speed / v0",
            "absolute",
            lambda p, dt: _cradle_touching_tolerance(p, dt),
            "as touching_last_speed",
        ),
        Quantity(
            "touching_textbook_gap",
            "1",
            "touching row: last ball's speed minus the textbook's (binary impacts), over v0",
            "absolute",
            lambda p, dt: _cradle_touching_tolerance(p, dt),
            "as touching_last_speed (the textbook value is exact)",
            presented=lambda p, last: last - float(_cradle_ideal(p, 0.0)[-1]) / p.speed,
        ),
        Quantity(
            "momentum_change",
            "1",
            "touching row: |sum m v - m v0| / (m v0)",
            "absolute",
            lambda p, dt: roundoff_over_run(p, dt),
            f"{BOUND} contact forces are internal: round-off, $4 \\epsilon N$ over the "
            "$N$ steps (measured exact)",
        ),
        Quantity(
            "gapped_last_speed",
            "1",
            "gapped row: last ball's speed / v0",
            "absolute",
            lambda p, dt: _cradle_gapped_tolerance(p, dt),
            "first impact RK4 only; each later one touch-down $b h/2$ and release "
            "$(\\omega h)^2/8$ inside a step, accumulated down the row",
        ),
        Quantity(
            "first_exchange",
            "1",
            "gapped row: second ball's speed / v0 right after the first impact, (1 + e)/2",
            "relative",
            lambda p, dt: rk4_contact_error(p, dt),
            "one impact on the step grid: RK4 over the contact, $5 (\\omega h)^4/120$",
        ),
    )
    #: at small damping RK4's h^4 error term is proportional to zeta and an h^5 term
    #: competes until w h << zeta: at e = 0.9 (zeta = 0.034) the ladder shows 3.1-3.7, at
    #: e = 0.8 (zeta = 0.071) 3.7-3.9, hence the default e = 0.8
    convergence = Convergence("first_exchange", factors=(4.0, 2.0, 1.0, 0.5), expected_order=4.0)

    def check(self, p: CradleParams) -> None:
        check_contact(p)
        if p.n_balls != round(p.n_balls):
            raise InputError(f"n_balls = {p.n_balls:g} must be a whole number (3, 4 or 5)")
        reach = p.speed * _cradle_response(p).contact_time
        if p.gap < 2 * reach:
            raise InputError(
                f"gap = {p.gap:g} m: the gapped row's contacts would overlap in time (a ball "
                f"moves {reach:.3g} m during one contact); use gap >= {2 * reach:.3g} m"
            )
        check_depth(_cradle_response(p).max_penetration, CRADLE_RADIUS, "balls")

    def edit(self, spec: mujoco.MjSpec, p: CradleParams) -> None:
        n = _cradle_n(p)
        for i in range(n + 1, MAX_BALLS + 1):
            spec.delete(spec.body(f"ball{i}"))
        set_contact(spec, p, tuple(f"ball{i}" for i in range(1, n + 1)))

    def timestep(self, p: CradleParams) -> float:
        return aligned_timestep(p, _cradle_response(p).force_time)

    def duration(self, p: CradleParams) -> float:
        return _cradle_duration(p)

    def initial_states(self, data: mujoco.MjData, p: CradleParams) -> Iterator[None]:
        for gap in (0.0, p.gap):
            for i, x in enumerate(_cradle_positions(p, gap)):
                data.joint(f"ball{i + 1}").qpos[0] = x
            data.joint("ball1").qvel[0] = p.speed
            yield

    def measure(self, trajectories: list[Trajectory], p: CradleParams) -> dict[str, float]:
        n = _cradle_n(p)
        touching, gapped = trajectories

        def velocities(traj: Trajectory) -> np.ndarray:
            return np.stack([traj.named.qvel[f"ball{i}"][:, 0] for i in range(1, n + 1)])

        vt, vg = velocities(touching) / p.speed, velocities(gapped) / p.speed
        return {
            "touching_last_speed": float(vt[-1, -1]),
            "touching_first_speed": float(vt[0, -1]),
            # presented as the gap to the textbook's binary chain by the quantity
            "touching_textbook_gap": float(vt[-1, -1]),
            "momentum_change": float(abs(vt[:, -1].sum() - 1)),
            "gapped_last_speed": float(vg[-1, -1]),
            "first_exchange": _coasting_speed(vg[1]),
        }

    def predict(self, p: CradleParams) -> dict[str, float]:
        soft = _cradle_touching_reference(p) / p.speed
        ideal = _cradle_ideal(p, p.gap) / p.speed
        textbook = _cradle_ideal(p, 0.0) / p.speed
        return {
            "touching_last_speed": float(soft[-1]),
            "touching_first_speed": float(soft[0]),
            "touching_textbook_gap": float(soft[-1] - textbook[-1]),
            "momentum_change": 0.0,
            "gapped_last_speed": float(ideal[-1]),
            "first_exchange": (1 + p.restitution) / 2,
        }


# ---- a hanging rod struck by a ball (center of percussion) -------------------------------


@dataclass(frozen=True)
class RodParams(ContactParams):
    strike_distance: float = param(
        0.5,
        unit="m",
        min=0.05,
        max=0.97,
        description="distance b from the pivot to the strike point "
        "of the reported case, along the rod",
    )
    ball_mass: float = param(0.02, unit="kg", min=0.001, max=10.0, description="ball mass")
    ball_speed: float = param(
        1.0,
        unit="m/s",
        min=0.05,
        max=10.0,
        description="ball's speed along x as it touches the rod",
    )


ROD_LENGTH, ROD_WIDTH, ROD_MASS = 1.0, 0.002, 1.0
ROD_CM = ROD_LENGTH / 2  # pivot to centre of mass
STRIKE_BALL_RADIUS = 0.01
#: the largest turn of the rod during the blow the lab accepts (rad): the arm and the
#: directions move at first order in it
MAX_ROD_TURN = 0.02
#: strike points of the sweep across the rod (fractions of its length), beside the
#: reported case and the center of percussion
SWEEP = (0.3, 0.5, 0.85, 0.95)


def _rod_inertia() -> float:
    """I_O of the 2 cm square, 1 m box about the pivot: the thin rod's m l^2/12 + m d^2
    (analytic.pendulum) plus the square section's m w^2/12."""
    return (
        pendulum_theory.rod_inertia_about_point(ROD_MASS, ROD_LENGTH, ROD_CM)
        + ROD_MASS * ROD_WIDTH**2 / 12
    )


def _rod_percussion() -> float:
    return pendulum_theory.center_of_percussion(_rod_inertia(), ROD_MASS, ROD_CM)


def _rod_strikes(p: RodParams) -> tuple[float, ...]:
    """The reported strike point, the center of percussion, then the sweep."""
    return (p.strike_distance, _rod_percussion(), *(f * ROD_LENGTH for f in SWEEP))


def _rod_scale(p: RodParams, strike: float) -> float:
    """The factor on k and b of the ball-rod contact (:func:`theory.soft_contact_scale`):
    exact inverse mass 1/m_ball + b^2/I_O, MuJoCo's approximation 1/m_ball + d^2/(3 I_O)
    (the rod's centre moves along one of three directions; measured 0.99086 for 0.99 at
    the defaults, which moves e by 1e-4)."""
    inertia = _rod_inertia()
    exact = 1 / p.ball_mass + strike**2 / inertia
    approximate = 1 / p.ball_mass + ROD_CM**2 / (3 * inertia)
    return theory.soft_contact_scale(IMPEDANCE, exact, approximate)


def _rod_response(p: RodParams) -> theory.ContactResponse:
    """The contact along its normal at the reported strike point."""
    k, b = stiffness_damping(p)
    s = _rod_scale(p, p.strike_distance)
    return theory.contact_response(
        p.ball_speed, s * k, s * b, impedance=IMPEDANCE, start_depth=-START_OVERLAP
    )


def _rod_effective_mass(b: float) -> float:
    """The rod's mass as the blow at distance b sees it: I_O / b^2 (7.10)."""
    return _rod_inertia() / b**2


def _rod_ratio_tolerance(p: RodParams, dt: float, strike: float) -> float:
    """Error bound on R/P at strike distance b.

    R(t) = (m d b / I_O - 1) F(t) at every instant (the rod at rest, frictionless blow),
    and R is the trapezoid sum of the pivot sensor: its error is h^2/12 |F'(t_f) - F'(0)|
    (smooth between the jump at touch-down and the release on a step boundary); per
    unit impulse P = m_red (1 + e) v that is h^2/12 |k - b^2/(1 + e)|. P is the ball's
    momentum change (RK4's error). The rod turns by theta ~ w t_f during the blow, which
    moves the blow's arm by :func:`_rod_arm_shift`, and R/P by m d / I_O times that."""
    k, b = stiffness_damping(p)
    c = abs(ROD_MASS * ROD_CM * strike / _rod_inertia() - 1)
    quadrature = c * dt**2 / 12 * abs(k - b * b / (1 + p.restitution))
    return (
        2 * quadrature
        + (1 + c) * rk4_contact_error(p, dt)
        + ROD_MASS * ROD_CM / _rod_inertia() * _rod_arm_shift(p, strike)
        + FLOOR
    )


def _rod_turn(p: RodParams, strike: float) -> float:
    """Bound on the rod's turn during the blow, w_after x contact time [rad]."""
    m_eff = _rod_effective_mass(strike)
    impulse = p.ball_mass * m_eff / (p.ball_mass + m_eff) * (1 + p.restitution) * p.ball_speed
    return impulse * strike / _rod_inertia() * _rod_response(p).contact_time


def _rod_arm_shift(p: RodParams, strike: float) -> float:
    """Bound on the change of the blow's arm about the pivot while the rod turns [m]: the
    blow's line passes through the ball's centre, (ball radius + w/2) off the rod's
    axis, so the arm moves by that offset x theta, plus the second-order b theta^2 / 2."""
    theta = _rod_turn(p, strike)
    return (STRIKE_BALL_RADIUS + ROD_WIDTH / 2) * theta + strike * theta**2 / 2


@register
class StruckRod(System):
    name = "struck_rod"
    view_plot = Plot("joint", ("pivot",), "the rod's angle")
    title = "A hanging rod struck by a ball: the center of percussion"
    section = "7.10"
    tags = ("impact", "core", "contact", "rigid body", "pendulum")
    model_file = "impact/rod.xml"
    Params = RodParams
    integrator = "RK4"
    named_elements = (
        "rod",
        "rod_face",
        "pivot",
        "rod_end",
        "ball",
        "pivot_force",
        "rod_rate",
        "ball_vel",
    )
    overlays = (
        Trail("ball", name="ball_path", role="ball", description="the ball's centre"),
        Trail("rod_end", name="rod_end_path", role="marker", description="the rod's end"),
        Vector(
            "ball_velocity",
            at="ball",
            kind="sensor",
            sensor="ball_vel",
            scale=0.05,
            unit="m/s",
            description="1 m/s draws 5 cm",
        ),
    )
    notes = (
        "Textbook (7.10): a blow P at distance b from the pivot of a body at rest gives the "
        "pivot an impulse R = P (m d b / I_O - 1), zero at the center of percussion "
        "q = I_O / (m d) (2/3 of a rod hung from its end); the blow is instantaneous. Here "
        "the blow is an impact of a ball through MuJoCo's soft contact, lasting about t_c "
        "(10 ms) instead of an instant; the rod turns by about 5e-4 rad meanwhile. The "
        "pivot's force is R(t) = (m d b / I_O - 1) F(t) at every instant while the rod is "
        "nearly at rest, so the ratio R/P is the textbook's for any blow's shape and "
        "length: the soft contact changes the impulse P, not the ratio (gravity, which "
        "would add O(t_c^2), is off: the pendulum lab's center_of_percussion studies "
        "that). P itself is not the ideal one either: the ball and the rod's effective "
        "mass I_O / b^2 exchange it with the contact's e, as two spheres would. The "
        "pivot impulse is the trapezoid sum of the pivot's force sensor, whose h^2 "
        "error the convergence study follows (order 2)."
    )
    quantities = (
        Quantity(
            "pivot_impulse_ratio",
            "1",
            "R/P at the reported strike point",
            "absolute",
            lambda p, dt: _rod_ratio_tolerance(p, dt, p.strike_distance),
            "trapezoid $h^2/12\\, |F'(t_f) - F'(0)|$ x $|m d b/I - 1|$ (x2), RK4, and the arm's "
            "shift $(r + w/2)\\,\\theta$ as the rod turns, x $m d/I$",
        ),
        Quantity(
            "percussion_pivot_impulse",
            "1",
            "R/P when struck at the center of percussion",
            "absolute",
            lambda p, dt: _rod_ratio_tolerance(p, dt, _rod_percussion()),
            "as pivot_impulse_ratio: the quadrature term vanishes with $m d b/I - 1$",
        ),
        Quantity(
            "center_of_percussion",
            "m",
            "strike distance where the fitted R/P(b) line crosses zero, from all the strike points",
            "relative",
            lambda p, dt: (
                max(_rod_ratio_tolerance(p, dt, b) for b in _rod_strikes(p))
                * _rod_inertia()
                / (ROD_MASS * ROD_CM * _rod_percussion())
                * 2
                / (SWEEP[-1] - SWEEP[0])
            ),
            "the ratios' largest tolerance over the line's slope $m d/I$, over the "
            "spread of the strike points",
        ),
        Quantity(
            "ratio_slope",
            "1/m",
            "slope of R/P against b across the strike points (textbook m d / I_O)",
            "relative",
            lambda p, dt: (
                max(_rod_ratio_tolerance(p, dt, b) for b in _rod_strikes(p))
                * 2
                / (ROD_MASS * ROD_CM / _rod_inertia() * (SWEEP[-1] - SWEEP[0]))
            ),
            "the ratios' largest tolerance over the slope times the strike spread",
        ),
        Quantity(
            "ball_rebound",
            "m/s",
            "ball's velocity after the blow at the reported point",
            "absolute",
            lambda p, dt: (
                (
                    rk4_contact_error(p, dt)
                    + 2
                    * (1 + p.restitution)
                    * _rod_arm_shift(p, p.strike_distance)
                    / p.strike_distance
                )
                * p.ball_speed
            ),
            "RK4 over the contact, and the rod's effective mass $I_O/\\mathrm{arm}^2$ changing as "
            "the arm moves by $(r + w/2)\\,\\theta$ (x 2 (1 + e) v)",
        ),
    )
    convergence = Convergence(
        "pivot_impulse_ratio", factors=(4.0, 2.0, 1.0, 0.5), expected_order=2.0
    )

    def check(self, p: RodParams) -> None:
        check_contact(p)
        check_depth(
            _rod_response(p).max_penetration,
            (STRIKE_BALL_RADIUS + ROD_WIDTH / 2) / 2,
            "ball and rod",
        )
        turn = max(_rod_turn(p, b) for b in _rod_strikes(p))
        if turn > MAX_ROD_TURN:
            raise InputError(
                f"ball_mass / ball_speed / contact_time: the rod would turn {turn:.3g} rad "
                f"while the ball presses it (more than {MAX_ROD_TURN:g}); the textbook's "
                "impulse analysis needs a blow that ends before the rod moves: a lighter or "
                "slower ball, or a shorter contact_time"
            )

    def edit(self, spec: mujoco.MjSpec, p: RodParams) -> None:
        set_contact(spec, p, ("rod_face", "ball"))
        spec.geom("ball").mass = p.ball_mass

    def timestep(self, p: RodParams) -> float:
        return aligned_timestep(p, _rod_response(p).force_time)

    def duration(self, p: RodParams) -> float:
        return 1.5 * _rod_response(p).contact_time

    def initial_states(self, data: mujoco.MjData, p: RodParams) -> Iterator[None]:
        ball = data.joint("ball")
        for strike in _rod_strikes(p):
            # the free joint's qpos is the world position: the body's pos is not added
            ball.qpos[:3] = [-(ROD_WIDTH / 2 + STRIKE_BALL_RADIUS) + START_OVERLAP, 0.0, -strike]
            ball.qvel[0] = p.ball_speed
            yield

    def measure(self, trajectories: list[Trajectory], p: RodParams) -> dict[str, float]:
        ratios, finals = [], []
        for traj in trajectories:
            ball = traj.sensor("ball_vel")[:, 0]
            blow = p.ball_mass * (ball[0] - ball[-1])
            pivot = float(np.trapezoid(traj.sensor("pivot_force")[:, 0], traj.time))
            ratios.append(pivot / blow)
            finals.append(float(ball[-1]))
        # the strike points as each run started (the ball's height: z = -b)
        strikes = np.array(
            [-tr.qpos[0, tr.model.joint("ball").qposadr[0] + 2] for tr in trajectories]
        )
        slope, intercept = np.polyfit(strikes, np.array(ratios), 1)
        return {
            "pivot_impulse_ratio": ratios[0],
            "percussion_pivot_impulse": ratios[1],
            "center_of_percussion": float(-intercept / slope),
            "ratio_slope": float(slope),
            "ball_rebound": finals[0],
        }

    def predict(self, p: RodParams) -> dict[str, float]:
        inertia = _rod_inertia()
        m_eff = _rod_effective_mass(p.strike_distance)
        # the contact's own e at this strike point (k and b scaled by MuJoCo's regularizer)
        zeta = theory.damping_for_restitution(p.restitution) * math.sqrt(
            _rod_scale(p, p.strike_distance)
        )
        restitution = theory.restitution_of_damping(zeta)
        rebound, _ = theory.central_impact(p.ball_mass, m_eff, p.ball_speed, 0.0, restitution)
        return {
            "pivot_impulse_ratio": pendulum_theory.pivot_impulse_ratio(
                inertia, ROD_MASS, ROD_CM, p.strike_distance
            ),
            "percussion_pivot_impulse": 0.0,
            "center_of_percussion": _rod_percussion(),
            "ratio_slope": ROD_MASS * ROD_CM / inertia,
            "ball_rebound": rebound,
        }
