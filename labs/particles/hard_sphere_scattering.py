"""Hard-sphere scattering: the deflection against the impact parameter, through a soft contact.

Housner & Hudson 4.5. A particle of radius R1 arrives at speed v0 along x, offset b from a
fixed sphere of radius R2, and bounces off it: the book's hard spheres turn it through
theta = 2 acos(b/R), R = R1 + R2, which makes the scattering isotropic (dsigma/dOmega =
R^2/4). MuJoCo's contact is soft: here frictionless and undamped, a linear spring of
k = (pi/t_c)^2 per unit mass along the line of centres, so the particle sinks in by about
v0 t_c/pi and is turned by the potential k (R - r)^2/2 instead
(``analytic/hard_sphere_scattering.py``): less than a hard sphere turns it, by
v0 t_c b/R^2 to first order in t_c (5.01e-3 rad at the defaults): over the t_c it spends
in contact it slides v0 t_c b/R along the surface, which turns the line of centres it
leaves along by that over R. The lab compares the run with that soft sphere's
closed form (graded) and shows the gap to the hard sphere (informational), which the
convergence study follows to t_c -> 0 (order 1).

Measured from the path: the angle the velocity turned through (after the contact, where
the motion is free), the time inside r < R and the least distance r_min (on the cubic
Hermite interpolant), and the speed kept.

Numerics. The force is continuous with a kink at touch-down and at release (the spring
starts and ends at zero overlap); a kink inside a step costs RK4 an O(h^2) error. The
particle starts a whole number of steps before the touch-down (free flight is exact), and
the step is the soft closed form's time inside over a multiple of 8 (about 40 steps per
t_c), so the release falls on the grid too. What is left is RK4's error on the contact's
oscillation at w = pi/t_c: the time inside off by (w h)^4/120, the speed by
(w t_in)(w h)^5/144 (the energy's drain), the deflection and r_min by C (w h)^5 with C
measured (ERROR_CONSTANTS). MuJoCo's constraint solver stops at a residual of 1e-8 by
default, which left a 1e-8 floor on the deflection and the speed at half the default
step: the model sets tolerance 1e-15.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import hard_sphere_scattering as theory
from labs.engine import measure
from labs.engine.errors import InputError
from labs.engine.extrema import extrema
from labs.engine.overlays import Plot, Trail, Vector
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import FLOOR, SAFETY, rk4_phase_error, roundoff_over_run

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory

#: about this many steps per contact time t_c (a multiple of 8 per time inside)
STEPS_PER_CONTACT = 40
#: the contact's constant impedance (solimp = "d d width midpoint power")
SOLIMP = (0.99, 0.99, 0.001, 0.5, 2.0)
#: the deepest overlap accepted, over R: v0 t_c/pi (head-on) at most this
MAX_SINK = 0.05
#: the largest b/R accepted: a grazing contact lasts too short to resolve
MAX_GRAZE = 0.95
#: measured C in |error| <= C (w h)^5 (absolute, rad, for the deflection): the largest
#: over b/R = 0, 0.1, 0.3, 0.5, 0.7, 0.9, 0.95, h = 1/2, 1 and 2 times the default step, at
#: the defaults and at (v0, t_c, R1, R2) = (3 m/s, 3 ms, 0.5 m, 2 m) (the constants grow by
#: at most 1.2x from h x2 to h x1/2)
ERROR_CONSTANTS = {"deflection": 0.0102}


@dataclass(frozen=True)
class HardSphereParams:
    impact_parameter: float = param(
        0.5, unit="m", min=0.0, max=2.0, description="impact parameter b", state=True
    )
    particle_radius: float = param(
        0.1, unit="m", min=0.01, max=1.0, description="radius $R_1$ of the moving particle"
    )
    target_radius: float = param(
        0.9, unit="m", min=0.1, max=10.0, description="radius $R_2$ of the fixed sphere"
    )
    speed: float = param(
        1.0, unit="m/s", min=0.1, max=10.0, description="arrival speed $v_0$", state=True
    )
    contact_time: float = param(
        0.01,
        unit="s",
        min=1e-3,
        max=0.1,
        description="the contact's half period $t_c = \\pi/\\sqrt{k}$ (smaller: harder spheres)",
    )


def _radius(p: HardSphereParams) -> float:
    return p.particle_radius + p.target_radius


def _args(p: HardSphereParams) -> tuple[float, float, float, float]:
    return (p.impact_parameter, _radius(p), p.speed, p.contact_time)


def _stiffness(p: HardSphereParams) -> float:
    return (math.pi / p.contact_time) ** 2


def _inside(p: HardSphereParams) -> float:
    return theory.soft_contact_duration(*_args(p))


def _approach_steps(p: HardSphereParams, dt: float) -> int:
    """Free flight before the touch-down, in whole steps: the radius sum, or 100 contact
    times if that is shorter (a slow, stiff contact would need 1e5 steps)."""
    return math.ceil(min(_radius(p) / p.speed, 100 * p.contact_time) / dt)


def _measured_tolerance(name: str):  # noqa: ANN202 - a tolerance function for Quantity
    def tolerance(p: HardSphereParams, dt: float) -> float:
        w = math.pi / p.contact_time
        return SAFETY * ERROR_CONSTANTS[name] * (w * dt) ** 5 + FLOOR

    return tolerance


def _approach_tolerance(p: HardSphereParams, dt: float) -> float:
    """Relative. The deepest overlap is the amplitude A = v_n/w of the overlap's swing at
    w = pi/t_c (v_n = v0 sqrt(1 - (b/R)^2), the normal speed): RK4 drains an oscillator's
    energy by (w h)^6/72 a step, so the amplitude by (w h)^5/144 per radian of the swing,
    and at the deepest point, a quarter swing (pi/2 rad) in, it is short by
    A (pi/2) (w h)^5/144. The deepest point is a sample (the time inside is a multiple of 8
    steps, touch-down on the grid), so no interpolation adds to it. Relative to r_min:
    (A / r_min) (pi/2) (w h)^5/144 (was a constant 3.5e-5 (w h)^5 measured at the defaults,
    which is this at A/R = 0.0032 and 133x the error at a seeded point with A/R = 1.4e-4;
    this model is 1.00x the measured error there); x SAFETY, plus the positions' round-off
    over the run, 4 eps N."""
    w = math.pi / p.contact_time
    radius = _radius(p)
    normal = p.speed * math.sqrt(max(0.0, 1 - (p.impact_parameter / radius) ** 2))
    amplitude = normal / w
    drained = amplitude * (math.pi / 2) * (w * dt) ** 5 / 144
    return SAFETY * drained / (radius - amplitude) + roundoff_over_run(p, dt)


def _duration_tolerance(p: HardSphereParams, dt: float) -> float:
    """Relative. Inside, the overlap is an oscillator at w = pi/t_c (the geometry's turn
    is slow beside it): RK4's rate is off by (w h)^4/120 and so is the time of its half
    swing (measured 0.0083 (w h)^4 at every b, h); x SAFETY."""
    return SAFETY * rk4_phase_error(math.pi / p.contact_time, dt) + FLOOR


def _speed_tolerance(p: HardSphereParams, dt: float) -> float:
    """Absolute. RK4 drains an oscillator's energy by (w h)^6/72 a step: over the w t_in/(w h)
    steps inside, the speed (half the energy's change) drops by (w t_in)(w h)^5/144
    (0.0218 (w h)^5 head-on; measured 0.0175 head-on, 0.0131 at b/R = 1/2); x SAFETY."""
    w = math.pi / p.contact_time
    return SAFETY * w * _inside(p) * (w * dt) ** 5 / 144 + FLOOR


_MEASURED_REASON = (
    "touch-down and release on the step grid, so RK4 keeps its order through the force's "
    "kinks: $C (\\omega h)^5$, $\\omega = \\pi/t_c$, C measured over b/R = 0 to 0.95; x5"
)


@register
class HardSphereScattering(System):
    name = "hard_sphere_scattering"
    title = "Hard-sphere scattering through a soft contact"
    section = "4.5"
    run_covers = "the approach, the contact and the way out again, where the deflection is read"
    tags = ("particles", "scattering", "contact")
    model_file = "particles/hard_sphere_scattering.xml"
    Params = HardSphereParams
    named_elements = ("particle", "target", "x", "y", "z", "position", "velocity")
    notes = (
        "The book's hard spheres turn the particle through $2 \\arccos(b/R)$, "
        "$R = R_1 + R_2$, so the cross-section $R^2/4$ is the same at every angle (the "
        "report's sweep over $b$ draws the curve). MuJoCo's contact is a spring: "
        "frictionless and undamped here (solref $-k$ 0, $k = (\\pi/t_c)^2$ per unit mass), "
        "it lets the particle sink in by about $v_0 t_c/\\pi$ and turns it less, by "
        "$v_0 t_c b/R^2$ to first order (it slides $v_0 t_c b/R$ "
        "along the surface while in contact); the lab grades the run against "
        "that soft sphere's closed form and shows the gap to the hard sphere, which closes "
        "as $t_c$ (the convergence study). The touch-down and the release are put on the "
        f"step grid. Overlaps deeper than {MAX_SINK:g} R and b above {MAX_GRAZE:g} R are "
        "refused."
    )
    quantities = (
        Quantity(
            "deflection",
            "rad",
            "angle the velocity turned through, after the contact",
            "absolute",
            _measured_tolerance("deflection"),
            _MEASURED_REASON,
        ),
        Quantity(
            "contact_duration",
            "s",
            "time inside r < R (the contact's force acting)",
            "relative",
            _duration_tolerance,
            "the overlap swings as an oscillator at $\\omega = \\pi/t_c$: RK4's rate, and "
            "the half swing's time, off by $(\\omega h)^4/120$; x5",
        ),
        Quantity(
            "closest_approach",
            "m",
            "least distance $r_{min}$ between the centres",
            "relative",
            _approach_tolerance,
            "the deepest overlap is the amplitude $A = v_n t_c/\\pi$ of the overlap's swing, "
            "which RK4 drains by $(\\pi/2)(\\omega h)^5/144$ by the quarter swing: "
            "$5 (A/r_{min})(\\pi/2)(\\omega h)^5/144$, plus the positions' round-off "
            "$4 \\epsilon N$",
        ),
        Quantity(
            "speed_kept",
            "1",
            "speed after the contact over $v_0$ (an undamped contact keeps it)",
            "absolute",
            _speed_tolerance,
            "RK4 drains the contact's oscillation by $(\\omega h)^6/72$ of its energy a "
            "step: the speed by $\\omega t_{in} (\\omega h)^5/144$ over the time inside; x5",
        ),
        Quantity(
            "hard_sphere_deflection",
            "rad",
            "the same deflection against the book's hard spheres, 2 acos(b/R)",
            "absolute",
            lambda p, dt: (
                2
                * abs(
                    theory.soft_sphere_deflection(*_args(p))
                    - theory.hard_sphere_deflection(p.impact_parameter, _radius(p))
                )
            ),
            "the soft contact turns the particle less, by $v_0 t_c b/R^2$ to first order: it "
            "slides $v_0 t_c b/R$ along the surface in contact (the soft sphere's closed form "
            "less $2 \\arccos(b/R)$); x2",
            graded=False,
        ),
    )
    convergence = Convergence(
        "hard_sphere_deflection",
        factors=(1.0, 0.5, 0.25, 0.125),
        expected_order=1.0,
        parameter="contact_time",
    )
    overlays = (
        Trail("particle", name="path", role="ball", description="the path, in and out"),
        Vector(
            "velocity",
            at="particle",
            kind="sensor",
            sensor="velocity",
            scale=lambda p: 0.3 * (p.particle_radius + p.target_radius) / p.speed,
            unit="m/s",
            description="the velocity; v0 draws 0.3 R",
        ),
        Vector(
            "contact_push",
            at="particle",
            kind="sensor",
            sensor="acceleration",
            scale=lambda p: (
                0.3 * (p.particle_radius + p.target_radius) * p.contact_time / (math.pi * p.speed)
            ),
            unit="m/s^2",
            description="the contact's push per unit mass, along the line of centres; the "
            "head-on peak v0 pi/t_c draws 0.3 R",
        ),
    )
    view_plot = Plot("speed", ("particle",), "speed of the particle")
    #: the report's sweep: the deflection against the impact parameter
    report_sweep = ("impact_parameter", 0.05, 0.95, 12)

    def check(self, p: HardSphereParams) -> None:
        radius = _radius(p)
        if p.impact_parameter > MAX_GRAZE * radius:
            raise InputError(
                f"impact_parameter = {p.impact_parameter:g} m must be at most {MAX_GRAZE:g} "
                f"of R1 + R2 = {radius:g} m (a grazing touch is too brief to resolve, and "
                "beyond R1 + R2 the particle misses); lower impact_parameter or raise the radii"
            )
        sink = p.speed * p.contact_time / math.pi
        if sink > MAX_SINK * min(p.particle_radius, p.target_radius):
            raise InputError(
                f"speed * contact_time / pi = {sink:.3g} m: the particle would sink more than "
                f"{MAX_SINK:g} of the smaller radius into the sphere; lower contact_time or "
                "speed, or raise the radii"
            )

    def edit(self, spec: mujoco.MjSpec, p: HardSphereParams) -> None:
        spec.geom("particle").size = [p.particle_radius, 0.0, 0.0]
        spec.geom("target").size = [p.target_radius, 0.0, 0.0]
        for name in ("particle", "target"):
            geom = spec.geom(name)
            geom.solref = [-_stiffness(p), 0.0]
            geom.solimp = list(SOLIMP)

    def timestep(self, p: HardSphereParams) -> float:
        inside = _inside(p)
        steps = max(8, 8 * round(STEPS_PER_CONTACT * inside / p.contact_time / 8))
        return inside / steps

    def duration(self, p: HardSphereParams) -> float:
        dt = self.timestep(p)
        # the approach, the contact, and as long again out
        return 2 * _approach_steps(p, dt) * dt + _inside(p) + 3 * dt

    def initial_states(self, data: mujoco.MjData, p: HardSphereParams) -> Iterator[None]:
        dt = float(data.model.opt.timestep)  # the step in use (--timestep too)
        touch = -math.sqrt(_radius(p) ** 2 - p.impact_parameter**2)
        data.joint("x").qpos = touch - _approach_steps(p, dt) * dt * p.speed
        data.joint("z").qpos = p.impact_parameter
        data.joint("x").qvel = p.speed
        yield

    def measure(self, trajectories: list[Trajectory], p: HardSphereParams) -> dict[str, float]:
        traj = trajectories[0]
        position, velocity = traj.sensor("position"), traj.sensor("velocity")
        t = traj.time
        # the plane of the motion is x-z (the view's camera looks across it)
        x, y = position[:, 0], position[:, 2]
        vx, vy = velocity[:, 0], velocity[:, 2]
        r = np.hypot(x, y)
        radial = (x * vx + y * vy) / r
        radius = p.particle_radius + p.target_radius
        ins = measure.crossings(t, r, radial, level=radius, direction=-1)
        outs = measure.crossings(t, r, radial, level=radius, direction=1)
        if ins.size == 0 or outs.size == 0:
            raise ValueError("the particle did not touch the sphere and leave it")
        _, nearest = extrema(t, r, kind="min")
        if nearest.size == 0:
            raise ValueError("no closest approach inside the run")
        start_speed = math.hypot(vx[0], vy[0])
        turn = abs(math.atan2(vy[-1], vx[-1]) - math.atan2(vy[0], vx[0]))
        return {
            "deflection": float(min(turn, 2 * math.pi - turn)),
            "contact_duration": float(outs[0] - ins[0]),
            "closest_approach": float(nearest[0]),
            "speed_kept": float(math.hypot(vx[-1], vy[-1]) / start_speed),
            "hard_sphere_deflection": float(min(turn, 2 * math.pi - turn)),
        }

    def predict(self, p: HardSphereParams) -> dict[str, float]:
        radius = _radius(p)
        return {
            "deflection": theory.soft_sphere_deflection(*_args(p)),
            "contact_duration": _inside(p),
            "closest_approach": theory.soft_closest_approach(*_args(p)),
            "speed_kept": 1.0,
            "hard_sphere_deflection": theory.hard_sphere_deflection(p.impact_parameter, radius),
        }
