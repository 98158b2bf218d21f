"""What the vibration labs share: the helpers, parameter bases and tolerances that more
than one of the family's systems (or its tests) use."""

from __future__ import annotations

import cmath
import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from analytic import closed_form_cache
from analytic import vibration as theory
from labs.engine import measure
from labs.engine.errors import InputError
from labs.engine.extrema import QUINTIC, quintic_stationary
from labs.engine.overlays import Ghost
from labs.engine.system import System, param
from labs.engine.tolerance import DEFAULT_ACCURACY, FLOOR, SAFETY, run_length

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory

#: the reference steps per shortest period (natural or forcing): RK4 error (2 pi/100)^4/120
#: ~ 1e-7. The labs whose error model is RK4's choose their default step from it for the
#: accuracy target (:func:`accuracy_step`); the forced vibration (its held force's
#: (Omega h)^2/24) and the pulses (a pulse on whole steps) keep it
STEPS_PER_PERIOD = 100
#: the coarsest step :func:`accuracy_step` takes, in reference steps: T/25, w h = 0.25,
#: where the leading-order RK4 estimates of every quantity still hold. At 7.5x (w h =
#: 0.47, a seismometer far below its range, seeded point) the phase's read 1.2x its
#: tolerance while the amplitude met the target; damping_regimes, checked at 8x its fast
#: root's T/100, takes its own (AccuracyStep.coarsest_reference)
COARSEST_REFERENCE = 4.0


#: the relative miss at which :func:`accuracy_step`'s iteration stops
STEP_MISS = 1e-3


@closed_form_cache(maxsize=1024)
def accuracy_step(
    system: System, p: Any, reference: float, accuracy: float, coarsest: float
) -> float:
    """The step (s) at which the lab's own estimate of its convergence quantity's error
    meets ``accuracy``: that quantity's tolerance without its safety factor and floor,
    e(h) = (tol(p, h) - FLOOR) / SAFETY (RK4's error model of the lab, its oscillator's
    (w h)^4/120 or (t h^4/120) A^5 e^{tA} s0, plus the Hermite readings).

    e grows as h^q, q the study's expected order, so from the ``reference`` step (the
    lab's T/100) h <- h (accuracy / e(h))^(1/q) until e(h) is within :data:`STEP_MISS` of
    the target (two or three evaluations: a base-excited lab's held-input error takes a
    matrix exponential each), at most ``coarsest`` x ``reference``. The
    estimate is the lab's own run's (a ``--duration`` does not move the step). Cached:
    the engine asks a point's step many times."""
    quantity = system.quantity(system.convergence.quantity)
    order = system.convergence.expected_order
    step = reference
    for _ in range(8):
        with run_length(None):
            estimate = (quantity.tolerance_at(p, step) - FLOOR) / SAFETY
        if estimate <= 0:
            return coarsest * reference
        if abs(estimate / accuracy - 1) <= STEP_MISS:
            break
        step = min(step * (accuracy / estimate) ** (1 / order), coarsest * reference)
    return step


class AccuracyStep:
    """A lab whose default step meets :data:`DEFAULT_ACCURACY` on its convergence
    quantity's estimated error (:func:`accuracy_step`), from its T/100 reference step
    :meth:`reference_step`; ``--accuracy`` scales it by the study's order
    (System.timestep_for)."""

    #: the convergence quantity's estimated error the default step is chosen for
    accuracy = DEFAULT_ACCURACY
    #: the coarsest default step, in reference steps (:data:`COARSEST_REFERENCE`)
    coarsest_reference = COARSEST_REFERENCE

    def reference_step(self, p: Any) -> float:
        raise NotImplementedError

    def timestep(self, p: Any) -> float:
        return accuracy_step(
            self, p, self.reference_step(p), DEFAULT_ACCURACY, self.coarsest_reference
        )


class PeakStudy:
    """A lab whose convergence quantity is a transient's peak (step_response,
    rectangular_pulse): its ladder is moved into the asymptotic range only where its
    error model's slope there is under the expected order.

    RK4's h^4 error at a peak is small at some parameters (it vanishes at an undamped
    step's peak, and is 1.3e-6 of an error of 1.1e-5 at zeta 0.7), where the h^5 term
    competes and the slope of the exact error model (:func:`rk4_free_error`) sits above 4
    down many halvings (at zeta 0.7, four halvings brought it closer each time and left
    the finest rung at 2e-13, refused). An order above the expected one is judged by every
    rung's error against its tolerance (compare.order_verdict's "within tolerance"), so
    that ladder stays; one under it (a coarse ladder whose h^5 term flattens the errors,
    rectangular_pulse at a seeded point: model slope 3.67) moves finer."""

    def convergence_at(self, p: Any) -> Any:
        from labs.engine.asymptotic import MODEL_SLACK, estimates, slope

        study = self.convergence
        step = self.timestep(p)
        steps = [step * f for f in study.factors]
        order = slope(steps, estimates(self, p, study.quantity, steps))
        if order > study.expected_order + MODEL_SLACK:
            return study
        return super().convergence_at(p)


#: transient left at the start of the measured window, relative to the measured amplitude:
#: below the smallest error of the convergence studies (1e-8 in the base-excited labs)
RESIDUAL = 1e-9


#: base mass over the mass, for the base-excited models (the base barely feels the mass)
BASE_MASS_RATIO = 1e4


#: relative interpolation error of a cubic Hermite interpolant of an oscillation,
#: h^4 max|x''''| / 384 with max|x''''| = w^4 amplitude
HERMITE = 1 / 384


def rk4_response_error(
    times: np.ndarray, x0: float, v0: float, natural: float, damping_ratio: float, timestep: float
) -> tuple[np.ndarray, np.ndarray]:
    """Leading-order RK4 error of free vibration from (x0, v0), displacement and velocity.

    e(t) = -(t h^4 / 120) A^5 e^{tA} s0, A = [[0, 1], [-w^2, -2 zeta w]]; e^{tA} q is the
    free response from q, so the error is the free response from A^5 s0 scaled by t.
    """
    w, z = natural, damping_ratio
    a = np.array([[0.0, 1.0], [-w * w, -2 * z * w]])
    q = np.linalg.matrix_power(a, 5) @ np.array([x0, v0])
    ex, ev = theory.free_response(times, q[0], q[1], w, z)
    scale = -np.asarray(times) * timestep**4 / 120
    return scale * ex, scale * ev


def _rk4_step_error(p: Any, dt: float, times: np.ndarray) -> np.ndarray:
    """|e(t)| of the response to a force F0 switched on at t = 0: the free vibration
    about x_st from (-x_st, 0) (RK4 holds the static deflection exactly: its fixed point
    solves (1 - T4(hA)) s = h R4(hA) B u, and 1 - T4(z) = -z R4(z))."""
    x_st = p.force_amplitude / p.stiffness
    ex, _ = rk4_response_error(times, -x_st, 0.0, _wn(p), p.damping_ratio, dt)
    return np.abs(ex)


def maxima(
    t: np.ndarray,
    x: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    a_end: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Times and values of the maxima of x: the times where the velocity v crosses zero
    downward (Hermite with the acceleration a as its slope, O(h^4)); the values the
    maxima of the quintic Hermite interpolant of x, v and a (:func:`quintic_stationary`:
    its error h^6 max|x^(6)|/46080, where a cubic reading of x and v alone had h^4
    max|x^(4)|/384, which jumped with where the peak fell between two samples: -1.8e-6
    to -3.5e-11 down a step_response ladder). ``a_end``: each interval's acceleration at
    its end sample (:func:`interval_accelerations`), where a force switches there."""
    times = measure.crossings(t, v, a, direction=-1)
    if times.size == 0:
        return times, times.copy()
    _, values = quintic_stationary(t, x, v, a, times, d2xdt2_end=a_end)
    return times, values


def interval_accelerations(traj: Trajectory) -> tuple[np.ndarray, np.ndarray]:
    """(a, a_end): the oscillator's recorded acceleration at each sample (the model's
    equation at the recorded state under the control held from that sample on), and each
    step's acceleration at its end under its own control, a_{k+1} + (f_k - f_{k+1})/m
    (f the recorded actuator force on the slide, m the model's mass): where a pulse
    switches off on a step boundary, x'' jumps there by F0/m, and the interval before it
    ends with the force still on."""
    a = traj.sensor("acceleration")[:, 0]
    force = traj.sensor("applied_force") * float(traj.model.actuator("force").gear[0])
    mass = float(traj.model.body("mass").mass[0])
    return a, a[1:] + (force[:-1] - force[1:]) / mass


def rk4_free_error(
    times: np.ndarray, x0: float, v0: float, natural: float, damping_ratio: float, timestep: float
) -> tuple[np.ndarray, np.ndarray]:
    """RK4's error of free vibration from (x0, v0), displacement and velocity, to every
    order in h (the leading order is :func:`rk4_response_error`).

    RK4's samples are s_n = T4(hA)^n s0, T4(z) = 1 + z + z^2/2 + z^3/6 + z^4/24: they lie
    on e^{t A_h} s0, A_h = ln T4(hA)/h, which has A's eigenvectors (1, lambda) and the
    eigenvalues mu = ln T4(h lambda)/h. With s0 = sum c (1, lambda), the error is
    sum c e^{lambda t} (e^{(mu - lambda) t} - 1) (1, lambda), its real part (zeta != 1).
    At a step_response peak (w h = 0.21, zeta 0.1): 8.49e-6 where the leading order says
    1.41e-5; the run's quintic-read peak is off by 8.42e-6 (RK4's h^5 term, which the
    leading order leaves out, is 40 % of the error there)."""
    w, z = natural, damping_ratio
    if abs(z - 1) < 1e-9:
        raise ValueError("rk4_free_error: a critically damped oscillator has one eigenvector")
    root = cmath.sqrt(complex(z * z - 1))
    lams = (w * (-z + root), w * (-z - root))
    t = np.asarray(times, dtype=float)
    ex = np.zeros(t.shape, dtype=complex)
    ev = np.zeros(t.shape, dtype=complex)
    for lam, other in (lams, lams[::-1]):
        c = (v0 - other * x0) / (lam - other)
        zh = timestep * lam
        mu = cmath.log(1 + zh + zh * zh / 2 + zh**3 / 6 + zh**4 / 24) / timestep
        d = c * np.exp(lam * t) * np.expm1((mu - lam) * t)
        ex += d
        ev += lam * d
    return ex.real, ev.real


#: max |s - H5(s)| over a step (H5 = 10 s^3 - 15 s^4 + 6 s^5, the quintic Hermite basis
#: function of the end value): the reading's weight on a velocity offset common to both
#: samples, at s = 0.24 and 0.76
VELOCITY_WEIGHT = 0.1467
#: max s^2 (1 - s)^2 / 2 over a step: its weight on a common acceleration offset, at s = 1/2
ACCELERATION_WEIGHT = 1 / 32


def peak_reading_error(natural: float, damping_ratio: float, timestep: float) -> float:
    """The quintic peak reading's error (:func:`maxima`) on RK4's samples, relative to the
    peak's distance D from the equilibrium it oscillates about.

    The samples lie on RK4's own solution e^{t A_h} s0 (A_h = A - h^4 A^5/120 + ...:
    :func:`rk4_free_error`), whose peak the reading should find, but the recorded
    velocity and acceleration are the model's, (A s)_x and (A^2 s)_x, not that solution's
    derivatives: at the peak's state q = (D, 0) they are off by dv = h^4 (A^5 q)_x/120
    and da = h^4 (A^6 q)_x/60 (dv vanishes undamped), which the interpolant carries as
    h dv (s - H5(s)) and h^2 da s^2 (1 - s)^2/2 (at most :data:`VELOCITY_WEIGHT` and
    :data:`ACCELERATION_WEIGHT` of them), beside its own error h^6 max|x^(6)|/46080
    (extrema.QUINTIC; |x^(6)| <= w^6 D/sqrt(1 - zeta^2), the free motion's amplitude
    through a peak). At a step_response peak (zeta 0.1, w h = 0.21): 1.7e-7 of D, where
    the run read 6.4e-8 off RK4's peak (0.75 % of its error); the interpolant's own part,
    read from the exact response's samples, 4.2e-10 (the cubic reading's: 1.8e-6)."""
    w, z, h = natural, damping_ratio, timestep
    a = np.array([[0.0, 1.0], [-1.0, -2 * z]])  # A / w
    fifth = np.linalg.matrix_power(a, 5)[0, 0]
    sixth = np.linalg.matrix_power(a, 6)[0, 0]
    wh = w * h
    velocity = VELOCITY_WEIGHT * abs(fifth) * wh**5 / 120
    acceleration = ACCELERATION_WEIGHT * abs(sixth) * wh**6 / 60
    own = QUINTIC * wh**6 / math.sqrt(1 - z * z)
    return float(velocity + acceleration + own)


def phasor(t: np.ndarray, signal: np.ndarray, omega: float) -> complex:
    """P with signal ~ Im(P e^{i omega t}) + c0 + c1 (t - mean t): least squares.

    |P| is the amplitude and arg P the phase of the part at omega; the offset and trend
    columns keep a slow drift out of it."""
    centred = t - t.mean()
    basis = np.stack([np.sin(omega * t), np.cos(omega * t), np.ones_like(t), centred], axis=1)
    coeffs, *_ = np.linalg.lstsq(basis, signal, rcond=None)
    return complex(coeffs[0], coeffs[1])


def drive_frequency(traj: Trajectory) -> float:
    """Omega [rad/s] of the sinusoidal drive a run applied, read from its recorded controls.

    Samples c_k = C sin(Omega t_k + a) on the step grid obey c_{k+m} + c_{k-m} =
    2 cos(m Omega h) c_k for any lag m, so cos(m Omega h) = sum (c_{k+m} + c_{k-m}) c_k /
    (2 sum c_k^2), exact to rounding: the phasor fits use the frequency the run was driven
    at, no formula for it. At lag 1, cos(Omega h) is within (Omega h)^2/2 of 1, where acos
    amplifies the sums' rounding by 1/(Omega h)^2: Omega was off by 1e-11 of itself at
    --accuracy 1e-6 and 5e-10 at 1e-8 (forced_vibration's largest corner, 1.2 M steps),
    which moved its fitted phase by 5e-11 rad, half its tolerance, though the phase is read
    against the drive's own phasor (:func:`drive_phasor`, free of it to first order only).
    So lag 1 gives a first reading and the lag m nearest a quarter period (m Omega h near
    pi/2, where acos does not amplify) the reading itself: to about 1e-14 of Omega."""
    c = traj.ctrl[:-1, 0]  # the last row repeats the last control (see simulate)
    if c.size < 3 or not np.any(c):
        raise ValueError("the run carries no sinusoidal drive to read its frequency from")
    first = _lagged_angle(c, 1)
    lag = max(1, min(round(0.5 * math.pi / first) if first > 0 else 1, (c.size - 1) // 2))
    return _lagged_angle(c, lag) / (lag * traj.timestep)


def _lagged_angle(c: np.ndarray, lag: int) -> float:
    """m Omega h in [0, pi] from cos(m Omega h) = sum (c_{k+m} + c_{k-m}) c_k / (2 sum c_k^2)."""
    middle = c[lag:-lag]
    cosine = float(np.sum((c[2 * lag :] + c[: -2 * lag]) * middle) / (2 * np.sum(middle**2)))
    return math.acos(min(1.0, max(-1.0, cosine)))


def drive_phasor(traj: Trajectory, window: np.ndarray, omega: float) -> complex:
    """The phasor of the drive a run applied (:func:`phasor` of its recorded controls),
    fitted at ``omega`` over the same samples ``window`` as the response, each control
    placed at the midpoint t_k + h/2 of the step it was held over (row k is applied from
    t_k to t_{k+1}; the last row repeats the last control and is left out).

    A phase read as arg(response) - arg(drive) at the same ``omega`` over the same samples
    is free of an error dOmega in ``omega`` to first order: each fit of a sinusoid at the
    wrong frequency moves its phase by dOmega (t_mean - 0), the same for both. Read against
    t = 0 instead, :func:`drive_frequency`'s rounding (dOmega/Omega = 9e-12 at h =
    T/1300, 1.9e-11 at T/13000: cos(Omega h) is within (Omega h)^2/2 of 1, where acos
    amplifies rounding by 1/(Omega h)^2) moved the phase at t = 72 s by 3.9e-9 and 8.5e-9
    rad, past the phase tolerance of 2.6e-9 and 2.1e-9 at --accuracy 1e-6 and 1e-8."""
    t = traj.time[:-1] + 0.5 * traj.timestep
    inside = window[:-1]
    return phasor(t[inside], traj.ctrl[:-1, 0][inside], omega)


def _lag(ratio: complex) -> float:
    """The phase lag -arg(ratio) in [-pi/2, 3 pi/2): lags near pi do not wrap."""
    lag = -math.atan2(ratio.imag, ratio.real)
    return lag + 2 * math.pi if lag < -math.pi / 2 else lag


def _mass(default: float = 1.0):
    return param(default, unit="kg", min=0.01, max=100.0, description="mass m")


def _stiffness(default: float = 4 * math.pi**2):
    return param(
        default,
        unit="N/m",
        min=0.1,
        max=1e4,
        description="spring stiffness $k$ (default $4 \\pi^2$: natural period 1 s at 1 kg)",
    )


def _wn(p: Any) -> float:
    return theory.natural_frequency(p.stiffness, p.mass)


def _period(p: Any) -> float:
    return 2 * math.pi / _wn(p)


def _set_oscillator(
    spec: mujoco.MjSpec,
    joint: str,
    body: str,
    mass: float,
    stiffness: float,
    damping_ratio: float,
) -> None:
    spec.body(body).mass = mass
    j = spec.joint(joint)
    j.stiffness = [stiffness, 0.0, 0.0]
    j.damping = [theory.damping_coefficient(damping_ratio, stiffness, mass), 0.0, 0.0]


def _forcing(p: Any) -> float:
    return p.frequency_ratio * _wn(p)


def _harmonic_timestep(p: Any) -> float:
    """1/100 of the shorter of the natural and the forcing periods."""
    return 2 * math.pi / max(_wn(p), _forcing(p)) / STEPS_PER_PERIOD


def _transient_scale(p: Any) -> float:
    """The transient's amplitude scale over the smallest amplitude measured.

    Forced: the transient is bounded relative to the steady X itself (1). Base-excited:
    the relative motion z obeys the forced equation with F0 = m Omega^2 Y, so its
    transient is bounded relative to Z = r^2 A Y; the absolute motion x = y + z carries the
    same transient but can be much smaller than Z above resonance, X/Z =
    sqrt(1 + (2 zeta r)^2) / r^2."""
    if not isinstance(p, BaseParams):
        return 1.0
    return max(1.0, _z_over_x(p))


def _z_over_x(p: Any) -> float:
    """Relative over absolute amplitude of the base-excited mass,
    Z/X = r^2 / sqrt(1 + (2 zeta r)^2)."""
    r, z = p.frequency_ratio, p.damping_ratio
    return r * r / math.sqrt(1 + (2 * z * r) ** 2)


def _settle(p: Any) -> float:
    return theory.settling_time(
        p.frequency_ratio, p.damping_ratio, _wn(p), RESIDUAL / _transient_scale(p)
    )


def _harmonic_duration(p: Any) -> float:
    return _settle(p) + p.window_periods * 2 * math.pi / _forcing(p)


#: the most steps a harmonic run may take (about 2 s of RK4 on these models)
MAX_STEPS = 500_000


def _check_harmonic(p: Any) -> None:
    """Refuse a run whose transient would take more than MAX_STEPS to die out."""
    steps = _harmonic_duration(p) / _harmonic_timestep(p)
    if steps > MAX_STEPS:
        raise InputError(
            f"damping_ratio = {p.damping_ratio:g} at frequency_ratio = {p.frequency_ratio:g} "
            f"needs {steps:.3g} steps for the transient to decay below {RESIDUAL:g} "
            f"(limit {MAX_STEPS:g}); raise damping_ratio or lower frequency_ratio"
        )


def rk4_forced_error(
    natural: float, damping_ratio: float, omega: float, timestep: float
) -> complex:
    """Leading-order relative error of the steady displacement phasor that RK4 computes
    under a force held over each step, against the exact response to the held force.

    RK4 with a held input u advances s -> T4(hA) s + h R4(hA) B u, where
    T4 = e^{hA} - (hA)^5/120 + ... and h R4 = h phi1(hA) - h (hA)^4/120 + ... (phi1 the exact
    hold's). The steady states at z = e^{i Omega h} then differ by
    (z - e^{hA}) dS = -(h (hA)^4 / 120) (A S + B u) = -(h (hA)^4/120) i Omega S; the
    result is dX / X, X the displacement's phasor (real part: relative amplitude,
    minus the imaginary part: extra phase lag).
    """
    from scipy import linalg

    w, z = natural, damping_ratio
    a = np.array([[0.0, 1.0], [-w * w, -2 * z * w]])
    b = np.array([0.0, 1.0])
    steady = np.linalg.solve(1j * omega * np.eye(2) - a, b)
    ha4 = np.linalg.matrix_power(timestep * a, 4)
    rhs = -timestep * ha4 @ (1j * omega * steady) / 120
    ds = np.linalg.solve(np.exp(1j * omega * timestep) * np.eye(2) - linalg.expm(timestep * a), rhs)
    return complex(ds[0] / steady[0])


def _held_oscillator(
    natural: float, damping_ratio: float, omega: float, timestep: float
) -> tuple[complex, complex]:
    """Displacement phasors per unit input of the oscillator x'' + 2 zeta w x' + w^2 x = u:
    sampled at the steps under u held over each step at its midpoint value (exact
    discretization: e^{hA} and int_0^h e^{sA} ds B), and continuous."""
    from scipy import linalg

    w, z, h = natural, damping_ratio, timestep
    a = np.array([[0.0, 1.0], [-w * w, -2 * z * w]])
    b = np.array([0.0, 1.0])
    augmented = np.zeros((3, 3))
    augmented[:2, :2], augmented[:2, 2] = a, b
    block = linalg.expm(h * augmented)  # [[e^{hA}, int_0^h e^{sA} ds B], [0, 1]]
    shift = np.exp(1j * omega * h)
    held = np.linalg.solve(shift * np.eye(2) - block[:2, :2], block[:2, 2])[0]
    held *= np.exp(0.5j * omega * h)  # the input is sampled at the midpoints
    continuous = np.linalg.solve(1j * omega * np.eye(2) - a, b)[0]
    return complex(held), complex(continuous)


def hold_error_base(natural: float, damping_ratio: float, omega: float, timestep: float) -> complex:
    """d(Z/Y)/(Z/Y) that holding the base's acceleration over each step causes in the
    ratio of the sampled relative and base motions, exactly: the base integrates the held
    acceleration without error, y_k has the phasor h^2 (q + 1)/(2 (q - 1)^2) e^{i Omega h/2}
    per unit acceleration (q = e^{i Omega h}), and z responds to minus it. Both carry the
    staircase's sinc(Omega h/2), which cancels: what is left is of order (Omega h)^4."""
    held, continuous = _held_oscillator(natural, damping_ratio, omega, timestep)
    q = np.exp(1j * omega * timestep)
    base_held = timestep**2 * (q + 1) / (2 * (q - 1) ** 2) * np.exp(0.5j * omega * timestep)
    base_continuous = 1 / (1j * omega) ** 2
    return (held / base_held) / (continuous / base_continuous) - 1


@dataclass(frozen=True)
class BaseParams:
    mass: float = _mass()
    stiffness: float = _stiffness()
    damping_ratio: float = param(
        0.1,
        unit="1",
        min=0.005,
        max=0.9,
        description="damping ratio $\\zeta$ (> 0: a steady state exists)",
    )
    frequency_ratio: float = param(
        2.0,
        unit="1",
        min=0.05,
        max=10.0,
        description="base over natural frequency $r = \\Omega/\\omega_n$",
    )
    base_amplitude: float = param(
        0.05,
        unit="m",
        min=1e-4,
        max=0.1,
        description="amplitude $Y$ of the base motion $Y \\sin(\\Omega t)$",
    )
    window_periods: float = param(
        4.0, unit="1", min=1.0, max=50.0, description="forcing periods fitted after the transient"
    )


class _BaseExcited(AccuracyStep, System):
    """Shared by the base-excited labs: the heavy base driven by a prescribed force."""

    run_covers = (
        "the transient's decay and then window_periods forcing periods, over which the "
        "steady amplitude and phase are fitted"
    )

    model_file = "vibration/base_excited.xml"
    named_elements = (
        "base",
        "base_x",
        "mass",
        "z",
        "center",
        "base_drive",
        "y",
        "y_rate",
        "z_rate",
        "x",
        "x_rate",
        "spring",
        "case",
    )

    def check(self, p: BaseParams) -> None:
        _check_harmonic(p)

    def edit(self, spec: mujoco.MjSpec, p: BaseParams) -> None:
        _set_oscillator(spec, "z", "mass", p.mass, p.stiffness, p.damping_ratio)
        spec.body("base").mass = BASE_MASS_RATIO * p.mass

    def reference_step(self, p: BaseParams) -> float:
        # T/100 of the shorter period; the default step is where the convergence
        # quantity's estimate meets 1e-6
        return _harmonic_timestep(p)

    def duration(self, p: BaseParams) -> float:
        return _harmonic_duration(p)

    def initial_states(self, data: mujoco.MjData, p: BaseParams) -> Iterator[None]:
        # y = Y sin(Omega t) driven by a midpoint staircase of accelerations moves at
        # v_k = Y Omega cos(Omega t_k) / sinc(Omega h/2) (sum of sin over midpoints): start
        # there, so the base does not drift; the mass starts at rest relative to the base
        half = 0.5 * _forcing(p) * data.model.opt.timestep
        data.joint("base_x").qvel = p.base_amplitude * _forcing(p) * half / math.sin(half)
        data.joint("z").qvel = 0.0
        yield

    def controls(self, model: mujoco.MjModel, p: BaseParams, nstep: int) -> np.ndarray:
        """(M_b + m) y''(t) at each step's midpoint: the force that gives base and mass,
        moving together, the acceleration of Y sin(Omega t)."""
        midpoints = (np.arange(nstep) + 0.5) * model.opt.timestep
        omega = _forcing(p)
        total = (BASE_MASS_RATIO + 1) * p.mass
        force = -total * p.base_amplitude * omega**2 * np.sin(omega * midpoints)
        return force.reshape(1, nstep, 1)

    overlays = (
        Ghost(
            "exact_ghost",
            role="marker",
            opacity=0.3,
            description="the prescribed base motion and the closed-form relative "
            "motion from rest (steady state plus transient)",
        ),
    )

    def analytic_qpos(self, p: BaseParams, t: np.ndarray) -> np.ndarray:
        """(y, z): Y sin(Omega t) and the relative motion from rest, whose equation is the
        forced one with x_st = r^2 Y."""
        relative = theory.harmonic_response_from_rest(
            t, p.frequency_ratio**2 * p.base_amplitude, _wn(p), p.damping_ratio, p.frequency_ratio
        )
        return np.stack([p.base_amplitude * np.sin(_forcing(p) * t), relative], axis=1)

    def phasors(self, traj: Trajectory, p: BaseParams) -> dict[str, complex]:
        """Steady-state phasors of the base y, the mass x (absolute) and z = x - y."""
        t = traj.time
        omega = drive_frequency(traj)
        window = t >= t[-1] - p.window_periods * 2 * math.pi / omega - 1e-9
        return {
            "y": phasor(t[window], traj.sensor("y")[window], omega),
            "x": phasor(t[window], traj.sensor("x")[window, 0], omega),
            "z": phasor(t[window], traj.sensor("z")[window], omega),
        }


def rk4_held_step(a: np.ndarray, b: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """RK4's one-step map of s' = A s + B u with u held over the step h (s):
    s -> T4(hA) s + h R4(hA) B u, T4(z) = 1 + z + z^2/2 + z^3/6 + z^4/24 and
    R4(z) = 1 + z/2 + z^2/6 + z^3/24; returns (T4(hA), h R4(hA) B)."""
    ha = h * a
    one = np.eye(a.shape[0])
    ha2 = ha @ ha
    ha3 = ha2 @ ha
    t4 = one + ha + ha2 / 2 + ha3 / 6 + ha3 @ ha / 24
    r4 = h * (one + ha / 2 + ha2 / 6 + ha3 / 24) @ b
    return t4, r4


def held_base_ratio(
    natural: float,
    damping_ratio: float,
    omega: float,
    timestep: float,
    base_mass_ratio: float = BASE_MASS_RATIO,
) -> tuple[complex, complex]:
    """The steady ratio Z/Y of the relative and base motions that RK4 samples under the
    base force held over each step, exactly, and the continuous one (Housner & Hudson 5.7).

    Per unit mass, with mu = 1/``base_mass_ratio`` (the mass over the base's), q = (y, z):
    M q'' + C q' + K q = (u, 0), M = [[1/mu + 1, 1], [1, 1]], K = diag(0, w^2),
    C = diag(0, 2 zeta w): the base and the mass, coupled by the spring's reaction, as
    the model is. On s = (q, q'), s' = A s + B u, RK4 with u held is the linear map
    s_{k+1} = T4(hA) s_k + h R4(hA) B u_k, T4(z) = 1 + z + z^2/2 + z^3/6 + z^4/24,
    R4(z) = 1 + z/2 + z^2/6 + z^3/24. Under u_k = Im(e^{i Omega (k + 1/2) h}) its steady
    state is s_k = Im(S q^k), q = e^{i Omega h}, (q - T4(hA)) S = h R4(hA) B (the base's
    rigid mode, T4's eigenvalue 1, is solved with it while Omega h > 0; its drift is the
    fits' trend). The sampled ratio is S_z / S_y; the continuous one
    r^2 / (1 - r^2 + 2 i zeta r) (5.7, z'' + 2 zeta w z' + w^2 z = -y'', whatever the base
    mass: the ratio of the two simulated motions does not feel the reaction). No expansion
    in h: the hold's aliasing, RK4's (w h)^4 terms and every higher one, and the base's
    1e-4 reaction (1.5e-10 rad of the phase at the seismometer's seed-912 point) are in it.
    Against 40-digit arithmetic its relative round-off was 2e-11 to 1e-8 at the three
    labs' defaults and corners (of an error near 1e-6)."""
    w, z, h = natural, damping_ratio, timestep
    mu = 1 / base_mass_ratio
    inverse_mass = np.linalg.inv(np.array([[1 / mu + 1, 1.0], [1.0, 1.0]]))
    a = np.zeros((4, 4))
    a[:2, 2:] = np.eye(2)
    a[2:, 1] = -inverse_mass[:, 1] * w * w
    a[2:, 3] = -inverse_mass[:, 1] * 2 * z * w
    b = np.concatenate([np.zeros(2), inverse_mass[:, 0]])
    t4, r4 = rk4_held_step(a, b, h)
    steady = np.linalg.solve(np.exp(1j * omega * h) * np.eye(4) - t4, r4)
    r = omega / w
    return complex(steady[1] / steady[0]), complex(r * r / complex(1 - r * r, 2 * z * r))


def _base_tolerance(p: Any, dt: float, part: str, scale: float = 1.0) -> float:
    """SAFETY x the ``part`` ("real": the relative amplitude error |1 + e| - 1, "imag":
    the phase error arg(1 + e) in rad) of e = :func:`_ratio_error`, the complex relative
    error of the sampled steady Z/Y (exact: RK4 and the hold together), times ``scale``
    (how large Z/Y is against the quantity, which scales the transient's part too: the
    transient left is RESIDUAL of Z, not of the quantity; 96x the seismometer's amplitude
    error at r = 0.072, --accuracy 1e-8, where |Z/Y| = 0.005, while it was not), plus
    twice the transient left and the floor.
    Taking the part, not the modulus: the phase of a ratio moves by arg(1 + e), its size
    by |R| (|1 + e| - 1); the modulus was 139x the seismometer's phase error at a seeded
    point. Exact, not leading order: at the seismometer's seed-912 point (zeta = 0.082,
    w h = 0.243) the leading (Omega h)^4 part's imaginary part was -1.40e-7, 1/60 of its
    real part, and the next order's -6.9e-7 (32x smaller at h/2) made the phase error
    -8.26e-7, past SAFETY x the leading part; the exact part is the run's phase error to
    2e-13 rad there (and its amplitude error to 6e-15)."""
    error = _ratio_error(p, dt)
    size = abs(abs(1 + error) - 1) if part == "real" else abs(cmath.phase(1 + error))
    return (SAFETY * size + 2 * RESIDUAL) * scale + FLOOR


def _ratio_error(p: Any, dt: float) -> complex:
    """The complex relative error e = R_h/R - 1 of the steady ratio R = Z/Y that the run
    samples, exactly (:func:`held_base_ratio`): RK4's and the hold's errors together. To
    leading order it is RK4's (:func:`rk4_forced_error`) plus the hold's
    (:func:`hold_error_base`), order (Omega h)^4 (they partly cancel: 2.3e-8 and 1.8e-8 at
    the isolation lab's defaults, 1.6e-8 together); the gap to them is of order h^5.
    |1 + e| - 1 is the relative amplitude error, arg(1 + e) minus the extra phase lag."""
    held, continuous = held_base_ratio(_wn(p), p.damping_ratio, _forcing(p), dt)
    return held / continuous - 1


def _isolation_error(p: Any, dt: float) -> complex:
    """The complex relative error of the transmissibility ratio X/Y = 1 + Z/Y (x = y + z,
    5.7), exactly: (1 + R_h)/(1 + R) - 1, R_h and R the sampled and continuous Z/Y
    (:func:`held_base_ratio`); to first order (d(Z/Y)/(Z/Y)) (Z/X),
    Z/X = r^2 / (1 + 2 i zeta r)."""
    held, continuous = held_base_ratio(_wn(p), p.damping_ratio, _forcing(p), dt)
    return (1 + held) / (1 + continuous) - 1


def _isolation_tolerance(p: Any, dt: float, part: str) -> float:
    """SAFETY x the amplitude (|1 + e| - 1, relative) or phase (arg(1 + e), rad) part of
    e = :func:`_isolation_error`, plus twice the transient left and the floor."""
    error = _isolation_error(p, dt)
    size = abs(abs(1 + error) - 1) if part == "real" else abs(cmath.phase(1 + error))
    return SAFETY * size + 2 * RESIDUAL + FLOOR


def _pulse_steps(duration: float, period: float, multiple: int = 1) -> tuple[int, float]:
    """Steps in the pulse and the timestep: at most period/100, at least 4 steps a pulse,
    the pulse an exact number of steps so that the held control switches off on time, in
    a multiple of ``multiple`` steps (2: a convergence ladder's 2x rung keeps it whole)."""
    steps = max(4, math.ceil(duration / (period / STEPS_PER_PERIOD) - 1e-9))
    steps = multiple * math.ceil(steps / multiple)
    return steps, duration / steps


def _pulse_controls(model: mujoco.MjModel, force: float, pulse: float, nstep: int) -> np.ndarray:
    steps = round(pulse / model.opt.timestep)
    u = np.zeros((1, nstep, 1))
    u[0, :steps, 0] = force
    return u
