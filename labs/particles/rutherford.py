"""Rutherford scattering: the deflection against the impact parameter.

Housner & Hudson 4.5. A particle starts r0 from a fixed nucleus, offset b from the axis,
moving along it at v0; the repulsion k/r^2 is added at every RK4 stage through
``mjcb_passive``. Measured when it is back at r0 on the way out (a crossing of that radius
on the cubic Hermite interpolant): the angle its velocity has turned through, the time it
took, and the least distance it came to; and the energy's drift. The closed form is the
hyperbola through the start (``analytic/rutherford.py``), which tends to Rutherford's
tan(theta/2) = k/(m v0^2 b) as r0 grows: the lab states that angle beside it.

Tolerances rest on RK4 error constants measured, as for the Kepler ellipse, at the
closest passage's time scale tau (below): |error| <= C (h/tau)^4, C measured at
b m v0^2/k = cot(theta/2) = 0.1, 0.3, 1, 3, 10 (the largest over h = tau/20, /40, /80),
the largest neighbour between; outside that span the lab refuses. Hard-sphere
scattering is not part of this lab.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import rutherford as theory
from labs.engine import measure
from labs.engine.errors import InputError
from labs.engine.extrema import extrema, hermite_at
from labs.engine.overlays import Trail, Vector
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import FLOOR
from labs.particles.common import set_mass

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory

#: steps per time scale of the closest approach
STEPS_PER_SCALE = 40
MEASURED_AT = (0.1, 0.3, 1.0, 3.0, 10.0)
#: measured C in |error| <= C (h/tau)^4 (relative; absolute in rad for the deflection and
#: for the drift) at each cot(theta/2), the largest over h = tau/20, /40, /80 and over
#: (v0, m, k) = (1, 1, 1), (3, 1/9, 1), (0.3, 10, 0.9), (1, 10, 10) and r0 = 20, 100 m
RUTHERFORD_CONSTANTS = {
    "deflection": (0.0012, 0.0035, 0.011, 0.0041, 0.0003),
    "transit_time": (0.0016, 0.0016, 0.0021, 0.00071, 0.00048),
    "closest_approach": (0.0011, 0.0013, 0.0027, 0.0023, 0.00064),
    "energy_drift": (0.0031, 0.0032, 0.0045, 0.0023, 0.00066),
}
#: the least start distance in units of k/(m v0^2) (the constants were measured at 20-100)
MIN_START = 20.0
#: over the measured constants, which move by up to 1.5x between the steps measured
MARGIN = 3.0


@dataclass(frozen=True)
class RutherfordParams:
    strength: float = param(
        1.0, unit="N m^2", min=0.1, max=10.0, description="repulsion k (force $k/r^2$)"
    )
    mass: float = param(1.0, unit="kg", min=0.1, max=10.0, description="particle mass m")
    speed: float = param(1.0, unit="m/s", min=0.3, max=3.0, description="arrival speed $v_0$")
    impact_parameter: float = param(
        1.0, unit="m", min=0.1, max=10.0, description="impact parameter b", state=True
    )
    start: float = param(
        20.0, unit="m", min=20.0, max=100.0, description="start (and end) distance $r_0$"
    )


def _args(p: RutherfordParams) -> tuple[float, float, float, float, float]:
    return (p.strength, p.mass, p.speed, p.impact_parameter, p.start)


def _scale(p: RutherfordParams) -> float:
    """The closest passage's time scale: the shorter of the force's, sqrt(r_min^3 m/k), and
    the geometry's, r_min over the speed there (b v0/r_min)."""
    r_min = theory.closest_approach(*_args(p))
    return min(math.sqrt(r_min**3 * p.mass / p.strength), r_min**2 / (p.impact_parameter * p.speed))


def _cot_half_angle(p: RutherfordParams) -> float:
    """b m v0^2/k = cot(theta/2): the one number that sets the scattering's shape."""
    return p.impact_parameter * p.mass * p.speed**2 / p.strength


def error_constant(name: str, shape: float) -> float:
    """The measured constant at cot(theta/2) = ``shape``: the larger measured neighbour."""
    values = RUTHERFORD_CONSTANTS[name]
    upper = min(int(np.searchsorted(MEASURED_AT, shape)), len(MEASURED_AT) - 1)
    lower = upper if MEASURED_AT[upper] == shape else max(upper - 1, 0)
    return float(max(values[lower], values[upper]))


def _tolerance(name: str):  # noqa: ANN202 - a tolerance function for Quantity
    def tolerance(p: RutherfordParams, dt: float) -> float:
        constant = error_constant(name, _cot_half_angle(p))
        return MARGIN * constant * (dt / _scale(p)) ** 4 + FLOOR

    return tolerance


_REASON = (
    "RK4 at the closest approach's time scale $\\tau = \\sqrt{r_{min}^3 m/k}$: $C (h/\\tau)^4$, "
    "C measured at $\\cot(\\theta/2)$ = 0.1, 0.3, 1, 3, 10, the larger neighbour between; x3"
)


@register
class Rutherford(System):
    name = "rutherford"
    title = "Rutherford scattering by an inverse-square repulsion"
    section = "4.5"
    run_covers = (
        "the pass around the nucleus and back out to the starting distance, where the "
        "deflection is read"
    )
    tags = ("particles", "central force", "applied force", "conservative")
    model_file = "particles/rutherford.xml"
    Params = RutherfordParams
    named_elements = ("particle", "x", "y", "nucleus", "position", "velocity", "acceleration")
    notes = (
        "From infinity the deflection is $\\tan(\\theta/2) = k/(m v_0^2 b)$ ($\\pi/2$ at the "
        "defaults), and Rutherford's cross-section "
        "$(k/(2 m v_0^2))^2/\\sin^4(\\theta/2)$ follows from how $\\theta$ falls with $b$: "
        "the report's sweep over $b$ draws it. The lab starts and ends at $r_0 = 20$ m, "
        "where the turn is 0.050 rad short of Rutherford's angle at "
        "the defaults; it compares with the exact hyperbola through its start. Scaled "
        "units. Hard-sphere scattering is not modelled here."
    )
    quantities = (
        Quantity(
            "deflection",
            "rad",
            "angle the velocity turned through, from $r_0$ in to $r_0$ out",
            "absolute",
            _tolerance("deflection"),
            _REASON,
        ),
        Quantity(
            "transit_time",
            "s",
            "time from $r_0$ in to $r_0$ out",
            "relative",
            _tolerance("transit_time"),
            _REASON,
        ),
        Quantity(
            "closest_approach",
            "m",
            "least distance from the nucleus",
            "relative",
            _tolerance("closest_approach"),
            _REASON,
        ),
        Quantity(
            "energy_drift",
            "1",
            "$\\max |E - E_0|/(v_0^2/2)$, $E = v^2/2 + k/(m r)$",
            "absolute",
            _tolerance("energy_drift"),
            _REASON,
        ),
    )
    convergence = Convergence("transit_time", factors=(2.0, 1.0, 0.5, 0.25), expected_order=4.0)
    overlays = (
        Trail("particle", name="path", role="body", description="the hyperbola traced"),
        Vector(
            "velocity",
            at="particle",
            kind="sensor",
            sensor="velocity",
            scale=lambda p: 2.0 / p.speed,
            unit="m/s",
            description="the velocity; v0 draws 2 m",
        ),
    )
    #: the report's sweep: the deflection against the impact parameter
    report_sweep = ("impact_parameter", 0.1, 10.0, 12)

    def check(self, p: RutherfordParams) -> None:
        shape = _cot_half_angle(p)
        if not MEASURED_AT[0] * (1 - 1e-9) <= shape <= MEASURED_AT[-1] * (1 + 1e-9):
            raise InputError(
                f"impact_parameter * mass * speed^2 / strength = {shape:.3g} = cot(theta/2) "
                f"must be within [{MEASURED_AT[0]:g}, {MEASURED_AT[-1]:g}] (deflections from "
                "0.2 to 2.9 rad), where the lab's error constants were measured; change "
                "impact_parameter, speed, mass or strength"
            )

        reach = p.strength / (p.mass * p.speed**2)
        if p.start < MIN_START * reach * (1 - 1e-9):
            raise InputError(
                f"start = {p.start:g} m is less than {MIN_START:g} k/(m v0^2) = "
                f"{MIN_START * reach:.4g} m: the particle would start inside the repulsion's "
                "reach; raise start, speed or mass, or lower strength"
            )

    def edit(self, spec: mujoco.MjSpec, p: RutherfordParams) -> None:
        set_mass(spec, "particle", p.mass)

    def timestep(self, p: RutherfordParams) -> float:
        return _scale(p) / STEPS_PER_SCALE

    def duration(self, p: RutherfordParams) -> float:
        return self.duration_for(p, self.timestep(p))

    def duration_for(self, p: RutherfordParams, dt: float) -> float:
        # past the return to r0 by a few of the run's steps, so that the crossing is
        # bracketed
        return theory.transit_time(*_args(p)) + 4 * dt

    error_model_reason = (
        "its RK4 error constants were measured at steps of tau/20 to tau/80 of the closest "
        "passage's time scale tau; past them the closest approach's error outgrows the "
        "h^4 term: 1.3x its tolerance at tau/1.9, 3.3x at tau/3.4"
    )

    def error_model_steps(self, p: RutherfordParams) -> tuple[float, float]:
        return 0.0, _scale(p) / 20

    def initial_states(self, data: mujoco.MjData, p: RutherfordParams) -> Iterator[None]:
        data.joint("x").qpos = -math.sqrt(p.start**2 - p.impact_parameter**2)
        data.joint("y").qpos = p.impact_parameter
        data.joint("x").qvel = p.speed
        yield

    def passive_force(
        self, model: mujoco.MjModel, data: mujoco.MjData, p: RutherfordParams
    ) -> None:
        x, y = data.qpos.tolist()
        push = p.strength / (x * x + y * y) ** 1.5
        force = data.qfrc_passive
        force[0] += push * x
        force[1] += push * y

    def measure(self, trajectories: list[Trajectory], p: RutherfordParams) -> dict[str, float]:
        traj = trajectories[0]
        position, velocity = traj.sensor("position"), traj.sensor("velocity")
        acceleration = traj.sensor("acceleration")
        x, y = position[:, 0], position[:, 1]
        vx, vy = velocity[:, 0], velocity[:, 1]
        r = np.hypot(x, y)
        radial = (x * vx + y * vy) / r
        back = measure.crossings(traj.time, r, radial, level=p.start, direction=1)
        if back.size == 0:
            raise ValueError(f"the particle did not get back to r0 = {p.start:g} m")
        when = np.array([back[0]])
        out_vx = hermite_at(traj.time, vx, acceleration[:, 0], when)[0]
        out_vy = hermite_at(traj.time, vy, acceleration[:, 1], when)[0]
        turn = math.atan2(out_vy, out_vx) - math.atan2(vy[0], vx[0])
        _, nearest = extrema(traj.time, r, kind="min")
        if nearest.size == 0:
            raise ValueError("no closest approach inside the run")
        energy = 0.5 * (vx**2 + vy**2) + p.strength / (p.mass * r)
        return {
            "deflection": float(abs(turn)),
            "transit_time": float(when[0]),
            "closest_approach": float(nearest[0]),
            "energy_drift": float(np.max(np.abs(energy - energy[0])) / (0.5 * p.speed**2)),
        }

    def predict(self, p: RutherfordParams) -> dict[str, float]:
        return {
            "deflection": theory.deflection_between(*_args(p)),
            "transit_time": theory.transit_time(*_args(p)),
            "closest_approach": theory.closest_approach(*_args(p)),
            "energy_drift": 0.0,
        }
