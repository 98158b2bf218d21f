"""Beads pulled inward on a freely spinning rod (6.4): the spin-up that keeps H.

Tiers: analytic (the innermost radius and the in-and-out period against a scipy DOP853
integration of the radial equation, energy and H at the turning point); instantaneous
(MuJoCo's moment of momentum at release is the book's (I_rod + 2 m r0^2) w0); simulation
(several points within their derived tolerances; a torque on the rod breaks H; RK4's
order on the fastest spin); refusals.
"""

from __future__ import annotations

import math
import warnings

import mpmath
import mujoco
import numpy as np
import pytest
from sampling import corner_points, one_at_a_time, random_points
from scipy import integrate

from analytic import masses_on_spinning_rod as theory
from labs.catalog import registry
from labs.engine import compare
from labs.engine.build import build_model
from labs.engine.errors import InputError
from labs.engine.tolerance import rk4_timestep
from labs.particle_systems import masses_on_spinning_rod as lab

SYSTEM = registry().get("masses_on_spinning_rod")
DEFAULTS = (0.02, 0.5, 20.0, 0.05, 0.5, 2.0)


def _integrated(args):
    """(innermost radius, in-and-out period) from DOP853 on m r'' = m w^2 r - k (r - r_s),
    w = H/(I_rod + 2 m r^2)."""
    rod, m, k, rs, r0, w0 = args
    h = theory.angular_momentum(rod, m, r0, w0)

    def rhs(t, y):
        w = h / theory.moment_of_inertia(rod, m, y[0])
        return [y[1], w * w * y[0] - k / m * (y[0] - rs)]

    def turning(t, y):
        return y[1]

    turning.direction = 1  # the radial speed turns from inward to outward: innermost
    solution = integrate.solve_ivp(
        rhs, (0, 20), [r0, 0.0], method="DOP853", rtol=1e-12, atol=1e-14, events=turning
    )
    times, states = solution.t_events[0], solution.y_events[0]
    return states[0, 0], float(np.mean(np.diff(times)))


@pytest.mark.parametrize(
    "args", [DEFAULTS, (0.005, 0.5, 5.0, 0.05, 0.5, 1.0), (0.02, 0.5, 20.0, 0.2, 0.5, 3.0)]
)
def test_innermost_radius_and_period_against_the_radial_equation(args):
    inner, period = _integrated(args)
    assert theory.innermost_radius(*args) == pytest.approx(inner, rel=1e-9)
    assert theory.radial_period(*args) == pytest.approx(period, rel=1e-9)


def _accepted(points):
    """The closed forms' arguments at the points of ``points`` the lab's check accepts."""
    accepted = []
    for values in points:
        try:
            accepted.append(lab._args(SYSTEM.params(values)))
        except InputError:
            continue
    return accepted


def _period_50_digits(args, guess):
    """T_r from mpmath at 50 digits on the unfactored integrand, d sin(u)/r' with
    r = c - d cos(u) and r' = sqrt((E - H^2/(2 I) - k (r - r_s)^2)/m), and r_min by
    mpmath's root of that radial energy from ``guess``: nothing of the float closed
    form's factorization. Gauss-Legendre nodes come no nearer the turning points than
    about 1e-6 rad, where the radial energy's cancellation leaves some 38 of the 50
    digits."""
    mpmath.mp.dps = 50
    rod, m, k, rs, r0, w0 = (mpmath.mpf(x) for x in args)

    def inertia(r):
        return rod + 2 * m * r**2

    h = inertia(r0) * w0
    e = inertia(r0) * w0**2 / 2 + k * (r0 - rs) ** 2

    def radial(r):
        return e - h**2 / (2 * inertia(r)) - k * (r - rs) ** 2

    inner = mpmath.findroot(radial, mpmath.mpf(guess))
    middle, half = (r0 + inner) / 2, (r0 - inner) / 2

    def integrand(u):
        return half * mpmath.sin(u) / mpmath.sqrt(radial(middle - half * mpmath.cos(u)) / m)

    return 2 * mpmath.quad(integrand, [0, mpmath.pi / 2, mpmath.pi], method="gauss-legendre")


#: the defaults and the first 20 points of 120 seeded draws over the declared ranges
#: that the lab's check accepts
CHECKED_POINTS = _accepted([{}] + random_points(SYSTEM, 120, seed=1))[:21]


@pytest.mark.parametrize("args", CHECKED_POINTS, ids=lambda a: ",".join(f"{x:.4g}" for x in a))
def test_the_period_against_a_50_digit_quadrature(args):
    """The factored quadrature (analytic ``_cycle_quadrature``) meets the relative accuracy
    it asks of quad, 1e-13; its worst error at 41 such points was 7.1e-16 (3 eps). The
    unfactored integrand's exceeded 1e-13 at 11 of these 21 points, up to 1.6e-8 (a
    release radius 0.0059 m outside the innermost one) and 8.4e-11."""
    period = theory.radial_period(*args)
    reference = _period_50_digits(args, theory.innermost_radius(*args))
    assert abs(period / reference - 1) < 1e-13


def test_no_integration_warning_over_the_declared_ranges():
    """The closed forms raise no warning (scipy's IntegrationWarning among them) at 400
    seeded draws over the declared ranges that the check accepts (74 of them), nor at the
    corners and the one-at-a-time ends it accepts: the unfactored integrand's quad had
    reported round-off at 13 of the 74."""
    points = _accepted(random_points(SYSTEM, 400) + corner_points(SYSTEM) + one_at_a_time(SYSTEM))
    assert len(points) > 70
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for args in points:
            theory.innermost_radius(*args)
            theory.radial_period(*args)
            theory.cycle_integral(*args, 4.0)


def test_energy_and_momentum_at_the_turning_point():
    rod, m, k, rs, r0, w0 = DEFAULTS
    inner = theory.innermost_radius(*DEFAULTS)
    w = theory.spin_rate(rod, m, r0, w0, inner)
    # H kept, and all the energy in the spin and the springs (no radial speed)
    assert theory.moment_of_inertia(rod, m, inner) * w == pytest.approx(
        theory.angular_momentum(rod, m, r0, w0), rel=1e-14
    )
    at_turn = 0.5 * theory.moment_of_inertia(rod, m, inner) * w**2 + k * (inner - rs) ** 2
    assert at_turn == pytest.approx(theory.energy(*DEFAULTS), rel=1e-12)
    # the book's spin-up: I(r0)/I(r_min) = 0.27/0.0323 = 8.36
    assert w / w0 == pytest.approx(0.27 / (0.02 + inner**2), rel=1e-12)


def test_mujocos_momentum_at_release_is_the_books():
    p = SYSTEM.params()
    model = build_model(SYSTEM, p)
    data = mujoco.MjData(model)
    next(iter(SYSTEM.initial_states(data, p)))
    mujoco.mj_forward(model, data)
    h = data.sensor("angular_momentum").data
    expected = theory.angular_momentum(0.02, 0.5, 0.5, 2.0)  # 0.27 kg m^2 x 2 rad/s
    assert h[2] == pytest.approx(expected, rel=1e-9)  # the beads' 1e-12 floors: 1e-10
    np.testing.assert_allclose(h[:2], 0.0, atol=1e-15)


POINTS = [
    {},
    {"spin": 4.0, "stiffness": 100.0},
    {"spin": 6.0, "stiffness": 100.0, "start_radius": 0.6},
    {"spin": 1.0, "stiffness": 5.0, "rod_inertia": 0.005},
    {"rest_radius": 0.2, "spin": 3.0, "cycles": 10},
    {"bead_mass": 2.0, "stiffness": 100.0, "spin": 3.0, "rod_inertia": 0.2},
]

#: the lead's hunt (random_points of 2, seeds 901 and 902), where the innermost radius
#: failed: the beads within 0.023 r0 of the axis (the energy's leverage on the turning
#: point 11.1; 2.20e-7 against 1.24e-7), and a slow spin on a soft spring over 21 cycles
#: (RK4's loss of the springs' energy: 7.14e-7 against 5.69e-7)
NEAR_AXIS = {
    "rod_inertia": 0.0025427265659065013,
    "bead_mass": 0.25359723769558884,
    "stiffness": 28.689663529910167,
    "rest_radius": 0.24412115919486654,
    "start_radius": 0.5779668875023816,
    "spin": 0.5491627970546369,
    "cycles": 29.0,
}
SOFT_SLOW = {
    "rod_inertia": 0.06058248659528803,
    "bead_mass": 0.5004093563499435,
    "stiffness": 0.8651300677069249,
    "rest_radius": 0.31909514515254883,
    "start_radius": 0.5696838164144136,
    "spin": 0.1038203421410792,
    "cycles": 21.0,
}
POINTS += [NEAR_AXIS, SOFT_SLOW]


def _error(values: dict[str, float], name: str, timestep: float) -> float:
    result = compare.run(SYSTEM, values, timestep=timestep)
    return next(q.error for q in result.quantities if q.name == name)


def test_the_innermost_radius_drifts_with_the_run_on_a_soft_spring():
    """RK4 takes (w h)^6/72 of an oscillation's energy a step: on the soft spring of
    SOFT_SLOW the innermost radius's error grows with the cycles run (4.2x over 21
    cycles against 5 at one step, measured); near the axis it is bounded (3.7e-7 at 5
    cycles, 2.2e-7 at 29). One step for both: the default step shortens with the run."""
    step = SYSTEM.timestep(SYSTEM.params(SOFT_SLOW))
    long, short = (
        _error(v, "innermost_radius", step) for v in (SOFT_SLOW, {**SOFT_SLOW, "cycles": 5})
    )
    assert long > 3 * short


def test_the_momentum_gains_at_every_pass_near_the_axis():
    """H's error has a part that returns each cycle and one RK4 leaves at every innermost
    pass, order 5 ((w h)^5/72 a pass, _rk4_pass_drift): near the axis (NEAR_AXIS) it
    rises 1.96e-7 a pass at the frequency error's step, so 29 cycles carry 2.8x the
    error of 5 (measured), at one step."""
    p = SYSTEM.params(NEAR_AXIS)
    rate = math.sqrt(p.stiffness / p.bead_mass + lab._fastest_spin(p) ** 2)
    step = rk4_timestep(rate, 1e-6)  # the frequency error's step alone: 1.46x the default
    long, short = (
        _error(v, "momentum_drift", step) for v in (NEAR_AXIS, {**NEAR_AXIS, "cycles": 5})
    )
    assert long > 2 * short


def _peak_errors(values: dict[str, float], timestep: float) -> np.ndarray:
    """Each of the run's spin peaks (the lab's 5-point reads) over the prediction, less 1."""
    from labs.engine.extrema import extrema

    p = SYSTEM.params(values)
    traj = compare.run(SYSTEM, values, timestep=timestep).trajectories[0]
    _, peaks = extrema(traj.time, traj.sensor("spin_rate"), kind="max")
    return peaks / lab._fastest_spin(p) - 1


def test_the_mean_of_the_peaks_cancels_near_the_axis():
    """The fastest spin is the mean of n peaks erring b + d (k + 1/2) (_mean_estimate):
    near the axis (NEAR_AXIS, 29 peaks) b < 0 (h^4, 15x a halving) and d > 0 (h^5,
    32x), and at the default step their mean is under a tenth of |b| (they cancel: the
    tolerance is 437x the mean there), while at h/2 it is within 100x of its tolerance."""
    step = SYSTEM.timestep(SYSTEM.params(NEAR_AXIS))
    lines = []
    for h in (step, step / 2):
        errors = _peak_errors(NEAR_AXIS, h)
        d, b = np.polyfit(np.arange(errors.size) + 0.5, errors, 1)
        lines.append((b, d, float(np.mean(errors))))
    (b1, d1, mean1), (b2, d2, mean2) = lines
    assert b1 < 0 < d1 and b2 < 0 < d2, lines
    assert 12 < b1 / b2 < 20 and 24 < d1 / d2 < 40, lines  # orders 4 and 5
    assert abs(mean1) < 0.1 * abs(b1), lines
    tolerance = lab._mean_tolerance(SYSTEM.params(NEAR_AXIS), step / 2)
    assert tolerance < 100 * abs(mean2), (tolerance, mean2)


@pytest.mark.parametrize(
    "values", POINTS, ids=lambda v: ",".join(f"{k}={x:g}" for k, x in v.items()) or "defaults"
)
def test_simulation_within_the_derived_tolerances(values):
    result = compare.run(SYSTEM, values)
    failed = [(q.name, q.error, q.tolerance) for q in result.graded if not q.passed]
    assert not failed


def test_the_rod_spins_up_as_the_beads_move_in():
    result = compare.run(SYSTEM)
    traj = result.trajectories[0]
    spin, radius = traj.sensor("spin_rate"), traj.sensor("radius1")
    inner = int(np.argmin(radius))
    assert spin[inner] > 8 * spin[0]  # 2 -> 16.7 rad/s
    # the spin follows H / I(r) over the whole run, through every in and out
    predicted = theory.spin_rate(0.02, 0.5, 0.5, 2.0, radius)
    assert np.max(np.abs(spin - predicted) / predicted) < 1e-6


def test_a_torque_on_the_rod_breaks_the_momentum():
    # the check can fail: a friction on the rod's hinge is an external moment, and H leaks
    class Braked(type(SYSTEM)):
        def edit(self, spec, p):
            super().edit(spec, p)
            spec.joint("spin").damping = [1e-4, 0.0, 0.0]

    result = compare.run(Braked.__new__(Braked))
    drift = next(q for q in result.quantities if q.name == "momentum_drift")
    assert not drift.passed and drift.simulated > 1e-4


def test_fastest_spin_converges_at_rk4_order():
    study = compare.convergence(SYSTEM)
    assert study.observed_order == pytest.approx(4.0, abs=0.3)


@pytest.mark.parametrize(
    ("values", "match"),
    [
        ({"spin": 20.0}, "outward"),
        ({"start_radius": 0.2}, "reach the axis"),
        ({"rest_radius": 0.5}, "rest_radius"),
        ({"cycles": 2.5}, "whole number"),
    ],
)
def test_refusals(values, match):
    with pytest.raises(InputError, match=match):
        SYSTEM.params(values)
