"""Torque-free asymmetric body: the intermediate-axis flip (Housner & Hudson 7.12): the
declaration of ``torque_free_asymmetric``; the family's shared helpers are in
``labs.torque_free.common``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import closed_form_cache
from analytic import torque_free as theory
from labs.engine import measure
from labs.engine.errors import InputError
from labs.engine.extrema import extrema
from labs.engine.overlays import Trail, Vector
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import (
    DEFAULT_ACCURACY,
    EPS,
    FLOOR,
    RK4_STAGE_WEIGHT,
    SAFETY,
    default_steps,
    rk4_energy_drift,
    rk4_phase_error,
    run_duration,
    run_scale,
)
from labs.torque_free.common import (
    FITTED_RATE_WEIGHT,
    _angle_between,
    _case_sensors,
    _edit_inertia,
    _momentum_from,
    state_param,
)

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory


@dataclass(frozen=True)
class AsymmetricParams:
    inertia_1: float = param(
        1.0e-3,
        unit="kg m^2",
        min=1e-5,
        max=10.0,
        description="$I_1$, the smallest principal moment",
    )
    inertia_2: float = param(
        1.5e-3, unit="kg m^2", min=1e-5, max=10.0, description="$I_2$, the intermediate one"
    )
    inertia_3: float = param(
        2.0e-3,
        unit="kg m^2",
        min=1e-5,
        max=10.0,
        description="$I_3$, the largest (at most $I_1 + I_2$)",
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
        2.0, unit="1", min=1.0, max=20.0, description="flip periods simulated", run_length=True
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


@closed_form_cache(maxsize=256)
def _flip_periods(p: AsymmetricParams) -> tuple[float, float, float]:
    """The exact periods 4 K(m)/lambda [s] of the three cases (intermediate, largest,
    smallest axis), kept per parameter point: the run's length sets every drift's
    tolerance (tolerance.default_steps), and a run asked for them 7 times."""
    inertia = _asymmetric_inertia(p)
    first, second, third = (theory.flip_period(inertia, w) for w in _asymmetric_cases(p))
    return first, second, third


@closed_form_cache(maxsize=256)
def _flip_rate(p: AsymmetricParams) -> float:
    """lambda of the flip's exact solution, w2 = A2 sn(lambda t | m) [rad/s]: the rate
    at which w changes in the body near the intermediate axis (the growth rate there);
    kept per parameter point (the step and four tolerances ask for it)."""
    flip = _asymmetric_cases(p)[0]
    return float(theory.elliptic_constants(_asymmetric_inertia(p), flip)["lambda"])


def _flip_tolerance(p: AsymmetricParams, dt: float) -> float:
    """SAFETY ((lambda h)^4/120 + the round-off walk :func:`_flip_walk`) + FLOOR: RK4
    integrates Euler's equations for w (no orientation enters them), and w's flip runs at
    lambda, not at the spin: the spin about a fixed axis is no change in the body at all.
    Measured 0.86 to 1.0 of (lambda h)^4/120 at the defaults and 8 seeded points (I1/I3
    from 0.06 to 0.8, eps from 1.6e-4 to 0.09)."""
    return SAFETY * (rk4_phase_error(_flip_rate(p), dt) + _flip_walk(p, dt)) + FLOOR


#: rms of one evaluation's rounding of delta' = sum_i 2 I_i (I_i - I2) w_i w_i' (exactly
#: 0: delta = M^2 - 2 T I2 is conserved) over eps sqrt(<f^2>), f = 2 |w| |H| sum_i
#: |(I_i - I2) w_i| (:func:`_flip_walk`). Measured, not derived (as the symmetric body's
#: BALL_AXIAL_ROUNDING, labs/engine/tolerance.py: the world-frame inertia's and the
#: rounded frame's roundings met by w twice, averaged over the orientations of the run):
#: MuJoCo's qacc at every step of the flip case against Euler's equations in long double
#: on the same w, whole runs at 4 near-symmetric points (I2/I3 0.9952 and 0.9978, I1/I3
#: 0.43 and 0.76, s 10 and 125 rad/s, 6 k to 22 k steps): 0.294 to 0.309; 0.31 covers it
DELTA_ROUNDING = 0.31


def _flip_walk(p: AsymmetricParams, dt: float) -> float:
    """The flip period's rms round-off walk (relative): DELTA_ROUNDING RK4_STAGE_WEIGHT
    eps h sqrt(FITTED_RATE_WEIGHT N <f^2>) / (2 K delta), f = 2 |w| |H| sum_i
    |(I_i - I2) w_i|.

    The period T = 4 K(m)/lambda depends on the start through delta = M^2 - 2 T I2 =
    sum_i I_i (I_i - I2) w_i^2 alone (w2's coefficient is 0): K ~ ln(4/k'), k'^2 = 1 - m
    in proportion to delta, so dT/T = d(delta)/(2 K delta). Near the intermediate axis
    delta = I3 (I3 - I2) (eps s)^2 is tiny, and tinier as I2 nears I3. MuJoCo forms the
    ball joint's acceleration from world-frame terms of size |w| |H| (the gyroscopic
    torque) and divides by I_i: every evaluation rounds delta' by DELTA_ROUNDING eps f
    (rms), a step adds RK4_STAGE_WEIGHT of it times h (the four stages' roundings
    independent), and the steps add as a random walk; the period is the least-squares
    slope of the crossing times, which sees FITTED_RATE_WEIGHT of the walk's variance (as
    a rate fitted to an angle). Measured over 8 starts 1 ulp apart (in w2, w3) at the 4
    points and one 3-flip run: the period's standard deviation 0.56 to 1.08 of the
    estimate (0.097 of eps h sqrt(N <f^2>)/(2 K delta); the old fitted constant was 0.15,
    its rms over 8 starts 0.046 to 0.155); at the sampled point of tests/test_torque_free.py
    (I2/I3 = 0.9978, eps = 1.9e-4, s = 125 rad/s, 21 k steps) 1.9e-8, 17x its
    (lambda h)^4/120; at the defaults the walk is 1.2e-13 (1.2e-7 of RK4's 1e-6)."""
    steps = default_steps(p, dt)
    weight = DELTA_ROUNDING * RK4_STAGE_WEIGHT * math.sqrt(FITTED_RATE_WEIGHT)
    return weight * EPS * dt * math.sqrt(steps) * _flip_walk_scale(p)


@closed_form_cache(maxsize=256)
def _flip_walk_scale(p: AsymmetricParams) -> float:
    """sqrt(<f^2>) / (2 K delta) of :func:`_flip_walk` [1/s], f over one period of the
    exact flip (:func:`_orbit`)."""
    inertia = _asymmetric_inertia(p)
    w0 = _asymmetric_cases(p)[0]
    w = _orbit(p, 0)
    gap = np.abs(inertia - inertia[1])
    f = 2 * np.linalg.norm(w, axis=1) * np.linalg.norm(inertia * w0) * (np.abs(w) @ gap)
    delta = float(np.sum(inertia * (inertia - inertia[1]) * w0**2))
    half_turns = _flip_rate(p) * _flip_periods(p)[0] / 4  # K(m)
    return float(np.sqrt(np.mean(f**2))) / (2 * half_turns * delta)


#: the energy error a flip leaves behind, per flip, over (lambda h)^5/120 (measured)
ENERGY_PER_FLIP = 8.0


def _flip_energy_estimate(p: AsymmetricParams, dt: float) -> float:
    """The flipping body's energy error, estimated, over n flips: (1 + 8 n lambda h)
    (lambda h)^4/120. It has a part made in each fast passage over the flip and undone
    after it, (lambda h)^4/120, and a part each flip leaves behind, which grows one power
    of h faster (the total falls as h^4.4 to h^4.8): ENERGY_PER_FLIP (lambda h)^5/120 a
    flip. Fitted at the defaults with 1, 2, 4 and 8 flips at two steps (lambda h = 0.018
    and 0.105: 0.6 + 0.13 n and 0.6 + 0.84 n times (lambda h)^4/120), then checked at 14
    points (9 seeded, 20 flips, eps 1e-4 and 0.3) at the default step and 7 at a quarter
    of it: 0.69 to 0.97 of the estimate."""
    lh = _flip_rate(p) * dt
    return (1 + ENERGY_PER_FLIP * p.flips * run_scale(p) * lh) * lh**4 / 120


def _wobble_energy_estimate(p: AsymmetricParams, dt: float, axis: int, other: int) -> float:
    """A stable spin's energy error, estimated: the wobble about ``axis`` (a) is a 2-D
    oscillator at W (7.12) that moves the perturbation's energy between the components b
    (``other``, started at eps s) and c; RK4 loses (W h)^6/72 a step of that part, whose
    largest share of T is eps^2 I_b/I_a + eps^2 I_b (I_a - I_b)/(I_a (I_a - I_c)) (b's and
    c's peaks) and whose mean over the wobble is half that. Measured 0.50 to 0.60 of the
    share at the defaults, near-symmetric bodies and eps = 0.05, at two steps."""
    inertia = _asymmetric_inertia(p)
    a, b = inertia[axis - 1], inertia[other - 1]
    (c,) = (inertia[k] for k in range(3) if k not in (axis - 1, other - 1))
    share = p.perturbation**2 * (b / a + b * (a - b) / (a * (a - c)))
    rate = abs(theory.linearized_frequency(inertia, axis, p.spin))
    return share * rk4_energy_drift(rate, dt, default_steps(p, dt))


def _energy_tolerance(p: AsymmetricParams, dt: float) -> float:
    """SAFETY x the largest of the three bodies' estimates, + FLOOR: the flip's (usually
    the largest) and the wobbles' about the largest and the smallest axis (which win when
    the flip is slow: a body nearly symmetric about its intermediate axis)."""
    estimates = (
        _flip_energy_estimate(p, dt),
        _wobble_energy_estimate(p, dt, 3, 1),
        _wobble_energy_estimate(p, dt, 1, 3),
    )
    return SAFETY * max(estimates) + FLOOR


def _deviation_tolerance(p: AsymmetricParams, dt: float, axis: int) -> float:
    """The rate tolerance plus SAFETY N (W h)^6/288: the wobble about ``axis`` at W loses
    amplitude as RK4 loses its energy, N (W h)^6/72 over the run, the amplitude half of
    that, and the measured largest deviation (a mean of the peaks) half again; a long
    run (flips = 20) makes it the larger term."""
    rate = abs(theory.linearized_frequency(_asymmetric_inertia(p), axis, p.spin))
    decay = rk4_energy_drift(rate, dt, default_steps(p, dt)) / 4
    return _asymmetric_tolerance(p, dt) + SAFETY * decay


#: the momentum error one fast passage over the flip leaves in H's direction, over
#: (lambda h)^4/120: measured 5.6 to 10.8 at 28 points (the defaults, 25 accepted random
#: points, the two near-symmetric points of tests/test_torque_free.py), the first
#: passage's alone; SAFETY covers the 8 % above 10. Measured, not derived: of it, the
#: local errors of RK4 on Euler's equations (w's own subsystem) carried into space,
#: sum_k R_k I e_k over the passage's steps (e_k one RK4 step less the exact flow, R_k
#: the run's attitude), are 1.75 to 2.49 at the defaults, the momentum point and 4
#: accepted points (seed 5), against 6.9 to 10.8 measured there: the rest is the
#: attitude integrator's own error in the passage (the ball joint's quaternion stepped
#: along each stage's w), whose size over a passage has no closed form here
PASSAGE_MOMENTUM = 10.0
#: the orientation integrator's constant C of labs/torque_free/torque_free_symmetric.py
#: (_orientation_error: C |w'| (|w| + W)^2 h^4, measured there), applied to each case's
#: orbit: its largest |w'| and |w|
ORIENTATION = 1 / 200
#: samples of one period of the exact motion the orbit's extremes are read on (the fast
#: passages, about 1/lambda wide in 4 K(m)/lambda <= 4 x 25/lambda, hold 40 or more)
ORBIT_SAMPLES = 4001


@closed_form_cache(maxsize=768)
def _orbit(p: AsymmetricParams, case: int) -> np.ndarray:
    """w (ORBIT_SAMPLES, 3) [rad/s] over one period of ``case``'s exact motion (0 the flip,
    1 the largest axis, 2 the smallest), from the Jacobi solution (7.12); kept."""
    inertia = _asymmetric_inertia(p)
    w0 = _asymmetric_cases(p)[case]
    t = np.linspace(0.0, theory.flip_period(inertia, w0), ORBIT_SAMPLES)
    return theory.angular_velocity(inertia, w0, t)


@closed_form_cache(maxsize=256)
def _orbit_extremes(p: AsymmetricParams) -> tuple[tuple[float, float], ...]:
    """(largest |w'|, largest |w|) over one period of each case's exact motion (the flip,
    the largest axis, the smallest) [rad/s^2, rad/s]: w from :func:`_orbit`, w' from
    Euler's equations I1 w1' = (I2 - I3) w2 w3 etc. (7.12); kept per parameter point."""
    i1, i2, i3 = _asymmetric_inertia(p)
    extremes = []
    for case in range(3):
        w = _orbit(p, case)
        rate = np.stack(
            [
                (i2 - i3) * w[:, 1] * w[:, 2] / i1,
                (i3 - i1) * w[:, 2] * w[:, 0] / i2,
                (i1 - i2) * w[:, 0] * w[:, 1] / i3,
            ],
            axis=1,
        )
        extremes.append(
            (float(np.max(np.linalg.norm(rate, axis=1))), float(np.max(np.linalg.norm(w, axis=1))))
        )
    return tuple(extremes)


@closed_form_cache(maxsize=256)
def _passage_sum(p: AsymmetricParams, duration: float) -> float:
    """How many passages' errors H's direction can hold at once over ``duration`` s:
    max over m <= P of |sin(m psi/4) / sin(psi/4)|, P the passages over the flip in the
    run (two a flip period, rounded up), psi the body's turn about H in a period
    (analytic.torque_free.precession_per_period). Each passage leaves the same error
    across H in the body's frame, so in space each is the one before turned about H by
    psi/2 (measured: the second passage's error is the first's turned by psi/2 to within
    1e-3 rad at 13 of 14 points, 0.14 rad at a slow flip, lambda/s = 0.2): their sum is a
    geometric series, m long where psi/2 is near 0 mod 2 pi (the error grows with the
    run), about 1/|sin(psi/4)| otherwise (it turns round; near psi/2 = pi the passages
    undo each other in pairs)."""
    flip = _asymmetric_cases(p)[0]
    psi = theory.precession_per_period(_asymmetric_inertia(p), flip)
    passages = max(1, math.ceil(2 * duration / _flip_periods(p)[0] - 1e-9))
    quarter = math.sin(psi / 4)
    if abs(quarter) * passages < 1e-12:
        return float(passages)
    m = np.arange(1, passages + 1)
    return float(np.max(np.abs(np.sin(m * psi / 4) / quarter)))


def _orientation_term(p: AsymmetricParams, dt: float, case: int, rate: float) -> float:
    """ORIENTATION x |w'| (|w| + W)^2 h^4 over ``case``'s orbit, W its rate: the
    orientation integrator's own error (the ball joint's quaternion steps along the
    exponential of the body-frame w, exact for a steady spin)."""
    wdot, wmax = _orbit_extremes(p)[case]
    return ORIENTATION * wdot * (wmax + rate) ** 2 * dt**4


def _momentum_estimates(p: AsymmetricParams, dt: float) -> tuple[float, float, float]:
    """max |H - H0| / |H0| of each case, estimated (the flip, the largest axis, the
    smallest).

    The flip: each fast passage over it turns H's measured direction by PASSAGE_MOMENTUM
    (lambda h)^4/120 (about 10x the flip period's phase error: what RK4 gets wrong of w in
    the passage, carried into the attitude), plus the orientation's own error; the
    passages' errors add up as :func:`_passage_sum`, which near a resonance of the body's
    turn about H with the flip (psi/2 near 0 mod 2 pi) grows with the run: 2.88 at the
    sampled point of tests/test_torque_free.py where the drift was 7.4x the old estimate
    (S h)^4/120 at the spin. A stable spin about ``axis`` at the wobble rate W: the
    symmetric body's model (labs/torque_free/torque_free_symmetric.py _momentum_error):
    2 sin(theta) (W/phi') (W h)^4/120 from the wobble's phase error carried into space at
    phi' = |H|/I_t (I_t the larger transverse moment: the slower turn about H), theta the
    largest angle of the axis to H; plus the orientation's own error. Measured at 108
    points (the defaults, the 2 sampled ones, 105 accepted random points at seeds 5, 7,
    11), max |H - H0| over the estimate: the flip 0.06-0.67 (median 0.46), the smallest
    axis 0.82-4.2 (1.36), the largest 0.33-11.7 (0.70): above 3 only on nearly planar
    bodies (I1 + I2 within 1 % of I3), where the flip's estimate is 65x-1e4x the largest
    axis's and sets the tolerance."""
    inertia = _asymmetric_inertia(p)
    lam = _flip_rate(p)
    flip = _passage_sum(p, run_duration(p)) * (
        PASSAGE_MOMENTUM * rk4_phase_error(lam, dt) + _orientation_term(p, dt, 0, lam)
    )
    stable = []
    for case, axis in ((1, 3), (2, 1)):
        w0 = _asymmetric_cases(p)[case]
        rate = abs(theory.linearized_frequency(inertia, axis, p.spin))
        transverse = max(inertia[k] for k in range(3) if k != axis - 1)
        space_rate = float(np.linalg.norm(inertia * w0)) / transverse
        sine = math.sin(theory.max_axis_deviation(inertia, w0))
        phase = 2 * sine * rate / space_rate * rk4_phase_error(rate, dt)
        stable.append(phase + _orientation_term(p, dt, case, rate))
    return flip, stable[0], stable[1]


def _momentum_tolerance(p: AsymmetricParams, dt: float) -> float:
    """SAFETY x the largest of the three cases' estimates (:func:`_momentum_estimates`)
    + FLOOR."""
    return SAFETY * max(_momentum_estimates(p, dt)) + FLOOR


#: the largest W h the default step may reach on the wobbles about the stable axes
#: (their rates can exceed the flip's): RK4 stays in its asymptotic range there
LARGEST_WH = 0.2


def _wobble_rate(p: AsymmetricParams) -> float:
    """The fastest rate at which w changes in the body in any case: the linearized
    frequencies about the three axes (7.12)."""
    inertia = _asymmetric_inertia(p)
    return max(abs(theory.linearized_frequency(inertia, axis, p.spin)) for axis in (1, 2, 3))


def _asymmetric_timestep(p: AsymmetricParams, accuracy: float) -> float:
    """The step at which the flip period's estimated error (lambda h)^4/120 equals
    ``accuracy``, at most LARGEST_WH over the fastest wobble."""
    return min((120 * accuracy) ** 0.25 / _flip_rate(p), LARGEST_WH / _wobble_rate(p))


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
        "is compared; the linearized bound "
        "$\\epsilon \\sqrt{I_1 I_2 (I_3 - I_1)/(I_3 - I_2)}/I_3$ (axis 3) agrees to "
        "$O(\\epsilon^2)$ and grows without bound as the body nears symmetry about "
        "that axis. About the intermediate axis the body flips over and back with the "
        "period $4 K(m)/\\lambda$ of the exact solution, which grows as "
        "$\\ln(1/\\epsilon)$. Convergence: the flip period's error falls as $h^4$."
    )
    quantities = (
        Quantity(
            "flip_period",
            "s",
            "period of $\\omega_2$ (axis 2 over and back) near the intermediate axis",
            "relative",
            _flip_tolerance,
            "RK4 frequency error $5 (\\lambda h)^4/120$ at the flip's rate $\\lambda$ "
            "($\\omega_2 = A_2 \\, \\mathrm{sn}(\\lambda t)$): RK4 integrates $\\omega$ in the "
            "body, where a steady spin is no change at all; plus 5x the round-off walk of "
            "$\\delta = M^2 - 2 T I_2$, which sets the period "
            "($dT/T = d\\delta/(2 K \\delta)$) and is tiny near the intermediate axis: "
            "$0.31\\, (\\sqrt{10}/6) \\sqrt{13/35}\\, \\epsilon h \\sqrt{N} "
            "f/(2K\\delta)$, $f$ the rms of $2 |\\omega| |H| \\sum |I_i - I_2| "
            "|\\omega_i|$ (each evaluation rounds $\\delta'$ at $0.31\\, \\epsilon f$ rms, "
            "measured; RK4's stage weights add them as $\\sqrt{10}/6$; a fitted period sees "
            "13/35 of a walk's variance; see _flip_walk)",
        ),
        Quantity(
            "max_deviation_largest",
            "rad",
            "largest angle between axis 3 and H, spin about the largest axis",
            "relative",
            lambda p, dt: _deviation_tolerance(p, dt, 3),
            "RK4 frequency error $5 (W h)^4/120$ at the fastest rate, plus the wobble's "
            "amplitude loss $5 N (W h)^6/288$ (RK4's energy loss, halved twice: amplitude, "
            "mean of the peaks)",
        ),
        Quantity(
            "max_deviation_smallest",
            "rad",
            "largest angle between axis 1 and H, spin about the smallest axis",
            "relative",
            lambda p, dt: _deviation_tolerance(p, dt, 1),
            "as the largest axis",
        ),
        Quantity(
            "deviation_over_linear_largest",
            "1",
            "largest deviation about axis 3 over "
            "the linearized bound $\\epsilon \\sqrt{I_1 I_2 (I_3 - I_1)/(I_3 - I_2)}/I_3$",
            "relative",
            lambda p, dt: _deviation_tolerance(p, dt, 3),
            "as the deviation (the bound is a number)",
            presented=lambda p, deviation: deviation / _linear_bounds(p)[0],
        ),
        Quantity(
            "deviation_over_linear_smallest",
            "1",
            "largest deviation about axis 1 over "
            "the linearized bound $\\epsilon \\sqrt{I_3 I_2 (I_3 - I_1)/(I_2 - I_1)}/I_1$",
            "relative",
            lambda p, dt: _deviation_tolerance(p, dt, 1),
            "as the deviation",
            presented=lambda p, deviation: deviation / _linear_bounds(p)[1],
        ),
        Quantity(
            "energy_drift",
            "1",
            "$\\max |T - T_0| / T_0$ over the three bodies",
            "absolute",
            _energy_tolerance,
            "the largest body's: the flipping one's $5 (1 + 8 n \\lambda h) (\\lambda h)^4/120$ "
            "over $n$ flips (the error of each fast passage over the flip, undone after it, "
            "and the part each flip leaves, one power of $h$ faster); a stable one's "
            "$5 s N (W h)^6/72$, RK4's loss on its wobble at $W$ with the wobble's share $s$ "
            "of the energy (measured, see _energy_tolerance)",
        ),
        Quantity(
            "momentum_drift",
            "1",
            "$\\max |H - H_0| / |H_0|$ over the three bodies",
            "absolute",
            _momentum_tolerance,
            "the largest case's: the flip's $10 (\\lambda h)^4/120$ a passage over it, "
            "summed over the passages as they turn about $H$ with the body "
            "($\\max_m |\\sin(m\\psi/4)/\\sin(\\psi/4)|$, $\\psi$ the turn a period); "
            "a stable spin's wobble phase error carried into space, "
            "$2 \\sin\\theta (W/\\dot\\phi) (W h)^4/120$; each plus the orientation's "
            "own error $|\\dot\\omega| (|\\omega| + W)^2 h^4/200$ (measured, see "
            "_momentum_estimates)",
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

    #: the default step meets 1e-6 on the flip period (its estimate)
    accuracy = DEFAULT_ACCURACY

    def timestep(self, p: AsymmetricParams) -> float:
        # was W h = 0.05 at the fastest rate: 1e-9 on the flip period at the defaults
        return _asymmetric_timestep(p, DEFAULT_ACCURACY)

    def duration(self, p: AsymmetricParams) -> float:
        periods = _flip_periods(p)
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
        # the three cases at once (one stack of their sensors: each operation one call
        # where it had been three, the numbers each case's own, as _momentum_world's and
        # _invariant_drifts'): each case's momentum in space, its first row (the same
        # numbers as of the first row alone) the direction the deviation is from
        w, *axes = _case_sensors(trajectories, ("omega_body", "axis1", "axis2", "axis3"))
        momenta = _momentum_from(w, axes, inertia)
        deviations = []
        for traj, case, axis in ((largest, 1, 2), (smallest, 2, 0)):
            _, peaks = extrema(traj.time, _angle_between(axes[axis][case], momenta[case, 0]))
            deviations.append(float(np.mean(peaks)))
        # T = (I1 w1^2 + I2 w2^2 + I3 w3^2)/2 and max |T - T0| / T0, max |H - H0| / |H0|
        # of each case (measure.relative_drift's and _invariant_drifts' operations)
        energy = 0.5 * np.sum(inertia * w**2, axis=-1)
        energy_drifts = np.max(np.abs(energy - energy[:, :1]), axis=1) / np.abs(energy[:, 0])
        momentum_gaps = np.max(np.linalg.norm(momenta - momenta[:, :1], axis=-1), axis=1)
        momentum_drifts = [
            float(gap / np.linalg.norm(h0))
            for gap, h0 in zip(momentum_gaps, momenta[:, 0], strict=True)
        ]
        return {
            "flip_period": period,
            "max_deviation_largest": deviations[0],
            "max_deviation_smallest": deviations[1],
            # presented over the linearized bounds by the quantities
            "deviation_over_linear_largest": deviations[0],
            "deviation_over_linear_smallest": deviations[1],
            "energy_drift": float(energy_drifts.max()),
            "momentum_drift": max(momentum_drifts),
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
            "flip_period": _flip_periods(p)[0],
            "max_deviation_largest": exact[0],
            "max_deviation_smallest": exact[1],
            "deviation_over_linear_largest": exact[0] / bounds[0],
            "deviation_over_linear_smallest": exact[1] / bounds[1],
            "energy_drift": 0.0,
            "momentum_drift": 0.0,
        }
