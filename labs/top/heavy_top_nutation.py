"""Heavy top released: nutation bounds, period and mean precession (Housner & Hudson 7.13): the
declaration of ``heavy_top_nutation``; the family's shared helpers are in
``labs.top.common``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from analytic import top as theory
from labs.engine import measure
from labs.engine.errors import InputError
from labs.engine.system import Convergence, Quantity, System, register
from labs.engine.tolerance import (
    DEFAULT_ACCURACY,
    EPS,
    FLOOR,
    SAFETY,
    default_steps,
    rk4_energy_drift,
    rk4_phase_error,
    roundoff_over_run,
    run_scale,
)
from labs.top.common import (
    _TOP_ELEMENTS,
    DEFAULT_WH,
    TopBody,
    _check_body,
    _drift_quantities,
    _edit_top,
    _i1,
    _momentum_scale,
    _start,
    _top_overlays,
    gravity_exchange_drift,
    initial_momentum,
    model_top,
    refined_ends,
    scan_top,
    state_param,
    tilt_crossings,
    top_signals,
    transverse_energy_drift,
    transverse_momentum_drift,
    vertical_from_energy,
)

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory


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
        description="$\\omega_3$, the spin component along the axis",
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
        10.0,
        unit="1",
        min=2.0,
        max=200.0,
        description="nutation periods simulated",
        run_length=True,
    )


#: the convergence study's ladders, nearest the default first (factors of the step, within
#: budget.COARSEST_FACTOR): where the step is far finer than the error model needs (a
#: thrown top, I3 w3 / (I1 w_perp) ~ 1e-5, whose step the overstating bound of
#: :func:`_step_estimate` sets) the default ladder's rungs all read round-off (9.8e-12,
#: 3.0e-12, 8.5e-13, 1.05e-11 at a seeded point of 3e5 steps), and the ladder moves up
STUDY_LADDERS = (
    (4.0, 2.0, 1.0, 0.5),
    (8.0, 4.0, 2.0, 1.0),
    (16.0, 8.0, 4.0, 2.0),
    (30.0, 15.0, 7.5),
)
#: the finest rung's estimated error over the round-off bound 4 eps N (a worst case: the
#: round-off measured there was 1e-11 against a bound of 2.7e-10 at 3e5 steps) the study
#: needs: 3 keeps the error 50x or more above the round-off measured
STUDY_FLOOR_MARGIN = 3.0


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


def _largest_spin_rate(p: NutationParams) -> float:
    """A bound on |w| over the run [rad/s]: sqrt(w3^2 + (2 T_max - I3 w3^2)/I1), w3 the
    conserved spin and T_max = T0 + m g l (cos theta0 - cos theta_max) the kinetic energy
    where the top is lowest (E = T + m g l cos(theta) is conserved; moments about the
    tip), all of it but the spin's in the transverse I1 (w1^2 + w2^2)/2."""
    i1 = _i1(p)
    transverse = i1 * (p.tilt_rate**2 + (p.precession_rate * math.sin(p.tilt)) ** 2)
    fall = p.mass * p.g * p.arm * (math.cos(p.tilt) - math.cos(_nutation(p).theta_max))
    return math.sqrt(p.spin**2 + (transverse + 2 * max(0.0, fall)) / i1)


def _axial_share(p: NutationParams) -> float:
    """min(1, I3 |w|max/|H|): the share of |H| the axial momentum's reading errs on
    (labs/top/common.py axial_tolerance), |w|max :func:`_largest_spin_rate`."""
    scale = _momentum_scale(_i1(p), p.inertia_axial, p.spin, p.tilt, p.precession_rate, p.tilt_rate)
    return min(1.0, p.inertia_axial * _largest_spin_rate(p) / scale)


#: the released top's measured constant over the rate estimate: a slender top below its
#: sleeping spin released near the vertical (I3 = 0.00114, g = 12.3, tilt 0.11: it
#: lingers near the unstable upright each cycle) erred by 6.3x (theta_min, the mean
#: precession) the SAFETY-less estimate, past SAFETY = 5; 2 over SAFETY covers it
RELEASED_TOP_FACTOR = 2.0


def _nutation_ratio(p: NutationParams) -> float:
    """Predicted mean precession over the gyroscopic approximation: carries the mean
    rate's relative error into the approximation's error."""
    return abs(
        _nutation(p).mean_precession_rate
        / theory.gyroscopic_precession(p.inertia_axial, p.mass, p.g, p.arm, p.spin)
    )


def _tilt_sensitivity(p: NutationParams) -> tuple[float, float]:
    """|d ln T / d theta0| and |d ln (mean phi') / d theta0| (1/rad), by central
    differences of the closed form.

    RK4's error moves the nutation's bounds a little each cycle (by up to the bounds'
    tolerance); the period and the mean precession follow them with these slopes. For a
    fast top they are small; for a top below the sleeping spin released near the vertical
    they are large (the top lingers near the unstable upright position for a time that
    goes as ln(1/theta_min)): measured 25x the plain rate estimate at theta0 = 0.11 rad.
    Only the step's estimate (:func:`_step_estimate`) uses it now: the tolerances take the
    bounds' move from the drifted integrals (:func:`_drift_moves`).
    """
    step = 1e-6
    return _log_slopes(
        dataclasses.replace(p, tilt=p.tilt + step), dataclasses.replace(p, tilt=p.tilt - step), step
    )


def _gravity_sensitivity(p: NutationParams) -> tuple[float, float]:
    """|d ln T / d ln g| and |d ln (mean phi') / d ln g| [1], by central differences of
    the closed form over a relative change of 1e-6 in g: how strongly the period and the
    mean precession answer a small error in the gravity moment's effect, the part of the
    motion gravity drives (its within-cycle exchange, whose RK4 error goes as the body's
    largest angular speed, :func:`_largest_speed`)."""
    step = 1e-6
    return _log_slopes(
        dataclasses.replace(p, g=p.g * (1 + step)), dataclasses.replace(p, g=p.g * (1 - step)), step
    )


def _log_slopes(up: NutationParams, down: NutationParams, step: float) -> tuple[float, float]:
    """|d ln T| and |d ln (mean phi')| over the change 2 ``step`` from ``down`` to ``up``,
    central differences of the closed form :func:`analytic.top.nutation`."""
    up_top, down_top = _nutation(up), _nutation(down)
    period = abs(math.log(up_top.period / down_top.period)) / (2 * step)
    ratio = up_top.mean_precession_rate / down_top.mean_precession_rate
    return period, abs(math.log(abs(ratio))) / (2 * step)


def _largest_speed(p: NutationParams) -> float:
    """|w| at the bounds, the larger, hypot(phi' sin(theta), w3) [rad/s] (theta' = 0
    there)."""
    n = _nutation(p)
    bounds = (math.cos(n.theta_min), math.cos(n.theta_max))
    return max(
        math.hypot((n.b - n.a * u) / (1 - u * u) * math.sqrt(1 - u * u), p.spin) for u in bounds
    )


def _transverse_gain(p: NutationParams) -> float:
    """nu T / (2 pi), at least 1, nu the transverse w's rate in the body
    (:func:`_transverse_rate`): the nutation is the beat of the transverse motion against
    the gravity moment turning in the body, so RK4's relative phase error at nu is
    magnified by nu over the nutation frequency [1] (the body rate psi' in place of nu
    overstates a thrown top's, whose psi' near the vertical is a coordinate rate:
    1.1e3 rad/s against nu = 18 at a seeded point, the period's tolerance 6.9e6 times
    its error there)."""
    return max(1.0, _transverse_rate(p) * _nutation(p).period / (2 * math.pi))


def _loop_gain(p: NutationParams) -> float:
    """|phi'| at the bounds, the larger, over 2 pi |mean phi'| [1]: how many times the
    mean precession's advance over a nutation the axis's loop in azimuth is wide (its
    swing in phi is about max|phi'| T/(2 pi)). 2.2e7 at the lead's hunt point of seed
    920 (a thrown oblate top, phi' to 36 rad/s about a mean of 2.6e-7), 4.8e4 at seed
    904's."""
    n = _nutation(p)
    swept = max(
        abs((n.b - n.a * u) / (1 - u * u)) for u in (math.cos(n.theta_min), math.cos(n.theta_max))
    )
    return swept / (2 * math.pi * abs(n.mean_precession_rate))


def _loop_estimate(p: NutationParams, dt: float) -> float:
    """The mean rate's relative error from the loops' amplitude loss [1]:
    L (T/h) (nu h)^6/144, L the loop gain (:func:`_loop_gain`).

    phi is read at the first and last upward crossings of the mid-level, the same phase
    of the loop, so the loop's phase error cancels; its swing, max|phi'| T/(2 pi), does
    not: RK4 shrinks the transverse w turning in the body at nu by (nu h)^6/144 a step
    (:func:`labs.engine.tolerance.rk4_energy_drift`), so over the n T/h steps between the
    two readings the swing at the crossing moves by that fraction of itself, against the
    mean's advance of mean phi' n T: the n cancels. Measured (the phi reading on degree-7
    interpolants, :func:`labs.top.common.refined_ends`): 1.08 of it at the lead's hunt
    point of seed 920 (W h = 0.048), 0.46 and 0.27 at 2 and 4 times the step; falling as
    h^5 (32x a halving) at seed 904's thrown oblate top, where the L (nu h)^4/120 that
    stood for it was fitted to the cubic reading's own error (an h^4 that alternates in
    sign with where the crossings fall between samples) and overstated RK4's by 110x."""
    steps_a_period = _nutation(p).period / dt
    return _loop_gain(p) * rk4_energy_drift(_transverse_rate(p), dt, steps_a_period) / 2


def _azimuth_roundoff(p: NutationParams, dt: float) -> float:
    """The mean rate's relative round-off [1]: eps sqrt(N) rad on phi (the orientation's
    rounding, a few ulps a step, adds up as a random walk over the run's N steps), over the
    advance mean phi' S between the readings, S = max(1, floor(n) - 1) T over the run's
    n nutations (the crossings span at least that; ``nutations`` x :func:`run_scale`:
    the readings are the run's first and last crossings, so a run lengthened with
    --duration spans more of them). Where the mean is a remainder of loops it is what is
    left at fine steps: 2.9e-6 measured at seed 920's point at a quarter of its step
    against 5.8e-6 of this (and 3.2e-6 on a degree-11 reading). The span was the default
    run's at any --duration, so the walk grew as sqrt(N) over a span that did not: at
    that point at a quarter of today's step the error stayed 6.6e-7 to 8.4e-7 at 3x and
    10x the run while the tolerance grew from 5.9e-5 to 1.0e-4 and 1.8e-4 (margins 120
    to 270); over the run's span, 1.5e-5 and 7.6e-6. What stayed at 7e-7 there, flat in
    h and N at one step, is this walk, not a bias: from h/8 to h/32 (h the default step;
    1x, 3x and 10x the run) the error changes sign with the step (+7.5e-7, -3.0e-7,
    -5.2e-7, -1.7e-6 at h/4 to h/32 at 10x) and grows as the step shrinks, 0.04 to 0.55 of
    this estimate (at h/4 the loops' RK4 term, 1.4e-7, is still 0.7 of the error at 1x);
    the closed form's own rounding is 4.0e-8 of it (:func:`_prediction_rounding`)."""
    n = _nutation(p)
    span = max(1.0, math.floor(p.nutations * run_scale(p)) - 1.0) * n.period
    walk = EPS * math.sqrt(default_steps(p, dt))
    return walk / (abs(n.mean_precession_rate) * span)


def _phase_estimate(p: NutationParams, dt: float, index: int) -> float:
    """RK4's relative error of the period (``index`` 0) or of the mean precession (1),
    estimated (no safety factor): the transverse motion's phase error, gain (nu h)^4/120
    (:func:`_transverse_gain`), plus the gravity-driven exchange's,
    |d ln Q/d ln g| (|w| h)^4/120 (:func:`_gravity_sensitivity`, :func:`_largest_speed`);
    for the mean, plus the loops' amplitude loss and the azimuth's round-off
    (:func:`_loop_estimate`, :func:`_azimuth_roundoff`)."""
    transverse = _transverse_gain(p) * rk4_phase_error(_transverse_rate(p), dt)
    gravity = _gravity_sensitivity(p)[index] * rk4_phase_error(_largest_speed(p), dt)
    if index == 0:
        return transverse + gravity
    return transverse + gravity + _loop_estimate(p, dt) + _azimuth_roundoff(p, dt)


def _rate_estimate(p: NutationParams, dt: float, index: int) -> float:
    """The period's (0) or mean rate's (1) relative error, estimated (no safety factor):
    :func:`_phase_estimate`, plus the closed form's change at the drifted integrals and
    the crossings' lag (:func:`_drift_moves`, :func:`_crossing_shift`). The bounds are
    the closed form's at the run's integrals, so their drift is in the second term; the
    theta0 slope times the rate error x width that stood for it once (the lingering top's
    25x) counted it twice and made the period's tolerance 173 times its error at a seeded
    point (7.3 with the term, 2.3 without, of the estimate x SAFETY)."""
    moves = _drift_moves(p, dt)[2 + index] + _crossing_shift(p, dt)[index]
    return _phase_estimate(p, dt, index) + moves


def _integral_rounding(p: NutationParams, dt: float) -> np.ndarray:
    """How far the integrals' round-off walks move (theta_min, theta_max, ln T,
    ln mean phi') on the run's average [rad, 1], estimated (no safety factor): the
    sensitivities (:func:`_integral_sensitivities`) times E's walk eps sqrt(N) M
    (:func:`_energy_rounding`) and H_z's eps sqrt(N) (of |H|), over sqrt(3).

    The period (the crossings' least-squares slope) and the mean rate (phi's advance over
    the time between the first and last crossings) are the run's averages, so they carry
    the walks' mean over the run, whose rms is 1/sqrt(3) of the end's. Where round-off
    rules (thrown tops, E 5.6e3 to 2.9e7 times the spin's energy, d ln T/d ln E = -0.5):
    the period's error grew from 1.4e-14 to 3.6e-14 and 4.0e-14 at 1x, 10x and 100x the
    run (5.7e4 to 5.7e6 steps) at a seeded point, which the measured mean drifts of E and
    H_z times the sensitivities gave as 8.7e-15, 2.9e-14 and 4.1e-14; E's mean drift
    there was 0.15 to 0.34 of eps sqrt(N) M. H_z's sensitivity was 1e-5 to 1e-7 at
    those points (its walk measured 0.1 to 1.3 of eps sqrt(N)): no part of the error."""
    by_energy, by_momentum = _integral_sensitivities(p, _energy_magnitude(p))
    momentum_walk = EPS * math.sqrt(default_steps(p, dt))
    walks = by_energy * _energy_rounding(p, dt) + by_momentum * momentum_walk
    return walks / math.sqrt(3)


def _prediction_rounding(p: NutationParams) -> float:
    """The closed form's own relative rounding of the mean precession, eps kappa [1],
    kappa its condition number in its arguments
    (:func:`analytic.top.mean_precession_condition`): measured 0.007 to 0.94 of it
    against 40-digit mpmath at 13 points. The mean is a remainder of the axis's loops
    (kappa 1.5e7 at a seeded point, 1.9e8 at seed 920's kicked oblate top: 5.4e-10 and
    4.0e-8 off), or 1 -+ u at a bound near the vertical is a difference (kappa 2e3,
    2.1e-13 off, at theta_max = pi - 0.022): there the prediction's rounding is the
    largest error left at fine steps (1.9e-13 measured, 2.1e-13 of it). The period's is
    under an ulp (1e-17 to 1.7e-16 at those points) and is left out."""
    return EPS * theory.mean_precession_condition(
        _i1(p), p.inertia_axial, p.mass, p.g, p.arm, p.spin, p.tilt, p.tilt_rate, p.precession_rate
    )


def _roundoff_estimate(p: NutationParams, dt: float, index: int) -> float:
    """The period's (0) or mean rate's (1) relative round-off [1], estimated (no safety
    factor): the integrals' walks (:func:`_integral_rounding`), and for the mean the
    prediction's own rounding (:func:`_prediction_rounding`); the azimuth's own walk is
    in :func:`_phase_estimate`. In place of the worst case 4 eps N, which stood 1e3 to
    1.6e5 times above the errors at five seeded points where round-off rules (1e4 to 6e6
    steps: 1x to 100x the run): the errors there are flat in h and grow as sqrt(N), not N
    (the walks), or not at all (the prediction's rounding)."""
    walks = _integral_rounding(p, dt)[2 + index]
    return walks + (_prediction_rounding(p) if index == 1 else 0.0)


def _period_tolerance(p: NutationParams, dt: float) -> float:
    """SAFETY x (the period's estimate, :func:`_rate_estimate`, + its round-off,
    :func:`_roundoff_estimate`)."""
    return SAFETY * (_rate_estimate(p, dt, 0) + _roundoff_estimate(p, dt, 0))


def _mean_rate_tolerance(p: NutationParams, dt: float) -> float:
    """As the period's (:func:`_period_tolerance`), with the mean rate's estimates."""
    return SAFETY * (_rate_estimate(p, dt, 1) + _roundoff_estimate(p, dt, 1))


def _step_estimate(p: NutationParams, dt: float) -> float:
    """The previous mean-rate estimate, which only sets the step (no safety factor): RK4's
    2 max(1, I1/I3) (W h)^4/120 plus the drifted integrals' moves plus the theta0
    sensitivity times twice that rate error times the width. It overstates the error
    (by 1e6 at thrown and slender seeded points), so the step is shorter than the
    tolerances' model (:func:`_rate_estimate`) needs; at the model's own step (7.1e-4 at
    the defaults, against 5.1e-4) theta_max's E- and H_z-driven shifts nearly cancel
    (4.6e-10 against 1.2e-9), past the bounds' model, which adds their sizes."""
    n = _nutation(p)
    inertia_ratio = max(1.0, _i1(p) / p.inertia_axial)
    rate = RELEASED_TOP_FACTOR * (
        SAFETY * inertia_ratio * rk4_phase_error(_nutation_fastest(p), dt) + FLOOR
    )
    moves = SAFETY * (_drift_moves(p, dt)[3] + _crossing_shift(p, dt)[1])
    width = max(n.theta_max - n.theta_min, 1e-3)
    return (rate + moves + 2 * _tilt_sensitivity(p)[1] * rate * width) / SAFETY


def _transverse_rate(p: NutationParams) -> float:
    """The rate at which the transverse w turns in the body [rad/s], the larger at the two
    bounds (phi' = (b - a u)/(1 - u^2) there, theta' = 0).

    Euler's equations in the body, w = w1 + i w2: I1 w' = -i (I1 - I3) w3 w + tau, the
    gravity moment tau = m g l sin(theta) along the line of nodes; at a bound
    w = i phi' sin(theta), so w turns at exactly lambda + m g l/(I1 phi'),
    lambda = (I1 - I3) w3 / I1 the torque-free rate. In steady precession that equals
    psi' = w3 - phi' cos(theta) (the precession's balance); where phi' -> 0 (released from
    rest, at the release bound) w passes through zero and its direction's rate means
    nothing: psi', the rate at which the gravity moment turns in the body, is the
    forcing's there. So the smaller of the two at each bound. A top thrown hard
    (I1 w_perp >> I3 w3) cones about H almost torque-free, w turning at lambda, while
    psi' near the vertical is a coordinate rate (phi' large)."""
    n = _nutation(p)
    i1, mgl = _i1(p), p.mass * p.g * p.arm
    torque_free = (i1 - p.inertia_axial) * p.spin / i1
    rates = []
    for u in (math.cos(n.theta_min), math.cos(n.theta_max)):
        precession = (n.b - n.a * u) / (1 - u * u)
        nodes = abs(p.spin - precession * u)
        exact = abs(torque_free + mgl / (i1 * precession)) if precession != 0 else math.inf
        rates.append(min(nodes, exact))
    return max(rates)


def _energy_drift_estimate(p: NutationParams, dt: float) -> float:
    """The energy drift's estimate [1, of I3 w3^2/2], the larger of two terms.

    * the transverse motion as a 2-D oscillator turning in the body at
      :func:`_transverse_rate`: T_perp/(I3 w3^2/2) N (nu h)^6/72 (the body rate
      psi' = w3 - phi' cos(theta) in its place overstates a thrown top's by up to 1e10,
      which made the bounds' and H_z's tolerances, built on it, 1e5 to 1e14 times their
      errors at seeded points): measured 0.92 to 1.0 of this on 6 seeded thrown tops
      (I1/I3 0.66 to 27, W h up to 0.13), 0.25 on a seventh; the same at 16 times the step;
    * where gravity drives the transverse motion (a slow spin: I3 w3^2/2 below m g l, or
      lambda ~ 0 when I1 ~ I3), the energy it exchanges over the nutation,
      m g l (u2 - u1), carries RK4's within-cycle error (|w| h)^4/120 at the body's largest
      angular speed |w| at the bounds (bounded, not secular: the error fell as h^4 there,
      h^5 on the oscillator term): measured 0.04 to 0.41 of it at 5 such points (so the
      margin reaches 111 to 129 at three of them: loose, the constant not yet found).
    """
    n = _nutation(p)
    mgl = p.mass * p.g * p.arm
    i1 = _i1(p)
    spin_energy = 0.5 * p.inertia_axial * p.spin**2
    start = 0.5 * i1 * (p.tilt_rate**2 + (p.precession_rate * math.sin(p.tilt)) ** 2)
    start += mgl * math.cos(p.tilt)
    bounds = (math.cos(n.theta_min), math.cos(n.theta_max))
    transverse = max(0.0, start - mgl * 0.5 * sum(bounds))
    oscillator = transverse_energy_drift(
        transverse, spin_energy, _transverse_rate(p), dt, default_steps(p, dt)
    )
    speed = max(
        math.hypot((n.b - n.a * u) / (1 - u * u) * math.sqrt(1 - u * u), p.spin) for u in bounds
    )
    exchange = gravity_exchange_drift(mgl * (bounds[0] - bounds[1]), speed, dt, spin_energy)
    return max(oscillator, exchange)


def _energy_magnitude(p: NutationParams) -> float:
    """E's largest term over the spin's energy I3 w3^2/2 (the scale the drift is divided
    by): the spin's, or the transverse kinetic energy at release plus the potential's
    range 2 m g l [1]; a thrown top's can be 1e4 times its spin's."""
    i1, mgl = _i1(p), p.mass * p.g * p.arm
    spin_energy = 0.5 * p.inertia_axial * p.spin**2
    transverse = 0.5 * i1 * (p.tilt_rate**2 + (p.precession_rate * math.sin(p.tilt)) ** 2)
    return max(spin_energy, transverse + 2 * mgl) / spin_energy


def _energy_rounding(p: NutationParams, dt: float) -> float:
    """E's round-off over the run, estimated as a random walk [1, of I3 w3^2/2]:
    eps sqrt(N) times E's largest term (:func:`_energy_magnitude`): each step rounds the
    state, and E, a sum of terms that size, by about an ulp of it, with no preferred
    sign. Measured 0.54 to 0.84 of it at the five seeded and built points where it
    dominates (N from 3.2e3 to 5.2e5, the magnitude from 1 to 3.9e7); the bound
    4 eps N (which grows as N) stood 850 to 5300 times above the error there."""
    return EPS * math.sqrt(default_steps(p, dt)) * _energy_magnitude(p)


def _nutation_energy_tolerance(p: NutationParams, dt: float) -> float:
    """SAFETY x (:func:`_energy_drift_estimate` + :func:`_energy_rounding`)."""
    return SAFETY * (_energy_drift_estimate(p, dt) + _energy_rounding(p, dt))


def _nutation_vertical_tolerance(p: NutationParams, dt: float) -> float:
    """SAFETY x the vertical momentum the energy error (:func:`_energy_drift_estimate`)
    moves in (vertical_from_energy),
    plus round-off. H_z = I1 phi' sin^2(theta) + I3 w3 cos(theta) moves with the tilt
    through both terms: the momentum that turns with it is the larger of I3 w3 and the
    largest transverse momentum I1 w_perp (from T_perp at theta_max), which a slow top's
    swing makes the larger (I1 = 10 kg m^2: 12x I3 w3, where I3 w3 alone erred 2.2x)."""
    n = _nutation(p)
    i1, mgl = _i1(p), p.mass * p.g * p.arm
    scale = _momentum_scale(i1, p.inertia_axial, p.spin, p.tilt, p.precession_rate, p.tilt_rate)
    start = 0.5 * i1 * (p.tilt_rate**2 + (p.precession_rate * math.sin(p.tilt)) ** 2)
    transverse = max(0.0, start + mgl * (math.cos(p.tilt) - math.cos(n.theta_max)))
    turning = max(abs(p.inertia_axial * p.spin), math.sqrt(2 * i1 * transverse))
    vertical = vertical_from_energy(
        _energy_drift_estimate(p, dt), 0.5 * p.inertia_axial * p.spin**2, turning, mgl, scale
    )
    return SAFETY * vertical + roundoff_over_run(p, dt)


#: the quartic through five samples read at the vertex of a hyperbola, worst case over
#: where the vertex falls between samples: 0.21 d (phi' h)^6 (0.208 at phi' h = 0.1,
#: 0.179 at 0.2; numerically, for theta = sqrt(d^2 + (d phi' t)^2))
PEAK_REFINEMENT = 0.21


def _turning_point_tolerance(p: NutationParams, dt: float, tilt: float) -> float:
    """SAFETY x the shift of a turning point at ``tilt``, + FLOOR, of two parts.

    * the energy error, absorbed by the potential, moves cos(theta) there by
      dE/(m g l), so theta by dE/(m g l sin theta), dE = the energy estimate
      (:func:`_energy_drift_estimate`) x I3 w3^2/2. It bounds: the vertical momentum's
      drift moves the bounds back part of the way (margins 12 to 88 at the defaults and
      four seeded points; up to 1e5 on thrown tops, where the energy error stays in the
      transverse motion and not in the potential);
    * the bound's reading: near the vertical the axis passes at d = sin(theta) from it,
      sweeping round at phi' (:func:`_swept_rate`), so theta(t) is the hyperbola
      sqrt(d^2 + (d phi' t)^2) about the bound, on which the quartic refinement errs by
      up to PEAK_REFINEMENT d (phi' h)^6 (measured 0.39 and 0.41 of it at a slow top's
      bound 0.044 rad from the downward vertical, phi' h = 0.1 and 0.05)."""
    n = _nutation(p)
    mgl = p.mass * p.g * p.arm
    energy = _energy_drift_estimate(p, dt) * 0.5 * p.inertia_axial * p.spin**2
    u = math.cos(tilt)
    swept = abs((n.b - n.a * u) / (1 - u * u))
    reading = PEAK_REFINEMENT * math.sin(tilt) * (swept * dt) ** 6
    return SAFETY * (energy / (mgl * math.sin(tilt)) + reading) + FLOOR


def _integral_sensitivities(
    p: NutationParams, energy_unit: float = 1.0
) -> tuple[np.ndarray, np.ndarray]:
    """d(theta_min, theta_max, ln T, ln mean phi')/d(dE/(I3 w3^2/2)) at fixed H_z and
    d(...)/d(dH_z/|H|) at fixed E [rad or 1 per unit], by one-sided differences of the
    closed form over a change of 1e-7 in each.

    RK4 moves the run off its integrals (E and H_z drift; H_3 is exact): the bounds, the
    period and the mean rate of the simulated top are the closed form's at the drifted
    integrals. E is changed at fixed H_z through theta0' (H_z holds no theta'), H_z at
    fixed E through phi0' with theta0' taking up the energy (or giving it, whichever keeps
    theta0'^2 >= 0). E's change is 1e-7 ``energy_unit`` x I3 w3^2/2: the round-off's
    chain (:func:`_integral_rounding`) passes E's largest term over the spin's energy
    (:func:`_energy_magnitude`), since a thrown top's E can be 3e7 times the spin's,
    where a change of 1e-7 of that moves E by 3e-15 of itself and the difference reads
    the closed form's rounding (d ln T/dE 0.77 of its value at such a seeded point); the
    drifts' moves and the step keep 1 (the step, set by them, bit for bit as before)."""
    i1 = _i1(p)
    spin_energy = 0.5 * p.inertia_axial * p.spin**2
    scale = _momentum_scale(i1, p.inertia_axial, p.spin, p.tilt, p.precession_rate, p.tilt_rate)
    base = _nutation(p)

    def values(n: theory.Nutation) -> np.ndarray:
        return np.array(
            [n.theta_min, n.theta_max, math.log(n.period), math.log(abs(n.mean_precession_rate))]
        )

    def released(tilt_rate: float, precession_rate: float) -> theory.Nutation:
        return theory.nutation(
            i1, p.inertia_axial, p.mass, p.g, p.arm, p.spin, p.tilt, tilt_rate, precession_rate
        )

    sign = math.copysign(1.0, p.tilt_rate) if p.tilt_rate else 1.0
    step = 1e-7
    energy_step = step * energy_unit
    energy = energy_step * spin_energy
    more = released(sign * math.sqrt(p.tilt_rate**2 + 2 * energy / i1), p.precession_rate)
    by_energy = (values(more) - values(base)) / energy_step
    s2 = math.sin(p.tilt) ** 2
    for direction in (1.0, -1.0):
        change = direction * step * scale / (i1 * s2)
        taken = s2 * (p.precession_rate * change + 0.5 * change * change)
        if p.tilt_rate**2 - 2 * taken >= 0.0:
            break
    turned = released(
        sign * math.sqrt(max(0.0, p.tilt_rate**2 - 2 * taken)), p.precession_rate + change
    )
    by_momentum = (values(turned) - values(base)) / (direction * step)
    return np.abs(by_energy), np.abs(by_momentum)


def _vertical_estimate(p: NutationParams, dt: float) -> float:
    """H_z's drift [1, of |H|], estimated (no safety factor): RK4's amplitude decay of the
    transverse w, turning in the body at :func:`_transverse_rate`, by
    :func:`transverse_momentum_drift` on the vertical part of the transverse momentum,
    (I1 w_perp)_z = H_z - I3 w3 cos(theta), the larger at the two bounds."""
    n = _nutation(p)
    i1 = _i1(p)
    scale = _momentum_scale(i1, p.inertia_axial, p.spin, p.tilt, p.precession_rate, p.tilt_rate)
    vertical = i1 * n.b
    part = max(abs(vertical - i1 * n.a * u) for u in (n.roots[0], n.roots[1]))
    return transverse_momentum_drift(part, scale, _transverse_rate(p), dt, default_steps(p, dt))


def _drift_moves(p: NutationParams, dt: float) -> np.ndarray:
    """How far the integrals' estimated drifts move (theta_min, theta_max, ln T,
    ln mean phi') by the run's end [rad, 1]: the sensitivities
    (:func:`_integral_sensitivities`) times the drifts of E (:func:`_energy_drift_estimate`)
    and H_z (:func:`_vertical_estimate`)."""
    by_energy, by_momentum = _integral_sensitivities(p)
    return by_energy * _energy_drift_estimate(p, dt) + by_momentum * _vertical_estimate(p, dt)


def _crossing_shift(p: NutationParams, dt: float) -> tuple[float, float]:
    """The relative errors of the period and of the mean rate [1] that the bounds' drift
    makes in the measurement: the mid-level is the run's mean, so where the nutation's
    centre has moved by dc (the bounds' mean move, :func:`_drift_moves`) the first and
    last crossings fall dc/theta' apart in phase; the period errs by that over the run's
    length D, and phi, read at them, by phi' dc/theta' (theta', phi' at the mid-level),
    over the advance mean phi' D. Where the mean precession is a small remainder of the
    axis's loops (a thrown top coning about a tilted H) this is the largest term: 2.3e-4
    at a seeded point where the rest of the estimate was 1e-6. D is the run's length,
    ``nutations`` x :func:`run_scale` periods: dc grows with the run (the drifts go as N),
    so the shift is flat in it; over the default run's length at any --duration it grew
    as N (the defaults at 10x the run: 1.6e-6 of the period's tolerance of 2.4e-6, 98
    times the error, which stayed 2.4e-8)."""
    n = _nutation(p)
    moves = _drift_moves(p, dt)
    centre = 0.5 * (moves[0] + moves[1])
    u = math.cos(0.5 * (n.theta_min + n.theta_max))
    f = (1 - u * u) * (n.alpha - n.beta * u) - (n.b - n.a * u) ** 2
    tilt_rate = math.sqrt(max(f, 0.0)) / math.sqrt(1 - u * u)
    if tilt_rate == 0.0:
        return 0.0, 0.0
    precession = abs((n.b - n.a * u) / (1 - u * u))
    length = p.nutations * run_scale(p) * n.period
    lag = centre / tilt_rate
    return lag / length, precession * lag / (abs(n.mean_precession_rate) * length)


def _nutation_timestep(p: NutationParams, accuracy: float) -> float:
    """The step whose estimated mean-precession error (its tolerance without SAFETY)
    equals ``accuracy``: every term of that estimate goes as h^4, so one evaluation at
    W h = 0.1 scales to it; at most 0.1 / (:func:`_swept_rate`)."""
    reference = DEFAULT_WH / _nutation_fastest(p)
    estimate = _step_estimate(p, reference)
    return min(reference * (accuracy / estimate) ** 0.25, DEFAULT_WH / _swept_rate(p))


def _swept_rate(p: NutationParams) -> float:
    """|phi'| at the bounds, the larger, phi' = (b - a u)/(1 - u^2) [rad/s]: near the
    vertical the axis sweeps round it at this coordinate rate, within a few steps, and
    the measurement samples theta(t) and phi(t) there (the bound's quartic through five
    samples, the crossings' Hermite interpolation). The step is held to phi' h <= 0.1
    (DEFAULT_WH): a slow top (spin 1 rad/s) released from rest at 30 deg falls to
    0.044 rad of the downward vertical, where phi' = 392 rad/s; at the accuracy's step
    phi' h was 1.7 rad and theta_max was read 1.3e-3 rad off (converging as h^3); at
    phi' h = 0.05, 7.6e-12. At the defaults and 10 seeded points phi' h was already
    0.002 to 0.09 (no change)."""
    n = _nutation(p)
    return max(abs((n.b - n.a * u) / (1 - u * u)) for u in (n.roots[0], n.roots[1]))


#: the released top's energy drift reason (its estimate, :func:`_energy_drift_estimate`)
NUTATION_ENERGY_REASON = (
    "the larger of two: RK4 on the transverse motion, a 2-D oscillator turning in the body "
    "at $\\nu$, the smaller at each bound of $\\psi' = \\omega_3 - \\varphi' \\cos\\theta$ "
    "and Euler's exact $\\lambda + m g l/(I_1 \\varphi')$, $\\lambda = (I_1 - I_3) "
    "\\omega_3/I_1$: $(T_\\perp / (I_3 \\omega_3^2/2))\\, N (\\nu h)^6/72$ (measured 0.92 to "
    "1.0 of it on thrown tops); and the energy gravity exchanges, "
    "$m g l (u_2 - u_1) (|\\omega| h)^4/120$ (a slow spin: 0.04 to 0.41 of it); plus "
    "round-off as a random walk, $\\epsilon \\sqrt{N}$ times E's largest term (measured "
    "0.54 to 0.84 of it where it dominates); x SAFETY"
)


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
        "Released at $\\theta_0$ with $\\dot\\theta_0$, $\\dot\\phi_0$ and spin $\\omega_3$, "
        "the axis nods between the roots $u_1 \\le u_2$ of the cubic "
        "$f(u) = (1 - u^2)(\\alpha - \\beta u) - (b - a u)^2$, $u = \\cos\\theta$, with "
        "period $4 K(m)/\\sqrt{\\beta (u_3 - u_1)}$, and drifts in azimuth at a mean rate "
        "found by quadrature. The gyroscopic approximation $m g l/(I_3 \\omega_3)$ is shown "
        "beside it: for the default top ($\\omega_3 = 100$ rad/s, released from rest at "
        "30 deg) the mean rate is 4.5 % above it, and the gap closes as $1/\\omega_3^2$ "
        "($I_1 m g l/(I_3 \\omega_3)^2$ relative). A top below its sleeping spin released near the "
        "vertical lingers near the unstable upright position each cycle: its period "
        "and mean rate depend steeply on the nutation bound, which carries RK4's error "
        "(25x the plain estimate at $\\theta_0 = 0.11$ rad, $I_1/I_3 = 11$); their "
        "tolerances carry the closed form's change at the run's drifted integrals $E$ and "
        "$H_z$, which set the bound. The mean "
        "rate is in "
        "closed form too (complete elliptic integrals of the third kind). "
        "Convergence: the mean precession rate's error "
        "falls as $h^4$ (the period's too, reaching it from $h^{4.5}$ at the largest step)."
    )
    quantities = (
        Quantity(
            "theta_min",
            "rad",
            "least tilt (peak-refined)",
            "absolute",
            lambda p, dt: _turning_point_tolerance(p, dt, _nutation(p).theta_min),
            "the energy error absorbed by the potential moves the turning point: "
            "$5\\, \\delta E/(m g l \\sin\\theta_{min})$, $\\delta E$ the energy drift's "
            "estimate (an upper estimate: the vertical momentum's drift moves it back part "
            "of the way), plus 5x the peak's reading on the hyperbola the axis traces "
            "past the vertical, $0.21 \\sin\\theta\\, (\\varphi' h)^6$",
        ),
        Quantity(
            "theta_max",
            "rad",
            "largest tilt (peak-refined)",
            "absolute",
            lambda p, dt: _turning_point_tolerance(p, dt, _nutation(p).theta_max),
            "as theta_min: $5\\, \\delta E/(m g l \\sin\\theta_{max})$ plus the peak's "
            "reading $5 \\cdot 0.21 \\sin\\theta_{max} (\\varphi' h)^6$",
        ),
        Quantity(
            "nutation_period",
            "s",
            "period of $\\theta(t)$, upward crossings of its mid-level",
            "relative",
            _period_tolerance,
            "RK4's phase error on the transverse motion, $5\\, G (\\nu h)^4/120$ at the rate "
            "$\\nu$ the transverse $\\omega$ turns in the body (the smaller at each bound of "
            "$\\psi' = \\omega_3 - \\varphi' \\cos\\theta$ and Euler's exact "
            "$\\lambda + m g l/(I_1 \\varphi')$), times the gain $G = \\max(1, \\nu T/2\\pi)$ "
            "(the nutation is the beat of $\\nu$ against the gravity moment's turning), plus "
            "the gravity-driven exchange's $5 |d \\ln T/d \\ln g|\\, (|\\omega| h)^4/120$ "
            "($|\\omega|$ the largest at the bounds), plus 5x the closed form's change at the "
            "drifted integrals $E$, $H_z$ and the crossings' lag $\\delta c/(\\theta' D)$ that "
            "the nutation centre's drift $\\delta c$ makes, plus round-off: 5x the closed "
            "form's change at the walks of $E$ and $H_z$, $\\epsilon \\sqrt{N}$ of $E$'s largest "
            "term and of $|H|$, averaged over the run ($1/\\sqrt{3}$ of the walk's end; "
            "$d \\ln T/d \\ln E = -0.5$ on a thrown top)",
        ),
        Quantity(
            "mean_precession_rate",
            "rad/s",
            "$\\varphi$ advance over whole nutation periods",
            "relative",
            _mean_rate_tolerance,
            "as the period's: $5\\, G (\\nu h)^4/120$, plus the loops' amplitude loss "
            "$5 L (T/h) (\\nu h)^6/144$, $L = \\max|\\varphi'|/(2\\pi |\\bar\\varphi'|)$ "
            "at the bounds (where the mean is a remainder of the axis's loops, RK4 shrinks "
            "the loop's swing in $\\varphi$ between the two readings; errors 0.92 and 1.08 of "
            "the estimate at two thrown oblate tops), plus the azimuth's round-off walk "
            "$5 \\epsilon \\sqrt{N}/(|\\bar\\varphi'| S)$ over the readings' span $S$, plus "
            "$5 |d \\ln \\bar\\varphi'/d \\ln g|\\, (|\\omega| h)^4/120$, plus 5x the closed "
            "form's change at the drifted integrals and the azimuth read at lagged crossings, "
            "$\\varphi' \\delta c/(\\theta' \\bar\\varphi' D)$ (a thrown top's mean is a "
            "small remainder of its loops: 2.3e-4 at a seeded point), plus round-off: the "
            "integrals' walks as the period's, and the closed form's own rounding "
            "$5 \\epsilon \\kappa$, $\\kappa$ its condition number in its arguments (to "
            "1.9e8 where the mean is a remainder of loops; measured 0.007 to 0.94 of "
            "$\\epsilon \\kappa$)",
        ),
        Quantity(
            "gyroscopic_error",
            "1",
            "mean precession over $m g l/(I_3 \\omega_3)$, minus 1",
            "absolute",
            lambda p, dt: _mean_rate_tolerance(p, dt) * _nutation_ratio(p),
            "the mean rate's relative tolerance, times the predicted ratio mean / approximation",
            presented=lambda p, rate: rate / _gyroscopic_rate(p) - 1,
        ),
        *_drift_quantities(
            _nutation_energy_tolerance,
            _nutation_vertical_tolerance,
            energy_reason=NUTATION_ENERGY_REASON,
            largest_rate=_largest_spin_rate,
            reading_share=_axial_share,
            axial_bias=True,
        ),
    )
    # the mean precession rate, not the period: the period's error is still pre-asymptotic
    # at the largest step (h^4.5 there), the rate's ratios are 15.5, 15.8, 15.9
    convergence = Convergence(
        "mean_precession_rate", factors=(4.0, 2.0, 1.0, 0.5), expected_order=4.0
    )
    #: the report's sweep: the gyroscopic approximation's error closing as 1/w3^2
    report_sweep = ("spin", 50.0, 400.0, 8)

    def convergence_at(self, p: NutationParams) -> Convergence:
        """The first ladder of :data:`STUDY_LADDERS` whose finest rung's estimated error
        (the mean rate's, :func:`_rate_estimate`) stays :data:`STUDY_FLOOR_MARGIN` times
        above the round-off bound 4 eps N over that rung's N steps; refused where none
        does (the step, set by the overstating :func:`_step_estimate`, is so fine against
        the error model that even 30x it is at round-off)."""
        step = self.timestep(p)
        for factors in STUDY_LADDERS:
            finest = step * min(factors)
            if _rate_estimate(p, finest, 1) >= STUDY_FLOOR_MARGIN * roundoff_over_run(p, finest):
                return dataclasses.replace(self.convergence, factors=factors)
        raise InputError(
            f"spin = {p.spin:g} rad/s, nutations = {p.nutations:g}: the mean precession "
            f"rate's RK4 error is estimated at {_rate_estimate(p, step, 1):.3g} at the "
            f"default step ({step:.3g} s, chosen by a bound that overstates it), and stays "
            f"within {STUDY_FLOOR_MARGIN:g}x the run's round-off on every rung up to "
            f"{max(STUDY_LADDERS[-1]):g}x it: the convergence study would read round-off; "
            "lower nutations (fewer steps) or choose another point"
        )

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

    #: the default step meets 1e-6 on the mean precession rate (its estimate)
    accuracy = DEFAULT_ACCURACY

    def timestep(self, p: NutationParams) -> float:
        # was W h = 0.1: an estimated 4.2e-6 at the defaults (measured 4.3e-7)
        return _nutation_timestep(p, DEFAULT_ACCURACY)

    def duration(self, p: NutationParams) -> float:
        return p.nutations * _nutation(p).period

    def initial_states(self, data: mujoco.MjData, p: NutationParams) -> Iterator[None]:
        _start(data, "tip", p.tilt, p.tilt_rate, p.precession_rate, p.spin)
        yield

    def measure(self, trajectories: list[Trajectory], p: NutationParams) -> dict[str, float]:
        # two passes over the record a block at a time (scan_top: the turning points and
        # the invariants; tilt_crossings: the crossings of their mid-level and phi at the
        # first and last), bit for bit the numbers of the whole run's signals
        body = model_top(trajectories[0])
        scale = initial_momentum(trajectories[0], body[0], body[1])
        scan = scan_top(
            trajectories[0],
            body,
            0.5 * p.inertia_axial * p.spin**2,
            scale,
            turning_points=True,
        )
        highs, lows = scan.highs, scan.lows
        if p.tilt_rate == 0.0 and p.precession_rate == 0.0:
            lows = np.append(lows, scan.first_tilt)  # released from rest at a turning point
        mid = 0.5 * (np.mean(highs) + np.mean(lows))
        ups, phi = tilt_crossings(trajectories[0], body, mid)
        # the first and last crossings and phi there on degree-7 interpolants (the cubic
        # reading's (W h)^4/384 of a loop's swing swamps a mean that is a remainder of loops)
        ends, phi = refined_ends(trajectories[0], body, mid, ups, phi)
        mean_rate = float((phi[1] - phi[0]) / (ends[1] - ends[0]))
        return {
            "theta_min": float(np.mean(lows)),
            "theta_max": float(np.mean(highs)),
            "nutation_period": measure.period(ups),
            "mean_precession_rate": mean_rate,
            "gyroscopic_error": mean_rate,  # presented as mean / approximation - 1
            **scan.drifts,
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
