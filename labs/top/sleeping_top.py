"""Sleeping top: the stability threshold (I3 w3)^2 = 4 I1 m g l (Housner & Hudson 7.13): the
declaration of ``sleeping_top``; the family's shared helpers are in ``labs.top.common``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import top as theory
from labs.engine import blocks
from labs.engine.blocks import Stitcher, record_blocks
from labs.engine.errors import InputError
from labs.engine.system import COARSE_LADDER, Convergence, Quantity, System, register
from labs.engine.threshold import Threshold, refine_threshold
from labs.engine.tolerance import (
    DEFAULT_ACCURACY,
    FLOOR,
    SAFETY,
    default_steps,
    rk4_phase_error,
    run_duration,
)
from labs.top.common import (
    _TOP_ELEMENTS,
    DEFAULT_WH,
    ENERGY_REASON,
    TopBody,
    _check_body,
    _drift_quantities,
    _edit_top,
    _i1,
    _start,
    _top_overlays,
    energy_roundoff,
    gravity_exchange_drift,
    model_top,
    rk4_rate_tolerance,
    scan_top,
    state_param,
    transverse_energy_drift,
)

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory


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
        description="lowest spin of the sweep, in units of the top's own rate $\\sqrt{m g l/I_3}$",
    )
    sweep_high: float = state_param(
        5.0,
        unit="1",
        min=0.2,
        max=200.0,
        description="highest spin of the sweep, in units of $\\sqrt{m g l/I_3}$",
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


#: how far inside the sweep the threshold must lie (a ratio): the fit's bias (6e-5) and
#: a grid point next to it leave the sign change inside the sweep
SWEEP_MARGIN = 1.01


#: RK4's energy error on a falling top over gravity_exchange_drift's m g l (cos theta0 -
#: cos theta) (|w| h)^4/120: computed on the reduced equation, the upright planar pendulum
#: I1 theta'' = m g l sin(theta) falling from theta0 = 1e-3 and 1e-2 rad through the
#: bottom (its fall m g l (cos theta0 + 1), |w| = 2 sqrt(m g l/I1) there): max |E - E0|
#: over the swing 0.052, 0.058 and 0.070 of it at sqrt(m g l/I1) h = 0.025, 0.05 and 0.1
#: (bounded, h^4). Measured on MuJoCo's sleeping tops where the fall dominates (the
#: sweep's slowest tops, which fall through the bottom in the run, and the case just
#: below; 11 seeded points, I3/I1 0.5 to 1.4, g 0.11 to 55): 0.038 to 0.061, h^4 (16.2x
#: at twice the step, 12.2x at half of it at accepted_points(sleeping_top, 2, seed=942)[0])
FALL_SHARE = 0.07


#: the largest W h the default step may reach at the fastest spin of the sweep
LARGEST_WH = 0.2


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

    Read a block at a time (labs.engine.blocks.record_blocks), each block with the two
    samples before it in front (blocks.Stitcher: every central difference inside one),
    the least squares accumulated as the triangular factor R of the rows [xi', xi | xi'']
    so far (QR of R stacked on the next block's rows: a streamed Householder least
    squares, backward stable as lstsq's SVD, rounded differently), so that the fit holds
    one block's signals.
    """
    h = traj.timestep
    stitch = Stitcher(2)
    factor = np.zeros((0, 3), dtype=complex)
    first = 0  # the global index of the first sample of the stitched block
    end = None  # the first sample whose tilt reaches LINEAR_TILT
    for block in record_blocks(traj):
        e3 = block.sensor("axis3")
        rate = np.cross(block.sensor("omega_world"), e3)
        xi = e3[:, 0] + 1j * e3[:, 1]
        signals = stitch(np.stack([xi, rate[:, 0] + 1j * rate[:, 1]], axis=1))
        start = first + signals.shape[0] - xi.size  # the block's own first sample
        large = np.flatnonzero(np.abs(xi) >= LINEAR_TILT)
        if large.size:
            end = start + int(large[0])
        # central samples k (global) with k - 1 and k + 1 in the stitched block, k <= end - 2
        last = signals.shape[0] - 2 if end is None else min(signals.shape[0] - 2, end - 2 - first)
        if last >= 1:
            s_xi, s_rate = signals[:, 0], signals[:, 1]
            second = (s_rate[2 : last + 2] - s_rate[:last]) / (2 * h)
            rows = np.stack([s_rate[1 : last + 1], s_xi[1 : last + 1], second], axis=1)
            factor = np.linalg.qr(np.vstack([factor, rows]), mode="r")
        first = start + xi.size - min(2, start + xi.size)
        if end is not None:
            break
    end = traj.time.size if end is None else end
    if end < 20:
        raise ValueError(f"the tilt reached {LINEAR_TILT} rad within {end} samples")
    a, b = np.linalg.solve(np.triu(factor[:2, :2]), factor[:2, 2])
    return float((a * a + 4 * b).real)


def _marginal_nutation(p: SleepingParams) -> float:
    """omega = I3 w_c/(2 I1) [rad/s]: at the threshold the linear equation's two roots
    i I3 w/(2 I1) +- sqrt(m g l/I1 - (I3 w/(2 I1))^2) meet, and the axis turns at omega."""
    return p.inertia_axial * _sleeping_threshold(p) / (2 * _i1(p))


def _fit_window(p: SleepingParams) -> float:
    """tau = omega t_end [1], the fit's window in units of 1/omega
    (:func:`_marginal_nutation`) at the threshold: its samples end where the tilt first
    reaches LINEAR_TILT or at the run's end (labs.engine.tolerance.run_duration),
    whichever is first. A top at the threshold released from rest at THRESHOLD_TILT
    tilts as |xi| = theta0 |1 - i tau| = theta0 sqrt(1 + tau^2) (the double root's
    xi = theta0 (1 - i tau) e^{i tau}), so it reaches LINEAR_TILT at
    tau = sqrt((LINEAR_TILT/theta0)^2 - 1) = 20.0."""
    to_linear_tilt = math.sqrt((LINEAR_TILT / THRESHOLD_TILT) ** 2 - 1)
    return min(to_linear_tilt, _marginal_nutation(p) * run_duration(p))


def _nonlinear_fit_bias(p: SleepingParams) -> float:
    """The threshold's relative shift [1] by the nonlinear terms the linear fit leaves out:
    -(theta0^2/40) (9 tau^2 + 30), theta0 = THRESHOLD_TILT, tau = :func:`_fit_window`.

    Exactly, I1 e3 x e3'' + I3 w3 e3' = -m g l e3 x z; its horizontal part to third order
    in the tilt (e3_z = 1 - |xi|^2/2, e3_z' = -Re(xi* xi'), |e3'|^2 = |xi'|^2) is
    xi'' = a xi' + b xi + N, a = i I3 w3/I1, b = m g l/I1, with
    N = -(|xi|^2/2) (a xi' + b xi) + a Re(xi* xi') xi - |xi'|^2 xi. On the threshold's
    solution (in tau = omega t: a = 2i, b = 1, xi = theta0 (1 - i tau) e^{i tau},
    d xi/d tau = theta0 tau e^{i tau}) N = theta0^3 (-1/2 + 3i tau/2 + tau^2/2 +
    i tau^3/2) e^{i tau}, which the least squares over the uniform samples projects on
    xi' and xi (moments int_0^tau s^k ds) as da, db; the discriminant moves by
    Re(2 a da + 4 db), and since d(a^2 + 4 b)/d ln w = -2 |a|^2 = -8 its zero moves by
    Re(i da + db)/2 = -(theta0^2/40) (9 tau^2 + 30) (checked against the least squares
    on 20 k samples of N: 1e-5 relative): -7.19e-5 at the defaults (tau = 17.8, the
    run's end first), -9.08e-5 where the window reaches LINEAR_TILT."""
    tau = _fit_window(p)
    return -(THRESHOLD_TILT**2) / 40 * (9 * tau**2 + 30)


def _difference_fit_bias(p: SleepingParams, dt: float) -> float:
    """The threshold's relative shift [1] by the central difference the fit reads as
    xi'': (omega h)^2/12, omega = :func:`_marginal_nutation`.

    The difference of xi' over 2 h is xi'' + h^2 xi''''/6 + ...; at the double root
    xi'''' = -3 omega^4 xi - 4i omega^3 xi' (in tau, (D - i)^2 xi = 0), which the fit
    takes into its coefficients, da = -4i e and db = -3 e with e = (omega h)^2/6 (in
    units of omega): the zero moves up by Re(i da + db)/2 = e/2 (6.3e-6 at the
    defaults; measured from the error at h/2, h and 2 h: 6.4e-6, as h^2)."""
    return (_marginal_nutation(p) * dt) ** 2 / 12


def _secant_error(p: SleepingParams) -> float:
    """A bound [1, relative] on the secant's error across the refined bracket: the
    discriminant is D(w) = 4 m g l/I1 - (I3 w/I1)^2, a parabola, whose chord through
    w1 < w_c < w2 crosses zero at w_c - (w_c - w1)(w2 - w_c)/(w1 + w2), at most
    (width/w_c)^2/8 below (1.4e-8 at the defaults, whose bracket is 3.4e-4 of w_c)."""
    return (_refined_bracket_width(p) / _sleeping_threshold(p)) ** 2 / 8


def _threshold_tolerance(p: SleepingParams, dt: float) -> float:
    """Relative: SAFETY x the fit's two biases (:func:`_nonlinear_fit_bias`, down, and
    :func:`_difference_fit_bias`, up: their magnitudes, not their signed sum), plus RK4's
    rate tolerance at the threshold's tops (W = w_c (1 + I3/I1), gain I1/I3) and the
    secant's error (:func:`_secant_error`).

    The error against the biases' signed sum: -6.64e-5 against -6.56e-5 at the defaults;
    1.003 to 1.025 of it at eight of the ten points accepted_points(sleeping_top, 5,
    seed=7 and 8) (tau 10.5 to 19.2, I1/I3 2.3 to 69); 1.10 and 1.69 at the two whose
    refined brackets are widest, 4.2e-3 and 2.3e-2 of w_c (seed=8[4]; seed=7[3], a
    4-spin sweep to 17.7 w_c): the secant's own error, 2.2e-6 and 2.1e-5, and the
    bracketing tops' distance from r = 1. Margins 5.9 at the defaults, 3.6 to 5.8 at the
    ten points (before, 7.2 to 243: 72, 131, 135 and 243 where the refined bracket's
    width, which bounds where the sign change lies and not the secant's zero, was up to
    2.3e-2 of w_c, or a short run, tau = 10.5 at seed=7[2], halved the nonlinear bias).
    """
    threshold_rate = _sleeping_threshold(p) * (1 + p.inertia_axial / _i1(p))
    return (
        SAFETY * (abs(_nonlinear_fit_bias(p)) + _difference_fit_bias(p, dt))
        + rk4_rate_tolerance(threshold_rate, dt, _i1(p) / p.inertia_axial)
        + _secant_error(p)
    )


def _sleeping_max_tilt(p: SleepingParams, spin: float) -> float:
    return theory.sleeping_top_max_tilt(_i1(p), p.inertia_axial, p.mass, p.g, p.arm, spin, p.tilt)


def _sleeping_fastest(p: SleepingParams) -> float:
    """W = fastest spin + its nutation frequency I3 w3 / I1."""
    spin = float(np.max(_sleeping_spins(p)))
    return spin * (1 + p.inertia_axial / _i1(p))


def _sleeping_tolerance(p: SleepingParams, dt: float) -> float:
    return rk4_rate_tolerance(_sleeping_fastest(p), dt, _i1(p) / p.inertia_axial)


def _tilt_sensitivity(p: SleepingParams, ratio: float) -> float:
    """|d ln theta_max / d ln r^2| at spin ratio r = w3 / w3_c, by central differences of
    the closed form: near the threshold the turning point x_max = 1 - cos(theta_max)
    solves x^2 + 2 (r^2 - 1) x - 2 r^2 x0 = 0, so a relative error e of the effective r^2
    moves ln(theta_max) by (r^2 / 2) |x_r2| / x times e (12 at r = 1.02)."""
    spin = ratio * _sleeping_threshold(p)
    step = 1e-6
    up, down = (_sleeping_max_tilt(p, spin * math.sqrt(1 + s)) for s in (step, -step))
    return abs(math.log(up) - math.log(down)) / (2 * step)


def _sleeping_tilt_estimate(p: SleepingParams, dt: float, ratio: float) -> float:
    """The largest tilt's relative error at spin ratio r, estimated (no safety factor):
    max(1, sensitivity) x RK4's phase error (w h)^4/120 at that case's own spin w (the
    transverse motion near the upright turns in the body at psi' = w - phi' cos(theta),
    between w - I3 w/(2 I1) and w), times the gain max(1, I1/I3): the phase error of
    that turning accumulates over the swing to the largest tilt, whose nutation period
    2 pi I1/(I3 w) holds psi' T/(2 pi) ~ I1/I3 turns (as the nutating top's period model).
    Without the gain the error was 1.2x the estimate at the defaults (I1/I3 = 2.5) and
    38x at a slender top (I1/I3 = 29.8, random_points(sleeping_top, 3, seed=7)[2]:
    max_tilt_above 3.9e-5 against a tolerance of 5e-6, converging as h^4); with it, 0.48
    and 1.3."""
    spin = ratio * _sleeping_threshold(p)
    gain = max(1.0, _i1(p) / p.inertia_axial)
    return gain * max(1.0, _tilt_sensitivity(p, ratio)) * rk4_phase_error(spin, dt)


def _sleeping_tilt_tolerance(p: SleepingParams, dt: float, ratio: float) -> float:
    return SAFETY * _sleeping_tilt_estimate(p, dt, ratio) + FLOOR


def _run_length(p: SleepingParams) -> float:
    """The default run [s]: 1.1 times the longest a case needs: a top of the sweep until
    its tilt reaches LINEAR_TILT (the fit's window) or half a nutation period, whichever
    is first; the two single cases until their largest tilt (half a nutation period),
    found by quadrature of dt = du / sqrt(f(u))."""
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


def _mean_drop(nutation: theory.Nutation, length: float) -> float:
    """The mean of cos(theta0) - cos(theta(t)) over a run of ``length`` [s] of a top
    released from rest at theta0 (its least tilt, u2 = cos theta0) [1], exactly:
    u = u1 + (u2 - u1) sn^2(lambda t + K | m) (theory.tilt_history), and
    int sn^2(z) dz = (z - E(am z | m))/m, so the mean is (u2 - u1) (1 - [z - E(am z)]
    / (m lambda length)) between z = K and K + lambda length (for m < 1e-8, where the
    difference loses 2 eps/m, the circular limit (z - sin z cos z)/2). Checked against
    the mean of theory.tilt_history on 2e5 samples of the defaults' 14 runs: 1.4e-5."""
    from scipy import special

    u1, u2, u3 = nutation.roots
    rate = math.sqrt(nutation.beta * (u3 - u1)) / 2
    m = (u2 - u1) / (u3 - u1)

    def swept(z: float) -> float:
        if m < 1e-8:
            return (z - math.sin(z) * math.cos(z)) / 2
        amplitude = special.ellipj(z, m)[3]
        return float(z - special.ellipeinc(amplitude, m)) / m

    start = float(special.ellipk(m))
    mean_sn2 = (swept(start + rate * length) - swept(start)) / (rate * length)
    return (u2 - u1) * (1 - mean_sn2)


def _case_tilts(p: SleepingParams) -> list[tuple[float, float, float, float]]:
    """(spin [rad/s], release tilt, largest tilt reached in the run [rad], mean drop) of
    each case: the sweep's tops released at THRESHOLD_TILT, the two single ones at
    ``tilt``; both over the run being judged (labs.engine.tolerance.run_duration, which
    follows --duration): the tilt reached is the exact turning point theta_max when the
    run lasts half a nutation, else the exact tilt at the run's end (theory.tilt_history);
    the mean drop is cos(theta0) - cos(theta) averaged over it (:func:`_mean_drop`). (The
    tilt reached had been the default run's: at --duration 3x the defaults' fifth sweep
    top, r = 0.977, read 0.0999 rad where it falls on to 0.426.)"""
    n = int(p.sweep_points)
    judged = run_duration(p)
    cases = []
    for k, spin in enumerate(_sleeping_spins(p)):
        tilt = THRESHOLD_TILT if k < n else p.tilt
        nutation = theory.nutation(
            _i1(p), p.inertia_axial, p.mass, p.g, p.arm, float(spin), tilt, with_precession=False
        )
        reached = (
            nutation.theta_max
            if judged >= nutation.period / 2
            else float(theory.tilt_history(nutation, np.array([judged]))[0])
        )
        cases.append((float(spin), tilt, reached, _mean_drop(nutation, judged)))
    return cases


def _vertical_phase_drift(p: SleepingParams, spin: float, dt: float, swing: float) -> float:
    """RK4's reversible error of H_z on a top that tilts, estimated (no safety factor)
    [1, of |H| = I3 w]: (max(1, (I1 - I3)/I3) (w h)^4/120 + (Omega h)^4/120) x swing.

    ``swing`` = cos(theta0) - cos(theta) at the largest tilt reached: H_z = I1 phi'
    sin^2(theta) + I3 w cos(theta) is conserved, so the transverse part I1 phi'
    sin^2(theta) grows to I3 w (cos theta0 - cos theta), ``swing`` times |H|, as the top
    tilts. RK4 errs on that part by a relative amount of its phase error: at the spin w,
    where the gravity couple turns in the body (psi' ~ w), with the gain (I1 - I3)/I3 of
    the gyroscopic coupling (I1 - I3) w of Euler's equations over I3 w, and at the top's
    own rate Omega = sqrt(m g l/I3) (the sweep's unit), which takes over at slow spins
    (a top at r = w/w_c = 0.07 falls at sqrt(m g l/I1) = 7 w). The error follows the
    tilt back down (it is no drift: at the seed-940 point below, 2.59e-11 at the largest
    tilt, 4.3e-12 at the run's end, tracking 2.3e-11 (1 - cos theta) all the way) and
    scales as h^4 (14.2 to 16.6 on halving h at the cases below, save the two at
    I1/I3 <= 1, r = 0.07, whose Omega h is 0.14 and 0.18: 13.2 and 26.3).

    Measured, max |H_z - H_z0|/|H| over this estimate, at 54 single falling cases (w h =
    0.05, 0.02 at r < 0.3: the error far above round-off) over I1/I3 = 0.6, 1, 1.5, 2,
    2.5, 3, 5, 20, 100 and r = 0.07, 0.2, 0.35, 0.5, 0.68, 0.9: 0.056 to 1.66 (1.66 at
    I1/I3 = 1.5 and 2, r = 0.2; the least at I1/I3 = 1, r = 0.9, an error of 1.2e-9
    where the sweep's slower tops err more), 0.78 to 1.0 at I1/I3 = 20 and 100; 0.46 to
    0.63 on the defaults' four falling sweep tops. Without it the energy's share alone
    (:func:`_case_energy_estimates`) fell short at accepted_points(sleeping_top, 2,
    seed=940)[1] (I1/I3 = 4.92, the case just below at r = 0.68 falling to 1.65 rad:
    11x its estimate, 2.59e-11 against a tolerance of 2.04e-11) and at three of 20 other
    sampled points (margins 0.59 to 0.94); with it the 21 points' margins are 5.3 to 23
    (the largest where round-off, 4 eps N, is 13x the error), and 232 as before at
    I1/I3 = 0.54, whose error is round-off alone (0.018 eps N)."""
    gain = max(1.0, (_i1(p) - p.inertia_axial) / p.inertia_axial)
    own_rate = math.sqrt(p.mass * p.g * p.arm / p.inertia_axial)
    return (gain * rk4_phase_error(spin, dt) + rk4_phase_error(own_rate, dt)) * swing


def _case_energy_estimates(p: SleepingParams, dt: float) -> list[tuple[float, float]]:
    """(energy estimate, vertical momentum estimate) of each case [1, of I3 w^2/2 and
    I3 w].

    The energy's: :func:`transverse_energy_drift` with the transverse energy of a top
    released from rest at theta0 averaged over the run, T_perp = m g l (cos theta0 - cos
    theta(t)) (the spin's energy is constant) at its exact mean (:func:`_mean_drop`): the
    oscillator loses (psi' h)^6/72 of the T_perp it has at each step, and a top that
    sleeps near the vertical before it falls has little of it for most of the run (the
    mean is 0.29 to 0.39 of the half fall m g l (cos theta0 - cos theta_reached)/2 taken
    before on the defaults' four falling sweep tops, 0.53 on the case just below; at a
    nearly sinusoidal nutation, a sleeping top's, it is that half). At the body rate w
    (psi' at the release, the largest), plus the fall's: FALL_SHARE x
    :func:`gravity_exchange_drift` of the whole fall m g l (cos theta0 - cos theta_reached)
    at the largest speed |w| = sqrt(w^2 + 2 m g l (cos theta0 - cos theta_reached)/I1)
    (the fall's energy all in the transverse motion, w3 = w conserved). A top well below
    the threshold falls like an upright pendulum, through the bottom and back, its energy
    error bounded and h^4 (not the oscillator's h^5), m g l times RK4's phase error: where
    m g l is far above I3 w^2/2 (weak spin, nearly spherical and oblate tops) it was all
    of the drift, and the tolerance without it stood 0.02 to 0.73 of the error at 4 seeded
    points (accepted_points(sleeping_top, 2, seed=942)[0]: 4.56e-11 against 4.53e-12,
    I3/I1 = 0.97, g = 0.21, its slowest top 89 m g l/(I3 w^2/2)); margins 6.5 to 9.7 with
    it where it dominates. With the mean: margins 15.5 at the defaults (38.6 with the
    half fall), 5.1 to 60 at accepted_points(sleeping_top, 5, seed=7 and 8) (14.5 to 66;
    60 and 22 where round-off 4 eps N is 0.88 and 0.98 of the tolerance), each case's error under
    0.53 of its own SAFETY x estimate + round-off. What the defaults keep: at I1/I3 = 2.5
    the falling sweep tops' error is h^4 (11.6 to 14.6x smaller at h/2, no h^5 part
    resolved), where at I1/I3 = 14.2 (seed=7[0]) it is h^5 (32.2 to 33.6x) and 0.62 to
    0.76 of the estimate (r = 0.76 to 0.90): an I1/I3 dependence the oscillator's
    (psi' h)^6/72 does not carry, and a reversible h^4 part FALL_SHARE holds at 0.4 of
    it there (err/its term 2.2 to 2.5).

    The vertical momentum's: the energy error moves cos(theta) by dE/(m g l), and
    H_z ~ I3 w cos(theta) with it, the oscillator's energy estimate times
    (I3 w^2/2)/(m g l) (secular, N (w h)^6: the sleeping tops of a fast sweep, measured
    0.41 of it at 159 rad/s in the seed-940 sweep, x24.7 on halving h), or RK4's
    reversible error of H_z's transverse part (:func:`_vertical_phase_drift`, (w h)^4:
    the tops that fall), the larger. Not their sum: on a falling top the secular share
    overstates its part (at the defaults it was 1.4 to 1.7 times the phase term with the
    half fall, 0.52 to 0.66 with the mean, yet the error falls 15.5 to 15.8 times on
    halving h, as h^4: its h^5 part is under 3 %), so a sum counted the falling tops'
    error twice (margins 14 to 24 at the defaults and at five sampled points with I1/I3 =
    2.3 to 4.1, against 7.7 to 14.7 with the larger). With the mean the defaults' margin
    is 9.9 (14.7 with the half fall: the secular share of the r = 0.80 and 0.89 tops had
    set it), 5.2 to 11.3 at accepted_points(sleeping_top, 5, seed=7 and 8)."""
    mgl = p.mass * p.g * p.arm
    steps = default_steps(p, dt)
    estimates = []
    for spin, tilt, reached, mean_drop in _case_tilts(p):
        tilted = math.cos(tilt) - math.cos(reached)
        fall = mgl * tilted
        transverse = mgl * mean_drop
        spin_energy = 0.5 * p.inertia_axial * spin**2
        energy = transverse_energy_drift(transverse, spin_energy, spin, dt, steps)
        speed = math.sqrt(spin**2 + 2 * fall / _i1(p))
        swing = FALL_SHARE * gravity_exchange_drift(fall, speed, dt, spin_energy)
        estimates.append(
            (
                energy + swing,
                max(energy * spin_energy / mgl, _vertical_phase_drift(p, spin, dt, tilted)),
            )
        )
    return estimates


def _sleeping_energy_tolerance(p: SleepingParams, dt: float) -> float:
    return SAFETY * max(e for e, _ in _case_energy_estimates(p, dt)) + energy_roundoff(p, dt)


def _sleeping_vertical_tolerance(p: SleepingParams, dt: float) -> float:
    return SAFETY * max(v for _, v in _case_energy_estimates(p, dt)) + energy_roundoff(p, dt)


def _sleeping_timestep(p: SleepingParams, accuracy: float) -> float:
    """The step whose estimated error of the largest tilt just above the threshold (the
    convergence quantity) equals ``accuracy``: it goes as h^4, so one evaluation at
    W h = 0.1 (W the fastest spin plus its nutation) scales to it; at most LARGEST_WH
    over W, so that a sweep reaching far above the threshold keeps its fastest tops in
    RK4's asymptotic range (the fit's (W h)^2/6 bias stays small)."""
    reference = DEFAULT_WH / _sleeping_fastest(p)
    estimate = _sleeping_tilt_estimate(p, reference, p.above_ratio)
    return min(reference * (accuracy / estimate) ** 0.25, LARGEST_WH / _sleeping_fastest(p))


#: the energy drift's reason: the tops' own, plus the falling tops' swing
SLEEPING_ENERGY_REASON = ENERGY_REASON + (
    "; $T_\\perp = m g l (\\cos\\theta_0 - \\cos\\theta)$ at its exact mean over the run (a "
    "top released from rest; the tilt's elliptic history)"
    "; plus a falling top's (the sweep's slowest fall through the bottom and back, like an "
    "upright pendulum): $0.07 \\times 5\\, m g l (\\cos\\theta_0 - \\cos\\theta)"
    " (|\\omega| h)^4/120$ over $I_3 \\omega_3^2/2$, bounded and $h^4$ (0.07 from RK4 "
    "on the planar pendulum's fall; measured 0.038 to 0.061 on 11 seeded points)"
)


#: the vertical momentum drift's reason: the released top's energy share and the phase
#: term of a top that tilts (:func:`_vertical_phase_drift`)
SLEEPING_VERTICAL_REASON = (
    "the larger of two RK4 terms, x SAFETY, plus round-off $4 \\epsilon N$: the energy "
    "error moves the "
    "tilt, $\\delta(\\cos\\theta) = \\delta E/(m g l)$, and $H_z \\approx I_3 \\omega_3 "
    "\\cos\\theta$ with it (secular, $N (\\psi' h)^6$: the sleeping tops of a fast sweep); "
    "and the reversible error of $H_z$'s transverse part $I_3 \\omega_3 (\\cos\\theta_0 - "
    "\\cos\\theta)$ on a top that tilts, $(\\max(1, (I_1 - I_3)/I_3) (\\omega_3 h)^4 + "
    "(\\Omega h)^4)/120$ of it, $\\Omega = \\sqrt{m g l/I_3}$ (measured 0.06 to 1.7 of it "
    "over $I_1/I_3$ = 0.6 to 100, 0.46 to 0.63 on the defaults' falling tops)"
)


@register
class SleepingTop(System):
    name = "sleeping_top"
    title = "Sleeping top: the stability threshold (I3 w3)^2 = 4 I1 m g l"
    section = "7.13"
    run_covers = (
        "the time for every top of the sweep to tilt to the fit's window (or half a "
        "nutation) and for each single top to reach its largest tilt"
    )
    tags = ("rigid body", "core", "conservative", "top", "stability", "sweep")
    model_file = "top/top.xml"
    Params = SleepingParams
    named_elements = _TOP_ELEMENTS
    overlays = _top_overlays(ghost=False)
    notes = (
        "An upright top released at a small tilt $\\theta_0$ stays up when "
        "$(I_3 \\omega_3)^2 > 4 I_1 m g l$ ($I_1$ about the tip) and falls when below. "
        "Exactly, the largest tilt solves $x^2 + 2 (r^2 - 1) x - 2 r^2 x_0 = 0$ "
        "($x = 1 - \\cos\\theta$, $r$ the spin over the threshold): above the threshold "
        "$x_{max} \\approx x_0 r^2/(r^2 - 1)$, below it $x_{max} \\to 2 (1 - r^2)$ whatever "
        "$\\theta_0$. The threshold is measured from the simulation alone: one batched run "
        "sweeps spins built from the parameters (2 to 5 times $\\sqrt{m g l/I_3}$, 12 "
        "spins), each top released at $10^{-3}$ rad; to each run the linear equation "
        "$\\ddot\\xi = a \\dot\\xi + b \\xi$ ($\\xi = e_{3x} + i e_{3y}$) is fitted, and the "
        "sign of its discriminant $a^2 + 4 b$ says whether the top falls (> 0) or "
        "nutates (< 0). The sign change is bracketed on the sweep, refined by 4 rounds "
        "of 3 batched runs (the bracket 256x narrower, 0.015 rad/s) and closed by a "
        "secant: 44.2917 rad/s at the defaults against the closed form's 44.2945 "
        "($6.3 \\times 10^{-5}$ below: the fit's finite-difference and nonlinear bias). Two "
        "single tops just above and below the threshold (released at $\\theta_0$) check the "
        "largest "
        "tilt against the exact turning point. Close to the threshold the largest tilt is "
        "sensitive to the spin ($d \\ln \\theta_{max} / d \\ln r^2 = 12$ at $r = 1.02$, "
        "going as $1/(2 (r^2 - 1))$), and so to RK4's error: the tolerance carries that "
        "factor. Convergence: the largest tilt just above the threshold converges as "
        "$h^4$."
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
            "the linear fit's two biases, x SAFETY: the nonlinear terms', "
            "$-(\\theta_0^2/40) (9 \\tau^2 + 30)$ over the window $\\tau = \\Omega t$ "
            "the tops near the threshold are fitted on ($\\Omega = I_3 \\omega_c/(2 I_1)$, "
            "up to the tilt 0.02 or the run's end), and the central difference's "
            "$(\\Omega h)^2/12$; plus RK4's rate tolerance at the threshold and the "
            "secant's error across the refined bracket, (width$/\\omega_c)^2/8$ "
            "(measured 1.00 to 1.04 of the biases' signed sum at the defaults and four "
            "seeded points)",
        ),
        Quantity(
            "max_tilt_above",
            "rad",
            "largest tilt at the spin just above the threshold",
            "relative",
            lambda p, dt: _sleeping_tilt_tolerance(p, dt, p.above_ratio),
            "RK4's phase error at the case's own spin, "
            "$5 \\max(1, I_1/I_3) \\max(1, S) (\\omega_3 h)^4/120$, with the sensitivity "
            "$S = d\\ln\\theta_{max}/d\\ln r^2$ of the exact turning point and the turns "
            "$\\dot\\psi T/(2\\pi) \\approx I_1/I_3$ the transverse rate makes in the body "
            "over a nutation (measured 0.48 and 1.3 of the estimate at $I_1/I_3$ = 2.5 "
            "and 29.8)",
        ),
        Quantity(
            "max_tilt_below",
            "rad",
            "largest tilt at the spin just below the threshold",
            "relative",
            lambda p, dt: _sleeping_tilt_tolerance(p, dt, p.below_ratio),
            "as above, at the spin just below",
        ),
        *_drift_quantities(
            _sleeping_energy_tolerance,
            _sleeping_vertical_tolerance,
            vertical_reason=SLEEPING_VERTICAL_REASON,
            energy_reason=SLEEPING_ENERGY_REASON,
            largest_rate=_sleeping_fastest,
        ),
    )
    convergence = Convergence("max_tilt_above", factors=COARSE_LADDER, expected_order=4.0)

    def check(self, p: SleepingParams) -> None:
        _check_body(p)
        if p.sweep_high <= p.sweep_low:
            raise InputError(
                f"sweep_high = {p.sweep_high:g} must exceed sweep_low = {p.sweep_low:g}"
            )
        # in the sweep's units sqrt(m g l/I3) the threshold is 2 sqrt(I1/I3): a sweep that
        # does not straddle it (with 1 % to spare: the fit's bias is 6e-5) cannot find it
        threshold = 2 * math.sqrt(_i1(p) / p.inertia_axial)
        if not (p.sweep_low * SWEEP_MARGIN <= threshold <= p.sweep_high / SWEEP_MARGIN):
            raise InputError(
                f"sweep_low = {p.sweep_low:g} to sweep_high = {p.sweep_high:g} (spins in units "
                f"of sqrt(m g l/I3)) does not straddle the sleeping threshold, "
                f"2 sqrt(I1/I3) = {threshold:.4g} in those units: the top falls at every "
                "spin of the sweep or at none; widen the sweep to include it"
            )

    def edit(self, spec: mujoco.MjSpec, p: SleepingParams) -> None:
        _edit_top(spec, p)

    #: the default step meets 1e-6 on the largest tilt just above the threshold
    accuracy = DEFAULT_ACCURACY

    def timestep(self, p: SleepingParams) -> float:
        # was W h = 0.1 at the fastest spin of the sweep: an estimated 2.6e-5 on the tilt
        # (the rate tolerance at the sweep's fastest spin and max(1, I1/I3), measured 5.5e-7)
        return _sleeping_timestep(p, DEFAULT_ACCURACY)

    def duration(self, p: SleepingParams) -> float:
        """:func:`_run_length`."""
        return _run_length(p)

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
            # the refinement's runs streamed past one block's samples, each read a block at
            # a time by the fit: at the defaults' 2041 samples streaming 12 runs cost 20 ms
            # of the measurement's 213 (9 %) for records of 0.8 MB a round
            stream=trajectories[0].time.size > blocks.READ_SAMPLES,
        )

    def measure(self, trajectories: list[Trajectory], p: SleepingParams) -> dict[str, float]:
        spins = _sleeping_spins(p)
        n = int(p.sweep_points)
        # each case read a block at a time (scan_top), one case after another: the
        # numbers of the whole runs' signals, in the memory of one block (all the cases'
        # signals at once were 14 x 112 B a step)
        scans = [
            scan_top(
                tr,
                model_top(tr),
                0.5 * p.inertia_axial * w**2,
                p.inertia_axial * w,
                turning_points=k >= n,
            )
            for k, (tr, w) in enumerate(zip(trajectories, spins, strict=True))
        ]
        peaks = [float(np.mean(scan.highs)) for scan in scans[n:]]
        drifts = [scan.drifts for scan in scans]
        return {
            "threshold_spin": self.threshold(p, trajectories).value,
            "max_tilt_above": peaks[0],
            "max_tilt_below": peaks[1],
            **{key: max(d[key] for d in drifts) for key in drifts[0]},
        }

    def study_cases(self, p: SleepingParams) -> slice:
        """The case just above the threshold (after the sweep's): a rung of the study
        reads its tilt's peaks alone, not the sweep's runs, their threshold refinement
        (more runs) and every case's drifts."""
        n = int(p.sweep_points)
        return slice(n, n + 1)

    def measure_study(self, trajectories: list[Trajectory], p: SleepingParams) -> dict:
        (above,) = trajectories
        spin = float(_sleeping_spins(p)[int(p.sweep_points)])
        scan = scan_top(
            above,
            model_top(above),
            0.5 * p.inertia_axial * spin**2,
            p.inertia_axial * spin,
            turning_points=True,
        )
        return {"max_tilt_above": float(np.mean(scan.highs))}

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
