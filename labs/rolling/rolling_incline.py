"""Rolling down an incline: sphere, cylinder, hoop (Housner & Hudson 7.11): the declaration of
``rolling_incline``; the family's shared helpers are in ``labs.rolling.common``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import rolling as theory
from labs.engine import marks
from labs.engine.errors import InputError
from labs.engine.overlays import Plot
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import BOUND, FLOOR, SAFETY, roundoff
from labs.rolling.common import (
    IMPRATIO,
    MAX_PENETRATION_RATIO,
    SOLIMP,
    STEPS_PER_TIMECONST,
    _check_step,
    _penetration,
    _quat,
    _set_contact,
    contact_accuracy_note,
)

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory


def _impedance(penetration: float) -> float:
    return theory.impedance(penetration, *SOLIMP)


def _rotation_y(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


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
#: was off by 1.75e-11 (2.2e-13 at 1e-10, round-off at 1e-12, measured;
#: below the defaults' drive g sin(alpha) it is scaled down, _solver_tolerance); what is
#: left is round-off over the run's steps
def _incline_roundoff(p: InclineParams, dt: float) -> float:
    return roundoff(round(p.duration_s / dt))


_INCLINE_ROUNDOFF_REASON = (
    f"{BOUND} constant forces are integrated exactly and the solver runs to 1e-12 "
    "(scaled with $g \\sin\\alpha$ below the defaults' drive: it stops on an absolute "
    "residual), so "
    "round-off is left: $4 \\epsilon N$ over the $N$ steps, linear in $N$ "
    "(a worst case; round-off usually adds up as $\\sqrt{N}$)"
)


def _incline_travel(p: InclineParams, dt: float) -> tuple[float, float]:
    """The largest distance from the world's origin [m] and the largest speed [m/s] of
    the three bodies over the run: each starts at most sqrt(r^2 + (6 r)^2) from it and
    rolls, at most, at the sphere's g sin(alpha)/(1 + 2/5) for the run's length."""
    length = max(p.duration_s, 2 * SETTLE_TIMECONSTS * p.contact_timeconst) + dt
    fastest = theory.incline_acceleration(p.g, p.alpha, theory.INERTIA_RATIO["sphere"])
    return math.hypot(p.radius, 6 * p.radius) + 0.5 * fastest * length**2, fastest * length


def _penetration_tolerance(shape: str) -> Callable[[InclineParams, float], float]:
    """The steady depth x is a difference r - n.(G - O): the centre's height over the
    plane read from world coordinates as large as the distance L travelled, each
    resolved to eps L, and MuJoCo's contact distance is formed the same way. The closed
    form is exact (brentq to 1e-14 of MuJoCo's steady normal row; the solver runs to
    1e-12): what is left is ULPS_PER_STEP eps L / x. Measured 2e-4 to 0.44 of
    eps L / x over 13 points (1.8e-14 against 1.8e-12 at the defaults)."""

    def tolerance(p: InclineParams, dt: float) -> float:
        travel, _speed = _incline_travel(p, dt)
        return roundoff(1, travel / _incline_penetration(p, shape))

    return tolerance


_PENETRATION_REASON = (
    f"{BOUND} the closed form solves MuJoCo's steady normal row exactly, so the depth "
    "$x = r - n \\cdot G$ is resolved only as well as the centre's coordinates, "
    "$\\epsilon L$ with $L$ the distance from the origin: $4 \\epsilon L/x$ (measured "
    "$2 \\times 10^{-4}$ to 0.44 of $\\epsilon L/x$: the worst case, where the rounding "
    "of the coordinates does not average out)"
)


#: the solver's tolerance written in models/rolling/incline.xml (option tolerance)
SOLVER_TOLERANCE = 1e-12

#: the drive g sin(alpha) [m/s^2] at the defaults (g 9.81, alpha 0.3): the solver's
#: tolerance is SOLVER_TOLERANCE there and above
DEFAULT_DRIVE = 9.81 * math.sin(0.3)


def _solver_tolerance(p: InclineParams) -> float:
    """The solver's tolerance at this point: SOLVER_TOLERANCE x min(1, g sin(alpha) /
    DEFAULT_DRIVE). MuJoCo's Newton solver stops on an absolute residual (its gradient
    scaled by the mean inertia, in m/s^2 per dof), so it leaves an acceleration error of
    a fixed size in m/s^2, and a relative one that grows as the drive g sin(alpha)/(1 +
    k^2/r^2) falls: at g 0.168, alpha 0.0235 (drive 3.9e-3, 1/740 of the default's) the
    hoop's acceleration was 1.69e-12 off at 1e-12 against 5.0e-13 of round-off over its
    564 steps, 2.1e-14 at 1e-15 (measured). Scaled so, the solver leaves the same
    relative error as at the defaults, where the accelerations are at round-off."""
    return SOLVER_TOLERANCE * min(1.0, p.g * math.sin(p.alpha) / DEFAULT_DRIVE)


#: the friction row's acceleration error the solver leaves, per unit of its tolerance
#: [m/s^2]: the creep error was proportional to the tolerance from 1e-10 to 1e-14 where
#: the creep is small (g = 0.1, alpha = 0.02), and that acceleration was 0.654-0.67 times
#: the tolerance at 6 points (m 0.01-100 kg, r 0.05-0.3 m, tc 2-10 ms, alpha 0.02-0.3).
#: Checked again where it dominates (g 0.1-0.3, alpha 0.02-0.05; m 1 and 10 kg, r 0.05
#: and 0.2 m, tc 3 and 10 ms): the creep error was 0.91 to 0.98 of this model at the
#: default step, and 1.17 to 1.21 times that at half the step (0.77 to 0.80 tol: the
#: solver's residual grows as the step shrinks; SAFETY covers it)
SOLVER_ACCELERATION = 0.66


def _creep_tolerance(p: InclineParams, dt: float) -> float:
    """Two parts, relative to the creep speed c:

    * the slip v - w r_c is a difference of two speeds as large as the body's V, and
      r_c = r - x/2 is read from the centre's height (resolved to eps L, see
      :func:`_penetration_tolerance`) times w = V/r: ULPS_PER_STEP eps (V + w L)/c, a
      bound (measured 0.3 to 23 of eps V/c over 13 points);
    * the solver stops with the friction row's acceleration SOLVER_ACCELERATION x its
      tolerance off, which the row's damping B = 2/(dmax tc) turns into a creep error
      SAFETY x 0.66 tol/(B c) (6.9e-9 measured against 7e-9 at g = 0.1, where it
      dominates; at the defaults both parts are far above the 4.9e-12 measured)."""
    travel, speed = _incline_travel(p, dt)
    creep = _incline_creep(p, "sphere")
    rounding = roundoff(1, speed * (1 + travel / p.radius) / creep)
    damping = 2 / (SOLIMP[1] * p.contact_timeconst)
    solver = SAFETY * SOLVER_ACCELERATION * _solver_tolerance(p) / (damping * creep)
    return rounding + solver


_CREEP_REASON = (
    f"{BOUND} the creep's closed form solves the friction row's steady state "
    "$R_t f = B v$ exactly; the slip $v - \\omega r_c$ is a difference of speeds $V$ "
    "and its arm $r_c$ is read to $\\epsilon L$ times $\\omega = V/r$: "
    "$4 \\epsilon V (1 + L/r)/v_c$ (measured 0.3 to 23 of $\\epsilon V/v_c$); plus the "
    "solver's residual, the row's acceleration $0.66\\,$tol off (measured at 6 points), "
    "over its damping $B$: SAFETY $0.66\\,$tol$/(B v_c)$"
)


@register
class RollingIncline(System):
    name = "rolling_incline"
    view_plot = Plot("speed", ("sphere", "cylinder", "hoop"), "speeds down the incline")
    title = "Rolling down an incline: sphere, cylinder, hoop"
    section = "7.11"
    tags = ("rolling", "contact", "rigid body")
    #: its tolerances bound the travel over duration_s (the depth resolved to eps L over
    #: the distance L rolled): --duration is refused (at 10x the sphere's depth read
    #: 1.3e-11 against 5.8e-12)
    length_parameter = "duration_s"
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
        "Textbook: a rigid body rolls without slip on a rigid incline, "
        "$a = g \\sin\\alpha/(1 + k^2/r^2)$ ($k^2/r^2$ = 2/5 sphere, 1/2 cylinder, 1 "
        "hoop), if $\\mu \\ge \\tan\\alpha/(1 + r^2/k^2)$; below that it slides (refused "
        "here: the textbook's rolling result "
        "does not apply). MuJoCo: the contact is soft. Each body sinks by a steady "
        "penetration $x$ ($1.03 \\times 10^{-4}$ m for the sphere at the defaults, half that "
        "per contact for "
        "the two-contact cylinder and hoop), rolls on the radius $r - x/2$, and creeps at "
        "a steady slip speed of $2.5 \\times 10^{-5}$ to $4.3 \\times 10^{-5}$ m/s. The "
        "measured accelerations match the contact-aware formula ($k^2/(r - x/2)^2$) to "
        "$10^{-11}$; the gap to the textbook value is $x/r$ times "
        "$(k^2/r^2)/(1 + k^2/r^2)$: $-5.9 \\times 10^{-4}$ (sphere), $-3.5 \\times 10^{-4}$ "
        "(cylinder), $-5.2 \\times 10^{-4}$ (hoop) at the defaults, shrinking as $t_c^2$ "
        "(the convergence study). The centre's velocity, not its "
        "position, is fitted: the position carries the initial creep transient."
    ) + contact_accuracy_note(STEPS_PER_TIMECONST)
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
            _penetration_tolerance("sphere"),
            _PENETRATION_REASON,
        ),
        Quantity(
            "cylinder_penetration",
            "m",
            "cylinder: r - height of the axis over the incline (two contacts)",
            "relative",
            _penetration_tolerance("cylinder"),
            _PENETRATION_REASON,
        ),
        Quantity(
            "sphere_creep",
            "m/s",
            "sphere: slip speed of the contact point (r - x/2 below the centre) down the slope",
            "relative",
            _creep_tolerance,
            _CREEP_REASON,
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
            "least $\\mu$ for rolling",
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
        spec.option.tolerance = _solver_tolerance(p)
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

    def default_accuracy(self, p: InclineParams) -> float:
        """The soft contact's closed-form gap to the textbook's rigid contact for the
        convergence quantity: what the contact time constant costs (the step does not
        set it)."""
        return abs(_incline_soft_ratio(p, "sphere") / theory.INERTIA_RATIO["sphere"] - 1)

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
