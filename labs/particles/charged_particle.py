"""A charged particle in a uniform magnetic field, alone or crossed with an electric field.

Housner & Hudson 4.9-4.11. The Lorentz force q (E + v x B), B along z and E along y, is
added at every RK4 stage through ``mjcb_passive``. Measured from the path: the cyclotron
period (crossings of v_y = 0, half a period apart), the radius of gyration (half the path's
width across the drift), and the drift speed (the distance advanced over whole turns).

Tolerances. The force is linear in the velocity: about the guiding centre the velocity
turns at w = q B/m exactly as an oscillator's phase, so RK4's oscillator errors hold as
they stand: the rate is off by (w h)^4/120 relative and the speed about the centre decays
by (w h)^6/144 a step. The drift itself, the constant solution, is a fixed point of RK4.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import charged_particle as theory
from labs.engine import measure
from labs.engine.errors import InputError
from labs.engine.extrema import extrema, hermite_at
from labs.engine.overlays import Ghost, Trail, Vector
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import (
    BOUND,
    DEFAULT_ACCURACY,
    FLOOR,
    SAFETY,
    rk4_phase_error,
    rk4_timestep,
    run_scale,
)
from labs.particles.common import set_mass

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory

#: the launch speed must differ from the drift E/B by this fraction of the larger
MIN_GYRATION = 0.05
#: MuJoCo's mjMAXVAL [m]: a coordinate past it stops the run (mjWARN_BADQPOS, "huge value
#: in QPOS"); the path's extent must stay under it
MUJOCO_MAXVAL = 1e10


@dataclass(frozen=True)
class ChargedParams:
    charge: float = param(1.0, unit="C", min=0.01, max=100.0, description="charge q (> 0)")
    mass: float = param(1.0, unit="kg", min=0.01, max=100.0, description="mass m")
    field: float = param(
        1.0, unit="T", min=0.01, max=100.0, description="magnetic field B, along z"
    )
    electric: float = param(
        0.4, unit="V/m", min=0.0, max=100.0, description="electric field E, along y (0: none)"
    )
    speed: float = param(
        1.0, unit="m/s", min=0.01, max=100.0, description="launch speed $v_0$, along x"
    )
    periods: float = param(
        3.0,
        unit="1",
        min=1.0,
        max=50.0,
        description="cyclotron periods simulated",
        state=True,
        run_length=True,
    )


def _rate(p: ChargedParams) -> float:
    return theory.cyclotron_rate(p.charge, p.mass, p.field)


def _extent(p: ChargedParams, duration: float) -> float:
    """The largest coordinate of the path over ``duration`` [m]: x = u t + A sin(w t) and
    y = A (cos(w t) - 1) with A = (v0 - u)/w, so at most u T + 2 |A|."""
    u = theory.drift_speed(p.electric, p.field)
    return u * duration + 2 * abs(p.speed - u) / _rate(p)


def _steps(p: ChargedParams, dt: float) -> int:
    return round(p.periods * run_scale(p) * theory.cyclotron_period(p.charge, p.mass, p.field) / dt)


def _phase_tolerance(p: ChargedParams, dt: float) -> float:
    return SAFETY * rk4_phase_error(_rate(p), dt) + FLOOR


def _radius_tolerance(p: ChargedParams, dt: float) -> float:
    """The path's width is measured from the start (y = 0, exact) to the deepest trough,
    the first, half a turn in: RK4 has shrunk the gyration by (T/2h)(w h)^6/144 there, and
    the radius, half the width, by half that; x SAFETY."""
    half_turn = theory.cyclotron_period(p.charge, p.mass, p.field) / (2 * dt)
    return SAFETY * half_turn * (_rate(p) * dt) ** 6 / 144 / 2 + FLOOR


def _drift_tolerance(p: ChargedParams, dt: float) -> float:
    """Absolute (m/s). The drift is a fixed point of RK4, and the same-phase crossings of
    v_y = 0 sit where the gyration adds nothing to x whatever its decay: only roundoff
    is left, a random walk of eps sqrt(N) in the velocity scale max(v0, E/B) over the N
    steps (measured 1.3e-15 m/s over 155 steps and 1.6e-14 over 2 505 at the defaults);
    x SAFETY."""
    scale = max(p.speed, theory.drift_speed(p.electric, p.field))
    return SAFETY * np.finfo(float).eps * math.sqrt(_steps(p, dt)) * scale


@register
class ChargedParticle(System):
    name = "charged_particle"
    title = "Charged particle in uniform B, and crossed E and B"
    section = "4.9"
    tags = ("particles", "Lorentz force", "applied force")
    model_file = "particles/charged_particle.xml"
    Params = ChargedParams
    named_elements = ("particle", "x", "y", "position", "velocity", "acceleration")
    notes = (
        "Scaled units ($q = 1$ C, $m = 1$ kg, $B = 1$ T: one turn in $2\\pi$ s). The "
        "cyclotron period $2 \\pi m/(q B)$ does not depend on the speed; the radius "
        "$m |v_0 - E/B|/(q B)$ does. Crossed with $E$, the guiding centre drifts along "
        "$E \\times B$ at $E/B$ whatever the "
        "charge or mass. The Lorentz force is added into qfrc_passive by the mjcb_passive "
        "callback at every RK4 stage. A launch at the drift speed itself (within "
        f"{MIN_GYRATION:.0%}) goes straight, with no turn to measure, and is refused; "
        "with $E = 0$ the drift is 0."
    )
    quantities = (
        Quantity(
            "period",
            "s",
            "cyclotron period, from crossings of $v_y = 0$",
            "relative",
            _phase_tolerance,
            "RK4 turns the velocity at a rate off by $(\\omega h)^4/120$, $\\omega = q B/m$; x5",
        ),
        Quantity(
            "radius",
            "m",
            "radius of gyration: half the path's width across the drift",
            "relative",
            _radius_tolerance,
            "RK4 shrinks the gyration by $(\\omega h)^6/144$ a step; the width is read "
            "from the start to the first trough, half a turn: half of "
            "$(T/2h)(\\omega h)^6/144$; x5",
        ),
        Quantity(
            "drift_speed",
            "m/s",
            "distance advanced along x over whole turns, over their time",
            "absolute",
            _drift_tolerance,
            f"{BOUND} the drift is RK4's fixed point and the turns are counted where the "
            "gyration adds nothing to x: roundoff, $\\epsilon \\sqrt{N} \\max(v_0, E/B)$ "
            "over N steps; x5. A worst case: launched far faster than the drift the "
            "error stays at 1e-15 m/s (5.2e-15 at $v_0$ = 100 m/s, 250 drift speeds, "
            "against 1.4e-12; 1.2e-15 over 20 turns against 3.5e-12), the same-phase "
            "crossings cancelling the gyration's round-off, so the bound is up to 3000x "
            "above the error there; at the defaults 11x",
        ),
    )
    convergence = Convergence("period", factors=(2.0, 1.0, 0.5, 0.25), expected_order=4.0)
    overlays = (
        Trail("particle", name="path", role="ball", description="the path: a circle or a trochoid"),
        Ghost(
            "exact_ghost",
            qpos="analytic_qpos",
            role="marker",
            opacity=0.3,
            description="the closed form x = u t + r sin(w t), y = r (cos(w t) - 1)",
        ),
        Vector(
            "velocity",
            at="particle",
            kind="sensor",
            sensor="velocity",
            scale=lambda p: 0.5 * p.mass / (p.charge * p.field),
            unit="m/s",
            description="the velocity; v0 draws half the E = 0 radius m v0/(q B)",
        ),
        Vector(
            "lorentz_acceleration",
            at="particle",
            kind="sensor",
            sensor="acceleration",
            scale=lambda p: 0.5 * p.mass / (p.charge * p.field) ** 2 * p.mass,
            unit="m/s^2",
            description="the Lorentz force over the mass, q (E + v x B)/m; at right angles "
            "to v when E = 0",
        ),
    )
    #: the report's sweep: the radius against the launch speed (the period stays)
    report_sweep = ("speed", 0.1, 3.0, 12)

    def check(self, p: ChargedParams) -> None:
        u = theory.drift_speed(p.electric, p.field)
        if abs(p.speed - u) < MIN_GYRATION * max(p.speed, u):
            raise InputError(
                f"speed = {p.speed:g} m/s is within {MIN_GYRATION:.0%} of the drift "
                f"E/B = {u:g} m/s: the particle goes straight and there is no turn to measure; "
                "change speed, electric or field"
            )
        extent = _extent(p, self.duration(p))
        if extent > MUJOCO_MAXVAL:
            raise InputError(
                f"periods = {p.periods:g}: the particle drifts {extent:.3g} m in the run "
                f"(drift E/B = {u:.4g} m/s over {self.duration(p):.4g} s), past the "
                f"{MUJOCO_MAXVAL:.0e} m MuJoCo accepts for a coordinate; lower periods or "
                "electric, or raise field or charge"
            )

    def edit(self, spec: mujoco.MjSpec, p: ChargedParams) -> None:
        set_mass(spec, "particle", p.mass)

    #: the default step's target: the period's estimated error, RK4's frequency error at
    #: the cyclotron rate (60 steps a period; 90 when SAFETY x it met 1e-6, 50 gave 2.1e-6)
    accuracy = DEFAULT_ACCURACY

    def timestep(self, p: ChargedParams) -> float:
        return rk4_timestep(_rate(p), DEFAULT_ACCURACY)

    def duration(self, p: ChargedParams) -> float:
        # past the last turn by a few steps, so that its extremum and crossing are inside
        return p.periods * theory.cyclotron_period(p.charge, p.mass, p.field) + 4 * self.timestep(p)

    def initial_states(self, data: mujoco.MjData, p: ChargedParams) -> Iterator[None]:
        data.joint("x").qvel = p.speed
        yield

    def passive_force(self, model: mujoco.MjModel, data: mujoco.MjData, p: ChargedParams) -> None:
        vx, vy = data.qvel.tolist()
        force = data.qfrc_passive
        # q (E + v x B) with E = (0, E, 0), B = (0, 0, B): (q vy B, q (E - vx B))
        force[0] += p.charge * vy * p.field
        force[1] += p.charge * (p.electric - vx * p.field)

    def measure(self, trajectories: list[Trajectory], p: ChargedParams) -> dict[str, float]:
        traj = trajectories[0]
        position, velocity = traj.sensor("position"), traj.sensor("velocity")
        acceleration = traj.sensor("acceleration")
        t = traj.time
        # v_y = 0 at the launch (the start is a turning point of y) and at every crossing
        turns = measure.crossings(t, velocity[:, 1], acceleration[:, 1])
        if velocity[0, 1] == 0:
            turns = np.concatenate([[t[0]], turns])
        period = measure.period(turns, per_crossing=0.5)
        _, tops = extrema(t, position[:, 1], kind="max")
        _, bottoms = extrema(t, position[:, 1], kind="min")
        # the start is an extremum of y too (v_y = 0 there) but an end of the run
        top = max(np.max(tops, initial=-math.inf), position[0, 1])
        bottom = min(np.min(bottoms, initial=math.inf), position[0, 1])
        same_phase = turns[::2]
        if same_phase.size < 2:
            raise ValueError("the run holds less than one whole turn")
        ends = np.array([same_phase[0], same_phase[-1]])
        x = hermite_at(t, position[:, 0], velocity[:, 0], ends)
        return {
            "period": period,
            "radius": float((top - bottom) / 2),
            "drift_speed": float((x[1] - x[0]) / (ends[1] - ends[0])),
        }

    def predict(self, p: ChargedParams) -> dict[str, float]:
        return {
            "period": theory.cyclotron_period(p.charge, p.mass, p.field),
            "radius": theory.gyration_radius(p.charge, p.mass, p.field, p.speed, p.electric),
            "drift_speed": theory.drift_speed(p.electric, p.field),
        }

    def analytic_qpos(self, p: ChargedParams, t: np.ndarray) -> np.ndarray:
        """The closed-form trochoid (a circle with E = 0) as the slides' qpos, (n, 2)."""
        x, y = theory.position(p.charge, p.mass, p.field, p.speed, p.electric, t)
        return np.column_stack([x, y])
