"""Stability of the upright rolling disk (Housner & Hudson 7.16): the declaration of
``rolling_disk_stability``; the family's shared helpers are in ``labs.rolling.common``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from analytic import closed_form_cache
from analytic import rolling as theory
from labs.engine.errors import InputError
from labs.engine.overlays import Plot, Trail
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.threshold import Threshold, refine_threshold
from labs.engine.tolerance import FLOOR, SAFETY
from labs.rolling.common import (
    DISK_STEPS_PER_TIMECONST,
    IMPRATIO,
    MAX_PENETRATION_RATIO,
    RIM_HALF_THICKNESS,
    SOLIMP,
    _check_step,
    _disk_pose,
    _edit_disk,
    _penetration,
    _quat,
    contact_accuracy_note,
)

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory


def _disk_depth(p: Any) -> float:
    return _penetration(p.g, p.contact_timeconst)


#: how far (relative) the sweep's ends must lie beyond the textbook's threshold: 3x the
#: largest shift of the simulated threshold from it measured (3.3e-3, the rounded rim and
#: the soft contact of a soft wide disk, a = 0.39 m, tc = 36 ms), so the sweep brackets
#: the simulated threshold (a sweep that misses it cannot measure it: refused in check)
SWEEP_CLEARANCE = 0.01


#: a case of the diagram's sweep counts as fallen when its tilt passes this (rad). A
#: stable case wobbles with the kick's linear amplitude theta'0/lambda (0.028 rad at 1.02
#: critical for a kick of 0.05 rad/s); below critical the disk does not lie down but leans
#: into a circle of tilt about 1.5 sqrt(1 - w/w_c) rad (measured: 0.22 at 0.98). The
#: diagram shows it; the threshold itself is measured from the linear wobble (below)
FALLEN_TILT = 0.1


#: tilt rate (rad/s) of the threshold's cases: small enough that the motion stays linear
#: (the largest tilt over 1.5 s is 0.04 rad at 0.9 critical, 1.5e-3 rad at critical), so
#: the fitted lambda^2 is the linear theory's; at 1e-2 rad/s the fit at 0.9 critical
#: already reads -6.5 instead of -14.8 (1/s^2): the nonlinear lean into a circle
THRESHOLD_KICK = 1e-3


#: the fit of lambda^2 uses the samples before the tilt first reaches this (rad): past it
#: a falling disk is no longer linear
LINEAR_TILT = 0.02


#: the threshold's refinement: rounds of batched runs, each at this many spins evenly
#: inside the bracket, which shrinks the bracket (REFINE_POINTS + 1)-fold a round
REFINE_ROUNDS = 3


REFINE_POINTS = 3


def _fitted_lambda_squared(time: np.ndarray, tilt: np.ndarray) -> float:
    """lambda^2 [1/s^2] of the linear wobble theta'' = -lambda^2 theta, fitted to a run.

    A disk started upright at tilt 0 with a tilt rate and no heading rate obeys the
    homogeneous equation of 7.16 (the heading rate it gains is proportional to the tilt);
    lambda^2 > 0 wobbles, lambda^2 < 0 falls. theta'' is the central second difference of
    the sampled tilt; the least-squares lambda^2 = -sum(theta theta'') / sum(theta^2) over
    the samples before the tilt first reaches :data:`LINEAR_TILT`.
    """
    large = np.flatnonzero(np.abs(tilt) >= LINEAR_TILT)
    end = int(large[0]) if large.size else tilt.size
    if end < 20:
        raise ValueError(f"the tilt reached {LINEAR_TILT} rad within {end} samples")
    theta = tilt[:end]
    h = float(time[1] - time[0])
    second = (theta[2:] - 2 * theta[1:-1] + theta[:-2]) / h**2
    middle = theta[1:-1]
    return float(-np.sum(second * middle) / np.sum(middle * middle))


#: harmonics of the wobble fitted with it (:func:`_fitted_wobble`): a finite wobble is not
#: a sinusoid (the tilt's restoring moment is odd in theta: a third harmonic of relative
#: size ~theta0^2), and over a few periods a fit of the fundamental alone leaks it into
#: lambda. At a seeded point (spin 1.80 rad/s, 1.13 critical, a = 0.089 m, g 0.67,
#: wobble_kick 0.074 rad/s: theta0 = 0.056 rad, 12.2 s, 2.5 periods) the fundamental alone
#: read 1.485e-5 off the prediction (tolerance 6.9e-6), with the second harmonic 1.32e-5,
#: with the third -3.2e-7 (the tilt's upward zero crossings, as the prediction reads its
#: own: -3.6e-7)
WOBBLE_HARMONICS = 3


def _fitted_wobble(time: np.ndarray, tilt: np.ndarray, guess: float) -> tuple[float, float]:
    """lambda [rad/s] and growth rate s [1/s] of the wobble, the least-squares fit of
    theta = c + sum_k e^(k s t) (p_k cos(k lambda t) + q_k sin(k lambda t)), k = 1 to
    :data:`WOBBLE_HARMONICS`, to the sampled tilt (started at ``guess``, the frequency of
    the undamped fit).

    The soft contact pumps the wobble (measured s = 5.3e-4 lambda (lambda tau) at the
    defaults, 3.2e-5 lambda at tc = 5 ms): a sinusoid of constant amplitude fitted to it
    reads a frequency biased by the growth, a bias that moves with the run's length
    (+5.0e-8 over 1.5 s, +7.1e-8 over 6 s at tc = 0.5 ms, where this fit reads -7.5e-9 and
    -9.9e-9 of the prediction); over the stiff contacts it looked like an error first
    order in lambda tau (7.1e-6 lambda tau at tc = 0.5 ms, 4.4e-6 at 1 ms: 5e-8 over a
    small lambda tau). The fit with the growth is the same for either length (1.548e-7
    below the prediction at tc = 2 ms over 1.5 s and over 6 s).
    """
    from scipy import optimize

    t0 = time - time[0]
    ones = np.ones_like(t0)

    def residual(x: np.ndarray) -> np.ndarray:
        rate, growth = x
        columns = [ones]
        for k in range(1, WOBBLE_HARMONICS + 1):
            envelope = np.exp(k * growth * t0)
            columns += [envelope * np.cos(k * rate * t0), envelope * np.sin(k * rate * t0)]
        basis = np.stack(columns, 1)
        coeffs, *_ = np.linalg.lstsq(basis, tilt, rcond=None)
        return basis @ coeffs - tilt

    fit = optimize.least_squares(
        residual,
        np.array([guess, 0.0]),
        method="lm",
        x_scale="jac",
        xtol=1e-15,
        ftol=1e-15,
        gtol=1e-15,
    )
    return float(fit.x[0]), float(fit.x[1])


NOTES_STABILITY = (
    "Textbook (7.16): upright straight rolling of a thin disk is stable above the critical "
    "spin $\\omega^2 = m g a A/(C (C + m a^2)) = g/(3a)$ (5.72 rad/s for $a = 0.1$ m); "
    "above it the tilt wobbles at "
    "$\\lambda^2 = [C (C + m a^2) \\omega^2 - A m g a]/(A (A + m a^2))$. The lab measures "
    "the threshold from the simulated tilt alone: an upright disk kicked at a small tilt "
    "rate ($10^{-3}$ rad/s, linear) at each spin of a sweep built from the parameters "
    "(0.35 to 0.85 $\\sqrt{g/a}$, 10 spins), the fit of "
    "$\\ddot\\theta = -\\lambda^2 \\theta$ to each run, the sign change of $\\lambda^2$ "
    "bracketed, then 3 rounds of 3 batched runs inside the bracket (64x narrower: "
    "$8.6 \\times 10^{-3}$ rad/s) and a secant. At the defaults it "
    "reads 5.71939 rad/s, 1.75e-4 above the textbook's 5.71839 (the rim and the soft "
    "contact each shift it by about $2 \\times 10^{-4}$, in opposite senses); kicked at "
    "$10^{-2}$ rad/s the fit would already be nonlinear (-6.5 instead of -14.8 s⁻² at 0.9 "
    "critical). A sweep kicked at the parameter kick, simulated by dynlab diagram only "
    "(below critical the disk does not fall flat but leans over into a circle, tilt about "
    "$1.5 \\sqrt{1 - \\omega/\\omega_c}$ rad; above it the tilt stays at the linear "
    "$\\dot\\theta_0/\\lambda$), draws the maximum tilt "
    "against spin with the analytic and the simulated thresholds. The wobble frequency is "
    "compared with the contact-aware value: the equations of a rolling ellipsoid (the "
    "model's rim, $a$, $a$, 2 mm) integrated with scipy from the run's kick (its finite "
    "wobble), with the soft contact point "
    "raised by $x/2$. The rounded rim raises $\\lambda$ by $9.7 \\times 10^{-5}$, the soft "
    "contact lowers it by $1.03 \\times 10^{-4}$ at $t_c = 10$ ms (shrinking as $t_c^2$): "
    "at the defaults they nearly cancel, the contact-aware value sits "
    "$5.5 \\times 10^{-6}$ and the simulation $7.7 \\times 10^{-6}$ below the textbook's "
    "12.7091 rad/s. A start state that "
    "is not rolling (the kick without the centre's matching sideways velocity) costs a "
    "friction impulse and shifted $\\lambda$ by $10^{-4}$: the lab starts exactly rolling. "
    "The closed form takes the contact as following the motion at once; MuJoCo's lets the "
    "rim creep sideways under the side force $m a \\theta (C \\omega^2/A - \\lambda^2)$, "
    "and the simulated $\\lambda$ sits off it by $-K \\tau^2 (C \\omega^2/A - \\lambda^2)$, "
    "$\\tau = d_{max} t_c$, slower below $a \\omega^2/g = 2$ and faster above, "
    "while the wobble grows (below) or decays (above) at "
    "$2 K \\tau (C \\omega^2/A - \\lambda^2)$: the rim creeps sideways as MuJoCo's "
    "friction row lets it, $\\dot u = -2 u/\\tau - R F$ with "
    "$m R = (1 - d)/(d\\,\\mathrm{impratio})$, so "
    "$K = m a^2 m R/(8 (A + m a^2)) = 1.10 \\times 10^{-3}$ ($d = 0.90$ at the defaults' "
    "shallow penetration); the lab takes both from the exact root of those linear "
    "equations (a cubic), which the simulation meets to $10^{-9}$ at the defaults and to "
    "1.3 % of the shift at $\\lambda \\tau = 1.76$. The "
    "frequency is fitted with the growth (a sinusoid of constant amplitude read a bias of "
    "up to $10^{-4}$ near the critical spin, changing with the run's length): "
    "$-2.8 \\times 10^{-6}$ at the defaults ($-3.8 \\times 10^{-6}$ kicked at $10^{-3}$ "
    "rad/s), $2.7 \\times 10^{-5}$ "
    "at spin 30 rad/s, $2.5 \\times 10^{-4}$ at 100 rad/s. Past $\\lambda \\tau = 2$ (the "
    "contact no longer settles within a third of a wobble period; the gap stops growing as "
    "$(\\lambda \\tau)^2$) the lab refuses the spin, as it refuses a sweep that does not "
    "straddle the threshold by 1 %. The wobble rolls only while friction holds its side "
    "force, $F = m a \\theta (C \\omega^2/A - \\lambda^2)$, against the normal force at "
    "the peak tilt, $m (g + a \\dot\\theta_0^2)$: the lab refuses a wobble_kick whose use "
    "$\\frac{2}{5} \\theta_0 |a \\omega^2/g - 2|/(1 + a \\dot\\theta_0^2/g)$ reaches "
    "$\\mu$ less 5x the terms this leaves out ($a \\dot\\theta_0^2/g + 3 \\times 10^{-4}$; "
    "the simulated peak $|f_t|/f_n$ met the use to $3 \\times 10^{-4}$, and the wobble's "
    "error held until the use reached $\\mu$; past the cone the disk slips and hops: at "
    "3.6x it the wobble read 1 % fast)."
)


@dataclass(frozen=True)
class DiskStabilityParams:
    spin: float = param(
        10.0,
        unit="rad/s",
        min=1.0,
        max=100.0,
        description="spin w of the case whose wobble is measured",
    )
    kick: float = param(
        0.1,
        unit="rad/s",
        min=1e-3,
        max=0.5,
        description="initial tilt rate $\\theta'_0$ of the diagram's sweep (the threshold's "
        "own runs are kicked at 1e-3 rad/s, linear)",
    )
    wobble_kick: float = param(
        0.01,
        unit="rad/s",
        min=1e-4,
        max=0.5,
        description="initial tilt rate of the wobble case (small: linear)",
    )
    radius: float = param(0.1, unit="m", min=0.02, max=0.5, description="disk radius a")
    mass: float = param(1.0, unit="kg", min=0.01, max=100.0, description="disk mass m")
    mu: float = param(1.0, unit="1", min=0.1, max=2.0, description="coefficient of friction")
    g: float = param(9.81, unit="m/s^2", min=0.1, max=100.0, description="gravity g")
    contact_timeconst: float = param(
        0.01, unit="s", min=5e-4, max=0.05, description="contact time constant tc (solref[0])"
    )
    sweep_low: float = param(
        0.35,
        unit="1",
        min=0.05,
        max=2.0,
        description="lowest spin of the sweep, in units of the disk's own rate $\\sqrt{g/a}$",
    )
    sweep_high: float = param(
        0.85,
        unit="1",
        min=0.1,
        max=5.0,
        description="highest spin of the sweep, in units of $\\sqrt{g/a}$",
    )
    sweep_points: float = param(
        10, unit="1", min=3, max=200, description="number of spins in the sweep", integer=True
    )
    duration_s: float = param(
        1.5, unit="s", min=0.5, max=30.0, description="time simulated (every case)"
    )


def _critical_spin(p: DiskStabilityParams) -> float:
    axial, diametral = theory.thin_disk_inertia(p.mass, p.radius)
    return theory.disk_critical_spin(p.radius, p.mass, axial, diametral, p.g)


def _sweep_spins(p: DiskStabilityParams) -> np.ndarray:
    """The sweep's spins [rad/s]: from the parameters alone, in units of the disk's own
    rate sqrt(g/a) (dimensional analysis; no closed form of the threshold)."""
    return math.sqrt(p.g / p.radius) * np.linspace(p.sweep_low, p.sweep_high, int(p.sweep_points))


def _refined_bracket_width(p: DiskStabilityParams) -> float:
    """Width [rad/s] of the bracket the refinement leaves: one sweep step, shrunk
    (REFINE_POINTS + 1)-fold by each of REFINE_ROUNDS rounds."""
    spins = _sweep_spins(p)
    return float(spins[1] - spins[0]) / (REFINE_POINTS + 1) ** REFINE_ROUNDS


def _wobble(p: DiskStabilityParams, spin: float) -> float:
    """The textbook's lambda (thin sharp disk, rigid contact); negative: growth rate."""
    axial, diametral = theory.thin_disk_inertia(p.mass, p.radius)
    return theory.disk_wobble_frequency(p.radius, p.mass, axial, diametral, p.g, spin)


def _wobble_rim(p: DiskStabilityParams, soft: bool, kicked: bool = True) -> float:
    """lambda of the model's ellipsoid rim, rigid or with the soft contact point's lift,
    kicked as the wobble case is (``wobble_kick``: the finite wobble's frequency) or, not
    ``kicked``, the linear one.

    The wobble's own amplitude theta'0/lambda raises lambda at second order: at a seeded
    point (wobble_kick 0.118 rad/s, amplitude 0.027 rad) the study against the linear
    rigid lambda sat on a floor of +7.77e-4 (order -0.07 of 2), 7.8e-6 at a tenth of the
    kick; the rigid rim kicked at 0.118 rad/s reads 7.769e-4 above its linear lambda."""
    lift = _disk_depth(p) / 2 if soft else 0.0
    kick = p.wobble_kick if kicked else LINEAR_KICK
    return _wobble_ellipsoid(p.mass, p.radius, p.g, p.spin, lift, kick)


#: the kick (rad/s) of the linear wobble (amplitude about 1e-8 rad)
LINEAR_KICK = 1e-7


@closed_form_cache(maxsize=64)
def _wobble_ellipsoid(
    mass: float, radius: float, g: float, spin: float, lift: float, kick: float
) -> float:
    axial, diametral = theory.thin_disk_inertia(mass, radius)
    return theory.rolling_disk_wobble_numeric(
        mass, axial, diametral, g, spin, radius, RIM_HALF_THICKNESS, lift, kick=kick
    )


def _rolling_start(data: mujoco.MjData, p: DiskStabilityParams, spin: float, kick: float) -> None:
    """The disk upright, rolling toward +y on the radius r_c = a - x/2 at ``spin``, tilting
    at the rate ``kick``: the contact point (r_c below the centre) at rest, v = -w x d
    (without the kick's sideways share the start would cost a friction impulse)."""
    depth = _disk_depth(p)
    rolling_radius = theory.effective_radius(p.radius, depth)
    centre, rotation = _disk_pose(p.radius, 0.0, depth)
    axis, forward = rotation[:, 2], rotation[:, 0]
    joint = data.joint("disk")
    joint.qpos[:3] = centre
    joint.qpos[3:] = _quat(rotation)
    angular = -spin * axis + kick * forward
    joint.qvel[:3] = -np.cross(angular, np.array([0.0, 0.0, -rolling_radius]))
    joint.qvel[3:] = rotation.T @ angular  # a free joint's angular velocity is local


#: the spin, over the textbook's threshold, at which the rim's and the soft contact's shifts
#: of lambda are evaluated for the threshold's tolerance: near the threshold, where they
#: act, and far enough above it for the numeric wobble to oscillate
SHIFT_REFERENCE = 1.2


def _threshold_tolerance(p: DiskStabilityParams, _dt: float) -> float:
    """Relative: the refined bracket's width (the simulated zero of lambda^2 lies in it),
    plus the model's known shift of the threshold from the textbook's sharp rigid disk.

    The rounded rim and the soft contact each shift lambda by a relative e at the spin
    w = 1.2 w_c; with 7.16's lambda^2 = K (w^2 - w_c^2), d(lambda^2) = 2 e lambda^2 moves
    w_c by e (w^2 - w_c^2)/w_c^2 relative. The two are bounded separately: at the defaults
    they nearly cancel (2.0e-4 and 3.3e-4 of w_c, the measured threshold 1.75e-4 high); a
    soft, wide disk (a = 0.39 m, tc = 36 ms) shifts it by 3.0e-3 (measured 3.3e-3)."""
    critical = _critical_spin(p)
    near = dataclasses.replace(p, spin=SHIFT_REFERENCE * critical)
    textbook = _wobble(near, near.spin)
    lever = SHIFT_REFERENCE**2 - 1
    rim = abs(_wobble_rim(near, False, kicked=False) / textbook - 1)
    soft = abs(_wobble_rim(near, True, kicked=False) / _wobble_rim(near, False, kicked=False) - 1)
    return _refined_bracket_width(p) / critical + (rim + soft) * lever


def _soft_wobble_root(p: DiskStabilityParams) -> complex:
    """s = sigma + i lambda [1/s] of the textbook's disk rolling on the model's soft
    frictional contact (:func:`analytic.rolling.disk_wobble_soft_roots`): the contact
    point creeps sideways under the side force F as a MuJoCo friction row lets it,
    u' = -u/T - (kappa/m) F, with T = 1/b = dmax tc/2 (b = 2/(dmax tc)) and
    kappa = m R = (1 - d)/(d impratio): the row's regularizer R is (1 - d)/d times its
    approximate inverse inertia 1/m, over impratio for a friction row, and d the
    impedance at the disk's steady penetration (0.90 at the defaults: the penetration,
    4.9e-5 m, is 5 % of solimp's width; dmax 0.95 past it, on soft wide disks).

    To first order (lambda T small) the wobble grows at sigma = G tau S and its frequency
    is lowered by K tau^2 S (relative), S = C w^2/A - lambda^2, tau = dmax tc, with
    G = m a^2 kappa/(4 (A + m a^2)) = kappa/5 and K = G/2 for the thin disk: 2.19e-3 and
    1.10e-3 at d = 0.90 (0.5x at d = dmax). The cubic's lag 1/(1 + i lambda T) lowers both
    at larger lambda tau (K 0.53e-3 at lambda tau 1.76). Against the simulation (linear
    kick 1e-3 rad/s, the growth fitted, :func:`_fitted_wobble`) at 10 points (spin 6.5 to
    100 rad/s, tc 1 to 20 ms, a 0.02 to 0.5 m, g 2 to 100, m 0.035 to 20 kg, d 0.90 to
    0.95, lambda tau 0.012 to 1.76): the shift agrees to 1.1e-9 at the defaults (-3.8042e-6
    simulated, -3.8053e-6 here), to 0.04 % of itself at spin 30, 0.24 % at a = 0.02 m (the
    rim's 0.1 b/a), 0.9 % at lambda tau 0.85 (d = dmax) and 1.3 % at 1.76; the growth to
    0.02 % at the defaults and 0.3 % at 1.76. It replaces the constants K = 1.1e-3 and
    G = 2.2e-3 measured at 11 points (0.98-1.13e-3 and 1.95-2.26e-3: d and lambda T moved
    them), whose "delayed share" 2 G = 4.4e-3 is 2 m a^2 kappa/(4 (A + m a^2)) at d = 0.90.
    """
    axial, diametral = theory.thin_disk_inertia(p.mass, p.radius)
    impedance = theory.impedance(_disk_depth(p), *SOLIMP)
    compliance = (1 - impedance) / (impedance * IMPRATIO)
    relax_time = SOLIMP[1] * p.contact_timeconst / 2
    return theory.disk_wobble_soft_roots(
        p.radius, p.mass, axial, diametral, p.g, p.spin, compliance, relax_time
    )


def _contact_creep(p: DiskStabilityParams) -> float:
    """The soft contact's relative shift of lambda, Im s / lambda - 1 (:func:`_soft_wobble_root`,
    lambda the textbook's): what the prediction (a contact that follows the motion at once)
    leaves out; -3.805e-6 at the defaults, +2.67e-5 at spin 30 rad/s."""
    return _soft_wobble_root(p).imag / _wobble(p, p.spin) - 1


def _contact_growth(p: DiskStabilityParams) -> float:
    """The wobble's growth rate Re s [1/s] on the soft contact (:func:`_soft_wobble_root`):
    positive below a w^2/g = 2 (the thin disk's S > 0), negative above. A finite wobble's
    frequency moves with its amplitude (the finite-kick prediction's shift from the linear
    lambda), so the amplitude's growth drifts it over the run: at spin 6.5 rad/s (1.14
    critical) kicked at 0.3 rad/s (a 1.08 % shift) the error fell from -6.1e-6 (linear)
    to -3.4e-5 over 4.5 s and -7.1e-5 over 9 s, 0.45 and 0.52 of shift x s T."""
    return _soft_wobble_root(p).real


#: the fit's and the prediction's floor (relative): 1.8e-9 measured where the contact's
#: term vanishes (a w^2/g = 2, linear kick); the prediction's DOP853 (rtol 1e-9) moved by
#: 9e-10 between 3 and 12 periods
WOBBLE_FLOOR = 2e-9


#: largest lambda tau the lab accepts: beyond it the contact no longer follows the wobble
#: (it settles within a third of a wobble period only up to there), the measured gap
#: stops growing as (lambda tau)^2 (0.55 of the model's at lambda tau = 2.9) and the
#: closed form's quasi-static contact does not describe it
MAX_WOBBLE_LAG = 2.0


#: the closed form's friction use (:func:`_friction_use`) against the simulation's peak
#: |f_t|/f_n over the wobble case (mj_contactForce at every step), a residual at linear
#: order (the same at kicks 0.3 and 0.99 of the cone): -0.9e-4 at the hunt's point (below),
#: +2.7e-4 at a = 0.02 m (spin 30, g 0.5, mu 0.1), -2.9e-4 at a = 0.1 m (spin 30, g 1),
#: -1.9e-4 at spin 40, g 2, tc 2 ms (measured, not derived: not the model's shift of
#: lambda in C w^2/A - lambda^2, which predicts +7e-4, +9e-5, +1.6e-5 there, nor the
#: sampled peak's (lambda h)^2/8, nor the contact's depth over the radius, which a
#: rolling radius a - depth would give: 5.8e-8, 2.8e-4, 1.1e-4, 8.9e-6 at those four
#: points, the second alone the residual's size); at a larger wobble (a = 0.5 m, g 0.5,
#: spin 2, theta0 0.037 rad) the use read 6.2e-3 below the closed form, half its
#: second-order rise
FRICTION_FLOOR = 3e-4


def _friction_use(p: DiskStabilityParams) -> float:
    """The wobble's peak side force over the normal force at that instant [1] (7.16): the
    linear need (2/5) theta0 |a w^2/g - 2| (:func:`_friction_needed`, over m g) over the
    normal force's rise at the peak tilt, 1 + a theta'0^2/g: the centre's height a cos(theta)
    accelerates upward at a lambda^2 theta0^2 = a theta'0^2 where theta' = 0 and the side
    force peaks. The disk rolls while this stays inside the cone (MuJoCo's elliptic cone,
    |f_t| <= mu f_n): at the hunt's point the wobble's error held at 1.163e-6 up to a use
    of 1.000 mu and rose to 1.214e-6, 3.82e-6 at 1.003, 1.01 (tolerance 5.84e-6); at a = 0.1
    m, spin 30, g 1: 3.398e-5 to 1.003 and 3.80e-5 at 1.01."""
    return _friction_needed(p) / (1 + p.radius * p.wobble_kick**2 / p.g)


def _friction_margin(p: DiskStabilityParams) -> float:
    """What the friction use may not reach of mu, relative: SAFETY x (the rise a theta'0^2/g,
    the scale of the second-order terms the closed form leaves out, measured at up to half
    of it, plus :data:`FRICTION_FLOOR`, its linear-order residual). Replaces a fixed 0.9 mu
    on the linear need, which kept 5x the rise at the hunt's kick but not at larger ones."""
    return SAFETY * (p.radius * p.wobble_kick**2 / p.g + FRICTION_FLOOR)


def _friction_refused(p: DiskStabilityParams) -> bool:
    """Refused: the friction use, with its margin, reaches the cone."""
    return _friction_use(p) * (1 + _friction_margin(p)) > p.mu


def _largest_friction_kick(p: DiskStabilityParams) -> float:
    """The largest wobble_kick [rad/s] the friction accepts at ``p``'s other parameters
    (bisection: the use with its margin grows with the kick)."""
    low, high = 0.0, p.wobble_kick
    for _ in range(60):
        middle = (low + high) / 2
        if _friction_refused(dataclasses.replace(p, wobble_kick=middle)):
            high = middle
        else:
            low = middle
    return low


#: the fewest wobble periods (the textbook's lambda over 2 pi, times the run) the wobble
#: case must hold for its fit: at 1.06 critical (spin 6.06 rad/s, lambda 2.9 rad/s) 0.25
#: periods read 5.9e-5 (tolerance 3.2e-5; 3.3e-2 kicked at 0.3 rad/s) and 0.74 periods
#: 1.29e-5 against the contact's -6.3e-6; at 1.14 critical 1.1 to 5.7 periods read
#: -6.1e-6 (linear kick), while a finite wobble (0.06 rad) read +9.6e-5 at 1.2 periods and
#: -3.4e-5 at 3.5 (the drift's -3.9e-5): its harmonics over a part period
MIN_WOBBLE_PERIODS = 2.0


def _wobble_periods(p: DiskStabilityParams) -> float:
    """Wobble periods in the run: lambda T / (2 pi), lambda the textbook's (7.16)."""
    return _wobble(p, p.spin) * p.duration_s / (2 * math.pi)


def _friction_needed(p: DiskStabilityParams) -> float:
    """The friction coefficient the wobble case's linear wobble needs to roll (7.16): the
    peak side force over m g, (2/5) (theta'0/lambda) |a w^2/g - 2| for the thin disk."""
    axial, diametral = theory.thin_disk_inertia(p.mass, p.radius)
    return theory.disk_wobble_friction_needed(
        p.radius, p.mass, axial, diametral, p.g, p.spin, p.wobble_kick
    )


def _contact_lag(p: DiskStabilityParams) -> float:
    """lambda tau: the wobble's rate (the textbook's) times the contact's time constant
    dmax tc (MuJoCo's critically damped normal row relaxes at 1/(dmax tc)) [1]."""
    return _wobble(p, p.spin) * SOLIMP[1] * p.contact_timeconst


#: what the prediction's finite wobble (the rim kicked at wobble_kick: its frequency
#: rises about as 1.1 (theta'0/lambda)^2) leaves out, over (lambda tau) (theta'0/lambda)^2:
#: the soft contact's share of the amplitude's shift. Measured as the error at a large kick
#: less that at a linear kick (the growth fitted): 0.083 at the defaults (kick 0.5 rad/s,
#: lambda tau 0.12), 0.047 at a seeded point (0.118 rad/s, 0.026), 0.077 at spin 30 (0.43),
#: 0.066 at a w^2/g = 2 (0.3 rad/s, 0.19), 0.17 at spin 60 with tc 20 ms (1.76)
NONLINEAR_LAG = 0.17


def _side_force_rate(p: DiskStabilityParams) -> float:
    """C w^2/A - lambda^2 [1/s^2] of the textbook's disk: the side force on the rim per
    m a theta (7.16, :func:`analytic.rolling.disk_wobble_friction_needed`); (4 g/a -
    2 w^2)/5 for the thin disk."""
    axial, diametral = theory.thin_disk_inertia(p.mass, p.radius)
    return axial * p.spin**2 / diametral - _wobble(p, p.spin) ** 2


def _wobble_tolerance(p: DiskStabilityParams, _dt: float) -> float:
    """Relative: the part of the wobble's nonlinearity the finite-kick prediction leaves
    out, K_nl (lambda tau) (theta'0/lambda)^2 (:data:`NONLINEAR_LAG`); the soft contact's
    shift of lambda (:func:`_contact_creep`, the cubic of the creeping contact; 3.8e-6 at
    the defaults, 2.7e-5 at spin 30); the finite wobble's drift as the contact grows or
    damps its amplitude, |shift| |s| T (:func:`_contact_growth`, shift the prediction's
    finite-kick shift from the linear lambda, T the run); and the fit's floor
    (:data:`WOBBLE_FLOOR`); all x SAFETY, plus FLOOR."""
    amplitude = p.wobble_kick / _wobble(p, p.spin)
    lag = _contact_lag(p)
    creep = abs(_contact_creep(p))
    shift = abs(_wobble_rim(p, True) / _wobble_rim(p, True, kicked=False) - 1)
    drift = shift * abs(_contact_growth(p)) * p.duration_s
    nonlinear = NONLINEAR_LAG * lag * amplitude**2
    return SAFETY * (nonlinear + creep + drift + WOBBLE_FLOOR) + FLOOR


@register
class RollingDiskStability(System):
    overlays = (
        Trail("disk", name="disk_path", role="marker", description="the path of the disk's centre"),
    )
    view_plot = Plot("lean", ("disk",), "lean of the disk")
    name = "rolling_disk_stability"
    title = "Stability of the upright rolling disk"
    section = "7.16"
    tags = ("rolling", "contact", "core", "rigid body", "gyroscopic", "stability")
    model_file = "rolling/disk.xml"
    Params = DiskStabilityParams
    integrator = "RK4"
    named_elements = ("disk", "floor", "disk_pos", "disk_vel", "disk_angvel", "disk_axis")
    notes = NOTES_STABILITY + contact_accuracy_note(DISK_STEPS_PER_TIMECONST)
    quantities = (
        Quantity(
            "critical_spin",
            "rad/s",
            "spin where the fitted $\\lambda^2$ of the simulated tilt "
            "($\\ddot{\\theta} = -\\lambda^2 \\theta$, kicked at 1e-3 rad/s) changes sign: "
            "bracketed on the sweep (spins in units of $\\sqrt{g/a}$), refined by 3 rounds "
            "of 3 batched runs, then a secant",
            "relative",
            _threshold_tolerance,
            "the refined bracket's width (the sweep's step $/4^3$), plus the rounded rim's "
            "and the soft contact's shifts of the threshold, each $e (w^2 - w_c^2)/w_c^2$ "
            "from their relative shift $e$ of $\\lambda$ at $w = 1.2 w_c$ (the prediction is "
            "the textbook's sharp rigid disk, $\\sqrt{g/3a}$)",
        ),
        Quantity(
            "wobble_frequency",
            "rad/s",
            "frequency of the tilt at the parameter spin, against the "
            "rolling ellipsoid's with the soft contact point, kicked as the run (scipy)",
            "relative",
            _wobble_tolerance,
            "the soft contact's share of the wobble's amplitude shift, which the finite-kick "
            "prediction leaves out, $K_{nl} (\\lambda \\tau) (\\theta'_0/\\lambda)^2$ with "
            "$K_{nl}$ = 0.17 (measured 0.047 to 0.17 at 5 points); the soft contact's shift "
            "of the wobble, $K \\tau^2 |C \\omega^2/A - \\lambda^2|$ (the side force per tilt: "
            "$(4 g/a - 2 \\omega^2)/5$ for the thin disk), $\\tau = d_{max} t_c$: the exact "
            "root of the disk's linear equations with the contact point creeping sideways as "
            "MuJoCo's friction row lets it ($\\dot u = -u/T - R F$, $T = d_{max} t_c/2$, "
            "$m R = (1 - d)/(d\\,\\mathrm{impratio})$), $K = m a^2 m R/(8 (A + m a^2))$ "
            "$= 1.10 \\times 10^{-3}$ at small $\\lambda \\tau$ and $d = 0.90$; the finite "
            "wobble's drift as the contact grows its amplitude at the same root's "
            "$s = 2 K \\tau (C \\omega^2/A - \\lambda^2)$: the prediction's finite-kick "
            "shift x $|s|$ x the run; the fit's floor $2 \\times 10^{-9}$; all x SAFETY",
        ),
        Quantity(
            "wobble_rigid_ratio",
            "rad/s",
            "the simulated $\\lambda$ against the rigid contact's on the same rim: the error is "
            "the soft contact's own gap (informational)",
            "relative",
            lambda p, dt: (
                1.2 * abs(_wobble_rim(p, True) / _wobble_rim(p, False) - 1)
                + _wobble_tolerance(p, dt)
            ),
            "informational: the gap to an idealization the model does not reach (a rigid "
            "contact); the closed-form gap (contact point raised x/2), x1.2, is shown for "
            "scale. Its convergence as $t_c^2$ is the graded check",
            graded=False,
        ),
        Quantity(
            "wobble_textbook_ratio",
            "rad/s",
            "the simulated $\\lambda$ against the textbook's thin sharp disk (informational)",
            "relative",
            lambda p, dt: (
                1.2 * abs(_wobble_rim(p, True) / _wobble(p, p.spin) - 1) + _wobble_tolerance(p, dt)
            ),
            "informational: the gap of rounded rim and soft contact together to the "
            "textbook's sharp rigid disk; x1.2 the closed-form gap for scale",
            graded=False,
        ),
    )
    convergence = Convergence(
        "wobble_rigid_ratio",
        factors=(2.0, 1.0, 0.5),
        expected_order=2.0,
        parameter="contact_timeconst",
    )

    def check(self, p: DiskStabilityParams) -> None:
        critical = _critical_spin(p)
        if p.spin <= 1.05 * critical:
            raise InputError(
                f"spin = {p.spin:g} rad/s must exceed the critical spin {critical:.4g} rad/s "
                "by 5% for a wobble to measure (below it the upright disk falls)"
            )
        periods = _wobble_periods(p)
        if periods < MIN_WOBBLE_PERIODS:
            shortest = MIN_WOBBLE_PERIODS * p.duration_s / periods
            raise InputError(
                f"duration_s = {p.duration_s:g} s holds {periods:.2g} wobble periods at spin = "
                f"{p.spin:g} rad/s (lambda = {_wobble(p, p.spin):.4g} rad/s), needs >= "
                f"{MIN_WOBBLE_PERIODS:g} for the fit: raise duration_s to at least "
                f"{shortest:.3g} s or the spin"
            )
        if _friction_refused(p):
            use, margin = _friction_use(p), _friction_margin(p)
            largest = _largest_friction_kick(p)
            raise InputError(
                f"wobble_kick = {p.wobble_kick:g} rad/s wobbles the disk too hard for its "
                f"friction: rolling through the wobble needs a side force of "
                f"{_friction_needed(p):.3g} m g at the peak tilt (the linear theory of 7.16), "
                f"{use:.3g} of the normal force there, which with the closed form's margin "
                f"({margin:.2g}) reaches the cone mu = {p.mu:g}: the disk would slip sideways "
                f"and no longer roll; lower wobble_kick to at most {largest:.3g} rad/s or raise "
                "mu"
            )
        if p.sweep_high <= p.sweep_low:
            raise InputError(
                f"sweep_high = {p.sweep_high:g} must exceed sweep_low = {p.sweep_low:g}"
            )
        rate = math.sqrt(p.g / p.radius)
        textbook = critical / rate
        low, high = textbook * (1 - SWEEP_CLEARANCE), textbook * (1 + SWEEP_CLEARANCE)
        if not (p.sweep_low < low and p.sweep_high > high):
            raise InputError(
                f"the sweep sweep_low = {p.sweep_low:g} to sweep_high = {p.sweep_high:g} "
                f"(in units of sqrt(g/a)) must straddle the disk's critical spin, "
                f"{textbook:.4g} sqrt(g/a) = {critical:.4g} rad/s, with room for the model's "
                f"shift of it: sweep_low below {low:.4g} and sweep_high above {high:.4g}"
            )
        lag = _contact_lag(p)
        if lag > MAX_WOBBLE_LAG:
            fastest = MAX_WOBBLE_LAG / (_wobble(p, p.spin) * SOLIMP[1])
            raise InputError(
                f"spin = {p.spin:g} rad/s wobbles too fast for the soft contact "
                f"(contact_timeconst = {p.contact_timeconst:g} s): the tilt oscillates at "
                f"lambda = {_wobble(p, p.spin):.4g} rad/s, and lambda x 0.95 tc = {lag:.3g} "
                f"exceeds {MAX_WOBBLE_LAG:g}: the contact cannot follow the wobble and the "
                "contact-aware closed form no longer applies; lower the spin or shorten "
                f"contact_timeconst to at most {fastest:.3g} s"
            )
        if _disk_depth(p) > MAX_PENETRATION_RATIO * p.radius:
            raise InputError(
                f"contact_timeconst = {p.contact_timeconst:g} s is too soft for radius = "
                f"{p.radius:g} m"
            )

    def edit(self, spec: mujoco.MjSpec, p: DiskStabilityParams) -> None:
        _edit_disk(spec, p)

    def timestep(self, p: DiskStabilityParams) -> float:
        return p.contact_timeconst / DISK_STEPS_PER_TIMECONST

    def default_accuracy(self, p: DiskStabilityParams) -> float:
        """The soft contact's closed-form gap to the textbook's rigid contact for the
        convergence quantity: what the contact time constant costs (the step does not
        set it)."""
        return abs(_wobble_rim(p, True, kicked=False) / _wobble_rim(p, False, kicked=False) - 1)

    def duration(self, p: DiskStabilityParams) -> float:
        return p.duration_s

    def initial_states(self, data: mujoco.MjData, p: DiskStabilityParams) -> Iterator[None]:
        """The threshold's runs, one per spin of the sweep (kicked at
        :data:`THRESHOLD_KICK`), then the wobble case at ``spin`` (``wobble_kick``)."""
        for spin in _sweep_spins(p):
            _rolling_start(data, p, float(spin), THRESHOLD_KICK)
            yield
        _rolling_start(data, p, p.spin, p.wobble_kick)
        yield

    @staticmethod
    def _tilts(trajectories: list[Trajectory]) -> list[np.ndarray]:
        return [np.arcsin(np.clip(tr.sensor("disk_axis")[:, 2], -1, 1)) for tr in trajectories]

    def threshold(self, p: DiskStabilityParams, trajectories: list[Trajectory]) -> Threshold:
        """The simulated threshold: where the fitted lambda^2 of the threshold's runs
        (kicked at THRESHOLD_KICK) changes sign, bracketed on the sweep and refined by
        REFINE_ROUNDS rounds of REFINE_POINTS batched runs (labs.engine.threshold)."""
        n = int(p.sweep_points)

        def growth(run: Trajectory) -> float:
            return -_fitted_lambda_squared(run.time, self._tilts([run])[0])

        return refine_threshold(
            _sweep_spins(p),
            trajectories[:n],
            growth,
            rounds=REFINE_ROUNDS,
            points=REFINE_POINTS,
            name="the spin",
        )

    def measure(self, trajectories: list[Trajectory], p: DiskStabilityParams) -> dict[str, float]:
        _check_step(trajectories[0].timestep, p.contact_timeconst)
        critical = self.threshold(p, trajectories).value
        wobble = self._wobble_measured(trajectories[-1])
        return {
            "critical_spin": critical,
            "wobble_frequency": wobble,
            # the simulated lambda itself: the gaps are the errors against the references
            "wobble_rigid_ratio": wobble,
            "wobble_textbook_ratio": wobble,
        }

    def _wobble_measured(self, wobble_case: Trajectory) -> float:
        """The wobble case's lambda [rad/s]: the tilt's fitted frequency, its growth fitted
        with it (:func:`_fitted_wobble`)."""
        from labs.engine import measure

        tilt = self._tilts([wobble_case])[0]
        guess = float(measure.frequencies(wobble_case.time, tilt, 1)[0][0])
        return _fitted_wobble(wobble_case.time, tilt, guess)[0]

    def study_cases(self, p: DiskStabilityParams) -> slice:
        """The wobble case (the last): a rung of the study (its contact time constant
        scaled) reads the wobble alone, not the threshold's sweep and refinement runs
        (10 of its 11 cases and 3 rounds of runs more: 1.8 of its 2.7 s of CPU)."""
        return slice(-1, None)

    def measure_study(self, trajectories: list[Trajectory], p: DiskStabilityParams) -> dict:
        (wobble_case,) = trajectories
        _check_step(wobble_case.timestep, p.contact_timeconst)
        return {"wobble_rigid_ratio": self._wobble_measured(wobble_case)}

    def predict_study(self, p: DiskStabilityParams, measured: Mapping[str, float]) -> float:
        return _wobble_rim(p, False)

    def predict(self, p: DiskStabilityParams) -> dict[str, float]:
        return {
            "critical_spin": _critical_spin(p),
            "wobble_frequency": _wobble_rim(p, True),
            "wobble_rigid_ratio": _wobble_rim(p, False),
            "wobble_textbook_ratio": _wobble(p, p.spin),
        }

    def _kicked_sweep(self, p: DiskStabilityParams, like: Trajectory) -> list[Trajectory]:
        """The sweep's spins kicked at ``kick`` (the diagram's runs), in one rollout on the
        model of ``like`` and as long as it."""
        import mujoco

        from labs.engine.simulate import simulate, state_of

        model = like.model
        data = mujoco.MjData(model)
        rows = []
        for spin in _sweep_spins(p):
            mujoco.mj_resetData(model, data)
            _rolling_start(data, p, float(spin), p.kick)
            mujoco.mj_forward(model, data)
            rows.append(state_of(model, data))
        return simulate(model, np.array(rows), like.time.size - 1)

    def diagram(self, path: str, *, progress: Callable[[str], None] | None = None) -> dict:
        """The stability diagram (``labs/rolling/diagrams.py``): the sweep's maximum tilt
        against spin, written as PNG or SVG by ``path``'s suffix."""
        from labs.rolling.diagrams import stability_diagram

        return stability_diagram(self, path, progress=progress)
