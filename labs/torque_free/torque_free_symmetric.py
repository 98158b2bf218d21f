"""Torque-free symmetric body: body cone and space cone (Housner & Hudson 7.12): the
declaration of ``torque_free_symmetric``; the family's shared helpers are in
``labs.torque_free.common``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import top as top_theory
from analytic import torque_free as theory
from labs.engine import measure
from labs.engine.errors import InputError
from labs.engine.overlays import Ghost, Trail, Vector
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import (
    DEFAULT_ACCURACY,
    FLOOR,
    SAFETY,
    ball_axial_walk,
    default_steps,
    rk4_energy_drift,
    rk4_phase_error,
)
from labs.torque_free.common import (
    FITTED_RATE_WEIGHT,
    RUN_MEAN_WEIGHT,
    _angle_between,
    _edit_inertia,
    _invariant_drifts,
    _momentum_world,
    state_param,
)

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory


def _ball_quaternion_about_y(angle: float) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation by ``angle`` about y."""
    return np.array([math.cos(angle / 2), 0.0, math.sin(angle / 2), 0.0])


@dataclass(frozen=True)
class SymmetricParams:
    inertia_transverse: float = param(
        1.0e-3,
        unit="kg m^2",
        min=1e-5,
        max=10.0,
        description="$I_1 = I_2$, about a transverse axis through the centre of mass",
    )
    inertia_axial: float = param(
        1.6e-3,
        unit="kg m^2",
        min=1e-5,
        max=20.0,
        description="$I_3$, about the symmetry axis (at most $2 I_1$)",
    )
    spin: float = state_param(
        10.0,
        unit="rad/s",
        min=0.1,
        max=500.0,
        description="$\\omega_3$, the angular velocity component along the symmetry axis",
    )
    transverse_rate: float = state_param(
        3.0, unit="rad/s", min=0.01, max=500.0, description="w_perp, the component across it"
    )
    periods: float = state_param(
        3.0, unit="1", min=1.0, max=50.0, description="body-cone periods simulated", run_length=True
    )


def _symmetric_fastest(p: SymmetricParams) -> float:
    """The fastest rate of the motion: the space-cone rate |H|/I1 (for the default oblate
    body, 1.6 |w|) or the body-cone rate; w itself turns at the body-cone rate."""
    return max(
        theory.space_cone_rate(p.inertia_transverse, p.inertia_axial, p.spin, p.transverse_rate),
        abs(theory.body_cone_rate(p.inertia_transverse, p.inertia_axial, p.spin)),
    )


#: the largest W h the default step may reach at the fastest rate (the space-cone rate
#: |H|/I1 or the body-cone rate): RK4 stays in its asymptotic range there, where the
#: orientation's and the momentum's h^4 error models were measured (W h up to 0.2)
LARGEST_WH = 0.2


def _symmetric_timestep(p: SymmetricParams, accuracy: float) -> float:
    """The step at which the body-cone rate's estimated error (lambda h)^4/120 equals
    ``accuracy``, at most LARGEST_WH over the fastest rate (:func:`_symmetric_fastest`)."""
    return min((120 * accuracy) ** 0.25 / _body_rate(p), LARGEST_WH / _symmetric_fastest(p))


def _body_rate(p: SymmetricParams) -> float:
    """|lambda| = |I3 - I1|/I1 |w3|: the rate at which w turns in the body, the rate of
    the change RK4 integrates (the spin itself is exact, see the module docstring)."""
    return abs(theory.body_cone_rate(p.inertia_transverse, p.inertia_axial, p.spin))


def _axial_walk(p: SymmetricParams, dt: float, weight: float = FITTED_RATE_WEIGHT) -> float:
    """The rms round-off walk of w3 (relative) as a reading over the run sees it:
    ball_axial_walk(|w|, h, weight N) / cos(theta) (labs/engine/tolerance.py), weight
    :data:`FITTED_RATE_WEIGHT` for the least-squares rate (the rate lambda =
    (I3 - I1) w3/I1 follows w3) or :data:`RUN_MEAN_WEIGHT` for a mean over the run.

    w3 is constant in exact arithmetic and RK4 keeps it so, but MuJoCo forms the ball
    joint's bias torque in world-frame terms of size |w| |H| (the gyroscopic w x H) and the
    axial acceleration divides its axial part by I3: every evaluation rounds w3' by
    BALL_AXIAL_ROUNDING eps |w| |H| / I3 (rms), a step RK4_STAGE_WEIGHT of it times h,
    relative to w3 eps |w| h |H|/(I3 w3) = eps |w| h / cos(theta). Measured directly (w3's
    change a step, whole runs at 10 tumbling points): 0.140 to 0.147 of eps |w| |H| h/I3,
    against 0.28 x 0.527 = 0.148. The steps' roundings add up as a random walk; it matters
    only where cos(theta) = I3 w3/|H| is tiny (a slender body spinning slowly about its
    axis while tumbling fast: 2.6e-11 a step at I3/I1 = 5.4e-4, w3/|w| = 4.6e-4, whose
    470 k steps put 1.1e-8 rms on the rate, as six starts 1 ulp apart read there); at the
    defaults it is 4e-17.
    Measured over 8 starts 1 ulp apart (in w1 and w3) at five points (I3/I1 7.4e-6 to
    5.4e-3, w3/|w| 4.6e-4 to 6.1e-3, 6.9 k to 69 k steps): the rate's rms 0.63 to 1.02 of
    the fitted estimate (the rms of 8 draws)."""
    _, _, _, cosine = _space_geometry(p)
    w = math.hypot(p.spin, p.transverse_rate)
    return ball_axial_walk(w, dt, weight * default_steps(p, dt)) / cosine


def _symmetric_rate_tolerance(p: SymmetricParams, dt: float) -> float:
    """SAFETY x ((lambda h)^4 / 120, RK4's phase error on w's turning in the body, + the
    round-off walk of w3 (:func:`_axial_walk`)) + FLOOR."""
    return SAFETY * (rk4_phase_error(_body_rate(p), dt) + _axial_walk(p, dt)) + FLOOR


def _space_geometry(p: SymmetricParams) -> tuple[float, float, float, float]:
    """(lambda, phi' = |H|/I1, sin theta, cos theta): the body-cone rate |lambda|, the
    space-cone rate and the nutation angle theta between the axis and H
    (cos theta = I3 w3/|H|, sin theta = I1 w_perp/|H|)."""
    i1, i3, w3, wp = p.inertia_transverse, p.inertia_axial, p.spin, p.transverse_rate
    momentum = math.hypot(i1 * wp, i3 * w3)
    return _body_rate(p), momentum / i1, i1 * wp / momentum, i3 * w3 / momentum


def _orientation_error(p: SymmetricParams, dt: float) -> float:
    """The orientation integrator's own error, as the tilt of H (rad) it causes twice over:
    C lambda w_perp (|w| + lambda)^2 h^4, C = 1/200.

    MuJoCo steps the ball joint's quaternion along the exponential of the body-frame
    angular velocity; a steady spin is exact, so its error starts with w's derivative in
    the body, |dw/dt| = lambda w_perp, times the rates it is composed with (|w|, lambda)
    squared: a 4th-order term, h^4 per unit time; it does not accumulate in H: the error's
    part across H turns about H with the body at phi', so H's measured direction wobbles
    with an amplitude (the rate over phi'), and max |H - H0| is twice that. C: measured over
    40 random points (I3/I1 0.05 to 1.98, w3 0.3 to 50, w_perp 0.1 to 50 rad/s), then
    checked at 30 more (I3/I1 down to 1e-4), with :func:`_momentum_error`'s other term:
    max |H - H0| at 0.16 to 2.1 of the sum (4th order in h: 16.2x per halving at the
    defaults)."""
    rate, _, _, _ = _space_geometry(p)
    w = math.hypot(p.spin, p.transverse_rate)
    return rate * p.transverse_rate * (w + rate) ** 2 * dt**4 / 200


def _momentum_error(p: SymmetricParams, dt: float) -> float:
    """max |H - H0| / |H|: 2 sin(theta) (lambda/phi') eps from the body cone's phase
    error, eps = (lambda h)^4/120, plus the orientation's own error
    (:func:`_orientation_error`).

    RK4 turns w in the body at lambda (1 - eps) (the spin w3 is exact); the body carries
    that phase error into space at phi', so H's transverse part (sin theta of |H|) is off
    by lambda eps/phi' of it, and max |H - H0| of a wobble is twice that. (Reading the
    phase error as a body with I1 off by eps |I3 - I1|/I3 overstates it on a slender body,
    1/cos(theta) times: up to 1e4x at I3/I1 = 1e-4, where the orientation's error cancels
    it.) Over 70 random points (I3/I1 1e-4 to 1.98, w3 0.3 to 50, w_perp 0.1 to 50 rad/s)
    max |H - H0| sits at 0.16 to 2.1 of the sum. A third term matters at coarse steps:
    RK4's amplitude loss N (lambda h)^6/144 of w_perp (as in the body-cone angle's
    tolerance) shrinks H's transverse part, sin(theta) of |H|, by that by the run's end
    (at I3/I1 = 2.4e-4 and lambda h = 0.1 it is 2/3 of the error)."""
    _, _, sine, _ = _space_geometry(p)
    return _tilt_error(p, dt) + sine * _amplitude_loss(p, dt)


def _tilt_error(p: SymmetricParams, dt: float) -> float:
    """The phase and orientation terms of :func:`_momentum_error` (twice H's tilt)."""
    rate, phi, sine, _ = _space_geometry(p)
    return 2 * sine * rate / phi * rk4_phase_error(rate, dt) + _orientation_error(p, dt)


def _amplitude_loss(p: SymmetricParams, dt: float) -> float:
    """RK4's relative loss of w_perp by the run's end, N (lambda h)^6/144."""
    return rk4_energy_drift(_body_rate(p), dt, default_steps(p, dt)) / 2


def _space_rate_error(p: SymmetricParams, dt: float) -> float:
    """The space-cone rate's relative error: cos(theta) (lambda/phi') eps from the body
    cone's phase error, plus (lambda/phi')^2 of the orientation's own error, plus
    sin^2(theta) N (lambda h)^6/288 from RK4's amplitude loss.

    With w3 and theta fixed, phi' = |H|/I1 = sqrt(w_perp^2 + (I3 w3/I1)^2) moves with
    1/I1 as d phi' = cos(theta) d lambda (the modified body of :func:`_momentum_error`),
    relative: cos(theta) lambda/phi' eps. The orientation's own error turns the axis's
    azimuth about H by (lambda/phi')^2 of the tilt it gives H (0.46 to 0.76 of it over the
    11 of 40 random points where it dominates).

    RK4 shrinks w_perp by N (lambda h)^6/144 by the run's end (:func:`_amplitude_loss`),
    linearly in time; phi' = |H|/I1 moves with it by d ln phi' = sin^2(theta) d ln w_perp
    (I1 w_perp = |H| sin theta), and the least-squares slope of an angle whose rate falls
    linearly over the run reads the rate at its middle: half the last loss. Where
    cos(theta) is small (a slender body, I3/I1 << 1, tumbling: cos(theta) = I3 w3/|H|) the
    phase term vanishes with it and this one is left: at I3/I1 = 0.0089, w3 = 1.38,
    w_perp = 0.362 rad/s (the lead's hunt, seed 922) the rate was 5.10e-5 off against
    4.89e-5 from this term (the other two 9.6e-6), falling 30-31x per halving of h
    (h^5: an h^6 loss a step over N ~ 1/h steps), where the h^4 terms alone had made the
    tolerance 0.94 of the error."""
    rate, phi, sine, cosine = _space_geometry(p)
    eps = rk4_phase_error(rate, dt)
    loss = sine * sine * _amplitude_loss(p, dt) / 2
    return cosine * rate / phi * eps + (rate / phi) ** 2 * _orientation_error(p, dt) + loss


def _space_rate_tolerance(p: SymmetricParams, dt: float) -> float:
    """SAFETY x :func:`_space_rate_error` + FLOOR."""
    return SAFETY * _space_rate_error(p, dt) + FLOOR


def _momentum_tolerance(p: SymmetricParams, dt: float) -> float:
    """SAFETY x :func:`_momentum_error` + FLOOR."""
    return SAFETY * _momentum_error(p, dt) + FLOOR


def _nutation_tolerance(p: SymmetricParams, dt: float) -> float:
    """SAFETY x (half :func:`_tilt_error`, H's tilt, + sin(theta) cos(theta) N
    (lambda h)^6/288: tan(theta) = I1 w_perp/(I3 w3) moves by sin(theta) cos(theta) of
    w_perp's loss, half of it on the mean over the run) + FLOOR."""
    _, _, sine, cosine = _space_geometry(p)
    return SAFETY * (_tilt_error(p, dt) + sine * cosine * _amplitude_loss(p, dt)) / 2 + FLOOR


def _space_angle_tolerance(p: SymmetricParams, dt: float) -> float:
    """SAFETY x (half :func:`_tilt_error` + |sin(theta) cos(theta) - sin(beta) cos(beta)|
    N (lambda h)^6/288: the space-cone angle theta - beta moves by the nutation angle's
    change less the body-cone angle's, half of it on the mean) + FLOOR."""
    _, _, sine, cosine = _space_geometry(p)
    _, half_sine = _transverse_share(p)
    amplitude = abs(sine * cosine - half_sine) * _amplitude_loss(p, dt)
    return SAFETY * (_tilt_error(p, dt) + amplitude) / 2 + FLOOR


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
    (RK4's amplitude loss): d beta = sin(2 beta)/2 (dw_perp/w_perp - dw3/w3), the loss
    halved (the mean angle over the run moves by half the last one's change); plus the
    same sin(2 beta)/2 of w3's round-off walk (:func:`_axial_walk` with RUN_MEAN_WEIGHT,
    the mean over the run, where the body-cone rate's fit weighs it by 13/35): a slender
    body tumbling fast about a slow spin (random in-range point, I3/I1 = 7.4e-6,
    w3 = 0.115, w_perp = 18.9 rad/s, 253 k steps) read 3.05e-10 rad against FLOOR
    alone, its body-cone rate 5.36e-8 off by the walk: sin(2 beta)/2 = 6.07e-3 of that
    is 3.25e-10."""
    _, half_sine = _transverse_share(p)
    loss = rk4_energy_drift(_body_rate(p), dt, default_steps(p, dt)) / 2
    return SAFETY * half_sine * (loss / 2 + _axial_walk(p, dt, RUN_MEAN_WEIGHT)) + FLOOR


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
        "A symmetric body ($I_1 = I_2$) under no moment: seen from the body, $\\omega$ "
        "turns about the symmetry axis at $(I_3 - I_1)\\, \\omega_3/I_1$ (the body cone); in "
        "space the symmetry axis and $\\omega$ turn about the fixed $H$ at $|H|/I_1$ (the "
        "space cone). The body cone half-angle is $\\arctan(\\omega_\\perp/\\omega_3)$; the "
        "axis keeps the angle $\\arctan(I_1 \\omega_\\perp/(I_3 \\omega_3))$ to $H$; the "
        "space cone's half-angle is the difference. The body starts with $H$ along $+z$. "
        "A near-spherical body ($|I_3 - I_1| <$ 5 % of $I_1$) is refused: its "
        "body cone rate is too small to measure relative to the motion. Convergence: "
        "RK4's rate errors fall as $h^4$ (observed in the study)."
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
            "body (a spin alone is integrated exactly); plus 5 x the rms round-off walk "
            "of $\\omega_3$ on the fitted rate, $0.28\\, (\\sqrt{10}/6)\\, \\epsilon "
            "|\\omega| h/\\cos\\theta\\, \\sqrt{13 N/35}$ (each RK4 stage rounds "
            "$\\dot\\omega_3$ at $0.28\\, \\epsilon |\\omega| |H|/I_3$ rms, measured; "
            "the weights 1/6, 1/3, 1/3, 1/6 add them as $\\sqrt{10}/6$; a least-squares "
            "slope sees $13/35$ of a walk's variance; it matters only for a slender body "
            "tumbling fast about a slow spin)",
        ),
        Quantity(
            "space_cone_rate",
            "rad/s",
            "rate of the symmetry axis about H, in space (framezaxis sensor)",
            "relative",
            _space_rate_tolerance,
            "5 x ($\\cos\\theta\\, (\\lambda/\\dot\\phi)\\, (\\lambda h)^4/120$: "
            "$\\dot\\phi = |H|/I_1$ moves with the body cone's phase error as "
            "$\\cos\\theta\\, \\delta\\lambda$; plus $(\\lambda/\\dot\\phi)^2$ of "
            "the orientation's own error $\\lambda \\omega_\\perp (|\\omega| + "
            "\\lambda)^2 h^4/200$; plus $\\sin^2\\theta\\, N (\\lambda h)^6/288$: "
            "RK4's amplitude loss of $\\omega_\\perp$ slows $\\dot\\phi$, half of it "
            "on the fitted mean; the term left on a slender body, where "
            "$\\cos\\theta$ is small)",
        ),
        Quantity(
            "body_cone_angle",
            "rad",
            "mean angle between w and the symmetry axis",
            "absolute",
            _body_angle_tolerance,
            "RK4's amplitude loss $N (\\lambda h)^6/144$ of $\\omega_\\perp$ moves the "
            "angle by $\\sin(2\\beta)/2$ of it, half of that on the mean, x SAFETY "
            "(a phase error does not change the angle); plus $\\sin(2\\beta)/2$ of "
            "$\\omega_3$'s round-off walk, as on the body-cone rate but over the run's "
            "mean ($\\sqrt{N/3}$)",
        ),
        Quantity(
            "space_cone_angle",
            "rad",
            "mean angle between w and H in space",
            "absolute",
            _space_angle_tolerance,
            "5 x (the tilt of H, half the momentum drift's phase and orientation terms: a "
            "mean angle to $H_0$ moves by it; + $|\\sin\\theta \\cos\\theta - "
            "\\sin\\beta \\cos\\beta|\\, N (\\lambda h)^6/288$, the amplitude loss's "
            "share)",
        ),
        Quantity(
            "nutation_angle",
            "rad",
            "mean angle between the symmetry axis (framezaxis) and H",
            "absolute",
            _nutation_tolerance,
            "5 x (the tilt of H, half the momentum drift's phase and orientation terms, + "
            "$\\sin\\theta \\cos\\theta\\, N (\\lambda h)^6/288$: RK4's amplitude loss "
            "of $\\omega_\\perp$ moves $\\theta$, half of it on the mean)",
        ),
        Quantity(
            "energy_drift",
            "1",
            "$\\max |T - T_0| / T_0$",
            "absolute",
            _symmetric_energy_tolerance,
            "RK4's energy loss $N (\\lambda h)^6/72$ on the transverse part "
            "$I_1 \\omega_\\perp^2/2$ ($\\omega$ turns in the body like a 2-D oscillator at "
            "$\\lambda$), over $T_0$, x SAFETY",
        ),
        Quantity(
            "momentum_drift",
            "1",
            "$\\max |H - H_0| / |H_0|$, $H$ in space",
            "absolute",
            _momentum_tolerance,
            "5 x ($2 \\sin\\theta\\, (\\lambda/\\dot\\phi) (\\lambda h)^4/120$: "
            "the body cone's phase error carried into space at $\\dot\\phi = |H|/I_1$ "
            "wobbles H's transverse part; plus RK4's amplitude loss "
            "$\\sin\\theta\\, N (\\lambda h)^6/144$ of it; plus the orientation's own error "
            "$\\lambda \\omega_\\perp (|\\omega| + \\lambda)^2 h^4/200$, "
            "4th order; measured 0.16 to 2.1 of the sum over 70 random points)",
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

    #: the default step meets 1e-6 on the body-cone rate (its estimate)
    accuracy = DEFAULT_ACCURACY

    def timestep(self, p: SymmetricParams) -> float:
        # was W h = 0.05 at the fastest rate: 9.6e-10 on the body-cone rate at the defaults
        return _symmetric_timestep(p, DEFAULT_ACCURACY)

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
        momentum = _momentum_world(traj, inertia, rows=1)[0]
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
