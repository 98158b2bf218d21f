"""Planetary motion: the Kepler ellipse, its period, apsides and invariants.

Housner & Hudson 4.3. A particle released at the perihelion a (1 - e) with the vis-viva
speed, under the inverse-square attraction -mu m r/r^3 added at every RK4 stage through
``mjcb_passive``. Measured from the orbit: the period (successive crossings of the apse
line, half a period apart by symmetry), the perihelion and aphelion distances (extrema of
r), the eccentricity (ra - rp)/(ra + rp), and the drift of the energy and the angular
momentum, which the inverse-square law keeps.

Timestep and tolerances. The motion is fastest at the perihelion, whose time scale is
tau_p = sqrt(rp^3/mu) (the orbit's local rate there is about 1/tau_p); the step is a fixed
fraction of it, so the steps per orbit grow as (1 - e)^{-3/2}. No closed form gives RK4's
error on the nonlinear orbit, so it was measured against the closed forms at 11
eccentricities, three steps and two run lengths (``KEPLER_CONSTANTS``): every quantity's
error is at most C(e) N (h/tau_p)^4 over N orbits, and the tolerance is 3 C(e) N (h/tau_p)^4
(without the N for the aphelion, whose error does not grow with the run; the perihelion's
grows only below e = 0.3, so its tolerance is 3 (C(e) + C_grow(e) (N - 1)) (h/tau_p)^4,
5-14x its error at every e measured and N = 1, 3, 20, where C(e) N made it 120x at
e = 0.5 over 20 orbits; near e = 0.35, where the perihelion's error changes sign, any
bound on its size is far above it: 930x at 20 orbits). The other errors grow more slowly
than N, so over 20 orbits their tolerances sit about 10x above the errors.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import kepler as theory
from labs.engine import measure
from labs.engine.extrema import extrema
from labs.engine.overlays import Ghost, Trail, Vector
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import FLOOR, run_scale
from labs.particles.common import add_inverse_square

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory

#: steps per perihelion time scale sqrt(rp^3/mu)
STEPS_PER_SCALE = 20


@dataclass(frozen=True)
class KeplerParams:
    mu: float = param(
        1.0, unit="m^3/s^2", min=0.1, max=100.0, description="G M of the attracting centre"
    )
    semi_major_axis: float = param(
        1.0, unit="m", min=0.1, max=10.0, description="semi-major axis a (not the radius)"
    )
    eccentricity: float = param(
        0.5, unit="1", min=0.0, max=0.9, description="eccentricity e (0: a circle)", state=True
    )
    orbits: float = param(
        3.0,
        unit="1",
        min=1.0,
        max=20.0,
        description="number of orbits simulated",
        state=True,
        run_length=True,
    )


def _perihelion_scale(p: KeplerParams) -> float:
    rp = theory.perihelion(p.semi_major_axis, p.eccentricity)
    return math.sqrt(rp**3 / p.mu)


def _period(p: KeplerParams) -> float:
    return theory.period(p.mu, p.semi_major_axis)


def _scaled_step(p: KeplerParams, dt: float) -> float:
    return dt / _perihelion_scale(p)


#: the eccentricities at which RK4's error constants were measured
MEASURED_AT = (0.0, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9)
#: measured C in |error| = C N (h/tau_p)^4 over N orbits (relative, or absolute for the
#: eccentricity and the drifts): the largest over h = tau_p/10, /20, /40 and N = 1, 3
KEPLER_CONSTANTS = {
    "period": (0.045, 0.021, 0.014, 0.014, 0.016, 0.019, 0.026, 0.035, 0.051, 0.096, 0.25),
    # the first perihelion's error (N = 1): the largest over h = tau_p/10, /20, /40
    "perihelion": (
        0.041,
        0.0092,
        0.005,
        0.0015,
        0.00025,
        0.00032,
        0.00083,
        0.0014,
        0.0019,
        0.0029,
        0.0016,
    ),
    "aphelion": (0.017, 0.033, 0.03, 0.027, 0.028, 0.032, 0.039, 0.05, 0.069, 0.11, 0.23),
    "eccentricity": (0.015, 0.012, 0.012, 0.012, 0.013, 0.014, 0.015, 0.016, 0.018, 0.02, 0.022),
    "energy_drift": (0.018, 0.014, 0.012, 0.011, 0.015, 0.019, 0.027, 0.038, 0.057, 0.097, 0.22),
    "angular_momentum_drift": (
        0.009,
        0.0066,
        0.0052,
        0.0039,
        0.0035,
        0.0032,
        0.003,
        0.003,
        0.003,
        0.0029,
        0.0029,
    ),
}
#: measured C_grow in the perihelion's |error| <= (C + C_grow (N - 1)) (h/tau_p)^4: its
#: growth per orbit after the first, the largest over h = tau_p/10, /20, /40 and N = 3, 20.
#: Below e = 0.3 the energy's drift moves a nearly round orbit's nearest point, orbit by
#: orbit; from e = 0.4 on the later perihelia lie farther out, and the least of them, the
#: first, is read (measured: the same error at N = 1, 3 and 20 to 3 digits)
PERIHELION_GROWTH = (0.017, 0.0092, 0.0051, 0.0016, 0.00035, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
#: over the measured constants: they move by up to 1.5x per halving of the step (the
#: period's and the drifts' orders are 4-5, not yet asymptotic), and between the
#: eccentricities measured the larger neighbour is taken
MARGIN = 3.0


def error_constant(name: str, eccentricity: float) -> float:
    """The measured constant C of ``name`` at ``eccentricity``: the larger of the two
    measured eccentricities around it (the constants are not monotonic in e)."""
    values = KEPLER_CONSTANTS[name]
    upper = min(int(np.searchsorted(MEASURED_AT, eccentricity)), len(MEASURED_AT) - 1)
    lower = max(upper - 1, 0) if MEASURED_AT[upper] != eccentricity else upper
    return float(max(values[lower], values[upper]))


#: the quantities whose errors do not grow with the run (measured: the aphelion's error is
#: 2.05e-7 after 3 orbits and after 20 at e = 0.5)
NOT_GROWING = ("aphelion",)


def _growth_constant(eccentricity: float) -> float:
    """PERIHELION_GROWTH at ``eccentricity``, the larger of the two measured around it."""
    upper = min(int(np.searchsorted(MEASURED_AT, eccentricity)), len(MEASURED_AT) - 1)
    lower = max(upper - 1, 0) if MEASURED_AT[upper] != eccentricity else upper
    return float(max(PERIHELION_GROWTH[lower], PERIHELION_GROWTH[upper]))


def _tolerance(name: str):  # noqa: ANN202 - a tolerance function for Quantity
    def tolerance(p: KeplerParams, dt: float) -> float:
        constant = error_constant(name, p.eccentricity)
        if name == "perihelion":
            constant += _growth_constant(p.eccentricity) * (p.orbits * run_scale(p) - 1)
        elif name not in NOT_GROWING:
            constant *= p.orbits * run_scale(p)
        return MARGIN * constant * _scaled_step(p, dt) ** 4 + FLOOR

    return tolerance


_REASON = (
    "RK4 at the perihelion's time scale $\\tau_p = \\sqrt{r_p^3/\\mu}$: "
    "$C(e) \\, N (h/\\tau_p)^4$ over N orbits (N = 1 for the aphelion; "
    "$C + C_{grow} (N - 1)$ for the perihelion, whose error grows only below e = 0.3), "
    "C measured at e = 0, 0.05, ..., 0.9, the larger neighbour between; x3. The "
    "perihelion's error changes sign between e = 0.3 and 0.4 (1.4e-10 at e = 0.35 over 20 "
    "orbits, against 2.6e-9 at 0.5): near that zero the bound lies far above it"
)


@register
class Kepler(System):
    name = "kepler"
    title = "Planetary motion: the Kepler ellipse"
    section = "4.3"
    tags = ("particles", "central force", "applied force", "conservative")
    model_file = "particles/kepler.xml"
    Params = KeplerParams
    named_elements = ("planet", "x", "y", "sun", "position", "velocity")
    notes = (
        "Scaled units: $\\mu = 1$ m³/s² and $a = 1$ m give $T = 2\\pi$ s; "
        "$T = 2 \\pi \\sqrt{a^3/\\mu}$ holds at any scale (the Earth: "
        "$a = 1.496 \\times 10^{11}$ m, $\\mu = 1.327 \\times 10^{20}$ m³/s², 365.2 days). "
        "The planet starts at the perihelion $a (1 - e)$ with the vis-viva speed; the "
        "attraction $-\\mu m\\, r/r^3$ is added into qfrc_passive by the mjcb_passive "
        "callback at every RK4 "
        "stage (xfrc_applied, held over the step, drifted 12 % in energy over 10 orbits). "
        "The step is 1/20 of the perihelion's time scale $\\sqrt{r_p^3/\\mu}$, so $e = 0.9$ "
        "takes "
        "32x the steps of a circle. The tolerances rest on RK4 error constants measured at "
        "11 eccentricities; the period's order approaches 4 from above (4.49, 4.32, 4.19, "
        "4.10 per halving of the step from $\\tau_p/10$), which is why the convergence study "
        "follows the aphelion."
    )
    quantities = (
        Quantity("period", "s", "time of one orbit", "relative", _tolerance("period"), _REASON),
        Quantity(
            "perihelion",
            "m",
            "least distance from the centre",
            "relative",
            _tolerance("perihelion"),
            _REASON,
        ),
        Quantity(
            "aphelion",
            "m",
            "greatest distance from the centre",
            "relative",
            _tolerance("aphelion"),
            _REASON,
        ),
        Quantity(
            "eccentricity",
            "1",
            "(ra - rp)/(ra + rp) from the measured apsides",
            "absolute",
            _tolerance("eccentricity"),
            _REASON,
        ),
        Quantity(
            "energy_drift",
            "1",
            "$\\max |E - E_0|/|E_0|$, $E = v^2/2 - \\mu/r$",
            "absolute",
            _tolerance("energy_drift"),
            _REASON,
        ),
        Quantity(
            "angular_momentum_drift",
            "1",
            "$\\max |h - h_0|/h_0$, $h = x v_y - y v_x$",
            "absolute",
            _tolerance("angular_momentum_drift"),
            _REASON,
        ),
    )
    #: the aphelion converges at order 4 from h = tau_p/10 on (measured slopes per halving
    #: 4.24, 4.13, 4.07); the period approaches 4 from above more slowly (4.49, 4.32, 4.19)
    convergence = Convergence("aphelion", factors=(2.0, 1.0, 0.5, 0.25), expected_order=4.0)
    overlays = (
        Trail("planet", name="orbit", role="body", description="the orbit traced"),
        Ghost(
            "kepler_ghost",
            qpos="analytic_qpos",
            role="marker",
            opacity=0.3,
            description="the closed form from Kepler's equation M = E - e sin E",
        ),
        Vector(
            "velocity",
            at="planet",
            kind="sensor",
            sensor="velocity",
            scale=lambda p: 0.3 * p.semi_major_axis / math.sqrt(p.mu / p.semi_major_axis),
            unit="m/s",
            description="the velocity; the circular speed sqrt(mu/a) draws 0.3 a",
        ),
    )
    #: the report's sweep: the period against the eccentricity at one a (Kepler's third
    #: law: it does not change)
    report_sweep = ("eccentricity", 0.0, 0.9, 10)

    def timestep(self, p: KeplerParams) -> float:
        return _perihelion_scale(p) / STEPS_PER_SCALE

    def duration(self, p: KeplerParams) -> float:
        return self.duration_for(p, self.timestep(p))

    def duration_for(self, p: KeplerParams, dt: float) -> float:
        # past the last perihelion by a few of the run's steps, so that its extremum is
        # inside the run
        return p.orbits * _period(p) + 4 * dt

    error_model_reason = (
        "its RK4 error constants were measured at steps of tau_p/10 to tau_p/40 of the "
        "perihelion's time scale tau_p = sqrt(rp^3/mu); past them the h^4 term "
        "no longer bounds the error: at tau_p/3.9 the perihelion's error is 3.2x it (1.08x "
        "its tolerance), at tau_p/2.2 the drifts' 1.1-1.5x their tolerances"
    )

    def error_model_steps(self, p: KeplerParams) -> tuple[float, float]:
        return 0.0, _perihelion_scale(p) / 10

    def initial_states(self, data: mujoco.MjData, p: KeplerParams) -> Iterator[None]:
        data.joint("x").qpos = theory.perihelion(p.semi_major_axis, p.eccentricity)
        data.joint("y").qvel = theory.perihelion_speed(p.mu, p.semi_major_axis, p.eccentricity)
        yield

    def passive_force(self, model: mujoco.MjModel, data: mujoco.MjData, p: KeplerParams) -> None:
        add_inverse_square(model, data, p.mu)

    def measure(self, trajectories: list[Trajectory], p: KeplerParams) -> dict[str, float]:
        traj = trajectories[0]
        position, velocity = traj.sensor("position"), traj.sensor("velocity")
        x, y = position[:, 0], position[:, 1]
        vx, vy = velocity[:, 0], velocity[:, 1]
        # crossings of the apse line (y = 0), both ways: perihelion and aphelion alternate,
        # half a period apart
        apse = measure.crossings(traj.time, y, vy)
        period = measure.period(apse, per_crossing=0.5)
        r = np.hypot(x, y)
        _, nearest = extrema(traj.time, r, kind="min")
        _, farthest = extrema(traj.time, r, kind="max")
        if nearest.size == 0 or farthest.size == 0:
            raise ValueError("the run holds no full orbit")
        rp, ra = float(np.min(nearest)), float(np.max(farthest))
        energy = 0.5 * (vx**2 + vy**2) - p.mu / r
        momentum = x * vy - y * vx
        return {
            "period": period,
            "perihelion": rp,
            "aphelion": ra,
            "eccentricity": (ra - rp) / (ra + rp),
            "energy_drift": float(np.max(np.abs(energy - energy[0])) / abs(energy[0])),
            "angular_momentum_drift": float(
                np.max(np.abs(momentum - momentum[0])) / abs(momentum[0])
            ),
        }

    def predict(self, p: KeplerParams) -> dict[str, float]:
        a, e = p.semi_major_axis, p.eccentricity
        return {
            "period": theory.period(p.mu, a),
            "perihelion": theory.perihelion(a, e),
            "aphelion": theory.aphelion(a, e),
            "eccentricity": e,
            "energy_drift": 0.0,
            "angular_momentum_drift": 0.0,
        }

    def analytic_qpos(self, p: KeplerParams, t: np.ndarray) -> np.ndarray:
        """The closed-form orbit (Kepler's equation) as the (x, y) slides' qpos, (n, 2)."""
        x, y = theory.position(p.mu, p.semi_major_axis, p.eccentricity, t)
        return np.column_stack([x, y])
