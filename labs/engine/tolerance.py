"""The one safety factor, the one floor, and the integrator's error model the labs derive from.

RK4 on an oscillator x'' = -w^2 x multiplies the complex amplitude by
R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24, z = i w h, whose phase is w h - (w h)^5/120 + ...
and whose modulus is 1 - (w h)^6/144 + ...: the frequency is off by (w h)^4/120
(relative, :func:`rk4_phase_error`) and the energy, |R|^2 per step, decays by (w h)^6/72,
so it drifts linearly in time, N (w h)^6/72 after N steps (:func:`rk4_energy_drift`).
Each lab applies these at the fastest rate in its motion and multiplies by
:data:`SAFETY` to cover the terms the linear, leading-order estimate leaves out.

A quantity conserved exactly by the discrete scheme (a momentum about an axis the model
has no torque about, a velocity under a constant force) has no integrator error; what is
left is round-off. A MuJoCo RK4 step (mj_RungeKutta in engine_forward.c, mj_advance,
mj_integratePos in engine_support.c) rounds each coordinate x as follows:

* stages 2 to 4 build X_i = X_0 + h sum_j A_ij (v_j, a_j): A's entries 1/2 and 1 are
  exact and summed into zero, then qpos + h dX (mj_integratePos) and qvel + h dX_v, a
  product and an add each; mj_forward then gives a_i from the forces and M's LDL solve,
  whose relative error is at most about cond(M) eps (normwise; the tree factorization
  can do far better: dalembert's 1e12 : 1 car on a slide, cond(M) about 1e12, reads its
  acceleration to 0.006 eps a N at the defaults);
* the update dX = sum_j B_j (v_j, a_j), B = 1/6, 1/3, 1/3, 1/6 as float64 (each low by
  eps/4 relative, their sum 1 - 2^-54): four products, three adds; then qvel += h dX_v
  and qpos += h dX_q, a product and an add each.

So a step rounds each coordinate about seven times relative to its increment (h v, h a)
and once relative to itself, the final add, by at most eps |x|/2. The first kind sums
over the run to a few eps of the coordinate's whole change (times the solve's
amplification), flat in N; the second grows with N, and linearly, not as sqrt(N): an
increment that changes smoothly, added to a coordinate in one binade, drops the same low
bits step after step, so the roundings share a sign. Measured on the drag-free projectile
(where RK4 is exact) against 40-digit closed forms, 16 seeded points at N = 400, 4000 and
40 000: range, time of flight and apex height 0.03-0.08 eps N rms, at most 0.17 eps N, at
every N, while the same errors over eps sqrt(N) grew from 1.7 to 33. A random walk,
sqrt(N), describes only increments that change sign and size from step to step (an
oscillator's), and even there a slowly varying part adds linearly.

:func:`roundoff` is the worst case: a quantity Q read from the state moves by at most
eps/2 sum_i |dQ/dx_i| |x_i| a step, and ULPS_PER_STEP = 4 ulps of |Q| a step covers eight
such half-ulp roundings of Q's size, linear in N. Derived for the drag-free projectile
(x, z, v_x, v_z each rounded once a step by at most half an ulp; the landing's error in
z over |v_z| T = 4 H): the time of flight at most 5/24 eps N (z's roundings N eps/12,
v_z's carried into z N eps/8), the range 11/24 eps N (x's N eps/4 and the early landing),
the apex 1/3 eps N; the Hermite landing is exact on the parabola and adds a few eps, the
clock t0 + k h one rounding (h's own rounding moves nothing: the run steps by the float h
and the clock counts the same float). Measured over 60 runs at N = 43 (20 seeded points, each at
its own step, with the speed one ulp up (nextafter) and with the step varied by up to
1e-3): 0.076, 0.038, 0.056 eps N rms, at most 0.21, 0.073, 0.098 eps N, so 4 eps N sits 19x
to 55x above the worst measured and 2.2x to 3.4x above the derived worst case. A solve
through an ill-conditioned M multiplies the increments' part by up to cond(M), not the
state's. Its reason carries the marker :data:`BOUND`, which tests/test_tolerance_ratio.py
reads as "this tolerance is a worst-case bound, far above the typical error on purpose".

:func:`rk4_timestep` inverts the phase error and :func:`step_meeting` any error model: the
step at which the estimated error (the model, no SAFETY) equals an accuracy target, which
is how the smooth labs choose their default timestep; the tolerance is then SAFETY x the
target. One meaning for every lab: ``--accuracy 1e-6`` asks an estimated error of 1e-6.
"""

from __future__ import annotations

import contextvars
import functools
import math
from collections.abc import Callable
from typing import Any

#: the one safety factor over the labs' leading-order error estimates. Measured over the
#: registry at the defaults, the error sits at 0.5 to 3.5 times its leading-order
#: estimate: half of it on the simple pendulum (the swing spends little time at its
#: fastest rate), 1.0 on the linear chains and absorbers (the estimate is exact there),
#: 1.5 x 1.4 on the top's tilt (labs/top/) and 3.5 on the damped gyrocompass's period;
#: 5 covers the largest with room for the parameters' ranges. Where a lab measured a
#: larger constant it carries it beside SAFETY and says so (the released slender top,
#: labs/top/heavy_top_nutation.py RELEASED_TOP_FACTOR; a slender body's orientation, max(1, I1/I3))
SAFETY = 5.0
#: what the measurements themselves resolve on smooth signals: Hermite-interpolated
#: crossings and least-squares fits over a few thousand float64 samples, measured 1e-12
#: to 1e-11 (relative), so 1e-10
FLOOR = 1e-10
#: float64's unit round-off (2^-52)
EPS = 2.0**-52
#: ulps of a quantity a MuJoCo step may add to it, at worst: each coordinate's final add
#: rounds by at most half an ulp of itself and the quantity is a sum of a few such terms
#: (eight half-ulps of its size); the stages' roundings are relative to the increment,
#: flat in N (the module's docstring counts them)
ULPS_PER_STEP = 4
#: the marker of a reason whose tolerance is a worst-case bound (read by the ratio test)
BOUND = "bound:"
#: rms of one evaluation's axial bias torque of a symmetric body on a ball joint
#: (qfrc_bias along the axis, exactly 0: (I1 - I2) w1 w2 with I1 = I2), in units of
#: eps |w| |H|. Measured, not derived: it is the world-frame inertia R diag(I) R^T's
#: rounding (mju_inertCom, 0.06 to 0.14) and the rounded R's departure from a rotation
#: (0.15 to 0.23), each met by w twice in e3 . (w x I w) (the RNE's own arithmetic leaves
#: 0.001 to 0.005), and both depend on how the body's axes sit against the world's, so
#: only their average over a run has a size. On the torque-free body tumbling
#: (cos(theta) = I3 w3/|H| <= 3e-3), mj_forward at every step of 20 k-step runs at
#: I3/I1 = 7.4e-6, 5.4e-4, 5.4e-3 and 0.2: 0.264 to 0.275 (0.018 at its defaults, where w
#: is near the axis; 0.17 over a 3 k-step window); from w3's change a step
#: (:data:`RK4_STAGE_WEIGHT`) over whole runs at 10 tumbling points (I3/I1 1.6e-6 to
#: 5.4e-3, cos(theta) 1.3e-8 to 3e-5, 2 k to 470 k steps): 0.266 to 0.278; 0.28 covers
#: the largest. A top on its pivot rounds more and less (its spatial inertia carries
#: m l^2 and its gravity moment): labs/top/common.py TOP_AXIAL_ROUNDING
BALL_AXIAL_ROUNDING = 0.28
#: a step's rounding of a velocity whose exact acceleration is 0, over one evaluation's:
#: RK4 adds h (a1 + 2 a2 + 2 a3 + a4)/6 of the four stages' accelerations, whose roundings
#: are independent (the stages' states differ by far more than an ulp), so their rms adds
#: as sqrt(1 + 4 + 4 + 1)/6. Measured on the torque-free body's w3: the step's rms over the
#: evaluation's 0.524 to 0.530 at four points (0.527), the steps' roundings uncorrelated
#: (lag-1 correlation -0.005 to +0.016, means within 1.8 standard errors of 0 over 10
#: runs): a walk, sqrt(N), not the shared-sign final adds of :func:`roundoff`
RK4_STAGE_WEIGHT = math.sqrt(10) / 6
#: MuJoCo's mjMINVAL: mju_normalize4 rescales a quaternion only when its norm is more than
#: this from 1, and mju_quat2Mat builds the rotation as if it were 1, so every frame read
#: from a ball joint's quaternion is |q|^2 times a rotation, |q| - 1 anywhere within
#: +-(1e-15 + the norm's rounding)
MJ_MINVAL = 1e-15


def ball_axial_walk(
    rate: float, timestep: float, nstep: float, rounding: float = BALL_AXIAL_ROUNDING
) -> float:
    """The rms round-off walk, after ``nstep`` steps, of a symmetric body's axial momentum
    I3 w3 on a ball joint, relative to |H|: ``rounding`` RK4_STAGE_WEIGHT eps |w| h
    sqrt(N), ``rate`` = |w| (rad/s). Each evaluation rounds w3' by ``rounding`` eps
    |w| |H|/I3 (rms: the world-frame terms of the gyroscopic w x H, divided by I3;
    BALL_AXIAL_ROUNDING for a free body), a step adds RK4_STAGE_WEIGHT of it times h, and
    the steps add as a random walk. Where a step's rounding is under half an ulp of w3
    (|w| h |H|/(I3 w3) below about 1: a fast top) the final add rounds it away and w3 does
    not move at all; the walk is then an upper estimate."""
    return rounding * RK4_STAGE_WEIGHT * EPS * rate * timestep * math.sqrt(nstep)


def quaternion_reading() -> float:
    """The largest relative error, 4 (MJ_MINVAL + EPS), of a body-frame component read
    from a ball joint's frame (a gyro's w3, e3 . sum_i e_i w_i): the frame is |q|^2 times a
    rotation (:data:`MJ_MINVAL`) and the reading meets it twice, |q|^4 - 1 = 4 (|q| - 1).
    Measured over 60 k steps of the four tops' defaults and a seeded steady top:
    max ||q| - 1| = 1.11e-15 to 1.22e-15, the start's 2e-17 (the lab's own quaternion), the
    reading's other roundings 1.0 to 3.5 eps |w| rms; the tops' H3 readings drift by 16.5
    to 22.5 eps = 3.7e-15 to 5.0e-15 wherever w3 itself does not move and holds all of H
    (30 seeded points of the four tops, 622 to 772 k steps), 0.76 to 1.02 of 4.9e-15."""
    return 4 * (MJ_MINVAL + EPS)


def rk4_phase_error(omega: float, timestep: float) -> float:
    """RK4's relative frequency error (w h)^4 / 120 on an oscillator of rate omega (rad/s)."""
    return (omega * timestep) ** 4 / 120


def rk4_energy_drift(omega: float, timestep: float, nstep: int) -> float:
    """RK4's relative energy loss N (w h)^6 / 72 after ``nstep`` steps on an oscillator."""
    return nstep * (omega * timestep) ** 6 / 72


def roundoff(nstep: int, magnitude: float = 1.0) -> float:
    """Worst-case round-off on a quantity the scheme conserves exactly, linear in the N
    steps: ULPS_PER_STEP x EPS x N x magnitude (its relative size against the scale it is
    divided by). Not sqrt(N): under a smooth increment the final adds' roundings share a
    sign (the module's docstring; the drag-free projectile measured at most 0.21 eps N)."""
    return ULPS_PER_STEP * EPS * max(1, nstep) * magnitude


#: the length (s) of the run whose tolerances are being evaluated, when the user set it
#: (``--duration``); None: the run is the lab's own, ``system.duration(p)``.
#: labs/engine/compare.py sets it around the prediction and the tolerances of one
#: prepared point (:func:`run_length`), so that a drift's tolerance counts the steps the
#: run really takes, not the default run's
_RUN_LENGTH: contextvars.ContextVar[float | None] = contextvars.ContextVar(
    "run_length", default=None
)


def run_length(duration: float | None) -> _RunLength:
    """Within the block, :func:`run_duration`, :func:`default_steps` and
    :func:`roundoff_over_run` see a run of ``duration`` seconds (None: the lab's own)."""
    return _RunLength(duration)


class _RunLength:
    """:func:`run_length`'s block: the context variable set on entering, reset on leaving
    (a class: a generator's context had been made, entered and left at every run's
    comparison)."""

    def __init__(self, duration: float | None) -> None:
        self._duration = duration
        self._token: contextvars.Token | None = None

    def __enter__(self) -> None:
        self._token = _RUN_LENGTH.set(self._duration)

    def __exit__(self, *_: object) -> None:
        _RUN_LENGTH.reset(self._token)


def current_run_length() -> float | None:
    """The run length :func:`run_length` set (s), or None: the lab's own."""
    return _RUN_LENGTH.get()


def _system_of(p: Any) -> Any:
    return _system_of_params(type(p))


@functools.cache
def _system_of_params(params: type) -> Any:
    """The registered system whose ``Params`` is ``params`` (found once a class)."""
    from labs.engine.system import REGISTRY

    (system,) = (s for s in REGISTRY if s.Params is params)
    return system


def run_duration(p: Any) -> float:
    """The simulated time (s) of the run being judged: the ``--duration`` the user set
    (:func:`run_length`), else the default ``system.duration(p)`` of the system whose
    ``Params`` ``p`` is. Tolerance code whose error grows with the run's length calls it
    in place of ``system.duration(p)``."""
    asked = _RUN_LENGTH.get()
    return _system_of(p).duration(p) if asked is None else asked


def run_scale(p: Any) -> float:
    """The run's length over the default run's, :func:`run_duration` / ``duration(p)``:
    exactly 1.0 unless ``--duration`` set it. Tolerance code that counts the run in the
    lab's own run-length parameter (orbits, turns) multiplies it by this."""
    asked = _RUN_LENGTH.get()
    return 1.0 if asked is None else asked / _system_of(p).duration(p)


def default_steps(p: Any, timestep: float) -> int:
    """The steps of the run being judged (:func:`run_duration`: the default run's unless
    ``--duration`` set it) of the system whose ``Params`` ``p`` is, at ``timestep``."""
    return max(1, math.ceil(run_duration(p) / timestep - 1e-9))


def roundoff_over_run(p: Any, timestep: float, magnitude: float = 1.0) -> float:
    """:func:`roundoff` over the run's steps (:func:`default_steps`)."""
    return roundoff(default_steps(p, timestep), magnitude)


#: the default accuracy target of the smooth labs: 1e-6 relative on their frequencies
DEFAULT_ACCURACY = 1e-6


def rk4_timestep(omega: float, accuracy: float) -> float:
    """The step h (s) at which RK4's estimated relative frequency error (w h)^4 / 120
    equals ``accuracy``: (120 acc)^(1/4) / w, omega in rad/s.

    The estimate itself meets the target, as :func:`step_meeting` has it; the tolerance
    stays SAFETY x that estimate. At 1e-6 that is w h = 0.105, 60 steps a period.
    """
    if not (accuracy > 0 and math.isfinite(accuracy)):
        raise ValueError(f"accuracy must be positive, got {accuracy!r}")
    return (120 * accuracy) ** 0.25 / omega


def step_meeting(
    estimate: Callable[[float], float], accuracy: float, shortest: float, longest: float
) -> float:
    """The timestep (s) at which ``estimate(h)``, an error model growing monotonically with
    h (the estimate without SAFETY, as :func:`rk4_timestep`'s), equals ``accuracy``:
    bisection in log h between ``shortest`` and ``longest`` (60 halvings), or ``longest``
    itself when it already meets it (``shortest`` when nothing does: the budget then names
    the run's size)."""
    if estimate(longest) <= accuracy:
        return longest
    low, high = math.log(shortest), math.log(longest)
    for _ in range(60):
        middle = 0.5 * (low + high)
        if estimate(math.exp(middle)) > accuracy:
            high = middle
        else:
            low = middle
    return math.exp(low)
