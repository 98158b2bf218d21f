"""The projectile with linear drag: range, time of flight and greatest height.

Housner & Hudson 4.2, with the resisting medium of 4.1: a particle launched from level
ground at speed v0 and angle alpha, under gravity and a drag -c v added at every RK4 stage
through ``mjcb_passive``. Without drag RK4 is exact on the parabola (a quadratic in t), so
only roundoff is left; with drag each velocity component relaxes at the rate k = c/m and
RK4 carries its error on e^{-kt}.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import projectile as theory
from labs.engine import measure
from labs.engine.errors import InputError
from labs.engine.extrema import extrema, hermite_at
from labs.engine.overlays import Ghost, Trail, Vector
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import BOUND, SAFETY, roundoff_over_run
from labs.particles.common import add_linear_drag, set_gravity, set_mass

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory

#: the strongest drag accepted: launch speed over terminal speed, k v0 / g
MAX_DRAG_NUMBER = 20.0
#: steps per time scale: the shorter of the flight and the drag's time m/c
STEPS_PER_SCALE = 40


@dataclass(frozen=True)
class ProjectileParams:
    speed: float = param(20.0, unit="m/s", min=0.1, max=100.0, description="launch speed $v_0$")
    angle: float = param(
        0.7853981633974483,
        unit="rad",
        min=0.02,
        max=1.55,
        description="launch angle $\\alpha$ above the horizontal (radians: $\\pi/4$ = 45 degrees)",
        state=True,
    )
    drag: float = param(
        0.5,
        unit="N s/m",
        min=0.0,
        max=50.0,
        description="linear drag coefficient c (drag force -c v); 0: no drag",
    )
    mass: float = param(1.0, unit="kg", min=0.01, max=100.0, description="particle mass m")
    g: float = param(9.81, unit="m/s^2", min=0.1, max=100.0, description="gravity g")


def _rate(p: ProjectileParams) -> float:
    return p.drag / p.mass


def _flight_time(p: ProjectileParams) -> float:
    return theory.flight_time(p.speed, p.angle, p.g, p.drag, p.mass)


def rk4_error_estimates(p: ProjectileParams, dt: float) -> dict[str, float]:
    """RK4's leading relative errors in the range, the time of flight and the height.

    The motion is linear with one decaying mode, e^{-kt}, k = c/m: x = (v_x0/k)(1 - e^{-kt}),
    z = ((v_z0 + g/k)/k)(1 - e^{-kt}) - g t/k. RK4 is exact on the polynomial part (the
    drag-free parabola, the terminal fall g t/k) and replaces e^{-kh} by its Taylor
    polynomial of degree 4, larger by (k h)^5/120 a step: after t/h steps e^{-kt} is
    multiplied by 1 + k t (k h)^4/120, which lowers each position by
    A t e^{-kt} (k h)^4/120, A the velocity's transient (v_x0; v_z0 + g/k). Hence

    * time of flight: the height at T is low by dz(T), so the landing is early by
      dz(T)/|v_z(T)|;
    * range: x(T) is low by v_x0 T e^{-kT} (k h)^4/120, and by |v_x(T)| times the early
      landing;
    * greatest height: low by dz(t_apex) (the height is stationary there).

    Checked against the measured errors at the defaults: 3.5e-9 predicted, 3.1e-9
    measured (time of flight and range); 9.9e-9 and 9.7e-9 (height). Zero at c = 0.
    """
    k = _rate(p)
    if k == 0:
        return {"range": 0.0, "time_of_flight": 0.0, "apex_height": 0.0}
    per_step = (k * dt) ** 4 / 120
    vx0, vz0 = p.speed * math.cos(p.angle), p.speed * math.sin(p.angle)
    flight = _flight_time(p)
    transient_z = vz0 + p.g / k
    decay = math.exp(-k * flight)
    vz_landing = transient_z * decay - p.g / k
    early = transient_z * flight * decay * per_step / abs(vz_landing)
    short = vx0 * flight * decay * per_step + vx0 * decay * early
    apex_time = theory.apex_time(p.speed, p.angle, p.g, p.drag, p.mass)
    low = transient_z * apex_time * math.exp(-k * apex_time) * per_step
    args = (p.speed, p.angle, p.g, p.drag, p.mass)
    return {
        "range": short / theory.range_drag(*args),
        "time_of_flight": early / flight,
        "apex_height": low / theory.apex(*args),
    }


def _tolerance(name: str):  # noqa: ANN202 - a tolerance function for Quantity
    def tolerance(p: ProjectileParams, dt: float) -> float:
        return SAFETY * rk4_error_estimates(p, dt)[name] + roundoff_over_run(p, dt)

    return tolerance


_REASON = (
    "RK4 makes $e^{-kh}$ larger by $(k h)^5/120$ a step, k = c/m: each position is low by "
    "$A \\, t \\, e^{-kt} (k h)^4/120$, A the velocity's transient ($v_{x0}$; "
    "$v_{z0} + g/k$), at the landing or the apex; x5. Plus round-off, $4 \\epsilon N$ over "
    f"the N steps: {BOUND} RK4 is exact on the drag-free parabola (a quadratic in t) and "
    "the Hermite landing is exact on it, so what is left is each coordinate's final add, "
    "at most half an ulp a step and of one sign for many steps (it adds as N, not "
    "$\\sqrt{N}$): at most $11/24$, $5/24$, $1/3$ $\\epsilon N$ on the range, the time "
    "of flight and the apex (measured at most 0.21, 0.073, 0.098 $\\epsilon N$)"
)


@register
class Projectile(System):
    name = "projectile"
    title = "Projectile with linear drag"
    section = "4.2"
    run_covers = (
        "the flight to its landing at z = 0, where the range and the time of flight are read"
    )
    tags = ("particles", "drag", "applied force")
    model_file = "particles/projectile.xml"
    Params = ProjectileParams
    named_elements = ("projectile", "x", "z", "ball", "ground", "position", "velocity")
    notes = (
        "Drag $-c v$ is added into qfrc_passive by the mjcb_passive callback at every RK4 "
        "stage (xfrc_applied would be held over the step's four stages and cost RK4 its "
        "order). The drag-free range $v_0^2 \\sin(2 \\alpha)/g$ bounds the range with drag; "
        "the "
        "best angle falls below 45 degrees as the drag grows (0.619 rad = 35.5 degrees at "
        "the defaults), which the report's sweep over the angle shows. The landing is the "
        "crossing of $z = 0$, found on the cubic Hermite interpolant of the samples. "
        f"Drag stronger than $k v_0/g = {MAX_DRAG_NUMBER:g}$ is refused."
    )
    quantities = (
        Quantity(
            "range", "m", "x at the landing (z = 0)", "relative", _tolerance("range"), _REASON
        ),
        Quantity(
            "time_of_flight",
            "s",
            "time from launch to the landing",
            "relative",
            _tolerance("time_of_flight"),
            _REASON,
        ),
        Quantity(
            "apex_height",
            "m",
            "greatest height of the flight",
            "relative",
            _tolerance("apex_height"),
            _REASON,
        ),
    )
    convergence = Convergence("range", factors=(4.0, 2.0, 1.0, 0.5), expected_order=4.0)
    overlays = (
        Trail("ball", name="path", role="ball", description="the path of the projectile"),
        Ghost(
            "drag_ghost",
            qpos="analytic_qpos",
            role="marker",
            opacity=0.3,
            description="the closed form with linear drag",
        ),
        Ghost(
            "drag_free_ghost",
            qpos="drag_free_qpos",
            role="bob_secondary",
            opacity=0.4,
            description="the same launch without drag: the parabola that bounds the flight",
        ),
        Vector(
            "velocity",
            at="ball",
            kind="sensor",
            sensor="velocity",
            scale=lambda p: 0.25 * theory.range_free(p.speed, math.pi / 4, p.g) / p.speed,
            unit="m/s",
            description="the velocity, against which the drag acts; v0 draws a quarter of "
            "the drag-free range at 45 degrees",
        ),
    )
    #: the report's sweep: range against launch angle; its maximum is the best angle
    report_sweep = ("angle", 0.1, 1.5, 15)

    def check(self, p: ProjectileParams) -> None:
        number = _rate(p) * p.speed / p.g
        if number > MAX_DRAG_NUMBER:
            raise InputError(
                f"drag/mass * speed/g = {number:.3g} is above {MAX_DRAG_NUMBER:g}: the launch "
                "speed would be that many terminal speeds (m g/c) and the flight a drop; "
                "lower drag or speed, or raise mass"
            )

    def edit(self, spec: mujoco.MjSpec, p: ProjectileParams) -> None:
        set_gravity(spec, p.g)
        set_mass(spec, "projectile", p.mass)

    def timestep(self, p: ProjectileParams) -> float:
        # the shorter of the flight and the drag's time scale m/c, in 40 steps: RK4's
        # error (k h)^4/120 is then at most 3e-9 per unit k T
        flight = _flight_time(p)
        scale = flight if p.drag == 0 else min(flight, 1 / _rate(p))
        return scale / STEPS_PER_SCALE

    def duration(self, p: ProjectileParams) -> float:
        return self.duration_for(p, self.timestep(p))

    def duration_for(self, p: ProjectileParams, dt: float) -> float:
        # past the landing by a few of the run's steps, so that the crossing is bracketed
        return _flight_time(p) + 3 * dt

    error_model_reason = (
        "the greatest height is refined on the quartic through the five samples around it, "
        "half the flight from either end: the half flight must hold at least three steps, "
        "and with drag the step at most a sixth of the drag's time scale m/c"
    )

    def error_model_steps(self, p: ProjectileParams) -> tuple[float, float]:
        flight = _flight_time(p)
        scale = flight if p.drag == 0 else min(flight, 1 / _rate(p))
        return 0.0, scale / 6

    def initial_states(self, data: mujoco.MjData, p: ProjectileParams) -> Iterator[None]:
        data.joint("x").qvel = p.speed * math.cos(p.angle)
        data.joint("z").qvel = p.speed * math.sin(p.angle)
        yield

    def passive_force(
        self, model: mujoco.MjModel, data: mujoco.MjData, p: ProjectileParams
    ) -> None:
        add_linear_drag(data, range(2), p.drag)

    def measure(self, trajectories: list[Trajectory], p: ProjectileParams) -> dict[str, float]:
        traj = trajectories[0]
        position, velocity = traj.sensor("position"), traj.sensor("velocity")
        landings = measure.crossings(traj.time, position[:, 2], velocity[:, 2], direction=-1)
        if landings.size == 0:
            raise ValueError("the projectile did not come down to z = 0")
        landing = float(landings[0])
        x = hermite_at(traj.time, position[:, 0], velocity[:, 0], np.array([landing]))[0]
        _, heights = extrema(traj.time, position[:, 2], kind="max")
        if heights.size == 0:
            raise ValueError("no greatest height inside the run")
        return {"range": float(x), "time_of_flight": landing, "apex_height": float(heights[0])}

    def predict(self, p: ProjectileParams) -> dict[str, float]:
        args = (p.speed, p.angle, p.g, p.drag, p.mass)
        return {
            "range": theory.range_drag(*args),
            "time_of_flight": theory.flight_time(*args),
            "apex_height": theory.apex(*args),
        }

    def analytic_qpos(self, p: ProjectileParams, t: np.ndarray) -> np.ndarray:
        """The closed form with linear drag as (x, z) qpos, (n, 2)."""
        x, z = theory.position(p.speed, p.angle, p.g, p.drag, p.mass, t)
        return np.column_stack([x, z])

    def drag_free_qpos(self, p: ProjectileParams, t: np.ndarray) -> np.ndarray:
        """The drag-free parabola of the same launch as (x, z) qpos, (n, 2)."""
        x, z = theory.position(p.speed, p.angle, p.g, 0.0, p.mass, t)
        return np.column_stack([x, z])
