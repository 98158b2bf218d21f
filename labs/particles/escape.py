"""Escape: a launch at or above the escape speed leaves on a parabola or a hyperbola.

Housner & Hudson 4.3. A probe starts at the pericentre r_p, moving at right angles to the
radius with ``speed_ratio`` times the escape speed sqrt(2 mu/r_p); the inverse-square
attraction is added at every RK4 stage through ``mjcb_passive``. Measured where the probe
first reaches ``distance_ratio`` r_p on the way out (a crossing of that radius, on the
cubic Hermite interpolant): the time it took, its speed and its polar angle from the
pericentre; and the drift of its energy, which is >= 0 (it escapes) and kept.

Tolerances rest on RK4 error constants measured as for the Kepler ellipse, at the
pericentre's time scale tau_p = sqrt(r_p^3/mu): |error| <= C (h/tau_p)^4, C measured on a
grid of 7 speed ratios (1-3) and 5 read distances (2-50 r_p) at three steps each.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import kepler as theory
from labs.engine import measure
from labs.engine.extrema import hermite_at
from labs.engine.overlays import Trail, Vector
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import FLOOR
from labs.particles.common import add_inverse_square

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory

#: steps per pericentre time scale sqrt(r_p^3/mu)
STEPS_PER_SCALE = 40

#: the launch speeds (over the escape speed) and read distances (over r_p) at which RK4's
#: error constants were measured
SPEED_RATIOS = (1.0, 1.1, 1.2, 1.5, 2.0, 2.5, 3.0)
DISTANCE_RATIOS = (2.0, 5.0, 10.0, 20.0, 50.0)
#: measured C in |error| <= C (h/tau_p)^4 (relative; absolute in rad for the angle, and for
#: the drift in units of mu/r_p), rows by speed ratio and columns by distance, the largest
#: over h = tau_p/20, /40, /80. The parabola's speed and time errors grow with the distance
#: (its speed falls towards zero); a hyperbola's settle once the probe is past 5 r_p.
ESCAPE_CONSTANTS = {
    "time_to_distance": (
        (0.023, 0.025, 0.038, 0.068, 0.16),
        (0.022, 0.021, 0.023, 0.026, 0.031),
        (0.023, 0.02, 0.021, 0.022, 0.024),
        (0.026, 0.023, 0.023, 0.023, 0.023),
        (0.05, 0.033, 0.033, 0.033, 0.033),
        (0.094, 0.047, 0.047, 0.047, 0.047),
        (0.17, 0.064, 0.065, 0.066, 0.066),
    ),
    "speed_at_distance": (
        (0.01, 0.026, 0.053, 0.11, 0.26),
        (0.011, 0.02, 0.026, 0.031, 0.035),
        (0.012, 0.018, 0.022, 0.024, 0.025),
        (0.017, 0.021, 0.022, 0.023, 0.024),
        (0.029, 0.031, 0.032, 0.033, 0.033),
        (0.045, 0.046, 0.047, 0.047, 0.047),
        (0.065, 0.064, 0.065, 0.066, 0.066),
    ),
    "angle_at_distance": (
        (0.027, 0.043, 0.055, 0.07, 0.099),
        (0.02, 0.03, 0.035, 0.038, 0.04),
        (0.017, 0.025, 0.028, 0.03, 0.031),
        (0.01, 0.018, 0.021, 0.022, 0.023),
        (0.0079, 0.013, 0.016, 0.018, 0.019),
        (0.013, 0.0089, 0.014, 0.016, 0.018),
        (0.027, 0.0048, 0.011, 0.015, 0.017),
    ),
    "energy_drift": (
        (0.01, 0.011, 0.011, 0.011, 0.011),
        (0.016, 0.016, 0.016, 0.016, 0.016),
        (0.024, 0.024, 0.024, 0.024, 0.024),
        (0.069, 0.069, 0.069, 0.069, 0.069),
        (0.25, 0.25, 0.25, 0.25, 0.25),
        (0.64, 0.64, 0.64, 0.64, 0.64),
        (1.4, 1.4, 1.4, 1.4, 1.4),
    ),
}
#: over the measured constants: they move by up to 1.3x per halving of the step (the
#: coarse steps are not yet asymptotic), and between the points measured the largest of
#: the four around is taken
MARGIN = 3.0


def _bracket(grid: tuple[float, ...], value: float) -> list[int]:
    upper = min(int(np.searchsorted(grid, value)), len(grid) - 1)
    return [upper] if grid[upper] == value else [max(upper - 1, 0), upper]


def error_constant(name: str, speed_ratio: float, distance_ratio: float) -> float:
    """The measured constant of ``name``: the largest of the measured points around."""
    values = ESCAPE_CONSTANTS[name]
    return max(
        values[i][j]
        for i in _bracket(SPEED_RATIOS, speed_ratio)
        for j in _bracket(DISTANCE_RATIOS, distance_ratio)
    )


@dataclass(frozen=True)
class EscapeParams:
    mu: float = param(
        1.0, unit="m^3/s^2", min=0.1, max=100.0, description="G M of the attracting centre"
    )
    pericentre: float = param(
        0.5, unit="m", min=0.1, max=10.0, description="launch distance r_p (the pericentre)"
    )
    speed_ratio: float = param(
        1.2,
        unit="1",
        min=1.0,
        max=3.0,
        description="launch speed over the escape speed $\\sqrt{2 \\mu/r_p}$ (1: a parabola)",
        state=True,
    )
    distance_ratio: float = param(
        10.0,
        unit="1",
        min=2.0,
        max=50.0,
        description="the distance read, in pericentre distances",
        state=True,
    )


def _scale(p: EscapeParams) -> float:
    return math.sqrt(p.pericentre**3 / p.mu)


def _launch_speed(p: EscapeParams) -> float:
    return p.speed_ratio * theory.escape_speed(p.mu, p.pericentre)


def _tolerance(name: str):  # noqa: ANN202 - a tolerance function for Quantity
    def tolerance(p: EscapeParams, dt: float) -> float:
        constant = error_constant(name, p.speed_ratio, p.distance_ratio)
        return MARGIN * constant * (dt / _scale(p)) ** 4 + FLOOR

    return tolerance


_REASON = (
    "RK4 at the pericentre's time scale $\\tau_p = \\sqrt{r_p^3/\\mu}$: $C (h/\\tau_p)^4$, "
    "C measured on a grid of speed ratios 1-3 and distances 2-50 $r_p$; x3"
)


@register
class Escape(System):
    name = "escape"
    title = "Escape: parabolic and hyperbolic departures"
    section = "4.3"
    run_covers = "the climb to distance_ratio pericentre distances, where the speed is read"
    tags = ("particles", "central force", "applied force", "conservative")
    model_file = "particles/escape.xml"
    Params = EscapeParams
    named_elements = ("probe", "x", "y", "sun", "position", "velocity", "acceleration")
    notes = (
        "At the escape speed $\\sqrt{2 \\mu/r_p}$ the energy $v^2/2 - \\mu/r$ is zero and "
        "the path a parabola ($e = 1$); above it the energy is positive, the path a "
        "hyperbola with $e = r_p v_p^2/\\mu - 1$ whose asymptote makes $\\arccos(-1/e)$ with "
        "the pericentre direction, and the probe keeps "
        "$v_\\infty = \\sqrt{v^2 - 2 \\mu/r}$ at any distance. The closed-form time is the "
        "area law $dt = r^2\\, d\\theta/h$ integrated over the conic, which "
        "holds for every eccentricity; the tests check it against Barker's equation (the "
        "parabola) and the hyperbolic Kepler equation. Scaled units, as the Kepler lab."
    )
    quantities = (
        Quantity(
            "time_to_distance",
            "s",
            "time from the pericentre to distance_ratio r_p",
            "relative",
            _tolerance("time_to_distance"),
            _REASON,
        ),
        Quantity(
            "speed_at_distance",
            "m/s",
            "speed there",
            "relative",
            _tolerance("speed_at_distance"),
            _REASON,
        ),
        Quantity(
            "angle_at_distance",
            "rad",
            "polar angle there, from the pericentre direction",
            "absolute",
            _tolerance("angle_at_distance"),
            _REASON + "; the angle's error changes sign between 2 and 5 $r_p$ at 2.5-3 "
            "escape speeds (measured +5.1e-9, +9.0e-10, +3.3e-9 rad at 2, 3, 5 $r_p$ and "
            "2.5 escape speeds; -4.4e-9, -1.0e-9, +1.7e-9 at 3) and, at 3 escape speeds "
            "and 2 $r_p$, between the step and its double (+1.7e-7 at 2h): near that zero "
            "a bound on its size lies up to 60x above it",
        ),
        Quantity(
            "energy_drift",
            "1",
            "$\\max |E - E_0| / (\\mu/r_p)$, $E = v^2/2 - \\mu/r$",
            "absolute",
            _tolerance("energy_drift"),
            _REASON,
        ),
    )
    convergence = Convergence("time_to_distance", factors=(2.0, 1.0, 0.5, 0.25), expected_order=4.0)
    overlays = (
        Trail("probe", name="path", role="body", description="the departure traced"),
        Vector(
            "velocity",
            at="probe",
            kind="sensor",
            sensor="velocity",
            scale=lambda p: 0.2 * p.pericentre / theory.escape_speed(p.mu, p.pericentre),
            unit="m/s",
            description="the velocity; the escape speed at r_p draws 0.2 r_p",
        ),
    )
    #: the report's sweep: the time to 10 r_p against the launch speed
    report_sweep = ("speed_ratio", 1.0, 3.0, 9)

    def timestep(self, p: EscapeParams) -> float:
        return _scale(p) / STEPS_PER_SCALE

    def duration(self, p: EscapeParams) -> float:
        return self.duration_for(p, self.timestep(p))

    def duration_for(self, p: EscapeParams, dt: float) -> float:
        # past the arrival by a few of the run's steps, so that the crossing is bracketed
        arrival = theory.time_to_distance(
            p.mu, p.pericentre, _launch_speed(p), p.distance_ratio * p.pericentre
        )
        return arrival + 4 * dt

    error_model_reason = (
        "its RK4 error constants were measured at steps of tau_p/20 to tau_p/80 of the "
        "pericentre's time scale tau_p; past them the h^4 term no longer bounds the "
        "error (the angle's error 2x its tolerance at tau_p/4.4, speed_ratio 3)"
    )

    def error_model_steps(self, p: EscapeParams) -> tuple[float, float]:
        return 0.0, _scale(p) / 20

    def initial_states(self, data: mujoco.MjData, p: EscapeParams) -> Iterator[None]:
        data.joint("x").qpos = p.pericentre
        data.joint("y").qvel = _launch_speed(p)
        yield

    def passive_force(self, model: mujoco.MjModel, data: mujoco.MjData, p: EscapeParams) -> None:
        add_inverse_square(model, data, p.mu)

    def measure(self, trajectories: list[Trajectory], p: EscapeParams) -> dict[str, float]:
        traj = trajectories[0]
        position, velocity = traj.sensor("position"), traj.sensor("velocity")
        acceleration = traj.sensor("acceleration")
        x, y = position[:, 0], position[:, 1]
        vx, vy = velocity[:, 0], velocity[:, 1]
        r = np.hypot(x, y)
        radial_speed = (x * vx + y * vy) / r
        reached = measure.crossings(
            traj.time, r, radial_speed, level=p.distance_ratio * p.pericentre, direction=1
        )
        if reached.size == 0:
            raise ValueError(f"the probe did not reach {p.distance_ratio:g} r_p")
        when = np.array([reached[0]])
        at_x = hermite_at(traj.time, x, vx, when)[0]
        at_y = hermite_at(traj.time, y, vy, when)[0]
        at_vx = hermite_at(traj.time, vx, acceleration[:, 0], when)[0]
        at_vy = hermite_at(traj.time, vy, acceleration[:, 1], when)[0]
        energy = 0.5 * (vx**2 + vy**2) - p.mu / r
        return {
            "time_to_distance": float(when[0]),
            "speed_at_distance": float(math.hypot(at_vx, at_vy)),
            "angle_at_distance": float(math.atan2(at_y, at_x)),
            "energy_drift": float(np.max(np.abs(energy - energy[0])) / (p.mu / p.pericentre)),
        }

    def predict(self, p: EscapeParams) -> dict[str, float]:
        v, r = _launch_speed(p), p.distance_ratio * p.pericentre
        return {
            "time_to_distance": theory.time_to_distance(p.mu, p.pericentre, v, r),
            "speed_at_distance": theory.speed_at(p.mu, p.pericentre, v, r),
            "angle_at_distance": theory.true_anomaly_at(p.mu, p.pericentre, v, r),
            "energy_drift": 0.0,
        }
