"""Gyroscope on a pivot: precession rate against torque over spin momentum (Housner & Hudson
7.13): the declaration of ``gyroscope``; the family's shared helpers are in
``labs.top.common``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import top as theory
from labs.engine.errors import InputError
from labs.engine.overlays import Ghost, Trail, Vector
from labs.engine.system import COARSE_LADDER, Convergence, Quantity, System, param, register
from labs.engine.tolerance import (
    BOUND,
    DEFAULT_ACCURACY,
    EPS,
    SAFETY,
    ULPS_PER_STEP,
    ball_axial_walk,
    default_steps,
    quaternion_reading,
)
from labs.top.common import (
    ENERGY_REASON,
    TOP_AXIAL_ROUNDING,
    _drift_quantities,
    _momentum_scale,
    _start,
    energy_roundoff,
    initial_momentum,
    model_top,
    scan_top,
    state_param,
    transverse_energy_drift,
    transverse_momentum_drift,
)

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory


@dataclass(frozen=True)
class GyroscopeParams:
    wheel_mass: float = param(0.5, unit="kg", min=0.01, max=50.0, description="wheel mass m")
    wheel_radius: float = param(0.05, unit="m", min=0.005, max=1.0, description="wheel radius r")
    wheel_thickness: float = param(
        0.01, unit="m", min=0.001, max=0.5, description="wheel thickness t"
    )
    arm: float = param(
        0.1, unit="m", min=0.01, max=2.0, description="l, pivot to wheel centre along the axle"
    )
    spin: float = state_param(
        200.0,
        unit="rad/s",
        min=1.0,
        max=3000.0,
        description="$\\omega_3$, the wheel's spin component along the axle",
    )
    elevation: float = state_param(
        0.3,
        unit="rad",
        min=-1.2,
        max=1.2,
        description="axle elevation above the horizontal of the second and third cases",
    )
    low_spin: float = state_param(
        100.0,
        unit="rad/s",
        min=1.0,
        max=3000.0,
        description="the third case's spin, where the approximation fails",
    )
    g: float = param(9.81, unit="m/s^2", min=0.1, max=100.0, description="gravity g")
    periods: float = state_param(
        1.0,
        unit="1",
        min=0.5,
        max=20.0,
        description="precession periods simulated (of the slowest case)",
        run_length=True,
    )


def _gyro_inertias(p: GyroscopeParams) -> tuple[float, float]:
    """(I1 about the pivot, I3) of the wheel: solid-cylinder formulas plus m l^2."""
    i1_cm, i3 = theory.disk_inertias(p.wheel_mass, p.wheel_radius, p.wheel_thickness)
    return theory.pivot_inertia(i1_cm, p.wheel_mass, p.arm), i3


def _gyro_cases(p: GyroscopeParams) -> list[tuple[float, float]]:
    """(tilt from the upward vertical, spin): horizontal at the spin; elevated at the spin;
    elevated at the low spin."""
    tilt = math.pi / 2 - p.elevation
    return [(math.pi / 2, p.spin), (tilt, p.spin), (tilt, p.low_spin)]


def _gyro_rates(p: GyroscopeParams) -> list[float]:
    """The exact slow steady-precession rate of each case."""
    i1, i3 = _gyro_inertias(p)
    return [
        theory.steady_precession_rates(i1, i3, p.wheel_mass, p.g, p.arm, tilt, spin)[0]
        for tilt, spin in _gyro_cases(p)
    ]


def _gyro_approx(p: GyroscopeParams, spin: float) -> float:
    return theory.gyroscopic_precession(_gyro_inertias(p)[1], p.wheel_mass, p.g, p.arm, spin)


def _gyro_ratio(p: GyroscopeParams, case: int) -> float:
    """The exact slow root of a case over the gyroscopic approximation at its spin."""
    return abs(_gyro_rates(p)[case] / _gyro_approx(p, _gyro_cases(p)[case][1]))


#: the slow wheel's term of the rate estimate (:func:`_rate_estimate`), K in
#: K (I3/I1) (Omega/psi')^2: measured where the precession outruns the spin's body rate
#: (the horizontal axle at Omega/psi' = 7 to 36, I1/I3 = 0.6 to 24): 0.6 to 2.5 of
#: (I3/I1) (Omega/psi')^2 (psi' h)^4/120 (2.5 on the flat wheel, I1/I3 = 0.6)
SLOW_WHEEL_RATE = 2.5
#: the slow wheel's terms of RK4's transverse loss (:func:`_transverse_rate`), (a3, a4) in
#: x^6 = psi'^6 [1 + (I3/I1) (a3 r^3 + a4 r^4)], r = Omega/psi': measured on the energy's
#: and H_z's drifts (h^5 over the run) where a precession outruns its spin's body rate
#: (r = 7 to 61, I1/I3 = 0.6 to 63): the r^4 term's constant 0.079 to 0.093 of what they
#: read; at r = 1.3 (a raised axle, I1/I3 = 2.8) the energy read 1.5 (I3/I1) r^3 beyond
#: psi'^6, which the r^3 term covers with the r^4 term's share
SLOW_WHEEL_LOSS = (1.2, 0.09)
#: what the fitted rate resolves, relative, in place of FLOOR: the least-squares slope's
#: centred sums round at a few eps (labs/engine/blocks.py Slope; 0 to 4.4e-16 from
#: np.polyfit's), each azimuth sample at eps of its own size: 16 eps. At 185 measured runs
#: (:func:`_rate_estimate`'s, the defaults, seeds 7 and 8's first five, the least spin)
#: SAFETY x the round-off walks (:func:`_rate_walk`) stood at 0.98x it or above, and the
#: 19 rates erring above RK4's estimate (step-free, 2.2e-16 to 9.6e-14) read 0.0072 to
#: 0.23 of the walks; the errors above them follow RK4's h^4 down to 1.5e-15 (seed 0 [1]'s
#: raised axle: 4.6e-13, 3.0e-14, 1.5e-15 at h, h/2, h/4). FLOOR's 1e-10 had stood up to
#: 1.4e5x above them
RATE_READING = 16 * EPS
#: the drifts' reading off the frame, in quaternion_reading() = 4 (|q| - 1) at most
#: (labs/engine/tolerance.py): the gyro's body-frame w meets the frame |q|^2 times a
#: rotation twice, so T and I3 w3^2 (squares of w) read 8 (|q| - 1) off, and H_z, w times
#: a frame axis, 6 (|q| - 1). A slow wheel's E is T's (5.2e6 spin energies at spin
#: 1 rad/s, elevation 0, Omega 785 rad/s): its drift read 4.22e-8, 4.22e-8 and 4.44e-8 at
#: h, h/2 and h/4 (103 to 411 steps: flat in h and N), 0.82 to 0.87 of
#: 2 quaternion_reading() T/(I3 w3^2/2), and H_z 6.2e-15 to 6.4e-15, 0.84 to 0.87 of
#: 1.5 quaternion_reading() |H|
ENERGY_READING = 2.0
VERTICAL_READING = 1.5


def _case_motion(p: GyroscopeParams, case: int) -> tuple[float, float, float]:
    """(tilt, psi' = w3 - Omega cos(theta), Omega) of a case's steady precession: the
    transverse w's turning rate in the body and the precession [rad, rad/s, rad/s]."""
    tilt, spin = _gyro_cases(p)[case]
    rate = _gyro_rates(p)[case]
    return tilt, spin - rate * math.cos(tilt), rate


def _rate_estimate(p: GyroscopeParams, dt: float, case: int) -> float:
    """RK4's relative error of a case's precession rate, estimated (no safety factor) [1]:
    (h^4/120) [A psi'^4 + SLOW_WHEEL_RATE (I3/I1) psi'^2 Omega^2], A = I1 |psi' Omega|/(m g l).

    The body-frame w is what RK4 integrates with error (a rotation at a constant body w is
    the exponential map MuJoCo's ball joint steps by, exact), and it turns there at psi':
    A = psi'/(psi' - (1 - I3/I1) w3) = I1 psi'/(I3 w3 - I1 Omega cos(theta)) (the balance
    of moments makes I3 w3 - I1 Omega cos(theta) = m g l/Omega) is that forcing rate over
    its detuning from the torque-free body's own rate, which amplifies a phase error of
    (psi' h)^4/120 (for a fast top A = I1/I3, the measured growth of
    :func:`labs.top.common.rk4_rate_tolerance`; the fast horizontal axle read
    -(I1/I3 - 2/3) (w3 h)^4/120, its sign flipping near I1/I3 = 2/3). The second term is a
    slow wheel's, whose precession outruns psi' (:data:`SLOW_WHEEL_RATE`). Measured at the
    195 cases erring above 1e-12 of 70 seeded points (accepted_points seeds 0 to 59 whose
    runs take under 6e4 steps x cases, at h and h/2, orders 3.5 to 4.8: h^4 plus the run's
    drift): 0.0034 to 0.94 of this plus :func:`_precession_drift` and :func:`_rate_walk`
    (median 0.45; 17 under 0.05, near that sign flip, I1/I3 0.55 to 0.72, and on slender
    wheels, I1/I3 above 130, where A saturates). The old estimate, max(1, I1/I3)
    ((w3 + |Omega|) h)^4/120, read 2e-6 to 0.91 (median 0.13): a slow
    wheel's fast precession counted at the body's rate, 1/2.4e6 of it at seed 0 [1], where
    the axle turns at 267 rad/s and psi' = 7.4 rad/s."""
    i1, i3 = _gyro_inertias(p)
    _, psi, rate = _case_motion(p, case)
    torque = p.wheel_mass * p.g * p.arm
    response = i1 * abs(psi * rate) / torque
    return dt**4 / 120 * (response * psi**4 + SLOW_WHEEL_RATE * (i3 / i1) * psi**2 * rate**2)


def _discriminant_root(p: GyroscopeParams, case: int) -> float:
    """D = H3 - 2 I1 Omega cos(theta) of a case [kg m^2/s]: the slow root's discriminant
    root, the balance of moments' derivative in Omega."""
    i1, i3 = _gyro_inertias(p)
    tilt, spin = _gyro_cases(p)[case]
    return i3 * spin - 2 * i1 * _gyro_rates(p)[case] * math.cos(tilt)


def _family_response(p: GyroscopeParams, case: int) -> float:
    """dOmega/Omega per dH_z at the exact H3 [s/(kg m^2)]: the top stays on the family of
    steady precessions (:func:`_precession_drift`), I1 |Omega|/(D^2 + (I1 Omega
    sin(theta))^2)."""
    i1, _ = _gyro_inertias(p)
    tilt, _ = _gyro_cases(p)[case]
    rate = _gyro_rates(p)[case]
    return abs(i1 * rate) / (_discriminant_root(p, case) ** 2 + (i1 * rate * math.sin(tilt)) ** 2)


def _vertical_walk(p: GyroscopeParams, dt: float) -> float:
    """H_z's round-off over the run, a walk of ULPS_PER_STEP eps a step [1, of |H|]: H_z is
    summed from components turning with the body, whose roundings change sign from step
    to step (measured 0.36 to 2.0 eps sqrt(N) over N = 1.4e3 to 2.8e6 steps, with no trend
    in N, where RK4 leaves H_z alone: :func:`_gyro_vertical_tolerance`)."""
    return ULPS_PER_STEP * EPS * math.sqrt(default_steps(p, dt))


def _rate_walk(p: GyroscopeParams, dt: float, case: int) -> float:
    """The round-off walk of a case's precession rate [1, relative, rms]: H_z walks by
    :func:`_vertical_walk` of |H| and H3 = I3 w3, conserved exactly, by
    ball_axial_walk(|w|, h, N, TOP_AXIAL_ROUNDING) of |H|
    (:func:`labs.top.common.axial_tolerance`), and the top follows its family of steady
    precessions: from H_z = I1 Omega sin^2(theta) + H3 cos(theta) and the balance
    I1 Omega^2 cos(theta) - H3 Omega + m g l = 0, dOmega/Omega = [I1 Omega dH_z -
    (H3 - I1 Omega cos(theta)) dH3]/(D^2 + (I1 Omega sin(theta))^2)
    (:func:`_family_response`). On a slow wheel H_z pins Omega (|H| = I1 Omega far above
    H3: a change of H3 moves the tilt, (H3/(I1 Omega))^2 of it reaching Omega) and its walk
    is 4 eps sqrt(N) of the rate; a gyroscope's spin holds H and its w3 does not move."""
    i1, i3 = _gyro_inertias(p)
    tilt, spin = _gyro_cases(p)[case]
    rate = _gyro_rates(p)[case]
    speed = math.hypot(spin, rate * math.sin(tilt))
    momentum = _momentum_scale(i1, i3, spin, tilt, rate, 0.0)
    axial = ball_axial_walk(speed, dt, default_steps(p, dt), TOP_AXIAL_ROUNDING)
    axial_share = abs(i3 * spin - i1 * rate * math.cos(tilt)) / abs(i1 * rate)
    walks = _vertical_walk(p, dt) + axial * axial_share
    return walks * momentum * _family_response(p, case)


def _transverse_rate(p: GyroscopeParams, case: int) -> float:
    """The rate x [rad/s] at which RK4 shrinks a case's transverse motion, N (x h)^6/144 of
    its amplitude over N steps: x^6 = psi'^6 + (I3/I1) (a3 |psi'|^3 |Omega|^3 +
    a4 psi'^2 Omega^4) (:data:`SLOW_WHEEL_LOSS`). On a gyroscope whose spin outruns its
    precession x = psi' (the body rate of the transverse w,
    :func:`labs.top.common.transverse_momentum_drift`; 1 + 1.8e-7 to 1 + 3.3e-5 of it at
    the defaults' three cases); where the precession outruns psi' the energy and H_z fall
    as h^5 too, but at a rate psi' misses (100x to 1e4x at seeds 0 [1], 21 [4], 23 [1],
    26 [2]), which the measured terms carry."""
    i1, i3 = _gyro_inertias(p)
    _, psi, rate = _case_motion(p, case)
    cubic, quartic = SLOW_WHEEL_LOSS
    slow = (i3 / i1) * (cubic * abs(psi * rate) ** 3 + quartic * psi**2 * rate**4)
    return (psi**6 + slow) ** (1 / 6)


def _case_rate(p: GyroscopeParams, case: int) -> float:
    """W of one case: its spin plus its precession (they add in the body's rotation)."""
    return _gyro_cases(p)[case][1] + abs(_gyro_rates(p)[case])


def _precession_drift(p: GyroscopeParams, dt: float, case: int) -> float:
    """RK4's drift of a case's fitted precession rate over the run, estimated (no safety
    factor) [1, relative]: it grows linearly with the run's length.

    The transverse w turns in the body at psi' = w3 - Omega cos(theta) like a 2-D
    oscillator whose amplitude RK4 shrinks by (x h)^6/144 a step (x = psi' unless the
    precession outruns psi': :func:`_transverse_rate`), so H_z loses
    dH_z = I1 Omega sin^2(theta) N (x h)^6/144 over N steps
    (:func:`labs.top.common.transverse_momentum_drift`), while H3 = I3 w3 is exact. The
    centre of the motion is the effective potential's minimum, set by H_z and H3 alone
    (E moves with it: dE = Omega dH_z, the transverse energy's own N (psi' h)^6/72), so
    the top stays on the family of steady precessions at its H3: from the balance
    I1 Omega^2 cos(theta) - H3 Omega + m g l = 0 and H_z = I1 Omega sin^2(theta) +
    H3 cos(theta), dOmega/Omega = I1 Omega dH_z/(D^2 + (I1 Omega sin(theta))^2),
    D = H3 - 2 I1 Omega cos(theta) (the slow root's discriminant root). The rate, a
    least-squares slope of the azimuth over the run, reads the mean of a rate moving
    linearly in time: half the end's change.

    At the defaults (N = 5334): 2.35e-8, 2.85e-8 and 8.75e-9 of the horizontal, raised
    and low-spin cases' rates, where their errors grew by 2.10e-8, 2.56e-8 and 8.0e-9
    (1.10e-8 on approximation_error_low_spin, x 1.37) per default run's length from 1x to
    62x the default duration (--duration 100): 0.89, 0.90 and 0.92 of the estimate
    (0.87 to 0.91 from 1x to 10x, 0.81 to 0.90 from 1x to 3x). With SAFETY the rates'
    margins stay 5.6 to 5.97 and the low spin's 5.9 to 11.7 from 1x to 62x, and at
    periods 0.5 and 20 (its range); the term adds 2.4 % to 10 % to the default
    tolerances (the low spin's phase error is (1/2)^4 of the others')."""
    i1, i3 = _gyro_inertias(p)
    tilt, spin = _gyro_cases(p)[case]
    rate = _gyro_rates(p)[case]
    lost = transverse_momentum_drift(
        i1 * rate * math.sin(tilt) ** 2, 1.0, _transverse_rate(p, case), dt, default_steps(p, dt)
    )
    return 0.5 * _family_response(p, case) * lost


def _case_tolerance(p: GyroscopeParams, dt: float, case: int) -> float:
    """SAFETY x (the case's own rate estimate, :func:`_rate_estimate`, + its drift over the
    run, :func:`_precession_drift`, linear in the run's length: without it ``--duration
    100`` read the low spin's approximation error 7.32e-7 against 5.94e-7, and the
    round-off walks of H3 and H_z, :func:`_rate_walk`) + :data:`RATE_READING`."""
    return (
        SAFETY
        * (_rate_estimate(p, dt, case) + _precession_drift(p, dt, case) + _rate_walk(p, dt, case))
        + RATE_READING
    )


def _gyro_timestep(p: GyroscopeParams, accuracy: float) -> float:
    """The step whose estimated rate error, max(1, I1/I3) (W h)^4/120, equals ``accuracy``
    in the fastest case (at the defaults the raised axle's, the convergence quantity; a
    low spin's slow root can be the fastest: its precession m g l/(I3 w3) grows as the
    spin falls). The older estimate, kept so that every run keeps its step: it bounds
    :func:`_rate_estimate` (0.94 of it at the defaults' raised axle; a slow wheel's
    precession counted at the body's rate makes it 1e6x over that where Omega >> psi',
    so such a wheel runs at a finer step than its rate error needs)."""
    i1, i3 = _gyro_inertias(p)
    fastest = max(_case_rate(p, case) for case in range(3))
    return (120 * accuracy / max(1.0, i1 / i3)) ** 0.25 / fastest


def _slow_wheel_walk(p: GyroscopeParams, steps: int) -> float:
    """Round-off on E of a wheel whose precession outruns its spin, relative to the spin's
    energy I3 w3^2/2 the drift is divided by: E is summed from terms as large as the
    precession's I1 (Omega sin(theta))^2/2 (1.8e8 times the spin's at a slow wheel,
    spin 1.25 rad/s, g 0.106, Omega 401 rad/s: seed 906 of the hunt), each step's
    rounding of it a random walk: ULPS_PER_STEP eps sqrt(N) (T + I3 w3^2/2 + |m g l
    cos(theta)|)/(I3 w3^2/2), the largest of the three cases. There the drift, 5.9e-6,
    did not fall with the step (4.3e-6 at h/2, 1.35e-5 at h/4) and grew as sqrt(N)
    (1.13e-5 over 3.7x the steps): 0.33 to 0.73 of eps sqrt(N) times that ratio at five
    runs of 5e4 to 4e5 steps."""
    return ULPS_PER_STEP * EPS * math.sqrt(steps) * _energy_ratio(p)


def _energy_ratio(p: GyroscopeParams) -> float:
    """E's largest sum of magnitudes over the spin's energy the drift is divided by,
    (T + I3 w3^2/2 + |m g l cos(theta)|)/(I3 w3^2/2), the largest of the three cases [1]."""
    i1, i3 = _gyro_inertias(p)
    ratios = [
        (
            0.5 * i1 * (rate * math.sin(tilt)) ** 2
            + 0.5 * i3 * spin**2
            + abs(p.wheel_mass * p.g * p.arm * math.cos(tilt))
        )
        / (0.5 * i3 * spin**2)
        for (tilt, spin), rate in zip(_gyro_cases(p), _gyro_rates(p), strict=True)
        if spin != 0.0
    ]
    return max(ratios, default=0.0)


def _outruns(p: GyroscopeParams) -> bool:
    """Whether a case's precession outruns its spin (a slow wheel)."""
    return any(
        abs(rate) > spin for (_, spin), rate in zip(_gyro_cases(p), _gyro_rates(p), strict=True)
    )


def _transverse_drifts(p: GyroscopeParams, dt: float) -> tuple[list[float], list[float]]:
    """The three cases' :func:`transverse_energy_drift` and
    :func:`transverse_momentum_drift` (w_perp = Omega sin(theta) shrinking at the rate
    :func:`_transverse_rate`), estimated (no safety factor) [1]."""
    i1, i3 = _gyro_inertias(p)
    steps = default_steps(p, dt)
    energies, momenta = [], []
    for case, ((tilt, spin), rate) in enumerate(zip(_gyro_cases(p), _gyro_rates(p), strict=True)):
        loss_rate = _transverse_rate(p, case)
        energies.append(
            transverse_energy_drift(
                0.5 * i1 * (rate * math.sin(tilt)) ** 2, 0.5 * i3 * spin**2, loss_rate, dt, steps
            )
        )
        momenta.append(
            transverse_momentum_drift(
                i1 * rate * math.sin(tilt) ** 2,
                _momentum_scale(i1, i3, spin, tilt, rate, 0.0),
                loss_rate,
                dt,
                steps,
            )
        )
    return energies, momenta


def _gyro_energy_tolerance(p: GyroscopeParams, dt: float) -> float:
    """SAFETY x the largest :func:`transverse_energy_drift` of the three steady
    precessions (:func:`_transverse_drifts`), plus round-off, and where a precession
    outruns its spin the random walk of the round-off on the precession's energy
    (:func:`_slow_wheel_walk`). Measured at 140 runs of 70 seeded points (accepted_points
    seeds 0 to 59 under 6e4 steps x cases, at h and h/2) and 45 of the defaults, seeds 7
    and 8's first five and the least spin (to h/4): margins 4.6 to 28 (median 7.5) but for
    two, 63 (seed 51 [2]) and one whose E's round-off (4 eps N over 2.6e6 steps, seed 8
    [4]) stands 1.4e3 above its error; where a precession outruns its spin
    the rate tolerance per precession period had stood 55x to 6e3x above the error (the
    slow wheel of seed 8 [3], 358)."""
    energies, _ = _transverse_drifts(p, dt)
    walk = _slow_wheel_walk(p, default_steps(p, dt)) if _outruns(p) else 0.0
    reading = ENERGY_READING * quaternion_reading() * _energy_ratio(p)
    return SAFETY * (max(energies) + reading) + energy_roundoff(p, dt) + walk


def _gyro_vertical_tolerance(p: GyroscopeParams, dt: float) -> float:
    """SAFETY x the largest :func:`transverse_momentum_drift` of the three steady
    precessions (H_z's part I1 Omega sin^2(theta) shrinking at RK4's amplitude rate,
    :func:`_transverse_drifts`), plus round-off, a walk of ULPS_PER_STEP eps a step,
    4 eps sqrt(N) [1, of |H|]: H_z is summed from components turning with the body, whose
    roundings change sign from step to step. Measured 0.897 of the estimate at the
    defaults, the horizontal axle, elevation -0.5 and 0.8 (2.56e-7 to 2.80e-7; margins
    5.6), and margins 2.5 to 27 (median 6.9) at 140 runs of 70 seeded points
    (accepted_points seeds 0 to 59 under 6e4 steps x cases, at h and h/2) and 45 of the
    defaults, seeds 7 and 8's first five and the least spin (to h/4), 5.04 or more where
    RK4 moves H_z; where H_z moves by round-off alone it moved 0.36 to 2.0 eps sqrt(N) over
    N = 1.4e3 to 2.8e6 steps, with no trend in N (the least margin, 2.5, at seed 7 [3]'s
    2.8e6 steps, 1.6 eps sqrt(N); the old 4 eps N stood 258x to 4.1e3x above it there),
    and at the least spin its reading (:data:`VERTICAL_READING`). Where a precession
    outruns its spin the rate tolerance per precession period had stood here (5e-6 against
    2e-14 at seed 0 [1] of accepted_points seed 0, a margin of 7.4e6)."""
    _, momenta = _transverse_drifts(p, dt)
    reading = VERTICAL_READING * quaternion_reading()
    return SAFETY * (max(momenta) + reading) + _vertical_walk(p, dt)


@register
class Gyroscope(System):
    name = "gyroscope"
    title = "Gyroscope on a pivot: precession rate against torque over spin momentum"
    section = "7.13"
    tags = ("rigid body", "core", "conservative", "top", "gyroscope")
    model_file = "top/gyroscope.xml"
    Params = GyroscopeParams
    named_elements = (
        "gyro",
        "pivot",
        "axle",
        "wheel",
        "spin_marker",
        "post",
        "axle_end",
        "omega_body",
        "omega_world",
        "axis1",
        "axis2",
        "axis3",
    )
    overlays = (
        Trail(
            "axle_end",
            name="axle_trail",
            role="marker",
            description="the path of the axle's end: the precession circle",
        ),
        Vector(
            "angular_momentum",
            at="pivot",
            kind="angular_momentum",
            body="gyro",
            scale=lambda p: 0.1 / (_gyro_inertias(p)[1] * p.spin),
            unit="kg m^2/s",
            description="H about the pivot; the spin momentum I3 w3 draws 0.1 m",
        ),
        Vector(
            "gravity_torque",
            at="pivot",
            kind="gravity_torque",
            body="gyro",
            scale=lambda p: 0.1 / (p.wheel_mass * p.g * p.arm),
            unit="N m",
            description="the moment of gravity about the pivot, horizontal and "
            "perpendicular to the axle: it turns H; m g l draws 0.1 m",
        ),
        Ghost(
            "exact_ghost",
            qpos="analytic_qpos",
            role="marker",
            opacity=0.3,
            description="the first case's exact steady precession (horizontal axle)",
        ),
    )
    notes = (
        "A spinning wheel on an axle whose end rests on a pivot precesses at "
        "$\\Omega = m g l/(I_3 \\omega_3)$: the gravity moment $m g l \\sin\\theta$ turning "
        "the spin momentum $I_3 \\omega_3$. Three cases in one batched run, each started on "
        "the exact slow "
        "steady precession: the horizontal axle, where the approximation is exact "
        "($\\cos\\theta = 0$ removes the $I_1 \\Omega^2 \\cos\\theta$ term); the axle raised "
        "by the elevation at the same spin, where the approximation is low by about "
        "$I_1 m g l \\sin e/(I_3 \\omega_3)^2$ (5.5 % at 200 rad/s and 0.3 rad); and the "
        "raised axle at a low spin, where the error grows (37 % at 100 rad/s) until, "
        "below $\\sqrt{4 I_1 m g l \\sin e}/I_3$ (89 rad/s), no steady precession exists at "
        "all (refused). The wheel's inertia is MuJoCo's, computed from the cylinder "
        "geom; the prediction uses the solid-cylinder formulas. Convergence: the raised "
        "axle's precession rate converges as $h^4$."
    )
    quantities = (
        Quantity(
            "precession_horizontal",
            "rad/s",
            "precession of the horizontal axle, against $m g l/(I_3 \\omega_3)$ (the exact "
            "slow root there)",
            "relative",
            lambda p, dt: _case_tolerance(p, dt, 0),
            "RK4 rate error $5 (h^4/120) [A \\psi'^4 + 2.5 (I_3/I_1) \\psi'^2 \\Omega^2]$: "
            "the transverse $\\omega$ turns in the body at $\\psi' = \\omega_3 - \\Omega "
            "\\cos\\theta$, its phase error amplified by $A = I_1 |\\psi' \\Omega|/(m g l)$ "
            "($I_1/I_3$ on a fast top), the second term a slow wheel's whose precession "
            "outruns $\\psi'$ (measured 0.0034 to 0.94 of the whole at 195 seeded cases, "
            "median 0.45), plus 5 x the fitted rate's drift over the run, linear in its length: "
            "RK4 shrinks the transverse momentum by $N (\\psi' h)^6/144$, moving $H_z$ and "
            "with it the steady precession at the exact $H_3$, $\\delta\\Omega/\\Omega = "
            "I_1 \\Omega\\, \\delta H_z/(D^2 + (I_1 \\Omega \\sin\\theta)^2)$, half of it "
            "in the fit (measured 0.8 to 0.9 of the estimate), plus 5 x the round-off walks "
            "of $H_z$ and $H_3$ moving the rate along the same family, plus the fit's "
            "reading, $16 \\epsilon$",
        ),
        Quantity(
            "precession_elevated",
            "rad/s",
            "precession of the raised axle, against the exact slow root",
            "relative",
            lambda p, dt: _case_tolerance(p, dt, 1),
            "as above",
        ),
        Quantity(
            "approximation_error",
            "1",
            "measured precession $/ (m g l/(I_3 \\omega_3)) - 1$, raised axle",
            "absolute",
            lambda p, dt: _case_tolerance(p, dt, 1) * _gyro_ratio(p, 1),
            "the rate's relative tolerance times the predicted ratio exact / "
            "approximation (up to 2, at the least spin)",
        ),
        Quantity(
            "approximation_error_low_spin",
            "1",
            "the same at the low spin",
            "absolute",
            lambda p, dt: _case_tolerance(p, dt, 2) * _gyro_ratio(p, 2),
            "as above, at the low spin's own $\\psi'$ and $\\Omega$",
        ),
        Quantity(
            "axial_inertia",
            "kg m^2",
            "MuJoCo's compiled $I_3$ of the wheel",
            "relative",
            8 * EPS,
            f"{BOUND} compiler arithmetic on a cylinder, a few float64 operations: "
            "$8 \\epsilon$ (measured exact)",
        ),
        *_drift_quantities(
            _gyro_energy_tolerance,
            _gyro_vertical_tolerance,
            "SAFETY x RK4's shrinking of the transverse momentum, $H_z$ losing "
            "$I_1 \\Omega \\sin^2\\theta\\, N (\\psi' h)^6/144$ (measured 0.897 of it at "
            "four points), plus round-off, a walk $4 \\epsilon \\sqrt{N}$ (measured 0.36 to "
            "2.0 $\\epsilon \\sqrt{N}$ over 1.4e3 to 2.8e6 steps); where the precession outruns "
            "$\\psi'$ RK4 shrinks it faster, at $x^6 = \\psi'^6 + (I_3/I_1) (1.2 "
            "|\\psi' \\Omega|^3 + 0.09 \\psi'^2 \\Omega^4)$ for $\\psi'^6$ (measured: "
            "margins 5.04 to 29 at 176 seeded runs, where RK4 moves $H_z$)",
            energy_reason=ENERGY_REASON
            + "; where the precession outruns $\\psi'$ at the rate $x$ of the vertical "
            "momentum's drift, plus round-off on E's largest term, the precession's energy, a "
            "random "
            "walk $4 \\epsilon \\sqrt{N}\\, E_{max}/(I_3 \\omega_3^2/2)$ (measured 0.33 "
            "to 0.73 of $\\epsilon \\sqrt{N}$ of it)",
            largest_rate=lambda p: max(_case_rate(p, case) for case in range(3)),
        ),
    )
    convergence = Convergence("precession_elevated", factors=COARSE_LADDER, expected_order=4.0)
    #: the report's sweep: where the approximation fails, down to near the least spin
    report_sweep = ("low_spin", 95.0, 400.0, 8)

    def check(self, p: GyroscopeParams) -> None:
        if p.wheel_thickness > 2 * p.wheel_radius:
            raise InputError(
                f"wheel_thickness = {p.wheel_thickness:g} m exceeds the wheel's "
                f"diameter {2 * p.wheel_radius:g} m: that is a drum, not a wheel"
            )
        if p.arm < p.wheel_thickness:
            raise InputError(
                f"arm = {p.arm:g} m must exceed wheel_thickness = "
                f"{p.wheel_thickness:g} m (the wheel would overlap the pivot)"
            )
        i1, i3 = _gyro_inertias(p)
        tilt = math.pi / 2 - p.elevation
        least = theory.minimum_spin_for_steady_precession(i1, i3, p.wheel_mass, p.g, p.arm, tilt)
        for name, spin in (("spin", p.spin), ("low_spin", p.low_spin)):
            if spin < least:
                raise InputError(
                    f"{name} = {spin:g} rad/s is too low for any steady precession at "
                    f"elevation = {p.elevation:g} rad: it needs (I3 w3)^2 >= "
                    f"4 I1 m g l sin(elevation), {name} >= {least:.6g} rad/s"
                )

    def edit(self, spec: mujoco.MjSpec, p: GyroscopeParams) -> None:
        spec.option.gravity = [0.0, 0.0, -p.g]
        wheel = spec.geom("wheel")
        wheel.size = [p.wheel_radius, p.wheel_thickness / 2, 0.0]
        wheel.pos = [0.0, 0.0, p.arm]
        wheel.mass = p.wheel_mass
        spec.geom("axle").fromto = [0.0, 0.0, 0.0, 0.0, 0.0, p.arm * 1.3]
        spec.geom("spin_marker").pos = [
            0.7 * p.wheel_radius,
            0.0,
            p.arm + p.wheel_thickness / 2 + 0.0006,
        ]

    #: the default step meets 1e-6 on the raised axle's precession rate (its estimate)
    accuracy = DEFAULT_ACCURACY

    def timestep(self, p: GyroscopeParams) -> float:
        # was W h = 0.1: an estimated 7.1e-6 at the defaults (I1/I3 = 8.5; measured 6.6e-6)
        return _gyro_timestep(p, DEFAULT_ACCURACY)

    def duration(self, p: GyroscopeParams) -> float:
        return p.periods * 2 * math.pi / min(abs(r) for r in _gyro_rates(p))

    def initial_states(self, data: mujoco.MjData, p: GyroscopeParams) -> Iterator[None]:
        for (tilt, spin), rate in zip(_gyro_cases(p), _gyro_rates(p), strict=True):
            _start(data, "pivot", tilt, 0.0, rate, spin)
            yield

    def measure(self, trajectories: list[Trajectory], p: GyroscopeParams) -> dict[str, float]:
        rates, drifts = [], []
        for traj, (_, spin) in zip(trajectories, _gyro_cases(p), strict=True):
            # read a block at a time (scan_top): the drifts the whole run's numbers, the
            # rate the same least-squares slope, 0 to 4.4e-16 relative from np.polyfit's
            body = model_top(traj, "gyro")
            scale = initial_momentum(traj, *body[:2])
            scan = scan_top(traj, body, 0.5 * body[1] * spin**2, scale, rate=True)
            rates.append(scan.precession_rate)
            drifts.append(scan.drifts)
        model = trajectories[0].model
        return {
            "precession_horizontal": rates[0],
            "precession_elevated": rates[1],
            "approximation_error": rates[1] / _gyro_approx(p, p.spin) - 1,
            "approximation_error_low_spin": rates[2] / _gyro_approx(p, p.low_spin) - 1,
            "axial_inertia": float(model.body("gyro").inertia[2]),
            **{key: max(d[key] for d in drifts) for key in drifts[0]},
        }

    def analytic_qpos(self, p: GyroscopeParams, t: np.ndarray) -> np.ndarray:
        """The first case's exact steady precession (horizontal axle) as the pivot's
        quaternion, (n, 4): Rz(Omega t) Rx(pi/2) Rz(w3 t)."""
        t = np.asarray(t, dtype=float)
        rate = _gyro_rates(p)[0]
        return theory.euler_quaternion(rate * t, math.pi / 2, p.spin * t)

    def predict(self, p: GyroscopeParams) -> dict[str, float]:
        rates = _gyro_rates(p)
        return {
            # the exact slow root at the simulated tilt, the float pi/2, whose cosine
            # 6.1e-17 moves it off m g l/(I3 w3) by I1 Omega cos(theta)/(I3 w3): 1e-17 at
            # the defaults (the same float), 4.1e-13 at spin 1 rad/s (elevation 0, every
            # step and length: it had read as the rate's error), 8.5e-11 at seed 7 [3]
            "precession_horizontal": rates[0],
            "precession_elevated": rates[1],
            "approximation_error": rates[1] / _gyro_approx(p, p.spin) - 1,
            "approximation_error_low_spin": rates[2] / _gyro_approx(p, p.low_spin) - 1,
            "axial_inertia": _gyro_inertias(p)[1],
            "energy_drift": 0.0,
            "vertical_momentum_drift": 0.0,
            "axial_momentum_drift": 0.0,
        }
