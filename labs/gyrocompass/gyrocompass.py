"""Gyrocompass: spin axis held horizontal, free in azimuth (Housner & Hudson 7.14): the
declaration of ``gyrocompass``; the family's shared helpers are in
``labs.gyrocompass.common``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from analytic import gyrocompass as theory
from labs.engine import measure
from labs.engine.errors import InputError
from labs.engine.overlays import Plot, Vector
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import (
    DEFAULT_ACCURACY,
    EPS,
    FLOOR,
    RK4_STAGE_WEIGHT,
    SAFETY,
    ball_axial_walk,
    default_steps,
    rk4_energy_drift,
    rk4_phase_error,
    roundoff,
    run_duration,
    step_meeting,
)
from labs.gyrocompass.common import (
    EARTH_INERTIA,
    LATITUDE_LIMIT,
    NORTH,
    _azimuth_rest_roundoff,
    _check_common,
    _earth_rate,
    _place_station,
    _rotor_transverse_split,
)

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory


@dataclass(frozen=True)
class HorizontalParams:
    spin: float = param(
        50.0,
        unit="rad/s",
        min=1.0,
        max=5000.0,
        description="absolute spin $\\omega_3$ of the rotor about its axis at the start "
        "(relative spin plus the Earth rate's component on the "
        "axis); $H = C \\omega_3$ stays constant",
    )
    rotor_axial_inertia: float = param(
        0.01, unit="kg m^2", min=1e-4, max=10.0, description="rotor's moment C about its spin axis"
    )
    rotor_transverse_inertia: float = param(
        0.005, unit="kg m^2", min=5e-5, max=10.0, description="rotor's moment B about a diameter"
    )
    gimbal_inertia: float = param(
        0.01,
        unit="kg m^2",
        min=1e-5,
        max=10.0,
        description="the azimuth gimbal's moment about any axis through the pivot (isotropic)",
    )
    latitude: float = param(
        math.radians(45.0),
        unit="rad",
        min=-LATITUDE_LIMIT,
        max=LATITUDE_LIMIT,
        description="latitude $\\lambda$ of the station (+-85 deg; none at the poles)",
    )
    earth_rate_scale: float = param(
        7000.0,
        unit="1",
        min=100.0,
        max=20000.0,
        description="$\\Omega$ / 7.2921e-5 rad/s: how much faster the "
        "model Earth turns than the real one",
    )
    amplitude: float = param(
        0.5,
        unit="rad",
        min=0.001,
        max=2.5,
        description="initial azimuth $\\varphi_0$ of the spin axis from north, "
        "released at rest relative to the Earth",
    )
    g: float = param(9.81, unit="m/s^2", min=0.1, max=100.0, description="gravity g")
    periods: float = param(
        4.0,
        unit="1",
        min=1.0,
        max=50.0,
        description="number of periods simulated",
        run_length=True,
    )


def _horizontal_terms(p: HorizontalParams) -> tuple[float, float, float]:
    spin_momentum = p.rotor_axial_inertia * p.spin
    return theory.horizontal_stiffnesses(
        spin_momentum,
        p.rotor_transverse_inertia,
        (p.gimbal_inertia,) * 3,
        _earth_rate(p),
        p.latitude,
    )


def _jacobi_drift(p: HorizontalParams, phi: np.ndarray, rate: np.ndarray) -> float:
    """max |E_J - E_J0| / (K0 (1 - cos phi0)) of the simulated swing (phi, phi'): the Jacobi
    integral E_J = I_z phi'^2/2 - K0 cos(phi) - kappa sin^2(phi)/2 with the closed-form
    terms, so it is evaluated at the comparison, outside the measurement."""
    inertia, k0, kappa = _horizontal_terms(p)
    jacobi = theory.horizontal_jacobi(inertia, k0, kappa, phi, rate)
    return float(np.max(np.abs(jacobi - jacobi[0])) / (k0 * (1 - math.cos(p.amplitude))))


def _horizontal_book_period(p: HorizontalParams) -> float:
    """The book's gyroscopic period 2 pi sqrt(I_z/(H Omega cos lambda)) [s]."""
    inertia, _, _ = _horizontal_terms(p)
    return theory.horizontal_period_gyroscopic(
        p.rotor_axial_inertia * p.spin, inertia, _earth_rate(p), p.latitude
    )


def _horizontal_period(p: HorizontalParams) -> float:
    return theory.horizontal_period(
        p.rotor_axial_inertia * p.spin,
        p.rotor_transverse_inertia,
        (p.gimbal_inertia,) * 3,
        _earth_rate(p),
        p.latitude,
        p.amplitude,
    )


def _horizontal_omega(p: HorizontalParams) -> float:
    """The rate at which the swing's phase advances at its fastest (the bottom of the
    swing): the linear frequency sqrt((K0 - kappa)/I_z) times max(1, 2 sin(phi0/2)), as for
    a pendulum, whose angular speed at the bottom is 2 sin(phi0/2) sqrt(g/L)."""
    inertia, k0, kappa = _horizontal_terms(p)
    return math.sqrt((k0 - kappa) / inertia) * max(1.0, 2 * math.sin(p.amplitude / 2))


def _horizontal_nstep(p: HorizontalParams, dt: float) -> int:
    return default_steps(p, dt)


def _horizontal_energy_tolerance(p: HorizontalParams, dt: float) -> float:
    """SAFETY N (w h)^6 / 72: RK4's energy loss over the run (w from _horizontal_omega)."""
    return SAFETY * rk4_energy_drift(_horizontal_omega(p), dt, _horizontal_nstep(p, dt))


def _horizontal_period_terms(p: HorizontalParams, dt: float) -> tuple[float, float]:
    """RK4's two effects on the measured period, relative (as for the simple pendulum):

    * phase: (w h)^4 / 120 at the swing's fastest phase rate;
    * decay: the energy RK4 removes shrinks the amplitude by
      d(phi0) = (1 - cos phi0)/sin phi0 dE/E, and the period follows, |d ln T/d phi0|
      d(phi0): with dE/E the whole run's bound, already an upper estimate. It matters only
      near phi0 = pi, where the period depends steeply on the amplitude.
    """
    phase = rk4_phase_error(_horizontal_omega(p), dt)
    step = 1e-6
    amplitudes = (p.amplitude - step, min(p.amplitude + step, math.pi - 1e-6))
    periods = [
        theory.horizontal_period(
            p.rotor_axial_inertia * p.spin,
            p.rotor_transverse_inertia,
            (p.gimbal_inertia,) * 3,
            _earth_rate(p),
            p.latitude,
            a,
        )
        for a in amplitudes
    ]
    slope = (math.log(periods[1]) - math.log(periods[0])) / (amplitudes[1] - amplitudes[0])
    lost = (
        (1 - math.cos(p.amplitude))
        / math.sin(p.amplitude)
        * _horizontal_energy_tolerance(p, dt)
        / SAFETY
    )
    return phase, abs(slope) * lost


#: rms of one evaluation's round-off of the rotor's couple w x (I w) on the azimuth hinge,
#: over eps C w3^2 (:func:`_rotor_couple_impulse`): measured, mujoco.mj_forward at a
#: run's start over 2000 Earth angles, at the defaults and ten seeded points (w3 = 1.2 to
#: 2800 rad/s, B/C = 0.5 to 5.6e4): 0.067 to 0.467; 0.5 covers the largest
ROTOR_COUPLE_ROUNDING = 0.5
#: rms of one evaluation's round-off of the rotor's couple along its spin axis, over
#: eps C w3^2 (:func:`_spin_momentum_walk`): measured as above, 0.002 to 0.069, and from
#: H's change a step (its second differences) over whole runs where that is white (lag-1
#: correlation within +-0.4): 0.048 to 0.092 in eight runs at five points, the step h and
#: h/2; 0.1 covers the largest
ROTOR_AXIAL_ROUNDING = 0.1


def _rotor_couple_impulse(p: HorizontalParams, dt: float) -> float:
    """The rms azimuth impulse (N m s) a step from the round-off of the rotor's couple:
    ROTOR_COUPLE_ROUNDING RK4_STAGE_WEIGHT eps C w3^2 h.

    MuJoCo's w x (I w) on the rotor is the cross product of two vectors nearly along the
    spin axis, of sizes w3 and C w3, whose terms of size C w3^2 cancel (the rotor's own
    moments are C/2, C, C/2: :func:`_rotor_transverse_split`), leaving eps C w3^2 of
    round-off on the gimbal. The Earth turns by Omega h/2 and the rotor by w3 h/2 between
    RK4's stages, which draws its bits anew: a step adds h times RK4's weighted sum of
    four such couples (RK4_STAGE_WEIGHT).

    With B on the rotor (before the gimbal carried B - C/2) the same cancellation left
    eps B w3^2: mj_forward scattered the azimuth's couple by 0.13 to 0.79 eps B w3^2 at
    four points, and at accepted_points(gyrocompass, 2, seed=943)[0] (B/C = 5.6e4, w3 =
    1578 rad/s, w3 h = 21 600 rad) the period read 1.60e-5 against 5.0e-6 and the Jacobi
    drift 2.65e-4 against 6.6e-5, not with the step (8.6e-6 and 1.1e-4 at accuracy 1e-8);
    with the split 9.96e-7 (RK4's) and 1.60e-6."""
    couple = EPS * p.rotor_axial_inertia * p.spin**2
    return ROTOR_COUPLE_ROUNDING * RK4_STAGE_WEIGHT * couple * dt


def _swing_energy(p: HorizontalParams) -> tuple[float, float]:
    """(I_z, E): the swing's moment (kg m^2) and its energy K0 (1 - cos phi0) (J), the
    Jacobi drift's scale (:func:`_jacobi_drift`)."""
    inertia, k0, _ = _horizontal_terms(p)
    return inertia, k0 * (1 - math.cos(p.amplitude))


def _rotor_couple_energy_walk(p: HorizontalParams, dt: float) -> float:
    """The rms random walk of the swing's energy (relative to E, :func:`_swing_energy`)
    that the rotor couple's round-off drives: J sqrt(N/(I_z E)), J the impulse a step
    (:func:`_rotor_couple_impulse`). An impulse J does work phi' J; over N steps that is
    a walk of J sqrt(N <phi'^2>), and <phi'^2> = E/I_z (half the energy kinetic). An
    estimate, not a bound (x SAFETY): with B on the rotor (eps B w3^2 for eps C w3^2) the
    drift read 0.39 to 0.71 of it at the seed 943 point, phi0 = 6.3e-3 and 1e-3 rad, at
    accuracy 1e-6, 1e-8, 1e-10 (721 to 7207 steps); with the split the couple's steady
    part is the larger (:func:`_rotor_couple_steady_work`)."""
    inertia, energy = _swing_energy(p)
    steps = _horizontal_nstep(p, dt)
    return _rotor_couple_impulse(p, dt) * math.sqrt(steps / (inertia * energy))


def _rotor_couple_period_walk(p: HorizontalParams, dt: float) -> float:
    """The rms relative period error from the same walk: sqrt(3/10) J/(w h sqrt(N I_z E)),
    w the swing's linear rate. Each impulse moves the swing's position by J/(I_z w) sin
    of the phase after it, so a crossing of phi = 0 shifts in time by that over the
    crossing rate sqrt(2E/I_z): a walk of variance J^2/(4 I_z w^2 E) a step; the least-
    squares slope of a walk over a run L = N h long errs by sqrt(6/5) of its rms at the
    end over L. An estimate (x SAFETY): where the period's error stands above RK4's
    estimate (accuracy 1e-11, four points, phi0 = 1e-3 rad at two) it read 0.32 to 2.4 of
    this, and 3.9 at accepted_points(gyrocompass, 4, seed=8)[2] (B/C = 4080,
    9.75e-11 at 1e-11, where mj_forward's rounding is 0.067, not 0.5: not a walk, the
    couple's steady part, 0.024 of :func:`_rotor_couple_stiffness`); with B on the rotor
    0.23 to 5.9 at the seed 943 point."""
    inertia, k0, kappa = _horizontal_terms(p)
    linear_rate = math.sqrt((k0 - kappa) / inertia)
    length = _horizontal_nstep(p, dt) * dt
    return math.sqrt(0.3) * _rotor_couple_energy_walk(p, dt) / (linear_rate * length)


def _rotor_couple_steady_work(p: HorizontalParams) -> float:
    """A bound on the Jacobi drift (relative to E) from the rotor couple's steady part:
    2 phi0 delta K0/E, delta = eps w3/(Omega cos(lambda)) (:func:`_azimuth_rest_roundoff`,
    the pendulous labs' rest offset: the whole round-off eps C w3^2 held steady about
    the vertical, over the directive stiffness K0 = H Omega cos(lambda)). A steady couple
    c0 does work c0 (phi - phi0) that E_J omits: at most 2 c0 phi0 over the swing.
    Measured where it is the drift, at phi0 = 1e-3 rad and accuracy 1e-9, 1e-11: 0.26 to
    0.30 of it at accepted_points(gyrocompass, 2, seed=20)[0] with C = B/10 (9.8e-8, 8.7e-8
    at 519 and 1640 steps: flat in the step; the same share at w3/2 and w3/4 with H held,
    at phi0 x 3 and at g/100, the station 100x nearer the axis: the rotor's, not the
    positions'), 0.21 to 0.30 at accepted_points(gyrocompass, 4, seed=8)[2], 0.09 to
    0.20 at the seed 943 point; with B on the rotor 0.11 to 0.53 there. A worst case (all
    of the round-off steady): no SAFETY."""
    _, k0, _ = _horizontal_terms(p)
    _, energy = _swing_energy(p)
    return 2 * p.amplitude * _azimuth_rest_roundoff(p) * k0 / energy


def _jacobi_evaluation(p: HorizontalParams) -> float:
    """A bound on E_J's own round-off (relative to E): 3 eps K0/E. E_J sums I_z phi'^2/2,
    -K0 cos(phi) and -kappa sin^2(phi)/2 of size K0: cos, product and sum each round by
    at most eps/2 of K0, in E_J and in E_J0. At accepted_points(gyrocompass, 4,
    seed=8)[3] (w3 h = 10.5 rad at accuracy 1e-11, 21 153 steps) the drift read 6.6e-10
    and 7.4e-11 at phi0 = 1e-3 and 3e-3 rad, 0.50 of this both, the same at w3/2 and w3/4
    with H held (not the rotor's)."""
    _, k0, _ = _horizontal_terms(p)
    _, energy = _swing_energy(p)
    return 3 * EPS * k0 / energy


def _centre_offset(p: HorizontalParams) -> float:
    """A bound (rad) on how far the rotor couple's steady part moves the swing's centre off
    phi = 0: c0/(K0 - kappa), c0 at most eps C w3^2 (:func:`_rotor_couple_steady_work`).
    Read from the alternation of a run's half-periods at phi0 = 1e-3 rad, accuracy 1e-11:
    0.285 of it at seed 20 (C = B/10; the Jacobi drift's 0.27 to 0.30), 0.014 and 0.017 at
    accepted_points(gyrocompass, 4, seed=8)[2] and the seed 943 point."""
    _, k0, kappa = _horizontal_terms(p)
    return _azimuth_rest_roundoff(p) * k0 / (k0 - kappa)


def _rotor_couple_stiffness(p: HorizontalParams) -> float:
    """A bound on the relative period error from the rotor couple's steady part in phase
    with the swing: a stiffness error of at most eps C w3^2/phi0 per radian against
    K0 - kappa shifts the frequency by half its ratio, delta/(2 phi0)
    (:func:`_centre_offset`), as the pendulous labs' :func:`_rotor_couple_roundoff` has it
    in the book's limit (measured there 0.0014 to 0.5 of their form). A worst case, no
    SAFETY: 0.024 of it at accepted_points(gyrocompass, 4, seed=8)[2], phi0 = 1e-3 rad,
    accuracy 1e-11 (8.7e-11 over RK4's 1e-11); with B on the rotor 5e-4 to 0.031 at the
    seed 943 point. At the default accuracy RK4's term is the tolerance: where kappa <<
    K0 this reaches at most 8.7e-7 in the ranges (w3 = 5000 rad/s, earth_rate_scale 100,
    latitude 85 deg, phi0 = 1e-3 rad), K0/(K0 - kappa) times that near the check's edge."""
    return _centre_offset(p) / (2 * p.amplitude)


def _crossing_bias(p: HorizontalParams) -> float:
    """A bound on the relative period error from the swing's centre off phi = 0 by delta
    (:func:`_centre_offset`): the crossings of phi = 0 come early and late by a =
    delta/phi'_c in turn (phi'_c = 2 w sin(phi0/2), the crossing rate), and the
    least-squares slope of (-1)^k a over n crossings is 6 a/(n^2 - 1) for n even (0 for n
    odd, taken as even): a relative period error 12 a/((n^2 - 1) T), T = 2 pi/w, n the
    crossings at T/4 + k T/2 in the run (2 at least)."""
    inertia, k0, kappa = _horizontal_terms(p)
    linear_rate = math.sqrt((k0 - kappa) / inertia)
    period = 2 * math.pi / linear_rate
    crossings = max(2, math.floor((run_duration(p) - period / 4) / (period / 2)) + 1)
    early = _centre_offset(p) / (2 * linear_rate * math.sin(p.amplitude / 2))
    return 12 * early / ((crossings**2 - 1) * period)


def _spin_momentum_walk(p: HorizontalParams, dt: float) -> float:
    """The rms random walk of H (relative) that the round-off of the rotor's couple along
    its axis drives: ROTOR_AXIAL_ROUNDING RK4_STAGE_WEIGHT eps w3 h sqrt(N)
    (:func:`labs.engine.tolerance.ball_axial_walk`, |w| = w3, |H| = C w3): the cancelling
    terms of size C w3^2 (:func:`_rotor_couple_impulse`) leave a rounding along the axis
    too, eps w3 h of H a step. An estimate (x SAFETY): at nine points (the seed 943 point,
    seed 20 with C = B/10, accepted_points(gyrocompass, 4, seed=8), some at phi0 = 1e-3 rad)
    and accuracies 1e-6, 1e-9, 1e-11 (93 to 34 399 steps) the drift read 0.01 to 3.3 of
    it (3.3 at seed 8, index 0, at the default step, where RK4's nearby invariant is most
    of it: margin 14.6), 0.41 to 1.58 where its steps are white (w3 h = 91 to 21 600 rad:
    the seed 943 and seed 20 points, margins 3.5 to 29), growing as sqrt(N)
    (the seed 943 point over 12 and 48 periods: 1.04 and 1.66 eps w3 h at h, 2.5 and 5.2
    at h/4). With B on the rotor the drift was 0.5 to 2.3 eps B/C there, over this lab's
    4 eps N (6.6e-13) by 42x at the default step."""
    return ball_axial_walk(p.spin, dt, _horizontal_nstep(p, dt), ROTOR_AXIAL_ROUNDING)


def _horizontal_period_tolerance(p: HorizontalParams, dt: float) -> float:
    """SAFETY times the phase term (:func:`_horizontal_period_terms`) and the rotor
    couple's round-off walk (:func:`_rotor_couple_period_walk`), plus the decay term
    (already an upper estimate, so no safety factor), the worst cases of the couple's steady
    part (:func:`_rotor_couple_stiffness`, :func:`_crossing_bias`) and the measurement
    floor. The default step stays RK4's (:func:`horizontal_timestep`): the round-off terms
    fall with the step (the walk as 1/sqrt(N)) and are not what it is chosen for."""
    phase, decay = _horizontal_period_terms(p, dt)
    walk = _rotor_couple_period_walk(p, dt)
    steady = _rotor_couple_stiffness(p) + _crossing_bias(p)
    return SAFETY * (phase + walk) + decay + steady + FLOOR


def horizontal_timestep(p: HorizontalParams, accuracy: float) -> float:
    """The step at which the estimated period error, phase + decay
    (:func:`_horizontal_period_terms`), equals ``accuracy``: bisection in log h (the
    estimate grows monotonically with h), at most 1/20 of a radian-cycle of the swing's
    fastest phase rate."""
    cycle = 2 * math.pi / _horizontal_omega(p)
    return step_meeting(
        lambda h: sum(_horizontal_period_terms(p, h)), accuracy, cycle * 1e-7, cycle / 20
    )


def _jacobi_tolerance(p: HorizontalParams, dt: float) -> float:
    """The Jacobi drift's tolerance: RK4's energy loss x SAFETY
    (:func:`_horizontal_energy_tolerance`), the rotor couple's energy walk x SAFETY
    (:func:`_rotor_couple_energy_walk`), its steady part's work
    (:func:`_rotor_couple_steady_work`) and E_J's own rounding (:func:`_jacobi_evaluation`),
    both worst cases, the Earth's rate change (:func:`_earth_rate_change`) and FLOOR."""
    return (
        _horizontal_energy_tolerance(p, dt)
        + SAFETY * _rotor_couple_energy_walk(p, dt)
        + _rotor_couple_steady_work(p)
        + _jacobi_evaluation(p)
        + _earth_rate_change(p, p.rotor_axial_inertia * p.spin)
        + FLOOR
    )


def _earth_rate_change(p: Any, spin_momentum: float) -> float:
    """Bound on the Earth's relative rate change from the gyro's reaction: the gyro's
    angular momentum about the Earth's axis changes by at most 2 (H + I_gyro Omega)."""
    return 2 * spin_momentum / (EARTH_INERTIA * _earth_rate(p))


def _spin_momentum_tolerance(p: HorizontalParams, dt: float) -> float:
    """Bound on max |H - H0| / H0 under RK4 (H = C (sigma' + Omega c cos(phi)) is exact for
    the ODE), from two effects of the scheme on the swing, at its linear rate w:

    * RK4 conserves a nearby invariant H + O((w h)^4) x the swing's part of H, so H swings
      with the axis (largest at the bottom, phi = 0): peak to peak 2 (w h)^4/120 of that
      part, C Omega cos(lambda) (1 - cos phi0) / H;
    * RK4 drains the swing's energy, N (w h)^6/72 of it after N steps (:func:`rk4_energy_drift`),
      and an energy dE exchanged with the rotor changes its momentum by dE / w3: relative
      C dE / H^2, with the swing's energy K0 (1 - cos phi0) = H Omega c (1 - cos phi0) the
      same part of H again.

    Measured at the defaults: 1.9e-9 against 8.8e-10 and 3.9e-9 for the two terms (the
    bottom's peak is 2.1x the first; the drift 0.44x the second, the energy bound's
    upper estimate); the first falls as h^4 (dt x 2 to x 1/4: 29, 15.5, 15.8 per halving), the
    drift as h^5 per period; checked at phi0 = 0.05 and 2.0 rad and over 16 periods.
    At large amplitude the swing's linear rate, not its fastest phase rate, is the one
    that fits (2.1e-9 at phi0 = 2 rad, where the fastest rate would give 8x that).

    Round-off, beside: 4 eps N (:func:`roundoff`) and the walk that the rotor couple's
    axial round-off drives (:func:`_spin_momentum_walk`, x SAFETY), which a fast rotor
    makes the drift (w3 h over about 100 rad)."""
    inertia, k0, kappa = _horizontal_terms(p)
    linear_rate = math.sqrt((k0 - kappa) / inertia)
    spin_momentum = p.rotor_axial_inertia * p.spin
    swing_part = (
        p.rotor_axial_inertia
        * _earth_rate(p)
        * math.cos(p.latitude)
        * (1 - math.cos(p.amplitude))
        / spin_momentum
    )
    invariant = 2 * rk4_phase_error(linear_rate, dt)
    drained = rk4_energy_drift(linear_rate, dt, _horizontal_nstep(p, dt))
    return SAFETY * (swing_part * (invariant + drained) + _spin_momentum_walk(p, dt)) + roundoff(
        _horizontal_nstep(p, dt)
    )


@register
class HorizontalGyrocompass(System):
    name = "gyrocompass"
    view_plot = Plot("joint", ("azimuth",), "azimuth of the gimbal")
    overlays = (
        Vector(
            "spin_axis",
            at="rotor",
            kind="angular_momentum",
            body="rotor",
            scale=lambda p: 0.35 / (p.rotor_axial_inertia * p.spin),
            unit="kg m^2/s",
            description="the rotor's angular momentum H, along its spin axis; I3 w draws 0.35 m",
        ),
        NORTH,
    )
    title = "Gyrocompass: spin axis held horizontal, free in azimuth"
    section = "7.14"
    tags = ("gyroscope", "core", "conservative", "rigid body", "rotating frame")
    model_file = "gyrocompass/horizontal.xml"
    Params = HorizontalParams
    named_elements = (
        "earth",
        "earth_spin",
        "station",
        "gimbal",
        "azimuth",
        "rotor",
        "spin",
        "azimuth_rate",
        "earth_rate",
        "rotor_rate",
        "key",
    )
    #: the 3-D view holds the station (east-north-up, turning with the Earth 27 m from its
    #: axis) fixed: the compass swings about the local meridian instead of orbiting
    view_frame = "station"
    notes = (
        "A rotor spinning about a horizontal axis that is free to turn about the vertical, on "
        "an Earth turning at $\\Omega$: the axis swings about the meridian as a pendulum "
        "swings about the vertical, $I_z \\ddot\\phi = -H \\Omega \\cos\\lambda \\sin\\phi$, "
        "$T = 2 \\pi \\sqrt{I_z/(H \\Omega \\cos\\lambda)}$ (7.14). $H$ is the ABSOLUTE spin "
        "momentum $C (\\dot\\sigma + \\Omega \\cos\\lambda \\cos\\phi)$, which the "
        "frictionless spin bearing keeps; the spin relative to the Earth changes as the "
        "axis swings. The Earth's rate also turns the rotor and gimbal with it and adds "
        "$-\\kappa \\sin\\phi \\cos\\phi$, $\\kappa = (\\Omega \\cos\\lambda)^2 (A_t + B - A_s)$: "
        "with $\\Omega$ exaggerated that is an order $\\Omega B/H$ correction to the period "
        "(here about $3 \\times 10^{-3}$), included in the "
        "prediction with the exact large-amplitude integral. Only the horizontal component "
        "of the Earth's rate directs the axis: at the poles there is none and the gyro has "
        "no preferred azimuth (its period grows as $1/\\sqrt{\\cos\\lambda}$); latitudes "
        "beyond ±85 deg are refused. The Earth is a hinge with $10^{16}$ kg m² started at "
        "$\\Omega$; the gyro's reaction changes $\\Omega$ by less than $10^{-13}$. "
        "Convergence: the period error falls as $h^4$ (RK4)."
    )
    quantities = (
        Quantity(
            "period",
            "s",
            "period of the azimuth swing about the meridian",
            "relative",
            lambda p, dt: _horizontal_period_tolerance(p, dt),
            "RK4 frequency error $5 (\\omega h)^4/120$ at the swing's fastest phase rate, plus the "
            "period shift of the amplitude RK4's energy loss removes, plus the rotor couple's "
            "round-off $\\epsilon C \\omega_3^2$: its random walk x SAFETY and its steady "
            "part's worst case (a stiffness error, the centre off the meridian)",
        ),
        Quantity(
            "period_over_book",
            "1",
            "$T / (2 \\pi \\sqrt{I_z/(H \\Omega \\cos\\lambda)})$: amplitude and "
            "$\\Omega^2$ effects",
            "relative",
            lambda p, dt: _horizontal_period_tolerance(p, dt),
            "as the period: the book's period is a closed form",
            presented=lambda p, period: period / _horizontal_book_period(p),
        ),
        Quantity(
            "jacobi_drift",
            "1",
            "$\\max |E_J - E_{J0}| / (H \\Omega \\cos\\lambda (1 - \\cos\\phi_0))$, "
            "$E_J = I_z \\dot{\\phi}^2/2 - K_0 \\cos\\phi - \\kappa \\sin^2\\phi/2$",
            "absolute",
            lambda p, dt: _jacobi_tolerance(p, dt),
            "RK4 energy loss $N (\\omega h)^6/72$ x SAFETY, plus the Earth's rate change "
            "$2 H/(I_E \\Omega)$, the rotor couple's round-off $\\epsilon C \\omega_3^2$ (its "
            "energy walk x SAFETY, its steady part's work $2 \\epsilon C \\omega_3^2 \\varphi_0$) "
            "and $E_J$'s own rounding $3 \\epsilon K_0$",
            presented=lambda p, swing: _jacobi_drift(p, *swing),
        ),
        Quantity(
            "spin_momentum_drift",
            "1",
            "$\\max |H - H_0| / H_0$, $H = C \\omega_3$ from the rotor's gyro sensor",
            "absolute",
            lambda p, dt: _spin_momentum_tolerance(p, dt),
            "$H = C (\\sigma' + \\Omega c \\cos\\varphi)$ is exact for the ODE; RK4 keeps a "
            "nearby $H$ that swings with the axis, peak to peak $2 (\\omega h)^4/120$ of "
            "$C \\Omega c (1 - \\cos\\varphi_0)/H$, and the swing energy it drains, "
            "$N (\\omega h)^6/72$, moves $H$ by $\\delta E/\\omega_3$; x SAFETY, plus "
            "round-off $4 \\epsilon N$, and the walk of the rotor couple's axial round-off, "
            "$0.1 \\epsilon \\omega_3 h \\sqrt{10 N}/6$ x SAFETY",
        ),
    )
    convergence = Convergence("period", factors=(1.0, 0.5, 0.25, 0.125), expected_order=4.0)

    def check(self, p: HorizontalParams) -> None:
        _check_common(p)
        inertia, k0, kappa = _horizontal_terms(p)
        if kappa >= k0 * (1 - math.sin(p.amplitude / 2) ** 2) or kappa >= k0:
            raise InputError(
                f"spin = {p.spin:g} rad/s is too low for earth_rate_scale = "
                f"{p.earth_rate_scale:g}: the Earth rate's couple on the turning rotor "
                f"(kappa = {kappa:.3g} N m) exceeds the gyroscopic one (H Omega cos(lambda) = "
                f"{k0:.3g} N m) and the axis does not seek north"
            )

    def edit(self, spec: mujoco.MjSpec, p: HorizontalParams) -> None:
        _place_station(spec, p.latitude, _earth_rate(p), p.g)
        # the rotor's transverse moment on the gimbal, but for the C/2 a rigid body needs
        # (the gimbal holds the spin axis along its y): the same equations of motion
        own, carried = _rotor_transverse_split(p)
        spec.body("rotor").inertia = [own, p.rotor_axial_inertia, own]
        spec.body("gimbal").inertia = [
            p.gimbal_inertia + carried,
            p.gimbal_inertia,
            p.gimbal_inertia + carried,
        ]
        spec.body("earth").inertia = [EARTH_INERTIA] * 3

    #: the period's estimated error the default step is chosen for (relative)
    accuracy = DEFAULT_ACCURACY

    def timestep(self, p: HorizontalParams) -> float:
        # from the period's own error model (phase and decay, horizontal_timestep): was 60
        # steps per radian-cycle of the fastest phase rate, (2 pi/60)^4/120 = 1.0e-6 of
        # phase error whatever the amplitude; near phi0 = pi the decay term dominates
        return horizontal_timestep(p, DEFAULT_ACCURACY)

    def timestep_for(self, p: HorizontalParams, accuracy: float | None) -> float:
        return horizontal_timestep(p, DEFAULT_ACCURACY if accuracy is None else accuracy)

    def duration(self, p: HorizontalParams) -> float:
        return p.periods * _horizontal_period(p)

    def initial_states(self, data: mujoco.MjData, p: HorizontalParams) -> Iterator[None]:
        omega = _earth_rate(p)
        data.joint("earth_spin").qvel = omega
        data.joint("azimuth").qpos = p.amplitude
        # absolute spin w3 = relative spin + the Earth rate's component on the axis
        data.joint("spin").qvel = p.spin - omega * math.cos(p.latitude) * math.cos(p.amplitude)
        yield

    def measure(self, trajectories: list[Trajectory], p: HorizontalParams) -> dict[str, float]:
        traj = trajectories[0]
        phi, rate = traj.sensor("azimuth"), traj.sensor("azimuth_rate")
        period = measure.period(measure.crossings(traj.time, phi, rate), per_crossing=0.5)
        spin_momentum = p.rotor_axial_inertia * traj.sensor("rotor_rate")[:, 1]
        return {
            "period": period,
            "period_over_book": period,  # presented as T / the book's period
            "jacobi_drift": (phi, rate),  # presented as E_J's drift (its terms are closed forms)
            "spin_momentum_drift": measure.relative_drift(spin_momentum),
        }

    def predict(self, p: HorizontalParams) -> dict[str, float]:
        inertia, _, _ = _horizontal_terms(p)
        period = _horizontal_period(p)
        book = theory.horizontal_period_gyroscopic(
            p.rotor_axial_inertia * p.spin, inertia, _earth_rate(p), p.latitude
        )
        return {
            "period": period,
            "period_over_book": period / book,
            "jacobi_drift": 0.0,
            "spin_momentum_drift": 0.0,
        }
