"""The symmetric heavy top on a fixed point: steady precession, nutation, the sleeping top,
and the gyroscope on a pivot.

Housner & Hudson 7.13. The top sits on a ball joint at its tip; its centre of mass lies on
the symmetry axis (body z) at l. The state is started through the joint: the quaternion of
a tilt theta about the world x axis, and the body-frame angular velocity
w = (theta', phi' sin theta, w3) (the precession phi' about the vertical seen in the
tilted body, plus the spin w3 along the axis). Measured from the MJCF sensors: the axis in
space (framezaxis) gives theta and phi; the world-frame angular velocity gives their rates
(e3' = w x e3); the body axes and the gyro give the energy and the angular momentum about
the vertical and about the symmetry axis, the three integrals of the motion.

The momentum about the symmetry axis, I3 w3, stays constant to roundoff (4e-15) in every
run: with I1 = I2 and the gravity moment perpendicular to the axis, each RK4 stage's axial
acceleration is exactly zero. The energy and the momentum about the vertical show RK4's
real drift.

Integrator: RK4 only (../shared FIDELITY.md: Euler, implicitfast and discrete diverge on a
fast-spinning ball joint, implicit loses several percent of the precession rate).
Tolerances: RK4's relative frequency error (W h)^4/120 for the fastest rate W of the
motion (the spin for a fast top), times I1/I3 (measured: a slender top's error grows so,
see :func:`rk4_rate_tolerance`), times the safety factor SAFETY = 5; the measured errors and
their h^4 convergence are in the notes of each system.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from analytic import top as theory
from labs.engine import measure
from labs.engine.errors import InputError
from labs.engine.extrema import extrema, hermite_at
from labs.engine.overlays import Ghost, Trail, Vector
from labs.engine.simulate import Trajectory
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.threshold import Threshold, refine_threshold
from labs.engine.tolerance import BOUND, EPS, FLOOR, SAFETY, rk4_phase_error, roundoff_over_run


def state_param(default: float, **kwargs: object) -> object:
    """A parameter that never reaches the model (an initial condition, a run length):
    :func:`param` with ``state=True``, so points differing only in it share a model."""
    return param(default, state=True, **kwargs)  # type: ignore[arg-type]


#: W h at the default timestep: RK4 rate error 5 (0.1)^4/120 = 4.2e-6
DEFAULT_WH = 0.1


def rk4_rate_tolerance(fastest: float, dt: float, inertia_ratio: float = 1.0) -> float:
    """SAFETY max(1, I1/I3) (W h)^4 / 120 + FLOOR: RK4's relative rate error on a top.

    (W h)^4/120 is RK4's frequency error at rate W, step h. On a spinning top the error
    also grows with I1/I3 (I1 about the tip): measured on steady precession over
    I1/I3 = 2.5 .. 25, tilts 30 and 70 deg, spins 100 and 300 rad/s, the precession-rate
    error was (0.7 .. 1.4) (I1/I3) (W h)^4/120 and the tilt's wander up to 1.5 times that;
    a slender top (small I3) reacts to a given error of the spin's phase with a larger
    error of its slow transverse motion.
    """
    return SAFETY * max(1.0, inertia_ratio) * rk4_phase_error(fastest, dt) + FLOOR


def _tilt_quaternion(tilt: float) -> list[float]:
    """(w, x, y, z) of a rotation by ``tilt`` about world x: the axis goes to
    (0, -sin theta, cos theta)."""
    return [math.cos(tilt / 2), math.sin(tilt / 2), 0.0, 0.0]


def _start(
    data: mujoco.MjData,
    joint: str,
    tilt: float,
    tilt_rate: float,
    precession_rate: float,
    spin: float,
) -> None:
    """Write the state of a top at tilt theta with theta', phi' and spin w3.

    In the tilted body the vertical is (0, sin theta, cos theta), so the precession adds
    phi' (0, sin theta, cos theta) to the body-frame w; the spin w3 is the whole axial
    component, psi' + phi' cos theta; the tilt rate turns about the line of nodes, x.
    """
    data.joint(joint).qpos = _tilt_quaternion(tilt)
    data.joint(joint).qvel = [tilt_rate, precession_rate * math.sin(tilt), spin]


@dataclass
class TopSignals:
    """theta, phi and their rates, and the three integrals, over a trajectory."""

    time: np.ndarray
    tilt: np.ndarray
    tilt_rate: np.ndarray
    azimuth: np.ndarray  # unwrapped, rad
    azimuth_rate: np.ndarray
    energy: np.ndarray
    vertical_momentum: np.ndarray
    axial_momentum: np.ndarray


def model_top(traj: Trajectory, body: str = "top") -> tuple[float, float, float, float, float]:
    """(I1 about the pivot, I3, m, g, l) as the compiled model carries them: the body's
    principal moments about its centre of mass, its mass and centre on the axis (body
    z), moved to the pivot by the parallel-axis sum I_cm + m l^2 on the model's numbers."""
    b = traj.model.body(body)
    mass, arm = float(b.mass[0]), float(b.ipos[2])
    pivot = float(b.inertia[0]) + mass * arm**2
    return pivot, float(b.inertia[2]), mass, -float(traj.model.opt.gravity[2]), arm


def initial_momentum(traj: Trajectory, inertia_pivot: float, inertia_axial: float) -> float:
    """|H| at the run's first sample [kg m^2/s], from the body-frame w (the gyro sensor)
    and the moments about the pivot: the scale of the momentum drifts, read from the run."""
    w = traj.sensor("omega_body")[0]
    return float(
        math.sqrt(
            (inertia_pivot * w[0]) ** 2 + (inertia_pivot * w[1]) ** 2 + (inertia_axial * w[2]) ** 2
        )
    )


def top_signals(
    traj: Trajectory,
    inertia_pivot: float,
    inertia_axial: float,
    mass: float,
    g: float,
    arm: float,
) -> TopSignals:
    """The angles and integrals of a top from its sensors.

    theta = atan2(|e3_xy|, e3_z), phi = atan2(e3_y, e3_x); e3' = w x e3 gives
    theta' = -e3_z' / sin theta and phi' = (e3_x e3_y' - e3_y e3_x') / |e3_xy|^2.
    E = (I1 (w1^2 + w2^2) + I3 w3^2)/2 + m g l e3_z (body-frame w, moments about the tip);
    H_z = I1 (w1 e1_z + w2 e2_z) + I3 w3 e3_z; H_3 = I3 w3.
    """
    e3 = traj.sensor("axis3")
    w_world = traj.sensor("omega_world")
    w = traj.sensor("omega_body")
    e3_rate = np.cross(w_world, e3)
    horizontal = np.hypot(e3[:, 0], e3[:, 1])
    tilt = np.arctan2(horizontal, e3[:, 2])
    azimuth = np.unwrap(np.arctan2(e3[:, 1], e3[:, 0]))
    azimuth_rate = (e3[:, 0] * e3_rate[:, 1] - e3[:, 1] * e3_rate[:, 0]) / horizontal**2
    e1z, e2z = traj.sensor("axis1")[:, 2], traj.sensor("axis2")[:, 2]
    energy = (
        0.5 * (inertia_pivot * (w[:, 0] ** 2 + w[:, 1] ** 2) + inertia_axial * w[:, 2] ** 2)
        + mass * g * arm * e3[:, 2]
    )
    vertical = inertia_pivot * (w[:, 0] * e1z + w[:, 1] * e2z) + inertia_axial * w[:, 2] * e3[:, 2]
    return TopSignals(
        traj.time,
        tilt,
        -e3_rate[:, 2] / np.sin(tilt),
        azimuth,
        azimuth_rate,
        energy,
        vertical,
        inertia_axial * w[:, 2],
    )


def invariant_drifts(
    signals: TopSignals, scale_energy: float, scale_momentum: float
) -> dict[str, float]:
    """Largest changes of E, H_z and H_3 over the run, relative to the given scales (the
    kinetic energy of the spin and |H|: H_z itself may be near zero)."""
    return {
        "energy_drift": measure.relative_drift(signals.energy, scale_energy),
        "vertical_momentum_drift": measure.relative_drift(
            signals.vertical_momentum, scale_momentum
        ),
        "axial_momentum_drift": measure.relative_drift(signals.axial_momentum, scale_momentum),
    }


def _drift_quantities(tolerance: Callable[[Any, float], float]) -> tuple[Quantity, ...]:
    reason = (
        "RK4's relative error over the run is bounded by the rate tolerance "
        "(measured drifts are 10-1000x smaller)"
    )
    return (
        Quantity(
            "energy_drift",
            "1",
            "$\\max |E - E_0| / (I_3 \\omega_3^2/2)$",
            "absolute",
            tolerance,
            reason,
        ),
        Quantity(
            "vertical_momentum_drift",
            "1",
            "max |H_z - H_z0| / |H|, momentum about the vertical",
            "absolute",
            tolerance,
            reason,
        ),
        Quantity(
            "axial_momentum_drift",
            "1",
            "max |H_3 - H_30| / |H|, momentum about the symmetry axis",
            "absolute",
            _axial_roundoff,
            f"{BOUND} every RK4 stage's axial acceleration is exactly zero (I1 = I2, the "
            "gravity moment is perpendicular to the axis), so only round-off is left: "
            "$4 \\epsilon N$ over the $N$ steps (linear in $N$, a worst case; measured "
            "4e-15)",
        ),
    )


def _axial_roundoff(p: Any, dt: float) -> float:
    """Round-off over the default run's steps (the axial momentum is conserved exactly)."""
    return roundoff_over_run(p, dt)


def _momentum_scale(
    inertia_pivot: float,
    inertia_axial: float,
    spin: float,
    tilt: float,
    precession_rate: float,
    tilt_rate: float,
) -> float:
    """|H| at the start, from the body-frame w (moments about the tip)."""
    return math.sqrt(
        (inertia_pivot * tilt_rate) ** 2
        + (inertia_pivot * precession_rate * math.sin(tilt)) ** 2
        + (inertia_axial * spin) ** 2
    )


# ---- the heavy top's parameters ---------------------------------------------------------


@dataclass(frozen=True)
class TopBody:
    mass: float = param(1.0, unit="kg", min=0.01, max=100.0, description="mass m")
    arm: float = param(
        0.1, unit="m", min=0.005, max=2.0, description="l, tip to centre of mass along the axis"
    )
    inertia_transverse_cm: float = param(
        0.0025,
        unit="kg m^2",
        min=1e-6,
        max=10.0,
        description="I1_cm about a transverse axis through "
        "the centre of mass (I1 = I1_cm + m l^2 "
        "about the tip)",
    )
    inertia_axial: float = param(
        0.005,
        unit="kg m^2",
        min=1e-6,
        max=20.0,
        description="I3 about the symmetry axis (at most 2 I1_cm)",
    )
    g: float = param(9.81, unit="m/s^2", min=0.1, max=100.0, description="gravity g")


def _i1(p: TopBody) -> float:
    return theory.pivot_inertia(p.inertia_transverse_cm, p.mass, p.arm)


def _check_body(p: TopBody) -> None:
    if p.inertia_axial > 2 * p.inertia_transverse_cm:
        raise InputError(
            f"inertia_axial = {p.inertia_axial:g} exceeds 2 inertia_transverse_cm "
            f"= {2 * p.inertia_transverse_cm:g} kg m^2: no body has I3 > I1 + I2 "
            "about its centre of mass"
        )


def _edit_top(spec: mujoco.MjSpec, p: TopBody) -> None:
    spec.option.gravity = [0.0, 0.0, -p.g]
    body = spec.body("top")
    body.mass = p.mass
    body.ipos = [0.0, 0.0, p.arm]
    body.inertia = [p.inertia_transverse_cm, p.inertia_transverse_cm, p.inertia_axial]
    spec.site("cm").pos = [0.0, 0.0, p.arm]
    spec.geom("disk").pos = [0.0, 0.0, p.arm]
    spec.geom("stem").fromto = [0.0, 0.0, 0.0, 0.0, 0.0, 1.5 * p.arm]
    spec.site("apex").pos = [0.0, 0.0, 1.5 * p.arm]


_TOP_ELEMENTS = (
    "top",
    "tip",
    "stem",
    "disk",
    "spin_marker",
    "cm",
    "apex",
    "omega_body",
    "omega_world",
    "axis1",
    "axis2",
    "axis3",
)


def _reference_spin(p: TopBody) -> float:
    """The spin that scales the momentum arrow: the run's, or the sleeping threshold."""
    spin = getattr(p, "spin", None)
    return (
        float(spin)
        if spin is not None
        else theory.sleeping_threshold_spin(_i1(p), p.inertia_axial, p.mass, p.g, p.arm)
    )


def _top_overlays(ghost: bool) -> tuple:
    """The apex's trail (precession, nutation loops), H and the gravity moment about the
    tip, and for steady motions the closed-form ghost."""
    overlays = (
        Trail(
            "apex",
            name="apex_trail",
            role="marker",
            description="the path of the axis's end: a circle in steady precession, "
            "loops or cusps in nutation",
        ),
        Vector(
            "angular_momentum",
            at="tip",
            kind="angular_momentum",
            body="top",
            scale=lambda p: 0.15 / (p.inertia_axial * _reference_spin(p)),
            unit="kg m^2/s",
            description="H about the tip; I3 w3 draws 0.15 m (the "
            "sleeping top: at the threshold spin)",
        ),
        Vector(
            "gravity_torque",
            at="tip",
            kind="gravity_torque",
            body="top",
            scale=lambda p: 0.1 / (p.mass * p.g * p.arm),
            unit="N m",
            description="the moment of gravity about the tip, which turns H; m g l draws 0.1 m",
        ),
    )
    if ghost:
        overlays += (
            Ghost(
                "exact_ghost",
                qpos="analytic_qpos",
                role="marker",
                opacity=0.3,
                description="the exact steady precession: Rz(Omega t) Rx(theta) Rz(psi' t)",
            ),
        )
    return overlays


# ---- steady precession ------------------------------------------------------------------


@dataclass(frozen=True)
class SteadyParams(TopBody):
    spin: float = state_param(
        100.0,
        unit="rad/s",
        min=1.0,
        max=2000.0,
        description="w3, the spin component along the axis",
    )
    tilt: float = state_param(
        math.radians(30),
        unit="rad",
        min=0.05,
        max=math.pi - 0.05,
        description="$\\theta$, the axis's tilt from the upward vertical",
    )
    root: float = state_param(
        0.0,
        unit="1",
        min=0.0,
        max=1.0,
        description="which steady precession: 0 the slow root, 1 the fast",
    )
    periods: float = state_param(
        2.0, unit="1", min=0.5, max=20.0, description="precession periods simulated"
    )


def _steady_rate(p: SteadyParams) -> float:
    slow, fast = theory.steady_precession_rates(
        _i1(p), p.inertia_axial, p.mass, p.g, p.arm, p.tilt, p.spin
    )
    return fast if p.root == 1.0 else slow


def _steady_fastest(p: SteadyParams) -> float:
    """W = |w3| + |Omega|: the spin and the precession add in the body's rotation."""
    return abs(p.spin) + abs(_steady_rate(p))


def _steady_tolerance(p: SteadyParams, dt: float) -> float:
    return rk4_rate_tolerance(_steady_fastest(p), dt, _i1(p) / p.inertia_axial)


@register
class HeavyTopSteady(System):
    name = "heavy_top_steady"
    title = "Heavy top: steady precession (slow and fast roots)"
    section = "7.13"
    tags = ("rigid body", "core", "conservative", "top")
    model_file = "top/top.xml"
    Params = SteadyParams
    named_elements = _TOP_ELEMENTS
    overlays = _top_overlays(ghost=True)
    notes = (
        "theta stays constant when I1 cos(theta) Omega^2 - I3 w3 Omega + m g l = 0 "
        "(I1 about the tip): a slow root near the gyroscopic m g l/(I3 w3) and a fast "
        "one near I3 w3/(I1 cos theta); none when (I3 w3)^2 < 4 I1 m g l cos(theta) "
        "(refused). Started exactly on a root the simulated top keeps its tilt and "
        "precesses at that rate. Only RK4 is accurate here; the precession-rate error "
        "falls as h^4 in the convergence study: about $0.7 (I_1/I_3) (W h)^4/120$ on the "
        "slow root, W = w3 + Omega, the estimate the tolerance uses with a factor of "
        "10; it grows with I1/I3 (up to $1.4 (I_1/I_3) (W h)^4/120$ measured)."
    )
    quantities = (
        Quantity(
            "precession_rate",
            "rad/s",
            "mean $\\varphi'$ of the axis (framezaxis)",
            "relative",
            lambda p, dt: _steady_tolerance(p, dt),
            "RK4 rate error $5 \\max(1, I_1/I_3) (W h)^4/120$, $W = |\\omega_3| + |\\Omega|$ (the "
            "$I_1/I_3$ "
            "growth measured, see rk4_rate_tolerance)",
        ),
        Quantity(
            "tilt_deviation",
            "rad",
            "$\\max |\\theta - \\theta_0|$ over the run",
            "absolute",
            lambda p, dt: _steady_tolerance(p, dt),
            "the rate tolerance: a relative error of the balance of moments turns into "
            "a nutation of at most that many radians",
        ),
        *_drift_quantities(lambda p, dt: _steady_tolerance(p, dt)),
    )
    convergence = Convergence("precession_rate", factors=(4.0, 2.0, 1.0, 0.5), expected_order=4.0)
    #: the report's sweep: the slow root from a nearly upright to a hanging top
    report_sweep = ("tilt", 0.2, 2.8, 8)

    def check(self, p: SteadyParams) -> None:
        _check_body(p)
        if p.root not in (0.0, 1.0):
            raise InputError(f"root = {p.root:g}: choose 0 (slow precession) or 1 (fast)")
        i1 = _i1(p)
        try:
            theory.steady_precession_rates(i1, p.inertia_axial, p.mass, p.g, p.arm, p.tilt, p.spin)
        except ValueError:
            least = theory.minimum_spin_for_steady_precession(
                i1, p.inertia_axial, p.mass, p.g, p.arm, p.tilt
            )
            raise InputError(
                f"spin = {p.spin:g} rad/s is too low for any steady precession at tilt = "
                f"{p.tilt:g} rad: it needs (I3 w3)^2 >= 4 I1 m g l cos(theta), "
                f"spin >= {least:.6g} rad/s"
            ) from None
        if p.root == 1.0 and math.cos(p.tilt) <= 0.0:
            raise InputError(
                f"tilt = {p.tilt:g} rad is at or below the horizontal: the fast "
                "root is infinite there or retrograde below; use root = 0"
            )

    def edit(self, spec: mujoco.MjSpec, p: SteadyParams) -> None:
        _edit_top(spec, p)

    def timestep(self, p: SteadyParams) -> float:
        return DEFAULT_WH / _steady_fastest(p)

    def duration(self, p: SteadyParams) -> float:
        return p.periods * 2 * math.pi / abs(_steady_rate(p))

    def initial_states(self, data: mujoco.MjData, p: SteadyParams) -> Iterator[None]:
        _start(data, "tip", p.tilt, 0.0, _steady_rate(p), p.spin)
        yield

    def measure(self, trajectories: list[Trajectory], p: SteadyParams) -> dict[str, float]:
        body = model_top(trajectories[0])
        s = top_signals(trajectories[0], *body)
        scale = initial_momentum(trajectories[0], body[0], body[1])
        return {
            "precession_rate": measure.rate(s.time, s.azimuth),
            "tilt_deviation": float(np.max(np.abs(s.tilt - p.tilt))),
            **invariant_drifts(s, 0.5 * p.inertia_axial * p.spin**2, scale),
        }

    def analytic_qpos(self, p: SteadyParams, t: np.ndarray) -> np.ndarray:
        """The exact steady precession as the tip's quaternion, (n, 4):
        Rz(Omega t) Rx(theta) Rz(psi' t), psi' = w3 - Omega cos(theta)."""
        rate = _steady_rate(p)
        t = np.asarray(t, dtype=float)
        return theory.euler_quaternion(rate * t, p.tilt, (p.spin - rate * math.cos(p.tilt)) * t)

    def predict(self, p: SteadyParams) -> dict[str, float]:
        return {
            "precession_rate": _steady_rate(p),
            "tilt_deviation": 0.0,
            "energy_drift": 0.0,
            "vertical_momentum_drift": 0.0,
            "axial_momentum_drift": 0.0,
        }


# ---- released top: nutation --------------------------------------------------------------


def _gyroscopic_rate(p: Any) -> float:
    """The gyroscopic approximation m g l / (I3 w3) [rad/s] (7.13)."""
    return theory.gyroscopic_precession(p.inertia_axial, p.mass, p.g, p.arm, p.spin)


@dataclass(frozen=True)
class NutationParams(TopBody):
    spin: float = state_param(
        100.0,
        unit="rad/s",
        min=1.0,
        max=2000.0,
        description="w3, the spin component along the axis",
    )
    tilt: float = state_param(
        math.radians(30),
        unit="rad",
        min=0.05,
        max=math.pi - 0.05,
        description="$\\theta_0$, the tilt at release",
    )
    tilt_rate: float = state_param(
        0.0, unit="rad/s", min=-50.0, max=50.0, description="$\\theta'_0$, the tilt rate at release"
    )
    precession_rate: float = state_param(
        0.0,
        unit="rad/s",
        min=-100.0,
        max=100.0,
        description="$\\varphi'_0$, the precession rate at release",
    )
    nutations: float = state_param(
        10.0, unit="1", min=2.0, max=200.0, description="nutation periods simulated"
    )


def _nutation(p: NutationParams) -> theory.Nutation:
    return theory.nutation(
        _i1(p), p.inertia_axial, p.mass, p.g, p.arm, p.spin, p.tilt, p.tilt_rate, p.precession_rate
    )


def _nutation_fastest(p: NutationParams) -> float:
    """W: the spin plus the fastest of the nutation frequency and the precession."""
    n = _nutation(p)
    return abs(p.spin) + max(
        2 * math.pi / n.period, abs(n.mean_precession_rate), abs(p.precession_rate)
    )


#: the released top's measured constant over the rate estimate: a slender top below its
#: sleeping spin released near the vertical (I3 = 0.00114, g = 12.3, tilt 0.11: it
#: lingers near the unstable upright each cycle) erred by 6.3x (theta_min, the mean
#: precession) the SAFETY-less estimate, past SAFETY = 5; 2 over SAFETY covers it
RELEASED_TOP_FACTOR = 2.0


def _nutation_tolerance(p: NutationParams, dt: float) -> float:
    return RELEASED_TOP_FACTOR * rk4_rate_tolerance(
        _nutation_fastest(p), dt, _i1(p) / p.inertia_axial
    )


def _nutation_ratio(p: NutationParams) -> float:
    """Predicted mean precession over the gyroscopic approximation: carries the mean
    rate's relative error into the approximation's error."""
    return abs(
        _nutation(p).mean_precession_rate
        / theory.gyroscopic_precession(p.inertia_axial, p.mass, p.g, p.arm, p.spin)
    )


def _bounds_tolerance(p: NutationParams, dt: float) -> float:
    """The rate tolerance times the nutation's width theta_max - theta_min (its relative
    error), plus the floor."""
    n = _nutation(p)
    return _nutation_tolerance(p, dt) * max(n.theta_max - n.theta_min, 1e-3)


def _tilt_sensitivity(p: NutationParams) -> tuple[float, float]:
    """|d ln T / d theta0| and |d ln (mean phi') / d theta0| (1/rad), by central
    differences of the closed form.

    RK4's error moves the nutation's bounds a little each cycle (by up to the bounds'
    tolerance); the period and the mean precession follow them with these slopes. For a
    fast top they are small; for a top below the sleeping spin released near the vertical
    they are large (the top lingers near the unstable upright position for a time that
    goes as ln(1/theta_min)): measured 25x the plain rate estimate at theta0 = 0.11 rad.
    """
    step = 1e-6
    up, down = (
        theory.nutation(
            _i1(p),
            p.inertia_axial,
            p.mass,
            p.g,
            p.arm,
            p.spin,
            p.tilt + s,
            p.tilt_rate,
            p.precession_rate,
        )
        for s in (step, -step)
    )
    period = abs(math.log(up.period / down.period)) / (2 * step)
    rate = abs(math.log(abs(up.mean_precession_rate / down.mean_precession_rate))) / (2 * step)
    return period, rate


def _period_tolerance(p: NutationParams, dt: float) -> float:
    """The rate tolerance plus the period's sensitivity to the bounds times twice their
    tolerance: the bounds' error is a mean over the run, and it grows linearly with time
    (measured), so by the run's end it is up to twice that."""
    return _nutation_tolerance(p, dt) + 2 * _tilt_sensitivity(p)[0] * _bounds_tolerance(p, dt)


def _mean_rate_tolerance(p: NutationParams, dt: float) -> float:
    """As the period's, with the mean precession's sensitivity."""
    return _nutation_tolerance(p, dt) + 2 * _tilt_sensitivity(p)[1] * _bounds_tolerance(p, dt)


@register
class HeavyTopNutation(System):
    name = "heavy_top_nutation"
    title = "Heavy top released: nutation bounds, period and mean precession"
    section = "7.13"
    tags = ("rigid body", "core", "conservative", "top")
    model_file = "top/top.xml"
    Params = NutationParams
    named_elements = _TOP_ELEMENTS
    overlays = _top_overlays(ghost=False)
    notes = (
        "Released at theta0 with theta0', phi0' and spin w3, the axis nods between the "
        "roots u1 <= u2 of the cubic f(u) = (1-u^2)(alpha - beta u) - (b - a u)^2, "
        "u = cos(theta), with period 4 K(m)/sqrt(beta (u3 - u1)), and drifts in azimuth "
        "at a mean rate found by quadrature. The gyroscopic approximation m g l/(I3 w3) "
        "is shown beside it: for the default top (w3 = 100 rad/s, released from rest "
        "at 30 deg) the mean rate is 4.5 % above it, and the gap closes as 1/w3^2 "
        "(I1 m g l/(I3 w3)^2 relative). A top below its sleeping spin released near the "
        "vertical lingers near the unstable upright position each cycle: its period "
        "and mean rate depend steeply on the nutation bound, which carries RK4's error "
        "(25x the plain estimate at theta0 = 0.11 rad, I1/I3 = 11); their tolerances "
        "include that slope, d ln T/d theta0 of the closed form. The mean rate is in "
        "closed form too (complete elliptic integrals of the third kind). "
        "Convergence: the mean precession rate's error "
        "falls as h^4 (the period's too, reaching it from h^4.5 at the largest step)."
    )
    quantities = (
        Quantity(
            "theta_min",
            "rad",
            "least tilt (peak-refined)",
            "absolute",
            _bounds_tolerance,
            "rate tolerance times the nutation width",
        ),
        Quantity(
            "theta_max",
            "rad",
            "largest tilt (peak-refined)",
            "absolute",
            _bounds_tolerance,
            "rate tolerance times the nutation width",
        ),
        Quantity(
            "nutation_period",
            "s",
            "period of $\\theta(t)$, upward crossings of its mid-level",
            "relative",
            _period_tolerance,
            "RK4 rate error $2 \\cdot 5 \\max(1, I_1/I_3) (W h)^4/120$ (2: the released top's "
            "measured constant), $W = |\\omega_3|$ + nutation frequency, "
            "plus $|d\\ln T/d\\theta_0|$ times the bounds' tolerance",
        ),
        Quantity(
            "mean_precession_rate",
            "rad/s",
            "$\\varphi$ advance over whole nutation periods",
            "relative",
            _mean_rate_tolerance,
            "as the nutation period, with the mean rate's sensitivity to the bounds",
        ),
        Quantity(
            "gyroscopic_error",
            "1",
            "mean precession / (m g l/(I3 w3)) - 1",
            "absolute",
            lambda p, dt: _mean_rate_tolerance(p, dt) * _nutation_ratio(p),
            "the mean rate's relative tolerance, times the predicted ratio mean / approximation",
            presented=lambda p, rate: rate / _gyroscopic_rate(p) - 1,
        ),
        *_drift_quantities(_nutation_tolerance),
    )
    # the mean precession rate, not the period: the period's error is still pre-asymptotic
    # at the largest step (h^4.5 there), the rate's ratios are 15.5, 15.8, 15.9
    convergence = Convergence(
        "mean_precession_rate", factors=(4.0, 2.0, 1.0, 0.5), expected_order=4.0
    )
    #: the report's sweep: the gyroscopic approximation's error closing as 1/w3^2
    report_sweep = ("spin", 50.0, 400.0, 8)

    def check(self, p: NutationParams) -> None:
        _check_body(p)
        n = _nutation(p)
        if n.theta_min < 0.02 or n.theta_max > math.pi - 0.02:
            raise InputError(
                f"the axis would pass within 0.02 rad of the vertical (theta from "
                f"{n.theta_min:.4g} to {n.theta_max:.4g} rad), where the precession angle "
                "is undefined; use sleeping_top for an upright top, or change tilt, "
                "tilt_rate or precession_rate"
            )

    def edit(self, spec: mujoco.MjSpec, p: NutationParams) -> None:
        _edit_top(spec, p)

    def timestep(self, p: NutationParams) -> float:
        return DEFAULT_WH / _nutation_fastest(p)

    def duration(self, p: NutationParams) -> float:
        return p.nutations * _nutation(p).period

    def initial_states(self, data: mujoco.MjData, p: NutationParams) -> Iterator[None]:
        _start(data, "tip", p.tilt, p.tilt_rate, p.precession_rate, p.spin)
        yield

    def measure(self, trajectories: list[Trajectory], p: NutationParams) -> dict[str, float]:
        body = model_top(trajectories[0])
        s = top_signals(trajectories[0], *body)
        _, highs = extrema(s.time, s.tilt, kind="max")
        _, lows = extrema(s.time, s.tilt, kind="min")
        if p.tilt_rate == 0.0 and p.precession_rate == 0.0:
            lows = np.append(lows, s.tilt[0])  # released from rest at a turning point
        mid = 0.5 * (np.mean(highs) + np.mean(lows))
        ups = measure.crossings(s.time, s.tilt, s.tilt_rate, level=mid, direction=+1)
        phi = hermite_at(s.time, s.azimuth, s.azimuth_rate, ups[[0, -1]])
        mean_rate = float((phi[1] - phi[0]) / (ups[-1] - ups[0]))
        scale = initial_momentum(trajectories[0], body[0], body[1])
        return {
            "theta_min": float(np.mean(lows)),
            "theta_max": float(np.mean(highs)),
            "nutation_period": measure.period(ups),
            "mean_precession_rate": mean_rate,
            "gyroscopic_error": mean_rate,  # presented as mean / approximation - 1
            **invariant_drifts(s, 0.5 * p.inertia_axial * p.spin**2, scale),
        }

    def exact_tilt(self, p: NutationParams, t: np.ndarray) -> np.ndarray:
        """theta(t) from the Jacobi-function solution of the cubic (analytic.top)."""
        n = _nutation(p)
        return theory.tilt_history(n, t, theory.time_since_least_tilt(n, p.tilt, p.tilt_rate))

    def time_history(self, trajectories: list[Trajectory], p: NutationParams) -> dict:
        """The tilt, simulated (framezaxis) and exact, over the run."""
        s = top_signals(trajectories[0], _i1(p), p.inertia_axial, p.mass, p.g, p.arm)
        return {
            "tilt theta": {
                "time": s.time,
                "simulated": s.tilt,
                "predicted": self.exact_tilt(p, s.time),
                "unit": "rad",
            }
        }

    def predict(self, p: NutationParams) -> dict[str, float]:
        n = _nutation(p)
        return {
            "theta_min": n.theta_min,
            "theta_max": n.theta_max,
            "nutation_period": n.period,
            "mean_precession_rate": n.mean_precession_rate,
            "gyroscopic_error": n.mean_precession_rate / _gyroscopic_rate(p) - 1,
            "energy_drift": 0.0,
            "vertical_momentum_drift": 0.0,
            "axial_momentum_drift": 0.0,
        }


# ---- sleeping top ------------------------------------------------------------------------


@dataclass(frozen=True)
class SleepingParams(TopBody):
    tilt: float = state_param(
        0.005,
        unit="rad",
        min=1e-4,
        max=0.05,
        description="$\\theta_0$, the small tilt the upright tops of the two single cases are "
        "released at ($\\theta'_0 = \\varphi'_0 = 0$)",
    )
    sweep_low: float = state_param(
        2.0,
        unit="1",
        min=0.1,
        max=100.0,
        description="lowest spin of the sweep, in units of the top's own rate sqrt(m g l/I3)",
    )
    sweep_high: float = state_param(
        5.0,
        unit="1",
        min=0.2,
        max=200.0,
        description="highest spin of the sweep, in units of sqrt(m g l/I3)",
    )
    sweep_points: float = state_param(
        12.0,
        unit="1",
        min=4.0,
        max=200.0,
        description="spins in the sweep",
        integer=True,
    )
    above_ratio: float = state_param(
        1.02,
        unit="1",
        min=1.001,
        max=1.5,
        description="spin over the threshold of the case just above",
    )
    below_ratio: float = state_param(
        0.95,
        unit="1",
        min=0.5,
        max=0.999,
        description="spin over the threshold of the case just below",
    )


#: release tilt (rad) of the threshold's sweep: small, so that the motion is linear over
#: the fit (it keeps tilts under LINEAR_TILT: nonlinear terms ~ 4e-4 of the linear ones)
THRESHOLD_TILT = 1e-3
#: the fit of the linear equation uses the samples before the tilt first reaches this
LINEAR_TILT = 0.02
#: the threshold's refinement: rounds of batched runs inside the bracket (labs.engine.threshold);
#: four rounds bring the bracket (1.3e-3 of the threshold after three) under the fit's bias
REFINE_ROUNDS = 4
REFINE_POINTS = 3


def _sleeping_threshold(p: TopBody) -> float:
    return theory.sleeping_threshold_spin(_i1(p), p.inertia_axial, p.mass, p.g, p.arm)


def _sweep_spins(p: SleepingParams) -> np.ndarray:
    """The sweep's spins [rad/s], from the parameters alone: in units of sqrt(m g l/I3),
    the spin whose kinetic energy I3 w^2 is m g l (no closed form of the threshold)."""
    scale = math.sqrt(p.mass * p.g * p.arm / p.inertia_axial)
    return scale * np.linspace(p.sweep_low, p.sweep_high, int(p.sweep_points))


def _sleeping_spins(p: SleepingParams) -> np.ndarray:
    """The sweep's spins, then the case just above and the case just below."""
    threshold = _sleeping_threshold(p)
    return np.append(_sweep_spins(p), [p.above_ratio * threshold, p.below_ratio * threshold])


def _refined_bracket_width(p: SleepingParams) -> float:
    """Width [rad/s] of the bracket the refinement leaves: a sweep step / 4^4."""
    spins = _sweep_spins(p)
    return float(spins[1] - spins[0]) / (REFINE_POINTS + 1) ** REFINE_ROUNDS


def _fitted_discriminant(traj: Trajectory) -> float:
    """Re(a^2 + 4 b) [1/s^2] of the linear equation xi'' = a xi' + b xi fitted to a run.

    xi = e3_x + i e3_y is the axis's horizontal part (theta e^{i phi} for a small tilt);
    near the vertical the top obeys I1 xi'' - i I3 w3 xi' - m g l xi = 0, whose roots are
    real-parted (the top falls) when the discriminant a^2 + 4 b > 0 and imaginary (it
    nutates, bounded) when it is negative. xi' is exact (e3' = w x e3 from the sensors),
    xi'' its central difference; the complex least squares runs over the samples before
    the tilt first reaches :data:`LINEAR_TILT`. Nothing but the trajectory enters.
    """
    e3 = traj.sensor("axis3")
    rate = np.cross(traj.sensor("omega_world"), e3)
    xi = e3[:, 0] + 1j * e3[:, 1]
    xi_rate = rate[:, 0] + 1j * rate[:, 1]
    large = np.flatnonzero(np.abs(xi) >= LINEAR_TILT)
    end = int(large[0]) if large.size else xi.size
    if end < 20:
        raise ValueError(f"the tilt reached {LINEAR_TILT} rad within {end} samples")
    h = traj.timestep
    second = (xi_rate[2:end] - xi_rate[: end - 2]) / (2 * h)
    design = np.stack([xi_rate[1 : end - 1], xi[1 : end - 1]], axis=1)
    (a, b), *_ = np.linalg.lstsq(design, second, rcond=None)
    return float((a * a + 4 * b).real)


def _threshold_tolerance(p: SleepingParams, dt: float) -> float:
    """Relative: the refined bracket's width (the sign change lies inside it), plus RK4's
    rate tolerance and the fit's own bias: the central difference of xi' ((w h)^2/6
    relative on the coefficients, w = I3 w_c/I1 the nutation rate at the threshold) and
    the nonlinear terms at LINEAR_TILT^2 = 4e-4 (measured: 6.7e-5 in all at the
    defaults)."""
    nutation = p.inertia_axial * _sleeping_threshold(p) / _i1(p)
    difference = (nutation * dt) ** 2 / 6
    return (
        _refined_bracket_width(p) / _sleeping_threshold(p)
        + _sleeping_tolerance(p, dt)
        + difference
        + LINEAR_TILT**2
    )


def _sleeping_max_tilt(p: SleepingParams, spin: float) -> float:
    return theory.sleeping_top_max_tilt(_i1(p), p.inertia_axial, p.mass, p.g, p.arm, spin, p.tilt)


def _sleeping_fastest(p: SleepingParams) -> float:
    """W = fastest spin + its nutation frequency I3 w3 / I1."""
    spin = float(np.max(_sleeping_spins(p)))
    return spin * (1 + p.inertia_axial / _i1(p))


def _sleeping_tolerance(p: SleepingParams, dt: float) -> float:
    return rk4_rate_tolerance(_sleeping_fastest(p), dt, _i1(p) / p.inertia_axial)


def _sleeping_tilt_tolerance(p: SleepingParams, dt: float, ratio: float) -> float:
    """Relative tolerance of the largest tilt at spin ratio r = w3 / w3_c.

    Near the threshold the turning point x_max = 1 - cos(theta_max) solves
    x^2 + 2 (r^2 - 1) x - 2 r^2 x0 = 0, so a relative error e in the effective r^2 (RK4's
    rate error) moves ln(theta_max) by |d ln theta / d ln r^2| e = (r^2 / 2) |x_r2| / x.
    That sensitivity (by finite differences of the closed form), times the rate tolerance.
    """
    spin = ratio * _sleeping_threshold(p)
    step = 1e-6
    up, down = (_sleeping_max_tilt(p, spin * math.sqrt(1 + s)) for s in (step, -step))
    sensitivity = abs(math.log(up) - math.log(down)) / (2 * step)
    return max(1.0, sensitivity) * _sleeping_tolerance(p, dt)


@register
class SleepingTop(System):
    name = "sleeping_top"
    title = "Sleeping top: the stability threshold (I3 w3)^2 = 4 I1 m g l"
    section = "7.13"
    tags = ("rigid body", "core", "conservative", "top", "stability", "sweep")
    model_file = "top/top.xml"
    Params = SleepingParams
    named_elements = _TOP_ELEMENTS
    overlays = _top_overlays(ghost=False)
    notes = (
        "An upright top released at a small tilt theta0 stays up when "
        "(I3 w3)^2 > 4 I1 m g l (I1 about the tip) and falls when below. Exactly, the "
        "largest tilt solves x^2 + 2 (r^2 - 1) x - 2 r^2 x0 = 0 (x = 1 - cos theta, r "
        "the spin over the threshold): above the threshold x_max ~ x0 r^2/(r^2 - 1), "
        "below it x_max -> 2 (1 - r^2) whatever theta0. The threshold is measured from "
        "the simulation alone: one batched run sweeps spins built from the parameters "
        "(2 to 5 times sqrt(m g l/I3), 12 spins), each top released at 1e-3 rad; to each "
        "run the linear equation xi'' = a xi' + b xi (xi = e3_x + i e3_y) is fitted, and "
        "the sign of its discriminant a^2 + 4 b says whether the top falls (> 0) or "
        "nutates (< 0). The sign change is bracketed on the sweep, refined by 4 rounds "
        "of 3 batched runs (the bracket 256x narrower, 0.015 rad/s) and closed by a "
        "secant: 44.2915 rad/s at the defaults against the closed form's 44.2945 "
        "(6.7e-5 below: the fit's finite-difference and nonlinear bias). Two single "
        "tops just above and below the threshold (released at theta0) check the largest "
        "tilt against the exact turning point. Close to the threshold the largest tilt is "
        "sensitive to the spin (d ln theta_max / d ln r^2 = 12 at r = 1.02, going as "
        "1/(2 (r^2 - 1))), and so to RK4's error: the tolerance carries that factor. "
        "Convergence: the largest tilt just above the threshold converges as h^4."
    )
    quantities = (
        Quantity(
            "threshold_spin",
            "rad/s",
            "spin where the discriminant of the linear equation fitted to the simulated "
            "axis changes sign (falls below, nutates above): bracketed on the sweep, "
            "refined by batched bisection, closed by a secant",
            "relative",
            _threshold_tolerance,
            "the refined bracket's width (the sweep's step $/4^4$) plus RK4's rate "
            "tolerance and the fit's bias ($(W h)^2/6$ from the central difference, "
            "LINEAR_TILT$^2$ from the nonlinear terms)",
        ),
        Quantity(
            "max_tilt_above",
            "rad",
            "largest tilt at the spin just above the threshold",
            "relative",
            lambda p, dt: _sleeping_tilt_tolerance(p, dt, p.above_ratio),
            "rate tolerance times the sensitivity $d\\ln\\theta_{max}/d\\ln r^2$ of the "
            "exact turning point",
        ),
        Quantity(
            "max_tilt_below",
            "rad",
            "largest tilt at the spin just below the threshold",
            "relative",
            lambda p, dt: _sleeping_tilt_tolerance(p, dt, p.below_ratio),
            "as above",
        ),
        *_drift_quantities(_sleeping_tolerance),
    )
    convergence = Convergence("max_tilt_above", factors=(4.0, 2.0, 1.0, 0.5), expected_order=4.0)

    def check(self, p: SleepingParams) -> None:
        _check_body(p)
        if p.sweep_high <= p.sweep_low:
            raise InputError(
                f"sweep_high = {p.sweep_high:g} must exceed sweep_low = {p.sweep_low:g}"
            )

    def edit(self, spec: mujoco.MjSpec, p: SleepingParams) -> None:
        _edit_top(spec, p)

    def timestep(self, p: SleepingParams) -> float:
        return DEFAULT_WH / _sleeping_fastest(p)

    def duration(self, p: SleepingParams) -> float:
        """1.1 times the longest a case needs: a top of the sweep until its tilt reaches
        LINEAR_TILT (the fit's window) or half a nutation period, whichever is first; the
        two single cases until their largest tilt (half a nutation period), found by
        quadrature of dt = du / sqrt(f(u))."""
        needed = []
        n = int(p.sweep_points)
        for k, spin in enumerate(_sleeping_spins(p)):
            tilt = THRESHOLD_TILT if k < n else p.tilt
            nutation = theory.nutation(
                _i1(p),
                p.inertia_axial,
                p.mass,
                p.g,
                p.arm,
                float(spin),
                tilt,
                with_precession=False,
            )
            if k < n and nutation.theta_max > LINEAR_TILT:
                needed.append(theory.time_to_tilt(nutation, LINEAR_TILT))
            else:
                needed.append(nutation.period / 2)
        return 1.1 * max(needed)

    def initial_states(self, data: mujoco.MjData, p: SleepingParams) -> Iterator[None]:
        n = int(p.sweep_points)
        for k, spin in enumerate(_sleeping_spins(p)):
            _start(data, "tip", THRESHOLD_TILT if k < n else p.tilt, 0.0, 0.0, float(spin))
            yield

    def threshold(self, p: SleepingParams, trajectories: list[Trajectory]) -> Threshold:
        """The simulated threshold from the sweep's runs (labs.engine.threshold)."""
        return refine_threshold(
            _sweep_spins(p),
            trajectories[: int(p.sweep_points)],
            _fitted_discriminant,
            rounds=REFINE_ROUNDS,
            points=REFINE_POINTS,
            name="the spin",
        )

    def measure(self, trajectories: list[Trajectory], p: SleepingParams) -> dict[str, float]:
        spins = _sleeping_spins(p)
        n = int(p.sweep_points)
        signals = [top_signals(tr, *model_top(tr)) for tr in trajectories]
        peaks = [float(np.mean(extrema(s.time, s.tilt)[1])) for s in signals[n:]]
        drifts = [
            invariant_drifts(s, 0.5 * p.inertia_axial * w**2, p.inertia_axial * w)
            for s, w in zip(signals, spins, strict=True)
        ]
        return {
            "threshold_spin": self.threshold(p, trajectories).value,
            "max_tilt_above": peaks[0],
            "max_tilt_below": peaks[1],
            **{key: max(d[key] for d in drifts) for key in drifts[0]},
        }

    def predict(self, p: SleepingParams) -> dict[str, float]:
        threshold = _sleeping_threshold(p)
        return {
            "threshold_spin": threshold,
            "max_tilt_above": _sleeping_max_tilt(p, p.above_ratio * threshold),
            "max_tilt_below": _sleeping_max_tilt(p, p.below_ratio * threshold),
            "energy_drift": 0.0,
            "vertical_momentum_drift": 0.0,
            "axial_momentum_drift": 0.0,
        }


# ---- gyroscope ---------------------------------------------------------------------------


@dataclass(frozen=True)
class GyroscopeParams:
    wheel_mass: float = param(0.5, unit="kg", min=0.01, max=50.0, description="wheel mass m")
    wheel_radius: float = param(0.05, unit="m", min=0.005, max=1.0, description="wheel radius r")
    wheel_thickness: float = param(
        0.01, unit="m", min=0.001, max=0.5, description="wheel thickness t"
    )
    arm: float = param(
        0.1, unit="m", min=0.01, max=2.0, description="l, pivot to wheel centre along the axle"
    )
    spin: float = state_param(
        200.0,
        unit="rad/s",
        min=1.0,
        max=3000.0,
        description="w3, the wheel's spin component along the axle",
    )
    elevation: float = state_param(
        0.3,
        unit="rad",
        min=-1.2,
        max=1.2,
        description="axle elevation above the horizontal of the second and third cases",
    )
    low_spin: float = state_param(
        100.0,
        unit="rad/s",
        min=1.0,
        max=3000.0,
        description="the third case's spin, where the approximation fails",
    )
    g: float = param(9.81, unit="m/s^2", min=0.1, max=100.0, description="gravity g")
    periods: float = state_param(
        1.0,
        unit="1",
        min=0.5,
        max=20.0,
        description="precession periods simulated (of the slowest case)",
    )


def _gyro_inertias(p: GyroscopeParams) -> tuple[float, float]:
    """(I1 about the pivot, I3) of the wheel: solid-cylinder formulas plus m l^2."""
    i1_cm, i3 = theory.disk_inertias(p.wheel_mass, p.wheel_radius, p.wheel_thickness)
    return theory.pivot_inertia(i1_cm, p.wheel_mass, p.arm), i3


def _gyro_cases(p: GyroscopeParams) -> list[tuple[float, float]]:
    """(tilt from the upward vertical, spin): horizontal at the spin; elevated at the spin;
    elevated at the low spin."""
    tilt = math.pi / 2 - p.elevation
    return [(math.pi / 2, p.spin), (tilt, p.spin), (tilt, p.low_spin)]


def _gyro_rates(p: GyroscopeParams) -> list[float]:
    """The exact slow steady-precession rate of each case."""
    i1, i3 = _gyro_inertias(p)
    return [
        theory.steady_precession_rates(i1, i3, p.wheel_mass, p.g, p.arm, tilt, spin)[0]
        for tilt, spin in _gyro_cases(p)
    ]


def _gyro_approx(p: GyroscopeParams, spin: float) -> float:
    return theory.gyroscopic_precession(_gyro_inertias(p)[1], p.wheel_mass, p.g, p.arm, spin)


def _gyro_ratio(p: GyroscopeParams, case: int) -> float:
    """The exact slow root of a case over the gyroscopic approximation at its spin."""
    return abs(_gyro_rates(p)[case] / _gyro_approx(p, _gyro_cases(p)[case][1]))


def _gyro_tolerance(p: GyroscopeParams, dt: float) -> float:
    """The rate tolerance at W = the fastest spin plus its precession."""
    fastest = max(
        spin + abs(rate) for (_, spin), rate in zip(_gyro_cases(p), _gyro_rates(p), strict=True)
    )
    i1, i3 = _gyro_inertias(p)
    return rk4_rate_tolerance(fastest, dt, i1 / i3)


@register
class Gyroscope(System):
    name = "gyroscope"
    title = "Gyroscope on a pivot: precession rate against torque over spin momentum"
    section = "7.13"
    tags = ("rigid body", "core", "conservative", "top", "gyroscope")
    model_file = "top/gyroscope.xml"
    Params = GyroscopeParams
    named_elements = (
        "gyro",
        "pivot",
        "axle",
        "wheel",
        "spin_marker",
        "post",
        "axle_end",
        "omega_body",
        "omega_world",
        "axis1",
        "axis2",
        "axis3",
    )
    overlays = (
        Trail(
            "axle_end",
            name="axle_trail",
            role="marker",
            description="the path of the axle's end: the precession circle",
        ),
        Vector(
            "angular_momentum",
            at="pivot",
            kind="angular_momentum",
            body="gyro",
            scale=lambda p: 0.1 / (_gyro_inertias(p)[1] * p.spin),
            unit="kg m^2/s",
            description="H about the pivot; the spin momentum I3 w3 draws 0.1 m",
        ),
        Vector(
            "gravity_torque",
            at="pivot",
            kind="gravity_torque",
            body="gyro",
            scale=lambda p: 0.1 / (p.wheel_mass * p.g * p.arm),
            unit="N m",
            description="the moment of gravity about the pivot, horizontal and "
            "perpendicular to the axle: it turns H; m g l draws 0.1 m",
        ),
        Ghost(
            "exact_ghost",
            qpos="analytic_qpos",
            role="marker",
            opacity=0.3,
            description="the first case's exact steady precession (horizontal axle)",
        ),
    )
    notes = (
        "A spinning wheel on an axle whose end rests on a pivot precesses at "
        "Omega = m g l/(I3 w3): the gravity moment m g l sin(theta) turning the spin "
        "momentum I3 w3. Three cases in one batched run, each started on the exact slow "
        "steady precession: the horizontal axle, where the approximation is exact "
        "(cos theta = 0 removes the I1 Omega^2 cos theta term); the axle raised by the "
        "elevation at the same spin, where the approximation is low by about "
        "I1 m g l sin(e)/(I3 w3)^2 (5.5 % at 200 rad/s and 0.3 rad); and the raised axle "
        "at a low spin, where the error grows (37 % at 100 rad/s) until, below "
        "sqrt(4 I1 m g l sin e)/I3 (89 rad/s), no steady precession exists at "
        "all (refused). The wheel's inertia is MuJoCo's, computed from the cylinder "
        "geom; the prediction uses the solid-cylinder formulas. Convergence: the raised "
        "axle's precession rate converges as h^4."
    )
    quantities = (
        Quantity(
            "precession_horizontal",
            "rad/s",
            "precession of the horizontal axle, against m g l/(I3 w3)",
            "relative",
            _gyro_tolerance,
            "RK4 rate error $5 \\max(1, I_1/I_3) (W h)^4/120$, $W$ = spin + precession",
        ),
        Quantity(
            "precession_elevated",
            "rad/s",
            "precession of the raised axle, against the exact slow root",
            "relative",
            _gyro_tolerance,
            "as above",
        ),
        Quantity(
            "approximation_error",
            "1",
            "measured precession / (m g l/(I3 w3)) - 1, raised axle",
            "absolute",
            lambda p, dt: _gyro_tolerance(p, dt) * _gyro_ratio(p, 1),
            "the rate's relative tolerance times the predicted ratio exact / "
            "approximation (up to 2, at the least spin)",
        ),
        Quantity(
            "approximation_error_low_spin",
            "1",
            "the same at the low spin",
            "absolute",
            lambda p, dt: _gyro_tolerance(p, dt) * _gyro_ratio(p, 2),
            "as above",
        ),
        Quantity(
            "axial_inertia",
            "kg m^2",
            "MuJoCo's compiled I3 of the wheel",
            "relative",
            8 * EPS,
            f"{BOUND} compiler arithmetic on a cylinder, a few float64 operations: "
            "$8 \\epsilon$ (measured exact)",
        ),
        *_drift_quantities(_gyro_tolerance),
    )
    convergence = Convergence(
        "precession_elevated", factors=(4.0, 2.0, 1.0, 0.5), expected_order=4.0
    )
    #: the report's sweep: where the approximation fails, down to near the least spin
    report_sweep = ("low_spin", 95.0, 400.0, 8)

    def check(self, p: GyroscopeParams) -> None:
        if p.wheel_thickness > 2 * p.wheel_radius:
            raise InputError(
                f"wheel_thickness = {p.wheel_thickness:g} m exceeds the wheel's "
                f"diameter {2 * p.wheel_radius:g} m: that is a drum, not a wheel"
            )
        if p.arm < p.wheel_thickness:
            raise InputError(
                f"arm = {p.arm:g} m must exceed wheel_thickness = "
                f"{p.wheel_thickness:g} m (the wheel would overlap the pivot)"
            )
        i1, i3 = _gyro_inertias(p)
        tilt = math.pi / 2 - p.elevation
        least = theory.minimum_spin_for_steady_precession(i1, i3, p.wheel_mass, p.g, p.arm, tilt)
        for name, spin in (("spin", p.spin), ("low_spin", p.low_spin)):
            if spin < least:
                raise InputError(
                    f"{name} = {spin:g} rad/s is too low for any steady precession at "
                    f"elevation = {p.elevation:g} rad: it needs (I3 w3)^2 >= "
                    f"4 I1 m g l sin(elevation), {name} >= {least:.6g} rad/s"
                )

    def edit(self, spec: mujoco.MjSpec, p: GyroscopeParams) -> None:
        spec.option.gravity = [0.0, 0.0, -p.g]
        wheel = spec.geom("wheel")
        wheel.size = [p.wheel_radius, p.wheel_thickness / 2, 0.0]
        wheel.pos = [0.0, 0.0, p.arm]
        wheel.mass = p.wheel_mass
        spec.geom("axle").fromto = [0.0, 0.0, 0.0, 0.0, 0.0, p.arm * 1.3]
        spec.geom("spin_marker").pos = [
            0.7 * p.wheel_radius,
            0.0,
            p.arm + p.wheel_thickness / 2 + 0.0006,
        ]

    def timestep(self, p: GyroscopeParams) -> float:
        fastest = max(
            spin + abs(rate) for (_, spin), rate in zip(_gyro_cases(p), _gyro_rates(p), strict=True)
        )
        return DEFAULT_WH / fastest

    def duration(self, p: GyroscopeParams) -> float:
        return p.periods * 2 * math.pi / min(abs(r) for r in _gyro_rates(p))

    def initial_states(self, data: mujoco.MjData, p: GyroscopeParams) -> Iterator[None]:
        for (tilt, spin), rate in zip(_gyro_cases(p), _gyro_rates(p), strict=True):
            _start(data, "pivot", tilt, 0.0, rate, spin)
            yield

    def measure(self, trajectories: list[Trajectory], p: GyroscopeParams) -> dict[str, float]:
        rates, drifts = [], []
        for traj, (_, spin) in zip(trajectories, _gyro_cases(p), strict=True):
            body = model_top(traj, "gyro")
            s = top_signals(traj, *body)
            rates.append(measure.rate(s.time, s.azimuth))
            drifts.append(
                invariant_drifts(s, 0.5 * body[1] * spin**2, initial_momentum(traj, *body[:2]))
            )
        model = trajectories[0].model
        return {
            "precession_horizontal": rates[0],
            "precession_elevated": rates[1],
            "approximation_error": rates[1] / _gyro_approx(p, p.spin) - 1,
            "approximation_error_low_spin": rates[2] / _gyro_approx(p, p.low_spin) - 1,
            "axial_inertia": float(model.body("gyro").inertia[2]),
            **{key: max(d[key] for d in drifts) for key in drifts[0]},
        }

    def analytic_qpos(self, p: GyroscopeParams, t: np.ndarray) -> np.ndarray:
        """The first case's exact steady precession (horizontal axle) as the pivot's
        quaternion, (n, 4): Rz(Omega t) Rx(pi/2) Rz(w3 t)."""
        t = np.asarray(t, dtype=float)
        rate = _gyro_rates(p)[0]
        return theory.euler_quaternion(rate * t, math.pi / 2, p.spin * t)

    def predict(self, p: GyroscopeParams) -> dict[str, float]:
        rates = _gyro_rates(p)
        return {
            "precession_horizontal": _gyro_approx(p, p.spin),
            "precession_elevated": rates[1],
            "approximation_error": rates[1] / _gyro_approx(p, p.spin) - 1,
            "approximation_error_low_spin": rates[2] / _gyro_approx(p, p.low_spin) - 1,
            "axial_inertia": _gyro_inertias(p)[1],
            "energy_drift": 0.0,
            "vertical_momentum_drift": 0.0,
            "axial_momentum_drift": 0.0,
        }
