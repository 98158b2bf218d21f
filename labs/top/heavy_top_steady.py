"""Heavy top: steady precession (slow and fast roots) (Housner & Hudson 7.13): the declaration
of ``heavy_top_steady``; the family's shared helpers are in ``labs.top.common``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import top as theory
from labs.engine.errors import InputError
from labs.engine.system import COARSE_LADDER, Convergence, Quantity, System, register
from labs.engine.tolerance import (
    DEFAULT_ACCURACY,
    FLOOR,
    SAFETY,
    default_steps,
    rk4_energy_drift,
    rk4_phase_error,
    roundoff_over_run,
)
from labs.top.common import (
    _TOP_ELEMENTS,
    TopBody,
    _check_body,
    _drift_quantities,
    _edit_top,
    _i1,
    _momentum_scale,
    _start,
    _top_overlays,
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
class SteadyParams(TopBody):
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
        description="$\\theta$, the axis's tilt from the upward vertical",
    )
    root: float = state_param(
        0.0,
        unit="1",
        min=0.0,
        max=1.0,
        integer=True,
        description="which steady precession: 0 the slow root, 1 the fast",
    )
    periods: float = state_param(
        2.0,
        unit="1",
        min=0.5,
        max=20.0,
        description="precession periods simulated",
        run_length=True,
    )


def _steady_rate(p: SteadyParams) -> float:
    slow, fast = theory.steady_precession_rates(
        _i1(p), p.inertia_axial, p.mass, p.g, p.arm, p.tilt, p.spin
    )
    return fast if p.root == 1.0 else slow


def _body_rate(p: SteadyParams) -> float:
    """psi' = w3 - Omega cos(theta) [rad/s]: the rate at which the transverse w (and the
    gravity moment) turn in the body."""
    return abs(p.spin - _steady_rate(p) * math.cos(p.tilt))


def _steady_fastest(p: SteadyParams) -> float:
    """W = |psi'| [rad/s], the one rate RK4 sees in steady precession. The rotation itself
    is stepped exactly (the exponential map at each stage's w), so what carries RK4's
    error is the body-frame w and the gravity moment; in the nodal frame, which turns at
    Omega, both are fixed, and the body turns against it at psi' = w3 - Omega cos(theta):
    in the body they turn about the axis at psi' and nothing else. On the slow root psi'
    is within 2 % of the old W = |w3| + |Omega| (the defaults); on the fast root it is
    (I1 - I3) w3/I1 for a fast top, up to 3.3 times smaller: the old W made the precession
    rate's margin 284 and 198 at two fast roots (I1/I3 = 3.1 and 0.5); with psi' the
    error is 0.24 to 0.88 of the estimate on 6 fast roots, 0.65 to 0.95 on 4 slow ones."""
    return _body_rate(p)


def _steady_spin_rate(p: SteadyParams) -> float:
    """|w| = sqrt(w3^2 + (Omega sin theta)^2) [rad/s], constant in steady precession: the
    body-frame w is (0, Omega sin(theta), w3)."""
    return math.hypot(p.spin, _steady_rate(p) * math.sin(p.tilt))


def _axial_share(p: SteadyParams) -> float:
    """min(1, I3 |w|/|H|): the share of |H| the axial momentum's reading errs on
    (labs/top/common.py axial_tolerance)."""
    scale = _momentum_scale(_i1(p), p.inertia_axial, p.spin, p.tilt, _steady_rate(p), 0.0)
    return min(1.0, p.inertia_axial * _steady_spin_rate(p) / scale)


def _mixed_rate(p: SteadyParams, power: float) -> float:
    """W = (psi'^(4 - k) max(psi', |Omega|)^k)^(1/4) [rad/s], k = ``power``: psi' alone
    unless the precession outruns the body rate.

    Where |Omega| > psi' (the fast root of a nearly spherical top, I1 ~ I3: there
    psi' ~ (I1 - I3) w3/I1 and Omega/psi' ~ I3/((I1 - I3) cos theta)) RK4's errors carry
    both rates: measured at 36 fast roots (I1/I3 0.52 .. 3, tilts 0.1 .. 1.3, spins 4.3
    and 30 rad/s, Omega/psi' up to 187), the precession rate's error was
    0.004 .. 0.73 of (I1/I3)(psi' h)^2 (Omega h)^2/120 (k = 2) and the tilt's
    0.022 .. 1.6 of (I1/I3)(psi' h)^1.5 (Omega h)^2.5/(120 cos^2 theta) (k = 2.5, the
    exponent fitted: at k = 3 the spread was 0.015 .. 0.33, at k = 2 0.03 .. 13.6), where over
    (psi' h)^4 they were up to 2.0e4 and 2.4e5 (Omega/psi' = 187): at I1/I3 = 1.164,
    Omega/psi' = 5.9 the tilt read 1.29e-8 against a tolerance of 8.7e-9; both fall as
    h^4 (1.29e-8, 8.0e-10, 5.0e-11 at h, h/2, h/4). Both are at most (Omega h)^4, the
    estimate the default step is chosen for, so the step is unchanged. The energy's and
    H_z's drifts (falling as h^5) carry (psi' h)^3 (Omega h)^3 for (psi' h)^6 on such
    tops (0.0025 .. 0.93 of that, up to 5.1e6 over (psi' h)^6). Where psi' >= |Omega|
    (the defaults, every slow root sampled) nothing changes. The precession rate now takes
    k = 2 with gravity's term, :func:`_outrun_rate`, the drifts psi' with gravity's terms
    (:func:`_drift_rate`: free of gravity they read N (psi' h)^6); the tilt's fast
    root took k = 2.5 from here (FAST_ROOT_TILT_FACTOR), and takes RK4's free coning now
    (:func:`_coning_tilt`, derived): nothing asks k = 2.5 any more; the fit is kept as the
    record of the rate's k = 2."""
    body = _steady_fastest(p)
    precession = abs(_steady_rate(p))
    if precession <= body:
        return body
    return (body ** (4 - power) * precession**power) ** 0.25


def _gravity_share(p: SteadyParams) -> float:
    """g = m g l / |I3 w3 Omega| [1], capped at 1: gravity's share of the gyroscopic moment
    I3 w3 Omega sin(theta) in the balance I1 cos(theta) Omega^2 + m g l = I3 w3 Omega. It is
    1/2 where the roots merge (the least spin), tends to 0 on the fast root of a fast top
    (the torque-free coning, Omega = I3 w3/(I1 cos theta)) and to 1 on its slow root."""
    return min(1.0, p.mass * p.g * p.arm / abs(p.inertia_axial * p.spin * _steady_rate(p)))


def _outrun_rate(p: SteadyParams) -> float:
    """W = (psi'^2 Omega^2 + g psi' Omega^2 (|Omega| - psi'))^(1/4) [rad/s] where
    |Omega| > psi' (psi' alone elsewhere), g = :func:`_gravity_share`: the rate of the
    precession rate's RK4 estimate (the drifts take its gravity term, :func:`_drift_rate`).
    Continuous at |Omega| = psi', and at
    most max(psi', |Omega|), the rate the step is chosen at.

    The first term is :func:`_mixed_rate` at k = 2, fitted on fast roots far from the least
    spin (g < 0.2); the second carries the gravity moment, which turns in the body at psi'
    but whose balance is reached through the precession at Omega: where the roots merge
    (g = 1/2) the errors did not fall as psi'^2 as psi' -> 0 but as psi'. Measured at 400
    steady tops (tests/sampling.py draws, and oblate and prolate bodies at 1.001, 1.3 and
    4 times the least spin, either root, I3/I1 0.05 to 1.94): the oblate tops with
    |Omega| > psi' near the least spin had read 3.6 to 7.1 times the k = 2 estimate
    (I3/I1 = 1.73, psi'/Omega = 0.05, both roots; their H_z and E drifts 3.7 times their
    tolerances), and at I3/I1 = 1.94, psi'/Omega = 0.003 to 0.008, the drifts 53 to 240
    times; with the g term none fails (the least margins 1.19 on the rate, with
    :func:`_rate_response`, and 2.95 on the drifts)."""
    body = _steady_fastest(p)
    precession = abs(_steady_rate(p))
    if precession <= body:
        return body
    gravity = _gravity_share(p) * body * precession**2 * (precession - body)
    return (body**2 * precession**2 + gravity) ** 0.25


#: the drifts' weak-gravity term over g psi' Omega^4 (|Omega| - psi') |cos(theta)| h^6
#: (:func:`_drift_rate`): measured at 18 fast roots of nearly spherical tops (I1/I3 0.96
#: to 1.24, g = 0.0011 to 0.066, psi'/Omega = 0.0013 to 0.27, tilts 0.08 to 1.5) as
#: 0.091 to 0.12 for E and for H_z alike (both over the same transverse estimate), flat in
#: g, psi'/Omega and the tilt, and falling as h^5 (0.093, 0.097 at h, h/2)
WEAK_GRAVITY_DRIFT = 0.1


def _drift_rate(p: SteadyParams) -> float:
    """W [rad/s] of the energy's and H_z's drifts, N (W h)^6 of the transverse estimates:
    W^6 = (psi'^4 + g psi' Omega^2 (|Omega| - psi'))^(3/2) + WEAK_GRAVITY_DRIFT g psi'
    Omega^4 (|Omega| - psi') |cos(theta)| where |Omega| > psi' (psi' alone elsewhere),
    g = :func:`_gravity_share`.

    Without gravity the steady state is the free body's coning: Euler's equations are
    linear in the transverse w, which turns in the body at psi' alone, and RK4 shrinks it
    by (psi' h)^6/144 a step whatever Omega is; the drifts' only other rates come with the
    gravity moment. The first term is :func:`_outrun_rate`'s W^4 with psi'^4 for its
    psi'^2 Omega^2 (which the rate keeps): at two fast roots with g ~ 1e-7 (I3/I1 = 1.28
    and 1.76, psi'/Omega = 0.20 and 0.41) E and H_z read 1.00 of N (psi' h)^6 alike, where
    (psi'^2 Omega^2)^(3/2) had held them 625 and 71 times (Omega^3/psi'^3 x SAFETY);
    both fall as h^5. The gravity moment's psi' Omega^3 term near the least spin
    (g = 1/2, :func:`_outrun_rate`) is kept. On the fast root of a nearly spherical top
    with weak gravity (g << psi'/Omega << 1) the drifts fall as h^5 but as
    g psi' Omega^5 cos(theta), the second term: there g Omega^5 cos(theta) = (1 - g)
    Omega^3 m g l/I1 (the balance I1 cos(theta) Omega^2 = I3 w3 Omega - m g l), the
    gravity moment's rate m g l/I1 against the precession's Omega^3 and the body's psi'.
    At I3/I1 = 1.02, tilt 0.2, g = 0.016, psi'/Omega = 0.0041 the energy read 0.93 of
    this term (4.80e-12; 8.2 times the old rate's W^6). Measured at 12 fast roots with
    |Omega| > psi' (g 1e-7 to 0.5, psi'/Omega 0.004 to 0.7, I3/I1 0.59 to 1.76: the
    accepted_points seeds 7 and 8, nearly spherical and near-least-spin tops) the energy's
    margins are 5.0 to 16 (median 6.5; were 6.1 to 810, median 27), H_z's alike: the
    largest, 16, at g = 0.073, psi'/Omega = 0.25, where the two terms over-cover together."""
    body = _steady_fastest(p)
    precession = abs(_steady_rate(p))
    if precession <= body:
        return body
    share = _gravity_share(p)
    gravity = share * body * precession**2 * (precession - body)
    weak = share * body * precession**4 * (precession - body) * abs(math.cos(p.tilt))
    return ((body**4 + gravity) ** 1.5 + WEAK_GRAVITY_DRIFT * weak) ** (1 / 6)


def _nutation_frequency(p: SteadyParams) -> float:
    """w_n [rad/s], the nutation about this steady precession
    (:func:`analytic.top.steady_nutation_frequency`)."""
    return theory.steady_nutation_frequency(
        _i1(p), p.inertia_axial, p.tilt, p.spin, _steady_rate(p)
    )


def _tilt_response(p: SteadyParams) -> float:
    """a |Omega| sin(theta) / w_n^2 [rad], a = I3 w3/I1: the tilt a relative error of the
    balance of moments moves the steady state by.

    RK4's modified equations leave a residual of relative size e (the rate estimate) on
    theta'', whose largest term is the gyroscopic a Omega sin(theta) (rad/s^2); the
    numerical steady state's tilt sits e a Omega sin(theta)/w_n^2 from the exact one, and a
    top started on the exact one nutates about it at w_n: |theta - theta0| reaches twice
    that. Where the roots merge w_n falls to Omega sin(theta) while the step follows
    max(psi', Omega): at a prolate top near the least spin (I3/I1 = 0.31, tilt 0.108,
    w_n/psi' = 0.025) the tilt read 13.9 times its old estimate; its theta(t) - theta0 was
    -6.73e-6 + 7.02e-6 cos(w_n t) rad (fit residual 3.0e-7), both 15.2 times smaller at
    h/2 (h^4). On a fast top it is small (the defaults: 0.031; the nutation excited at the
    start, the old estimate, is what the tilt reads there)."""
    a = p.inertia_axial * p.spin / _i1(p)
    return abs(a * _steady_rate(p)) * math.sin(p.tilt) / _nutation_frequency(p) ** 2


def _rate_response(p: SteadyParams) -> float:
    """K = a |a - 2 Omega cos(theta)| / w_n^2 [1]: the precession rate's relative error per
    unit relative error of the balance, through the tilt.

    At fixed p_phi, phi' = (p_phi - I3 w3 cos(theta))/(I1 sin^2(theta)) moves by
    (a - 2 Omega cos(theta))/sin(theta) per radian of tilt; the tilt's mean offset is
    e a Omega sin(theta)/w_n^2 (:func:`_tilt_response`), so Omega moves by e K relative.
    K -> 1 on the slow root of a fast top (w_n -> a), where the measured constant of the
    rate estimate already holds both routes; it grows where w_n is small against a and
    a - 2 Omega cos(theta) = sqrt(D)/I1 is not (near the least spin at small tilts: 9.8 at
    the prolate top of :func:`_tilt_response`, whose rate read 10.2 times its estimate,
    1.07 times K x it, 2.1 times K/2 x it); where the roots merge exactly it falls to 0
    with sqrt(D): the rate's sensitivity to the tilt, (dOmega/dtheta at fixed w3) ~
    1/sqrt(D), is not what the run sees (at fixed p_phi the top does not follow the
    steady family), and the measured errors did not grow as D -> 0 (D/(I3 w3)^2 from
    2e-4 to 2e-6 at eight oblate tops: within 12 %)."""
    a = p.inertia_axial * p.spin / _i1(p)
    offset = a - 2 * _steady_rate(p) * math.cos(p.tilt)
    return a * abs(offset) / _nutation_frequency(p) ** 2


def _rate_estimate(p: SteadyParams, dt: float) -> float:
    """max(1, I1/I3) (W h)^4/120, W = :func:`_outrun_rate` [1]: the precession rate's RK4
    error, and the relative residual of the balance of moments, estimated (no SAFETY;
    :func:`labs.top.common.rk4_rate_tolerance`'s model)."""
    return max(1.0, _i1(p) / p.inertia_axial) * rk4_phase_error(_outrun_rate(p), dt)


def _kept_drift_share(p: SteadyParams) -> float:
    """(Omega sin(theta)/w_n)^2 [1]: the share of H_z's drift the precession rate keeps.

    At fixed tilt phi' = (p_phi - I3 w3 cos(theta))/(I1 sin^2(theta)) moves by
    dp_phi/(I1 sin^2(theta)); but the tilt follows the balance quasi-statically
    (w_n above the drift's rate), dtheta = (2 Omega cos(theta) - a) dp_phi/(sin(theta)
    I1 w_n^2), and through it phi' moves by (a - 2 Omega cos(theta))/sin(theta) dtheta:
    the sum is dp_phi/(I1 sin^2(theta)) (1 - (a - 2 Omega cos(theta))^2/w_n^2), and
    w_n^2 = (a - 2 Omega cos(theta))^2 + Omega^2 sin^2(theta)
    (:func:`analytic.top.steady_nutation_frequency`). It tends to 0 on a fast top (the
    defaults: 7.9e-4; the fixed-tilt route had read 5.6e-6 there, 7.2 times the rate's
    error, cancelled by the tilt's 5.4e-6) and to 1 where the roots merge (w_n =
    Omega sin(theta))."""
    return (_steady_rate(p) * math.sin(p.tilt) / _nutation_frequency(p)) ** 2


def _kept_drift(p: SteadyParams, dt: float) -> float:
    """:func:`_kept_drift_share` x N (W h)^6/288 [1], W = :func:`_drift_rate`: the
    precession rate's relative error from H_z's drift. The transverse momentum I1 Omega
    sin(theta), whose vertical part is p_phi's I1 Omega sin^2(theta), shrinks by
    N (W h)^6/144 over the run (:func:`labs.top.common.transverse_momentum_drift`); the
    rate read by the least-squares slope of phi(t) sees its mean, half of it, and
    dp_phi/(I1 sin^2(theta) Omega) is that fraction itself. Measured at 15 slow roots
    (3 bodies, 1.001 to 3 times the least spin, share 1e-5 to 0.96) as 0.67 to 0.93 of
    this (the rate's error less its balance route, each read from the run's mean tilt
    and H_z); at the slender top 1.001 times its least spin (share 0.96) 4.24e-6 of the
    rate's 5.29e-6, where the tolerance had been 5.00e-6."""
    return _kept_drift_share(p) * rk4_energy_drift(_drift_rate(p), dt, default_steps(p, dt)) / 4


def _steady_tolerance(p: SteadyParams, dt: float) -> float:
    """SAFETY (max(1, K) x :func:`_rate_estimate` + :func:`_kept_drift`) + FLOOR,
    K = :func:`_rate_response`.

    K is the derived response through the tilt: the rate's error less its drift route
    (:func:`_kept_drift`) read 0.65 to 1.23 of K x the estimate at 15 slow roots with K
    from 0.85 to 9.6 (3 bodies from 1.001 to 3 times the least spin; 0.99 at K = 9.6,
    0.71 at the defaults' K = 1.097), each falling as h^4; over K/2 x the estimate it
    read up to 2.0 (K = 9.6). Where K < 1 (the slender top near its least spin, 0.85)
    the estimate's own constant holds it (1.05 of the estimate). The default tolerance
    is 5 x 1.097 x the estimate + the drift's 6.6e-9: 5.52e-6, was 5.00e-6 (on the fast
    root K = 0.80, the drift 6.6e-8: 5.33e-6); the default step still meets the lab's
    accuracy on the estimate alone, the balance's relative residual, which K multiplies.
    """
    response = max(1.0, _rate_response(p))
    return SAFETY * (response * _rate_estimate(p, dt) + _kept_drift(p, dt)) + FLOOR


#: the fast root's tilt deviation, beside the steady state's offset, over its estimate
#: (I1/I3)(psi' h)^4/120 where psi' >= |Omega| (where |Omega| > psi' the start term is
#: :func:`_coning_tilt`, derived): measured with the slender fast roots among 264 fast roots
#: (tilts 0.07 to 1.51, I1/I3 0.5 to 1600), at most 3.6 times the error with the offset;
#: slender fast roots (psi' > Omega) read the offset alone (1.01 to 1.2 of it)
FAST_ROOT_TILT_FACTOR = 2.0

#: RK4's Butcher tableau (a_ij, b_j), as MuJoCo steps a ball joint with it (:func:`_coning_tilt`)
_RK4_STAGES = ((), (0.5,), (0.0, 0.5), (0.0, 0.0, 1.0))
_RK4_WEIGHTS = (1 / 6, 1 / 3, 1 / 3, 1 / 6)


def _rotation(vector: np.ndarray) -> np.ndarray:
    """exp([v]x), the rotation by |v| rad about v (Rodrigues), 3x3."""
    angle = float(np.linalg.norm(vector))
    cross = np.array(
        [[0.0, -vector[2], vector[1]], [vector[2], 0.0, -vector[0]], [-vector[1], vector[0], 0.0]]
    )
    if angle == 0.0:
        return np.eye(3)
    return (
        np.eye(3)
        + math.sin(angle) / angle * cross
        + (1 - math.cos(angle)) / angle**2 * cross @ cross
    )


def _coning_step(p: SteadyParams, dt: float) -> tuple[np.ndarray, float]:
    """One RK4 step of the torque-free coning from the steady state, in the body frame at
    t = 0 (the nodal frame): (the step's rotation exp(u) Rz(-alpha), alpha) where u is the
    orientation's Lie-algebra increment and alpha the angle RK4 turns the transverse w by.

    Body-frame w0 = (0, Omega sin(theta), w3), and free of gravity Euler's equations turn
    the transverse w at -psi' about the axis: w' = -psi' e3 x w, stepped by RK4. MuJoCo
    (4.1) steps a ball joint's orientation as a Runge-Kutta-Munthe-Kaas method: the stages
    at q0 exp(u_i), u_i = h sum_j a_ij k_j, k_j = dexp^-1(u_j) w_j = w_j + u_j x w_j/2 +
    u_j x (u_j x w_j)/12; one step of the top of 7-37 (accepted_points seed 7) read this to
    1.4e-12 of the quaternion, whose step error is 9.4e-10 (exp(h mean w) alone misses
    it by 3.3e-6: a global h^2)."""
    rate = _steady_rate(p)
    body = p.spin - rate * math.cos(p.tilt)
    w0 = np.array([0.0, rate * math.sin(p.tilt), p.spin])

    def turn(w: np.ndarray) -> np.ndarray:
        return -body * np.array([-w[1], w[0], 0.0])

    velocities, increments = [w0], [w0]
    for row in _RK4_STAGES[1:]:
        velocities.append(w0 + dt * sum(a * turn(velocities[j]) for j, a in enumerate(row)))
        u = dt * sum(a * increments[j] for j, a in enumerate(row))
        w = velocities[-1]
        increments.append(w + np.cross(u, w) / 2 + np.cross(u, np.cross(u, w)) / 12)
    u = dt * sum(b * k for b, k in zip(_RK4_WEIGHTS, increments, strict=True))
    w1 = w0 + dt * sum(b * turn(v) for b, v in zip(_RK4_WEIGHTS, velocities, strict=True))
    alpha = math.atan2(w1[0], w1[1])
    return _rotation(u) @ _rotation(np.array([0.0, 0.0, -alpha])), alpha


def _coning_tilt(p: SteadyParams, dt: float) -> float:
    """max |theta - theta0| [rad] of RK4's torque-free coning started on the exact one: the
    nutation the start state excites.

    The stepping is equivariant (rotations about the vertical, and about the body axis, in
    which w_n = Rz(-n alpha) w0), so n steps are R0 M^n Rz(n alpha), M the step's rotation
    of :func:`_coning_step`: the axis R0 M^n e3 cones about M's axis m, which stands beta from
    the vertical h = (0, sin(theta), cos(theta)) (the numerical H) at a cone angle c from
    e3, and the tilt ranges over [|c - beta|, c + beta] (the exact m is h, c = theta0).
    Gravity free (g = m g l/|I3 w3 Omega| < 0.006: the free coning) it reads 0.97 to 1.001
    of the tilt at 7 fast roots with |Omega| > psi' (accepted_points seeds 7 and 8 and
    the nearly spherical tops of tests/test_top.py, psi'/Omega 0.004 to 0.7); with gravity
    its share falls (0.91 at g = 0.016, 0.82 at 0.13, 0.57 at 0.073, 0.08 at 0.48 near the
    least spin, where the offset of :func:`_tilt_response` holds the tilt); each falls as
    h^4 (16.0 at h/2)."""
    step, _ = _coning_step(p, dt)
    skew = np.array([step[2, 1] - step[1, 2], step[0, 2] - step[2, 0], step[1, 0] - step[0, 1]])
    axis = skew / np.linalg.norm(skew)
    vertical = np.array([0.0, math.sin(p.tilt), math.cos(p.tilt)])
    cone = math.atan2(math.hypot(axis[0], axis[1]), axis[2])
    beta = math.atan2(float(np.linalg.norm(np.cross(axis, vertical))), float(axis @ vertical))
    return max(abs(cone + beta - p.tilt), abs(abs(cone - beta) - p.tilt))


def _tilt_tolerance(p: SteadyParams, dt: float) -> float:
    """SAFETY x (the nutation excited at the start + the steady state's offset, twice
    :func:`_tilt_response` x :func:`_rate_estimate`) + FLOOR.

    The first is the rate estimate (slow root), FAST_ROOT_TILT_FACTOR times
    (I1/I3)(psi' h)^4/120 (a fast root with psi' >= |Omega|): a relative error of the
    balance of moments turns into a nutation of about that many radians (0.3 of the rate
    estimate on the slow root: a bound the constant is measured for, not derived); and
    where |Omega| > psi' :func:`_coning_tilt`, derived: RK4's own free coning, against
    the fitted FAST_ROOT_TILT_FACTOR (I1/I3)(psi' h)^1.5 (Omega h)^2.5/120 it replaces,
    with which the whole tolerance held the tilt 129, 384 and 57 times its error
    (accepted_points seed 7 [37], seed 8 [33], tests/test_top.py's nearly spherical top;
    now 24, 36 and 7.2, the rest the offset's). The second is the quasi-static response
    of the nutation, which dominates where w_n is slow: with it the tilt read at most 4.2
    times this estimate at 400 steady tops (13.9 without), and on slender fast roots it is
    the whole deviation."""
    if p.root != 1.0:
        started = _rate_estimate(p, dt)
    elif abs(_steady_rate(p)) > _steady_fastest(p):
        started = _coning_tilt(p, dt)
    else:
        started = max(1.0, _i1(p) / p.inertia_axial) * rk4_phase_error(_steady_fastest(p), dt)
        started *= FAST_ROOT_TILT_FACTOR
    offset = 2 * _tilt_response(p) * _rate_estimate(p, dt)
    return SAFETY * (started + offset) + FLOOR


def _steady_timestep(p: SteadyParams, accuracy: float) -> float:
    """The step whose estimated precession-rate error, the rate tolerance without SAFETY,
    max(1, I1/I3) (W h)^4/120, equals ``accuracy``: h = (120 acc / max(1, I1/I3))^(1/4) / W,
    W = |psi'|, and at most that at W = |Omega|."""
    ratio = max(1.0, _i1(p) / p.inertia_axial)
    # W h as at the rate psi' and at the precession Omega: where Omega >> psi' (a fast
    # root near the horizontal, or with I1 ~ I3) the stages' body-frame w, averaged over a
    # step in which the body turns by Omega h, no longer commute: at Omega h = 1 rad
    # (tilt 1.55 on the fast root) the energy erred 13x its psi' estimate
    rate = max(_steady_fastest(p), abs(_steady_rate(p)))
    return (120 * accuracy / ratio) ** 0.25 / rate


def _steady_energy_tolerance(p: SteadyParams, dt: float) -> float:
    """SAFETY x :func:`transverse_energy_drift` of the steady precession, plus round-off
    4 eps N on E's largest term:
    w_perp = Omega sin(theta) (constant in the nodal frame) turns in the body at
    psi' = w3 - Omega cos(theta); where |Omega| > psi' at :func:`_drift_rate`."""
    rate = _steady_rate(p)
    transverse = 0.5 * _i1(p) * (rate * math.sin(p.tilt)) ** 2
    spin_energy = 0.5 * p.inertia_axial * p.spin**2
    estimate = transverse_energy_drift(
        transverse, spin_energy, _drift_rate(p), dt, default_steps(p, dt)
    )
    # round-off on E's largest term: the precession's T_perp can be 1e3 times the spin's
    # energy (the fast root near the horizontal: measured 3.5e-11 of I3 w3^2/2 there)
    largest = max(spin_energy, transverse + 2 * p.mass * p.g * p.arm) / spin_energy
    return SAFETY * estimate + roundoff_over_run(p, dt, largest)


def _steady_vertical_tolerance(p: SteadyParams, dt: float) -> float:
    """SAFETY x :func:`transverse_momentum_drift` of the steady precession, plus round-off
    4 eps N: the transverse momentum I1 Omega sin(theta) has the vertical part
    I1 Omega sin^2(theta), and it shrinks at RK4's amplitude rate at psi' (at
    :func:`_drift_rate` where |Omega| > psi')."""
    rate = _steady_rate(p)
    i1 = _i1(p)
    scale = _momentum_scale(i1, p.inertia_axial, p.spin, p.tilt, rate, 0.0)
    estimate = transverse_momentum_drift(
        i1 * rate * math.sin(p.tilt) ** 2, scale, _drift_rate(p), dt, default_steps(p, dt)
    )
    return SAFETY * estimate + energy_roundoff(p, dt)


@register
class HeavyTopSteady(System):
    name = "heavy_top_steady"
    title = "Heavy top: steady precession (slow and fast roots)"
    section = "7.13"
    tags = ("rigid body", "core", "conservative", "top")
    model_file = "top/top.xml"
    Params = SteadyParams
    named_elements = _TOP_ELEMENTS
    overlays = _top_overlays(ghost=True)
    notes = (
        "$\\theta$ stays constant when "
        "$I_1 \\cos\\theta\\, \\Omega^2 - I_3 \\omega_3 \\Omega + m g l = 0$ ($I_1$ about the "
        "tip): a slow root near the gyroscopic $m g l/(I_3 \\omega_3)$ and a fast one near "
        "$I_3 \\omega_3/(I_1 \\cos\\theta)$; none when "
        "$(I_3 \\omega_3)^2 < 4 I_1 m g l \\cos\\theta$ "
        "(refused). Started exactly on a root the simulated top keeps its tilt and "
        "precesses at that rate. Only RK4 is accurate here; the precession-rate error "
        "falls as $h^4$ in the convergence study: about $0.7 (I_1/I_3) (W h)^4/120$ on the "
        "slow root, $W = |\\psi'|$, $\\psi' = \\omega_3 - \\Omega \\cos\\theta$ "
        "the rate at which $\\omega$ turns in the body, the estimate the tolerance uses with "
        "a safety factor of 5 and the default step meets at $10^{-6}$; it grows with "
        "$I_1/I_3$ (up to $1.4 (I_1/I_3) (W h)^4/120$ measured)."
    )
    quantities = (
        Quantity(
            "precession_rate",
            "rad/s",
            "mean $\\varphi'$ of the axis (framezaxis)",
            "relative",
            lambda p, dt: _steady_tolerance(p, dt),
            "RK4 rate error $5 [\\max(1, K) \\max(1, I_1/I_3) (W h)^4/120 + "
            "(\\Omega \\sin\\theta/\\omega_n)^2 N (W h)^6/288]$, "
            "$W = |\\psi'|$, $\\psi' = \\omega_3 - \\Omega \\cos\\theta$ the body "
            "rate (the $I_1/I_3$ growth measured, see rk4_rate_tolerance); where "
            "$|\\Omega| > \\psi'$ "
            "$W^4 = \\psi'^2 \\Omega^2 + g \\psi' \\Omega^2 (|\\Omega| - \\psi')$, "
            "$g = m g l/|I_3 \\omega_3 \\Omega|$ gravity's share of the balance (1/2 "
            "where the roots merge); $K = a |a - 2 \\Omega \\cos\\theta| / \\omega_n^2$, "
            "$a = I_3 \\omega_3/I_1$, the rate's response through the tilt at fixed "
            "$p_\\varphi$, $\\omega_n$ the nutation about the steady state (at 400 "
            "steady tops, near the least spin too: at most 4.2 of the estimate); the "
            "second term is $H_z$'s drift, the share the rate keeps where the tilt "
            "follows $p_\\varphi$ (0 on a fast top, 1 where the roots merge)",
        ),
        Quantity(
            "tilt_deviation",
            "rad",
            "$\\max |\\theta - \\theta_0|$ over the run",
            "absolute",
            _tilt_tolerance,
            "the rate estimate: a relative error of the balance of moments turns into "
            "a nutation of about that many radians; on the fast root twice it (the root's "
            "measured constant, up to 3.6 of the whole estimate at 264 fast roots); where "
            "$|\\Omega| > \\psi'$ the tilt RK4's own torque-free coning reaches, derived "
            "from its step (0.97 to 1.001 of the tilt where gravity's share is < 0.006); "
            "plus twice the steady state's offset, "
            "$a |\\Omega| \\sin\\theta / \\omega_n^2$ times the rate estimate, large "
            "where the nutation $\\omega_n$ is slow (near the least spin: at most 4.2 of "
            "the whole estimate at 400 steady tops)",
        ),
        *_drift_quantities(
            _steady_energy_tolerance,
            _steady_vertical_tolerance,
            "RK4 shrinks the transverse $\\omega_\\perp = \\Omega \\sin\\theta$, turning in "
            "the body at $\\psi'$, by $(\\psi' h)^6/144$ a step: $H_z$ loses "
            "$5\\, I_1 \\Omega \\sin^2\\theta\\, N (\\psi' h)^6/144$ of its $|H|$, plus "
            "round-off $4 \\epsilon N$ (measured 0.7 to 1.03 of the estimate); where "
            "$|\\Omega| > \\psi'$ $W^6 = (\\psi'^4 + g \\psi' \\Omega^2 "
            "(|\\Omega| - \\psi'))^{3/2}$, the free coning's $\\psi'$ and gravity's "
            "term of the rate's $W$ (margins 5.0 to 16 at 12 such tops), plus "
            "$0.1\\, g \\psi' \\Omega^4 (|\\Omega| - \\psi') |\\cos\\theta|$ "
            "for weak gravity (measured 0.09 to 0.12 of it at 18 nearly spherical fast roots)",
            largest_rate=_steady_spin_rate,
            reading_share=_axial_share,
        ),
    )
    convergence = Convergence("precession_rate", factors=COARSE_LADDER, expected_order=4.0)
    #: the report's sweep: the slow root from a nearly upright to a hanging top
    report_sweep = ("tilt", 0.2, 2.8, 8)

    def check(self, p: SteadyParams) -> None:
        _check_body(p)
        if p.root not in (0.0, 1.0):
            raise InputError(f"root = {p.root:g}: choose 0 (slow precession) or 1 (fast)")
        i1 = _i1(p)
        try:
            theory.steady_precession_rates(i1, p.inertia_axial, p.mass, p.g, p.arm, p.tilt, p.spin)
        except ValueError:
            least = theory.minimum_spin_for_steady_precession(
                i1, p.inertia_axial, p.mass, p.g, p.arm, p.tilt
            )
            raise InputError(
                f"spin = {p.spin:g} rad/s is too low for any steady precession at tilt = "
                f"{p.tilt:g} rad: it needs (I3 w3)^2 >= 4 I1 m g l cos(theta), "
                f"spin >= {least:.6g} rad/s"
            ) from None
        if p.root == 1.0 and math.cos(p.tilt) <= 0.0:
            raise InputError(
                f"tilt = {p.tilt:g} rad is at or below the horizontal: the fast "
                "root is infinite there or retrograde below; use root = 0"
            )

    def edit(self, spec: mujoco.MjSpec, p: SteadyParams) -> None:
        _edit_top(spec, p)

    #: the default step meets 1e-6 on the precession rate (its estimate, no safety factor)
    accuracy = DEFAULT_ACCURACY

    def timestep(self, p: SteadyParams) -> float:
        # was W h = 0.1 whatever I1/I3: an estimated 2.1e-6 at the defaults (measured
        # 1.4e-6), up to 2e-5 on a slender top
        return _steady_timestep(p, DEFAULT_ACCURACY)

    def duration(self, p: SteadyParams) -> float:
        return p.periods * 2 * math.pi / abs(_steady_rate(p))

    def initial_states(self, data: mujoco.MjData, p: SteadyParams) -> Iterator[None]:
        _start(data, "tip", p.tilt, 0.0, _steady_rate(p), p.spin)
        yield

    def measure(self, trajectories: list[Trajectory], p: SteadyParams) -> dict[str, float]:
        # one pass over the record a block at a time (scan_top): the tilt's and the
        # invariants' extremes the whole run's numbers, the precession rate the same
        # least-squares slope accumulated block by block (0 to 4.4e-16 relative from
        # np.polyfit's over every sample; tests/test_memory.py)
        traj = trajectories[0]
        body = model_top(traj)
        scale = initial_momentum(traj, body[0], body[1])
        scan = scan_top(
            traj, body, 0.5 * p.inertia_axial * p.spin**2, scale, tilt=p.tilt, rate=True
        )
        return {
            "precession_rate": scan.precession_rate,
            "tilt_deviation": scan.tilt_deviation,
            **scan.drifts,
        }

    def analytic_qpos(self, p: SteadyParams, t: np.ndarray) -> np.ndarray:
        """The exact steady precession as the tip's quaternion, (n, 4):
        Rz(Omega t) Rx(theta) Rz(psi' t), psi' = w3 - Omega cos(theta)."""
        rate = _steady_rate(p)
        t = np.asarray(t, dtype=float)
        return theory.euler_quaternion(rate * t, p.tilt, (p.spin - rate * math.cos(p.tilt)) * t)

    def predict(self, p: SteadyParams) -> dict[str, float]:
        return {
            "precession_rate": _steady_rate(p),
            "tilt_deviation": 0.0,
            "energy_drift": 0.0,
            "vertical_momentum_drift": 0.0,
            "axial_momentum_drift": 0.0,
        }
