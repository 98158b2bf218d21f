"""Double pendulum: normal modes and energy (Housner & Hudson 9.4): the declaration of
``double_pendulum``; the family's shared helpers are in ``labs.pendulum.common``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import closed_form_cache
from analytic import pendulum as theory
from labs.engine import measure
from labs.engine.blocks import record_blocks
from labs.engine.errors import InputError
from labs.engine.overlays import Plot, Trail
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import (
    BOUND,
    DEFAULT_ACCURACY,
    EPS,
    FLOOR,
    SAFETY,
    default_steps,
    rk4_phase_error,
    rk4_timestep,
    run_duration,
)
from labs.pendulum.common import _gravity

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory


@dataclass(frozen=True)
class DoubleParams:
    upper_length: float = param(
        1.0, unit="m", min=0.05, max=10.0, description="length $l_1$ of the upper rod"
    )
    lower_length: float = param(
        1.0, unit="m", min=0.05, max=10.0, description="length $l_2$ of the lower rod"
    )
    upper_mass: float = param(
        1.0, unit="kg", min=0.01, max=100.0, description="mass $m_1$ of the upper bob"
    )
    lower_mass: float = param(
        1.0, unit="kg", min=0.01, max=100.0, description="mass $m_2$ of the lower bob"
    )
    g: float = param(9.81, unit="m/s^2", min=0.1, max=100.0, description="gravity g")
    amplitude: float = param(
        1e-4,
        unit="rad",
        min=1e-5,
        max=1e-2,
        description="small release angle of the upper rod (modes case)",
        state=True,
    )
    large_amplitude: float = param(
        2.0, unit="rad", min=0.1, max=3.0, description="release angle of both rods (energy case)"
    )
    mode_amplitude: float = param(
        0.1,
        unit="rad",
        min=1e-3,
        max=0.3,
        description="upper rod's angle in the mode-shape releases (cases 3, 4: each mode alone)",
        state=True,
    )
    slow_periods: float = param(
        20.0,
        unit="1",
        min=5.0,
        max=200.0,
        description="slow-mode periods simulated",
        state=True,
        run_length=True,
    )


#: each bob's inertia about its centre over m l^2: a point mass needs a positive inertia,
#: and a fixed floor is not one. The model's 1e-12 kg m^2 is 4e-8 of m l^2 at l = 0.05 m,
#: m = 0.01 kg, where it moved both shapes by 1.4e-8 at any step (measured at h and h/2),
#: over their tolerances; relative, it moves the modes by at most half of it
DOUBLE_INERTIA_RATIO = 1e-12


#: MuJoCo's smallest inertia (mjMINVAL = 1e-15 kg m^2), with a margin
DOUBLE_MIN_INERTIA = 2e-15


def _bob_inertia(mass: float, length: float) -> float:
    """The bob's inertia floor, kg m^2: DOUBLE_INERTIA_RATIO m l^2, at least
    DOUBLE_MIN_INERTIA (8e-11 of m l^2 at the all-minimum corner)."""
    return max(DOUBLE_INERTIA_RATIO * mass * length**2, DOUBLE_MIN_INERTIA)


def _modes(p: DoubleParams) -> tuple[np.ndarray, np.ndarray]:
    return theory.double_normal_modes(
        p.upper_mass, p.lower_mass, p.upper_length, p.lower_length, p.g
    )


#: lightest upper bob, as a fraction of the lower one, whose large release the energy
#: drift's error model bounds. Measured at the defaults otherwise (large_amplitude 2 rad),
#: the drift over its bound: 0.0007 at m1/m2 = 1, 0.16 at 0.1, 0.60 at 0.05, 1.95 at
#: 0.03, 20.6 at 0.01; at 0.05 with a 3 rad release 0.78, with l1 = 0.5, l2 = 2 m 0.13,
#: l1 = 2, l2 = 0.5 m 0.045, a 1 rad release 3e-7. The drift per step grows about as
#: (m2/m1)^2.2: a light bob whipped on the tensioned rods (a bead on a string), faster
#: than the energy bound on the rates follows.
LIGHTEST_UPPER_RATIO = 0.05


def _double_fast_rate(p: DoubleParams) -> float:
    """A bound on the fastest rate of either case, rad/s.

    The modes case: the fast mode. The large-amplitude case is chaotic and a light bob can
    be whipped far faster than any mode (with m2 = 20 m1 the upper rod reaches 33 rad/s
    against a fast mode of 20). Energy bounds it: no bob's kinetic energy exceeds the
    energy above rest, E = (m1 + m2) g l1 (1 - cos a) + m2 g l2 (1 - cos a), so
    v_i <= sqrt(2 E / m_i), the upper rod turns at most v1/l1 and the elbow at most
    (v1 + v2)/l2 + v1/l1.
    """
    fast = float(_modes(p)[0][1])
    drop = 1 - math.cos(p.large_amplitude)
    energy = (
        ((p.upper_mass + p.lower_mass) * p.upper_length + p.lower_mass * p.lower_length)
        * p.g
        * drop
    )
    v1, v2 = (math.sqrt(2 * energy / m) for m in (p.upper_mass, p.lower_mass))
    elbow = (v1 + v2) / p.lower_length + v1 / p.upper_length
    return max(fast, elbow)


def _amplitude_shifts(p: DoubleParams) -> tuple[np.ndarray, np.ndarray]:
    """The modes case's first-order shifts of the two frequencies and mode shapes at its
    release, theta1 = theta2 = amplitude (the elbow straight): Lindstedt's method on the
    cubic terms (analytic.pendulum.double_amplitude_shifts)."""
    return theory.double_amplitude_shifts(*_release(p))


def _release(p: DoubleParams) -> tuple[float, ...]:
    """The modes case's system and release (masses, lengths, g, theta1, theta2), as the
    analytic module's cubic-term solutions take them."""
    return (
        p.upper_mass,
        p.lower_mass,
        p.upper_length,
        p.lower_length,
        p.g,
        p.amplitude,
        p.amplitude,
    )


def _double_frequency_tolerance(p: DoubleParams, dt: float, mode: int) -> float:
    """SAFETY x (RK4 phase error at the mode's own frequency, the modes being decoupled in
    the linear motion, + the next order in amplitude that the prediction leaves out,
    :func:`_double_frequency_truncation`) + FLOOR, the fit's resolution.

    The prediction (:func:`_predicted_frequencies`) carries the amplitude's first-order
    shift and the fit's reading of the combination tones, so neither stands here: the old
    A^2/16 term (1.25e-9 at the defaults, 160x the slow mode's own shift) is gone."""
    omegas, _ = _modes(p)
    phase = rk4_phase_error(float(omegas[mode]), dt)
    return SAFETY * (phase + _double_frequency_truncation(p, mode)) + FLOOR


def _double_frequency_truncation(p: DoubleParams, mode: int) -> float:
    """The relative size of the amplitude^4 terms of mode ``mode``'s frequency, which the
    first-order (Lindstedt) prediction leaves out: sigma (sigma + rho_i), with sigma the
    larger |dw_k / w_k| of the two first-order shifts (the cubic terms' strength at the
    release) and rho_i the largest combination tone in mode i's own coordinate over its
    amplitude a_i (:func:`analytic.pendulum.double_combination_tones`).

    At second order (7.10's Lindstedt method carried one step on) the frequency gains
    (a) the cubic terms acting on the first-order motion's corrections, the tones of
    relative size rho_i: about sigma rho_i, and (b) the square of the first shift and the
    quintic terms of the equations (sin theta's theta^5/120, cos D's D^4/24): about
    sigma^2. For the simple pendulum sigma = A^2/16 and the two parts of (b) and (a) are
    A^4/384 and -7 A^4/3072, within 1.5x of sigma^2 = A^4/256 (their sum, A^4/3072, is the
    period series' own). Against DOP853 solves (rtol 1e-12) fitted as the run fits, less
    the first-order prediction: slow, fast 8.6e-12, 2.0e-10 at the defaults with A = 1e-2
    (this estimate 5.1e-11, 3.8e-10); 1.4e-10, 4.0e-10 at random_points(seed 0)[0] (1.6e-10,
    3.2e-10); 6.2e-11, 1.26e-8 at seed 0's point 1 with slow_periods doubled (3 w1 = 1.016
    w2: 8.7e-11, 7.2e-9). Within SAFETY of it everywhere."""
    from scipy import linalg

    shift, _ = _amplitude_shifts(p)
    sigma = float(np.max(np.abs(shift)))
    _, tones = theory.double_combination_tones(*_release(p))
    mass, _ = theory.double_mass_stiffness(
        p.upper_mass, p.lower_mass, p.upper_length, p.lower_length, p.g
    )
    _, vectors = _mass_normalized_modes(p)
    a = vectors.T @ mass @ np.array([p.amplitude, p.amplitude])
    modal = linalg.solve(vectors, tones.T)  # (2, 6): each tone in the modal coordinates
    rho = float(np.max(np.abs(modal[mode])) / abs(a[mode]))
    return sigma * (sigma + rho)


def _predicted_frequencies(
    p: DoubleParams, span: float | None = None, samples: int | None = None
) -> np.ndarray:
    """The two mode frequencies the run's fit reads, rad/s: the linear ones (9.4) times
    1 + the amplitude's first-order shift (:func:`analytic.pendulum.double_amplitude_shifts`:
    Lindstedt on the cubic terms, each mode's self- and cross-terms at the release
    theta1 = theta2 = amplitude) + the fit's reading of the cubic terms' combination tones
    over the run (:func:`_double_tone_moves`: the least-squares move of the two fitted
    frequencies, to first order), on the fit's own grid when ``span`` (s) and ``samples``
    give it (:meth:`DoublePendulum.predict_measured`), else over the run being judged
    (:func:`run_duration`) at :func:`_tone_grid_samples`. At seed 0's point 1 with
    slow_periods doubled the second is -1.82e-6 of the fast mode against its shift 9.0e-6
    (a DOP853 solve fitted so: -1.83e-6); at the defaults 2.4e-13."""
    omegas, _ = _modes(p)
    shift, _ = _amplitude_shifts(p)
    if span is None:  # called as the shapes' tolerance calls it: one kept solve serves both
        moves = _double_tone_moves(p, run_duration(p))[1]
    else:
        moves = _double_tone_moves(p, span, samples)[1]
    return omegas * (1 + shift + np.array(moves))


def _linear_gap_tolerance(p: DoubleParams, dt: float, mode: int) -> float:
    """The informational linear frequency's expected gap: |the shifted prediction / the
    linear one - 1| + the six tones' moves of it in full + the graded frequency's
    tolerance. The graded prediction reads the tones on the fit's own grid
    (:meth:`DoublePendulum.predict_measured`), which a tolerance does not see; the grid
    moves each far tone's reading by a part of itself (its window's end and spacing: at
    random_points(seed 949)[2] by up to 3.8e-10 of the slow frequency, against the tones'
    6.4e-9; two near points' gaps, 4.94e-6 and 2.10e-6, fell just outside it without them)."""
    omegas, _ = _modes(p)
    gap = abs(float(_predicted_frequencies(p)[mode] / omegas[mode]) - 1)
    tones = _double_tone_moves(p, run_duration(p))[2][mode]
    return gap + tones + _double_frequency_tolerance(p, dt, mode)


def _double_leak(p: DoubleParams, dt: float, mode: int) -> float:
    """The relative shape error of ``mode`` from the other mode's RK4 decay, which the
    fit's constant amplitudes leave as a residual a_j sigma_j (t - T/2) cos(w_j t); its
    projection on this mode's sinusoid over the run T is at most
    a_j sigma_j (1/(2 D) + 2/(D^2 T)), D = |w_j - w_i|, sigma_j = (w_j h)^6/(144 h) RK4's
    amplitude decay rate; in the shape theta2/theta1 it weighs
    |V_2j/V_2i - V_1j/V_1i| / a_i (the modes' shapes V, the release's modal amplitudes a)."""
    mass, _ = theory.double_mass_stiffness(
        p.upper_mass, p.lower_mass, p.upper_length, p.lower_length, p.g
    )
    omegas, vectors = _mass_normalized_modes(p)
    a = vectors.T @ mass @ np.array([p.amplitude, p.amplitude])
    i, j = mode, 1 - mode
    gap = abs(omegas[j] - omegas[i])
    decay = (omegas[j] * dt) ** 6 / (144 * dt)
    projection = abs(a[j]) * decay * (1 / (2 * gap) + 2 / (gap**2 * run_duration(p)))
    weight = abs(vectors[1, j] / vectors[1, i] - vectors[0, j] / vectors[0, i]) / abs(a[i])
    return float(projection * weight)


#: samples a tone's period in :func:`_double_tone_shifts`'s grid (at least
#: TONE_GRID_SAMPLES over the run): the projections are sums over a smooth integrand
TONE_SAMPLES_PER_PERIOD = 16
TONE_GRID_SAMPLES = 2048


def _double_tone_shifts(p: DoubleParams) -> tuple[float, float]:
    """The relative shifts of the two fitted shapes over the run being judged
    (:func:`_double_tone_moves`' first part)."""
    return _double_tone_moves(p, run_duration(p))[0]


def _tone_grid_samples(p: DoubleParams, duration: float) -> int:
    """The samples of :func:`_double_tone_moves`' grid over ``duration`` s when no fit's
    grid is given: TONE_SAMPLES_PER_PERIOD in the fastest tone's period, at least
    TONE_GRID_SAMPLES."""
    frequencies, _ = theory.double_combination_tones(*_release(p))
    periods = float(frequencies.max()) * duration / (2 * math.pi)
    return max(TONE_GRID_SAMPLES, math.ceil(TONE_SAMPLES_PER_PERIOD * periods))


@closed_form_cache(maxsize=64)
def _double_tone_moves(
    p: DoubleParams, duration: float, samples: int | None = None
) -> tuple[tuple[float, float], tuple[float, float], tuple[float, float]]:
    """The relative shifts (signed) of the two modes' fitted shapes theta2/theta1 and of
    their fitted frequencies dw_i/w_i, over a run of ``duration`` s sampled at ``samples``
    evenly spaced times from 0 to ``duration`` (None: :func:`_tone_grid_samples`), that
    the cubic terms' combination tones (:func:`analytic.pendulum.double_combination_tones`,
    c_r cos(W t) in column r) make in the two-sinusoid fit, summed over the six tones; and
    the sums of the six tones' |dw_i/w_i|.

    A tone within a beat of a mode over the run T (|W - w_i| T of a few rad) is not told
    apart from it: the fit (two shared frequencies, each column's cos, sin and constant)
    takes part of it as the mode. To first order the fit's parameters move by the least
    squares solution J dx = c cos(W t) of its Jacobian J at the linear motion (columns
    A_rk cos, sin of w_k t and -A_rk t sin(w_k t) for the shared w_k, A_rk = a_k V_rk),
    the shape by da_2i/A_2i - da_1i/A_1i and the frequency by dw_i. At the 1:3 near-resonance of
    random_points(seed 0)[1] (3 w1 = 1.016 w2, |3 w1 - w2| T = 3.7 rad) the slow mode's
    third harmonic is 8e-4 of the fast mode in each column and moves its shape by -7.3e-6
    (the (2, -1) tone +1.1e-6), 18x the Lindstedt shift: with it, -5.80e-6 predicted
    against -5.87e-6 measured (the slow shape -9.3e-8 against -1.11e-7).

    A tone far from both modes still moves them through the window's ends, by about
    1/(D T) of itself (D its distance from the mode), and a sum over samples weighs each
    end half a spacing more than an integral does, so the reading depends on the grid. At
    random_points(seed 949)[2] (l1 = 0.093 m under l2 = 7.77 m, w2/w1 = 16.7, 5.2 slow
    periods) the tones at 3 w1 and w2 -+ 2 w1 move the slow frequency by -2.0e-9, -2.0e-9,
    +2.3e-9: -1.92e-9 on 2029 samples, -1.82e-9 on 4190, -1.73e-9 on 32768 (as 4e-7/n), and
    6.4e-9 a second of the window's length. Predicted on 4190 samples over exactly T where
    the fit read every 61st step, 2029 samples ending 0.035 s before T, the slow frequency
    was 1.72e-10 off against its tolerance 1.07e-10, and -2.0e-11 to +3.0e-10 at steps
    0.9 to 1.1 h with no trend (RK4's (w1 h)^4/120 is 4e-17); on the fit's own grid
    (:meth:`DoublePendulum.predict_measured`) 2.2e-13 to 3.2e-13 at six steps from h/2 to
    2h, the fast frequency's -1.2e-11 to -6.4e-11 (the 2h one RK4's 5e-11)."""
    from scipy import linalg

    frequencies, tones = theory.double_combination_tones(*_release(p))
    mass, _ = theory.double_mass_stiffness(
        p.upper_mass, p.lower_mass, p.upper_length, p.lower_length, p.g
    )
    omegas, vectors = _mass_normalized_modes(p)
    parts = vectors * (vectors.T @ mass @ np.array([p.amplitude, p.amplitude]))  # A_rk
    n = _tone_grid_samples(p, duration) if samples is None else samples
    t = np.linspace(0.0, duration, n)
    # unknowns: per column r (0, 1) the constant and cos, sin of each mode; then w_1, w_2
    jacobian = np.zeros((2 * n, 12))
    for r in (0, 1):
        rows = slice(r * n, (r + 1) * n)
        columns = [np.ones(n)]
        for w in omegas:
            columns += [np.cos(w * t), np.sin(w * t)]
        jacobian[rows, 5 * r : 5 * r + 5] = np.stack(columns, axis=1)
        for k in (0, 1):
            jacobian[rows, 10 + k] = -parts[r, k] * t * np.sin(omegas[k] * t)
    totals = [0.0, 0.0]
    frequency_moves = [0.0, 0.0]
    frequency_sizes = [0.0, 0.0]
    waves = np.cos(np.outer(t, frequencies))  # (n, 6): each tone's cos(W t)
    signals = np.concatenate([waves * tones[:, 0], waves * tones[:, 1]])  # (2n, 6)
    moves, *_ = linalg.lstsq(jacobian, signals)  # one solve serves every tone and both modes
    for move in moves.T:
        for mode in (0, 1):
            cosines = [move[5 * r + 1 + 2 * mode] for r in (0, 1)]
            totals[mode] += cosines[1] / parts[1, mode] - cosines[0] / parts[0, mode]
            frequency_moves[mode] += move[10 + mode] / omegas[mode]
            frequency_sizes[mode] += abs(move[10 + mode] / omegas[mode])
    return (
        (float(totals[0]), float(totals[1])),
        (float(frequency_moves[0]), float(frequency_moves[1])),
        (float(frequency_sizes[0]), float(frequency_sizes[1])),
    )


#: ulps of a column's largest amplitude its round-off walks a step, as the shape fit reads
#: it (:func:`_fit_floor`): an rms estimate over an oscillating run, measured 0.85 of it rms
#: and 2.66 at most over 51 runs, not labs/engine/tolerance.py's ULPS_PER_STEP (the
#: worst case of a round-off that adds linearly, a bound)
FIT_WALK_ULPS = 4


def _double_shape_tolerance(p: DoubleParams, dt: float, mode: int) -> float:
    """SAFETY x (|the amplitude's first-order shift of the mode shape theta2/theta1 (the
    other mode driven at this one's frequency by the cubic terms, Lindstedt) + the cubic
    terms' combination tones read by the fit as the mode, :func:`_double_tone_shifts`| +
    the other mode's RK4 decay leaking into the fit, :func:`_double_leak` + the run's
    round-off in the fit, :func:`_fit_floor`). RK4 keeps a linear system's
    eigenvectors: at the defaults the shape errors are the amplitude's (5.79e-10 and
    1.04e-10 at h/2, h, 2h alike; predicted 5.76e-10 and 1.03e-10 with the tones,
    5.66e-10 and 9.7e-11 without). Both terms scale as
    amplitude^2 (measured at seed 0's point 1: the fast shape's error 5.874e-6,
    1.477e-6, 3.698e-7 at amplitudes 8.8e-3, 4.4e-3, 2.2e-3, the same at h/2)."""
    _, shape_shift = _amplitude_shifts(p)
    nonlinear = abs(float(shape_shift[mode]) + _double_tone_shifts(p)[mode])
    return SAFETY * (nonlinear + _double_leak(p, dt, mode) + _fit_floor(p, dt, mode))


def _fit_floor(p: DoubleParams, dt: float, mode: int) -> float:
    """The fit's floor on a shape: the run's round-off in each column, a random walk of
    FIT_WALK_ULPS eps of the column's largest amplitude a step, FIT_WALK_ULPS eps sqrt(N)
    over the N steps, read against this mode's part of the column (the other mode's is
    the larger where this one is weak there): FIT_WALK_ULPS eps sqrt(N) x sum over the
    columns r of max_k |a_k V_rk| / |a_i V_ri|.

    An estimate, not a bound (its tolerance is SAFETY x it, no ``bound:``): the columns
    oscillate, so their roundings change sign and size from step to step. Measured where
    it holds 0.8 or more of the shape's estimate (17 seeded points at amplitude 1e-5 and 5
    slow periods, N = 4200 to 6000, each also with the amplitude one ulp up (nextafter) and
    with the step 3.1e-4 longer; 51 runs): the fast shape's error is 0.85 of it rms, 2.66
    at most, 0.25 median (tolerance/error 2.3 at least). The largest (0.95-2.7x, at seeds
    3, 8, 43, 80 and 182) move by under 5 % with the ulp and the step, so they are not
    round-off, which a one-ulp change redraws; the closed-form shapes are within 3e-15 of
    40-digit ones there; nor the amplitude's (seed 43's point 2: -1.24e-11, -1.19e-11,
    -1.01e-11 at 1, 2, 4e-5 rad), but the run's length: +1.95e-12 over 20 slow periods
    (seed 80's point 1: -5.4e-12, +1.3e-12), a bias of the fit not yet found. At
    random_points(seed 1)[2] (a 94 kg bob on an 8.6 m rod over a 1 kg one on 0.2 m, the
    sum 1.8e5, N = 1.42 M steps) the fast shape is off by 7.0e-8, 0.38 of it (5.5e-7,
    3.0x, on an earlier tree: which change moved it is not traced).

    It stood at 1e-11 x that sum (a resolution measured as the error left over the
    Lindstedt shift and the RK4 leak, before the combination tones were modelled), and
    held the fast shape's tolerance at 213x its error at the second seeded study point
    (sum 1.0e4). The sum is the mass matrix's condition number at those two points (1.8e5
    and 9.4e3): a round-off in the accelerations, from the solve through M, is amplified
    by up to it."""
    mass, _ = theory.double_mass_stiffness(
        p.upper_mass, p.lower_mass, p.upper_length, p.lower_length, p.g
    )
    _, vectors = _mass_normalized_modes(p)
    a = vectors.T @ mass @ np.array([p.amplitude, p.amplitude])
    parts = np.abs(vectors * a)  # parts[r, k]: mode k's amplitude in column r
    weight = sum(parts[r].max() / parts[r, mode] for r in (0, 1))
    return float(FIT_WALK_ULPS * EPS * math.sqrt(default_steps(p, dt)) * weight)


def _mass_normalized_modes(p: DoubleParams) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies (rad/s) and mass-normalized mode vectors V (V^T M V = I) as columns."""
    from scipy import linalg

    mass, stiffness = theory.double_mass_stiffness(
        p.upper_mass, p.lower_mass, p.upper_length, p.lower_length, p.g
    )
    eigenvalues, vectors = linalg.eigh(stiffness, mass)
    return np.sqrt(eigenvalues), vectors


#: steps per period of the large release's fastest rate (the energy bound on it,
#: :func:`_double_fast_rate`): the energy case is chaotic and has no oscillator's error
#: model to choose its step from, so its step stays what its drift bound was derived
#: and measured at (1.3e-7 against the bound's 1.9e-4 at the defaults)
LARGE_RELEASE_STEPS_PER_PERIOD = 100


def double_timestep(p: DoubleParams, accuracy: float) -> float:
    """The shorter of the step at which the fast mode's estimated frequency error
    (w2 h)^4/120 meets ``accuracy`` (:func:`labs.engine.tolerance.rk4_timestep`: the
    convergence quantity's, and the slow mode's and the shapes' are smaller) and
    1/LARGE_RELEASE_STEPS_PER_PERIOD of the large release's fastest period. That rate is
    at least the fast mode's, so at accuracies above (2 pi/100)^4/120 = 1.3e-7 the
    second always binds: at the defaults 2.29e-3 s against 1.81e-2 s (the modes' error
    is 2e-10 there, over-resolved for the energy case's sake); a tighter ``--accuracy``
    shortens the step from the modes' error model."""
    fast_mode = float(_modes(p)[0][1])
    large = 2 * math.pi / _double_fast_rate(p) / LARGE_RELEASE_STEPS_PER_PERIOD
    return min(rk4_timestep(fast_mode, accuracy), large)


#: the fit's stride: every FIT_STRIDE-th sample of the modes case at least. The lab's
#: step puts LARGE_RELEASE_STEPS_PER_PERIOD steps or more in the fastest period of either
#: case (at any --accuracy), so the fit sees 6 samples or more a fast period (Nyquist:
#: 2). Measured at the defaults (22 853 samples), the four fitted numbers moved from
#: those of every sample by at most 3.9e-3 of their tolerances at stride 16 (1.7e-2 at
#: 64), the fit's CPU time 87 ms -> 10 ms
FIT_STRIDE = 16
#: past this many samples the stride grows so that the fit holds no more (a run 10x the
#: default: 228 515 samples), down to FIT_SAMPLES_PER_TURN a turning period
FIT_SAMPLES = 2048
#: the fewest samples the fit keeps in the shortest turning period either rod shows
#: (:func:`_fit_stride`): 8, four times Nyquist's 2; it binds at a step coarser than the
#: lab's (``--timestep``, the convergence study's 8h rung) and in a run 10x the default
FIT_SAMPLES_PER_TURN = 8


def _fit_stride(traj: Trajectory) -> int:
    """The larger of FIT_STRIDE and the stride that keeps FIT_SAMPLES samples, but at
    most the shortest turning period of the two rods (their rates' sign changes, two a
    period, counted over the run a block at a time) over FIT_SAMPLES_PER_TURN samples.
    From the trajectory alone."""
    model = traj.model
    columns = [int(model.jnt_dofadr[model.joint(j).id]) for j in ("shoulder", "elbow")]
    changes = np.zeros(2)
    last = None
    for block in record_blocks(traj):
        signs = np.signbit(block.qvel[:, columns])
        if last is not None:
            signs = np.vstack([last, signs])
        changes += np.count_nonzero(np.diff(signs, axis=0), axis=0)
        last = signs[-1:].copy()
    n = traj.time.size
    periods = max(float(changes.max()) / 2, 1.0)
    wanted = max(FIT_STRIDE, math.ceil(n / FIT_SAMPLES))
    return int(max(1, min(wanted, n / periods // FIT_SAMPLES_PER_TURN)))


def _fit_samples(traj: Trajectory) -> tuple[np.ndarray, np.ndarray]:
    """Every :func:`_fit_stride`-th sample of the modes case (from the first), read a
    block at a time: their times (s) and the rods' absolute angles theta1 (the shoulder)
    and theta2 = theta1 + elbow, (n/stride, 2) rad."""
    stride = _fit_stride(traj)
    shoulder, elbow = (
        int(traj.model.jnt_qposadr[traj.model.joint(j).id]) for j in ("shoulder", "elbow")
    )
    times, angles = [], []
    start = 0
    for block in record_blocks(traj):
        rows = slice((-start) % stride, None, stride)
        start += block.time.size
        theta1 = block.qpos[rows, shoulder]
        times.append(np.array(block.time[rows]))
        angles.append(np.stack([theta1, theta1 + block.qpos[rows, elbow]], axis=1))
    return np.concatenate(times), np.concatenate(angles)


def _energy_drift(traj: Trajectory, p: DoubleParams) -> tuple[float, float]:
    """The large release's first energy E_0 and max |E - E_0| (J), E = sum_i m_i
    (|v_i|^2/2 + g z_i) of the two bobs from their site sensors, read a block at a time."""
    first, drift = None, 0.0
    for block in record_blocks(traj):
        energy = np.zeros(block.time.size)
        for body, mass in (("upper", p.upper_mass), ("lower", p.lower_mass)):
            pos, vel = block.sensor(f"{body}_pos"), block.sensor(f"{body}_vel")
            energy += 0.5 * mass * np.sum(vel**2, axis=1) + mass * p.g * pos[:, 2]
        if first is None:
            first = float(energy[0])
        drift = max(drift, float(np.max(np.abs(energy - first))))
    if first is None:
        raise ValueError("the large release's record holds no sample")
    return first, drift


def _double_duration(p: DoubleParams) -> float:
    """The run's default length, s: slow_periods slow periods, and at least 4 beats of the
    two modes, 8 pi over their gap, so that the spectrum separates them before the fit
    refines them (as the spring chain's): with close modes (a light lower bob, l1 ~ l2) 5
    slow periods held one beat, and the fit mixed the modes (slow shape off by 1.4e-2)."""
    slow, fast = (float(w) for w in _modes(p)[0])
    return max(p.slow_periods * 2 * math.pi / slow, 8 * math.pi / (fast - slow))


#: the fewest radians |3 w1 - w2| T the slow mode's third harmonic and the fast mode drift
#: apart over the run T: one beat, 2 pi. A record of length T resolves two frequencies
#: 2 pi / T apart (the spectral peak's half-width, Rayleigh's criterion); closer, the fit
#: (which starts from the spectrum's peaks) sees one peak, and at 3 w1 = w2 exactly the
#: cubic terms' tone grows without bound (its first-order amplitude has w2^2 - 9 w1^2 in
#: its denominator). Measured at random_points(seed 0)[1] (3 w1 = 1.016 w2): at 3.66 rad
#: the fit read the fast mode 2.3e-6 off its shifted frequency (a quarter of the shift)
#: and its shape 5.9e-6; at 7.3, 14.7, 58.6 rad (slow_periods 2x, 4x, 16x) the frequency's
#: reading fell to 1.8e-6, 1.5e-7, 1.2e-8
THIRD_HARMONIC_BEAT = 2 * math.pi


def _check_third_harmonic(p: DoubleParams) -> None:
    """Refuse a run too short to tell the fast mode from the slow mode's third harmonic:
    |3 w1 - w2| T < THIRD_HARMONIC_BEAT (T the default run, :func:`_double_duration`)."""
    slow, fast = (float(w) for w in _modes(p)[0])
    detuning = abs(3 * slow - fast)
    duration = _double_duration(p)
    if detuning * duration >= THIRD_HARMONIC_BEAT:
        return
    ceiling = next(q.max for q in DoublePendulum.parameters() if q.name == "slow_periods")
    needed = slow / detuning if detuning > 0 else math.inf
    longer = (
        f"raise slow_periods to at least {math.ceil(needed * 10) / 10:g} (a longer run tells "
        "them apart), or "
        if needed <= ceiling
        else f"a run long enough to tell them apart needs slow_periods {needed:.3g}, over its "
        f"maximum {ceiling:g}: "
    )
    raise InputError(
        f"double_pendulum: the fast mode is nearly three times the slow one "
        f"(w2/w1 = {fast / slow:.4f}, w2 = {fast:.4g} rad/s, 3 w1 = {3 * slow:.4g} rad/s): "
        f"over the run's {duration:.3g} s they drift only |3 w1 - w2| T = "
        f"{detuning * duration:.3g} rad apart, less than one beat (2 pi), so the fit cannot "
        "tell the fast mode from the slow mode's third harmonic, whose amplitude grows "
        f"without bound as w2/w1 reaches 3; {longer}change the lengths or masses so that "
        "w2/w1 moves away from 3"
    )


@register
class DoublePendulum(System):
    name = "double_pendulum"
    #: the view shows the large-amplitude release (case 2): the modes case moves 1e-4 rad
    view_case = 1
    #: the page offers every case; cases 3 and 4 release each normal mode alone at a
    #: visible small amplitude (0.1 rad: the period shifts by $A^2/16$ = 6e-4), so the
    #: mode shapes can be watched: rods in step (slow), in opposition (fast)
    #: both joints: in step (slow mode) or in opposition (fast mode), the elbow's angle
    #: being the lower rod's relative to the upper
    view_plot = Plot("joint", ("shoulder", "elbow"), "shoulder and elbow angles")
    view_cases = (
        "small release of the upper rod: both modes (1e-4 rad, measured)",
        "large release of both rods: chaotic (energy measured)",
        "slow mode alone: the rods swing in step",
        "fast mode alone: the rods swing in opposition",
    )
    overlays = (
        Trail("upper_bob", name="upper_path", role="bob", description="the upper bob's path"),
        Trail(
            "lower_bob", name="lower_path", role="bob_secondary", description="the lower bob's path"
        ),
    )
    title = "Double pendulum: normal modes and energy"
    section = "9.4"
    tags = ("pendulum", "core", "conservative", "modes")
    model_file = "pendulum/double.xml"
    Params = DoubleParams
    named_elements = (
        "upper",
        "lower",
        "shoulder",
        "elbow",
        "upper_bob",
        "lower_bob",
        "upper_pos",
        "upper_vel",
        "lower_pos",
        "lower_vel",
    )
    notes = (
        "Released from a small angle of the upper rod alone, the motion is a sum of "
        "the two normal modes; a two-frequency fit gives their frequencies and, from "
        "each component's amplitudes, the mode shapes $\\theta_2/\\theta_1$. The "
        "frequencies are predicted at the release amplitude (the linear modes' shifted "
        "by the cubic terms, Lindstedt's method); the linear ones are shown beside them. "
        "Refused where the fast mode is within a beat of three times the slow one over "
        "the run. Released from a "
        "large angle the motion is chaotic; only the energy is predicted (constant)."
    )
    quantities = (
        Quantity(
            "slow_mode_frequency",
            "rad/s",
            "first normal mode",
            "relative",
            lambda p, dt: _double_frequency_tolerance(p, dt, 0),
            "SAFETY x (RK4 phase error $(\\omega_1 h)^4/120$ at the mode's own frequency, "
            "plus the amplitude$^4$ terms the prediction leaves out, $\\sigma(\\sigma + "
            "\\rho_1)$: $\\sigma$ the larger first-order shift, $\\rho_1$ the largest "
            "combination tone in the mode over its amplitude) + the fit's floor; the "
            "prediction is the linear frequency shifted by the release amplitude "
            "(Lindstedt's method on the cubic terms, both modes' self- and cross-terms) "
            "and by the fit's reading of the combination tones",
        ),
        Quantity(
            "fast_mode_frequency",
            "rad/s",
            "second normal mode",
            "relative",
            lambda p, dt: _double_frequency_tolerance(p, dt, 1),
            "SAFETY x (RK4 phase error $(\\omega_2 h)^4/120$, plus the amplitude$^4$ terms "
            "the shifted prediction leaves out, $\\sigma(\\sigma + \\rho_2)$, as the slow "
            "mode's) + the fit's floor",
        ),
        Quantity(
            "slow_mode_shape",
            "1",
            "$\\theta_2/\\theta_1$ in the first mode",
            "relative",
            lambda p, dt: _double_shape_tolerance(p, dt, 0),
            "SAFETY x the release amplitude's first-order shift of the shape: the cubic "
            "terms drive the other mode at this one's frequency, "
            "$b = -F/(\\omega_j^2 - \\omega_i^2)$ (Lindstedt), and their combination "
            "tones ($3\\omega_1$, $2\\omega_1 - \\omega_2$, ...) within a beat of a mode "
            "over the run, which the two-sinusoid fit reads as part of it; RK4 keeps the "
            "linear eigenvectors",
        ),
        Quantity(
            "fast_mode_shape",
            "1",
            "$\\theta_2/\\theta_1$ in the second mode",
            "relative",
            lambda p, dt: _double_shape_tolerance(p, dt, 1),
            "as the slow mode's shape: SAFETY x the amplitude's first-order shift of it "
            "and the combination tones the fit reads as the mode (the slow mode's third "
            "harmonic, near $\\omega_2$ where $3\\omega_1 \\approx \\omega_2$)",
        ),
        Quantity(
            "energy_drift",
            "1",
            "$\\max |E - E_0| / |E_0 - E_{rest}|$ at large amplitude",
            "absolute",
            lambda p, dt: (
                round(run_duration(p) / dt) * (_double_fast_rate(p) * dt) ** 5 / 120 + FLOOR
            ),
            f"{BOUND} RK4's local error $(W h)^5/120$ per step at W, an energy bound on "
            "the fastest rate (27 rad/s at the defaults against a fast mode of 5.8 rad/s, "
            "so $(W/\\omega_2)^5$ = 2400x a typical step's), added without cancellation "
            "over the N steps (a chaotic motion has no oscillator's $h^6$); measured "
            "1.3e-7 against 1.9e-4 at the defaults, and it falls as $h^{4.5}$. A light upper "
            "bob breaks it (the drift 20x over it at $m_1/m_2 = 0.01$, 0.78 of it at 0.05 "
            "and a 3 rad release): $m_1/m_2 < 0.05$ is refused",
        ),
        Quantity(
            "slow_linear_frequency",
            "rad/s",
            "first normal mode against the linear closed form (9.4)",
            "relative",
            lambda p, dt: _linear_gap_tolerance(p, dt, 0),
            "informational: the fitted slow frequency against the linear modes' "
            "$\\omega_1$ (9.4); the gap is the release amplitude's shift and the fit's "
            "reading of the combination tones, which the graded frequency predicts; the "
            "tolerance is that gap plus the graded one",
            graded=False,
        ),
        Quantity(
            "fast_linear_frequency",
            "rad/s",
            "second normal mode against the linear closed form (9.4)",
            "relative",
            lambda p, dt: _linear_gap_tolerance(p, dt, 1),
            "informational: the fitted fast frequency against the linear $\\omega_2$ "
            "(9.4), as the slow mode's",
            graded=False,
        ),
    )
    # The fast mode: the energy drift of a chaotic motion has no clean power law, and the
    # slow mode's error sits near the fit's floor sooner.
    convergence = Convergence(
        "fast_mode_frequency", factors=(8.0, 4.0, 2.0, 1.0), expected_order=4.0
    )

    def check(self, p: DoubleParams) -> None:
        _check_third_harmonic(p)
        ratio = p.upper_mass / p.lower_mass
        if ratio < LIGHTEST_UPPER_RATIO:
            raise InputError(
                f"double_pendulum: upper_mass / lower_mass = {ratio:.3g} is below "
                f"{LIGHTEST_UPPER_RATIO:g}: so light an upper bob is whipped around by the "
                "heavy one on the tensioned rods, and RK4's energy error in the large "
                "release grows past what the lab can bound; raise upper_mass to at least "
                f"{LIGHTEST_UPPER_RATIO * p.lower_mass:.3g} kg or lower lower_mass to at "
                f"most {p.upper_mass / LIGHTEST_UPPER_RATIO:.3g} kg"
            )

    def edit(self, spec: mujoco.MjSpec, p: DoubleParams) -> None:
        _gravity(spec, p.g)
        l1, l2 = p.upper_length, p.lower_length
        for body, length, mass in (("upper", l1, p.upper_mass), ("lower", l2, p.lower_mass)):
            spec.body(body).ipos = [0, 0, -length]
            spec.body(body).mass = mass
            spec.body(body).inertia = [_bob_inertia(mass, length)] * 3
            spec.geom(f"{body}_rod").fromto = [0, 0, 0, 0, 0, -length]
            spec.geom(f"{body}_bob").pos = [0, 0, -length]
            spec.site(f"{body}_bob").pos = [0, 0, -length]
        spec.body("lower").pos = [0, 0, -l1]

    #: the fast mode's estimated frequency error the default step meets (at most)
    accuracy = DEFAULT_ACCURACY

    def timestep(self, p: DoubleParams) -> float:
        return double_timestep(p, DEFAULT_ACCURACY)

    def timestep_for(self, p: DoubleParams, accuracy: float | None) -> float:
        return double_timestep(p, DEFAULT_ACCURACY if accuracy is None else accuracy)

    def duration(self, p: DoubleParams) -> float:
        return _double_duration(p)

    def initial_states(self, data: mujoco.MjData, p: DoubleParams) -> Iterator[None]:
        data.joint("shoulder").qpos = p.amplitude
        yield
        # both rods at the same absolute angle: the elbow's relative angle is zero
        data.joint("shoulder").qpos = p.large_amplitude
        yield
        # each mode alone, for the view: theta1 = A, theta2 = shape A (absolute angles), so
        # the elbow's relative angle is (shape - 1) A
        _, shapes = _modes(p)
        for mode in (0, 1):
            data.joint("shoulder").qpos = p.mode_amplitude
            data.joint("elbow").qpos = (float(shapes[1, mode]) - 1.0) * p.mode_amplitude
            yield

    def measure(self, trajectories: list[Trajectory], p: DoubleParams) -> dict[str, float]:
        small, large = trajectories[:2]  # cases 3 and 4 (the modes alone) are the view's
        # both read a block at a time: the fit holds every _fit_stride-th sample of the
        # modes case, the energy one block's values
        time, angles = _fit_samples(small)
        omegas, amplitudes = measure.frequencies(time, angles, 2)
        rest = -(p.upper_mass + p.lower_mass) * p.g * p.upper_length - p.lower_mass * p.g * (
            p.upper_length + p.lower_length
        )
        start, drift = _energy_drift(large, p)
        return {
            "slow_mode_frequency": float(omegas[0]),
            "fast_mode_frequency": float(omegas[1]),
            "slow_mode_shape": float(amplitudes[0, 1] / amplitudes[0, 0]),
            "fast_mode_shape": float(amplitudes[1, 1] / amplitudes[1, 0]),
            "energy_drift": drift / abs(start - rest),
            "slow_linear_frequency": float(omegas[0]),
            "fast_linear_frequency": float(omegas[1]),
            # the fit's grid, for the prediction of its reading of the combination tones
            "fit_span": float(time[-1] - time[0]),
            "fit_samples": float(time.size),
        }

    def predict(self, p: DoubleParams) -> dict[str, float]:
        """The closed forms over the run being judged, the combination tones read on
        :func:`_tone_grid_samples` evenly spaced samples over the whole run."""
        return self._predictions(p, _predicted_frequencies(p))

    def predict_measured(self, p: DoubleParams, measured: Mapping[str, float]) -> dict[str, float]:
        """The closed forms, the combination tones read on the fit's own grid (``fit_span``
        s, ``fit_samples`` samples, which :meth:`measure` reads from the trajectory): every
        stride-th step from the release, ending up to a stride before the run's end
        (:func:`_double_tone_moves` has the figures)."""
        span, samples = measured["fit_span"], int(measured["fit_samples"])
        return self._predictions(p, _predicted_frequencies(p, span, samples))

    def _predictions(self, p: DoubleParams, shifted: np.ndarray) -> dict[str, float]:
        omegas, shapes = _modes(p)
        return {
            "slow_mode_frequency": float(shifted[0]),
            "fast_mode_frequency": float(shifted[1]),
            "slow_mode_shape": float(shapes[1, 0]),
            "fast_mode_shape": float(shapes[1, 1]),
            "energy_drift": 0.0,
            "slow_linear_frequency": float(omegas[0]),
            "fast_linear_frequency": float(omegas[1]),
        }
