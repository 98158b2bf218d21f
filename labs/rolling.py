"""Rolling: down an incline, from sliding to rolling, the rolling disk and its stability.

Housner & Hudson 7.11 (rolling on an incline; the struck ball), 7.15 (steady circular
rolling of a disk) and 7.16 (stability of the upright rolling disk).

The textbook's contact is rigid and its friction Coulomb's. MuJoCo's contact is a soft
constraint: the body sinks by a steady penetration x, its contact point lies midway
between the surfaces (so it rolls on the radius r - x/2), and a friction row that is not
sliding still creeps at a small steady speed. Each lab compares the simulation with the
*contact-aware* prediction (the textbook's formula with those closed forms put in,
analytic/rolling.py) at a tight tolerance, and reports the gap to the ideal textbook
value beside it as its own quantity; the convergence study shrinks the contact's time
constant and shows that gap closing at the order the closed form gives (x ~ tc^2).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import mujoco
import numpy as np

from analytic import rolling as theory
from labs.engine import marks
from labs.engine.errors import InputError
from labs.engine.overlays import Plot, Trail
from labs.engine.simulate import Trajectory
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.threshold import Threshold, refine_threshold
from labs.engine.tolerance import BOUND, FLOOR, SAFETY, roundoff

#: solimp written in the model files (MuJoCo's default), used by the closed forms
SOLIMP = (0.9, 0.95, 0.001, 0.5, 2.0)
#: critical damping of the contact (solref's second number)
DAMPRATIO = 1.0
#: impratio of the models (option impratio): friction rows 10x stiffer than normal ones
IMPRATIO = 10.0
#: steps per contact time constant: MuJoCo resolves a soft contact of time constant tc
#: at steps up to tc/2 (refsafe clamps tc to 2 dt beyond it); 20 steps keep the discrete
#: contact dynamics (a damped oscillator of rate 1/tc) accurate to well below the gaps
#: measured here
STEPS_PER_TIMECONST = 20
#: the largest timestep at which the contact closed forms hold, in time constants:
#: beyond tc/2 MuJoCo (refsafe) silently replaces tc by 2 dt, a softer contact than asked
MAX_STEP_FRACTION = 0.5
#: largest penetration over radius the labs accept: beyond it the soft contact is no
#: longer a small correction to the textbook's rigid one
MAX_PENETRATION_RATIO = 0.01


def _penetration(load_per_mass: float, timeconst: float) -> float:
    """Steady penetration of a contact with this model's solref/solimp (closed form)."""
    return theory.contact_penetration(load_per_mass, timeconst, DAMPRATIO, *SOLIMP)


def _impedance(penetration: float) -> float:
    return theory.impedance(penetration, *SOLIMP)


def _set_contact(
    spec: mujoco.MjSpec, geoms: tuple[str, ...], timeconst: float, friction: float
) -> None:
    """solref and friction on every geom of the pair (both, so nothing is averaged)."""
    for name in geoms:
        geom = spec.geom(name)
        geom.solref = [timeconst, DAMPRATIO]
        geom.friction = [friction, 0.0, 0.0]


def _check_step(trajectory_timestep: float, timeconst: float) -> None:
    """Refuse a run whose step does not resolve the contact (the closed forms fail)."""
    if trajectory_timestep > MAX_STEP_FRACTION * timeconst:
        raise InputError(
            f"timestep {trajectory_timestep:g} s does not resolve the contact: "
            f"contact_timeconst = {timeconst:g} s needs a step of at most "
            f"{MAX_STEP_FRACTION * timeconst:g} s (MuJoCo would replace the time constant "
            "by 2 dt and the contact closed forms would no longer apply)"
        )


def _rotation_y(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _quat(rotation: np.ndarray) -> np.ndarray:
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, rotation.flatten())
    return quat


# ---- rolling down an incline (7.11) ------------------------------------------------------

SHAPES = ("sphere", "cylinder", "hoop")
#: contacts MuJoCo makes between each shape and a plane: a sphere touches at one point,
#: a cylinder lying on a plane at the two ends of its bottom line (load shared equally)
CONTACTS = {"sphere": 1, "cylinder": 2, "hoop": 2}


@dataclass(frozen=True)
class InclineParams:
    alpha: float = param(0.3, unit="rad", min=0.02, max=1.2, description="incline angle $\\alpha$")
    radius: float = param(
        0.05, unit="m", min=0.01, max=0.5, description="rolling radius r of all three bodies"
    )
    mass: float = param(1.0, unit="kg", min=0.01, max=100.0, description="mass m of each body")
    mu: float = param(
        0.5, unit="1", min=0.0, max=2.0, description="coefficient of friction $\\mu$ (all contacts)"
    )
    g: float = param(9.81, unit="m/s^2", min=0.1, max=100.0, description="gravity g")
    contact_timeconst: float = param(
        0.01, unit="s", min=5e-4, max=0.05, description="contact time constant tc (solref[0])"
    )
    duration_s: float = param(0.6, unit="s", min=0.2, max=5.0, description="time simulated")


def _incline_penetration(p: InclineParams, shape: str) -> float:
    return _penetration(p.g * math.cos(p.alpha) / CONTACTS[shape], p.contact_timeconst)


def _incline_soft_ratio(p: InclineParams, shape: str) -> float:
    return theory.soft_inertia_ratio(
        theory.INERTIA_RATIO[shape], p.radius, _incline_penetration(p, shape)
    )


def _incline_creep(p: InclineParams, shape: str) -> float:
    ratio = _incline_soft_ratio(p, shape)
    friction = theory.incline_friction_force(1.0, p.g, p.alpha, ratio) / CONTACTS[shape]
    x = _incline_penetration(p, shape)
    return theory.creep_speed(friction, p.contact_timeconst, SOLIMP[1], _impedance(x), IMPRATIO)


#: when the contact's transients have died out: the friction row relaxes at the rate
#: d B = 2 d/(dmax tc) (about 190/s at tc = 10 ms), so 20 tc leave exp(-38)
SETTLE_TIMECONSTS = 20.0


#: steady rolling is at constant force: its velocities change linearly in time, which the
#: integrator reproduces exactly, and the contact's steady rows are solved to the
#: solver's tolerance. The model asks for 1e-12 (models/rolling/incline.xml): at MuJoCo's
#: default 1e-8 the hoop's two elliptic-cone contacts stop short and its acceleration
#: was off by 1.75e-11 (2.2e-13 at 1e-10, round-off at 1e-12, measured); what is left is
#: round-off over the run's steps
def _incline_roundoff(p: InclineParams, dt: float) -> float:
    return roundoff(round(p.duration_s / dt))


#: the steady depths' tolerance (see their reason: not derived, kept from before)
PENETRATION_FLOOR = 1e-7

_INCLINE_ROUNDOFF_REASON = (
    f"{BOUND} constant forces are integrated exactly and the solver runs to 1e-12, so "
    "round-off is left: $4 \\epsilon N$ over the $N$ steps, linear in $N$ "
    "(a worst case; round-off usually adds up as $\\sqrt{N}$)"
)


@register
class RollingIncline(System):
    name = "rolling_incline"
    view_plot = Plot("speed", ("sphere", "cylinder", "hoop"), "speeds down the incline")
    title = "Rolling down an incline: sphere, cylinder, hoop"
    section = "7.11"
    tags = ("rolling", "contact", "rigid body")
    model_file = "rolling/incline.xml"
    Params = InclineParams
    integrator = "implicitfast"
    named_elements = (
        "incline",
        "sphere",
        "cylinder",
        "hoop",
        "sphere_pos",
        "sphere_vel",
        "sphere_angvel",
        "cylinder_pos",
        "cylinder_vel",
        "cylinder_angvel",
        "hoop_pos",
        "hoop_vel",
        "hoop_angvel",
    )
    notes = (
        "Textbook: a rigid body rolls without slip on a rigid incline, a = g sin(alpha)/"
        "(1 + k^2/r^2) (k^2/r^2 = 2/5 sphere, 1/2 cylinder, 1 hoop), if mu >= tan(alpha)/"
        "(1 + r^2/k^2); below that it slides (refused here: the textbook's rolling result "
        "does not apply). MuJoCo: the contact is soft. Each body sinks by a steady "
        "penetration x (1.03e-4 m for the sphere at the defaults, half that per contact for "
        "the two-contact cylinder and hoop), rolls on the radius r - x/2, and creeps at a "
        "steady slip speed of 2.5e-5 to 4.3e-5 m/s. The measured accelerations match the "
        "contact-aware formula (k^2/(r - x/2)^2) to 1e-11; the gap to the textbook "
        "value is x/r times k^2/r^2/(1 + k^2/r^2): -5.9e-4 (sphere), -3.5e-4 (cylinder), "
        "-5.2e-4 (hoop) at the defaults, "
        "shrinking as tc^2 (the convergence study). The centre's velocity, not its "
        "position, is fitted: the position carries the initial creep transient."
    )
    quantities = (
        *(
            Quantity(
                f"{shape}_acceleration",
                "m/s^2",
                f"{shape}: acceleration down the slope (fit of the centre's velocity)",
                "relative",
                _incline_roundoff,
                _INCLINE_ROUNDOFF_REASON,
            )
            for shape in SHAPES
        ),
        Quantity(
            "sphere_penetration",
            "m",
            "sphere: r - height of the centre over the incline",
            "relative",
            PENETRATION_FLOOR,
            "the closed form solves MuJoCo's steady normal row exactly (brentq to "
            "1e-14); round-off at the defaults (2e-14), but 4e-10 (sphere) and 7e-10 "
            "(cylinder) at $\\alpha$ = 0.81, $t_c$ = 1.2 ms, r = 0.26 m, from a source not yet "
            "found: 1e-7, MuJoCo's default solver tolerance of 1e-8 on the force, kept",
        ),
        Quantity(
            "cylinder_penetration",
            "m",
            "cylinder: r - height of the axis over the incline (two contacts)",
            "relative",
            PENETRATION_FLOOR,
            "as for the sphere",
        ),
        Quantity(
            "sphere_creep",
            "m/s",
            "sphere: slip speed of the contact point (r - x/2 below the centre) down the slope",
            "relative",
            1e-5,
            "the closed form is exact to first order in x/r (it neglects the contact "
            "frame's tilt by the creep and terms of order $(x/r)^2 \\approx 4 \\times 10^{-6}$): "
            "1e-5",
        ),
        Quantity(
            "max_slip_speed",
            "m/s",
            "largest contact-point slip of the three bodies "
            "after the contact settles (no slip, to the creep)",
            "absolute",
            lambda p, dt: 3 * max(_incline_creep(p, s) for s in SHAPES),
            "the contact rolls (does not slide) if its slip stays at the creep speed: "
            "3x the largest closed-form creep",
        ),
        Quantity(
            "hoop_friction_needed",
            "1",
            "hoop: friction over normal force, "
            "$(g \\sin\\alpha - a)/(g \\cos\\alpha)$ from its measured acceleration: the "
            "least mu for rolling",
            "relative",
            lambda p, dt: _incline_roundoff(p, dt) * _incline_soft_ratio(p, "hoop") ** -1,
            "the acceleration's tolerance carried through $F = m (g \\sin\\alpha - a)$: "
            f"times $a/F = r_c^2/k^2$ ({BOUND} the acceleration's round-off over the run, "
            "carried through)",
        ),
        Quantity(
            "sphere_inertia_ratio",
            "1",
            "sphere: $k^2/r^2 = g \\sin\\alpha/a - 1$ read "
            "from the measured acceleration, against the textbook's 2/5",
            "relative",
            lambda p, dt: 1.2 * (_incline_soft_ratio(p, "sphere") / 0.4 - 1) + FLOOR,
            "informational: the gap to the ideal is the soft contact's, "
            "$(r/(r - x/2))^2 - 1 \\approx x/r$ (the acceleration is graded against the "
            "contact-aware closed form); 1.2x the closed-form gap for scale. Its convergence "
            "as $t_c^2$ is the graded check",
            graded=False,
        ),
    )
    convergence = Convergence(
        "sphere_inertia_ratio",
        factors=(1.0, 0.5, 0.25, 0.125),
        expected_order=2.0,
        parameter="contact_timeconst",
    )

    def check(self, p: InclineParams) -> None:
        needed = {s: theory.friction_needed(p.alpha, theory.INERTIA_RATIO[s]) for s in SHAPES}
        shape = max(needed, key=needed.get)
        if p.mu < needed[shape]:
            raise InputError(
                f"mu = {p.mu:g} is below the friction the {shape} needs to roll without "
                f"slip on alpha = {p.alpha:g} rad: mu >= tan(alpha)/(1 + r^2/k^2) = "
                f"{needed[shape]:.4g}; it would slide with a = g (sin(alpha) - mu cos(alpha)) "
                f"= {theory.sliding_acceleration(p.g, p.alpha, p.mu):.4g} m/s^2"
            )
        x = _incline_penetration(p, "sphere")
        if x > MAX_PENETRATION_RATIO * p.radius:
            raise InputError(
                f"contact_timeconst = {p.contact_timeconst:g} s is too soft for radius = "
                f"{p.radius:g} m: the sphere would sink {x:.3g} m, more than "
                f"{MAX_PENETRATION_RATIO:g} r; shorten the time constant"
            )

    def edit(self, spec: mujoco.MjSpec, p: InclineParams) -> None:
        spec.option.gravity = [0.0, 0.0, -p.g]
        spec.body("incline").quat = _quat(_rotation_y(p.alpha))
        _set_contact(spec, ("incline", *SHAPES), p.contact_timeconst, p.mu)
        r, m = p.radius, p.mass
        spec.geom("sphere").size = [r, 0, 0]
        spec.geom("sphere").mass = m
        cylinder = spec.geom("cylinder")
        cylinder.size = [r, r, 0]
        cylinder.mass = m
        hoop_half_width = 0.4 * r
        spec.geom("hoop").size = [r, hoop_half_width, 0]
        marks.fit_band(spec, "sphere_band", r)
        marks.fit_spoke(spec, "cylinder_spoke", r, r)
        marks.fit_spoke(spec, "hoop_spoke", r, hoop_half_width)
        body = spec.body("hoop")
        body.mass = m
        # thin cylindrical shell: m r^2 about its axis (body y), m r^2/2 + m w^2/3 about a
        # diameter, w its half-width (7.4)
        diametral = m * r * r / 2 + m * hoop_half_width**2 / 3
        body.inertia = [diametral, m * r * r, diametral]

    def timestep(self, p: InclineParams) -> float:
        return p.contact_timeconst / STEPS_PER_TIMECONST

    def duration(self, p: InclineParams) -> float:
        return max(p.duration_s, 2 * SETTLE_TIMECONSTS * p.contact_timeconst)

    def initial_states(self, data: mujoco.MjData, p: InclineParams) -> Iterator[None]:
        rotation = _rotation_y(p.alpha)
        for lateral, shape in zip((-6.0, 0.0, 6.0), SHAPES, strict=True):
            height = p.radius - _incline_penetration(p, shape)
            joint = data.joint(shape)
            joint.qpos[:3] = rotation @ np.array([0.0, lateral * p.radius, height])
            joint.qpos[3:] = _quat(rotation)
        yield

    def _shape_motion(
        self, traj: Trajectory, p: InclineParams, shape: str
    ) -> dict[str, np.ndarray]:
        rotation = _rotation_y(p.alpha)
        down, normal = rotation[:, 0], rotation[:, 2]
        settled = traj.time >= SETTLE_TIMECONSTS * p.contact_timeconst
        pos = traj.sensor(f"{shape}_pos")[settled]
        vel = traj.sensor(f"{shape}_vel")[settled]
        angvel = traj.sensor(f"{shape}_angvel")[settled]
        penetration = p.radius - pos @ normal
        contact_arm = -(p.radius - penetration / 2)[:, None] * normal
        slip = (vel + np.cross(angvel, contact_arm)) @ down
        return {
            "time": traj.time[settled],
            "speed": vel @ down,
            "penetration": penetration,
            "slip": slip,
        }

    def measure(self, trajectories: list[Trajectory], p: InclineParams) -> dict[str, float]:
        traj = trajectories[0]
        _check_step(traj.timestep, p.contact_timeconst)
        motion = {s: self._shape_motion(traj, p, s) for s in SHAPES}
        result = {}
        for shape, m in motion.items():
            result[f"{shape}_acceleration"] = float(np.polyfit(m["time"], m["speed"], 1)[0])
        result["sphere_penetration"] = float(np.mean(motion["sphere"]["penetration"]))
        result["cylinder_penetration"] = float(np.mean(motion["cylinder"]["penetration"]))
        result["sphere_creep"] = float(np.mean(motion["sphere"]["slip"]))
        result["max_slip_speed"] = float(max(np.max(np.abs(m["slip"])) for m in motion.values()))
        a = result["sphere_acceleration"]
        result["sphere_inertia_ratio"] = p.g * math.sin(p.alpha) / a - 1
        result["hoop_friction_needed"] = (p.g * math.sin(p.alpha) - result["hoop_acceleration"]) / (
            p.g * math.cos(p.alpha)
        )
        return result

    def predict(self, p: InclineParams) -> dict[str, float]:
        result = {}
        for shape in SHAPES:
            result[f"{shape}_acceleration"] = theory.incline_acceleration(
                p.g, p.alpha, _incline_soft_ratio(p, shape)
            )
        result["sphere_penetration"] = _incline_penetration(p, "sphere")
        result["cylinder_penetration"] = _incline_penetration(p, "cylinder")
        result["sphere_creep"] = _incline_creep(p, "sphere")
        result["max_slip_speed"] = 0.0
        result["sphere_inertia_ratio"] = theory.INERTIA_RATIO["sphere"]
        result["hoop_friction_needed"] = theory.friction_needed(
            p.alpha, _incline_soft_ratio(p, "hoop")
        )
        return result


# ---- the struck ball: from sliding to rolling (7.11) ------------------------------------

#: the ball must keep at least this fraction of its rest penetration while it slides
#: (the soft cone's push must not lift it): below it the contact flickers and hops
MIN_SLIDING_DEPTH = 0.2
#: the slide must last this many contact time constants, or the transition to rolling
#: (which takes a few tc) blurs the roll-start time
MIN_SLIDE_TIMECONSTS = 10.0


@dataclass(frozen=True)
class StruckParams:
    v0: float = param(
        0.1, unit="m/s", min=0.001, max=10.0, description="launch speed v0 of the centre (no spin)"
    )
    radius: float = param(0.1, unit="m", min=0.01, max=0.5, description="ball radius r")
    mass: float = param(1.0, unit="kg", min=0.01, max=100.0, description="ball mass m")
    mu: float = param(
        0.01, unit="1", min=0.001, max=1.0, description="coefficient of friction $\\mu$"
    )
    g: float = param(9.81, unit="m/s^2", min=0.1, max=100.0, description="gravity g")
    contact_timeconst: float = param(
        0.01, unit="s", min=5e-4, max=0.05, description="contact time constant tc (solref[0])"
    )


#: the struck ball starts in its steady sliding state (depth included), so only the
#: roll start's switch of cone zone leaves a transient, relaxing at d B ~ 1/tc: the fits
#: keep 3 tc (a factor e^-5) away from it
STRUCK_SETTLE_TIMECONSTS = 3.0


def _struck_depth_of_slip(p: StruckParams):
    """Depth x(slip, slip rate) while sliding, with the drift x' = dx/dv_s a_s that the
    falling slip gives it (first order: the drift's own correction is tc/t* smaller)."""

    def steady(slip: float, slip_rate: float, depth_rate: float = 0.0) -> float:
        return theory.sliding_penetration(
            slip,
            slip_rate,
            p.mu,
            p.g,
            p.contact_timeconst,
            DAMPRATIO,
            *SOLIMP,
            impratio=IMPRATIO,
            depth_rate=depth_rate,
        )

    def depth(slip: float, slip_rate: float) -> float:
        step = 1e-4 * max(p.v0, 1e-3)
        slope = (steady(slip + step, slip_rate) - steady(max(slip - step, 0.0), slip_rate)) / (
            slip + step - max(slip - step, 0.0)
        )
        return steady(slip, slip_rate, slope * slip_rate)

    return depth


@lru_cache(maxsize=64)
def _struck_depth_rate(p: StruckParams) -> float:
    """x' at launch: how fast the ball sinks back as its slip falls [m/s]."""
    depth = _struck_depth_of_slip(p)
    step = 1e-4 * p.v0
    rate = _struck_slip_rate(p)
    return (depth(p.v0 + step, rate) - depth(p.v0 - step, rate)) / (2 * step) * rate


def _struck_slip_rate(p: StruckParams) -> float:
    """Rate of the slip while sliding: -mu g (1 + r^2/k^2) (7.11)."""
    return -p.mu * p.g * (1 + 1 / theory.INERTIA_RATIO["sphere"])


def _struck_rest_depth(p: StruckParams) -> float:
    return _penetration(p.g, p.contact_timeconst)


@lru_cache(maxsize=64)
def _struck_soft(p: StruckParams) -> tuple[float, float]:
    return theory.soft_roll_start(
        p.v0, p.mu, p.g, p.radius, theory.INERTIA_RATIO["sphere"], _struck_depth_of_slip(p)
    )


def _struck_ideal_ratio_gap(p: StruckParams) -> float:
    """Relative gap of the contact-aware rolling speed to the textbook's 5/7 v0."""
    return abs(_struck_soft(p)[1] / theory.rolling_speed(p.v0) - 1)


#: the contact-aware prediction carries the depth's drift to first order (the normal
#: row's damping of it, B x'); what it leaves out happens on the contact's own time
#: scale: the drift's start and the switch of cone zone at the roll start, each a few
#: tc long, a fraction of about tc/t* of the soft contact's whole effect on the lever
#: arm, x/(2r). Twice tc/t* times x/r bounds it
def _struck_tolerance(p: StruckParams, _dt: float) -> float:
    t_star = theory.roll_start_time(p.v0, p.mu, p.g)
    return 2 * p.contact_timeconst / t_star * _struck_rest_depth(p) / p.radius + FLOOR


def _slip_end(t: np.ndarray, v: np.ndarray, settle: float) -> float:
    """When the ball stops sliding [s], read from its velocity alone.

    While it slides the centre decelerates at a steady rate, once it rolls it keeps its
    speed: the roll start is the first time after the start's settling that the
    acceleration dv/dt (central differences) rises past the midpoint of its median over
    the first and the last ``settle`` seconds of the run's settled part.
    """
    acceleration = np.gradient(v, t)
    settled = t >= settle
    early = acceleration[settled & (t <= 2 * settle)]
    late = acceleration[t >= t[-1] - settle]
    if early.size < 3 or late.size < 3:
        raise ValueError("the run is too short to see both the slide and the roll")
    midpoint = 0.5 * (float(np.median(early)) + float(np.median(late)))
    rising = np.flatnonzero(settled & (acceleration > midpoint))
    if rising.size == 0:
        raise ValueError("the ball never stops sliding within the run")
    return float(t[rising[0]])


@register
class StruckBall(System):
    name = "struck_ball"
    view_plot = Plot("speed", ("ball",), "speed of the ball")
    title = "A ball launched sliding: from sliding to rolling"
    section = "7.11"
    tags = ("rolling", "contact", "friction", "rigid body")
    model_file = "rolling/struck_ball.xml"
    Params = StruckParams
    integrator = "implicitfast"
    named_elements = ("ball", "floor", "ball_pos", "ball_vel", "ball_angvel")
    notes = (
        "Textbook: Coulomb friction mu m g slows the centre (v = v0 - mu g t) and spins the "
        "ball up until v = w r, at t = 2 v0/(7 mu g), with v = 5/7 v0 (angular momentum "
        "about the contact line is kept). MuJoCo: on the elliptic cone's surface the "
        "sliding force is exactly mu times the normal force, so the deceleration is the "
        "textbook's; but the soft cone also pushes a sliding contact apart, by mu |B v_s| "
        "(B = 2/(dmax tc), v_s the slip speed): the ball rides higher while it slides "
        "(its depth is 1.08e-4 m at rest, 8.6e-5 m at the launch here) and spins up on "
        "a longer lever arm r - x/2. Where mu v0 exceeds g (1-d)/d dmax tc/2 = 0.52 tc (SI "
        "units) the ball leaves the plane and hops (2 m/s at mu = 0.2 and tc = 10 ms: 76 N "
        "of normal force whenever it touches, airborne in between); the lab refuses from "
        "0.41 tc (under 20% of the rest depth left). Since the slide must also last many "
        "tc, t* = 2 v0/(7 mu g) >> tc, mu itself must be small: the default is a ball on "
        "ice, mu = 0.01. The contact-aware prediction (the "
        "textbook's equations with the slip-dependent depth, integrated) matches the "
        "roll-start time to 4e-6 and the rolling speed to 2e-6; the gaps to the textbook "
        "are +7.3e-4 (time) and -2.9e-4 (speed, about (2/7) x/r), shrinking as tc^2 "
        "(with an order-1 part from the push that the ladder keeps small)."
    )
    quantities = (
        Quantity(
            "deceleration",
            "m/s^2",
            "slope of v(t) while the ball slides, against $\\mu g$",
            "relative",
            lambda p, dt: (
                abs(_struck_depth_rate(p)) / (p.g * theory.roll_start_time(p.v0, p.mu, p.g)) + FLOOR
            ),
            "Coulomb's $\\mu f_n$ holds exactly on the cone's surface; $f_n = m (g + x'')$, "
            "and the depth's drift x' changes by at most itself over the slide: "
            "$|x'|/(g t^*)$",
        ),
        Quantity(
            "roll_start_time",
            "s",
            "when slip ends: the sliding line $v_0 - \\mu g t$ meets the rolling speed",
            "relative",
            _struck_tolerance,
            "what the contact-aware model leaves out lasts a few tc (the drift's start, "
            "the zone switch at the roll start): $2 t_c/t^*$ of $x/r$",
        ),
        Quantity(
            "rolling_speed",
            "m/s",
            "speed of the centre once rolling",
            "relative",
            _struck_tolerance,
            "as the roll-start time",
        ),
        Quantity(
            "sliding_depth",
            "m",
            "penetration r - z 3 tc after launch, pushed up by the sliding cone",
            "relative",
            1e-4,
            "the middle-zone closed form at the slip $v_0 + a_s t$ (the spin's share of "
            "the slip, $\\omega x/2$, is neglected: 1e-4 of the slip, times the push's 40% "
            "share of the depth)",
        ),
        Quantity(
            "speed_ratio",
            "1",
            "v / v0 once rolling, against the textbook's 5/7",
            "relative",
            lambda p, dt: 1.2 * _struck_ideal_ratio_gap(p) + FLOOR,
            "informational: the gap to the ideal is the soft contact's (lever arm "
            "r - x/2; the rolling speed is graded against the contact-aware closed form); "
            "the closed form's gap, x1.2, for scale. Its convergence as $t_c^2$ is the "
            "graded check",
            graded=False,
        ),
    )
    convergence = Convergence(
        "speed_ratio", factors=(2.0, 1.0, 0.5), expected_order=2.0, parameter="contact_timeconst"
    )

    def check(self, p: StruckParams) -> None:
        rest = _struck_rest_depth(p)
        launch = theory.sliding_penetration(
            p.v0,
            _struck_slip_rate(p),
            p.mu,
            p.g,
            p.contact_timeconst,
            DAMPRATIO,
            *SOLIMP,
            impratio=IMPRATIO,
        )
        if launch < MIN_SLIDING_DEPTH * rest:
            raise InputError(
                f"mu = {p.mu:g} and v0 = {p.v0:g} m/s are too much for the soft contact "
                f"(contact_timeconst = {p.contact_timeconst:g} s): MuJoCo's cone pushes a "
                f"sliding ball up by mu (2 v_slip/(dmax tc)), which leaves "
                f"{max(launch, 0) / rest:.0%} of its rest depth (at least "
                f"{MIN_SLIDING_DEPTH:.0%} needed); the ball would hop. Lower mu or v0, or "
                "lengthen contact_timeconst"
            )
        slide = theory.roll_start_time(p.v0, p.mu, p.g)
        if slide < MIN_SLIDE_TIMECONSTS * p.contact_timeconst:
            raise InputError(
                f"the slide lasts {slide:.3g} s, less than {MIN_SLIDE_TIMECONSTS:g} contact "
                f"time constants ({p.contact_timeconst:g} s): the roll start would be "
                "blurred by the contact's own response; raise v0 or lower mu"
            )
        if rest > MAX_PENETRATION_RATIO * p.radius:
            raise InputError(
                f"contact_timeconst = {p.contact_timeconst:g} s is too soft for radius = "
                f"{p.radius:g} m: the ball would sink {rest:.3g} m; shorten the time constant"
            )

    def edit(self, spec: mujoco.MjSpec, p: StruckParams) -> None:
        spec.option.gravity = [0.0, 0.0, -p.g]
        _set_contact(spec, ("floor", "ball"), p.contact_timeconst, p.mu)
        ball = spec.geom("ball")
        ball.size = [p.radius, 0, 0]
        ball.mass = p.mass
        marks.fit_band(spec, "ball_band", p.radius)

    def timestep(self, p: StruckParams) -> float:
        return p.contact_timeconst / STEPS_PER_TIMECONST

    def duration(self, p: StruckParams) -> float:
        return 2.0 * theory.roll_start_time(p.v0, p.mu, p.g) + 40 * p.contact_timeconst

    def initial_states(self, data: mujoco.MjData, p: StruckParams) -> Iterator[None]:
        depth = _struck_depth_of_slip(p)(p.v0, _struck_slip_rate(p))
        joint = data.joint("ball")
        joint.qpos[:3] = [0.0, 0.0, p.radius - depth]
        # the steady slide's state: launched at v0, sinking back as the slip falls
        joint.qvel[:3] = [p.v0, 0.0, -_struck_depth_rate(p)]
        yield

    @staticmethod
    def _depth_time(p: StruckParams) -> float:
        """The first sample at or after the settling time: where the depth is read."""
        dt = p.contact_timeconst / STEPS_PER_TIMECONST
        return math.ceil(STRUCK_SETTLE_TIMECONSTS * p.contact_timeconst / dt - 1e-9) * dt

    def measure(self, trajectories: list[Trajectory], p: StruckParams) -> dict[str, float]:
        traj = trajectories[0]
        _check_step(traj.timestep, p.contact_timeconst)
        t = traj.time
        v = traj.sensor("ball_vel")[:, 0]
        settle = STRUCK_SETTLE_TIMECONSTS * p.contact_timeconst
        switch = _slip_end(t, v, settle)
        sliding = (t >= settle) & (t <= switch - settle)
        rolling = t >= switch + 2 * settle
        if np.count_nonzero(sliding) < 10 or np.count_nonzero(rolling) < 10:
            raise ValueError("too few samples in the sliding or rolling phase")
        slope, intercept = np.polyfit(t[sliding], v[sliding], 1)
        speed = float(np.mean(v[rolling]))
        return {
            "deceleration": float(-slope),
            "roll_start_time": float((intercept - speed) / -slope),
            "rolling_speed": speed,
            "sliding_depth": float(p.radius - traj.sensor("ball_pos")[np.argmax(sliding), 2]),
            "speed_ratio": speed / p.v0,
        }

    def predict(self, p: StruckParams) -> dict[str, float]:
        t_star, speed = _struck_soft(p)
        return {
            "deceleration": p.mu * p.g,
            "roll_start_time": t_star,
            "rolling_speed": speed,
            "sliding_depth": _struck_depth_of_slip(p)(
                p.v0 + _struck_slip_rate(p) * self._depth_time(p), _struck_slip_rate(p)
            ),
            "speed_ratio": 5 / 7,
        }


# ---- the rolling disk (7.15, 7.16) -------------------------------------------------------

NOTES_CIRCLE = (
    "Textbook (7.15): a thin disk (sharp rim, rigid contact) rolling steadily at tilt "
    "theta with its centre at speed V runs on a circle of radius R with precession rate "
    "Omega = V/R, Omega^2 cos(theta) [R (C/a + m a) + A sin(theta)] = m g a sin(theta). "
    "The model's rim is an ellipsoid (a, a, 2 mm), whose contact point sits b^2/a off the "
    "sharp rim's: Omega is 4.2e-4 lower at the defaults (rigid contact). MuJoCo's rows "
    "constrain J qacc, the contact material point's acceleration without the velocity-"
    "product term, and in steady rolling that is not zero (the axis turns: w' = s Omega "
    "cos(theta) y): the normal row sinks to 1.66e-4 m instead of the static 1.08e-4 m, "
    "and the radial friction row creeps outward at 4.2e-4 m/s, dissipating 8.4e-4 W, so "
    "the disk slowly loses speed (5.5e-4 /s at tc = 10 ms, proportional to tc) and "
    "spirals in. The lab therefore applies the steady relation to the run's mean tilt "
    "and speed; the contact-aware closed form (depth, creep, power) matches the "
    "simulation, and the soft contact's own gap to the rigid one (+2.9e-4 on Omega) "
    "shrinks as tc^2."
)

#: half-thickness b of the ellipsoid rim (models/rolling/disk.xml)
RIM_HALF_THICKNESS = 0.002
#: the disk is the dearest model per step (RK4): 10 steps per contact time constant gave
#: the same wobble frequency as 20 to 1e-8 and the same circle to 1e-7 (measured)
DISK_STEPS_PER_TIMECONST = 10


def _edit_disk(spec: mujoco.MjSpec, p: Any) -> None:
    """Gravity, contact and the thin disk's inertia (explicit: the ellipsoid is only the
    contact shape), C = m a^2/2 on the axis (body z), A = m a^2/4 on diameters (7.4)."""
    spec.option.gravity = [0.0, 0.0, -p.g]
    _set_contact(spec, ("floor", "disk"), p.contact_timeconst, p.mu)
    spec.geom("disk").size = [p.radius, p.radius, RIM_HALF_THICKNESS]
    marks.fit_spoke(spec, "disk_spoke", p.radius, RIM_HALF_THICKNESS)
    body = spec.body("disk")
    axial, diametral = theory.thin_disk_inertia(p.mass, p.radius)
    body.mass = p.mass
    body.inertia = [diametral, diametral, axial]


def _disk_depth(p: Any) -> float:
    return _penetration(p.g, p.contact_timeconst)


def _disk_pose(
    radius: float, tilt: float, depth: float, centre_x: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """Centre position and orientation of a disk leaning by ``tilt`` toward -x while it
    rolls along +y; body axes (t, u, n): t = y forward, u up the disk, n its axis."""
    sin, cos = math.sin(tilt), math.cos(tilt)
    forward = np.array([0.0, 1.0, 0.0])
    up = np.array([-sin, 0.0, cos])
    axis = np.array([cos, 0.0, sin])
    rotation = np.stack([forward, up, axis], axis=1)
    height = math.hypot(radius * cos, RIM_HALF_THICKNESS * sin) - depth
    return np.array([centre_x, 0.0, height]), rotation


@dataclass(frozen=True)
class DiskCircleParams:
    tilt: float = param(
        0.3,
        unit="rad",
        min=0.05,
        max=1.0,
        description="tilt $\\theta$ of the disk's plane from the vertical",
    )
    speed: float = param(
        1.0, unit="m/s", min=0.2, max=5.0, description="speed V of the disk's centre"
    )
    radius: float = param(0.1, unit="m", min=0.02, max=0.5, description="disk radius a")
    mass: float = param(1.0, unit="kg", min=0.01, max=100.0, description="disk mass m")
    mu: float = param(1.0, unit="1", min=0.1, max=2.0, description="coefficient of friction")
    g: float = param(9.81, unit="m/s^2", min=0.1, max=100.0, description="gravity g")
    contact_timeconst: float = param(
        0.01, unit="s", min=5e-4, max=0.05, description="contact time constant tc (solref[0])"
    )
    turns: float = param(
        1.0, unit="1", min=0.25, max=10.0, description="precession turns simulated"
    )


def _circle_state(
    p: DiskCircleParams, tilt: float, speed: float, *, soft: bool = True, rim: bool = True
) -> dict[str, float]:
    """Steady circle at this tilt and speed: soft contact on the ellipsoid rim (the
    model), rigid contact on that rim, or (rim=False) the textbook's thin sharp disk."""
    axial, diametral = theory.thin_disk_inertia(p.mass, p.radius)
    if not rim:
        path_radius, omega = theory.disk_steady_circle(
            p.radius, p.mass, axial, diametral, p.g, tilt, speed
        )
        return {"path_radius": path_radius, "precession_rate": omega, "spin": -speed / p.radius}
    return theory.disk_soft_steady_circle(
        p.mass,
        axial,
        diametral,
        p.g,
        tilt,
        speed,
        p.radius,
        RIM_HALF_THICKNESS,
        p.contact_timeconst,
        DAMPRATIO,
        *SOLIMP,
        impratio=IMPRATIO,
        soft=soft,
    )


@lru_cache(maxsize=64)
def _circle_soft(p: DiskCircleParams) -> dict[str, float]:
    return _circle_state(p, p.tilt, p.speed)


def _circle_gap(p: DiskCircleParams, reference: dict[str, float]) -> float:
    """Relative gap of the soft-contact precession rate to a reference's."""
    return abs(_circle_soft(p)["precession_rate"] / reference["precession_rate"] - 1)


def _circle_fit(x: np.ndarray, y: np.ndarray) -> float:
    """Radius of the least-squares circle through the points (x, y) (Kasa's fit) [m]."""
    design = np.stack([x, y, np.ones_like(x)], axis=1)
    (a, b, c), *_ = np.linalg.lstsq(design, x * x + y * y, rcond=None)
    return float(math.sqrt(c + a * a / 4 + b * b / 4))


def _disk_energy(traj: Trajectory, p: Any) -> np.ndarray:
    """Kinetic plus potential energy of the disk from its sensors [J], with the mass and
    the principal moments the compiled model carries (diametral, diametral, axial)."""
    body = traj.model.body("disk")
    diametral, axial = float(body.inertia[0]), float(body.inertia[2])
    mass = float(body.mass[0])
    vel, angvel = traj.sensor("disk_vel"), traj.sensor("disk_angvel")
    axis, height = traj.sensor("disk_axis"), traj.sensor("disk_pos")[:, 2]
    on_axis = np.sum(angvel * axis, axis=1)
    rotation = 0.5 * (axial * on_axis**2 + diametral * (np.sum(angvel**2, axis=1) - on_axis**2))
    gravity = -float(traj.model.opt.gravity[2])
    return 0.5 * mass * np.sum(vel**2, axis=1) + rotation + mass * gravity * height


#: the steady relation is applied to the run's mean tilt and speed: the disk drifts
#: slowly (it loses the power P), and means of a linear drift are the values at mid-run,
#: where the relation holds to second order in the drift, (|P| T / E)^2; the nutation left
#: by the start (its amplitude is set by the closed forms' own neglect, about tc/T of
#: the soft corrections) averages out over the run to 1/(turns * nutations) of itself
def _circle_tolerance(p: DiskCircleParams, _dt: float) -> float:
    soft = _circle_soft(p)
    energy = 0.5 * p.mass * p.speed**2 * 1.75  # translation + spin + precession, thin disk
    drift = abs(soft["power"]) * p.turns * 2 * math.pi / soft["precession_rate"] / energy
    return SAFETY * drift**2 + FLOOR


@register
class RollingDiskCircle(System):
    overlays = (
        Trail("disk", name="disk_path", role="marker", description="the path of the disk's centre"),
    )
    name = "rolling_disk_circle"
    view_plot = Plot("lean", ("disk",), "lean of the disk")
    title = "Rolling disk in steady circular motion"
    section = "7.15"
    tags = ("rolling", "contact", "core", "rigid body", "gyroscopic")
    model_file = "rolling/disk.xml"
    Params = DiskCircleParams
    integrator = "RK4"
    named_elements = ("disk", "floor", "disk_pos", "disk_vel", "disk_angvel", "disk_axis")
    notes = NOTES_CIRCLE
    quantities = (
        Quantity(
            "precession_rate",
            "rad/s",
            "rate of the heading (raw), against the soft-contact steady circle at the "
            "run's mean tilt and speed (the prediction is evaluated at that measured state)",
            "relative",
            _circle_tolerance,
            "second order in the slow drift, $(|P| T/E)^2$, x SAFETY",
        ),
        Quantity(
            "path_radius",
            "m",
            "radius of the centre's path (least-squares circle, raw), "
            "against the steady circle at the mean tilt and speed",
            "relative",
            _circle_tolerance,
            "as the precession rate",
        ),
        Quantity(
            "spin",
            "rad/s",
            "angular velocity on the disk's axis (raw mean), against the steady circle "
            "at the mean tilt and speed",
            "relative",
            _circle_tolerance,
            "as the precession rate",
        ),
        Quantity(
            "depth",
            "m",
            "penetration: rim height over the floor minus the centre's",
            "relative",
            1e-3,
            "the closed form with the normal row's a_n; the nutation left by the "
            "start moves the depth by about 1e-4 of itself",
        ),
        Quantity(
            "power",
            "W",
            "rate of change of the energy (the soft contact's creep dissipates it)",
            "relative",
            0.01,
            "the creep's closed form neglects the nutation and the drift of the "
            "state over the run ($|P| T/E = 3 \\times 10^{-3}$ at the defaults), and the energy's "
            "slope carries the nutation's exchange of energy with the contact: 1%",
        ),
        Quantity(
            "precession_rigid_ratio",
            "rad/s",
            "the simulated Omega against the rigid contact's steady "
            "circle (same rounded rim) at the mean tilt and speed: the error is the soft "
            "contact's own gap (informational)",
            "relative",
            lambda p, dt: (
                1.2 * _circle_gap(p, _circle_state(p, p.tilt, p.speed, soft=False))
                + _circle_tolerance(p, dt)
            ),
            "informational: the gap to a rigid contact the model does not have; the "
            "closed-form gap between soft and rigid contact, x1.2, for scale. Its "
            "convergence as $t_c^2$ is the graded check",
            graded=False,
        ),
        Quantity(
            "precession_textbook_ratio",
            "rad/s",
            "the simulated Omega against the textbook's thin disk "
            "(sharp rim, rigid contact) at the mean tilt and speed (informational)",
            "relative",
            lambda p, dt: (
                1.2 * _circle_gap(p, _circle_state(p, p.tilt, p.speed, rim=False))
                + _circle_tolerance(p, dt)
            ),
            "informational: the gap of rounded rim and soft contact to the textbook's "
            "idealization; the closed-form gap, x1.2, for scale",
            graded=False,
        ),
    )
    convergence = Convergence(
        "precession_rigid_ratio",
        factors=(2.0, 1.0, 0.5),
        expected_order=2.0,
        parameter="contact_timeconst",
    )

    def check(self, p: DiskCircleParams) -> None:
        soft = _circle_soft(p)
        if soft["path_radius"] < 2 * p.radius:
            raise InputError(
                f"tilt = {p.tilt:g} rad at speed = {p.speed:g} m/s gives a circle of radius "
                f"{soft['path_radius']:.3g} m, under twice the disk's radius: the disk would "
                "pivot rather than roll on a circle; raise the speed or lower the tilt"
            )
        if soft["depth"] > MAX_PENETRATION_RATIO * p.radius:
            raise InputError(
                f"contact_timeconst = {p.contact_timeconst:g} s is too soft for radius = "
                f"{p.radius:g} m: the disk would sink {soft['depth']:.3g} m"
            )
        friction = soft["precession_rate"] ** 2 * soft["path_radius"] / p.g
        if friction > p.mu:
            raise InputError(
                f"mu = {p.mu:g} cannot hold the disk on its circle: the centripetal force "
                f"needs mu >= Omega^2 R / g = {friction:.3g}"
            )

    def edit(self, spec: mujoco.MjSpec, p: DiskCircleParams) -> None:
        _edit_disk(spec, p)

    def timestep(self, p: DiskCircleParams) -> float:
        return p.contact_timeconst / DISK_STEPS_PER_TIMECONST

    def duration(self, p: DiskCircleParams) -> float:
        return p.turns * 2 * math.pi / _circle_soft(p)["precession_rate"]

    def initial_states(self, data: mujoco.MjData, p: DiskCircleParams) -> Iterator[None]:
        soft = _circle_soft(p)
        omega, spin3 = soft["precession_rate"], soft["spin"]
        centre, rotation = _disk_pose(p.radius, p.tilt, soft["depth"], soft["path_radius"])
        axis = rotation[:, 2]
        angular = omega * np.array([0.0, 0.0, 1.0]) + (spin3 - omega * math.sin(p.tilt)) * axis
        joint = data.joint("disk")
        joint.qpos[:3] = centre
        joint.qpos[3:] = _quat(rotation)
        # the centre moves on the circle, and outward at the contact's radial creep
        joint.qvel[:3] = [soft["creep"], p.speed, 0.0]
        joint.qvel[3:] = rotation.T @ angular  # a free joint's angular velocity is local
        yield

    def measure(self, trajectories: list[Trajectory], p: DiskCircleParams) -> dict[str, float]:
        from labs.engine import measure

        traj = trajectories[0]
        _check_step(traj.timestep, p.contact_timeconst)
        pos, axis = traj.sensor("disk_pos"), traj.sensor("disk_axis")
        vel, angvel = traj.sensor("disk_vel"), traj.sensor("disk_angvel")
        omega = measure.rate(traj.time, np.arctan2(axis[:, 1], axis[:, 0]))
        rim = np.hypot(p.radius * np.sqrt(1 - axis[:, 2] ** 2), RIM_HALF_THICKNESS * axis[:, 2])
        # the raw measured values; the closed forms are in predict (at the parameters)
        return {
            "precession_rate": omega,
            "path_radius": _circle_fit(pos[:, 0], pos[:, 1]),
            "spin": float(np.mean(np.sum(angvel * axis, axis=1))),
            "depth": float(np.mean(rim - pos[:, 2])),
            "power": float(np.polyfit(traj.time, _disk_energy(traj, p), 1)[0]),
            "precession_rigid_ratio": omega,
            "precession_textbook_ratio": omega,
            "mean_tilt": float(np.mean(np.arcsin(axis[:, 2]))),
            "mean_speed": float(np.mean(np.hypot(vel[:, 0], vel[:, 1]))),
        }

    def predict_measured(
        self, p: DiskCircleParams, measured: Mapping[str, float]
    ) -> dict[str, float]:
        """The steady circle at the run's mean tilt and speed (the disk slowly loses speed,
        8.6e-4 of it by mid-run at the defaults, so the parameters' circle is 1.2e-3 off in
        Omega): the relation holds there to second order in the drift. Depth and power
        are the closed forms at the parameters."""
        tilt, speed = measured["mean_tilt"], measured["mean_speed"]
        at_state = _circle_state(p, tilt, speed)
        return self.predict(p) | {
            "precession_rate": at_state["precession_rate"],
            "path_radius": at_state["path_radius"],
            "spin": at_state["spin"],
            "precession_rigid_ratio": _circle_state(p, tilt, speed, soft=False)["precession_rate"],
            "precession_textbook_ratio": _circle_state(p, tilt, speed, rim=False)[
                "precession_rate"
            ],
        }

    def predict(self, p: DiskCircleParams) -> dict[str, float]:
        soft = _circle_soft(p)
        return {
            "precession_rate": soft["precession_rate"],
            "path_radius": soft["path_radius"],
            "spin": soft["spin"],
            "depth": soft["depth"],
            "power": soft["power"],
            "precession_rigid_ratio": _circle_state(p, p.tilt, p.speed, soft=False)[
                "precession_rate"
            ],
            "precession_textbook_ratio": _circle_state(p, p.tilt, p.speed, rim=False)[
                "precession_rate"
            ],
        }


# ---- stability of the upright rolling disk (7.16) ----------------------------------------

#: a case of the diagram's sweep counts as fallen when its tilt passes this (rad). A
#: stable case wobbles with the kick's linear amplitude theta'0/lambda (0.028 rad at 1.02
#: critical for a kick of 0.05 rad/s); below critical the disk does not lie down but leans
#: into a circle of tilt about 1.5 sqrt(1 - w/w_c) rad (measured: 0.22 at 0.98). The
#: diagram shows it; the threshold itself is measured from the linear wobble (below)
FALLEN_TILT = 0.1
#: tilt rate (rad/s) of the threshold's cases: small enough that the motion stays linear
#: (the largest tilt over 1.5 s is 0.04 rad at 0.9 critical, 1.5e-3 rad at critical), so
#: the fitted lambda^2 is the linear theory's; at 1e-2 rad/s the fit at 0.9 critical
#: already reads -6.5 instead of -14.8 (1/s^2): the nonlinear lean into a circle
THRESHOLD_KICK = 1e-3
#: the fit of lambda^2 uses the samples before the tilt first reaches this (rad): past it
#: a falling disk is no longer linear
LINEAR_TILT = 0.02
#: the threshold's refinement: rounds of batched runs, each at this many spins evenly
#: inside the bracket, which shrinks the bracket (REFINE_POINTS + 1)-fold a round
REFINE_ROUNDS = 3
REFINE_POINTS = 3


def _fitted_lambda_squared(time: np.ndarray, tilt: np.ndarray) -> float:
    """lambda^2 [1/s^2] of the linear wobble theta'' = -lambda^2 theta, fitted to a run.

    A disk started upright at tilt 0 with a tilt rate and no heading rate obeys the
    homogeneous equation of 7.16 (the heading rate it gains is proportional to the tilt);
    lambda^2 > 0 wobbles, lambda^2 < 0 falls. theta'' is the central second difference of
    the sampled tilt; the least-squares lambda^2 = -sum(theta theta'') / sum(theta^2) over
    the samples before the tilt first reaches :data:`LINEAR_TILT`.
    """
    large = np.flatnonzero(np.abs(tilt) >= LINEAR_TILT)
    end = int(large[0]) if large.size else tilt.size
    if end < 20:
        raise ValueError(f"the tilt reached {LINEAR_TILT} rad within {end} samples")
    theta = tilt[:end]
    h = float(time[1] - time[0])
    second = (theta[2:] - 2 * theta[1:-1] + theta[:-2]) / h**2
    middle = theta[1:-1]
    return float(-np.sum(second * middle) / np.sum(middle * middle))


NOTES_STABILITY = (
    "Textbook (7.16): upright straight rolling of a thin disk is stable above the critical "
    "spin w^2 = m g a A/(C (C + m a^2)) = g/(3a) (5.72 rad/s for a = 0.1 m); above it the "
    "tilt wobbles at lambda^2 = [C (C + m a^2) w^2 - A m g a]/(A (A + m a^2)). The lab "
    "measures the threshold from the simulated tilt alone: an upright disk kicked at a "
    "small tilt rate (1e-3 rad/s, linear) at each spin of a sweep built from the "
    "parameters (0.35 to 0.85 sqrt(g/a), 10 spins), the fit of theta'' = -lambda^2 theta "
    "to each run, the sign change of lambda^2 bracketed, then 3 rounds of 3 batched runs "
    "inside the bracket (64x narrower: 8.6e-3 rad/s) and a secant. At the defaults it "
    "reads 5.71939 rad/s, 1.75e-4 above the textbook's 5.71839 (the rim and the soft "
    "contact each shift it by about 2e-4, in opposite senses); kicked at 1e-2 rad/s the "
    "fit would already be nonlinear (-6.5 instead of -14.8 s^-2 at 0.9 critical). A "
    "sweep at `kick`, simulated by `dynlab diagram` only (below critical the disk does "
    "not fall flat but leans over into a circle, tilt about 1.5 sqrt(1 - w/w_c) rad; "
    "above it the tilt stays at the linear theta'0/lambda), draws the maximum tilt "
    "against spin with the analytic and the simulated thresholds. The wobble frequency is "
    "compared with the contact-aware value: the equations of a rolling ellipsoid (the "
    "model's rim, a, a, 2 mm) integrated with scipy, with the soft contact point raised "
    "by x/2. The rounded rim raises lambda by 9.7e-5, the soft contact lowers it by "
    "1.03e-4 at tc = 10 ms (shrinking as tc^2): at the defaults they nearly cancel, the "
    "contact-aware value sits 5.5e-6 and the simulation 7.7e-6 below the textbook's "
    "12.7091 rad/s. A start state that "
    "is not rolling (the kick without the centre's matching sideways velocity) costs a "
    "friction impulse and shifted lambda by 1e-4: the lab starts exactly rolling."
)


@dataclass(frozen=True)
class DiskStabilityParams:
    spin: float = param(
        10.0,
        unit="rad/s",
        min=1.0,
        max=100.0,
        description="spin w of the case whose wobble is measured",
    )
    kick: float = param(
        0.1,
        unit="rad/s",
        min=1e-3,
        max=0.5,
        description="initial tilt rate $\\theta'_0$ of the diagram's sweep (the threshold's "
        "own runs are kicked at 1e-3 rad/s, linear)",
    )
    wobble_kick: float = param(
        0.01,
        unit="rad/s",
        min=1e-4,
        max=0.5,
        description="initial tilt rate of the wobble case (small: linear)",
    )
    radius: float = param(0.1, unit="m", min=0.02, max=0.5, description="disk radius a")
    mass: float = param(1.0, unit="kg", min=0.01, max=100.0, description="disk mass m")
    mu: float = param(1.0, unit="1", min=0.1, max=2.0, description="coefficient of friction")
    g: float = param(9.81, unit="m/s^2", min=0.1, max=100.0, description="gravity g")
    contact_timeconst: float = param(
        0.01, unit="s", min=5e-4, max=0.05, description="contact time constant tc (solref[0])"
    )
    sweep_low: float = param(
        0.35,
        unit="1",
        min=0.05,
        max=2.0,
        description="lowest spin of the sweep, in units of the disk's own rate $\\sqrt{g/a}$",
    )
    sweep_high: float = param(
        0.85,
        unit="1",
        min=0.1,
        max=5.0,
        description="highest spin of the sweep, in units of $\\sqrt{g/a}$",
    )
    sweep_points: float = param(
        10, unit="1", min=3, max=200, description="number of spins in the sweep", integer=True
    )
    duration_s: float = param(
        1.5, unit="s", min=0.5, max=30.0, description="time simulated (every case)"
    )


def _critical_spin(p: DiskStabilityParams) -> float:
    axial, diametral = theory.thin_disk_inertia(p.mass, p.radius)
    return theory.disk_critical_spin(p.radius, p.mass, axial, diametral, p.g)


def _sweep_spins(p: DiskStabilityParams) -> np.ndarray:
    """The sweep's spins [rad/s]: from the parameters alone, in units of the disk's own
    rate sqrt(g/a) (dimensional analysis; no closed form of the threshold)."""
    return math.sqrt(p.g / p.radius) * np.linspace(p.sweep_low, p.sweep_high, int(p.sweep_points))


def _refined_bracket_width(p: DiskStabilityParams) -> float:
    """Width [rad/s] of the bracket the refinement leaves: one sweep step, shrunk
    (REFINE_POINTS + 1)-fold by each of REFINE_ROUNDS rounds."""
    spins = _sweep_spins(p)
    return float(spins[1] - spins[0]) / (REFINE_POINTS + 1) ** REFINE_ROUNDS


def _wobble(p: DiskStabilityParams, spin: float) -> float:
    """The textbook's lambda (thin sharp disk, rigid contact); negative: growth rate."""
    axial, diametral = theory.thin_disk_inertia(p.mass, p.radius)
    return theory.disk_wobble_frequency(p.radius, p.mass, axial, diametral, p.g, spin)


def _wobble_rim(p: DiskStabilityParams, soft: bool) -> float:
    """lambda of the model's ellipsoid rim, rigid or with the soft contact point's lift."""
    lift = _disk_depth(p) / 2 if soft else 0.0
    return _wobble_ellipsoid(p.mass, p.radius, p.g, p.spin, lift)


@lru_cache(maxsize=64)
def _wobble_ellipsoid(mass: float, radius: float, g: float, spin: float, lift: float) -> float:
    axial, diametral = theory.thin_disk_inertia(mass, radius)
    return theory.rolling_disk_wobble_numeric(
        mass, axial, diametral, g, spin, radius, RIM_HALF_THICKNESS, lift
    )


def _rolling_start(data: mujoco.MjData, p: DiskStabilityParams, spin: float, kick: float) -> None:
    """The disk upright, rolling toward +y on the radius r_c = a - x/2 at ``spin``, tilting
    at the rate ``kick``: the contact point (r_c below the centre) at rest, v = -w x d
    (without the kick's sideways share the start would cost a friction impulse)."""
    depth = _disk_depth(p)
    rolling_radius = theory.effective_radius(p.radius, depth)
    centre, rotation = _disk_pose(p.radius, 0.0, depth)
    axis, forward = rotation[:, 2], rotation[:, 0]
    joint = data.joint("disk")
    joint.qpos[:3] = centre
    joint.qpos[3:] = _quat(rotation)
    angular = -spin * axis + kick * forward
    joint.qvel[:3] = -np.cross(angular, np.array([0.0, 0.0, -rolling_radius]))
    joint.qvel[3:] = rotation.T @ angular  # a free joint's angular velocity is local


#: the spin, over the textbook's threshold, at which the rim's and the soft contact's shifts
#: of lambda are evaluated for the threshold's tolerance: near the threshold, where they
#: act, and far enough above it for the numeric wobble to oscillate
SHIFT_REFERENCE = 1.2


def _threshold_tolerance(p: DiskStabilityParams, _dt: float) -> float:
    """Relative: the refined bracket's width (the simulated zero of lambda^2 lies in it),
    plus the model's known shift of the threshold from the textbook's sharp rigid disk.

    The rounded rim and the soft contact each shift lambda by a relative e at the spin
    w = 1.2 w_c; with 7.16's lambda^2 = K (w^2 - w_c^2), d(lambda^2) = 2 e lambda^2 moves
    w_c by e (w^2 - w_c^2)/w_c^2 relative. The two are bounded separately: at the defaults
    they nearly cancel (2.0e-4 and 3.3e-4 of w_c, the measured threshold 1.75e-4 high); a
    soft, wide disk (a = 0.39 m, tc = 36 ms) shifts it by 3.0e-3 (measured 3.3e-3)."""
    critical = _critical_spin(p)
    near = dataclasses.replace(p, spin=SHIFT_REFERENCE * critical)
    textbook = _wobble(near, near.spin)
    lever = SHIFT_REFERENCE**2 - 1
    rim = abs(_wobble_rim(near, False) / textbook - 1)
    soft = abs(_wobble_rim(near, True) / _wobble_rim(near, False) - 1)
    return _refined_bracket_width(p) / critical + (rim + soft) * lever


def _wobble_tolerance(p: DiskStabilityParams, _dt: float) -> float:
    """Relative: the wobble's nonlinearity, 10 (theta'0/lambda)^2, and the soft contact's
    second order, 2 (x/a)^2 (the depth itself oscillates with the wobble: measured
    2.2e-6 at the defaults, 1.1e-5 at tc = 20 ms), over the frequency fit's 1e-7."""
    amplitude = p.wobble_kick / _wobble(p, p.spin)
    return 10 * amplitude**2 + 2 * (_disk_depth(p) / p.radius) ** 2 + 1e-7


@register
class RollingDiskStability(System):
    overlays = (
        Trail("disk", name="disk_path", role="marker", description="the path of the disk's centre"),
    )
    view_plot = Plot("lean", ("disk",), "lean of the disk")
    name = "rolling_disk_stability"
    title = "Stability of the upright rolling disk"
    section = "7.16"
    tags = ("rolling", "contact", "core", "rigid body", "gyroscopic", "stability")
    model_file = "rolling/disk.xml"
    Params = DiskStabilityParams
    integrator = "RK4"
    named_elements = ("disk", "floor", "disk_pos", "disk_vel", "disk_angvel", "disk_axis")
    notes = NOTES_STABILITY
    quantities = (
        Quantity(
            "critical_spin",
            "rad/s",
            "spin where the fitted lambda^2 of the simulated tilt (theta'' = -lambda^2 "
            "theta, kicked at 1e-3 rad/s) changes sign: bracketed on the sweep (spins in "
            "units of sqrt(g/a)), refined by 3 rounds of 3 batched runs, then a secant",
            "relative",
            _threshold_tolerance,
            "the refined bracket's width (the sweep's step $/4^3$), plus the rounded rim's "
            "and the soft contact's shifts of the threshold, each $e (w^2 - w_c^2)/w_c^2$ "
            "from their relative shift $e$ of $\\lambda$ at $w = 1.2 w_c$ (the prediction is "
            "the textbook's sharp rigid disk, $\\sqrt{g/3a}$)",
        ),
        Quantity(
            "wobble_frequency",
            "rad/s",
            "frequency of the tilt at `spin`, against the "
            "rolling ellipsoid's with the soft contact point (scipy)",
            "relative",
            _wobble_tolerance,
            "nonlinearity $10 (\\theta'_0/\\lambda)^2$ plus the soft contact's second order "
            "$2 (x/a)^2$",
        ),
        Quantity(
            "wobble_rigid_ratio",
            "rad/s",
            "the simulated $\\lambda$ against the rigid contact's on the same rim: the error is "
            "the soft contact's own gap (informational)",
            "relative",
            lambda p, dt: (
                1.2 * abs(_wobble_rim(p, True) / _wobble_rim(p, False) - 1)
                + _wobble_tolerance(p, dt)
            ),
            "informational: the gap to an idealization the model does not reach (a rigid "
            "contact); the closed-form gap (contact point raised x/2), x1.2, is shown for "
            "scale. Its convergence as $t_c^2$ is the graded check",
            graded=False,
        ),
        Quantity(
            "wobble_textbook_ratio",
            "rad/s",
            "the simulated $\\lambda$ against the textbook's thin sharp disk (informational)",
            "relative",
            lambda p, dt: (
                1.2 * abs(_wobble_rim(p, True) / _wobble(p, p.spin) - 1) + _wobble_tolerance(p, dt)
            ),
            "informational: the gap of rounded rim and soft contact together to the "
            "textbook's sharp rigid disk; x1.2 the closed-form gap for scale",
            graded=False,
        ),
    )
    convergence = Convergence(
        "wobble_rigid_ratio",
        factors=(2.0, 1.0, 0.5),
        expected_order=2.0,
        parameter="contact_timeconst",
    )

    def check(self, p: DiskStabilityParams) -> None:
        critical = _critical_spin(p)
        if p.spin <= 1.05 * critical:
            raise InputError(
                f"spin = {p.spin:g} rad/s must exceed the critical spin {critical:.4g} rad/s "
                "by 5% for a wobble to measure (below it the upright disk falls)"
            )
        if p.sweep_high <= p.sweep_low:
            raise InputError(
                f"sweep_high = {p.sweep_high:g} must exceed sweep_low = {p.sweep_low:g}"
            )
        if _disk_depth(p) > MAX_PENETRATION_RATIO * p.radius:
            raise InputError(
                f"contact_timeconst = {p.contact_timeconst:g} s is too soft for radius = "
                f"{p.radius:g} m"
            )

    def edit(self, spec: mujoco.MjSpec, p: DiskStabilityParams) -> None:
        _edit_disk(spec, p)

    def timestep(self, p: DiskStabilityParams) -> float:
        return p.contact_timeconst / DISK_STEPS_PER_TIMECONST

    def duration(self, p: DiskStabilityParams) -> float:
        return p.duration_s

    def initial_states(self, data: mujoco.MjData, p: DiskStabilityParams) -> Iterator[None]:
        """The threshold's runs, one per spin of the sweep (kicked at
        :data:`THRESHOLD_KICK`), then the wobble case at ``spin`` (``wobble_kick``)."""
        for spin in _sweep_spins(p):
            _rolling_start(data, p, float(spin), THRESHOLD_KICK)
            yield
        _rolling_start(data, p, p.spin, p.wobble_kick)
        yield

    @staticmethod
    def _tilts(trajectories: list[Trajectory]) -> list[np.ndarray]:
        return [np.arcsin(np.clip(tr.sensor("disk_axis")[:, 2], -1, 1)) for tr in trajectories]

    def threshold(self, p: DiskStabilityParams, trajectories: list[Trajectory]) -> Threshold:
        """The simulated threshold: where the fitted lambda^2 of the threshold's runs
        (kicked at THRESHOLD_KICK) changes sign, bracketed on the sweep and refined by
        REFINE_ROUNDS rounds of REFINE_POINTS batched runs (labs.engine.threshold)."""
        n = int(p.sweep_points)

        def growth(run: Trajectory) -> float:
            return -_fitted_lambda_squared(run.time, self._tilts([run])[0])

        return refine_threshold(
            _sweep_spins(p),
            trajectories[:n],
            growth,
            rounds=REFINE_ROUNDS,
            points=REFINE_POINTS,
            name="the spin",
        )

    def measure(self, trajectories: list[Trajectory], p: DiskStabilityParams) -> dict[str, float]:
        from labs.engine import measure

        _check_step(trajectories[0].timestep, p.contact_timeconst)
        critical = self.threshold(p, trajectories).value
        tilt = self._tilts(trajectories[-1:])[0]
        wobble = float(measure.frequencies(trajectories[-1].time, tilt, 1)[0][0])
        return {
            "critical_spin": critical,
            "wobble_frequency": wobble,
            # the simulated lambda itself: the gaps are the errors against the references
            "wobble_rigid_ratio": wobble,
            "wobble_textbook_ratio": wobble,
        }

    def predict(self, p: DiskStabilityParams) -> dict[str, float]:
        return {
            "critical_spin": _critical_spin(p),
            "wobble_frequency": _wobble_rim(p, True),
            "wobble_rigid_ratio": _wobble_rim(p, False),
            "wobble_textbook_ratio": _wobble(p, p.spin),
        }

    def _kicked_sweep(self, p: DiskStabilityParams, like: Trajectory) -> list[Trajectory]:
        """The sweep's spins kicked at ``kick`` (the diagram's runs), in one rollout on the
        model of ``like`` and as long as it."""
        from labs.engine.simulate import simulate, state_of

        model = like.model
        data = mujoco.MjData(model)
        rows = []
        for spin in _sweep_spins(p):
            mujoco.mj_resetData(model, data)
            _rolling_start(data, p, float(spin), p.kick)
            mujoco.mj_forward(model, data)
            rows.append(state_of(model, data))
        return simulate(model, np.array(rows), like.time.size - 1)

    def diagram(self, path: str, *, progress: Callable[[str], None] | None = None) -> dict:
        """The stability diagram: the sweep's maximum tilt against spin, one batched run
        through the engine at the defaults, written as PNG or SVG by ``path``'s suffix.

        Returns the spins [rad/s], the maximum tilts [rad], the analytic and simulated
        thresholds [rad/s] and the linear theory's tilt theta'0/lambda above critical.
        """
        import matplotlib

        matplotlib.use("Agg")
        from matplotlib import pyplot as plt

        from labs.engine import compare

        suffix = str(path).rsplit(".", 1)[-1].lower()
        if suffix not in ("png", "svg"):
            raise InputError(f"diagram file {path!r} must end in .png or .svg")
        if progress:
            progress(f"{self.name}: sweep")
        result = compare.run(self)
        p = self.params({k: v for k, v in result.parameters.items()})
        spins = _sweep_spins(p)
        if progress:
            progress(f"{self.name}: the diagram's sweep at the kick")
        tilts = self._tilts(self._kicked_sweep(p, result.trajectories[0]))
        max_tilts = np.array([np.max(np.abs(t)) for t in tilts])
        critical = _critical_spin(p)
        simulated = next(q.simulated for q in result.quantities if q.name == "critical_spin")
        dense = np.linspace(spins[0], spins[-1], 400)
        linear = np.array([p.kick / _wobble(p, w) if _wobble(p, w) > 0 else np.nan for w in dense])
        figure, axes = plt.subplots(figsize=(7, 4.5))
        axes.semilogy(spins, max_tilts, "o", label="simulated: maximum tilt")
        axes.semilogy(dense, linear, "-", lw=1, label="linear theory: theta'0 / lambda")
        axes.axvline(
            critical,
            color="k",
            ls="--",
            label=f"analytic threshold sqrt(g/3a) = {critical:.3f} rad/s",
        )
        axes.axvline(
            simulated, color="C3", ls=":", label=f"simulated threshold {simulated:.3f} rad/s"
        )
        axes.axhline(FALLEN_TILT, color="0.6", lw=0.8)
        axes.set_xlabel("spin w (rad/s)")
        axes.set_ylabel("maximum tilt (rad)")
        axes.set_title("Upright rolling disk (Housner & Hudson 7.16)")
        axes.legend(fontsize=8)
        figure.tight_layout()
        figure.savefig(path)
        plt.close(figure)
        return {
            "system": self.name,
            "spins": spins.tolist(),
            "max_tilts": max_tilts.tolist(),
            "fallen_tilt": FALLEN_TILT,
            "analytic_threshold": critical,
            "simulated_threshold": simulated,
            "linear_max_tilt": [
                None if math.isnan(v) else float(v)
                for v in (p.kick / _wobble(p, w) if _wobble(p, w) > 0 else math.nan for w in spins)
            ],
            "path": str(path),
        }
