"""Scaled models of a full-scale gyrocompass (theory of models) (Housner & Hudson 1.8, 7.14):
the declaration of ``gyrocompass_scaled``; the family's shared helpers are in
``labs.gyrocompass.common``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from analytic import gyrocompass as theory
from labs.engine.errors import InputError
from labs.engine.overlays import Plot
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import (
    EPS,
    FLOOR,
    RK4_STAGE_WEIGHT,
    SAFETY,
    default_steps,
    rk4_phase_error,
)
from labs.gyrocompass.common import (
    LATITUDE_LIMIT,
    MAX_REST_TILT,
    PendulousParams,
    _amplitude_term,
    _book_period,
    _check_common,
    _compass,
    _damped_sinusoid_fit,
    _earth_rate,
    _edit_compass,
    _north,
    _pendulous_modes,
    _place_station_only,
    _rotor_couple_moment,
    _slow_amplitude_shift,
    _slow_responses,
    _swing_roundoff_walk,
    _write_mode,
)

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory

#: the copies in models/gyrocompass/scaled.xml and their Earth-rate scales over the largest
SCALED_COPIES = (("n1_", 1.0), ("n2_", 0.5), ("n4_", 0.25))


#: the scaled models' step: nutation frequency times step = 1.5. The nutation is not
#: excited (each copy starts on its slow mode) and RK4 damps it there (|R(1.5 i)| = 0.95
#: per step; stable below 2.83); the slow mode's RK4 error at this step is below 1e-10.
SCALED_NUTATION_STEP = 1.5


@dataclass(frozen=True)
class ScaledParams:
    spin: float = param(
        2000.0,
        unit="rad/s",
        min=100.0,
        max=5000.0,
        description="the prototype rotor's absolute spin $\\omega_3$; $H = C \\omega_3$",
    )
    rotor_axial_inertia: float = param(
        0.01, unit="kg m^2", min=1e-4, max=10.0, description="rotor's moment C about its spin axis"
    )
    rotor_transverse_inertia: float = param(
        0.005, unit="kg m^2", min=5e-5, max=10.0, description="rotor's moment B about a diameter"
    )
    case_mass: float = param(1.0, unit="kg", min=0.01, max=100.0, description="case mass m")
    pendulous_moment: float = param(
        0.06, unit="kg m", min=1e-4, max=10.0, description="m l of the prototype (kg m)"
    )
    case_inertia: float = param(
        0.005,
        unit="kg m^2",
        min=1e-5,
        max=10.0,
        description="the case's moment about its centre of mass",
    )
    gimbal_inertia: float = param(
        0.002,
        unit="kg m^2",
        min=1e-5,
        max=10.0,
        description="the azimuth gimbal's moment (isotropic)",
    )
    latitude: float = param(
        math.radians(45.0),
        unit="rad",
        min=-LATITUDE_LIMIT,
        max=LATITUDE_LIMIT,
        description="latitude $\\lambda$ (+-85 deg)",
    )
    g: float = param(
        9.81, unit="m/s^2", min=0.1, max=100.0, description="the prototype's gravity g"
    )
    earth_rate_scale: float = param(
        6400.0,
        unit="1",
        min=200.0,
        max=20000.0,
        description="n: the fastest model's Earth rate over the "
        "real one (the others run at n/2 and n/4); "
        "each model's gravity is g n_k",
    )
    amplitude: float = param(
        0.01,
        unit="rad",
        min=1e-3,
        max=0.05,
        description="initial azimuth of each model's axis from its rest, on the slow mode alone",
    )
    periods: float = param(
        1.2, unit="1", min=1.0, max=10.0, description="slow periods of the slowest model simulated"
    )


def _prototype(p: ScaledParams) -> PendulousParams:
    """The full-scale compass: the real Earth rate, the prototype's g."""
    return _copy(p, 1.0)


def _copy(p: ScaledParams, scale: float) -> PendulousParams:
    """A scaled model: Earth rate x scale, gravity x scale, rotor and case unchanged."""
    return PendulousParams(
        spin=p.spin,
        rotor_axial_inertia=p.rotor_axial_inertia,
        rotor_transverse_inertia=p.rotor_transverse_inertia,
        case_mass=p.case_mass,
        pendulous_moment=p.pendulous_moment,
        case_inertia=p.case_inertia,
        gimbal_inertia=p.gimbal_inertia,
        latitude=p.latitude,
        earth_rate_scale=scale,
        amplitude=p.amplitude,
        tilt_damping=0.0,
        g=p.g * scale,
        periods=p.periods,
    )


def _copies(p: ScaledParams) -> list[tuple[str, PendulousParams]]:
    return [(prefix, _copy(p, p.earth_rate_scale * ratio)) for prefix, ratio in SCALED_COPIES]


def _model_law(q: PendulousParams) -> float:
    """sqrt(m g l Omega cos(lambda) / H) (1/s): Pi_T = T x this (1.8)."""
    return math.sqrt(
        q.pendulous_moment
        * q.g
        * _earth_rate(q)
        * math.cos(q.latitude)
        / (q.rotor_axial_inertia * q.spin)
    )


def _exact_period(q: PendulousParams) -> float:
    """The exact linearized slow period with the pendulum-like amplitude shift."""
    return _compass(q).slow_period() * _slow_amplitude_shift(q)


#: the scale, in units of eps R W, of the couple a copy's positions' round-off leaves on
#: its azimuth's hinge at each step (:func:`_positions_walk`), read from the period
#: errors: |error|/(sqrt(3/5) S_phi H eps R W/(w phi0 sqrt(N))) measured 0.0001 to 0.094
#: (median 0.010, rms 0.022) over 90 copies at 15 points (the defaults, pendulous_moment =
#: 1 kg m, accepted_points(gyrocompass_scaled, 4, seed=7)[0, 1], (4, 8)[0], (4, 9)[0-3],
#: (4, 942)[0], (4, 944)[1], (4, 945)[1, 3], (4, 947)[0, 2]) at h and h/2. The walk is a
#: scale, not a bound, as the rotor couple's (its errors up to 1.47 of it): 0.08 puts the
#: largest at 1.5 of the walk (0.001 to 1.5, median 0.17), SAFETY x the walk above each.
#: Why a few hundredths of eps R W, and not eps R W (the weight's lever off by eps R), is
#: not derived
POSITIONS_COUPLE_RMS = 0.08


def _positions_walk(p: ScaledParams, q: PendulousParams, dt: float) -> float:
    """The scale of a copy's period error from its positions' round-off (relative), a random
    walk: sqrt(3/5) POSITIONS_COUPLE_RMS S_phi eps R W/(w phi0 sqrt(N)), S_phi the slow
    swing's response to a couple-impulse on the azimuth's hinge (:func:`labs.gyrocompass.
    common._slow_responses`), R_k = g_k cos(lambda)/Omega_k^2 the copy's distance from its
    Earth's axis (2e5 m for the fastest model at the defaults, 8e5 m for the slowest), W_k =
    (m + PIVOT_MASSES) g_k (R_k W_k is the same for the three copies: R_k g_k does not
    depend on n_k). The walk of :func:`labs.gyrocompass.common._swing_roundoff_walk`, eps R
    W/(H w phi0 sqrt(N)), with the couple's kicks read through the azimuth's response and the
    line fit's statistics as in :func:`_couple_walk`.

    That walk took the book's gyroscopic response 1/H to a couple, and a couple eps R W;
    the slow swing answers a couple on the azimuth by S_phi, 1/(M_phi w) where the Earth
    rate's own stiffness holds the swing: S_phi H is 23 at the defaults (57 to 80 at
    pendulous_moment = 1 kg m), about which that walk had been measured (0 to 1.2 of it,
    median 0.3), but 0.6 to 10 at the points
    where the tolerances were 500 to 2500 times their errors (accepted_points(4, seed=8)[0]:
    m = 80 kg, S_phi H = 0.58 to 1.16; 0.001 to 0.033 of that walk). Over the 90 copies
    measured for POSITIONS_COUPLE_RMS |error|/that walk ranged 0.001 to 4.0 (2.4 at seed 9
    [0] at h/2, its mean's margin 1.9) and fell with S_phi H; over S_phi H it spreads 9x
    from its median to its largest, and |error|/this walk is 0.001 to 1.5, median 0.17.
    At the tilt's response S_theta (1e-6/H to 1/H at those points) it does not collapse. The
    errors change sign and size at random when the step is halved (seed 8 [0]: -4.3e-7,
    -1.8e-7, -1.2e-6 at h; -6.9e-7, -1.2e-6, +6.8e-6 at h/2): round-off, not RK4's h^4."""
    response_over_gyroscopic = _slow_responses(q)[0] * q.rotor_axial_inertia * q.spin
    gyroscopic_walk = _swing_roundoff_walk(q, default_steps(p, dt))
    return math.sqrt(3 / 5) * POSITIONS_COUPLE_RMS * response_over_gyroscopic * gyroscopic_walk


#: the root mean square, in units of eps J w3^2, of the round-off one evaluation of
#: MuJoCo's rotor couple leaves on a hinge (J :func:`labs.gyrocompass.common.
#: _rotor_couple_moment`), drawn anew as the Earth turns between RK4's stages: measured
#: 0.29 to 0.37 on the azimuth's hinge where m_r d^2 is J (at accepted_points(
#: gyrocompass_scaled, 2, seed=946)[0] and with its m x 1/4, x 4 or m l/4), 0.31 to 0.46
#: where C is (labs.gyrocompass.common._rotor_couple_walk); the largest, rounded up
ROTOR_COUPLE_RMS = 0.5


def _couple_walk(p: ScaledParams, q: PendulousParams, dt: float) -> float:
    """The scale of a copy's period error from the round-off of its rotor's couple
    (relative), a random walk: sqrt(3/5) ROTOR_COUPLE_RMS S eps J w3^2 RK4_STAGE_WEIGHT/
    (phi0 w sqrt(N)), S = hypot(S_phi, S_theta) (:func:`labs.gyrocompass.common.
    _slow_responses`), J = C + m_r d^2 (:func:`labs.gyrocompass.common.
    _rotor_couple_moment`: the rotor's 1 kg sits d = m l/(m + 4 kg) from its tree's centre
    of mass, about which MuJoCo takes its inertia).

    Each RK4 stage leaves ROTOR_COUPLE_RMS eps J w3^2 (rms) on each hinge; a step adds h
    times RK4's weighted sum of four, which kicks the swing's complex amplitude by S times
    it, its phase by 1/sqrt(2) of that over phi0 (the kicks' directions random against the
    swing's phase). A least-squares line through the phase's walk of N such kicks over the
    run's length N h has a slope off by sqrt(6 N/5) times a kick over N h: the period by
    that over w. An estimate, not a bound (a statistic of many steps). Measured |error|/
    this at accepted_points(2, seed=946)[0] (the models' periods 3.6e-7 at most, 8x the
    whole couple C w3^2 in phase; 3064 steps): 0.06 to 1.19 over its three models at h,
    h/2 and h/4, at random with the step, and the errors in proportion to w3^2 at a fixed
    H (3.75e-7, 1.0e-7, 2.2e-8 at most at w3 x 1, 1/2, 1/4: m_r d^2 w3^2, not C w3^2);
    with the Earth's mass 1e6 kg at the pivot (d = 9e-6 m) 20x to 50x smaller. Over 57
    copies (that point at 2.5 and 10 periods, N = 990 to 15 831, w3 x 1/2 and 1/4 with H
    held, m/4, m l/4; h to h/4) 0.05 to 1.47, median 0.46, 89 % below 1. At the defaults
    (m_r d^2 1.4 % of C) it is far under the positions' walk (:func:`_positions_walk`:
    4.3e-13 against 1.2e-7 at the fastest model)."""
    slow, _ = _pendulous_modes(q)
    response = math.hypot(*_slow_responses(q))
    couple = EPS * _rotor_couple_moment(q) * q.spin**2
    kick = ROTOR_COUPLE_RMS * response * couple * RK4_STAGE_WEIGHT / q.amplitude
    return math.sqrt(3 / 5) * kick / (slow.imag * math.sqrt(default_steps(p, dt)))


def _roundoff_walk(p: ScaledParams, q: PendulousParams, dt: float) -> float:
    """The scale of a copy's period error from round-off (relative): its positions' walk
    (:func:`_positions_walk`) and its rotor couple's (:func:`_couple_walk`), independent,
    in quadrature."""
    return math.hypot(_positions_walk(p, q, dt), _couple_walk(p, q, dt))


def _systematic(q: PendulousParams, dt: float) -> float:
    """A copy's period error that does not average (relative): RK4's phase error at the
    slow rate x SAFETY, the start's offset from the periodic orbit
    (:func:`labs.gyrocompass.common._amplitude_term`) and the floor."""
    slow, _ = _pendulous_modes(q)
    return SAFETY * rk4_phase_error(abs(slow), dt) + _amplitude_term(q, dt, on_orbit=False) + FLOOR


def _mean_tolerance(p: ScaledParams, dt: float) -> float:
    """The mean of the copies' period errors (relative): their systematic parts' mean, and
    SAFETY x their independent random walks added in quadrature over 3
    (:func:`_roundoff_walk`)."""
    copies = [q for _, q in _copies(p)]
    walks = [_roundoff_walk(p, q, dt) for q in copies]
    systematic = sum(_systematic(q, dt) for q in copies) / len(copies)
    return systematic + SAFETY * math.sqrt(sum(w * w for w in walks)) / len(copies)


def _spread_tolerance(p: ScaledParams, dt: float) -> float:
    """The spread of the copies' period errors (absolute): the largest and the smallest may
    err oppositely, so the two largest systematic parts added, and SAFETY x the two
    largest random walks in quadrature (the copies' round-off is independent)."""
    copies = [q for _, q in _copies(p)]
    walks = sorted(_roundoff_walk(p, q, dt) for q in copies)[-2:]
    systematic = sorted(_systematic(q, dt) for q in copies)[-2:]
    return sum(systematic) + SAFETY * math.sqrt(sum(w * w for w in walks))


#: the largest spread of the corrected periods (its tolerance, from round-off) the lab
#: accepts, against the raw spread the correction removes: beyond it the corrected
#: readings cannot show that the correction works (at the defaults 6.9e-5 of it; one
#: seeded point, g = 94 m/s^2 at earth_rate_scale 320 with a 0.09 mm deep pendulum, read
#: its period 1 % off from round-off over 4.5 periods, a spread tolerance 0.68 of the
#: distortion)
MAX_BLUR = 0.1


def _scaled_tolerance(p: ScaledParams, dt: float) -> float:
    """The largest of the copies' period tolerances, systematic and random (informational
    quantities' scale)."""
    return max(_systematic(q, dt) + SAFETY * _roundoff_walk(p, q, dt) for _, q in _copies(p))


def _raw_ideal(p: ScaledParams) -> float:
    """The full-scale period at the run's amplitude phi0 (s): the prototype's linear period
    times the fastest model's amplitude shift T(phi0)/T_lin (harmonic balance). The
    models' swing carries that shift (1 + phi0^2/16 in the gyroscopic limit) whatever n:
    measured against the linear period alone, the raw reading's gap kept it as a floor
    that does not fall with n (phi0 = 0.029 rad, n = 10 670: 1.46e-5 beside a distortion
    of 1.77e-5, and the study read order 0.55). The prototype's own shift differs from
    the model's by the distortion's share, first order in n like the rest of the gap."""
    _, top = _copies(p)[0]
    return _compass(_prototype(p)).slow_period() * _slow_amplitude_shift(top)


def _linear_distortion(p: ScaledParams) -> float:
    """The fastest model's distortion from the linearization, |T_n Pi-scaled / T_prototype
    - 1| on linear periods (the amplitude shift is the ideal's too: :func:`_raw_ideal`)."""
    _, top = _copies(p)[0]
    implied = _compass(top).slow_period() * _model_law(top) / _model_law(_prototype(p))
    return abs(implied / _compass(_prototype(p)).slow_period() - 1)


def _raw_tolerance(p: ScaledParams, dt: float) -> float:
    """The uncorrected model law carries the fastest model's distortion, which the
    linearization gives (:func:`_linear_distortion`); plus the period tolerance."""
    return _linear_distortion(p) + _scaled_tolerance(p, dt)


#: the share of the convergence study's slack on the order (ORDER_SLACK = 0.3,
#: labs/engine/compare.py) that the distortion's own departure from n^1 over the ladder may
#: take; the rest is the measurement's (the periods' errors, 1e-8 to 1e-6 of a distortion
#: of 1e-5 to 1 at the seeded points)
DISTORTION_ORDER_SHARE = 0.5


def _scaled_pi(p: ScaledParams, periods: list[float]) -> tuple[np.ndarray, np.ndarray]:
    """(raw, corrected) Pi_T of the copies from their periods."""
    prototype = _compass(_prototype(p))
    f_prototype = theory.distortion_factor(prototype)
    raw, corrected = [], []
    for (_, q), period in zip(_copies(p), periods, strict=True):
        pi = period * _model_law(q)
        # the model's distortion, with the amplitude shift its period carries
        f_model = _exact_period(q) / _book_period(q)
        raw.append(pi)
        corrected.append(pi * f_prototype / f_model)
    return np.array(raw), np.array(corrected)


def _scaled_readings(p: ScaledParams, periods: list[float]) -> dict[str, float]:
    raw, corrected = _scaled_pi(p, periods)
    law = _model_law(_prototype(p))
    return {
        "full_scale_period": float(np.mean(corrected)) / law,
        "dimensionless_period": float(np.mean(corrected)),
        "corrected_spread": float(np.ptp(corrected) / np.mean(corrected)),
        "raw_spread": float(np.ptp(raw) / np.mean(raw)),
        "raw_full_scale_period": float(raw[0]) / law,
    }


_MEAN_REASON = (
    "each model's period error: RK4's phase error $5 (\\omega h)^4/120$ at the slow rate, "
    "the start's offset from the periodic orbit, and round-off, a random walk: the bodies "
    "sit $R$ from their Earth's axis, so each step's couple on the azimuth errs by a few "
    "hundredths of $\\epsilon R W$ ($W$ the weight on the pivot; 0.08 as measured), "
    "the period by $\\sqrt{3/5}\\, 0.08\\, \\epsilon R W "
    "S_\\varphi/(\\omega \\varphi_0 \\sqrt{N})$ over $N$ steps ($S_\\varphi$ the slow "
    "swing's response to a couple on the azimuth, $1/H$ in the book's limit; measured "
    "0.001 to 1.5 of it, median 0.17, 90 copies at 15 points and 2 steps), and the "
    "rotor couple's, "
    "$\\epsilon (C + m_r d^2) \\omega_3^2$ at each RK4 stage ($d$ the rotor's distance "
    "from its tree's centre of mass, about which MuJoCo takes its inertia; measured 0.05 "
    "to 1.5 of its walk, median 0.46, 57 copies at 7 points), in quadrature, x5; the three "
    "models' walks in quadrature over 3"
)

#: the scaled lab's quantities, each a reading of the copies' periods
SCALED_QUANTITIES = (
    "full_scale_period",
    "dimensionless_period",
    "corrected_spread",
    "raw_spread",
    "raw_full_scale_period",
)


def _scaled_reading(name: str) -> Callable[[Any, Any], float]:
    """The quantity ``name`` read from the copies' measured periods (the model law and the
    distortion corrections are closed forms, applied at the comparison)."""

    def reading(p: ScaledParams, periods: list[float]) -> float:
        return _scaled_readings(p, periods)[name]

    return reading


@register
class ScaledGyrocompass(System):
    name = "gyrocompass_scaled"
    view_plot = Plot("joint", ("n1_azimuth",), "azimuth of the first compass's gimbal")
    overlays = (_north(SCALED_COPIES[0][0]),)
    title = "Scaled models of a full-scale gyrocompass (theory of models)"
    section = "1.8, 7.14"
    tags = ("gyroscope", "course", "dimensional analysis", "rotating frame")
    model_file = "gyrocompass/scaled.xml"
    Params = ScaledParams
    #: the other lab of the theory of models: the pendulum's period group over scaled copies
    related = ("pendulum_similarity",)
    named_elements = tuple(
        prefix + name
        for prefix, _ in SCALED_COPIES
        for name in (
            "earth",
            "earth_spin",
            "station",
            "gimbal",
            "azimuth",
            "case",
            "tilt",
            "rotor",
            "spin",
            "azimuth_rate",
            "pendulum",
        )
    ) + ("key",)
    #: the view holds the fastest model's station fixed; the slower models' stations turn
    #: with their own Earths, up to 8e5 m away, out of the picture
    view_frame = SCALED_COPIES[0][0] + "station"
    notes = (
        "A full-scale pendulous compass (here $H = 20$ kg m²/s, $m l = 0.06$ kg m: an "
        "85-minute "
        "period at 45 deg) cannot be simulated at the real Earth rate: its nutation is a "
        "million times faster than its north-seeking swing. The theory of models (1.8) says "
        "what a faster model must keep: the period group "
        "$\\Pi_T = T \\sqrt{m g l \\Omega \\cos\\lambda/H}$ is $2\\pi$ for every compass "
        "whose other groups are small. Three models run side by side with the Earth turning "
        "$n$, $n/2$ and $n/4$ times faster and gravity scaled with it (a centrifuge model), "
        "so that $\\Omega \\cos\\lambda\\, H/(m g l)$ stays the prototype's and $T$ scales as "
        "$1/n$. The groups that the scaling changes, the slow motion's inertia "
        "$M_\\phi m g l/H^2$ and the Earth rate against the spin, $\\Omega J/H$, both grow "
        "as $n$: the raw $\\Pi_T$ of the models differs by 4 % between $n/4$ and $n$ "
        "($n = 6400$). Corrected by the exact linearization "
        "($\\Pi_T f_{prototype}/f_{model}$, $f$ the period over the book's), the three "
        "agree to $4 \\times 10^{-8}$ and give the full-scale period; what is left is "
        "round-off, a random walk: the models' stations sit $2$ to $8 \\times 10^5$ m from "
        "their Earths' axes, where positions carry $\\epsilon R$ ($10^{-10}$ m) of it. "
        "Read with the book's model law alone, the fastest model's period maps to a "
        "full-scale period 5 % long; the convergence study halves n and shows that "
        "error falling as $n^1$ (order 1): the distortion is first order in $\\Omega/s$."
    )
    quantities = (
        Quantity(
            "full_scale_period",
            "s",
            "the prototype's period from the models' corrected $\\Pi_T$ (mean of the "
            "three), $T = \\Pi_T / \\sqrt{m g l \\Omega_E \\cos\\lambda / H}$",
            "relative",
            lambda p, dt: _mean_tolerance(p, dt),
            _MEAN_REASON,
            presented=_scaled_reading("full_scale_period"),
        ),
        Quantity(
            "dimensionless_period",
            "1",
            "mean corrected $\\Pi_T$ of the models",
            "relative",
            lambda p, dt: _mean_tolerance(p, dt),
            "as the full-scale period: " + _MEAN_REASON,
            presented=_scaled_reading("dimensionless_period"),
        ),
        Quantity(
            "corrected_spread",
            "1",
            "(max - min)/mean of the corrected $\\Pi_T$",
            "absolute",
            lambda p, dt: _spread_tolerance(p, dt),
            "the largest and the smallest period may err oppositely: the two largest "
            "systematic parts added, and $5 \\times$ the two largest round-off walks "
            "(the positions' $\\sqrt{3/5}\\, 0.08\\, \\epsilon R W S_\\varphi/(\\omega "
            "\\varphi_0 \\sqrt{N})$ and the rotor couple's) in quadrature (independent)",
            presented=_scaled_reading("corrected_spread"),
        ),
        Quantity(
            "raw_spread",
            "1",
            "(max - min)/mean of the raw $\\Pi_T$: the distortion",
            "absolute",
            lambda p, dt: _spread_tolerance(p, dt),
            "informational: the distortion, the raw $\\Pi_T$'s gap to exact similarity; its "
            "error against the linearization is the fastest and the slowest model's period "
            "errors' difference, the same two round-off walks the corrected spread grades "
            "(at the defaults they nearly cancel: 7e-9 against their scale 2e-7); the "
            "tolerance is the corrected spread's",
            graded=False,
            presented=_scaled_reading("raw_spread"),
        ),
        Quantity(
            "raw_full_scale_period",
            "s",
            "the full-scale period read from the fastest model with the book's model law alone",
            "relative",
            lambda p, dt: _raw_tolerance(p, dt),
            "informational: the gap of the book's model law alone to the full scale at "
            "the run's amplitude (the prototype's linear period times the fastest model's "
            "amplitude shift; the fastest model's distortion from the linearization, plus "
            "the period tolerance, is the expected size); the corrected reading is graded, "
            "and this gap's convergence (order 1 in the Earth-rate scale) is the graded check",
            graded=False,
            presented=_scaled_reading("raw_full_scale_period"),
        ),
    )
    #: the Earth-rate scale at 2, 1, 1/2 x the default: observed order 0.97 (local slopes
    #: 0.96, 0.98), 0.93 at a seeded in-range point, where 1, 1/2, 1/4 read 0.99 and 0.96
    #: at 2.3 times the rungs' steps (a model's run lengthens as its scale falls: the 1/4 rung
    #: was 16 238 steps). Refused where the distortion is not first order in n
    #: (:meth:`convergence_at`)
    convergence = Convergence(
        "raw_full_scale_period",
        factors=(2.0, 1.0, 0.5),
        expected_order=1.0,
        parameter="earth_rate_scale",
    )

    def check(self, p: ScaledParams) -> None:
        for _, q in _copies(p) + [("", _prototype(p))]:
            _check_common(q)
            _, _, stiffness = _compass(q).linearized()
            if np.any(np.linalg.eigvalsh(stiffness) <= 0):
                raise InputError(
                    f"earth_rate_scale = {p.earth_rate_scale:g} is too large for spin = "
                    f"{p.spin:g} rad/s: a scaled model has no stable rest on the meridian"
                )
        # the models' rest tilt is the prototype's (H Omega sin(lambda)/(m g l) keeps its
        # value under the scaling); beyond MAX_REST_TILT the pendulous labs refuse it too
        _, tilt = _compass(_copies(p)[0][1]).equilibrium()
        if abs(tilt) > MAX_REST_TILT:
            raise InputError(
                f"spin = {p.spin:g} rad/s is too high for pendulous_moment = "
                f"{p.pendulous_moment:g} kg m at this latitude: the pendulum holds the models' "
                f"axes at a tilt of {math.degrees(tilt):.0f} deg (at most "
                f"{math.degrees(MAX_REST_TILT):.0f}, as for the pendulous compass): no longer a "
                "compass with a near-horizontal axis; raise pendulous_moment or lower spin"
            )
        # round-off must not blur the models' periods as much as the distortion the
        # correction removes (the raw spread): a corrected spread that could be a tenth of
        # it shows nothing
        blur = _spread_tolerance(p, self.timestep(p))
        distortion = self.predict(p)["raw_spread"]
        if blur > MAX_BLUR * distortion:
            _, slowest = _copies(p)[-1]
            radius = slowest.g * math.cos(p.latitude) / _earth_rate(slowest) ** 2
            raise InputError(
                f"round-off blurs the models' periods: their stations sit up to {radius:.2g} m "
                f"from their Earth's axis (R = g cos(lambda)/(n Omega^2)), and positions "
                f"there carry {EPS * radius:.2g} m of round-off against the pendulum's depth "
                f"{p.pendulous_moment / p.case_mass:.2g} m, so the corrected periods' spread "
                f"may reach {blur:.2g}, more than {MAX_BLUR:g} of the distortion "
                f"{distortion:.2g} the correction removes; raise earth_rate_scale, amplitude "
                "or pendulous_moment / case_mass, or lower g"
            )

    def edit(self, spec: mujoco.MjSpec, p: ScaledParams) -> None:
        copies = _copies(p)
        g_max = max(q.g for _, q in copies)
        spec.option.gravity = [0.0, 0.0, -g_max * math.sin(p.latitude)]
        for prefix, q in copies:
            _place_station_only(spec, q.latitude, _earth_rate(q), q.g, prefix)
            _edit_compass(spec, q, prefix, gravity_fraction=q.g / g_max)

    def timestep(self, p: ScaledParams) -> float:
        fastest = max(abs(_pendulous_modes(q)[1]) for _, q in _copies(p))
        return SCALED_NUTATION_STEP / fastest

    def duration(self, p: ScaledParams) -> float:
        return p.periods * max(_compass(q).slow_period() for _, q in _copies(p))

    def initial_states(self, data: mujoco.MjData, p: ScaledParams) -> Iterator[None]:
        for prefix, q in _copies(p):
            _write_mode(data, q, 0, p.amplitude, prefix)
        yield

    def _readings(self, p: ScaledParams, periods: list[float]) -> dict[str, float]:
        return _scaled_readings(p, periods)

    def measure(self, trajectories: list[Trajectory], p: ScaledParams) -> dict[str, float]:
        traj = trajectories[0]
        periods = []
        for prefix, _ in SCALED_COPIES:
            fit = _damped_sinusoid_fit(
                traj.time, traj.sensor(prefix + "azimuth"), traj.sensor(prefix + "azimuth_rate")
            )
            periods.append(2 * math.pi / fit["omega"])
        # the raw periods; each quantity presents its reading of them
        return {name: periods for name in SCALED_QUANTITIES}

    def predict(self, p: ScaledParams) -> dict[str, float]:
        prototype = _compass(_prototype(p))
        readings = self._readings(p, [_exact_period(q) for _, q in _copies(p)])
        return {
            **readings,
            "full_scale_period": prototype.slow_period(),
            "dimensionless_period": prototype.slow_period() * _model_law(_prototype(p)),
            "corrected_spread": 0.0,
            "raw_full_scale_period": _raw_ideal(p),
        }

    def convergence_at(self, p: ScaledParams) -> Convergence:
        """The study halves n: its gap falls as n^1 while the distortion is first order in
        the groups the scaling changes, M m g l/H^2 and Omega J/H (both grow as n). Where
        they are not small, the fastest model's swing is no longer the gyroscopic one (its
        period tends to a pendulum's, as 1/sqrt(g n), and the gap grows as n^0.5): at n =
        9947, latitude 1.42 the model law read 90x the full-scale period and every ladder
        0.51. Refused there, from the linearized distortion's slope over the ladder's rungs
        (each rung also checked as a run of its own)."""
        from labs.engine.compare import ORDER_SLACK

        study = self.convergence
        distortions = []
        for factor in study.factors:
            rung = dataclasses.replace(p, earth_rate_scale=p.earth_rate_scale * factor)
            try:
                self.checked(rung)
            except InputError as error:
                raise InputError(
                    f"the convergence study's rung at earth_rate_scale = "
                    f"{rung.earth_rate_scale:g} ({factor:g} x the point's) is refused: {error}"
                ) from None
            distortions.append(_linear_distortion(rung))
        scales = [p.earth_rate_scale * factor for factor in study.factors]
        slope = float(np.polyfit(np.log(scales), np.log(distortions), 1)[0])
        if abs(slope - study.expected_order) > DISTORTION_ORDER_SHARE * ORDER_SLACK:
            middle = _linear_distortion(p)
            raise InputError(
                f"earth_rate_scale = {p.earth_rate_scale:g} is beyond the first-order theory "
                f"of models for these inertias and spin = {p.spin:g} rad/s: the fastest "
                f"model's period read with the book's model law is {1 + middle:.3g} times the "
                f"full scale's, and that gap grows as n^{slope:.2f} over the study's rungs "
                f"(n^1 needs small distortion groups M m g l/H^2 and Omega J/H); the "
                "convergence study cannot show its order here: lower earth_rate_scale, or raise "
                "spin or rotor_axial_inertia (H)"
            )
        return study
