"""Torque-free rigid bodies: the symmetric body's two cones; the asymmetric body's stable
and unstable axes.

Housner & Hudson 7.12. The body sits on a ball joint at its centre of mass with gravity
off: no moment acts, and the motion is Euler's free motion (the joint only holds the
centre still, which a free body's centre of mass does anyway). Measurements come from the
MJCF sensors: the body-frame angular velocity (gyro), the world-frame one
(frameangvel) and the body axes in space (framexaxis/yaxis/zaxis).

Tolerances are derived from RK4's error at the step in use. For a rotation the error
comes from the change of w within a step, not from w itself (a spin about a principal
axis is integrated exactly by the ball joint's quaternion exponential); its relative size
per unit time goes as (W h)^4, W the fastest rate in the motion, with RK4's oscillator
constant 1/120 and the safety factor SAFETY = 5. On the symmetric body w turns in the
body at the body-cone rate lambda = (I3 - I1) w3 / I1, like a 2-D oscillator: the
body-cone rate, the body-cone angle and the energy follow RK4's oscillator error at
lambda exactly (measured 1.0 +- 0.05 of (lambda h)^4/120, N (lambda h)^6/144 and
N (lambda h)^6/72 of the transverse energy, at the defaults and at random points).
What is seen in space (the axis, H) carries the orientation's error, which has no such
clean model: it is graded against the fastest rate max(|H|/I1, lambda), 300-800x above
its error at the defaults, and past it on slender bodies over long runs.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

import mujoco
import numpy as np

from analytic import top as top_theory
from analytic import torque_free as theory
from labs.engine import measure
from labs.engine.errors import InputError
from labs.engine.extrema import extrema
from labs.engine.overlays import Ghost, Trail, Vector
from labs.engine.simulate import Trajectory
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import (
    FLOOR,
    SAFETY,
    default_steps,
    rk4_energy_drift,
    rk4_phase_error,
)


def state_param(default: float, **kwargs: object) -> object:
    """A parameter that never reaches the model (an initial condition, a run length):
    :func:`param` with ``state=True``, so points differing only in it share a model."""
    return param(default, state=True, **kwargs)  # type: ignore[arg-type]


def _ball_quaternion_about_y(angle: float) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation by ``angle`` about y."""
    return np.array([math.cos(angle / 2), 0.0, math.sin(angle / 2), 0.0])


def _ellipsoid_semi_axes(inertia: tuple[float, float, float], mass: float) -> list[float]:
    """Semi-axes of the uniform solid ellipsoid with these principal moments (7.4 table):
    I1 = m (b^2 + c^2)/5 etc., so a^2 = 5 (I2 + I3 - I1) / (2 m)  [m]; for the view."""
    i1, i2, i3 = inertia
    return [
        math.sqrt(max(5 * (j + k - i) / (2 * mass), 1e-8))
        for i, j, k in ((i1, i2, i3), (i2, i3, i1), (i3, i1, i2))
    ]


def _edit_inertia(spec: mujoco.MjSpec, inertia: tuple[float, float, float]) -> None:
    body = spec.body("body")
    body.inertia = list(inertia)
    spec.geom("shape").size = _ellipsoid_semi_axes(inertia, float(body.mass))


def _momentum_world(traj: Trajectory, inertia: np.ndarray) -> np.ndarray:
    """H in space (n, 3): sum_i I_i w_i e_i, e_i the body axes from the axis sensors."""
    w = traj.sensor("omega_body")
    axes = [traj.sensor(f"axis{i}") for i in (1, 2, 3)]
    return sum(inertia[i] * w[:, i : i + 1] * axes[i] for i in range(3))


def _invariant_drifts(traj: Trajectory, inertia: np.ndarray) -> tuple[float, float]:
    """(max |T - T0| / T0, max |H - H0| / |H0|): energy and momentum-vector drift."""
    w = traj.sensor("omega_body")
    energy = 0.5 * np.sum(inertia * w**2, axis=1)  # T = (I1 w1^2 + I2 w2^2 + I3 w3^2)/2
    momentum = _momentum_world(traj, inertia)
    return (
        measure.relative_drift(energy),
        float(np.max(np.linalg.norm(momentum - momentum[0], axis=1)) / np.linalg.norm(momentum[0])),
    )


def _angle_between(vectors: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """Angle (rad) between each row of ``vectors`` and ``direction``, by atan2 (accurate
    at small angles, where acos loses half the digits)."""
    unit = direction / np.linalg.norm(direction)
    along = vectors @ unit
    across = np.linalg.norm(np.cross(vectors, unit), axis=1)
    return np.arctan2(across, along)


# ---- symmetric body ----------------------------------------------------------------------


@dataclass(frozen=True)
class SymmetricParams:
    inertia_transverse: float = param(
        1.0e-3,
        unit="kg m^2",
        min=1e-5,
        max=10.0,
        description="I1 = I2, about a transverse axis through the centre of mass",
    )
    inertia_axial: float = param(
        1.6e-3,
        unit="kg m^2",
        min=1e-5,
        max=20.0,
        description="I3, about the symmetry axis (at most 2 I1)",
    )
    spin: float = state_param(
        10.0,
        unit="rad/s",
        min=0.1,
        max=500.0,
        description="w3, the angular velocity component along the symmetry axis",
    )
    transverse_rate: float = state_param(
        3.0, unit="rad/s", min=0.01, max=500.0, description="w_perp, the component across it"
    )
    periods: float = state_param(
        3.0, unit="1", min=1.0, max=50.0, description="body-cone periods simulated"
    )


def _symmetric_fastest(p: SymmetricParams) -> float:
    """The fastest rate of the motion: the space-cone rate |H|/I1 (for the default oblate
    body, 1.6 |w|) or the body-cone rate; w itself turns at the body-cone rate."""
    return max(
        theory.space_cone_rate(p.inertia_transverse, p.inertia_axial, p.spin, p.transverse_rate),
        abs(theory.body_cone_rate(p.inertia_transverse, p.inertia_axial, p.spin)),
    )


def _body_rate(p: SymmetricParams) -> float:
    """|lambda| = |I3 - I1|/I1 |w3|: the rate at which w turns in the body, the rate of
    the change RK4 integrates (the spin itself is exact, see the module docstring)."""
    return abs(theory.body_cone_rate(p.inertia_transverse, p.inertia_axial, p.spin))


def _symmetric_rate_tolerance(p: SymmetricParams, dt: float) -> float:
    """SAFETY (lambda h)^4 / 120: RK4's phase error on w's turning in the body."""
    return SAFETY * rk4_phase_error(_body_rate(p), dt) + FLOOR


def _space_tolerance(p: SymmetricParams, dt: float) -> float:
    """SAFETY max(1, I1/I3) (W h)^4 / 120 at W = max(|H|/I1, lambda), the fastest rate:
    what is seen in space (the axis, H) carries the integrated orientation's error, which
    turns at the space-cone rate |H|/I1 as well as at the body's lambda, and which grows
    with I1/I3 on a slender body, as on the top (labs/top.py, rk4_rate_tolerance: a given
    error of the spin's phase moves the slow transverse motion I1/I3 times as much;
    measured here 6.5x the I1/I3 = 1 estimate at I1/I3 = 25). At the defaults these
    quantities sit 300-800x under it."""
    ratio = max(1.0, p.inertia_transverse / p.inertia_axial)
    return SAFETY * ratio * rk4_phase_error(_symmetric_fastest(p), dt) + FLOOR


def _transverse_share(p: SymmetricParams) -> tuple[float, float]:
    """The transverse part's share of the kinetic energy, I1 w_perp^2 / (2 T), and
    sin(2 beta)/2 = w_perp w3 / |w|^2, beta the body-cone angle."""
    perp, axial = p.inertia_transverse * p.transverse_rate**2, p.inertia_axial * p.spin**2
    return perp / (perp + axial), p.transverse_rate * p.spin / (p.transverse_rate**2 + p.spin**2)


def _symmetric_energy_tolerance(p: SymmetricParams, dt: float) -> float:
    """SAFETY N (lambda h)^6 / 72 of the transverse part's energy: w_perp turns in the body
    like a 2-D oscillator at lambda, whose energy RK4 loses at (lambda h)^6/72 a step, and
    only that part of T oscillates (the spin w3 stays constant, I1 = I2)."""
    share, _ = _transverse_share(p)
    return SAFETY * share * rk4_energy_drift(_body_rate(p), dt, default_steps(p, dt)) + FLOOR


def _body_angle_tolerance(p: SymmetricParams, dt: float) -> float:
    """SAFETY x the body-cone angle's change as w_perp shrinks by N (lambda h)^6/144
    (RK4's amplitude loss): d beta = sin(2 beta)/2 dw_perp/w_perp, halved (the mean angle
    over the run moves by half the last one's change)."""
    _, half_sine = _transverse_share(p)
    loss = rk4_energy_drift(_body_rate(p), dt, default_steps(p, dt)) / 2
    return SAFETY * half_sine * loss / 2 + FLOOR


@register
class TorqueFreeSymmetric(System):
    name = "torque_free_symmetric"
    title = "Torque-free symmetric body: body cone and space cone"
    section = "7.12"
    tags = ("rigid body", "core", "conservative", "rotation")
    model_file = "torque_free/body.xml"
    Params = SymmetricParams
    named_elements = (
        "body",
        "ball",
        "shape",
        "axis_marker",
        "center",
        "axis_tip",
        "omega_body",
        "omega_world",
        "axis1",
        "axis2",
        "axis3",
    )
    overlays = (
        Trail(
            "axis_tip",
            name="axis_trail",
            role="marker",
            description="the symmetry axis's end: a circle about H (the space cone)",
        ),
        Vector(
            "angular_momentum",
            at="center",
            kind="angular_momentum",
            body="body",
            scale=lambda p: (
                0.1
                / theory.angular_momentum(
                    p.inertia_transverse, p.inertia_axial, p.spin, p.transverse_rate
                )
            ),
            unit="kg m^2/s",
            description="H, fixed in space; |H| draws 0.1 m",
        ),
        Vector(
            "angular_velocity",
            at="center",
            kind="angular_velocity",
            body="body",
            scale=lambda p: 0.1 / math.hypot(p.spin, p.transverse_rate),
            unit="rad/s",
            description="w, on the space cone about H; |w| draws 0.1 m",
        ),
        Ghost(
            "exact_ghost",
            qpos="analytic_qpos",
            role="marker",
            opacity=0.3,
            description="the exact free motion: Euler angles about H, phi' = |H|/I1",
        ),
    )
    notes = (
        "A symmetric body (I1 = I2) under no moment: seen from the body, w turns about "
        "the symmetry axis at (I3 - I1)/I1 w3 (the body cone); in space the symmetry "
        "axis and w turn about the fixed H at |H|/I1 (the space cone). The body cone "
        "half-angle is atan(w_perp/w3); the axis keeps the angle atan(I1 w_perp/(I3 "
        "w3)) to H; the space cone's half-angle is the difference. The body starts "
        "with H along +z. A near-spherical body (|I3 - I1| < 5 % of I1) is refused: its "
        "body cone rate is too small to measure relative to the motion. Convergence: "
        "RK4's rate errors fall as h^4 (observed in the study)."
    )
    quantities = (
        Quantity(
            "body_cone_rate",
            "rad/s",
            "rate of w about the symmetry axis, in the body (gyro sensor)",
            "relative",
            _symmetric_rate_tolerance,
            "RK4 frequency error $5 (\\lambda h)^4/120$ at the body-cone rate "
            "$\\lambda = (I_3 - I_1) \\omega_3/I_1$, the rate at which w changes in the "
            "body (a spin alone is integrated exactly)",
        ),
        Quantity(
            "space_cone_rate",
            "rad/s",
            "rate of the symmetry axis about H, in space (framezaxis sensor)",
            "relative",
            _space_tolerance,
            "RK4 frequency error $5 \\max(1, I_1/I_3) (W h)^4/120$ at "
            "$W = \\max(|H|/I_1, \\lambda)$: "
            "the axis in space carries the integrated orientation's error",
        ),
        Quantity(
            "body_cone_angle",
            "rad",
            "mean angle between w and the symmetry axis",
            "absolute",
            _body_angle_tolerance,
            "RK4's amplitude loss $N (\\lambda h)^6/144$ of $\\omega_\\perp$ moves the "
            "angle by $\\sin(2\\beta)/2$ of it, half of that on the mean, x SAFETY "
            "(a phase error does not change the angle)",
        ),
        Quantity(
            "space_cone_angle",
            "rad",
            "mean angle between w and H in space",
            "absolute",
            lambda p, dt: _space_tolerance(p, dt),
            "RK4 frequency error $5 (W h)^4/120$ at the fastest rate "
            "$W = \\max(|H|/I_1, \\lambda)$: H is computed from the integrated orientation",
        ),
        Quantity(
            "nutation_angle",
            "rad",
            "mean angle between the symmetry axis (framezaxis) and H",
            "absolute",
            lambda p, dt: _space_tolerance(p, dt),
            "as the space-cone angle",
        ),
        Quantity(
            "energy_drift",
            "1",
            "max |T - T0| / T0",
            "absolute",
            _symmetric_energy_tolerance,
            "RK4's energy loss $N (\\lambda h)^6/72$ on the transverse part "
            "$I_1 \\omega_\\perp^2/2$ (w turns in the body like a 2-D oscillator at "
            "$\\lambda$), over T0, x SAFETY",
        ),
        Quantity(
            "momentum_drift",
            "1",
            "max |H - H0| / |H0|, H in space",
            "absolute",
            lambda p, dt: _space_tolerance(p, dt),
            "H in space carries the integrated orientation's error: as the space-cone angle",
        ),
    )
    convergence = Convergence("body_cone_rate", factors=(4.0, 2.0, 1.0, 0.5), expected_order=4.0)
    #: the report's sweep: cone angles from a nearly pure spin to a wide wobble
    report_sweep = ("transverse_rate", 0.5, 10.0, 8)

    def check(self, p: SymmetricParams) -> None:
        if p.inertia_axial > 2 * p.inertia_transverse:
            raise InputError(
                f"inertia_axial = {p.inertia_axial:g} kg m^2 exceeds 2 "
                f"inertia_transverse = {2 * p.inertia_transverse:g}: no body has "
                "I3 > I1 + I2 (the triangle inequality of principal moments)"
            )
        if abs(p.inertia_axial - p.inertia_transverse) < 0.05 * p.inertia_transverse:
            raise InputError(
                f"inertia_axial = {p.inertia_axial:g} is within 5 % of "
                f"inertia_transverse = {p.inertia_transverse:g} kg m^2: a "
                "near-spherical body's body-cone rate is too small to measure"
            )

    def edit(self, spec: mujoco.MjSpec, p: SymmetricParams) -> None:
        _edit_inertia(spec, (p.inertia_transverse, p.inertia_transverse, p.inertia_axial))

    def timestep(self, p: SymmetricParams) -> float:
        # W h = 0.05: RK4 rate error 5 (0.05)^4/120 = 2.6e-7
        return 0.05 / _symmetric_fastest(p)

    def duration(self, p: SymmetricParams) -> float:
        slowest = min(
            abs(theory.body_cone_rate(p.inertia_transverse, p.inertia_axial, p.spin)),
            theory.space_cone_rate(
                p.inertia_transverse, p.inertia_axial, p.spin, p.transverse_rate
            ),
        )
        return p.periods * 2 * math.pi / slowest

    def initial_states(self, data: mujoco.MjData, p: SymmetricParams) -> Iterator[None]:
        # tilt the body about y by the nutation angle so that H points along +z
        theta = theory.nutation_angle(
            p.inertia_transverse, p.inertia_axial, p.spin, p.transverse_rate
        )
        data.joint("ball").qpos = _ball_quaternion_about_y(-theta)
        data.joint("ball").qvel = [p.transverse_rate, 0.0, p.spin]
        yield

    def measure(self, trajectories: list[Trajectory], p: SymmetricParams) -> dict[str, float]:
        traj = trajectories[0]
        inertia = np.array([p.inertia_transverse, p.inertia_transverse, p.inertia_axial])
        w_body = traj.sensor("omega_body")
        axis = traj.sensor("axis3")
        momentum = _momentum_world(traj, inertia)[0]
        energy_drift, momentum_drift = _invariant_drifts(traj, inertia)
        # the axis turns about H: its azimuth about H's direction (+z at the start)
        unit = momentum / np.linalg.norm(momentum)
        ref = np.cross(unit, [1.0, 0.0, 0.0] if abs(unit[0]) < 0.9 else [0.0, 1.0, 0.0])
        ref /= np.linalg.norm(ref)
        other = np.cross(unit, ref)
        return {
            "body_cone_rate": measure.rate(traj.time, np.arctan2(w_body[:, 1], w_body[:, 0])),
            "space_cone_rate": measure.rate(traj.time, np.arctan2(axis @ other, axis @ ref)),
            "body_cone_angle": float(np.mean(_angle_between(w_body, np.array([0, 0, 1.0])))),
            "space_cone_angle": float(
                np.mean(_angle_between(traj.sensor("omega_world"), momentum))
            ),
            "nutation_angle": float(np.mean(_angle_between(axis, momentum))),
            "energy_drift": energy_drift,
            "momentum_drift": momentum_drift,
        }

    def analytic_qpos(self, p: SymmetricParams, t: np.ndarray) -> np.ndarray:
        """The exact free motion as the ball joint's quaternion, (n, 4).

        With H along z: z-x-z Euler angles theta = the nutation angle (constant),
        phi = -pi/2 + (|H|/I1) t, psi = pi/2 + (w3 - phi' cos theta) t; at t = 0 this is
        the start's rotation Ry(-theta), and its body-frame w is (w_perp, 0, w3).
        """
        i1, i3, w3, wp = p.inertia_transverse, p.inertia_axial, p.spin, p.transverse_rate
        theta = theory.nutation_angle(i1, i3, w3, wp)
        rate = theory.space_cone_rate(i1, i3, w3, wp)
        t = np.asarray(t, dtype=float)
        return top_theory.euler_quaternion(
            -math.pi / 2 + rate * t, theta, math.pi / 2 + (w3 - rate * math.cos(theta)) * t
        )

    def predict(self, p: SymmetricParams) -> dict[str, float]:
        i1, i3, w3, wp = p.inertia_transverse, p.inertia_axial, p.spin, p.transverse_rate
        return {
            "body_cone_rate": theory.body_cone_rate(i1, i3, w3),
            "space_cone_rate": theory.space_cone_rate(i1, i3, w3, wp),
            "body_cone_angle": theory.body_cone_angle(w3, wp),
            "space_cone_angle": theory.space_cone_angle(i1, i3, w3, wp),
            "nutation_angle": theory.nutation_angle(i1, i3, w3, wp),
            "energy_drift": 0.0,
            "momentum_drift": 0.0,
        }


# ---- asymmetric body ---------------------------------------------------------------------


@dataclass(frozen=True)
class AsymmetricParams:
    inertia_1: float = param(
        1.0e-3, unit="kg m^2", min=1e-5, max=10.0, description="I1, the smallest principal moment"
    )
    inertia_2: float = param(
        1.5e-3, unit="kg m^2", min=1e-5, max=10.0, description="I2, the intermediate one"
    )
    inertia_3: float = param(
        2.0e-3, unit="kg m^2", min=1e-5, max=10.0, description="I3, the largest (at most I1 + I2)"
    )
    spin: float = state_param(
        10.0, unit="rad/s", min=0.1, max=500.0, description="s, the spin about each axis in turn"
    )
    perturbation: float = state_param(
        0.01,
        unit="1",
        min=1e-4,
        max=0.3,
        description="eps: w starts at s (0, 1, eps) for the "
        "intermediate axis, s (eps, 0, 1) and "
        "s (1, 0, eps) for the largest and smallest",
    )
    flips: float = state_param(
        2.0, unit="1", min=1.0, max=20.0, description="flip periods simulated"
    )


def _asymmetric_cases(p: AsymmetricParams) -> list[np.ndarray]:
    """Initial body-frame w of the three cases: intermediate, largest, smallest axis."""
    s, e = p.spin, p.perturbation
    return [np.array([0.0, s, e * s]), np.array([e * s, 0.0, s]), np.array([s, 0.0, e * s])]


def _asymmetric_inertia(p: AsymmetricParams) -> np.ndarray:
    return np.array([p.inertia_1, p.inertia_2, p.inertia_3])


def _linear_bounds(p: AsymmetricParams) -> tuple[float, float]:
    """The linearized largest deviations about axis 3 and axis 1 (7.12)."""
    inertia = _asymmetric_inertia(p)
    return (
        theory.linearized_deviation_bound(inertia, 3, p.perturbation),
        theory.linearized_deviation_bound(inertia, 1, p.perturbation),
    )


def _asymmetric_fastest(p: AsymmetricParams) -> float:
    """Fastest rate: the spin, or the wobble about the smallest axis (which can exceed it
    for a flat body), or the flip's growth rate."""
    inertia = _asymmetric_inertia(p)
    return max(
        p.spin, *(abs(theory.linearized_frequency(inertia, axis, p.spin)) for axis in (1, 2, 3))
    )


def _asymmetric_tolerance(p: AsymmetricParams, dt: float) -> float:
    """SAFETY (W h)^4 / 120, W the fastest rate (module docstring)."""
    return SAFETY * rk4_phase_error(_asymmetric_fastest(p), dt) + FLOOR


@register
class TorqueFreeAsymmetric(System):
    name = "torque_free_asymmetric"
    title = "Torque-free asymmetric body: the intermediate-axis flip"
    section = "7.12"
    tags = ("rigid body", "core", "conservative", "rotation", "stability")
    model_file = "torque_free/body.xml"
    Params = AsymmetricParams
    named_elements = (
        "body",
        "ball",
        "shape",
        "center",
        "axis_tip",
        "omega_body",
        "omega_world",
        "axis1",
        "axis2",
        "axis3",
    )
    overlays = (
        Trail(
            "axis_tip",
            name="axis_trail",
            role="marker",
            description="the end of axis 3: near the intermediate axis it swings over and back",
        ),
        Vector(
            "angular_momentum",
            at="center",
            kind="angular_momentum",
            body="body",
            scale=lambda p: 0.1 / (p.inertia_2 * p.spin),
            unit="kg m^2/s",
            description="H, fixed in space; I2 s draws 0.1 m",
        ),
        Vector(
            "angular_velocity",
            at="center",
            kind="angular_velocity",
            body="body",
            scale=lambda p: 0.1 / p.spin,
            unit="rad/s",
            description="w: near the intermediate axis it reverses in the body",
        ),
    )
    notes = (
        "Three bodies spun about each principal axis in turn, each slightly disturbed "
        "(one batched run). About the largest and the smallest axis the axis stays "
        "within a small angle of H: the exact largest angle (Jacobi dn's least value) "
        "is compared; the linearized bound eps sqrt(I1 I2 (I3-I1)/(I3-I2))/I3 (axis 3) "
        "agrees to O(eps^2) and grows without bound as the body nears symmetry about "
        "that axis. About the intermediate axis the body flips over and back with the "
        "period 4 K(m)/lambda of the exact solution, which grows as ln(1/eps). "
        "Convergence: the flip period's error falls as h^4."
    )
    quantities = (
        Quantity(
            "flip_period",
            "s",
            "period of w2 (axis 2 over and back) near the intermediate axis",
            "relative",
            _asymmetric_tolerance,
            "RK4 frequency error $5 (W h)^4/120$, $W$ the fastest rate",
        ),
        Quantity(
            "max_deviation_largest",
            "rad",
            "largest angle between axis 3 and H, spin about the largest axis",
            "relative",
            _asymmetric_tolerance,
            "as the flip period: the wobble's amplitude carries RK4's relative error",
        ),
        Quantity(
            "max_deviation_smallest",
            "rad",
            "largest angle between axis 1 and H, spin about the smallest axis",
            "relative",
            _asymmetric_tolerance,
            "as the largest axis",
        ),
        Quantity(
            "deviation_over_linear_largest",
            "1",
            "largest deviation about axis 3 over "
            "the linearized bound eps sqrt(I1 I2 (I3-I1)/(I3-I2))/I3",
            "relative",
            _asymmetric_tolerance,
            "as the deviation (the bound is a number)",
            presented=lambda p, deviation: deviation / _linear_bounds(p)[0],
        ),
        Quantity(
            "deviation_over_linear_smallest",
            "1",
            "largest deviation about axis 1 over "
            "the linearized bound eps sqrt(I3 I2 (I3-I1)/(I2-I1))/I1",
            "relative",
            _asymmetric_tolerance,
            "as the deviation",
            presented=lambda p, deviation: deviation / _linear_bounds(p)[1],
        ),
        Quantity(
            "energy_drift",
            "1",
            "max |T - T0| / T0 over the three bodies",
            "absolute",
            _asymmetric_tolerance,
            "bounded by the rate tolerance",
        ),
        Quantity(
            "momentum_drift",
            "1",
            "max |H - H0| / |H0| over the three bodies",
            "absolute",
            _asymmetric_tolerance,
            "bounded by the rate tolerance",
        ),
    )
    convergence = Convergence("flip_period", factors=(4.0, 2.0, 1.0, 0.5), expected_order=4.0)
    #: the report's sweep: the flip period growing as ln(1/eps)
    report_sweep = ("perturbation", 0.001, 0.1, 8)

    def check(self, p: AsymmetricParams) -> None:
        if not p.inertia_1 < p.inertia_2 < p.inertia_3:
            raise InputError(
                f"the moments must be ordered inertia_1 < inertia_2 < "
                f"inertia_3, got {p.inertia_1:g}, {p.inertia_2:g}, "
                f"{p.inertia_3:g} kg m^2"
            )
        if p.inertia_3 > p.inertia_1 + p.inertia_2:
            raise InputError(
                f"inertia_3 = {p.inertia_3:g} exceeds inertia_1 + inertia_2 = "
                f"{p.inertia_1 + p.inertia_2:g} kg m^2: no body has such moments"
            )
        for name, gap in (
            ("inertia_2 - inertia_1", p.inertia_2 - p.inertia_1),
            ("inertia_3 - inertia_2", p.inertia_3 - p.inertia_2),
        ):
            if gap < 1e-3 * p.inertia_3:
                raise InputError(
                    f"{name} = {gap:g} kg m^2 is below 1e-3 of inertia_3: the "
                    "body is symmetric to this precision, use "
                    "torque_free_symmetric"
                )

    def edit(self, spec: mujoco.MjSpec, p: AsymmetricParams) -> None:
        _edit_inertia(spec, (p.inertia_1, p.inertia_2, p.inertia_3))

    def timestep(self, p: AsymmetricParams) -> float:
        # W h = 0.05: 5 (0.05)^4/120 = 2.6e-7
        return 0.05 / _asymmetric_fastest(p)

    def duration(self, p: AsymmetricParams) -> float:
        inertia = _asymmetric_inertia(p)
        periods = [theory.flip_period(inertia, w) for w in _asymmetric_cases(p)]
        return max(p.flips * periods[0], 2 * max(periods[1:]))

    def initial_states(self, data: mujoco.MjData, p: AsymmetricParams) -> Iterator[None]:
        for w in _asymmetric_cases(p):
            data.joint("ball").qpos = [1.0, 0.0, 0.0, 0.0]
            data.joint("ball").qvel = w
            yield

    def measure(self, trajectories: list[Trajectory], p: AsymmetricParams) -> dict[str, float]:
        inertia = _asymmetric_inertia(p)
        flip, largest, smallest = trajectories
        w = flip.sensor("omega_body")
        w2_rate = (inertia[2] - inertia[0]) * w[:, 2] * w[:, 0] / inertia[1]  # Euler
        period = measure.period(measure.crossings(flip.time, w[:, 1], w2_rate), per_crossing=0.5)
        deviations = []
        for traj, axis in ((largest, "axis3"), (smallest, "axis1")):
            momentum = _momentum_world(traj, inertia)[0]
            _, peaks = extrema(traj.time, _angle_between(traj.sensor(axis), momentum))
            deviations.append(float(np.mean(peaks)))
        drifts = np.array([_invariant_drifts(tr, inertia) for tr in trajectories])
        return {
            "flip_period": period,
            "max_deviation_largest": deviations[0],
            "max_deviation_smallest": deviations[1],
            # presented over the linearized bounds by the quantities
            "deviation_over_linear_largest": deviations[0],
            "deviation_over_linear_smallest": deviations[1],
            "energy_drift": float(drifts[:, 0].max()),
            "momentum_drift": float(drifts[:, 1].max()),
        }

    def predict(self, p: AsymmetricParams) -> dict[str, float]:
        inertia = _asymmetric_inertia(p)
        flip, largest, smallest = _asymmetric_cases(p)
        exact = (
            theory.max_axis_deviation(inertia, largest),
            theory.max_axis_deviation(inertia, smallest),
        )
        bounds = _linear_bounds(p)
        return {
            "flip_period": theory.flip_period(inertia, flip),
            "max_deviation_largest": exact[0],
            "max_deviation_smallest": exact[1],
            "deviation_over_linear_largest": exact[0] / bounds[0],
            "deviation_over_linear_smallest": exact[1] / bounds[1],
            "energy_drift": 0.0,
            "momentum_drift": 0.0,
        }
