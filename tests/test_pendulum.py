"""Pendulums: the closed forms against independent checks, the simulation against them.

Tiers: analytic (published values, limits, scipy integrations of the equations written
another way); instantaneous (MuJoCo's acceleration at t = 0 against the equation of
motion); trajectory (the lab's measured quantities at several parameter points, including
the extremes: 3.0 rad, a 1:20 mass ratio); invariants and orderings.
"""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np
import pytest
from scipy import integrate, special

from analytic import pendulum as theory
from labs.engine import compare
from labs.engine.build import build_model, initial_states
from labs.engine.errors import InputError

G = 9.81


# ---- analytic tier -------------------------------------------------------------------------


def test_ninety_degree_period_uses_the_published_elliptic_integral():
    # K(m = 1/2) = 1.8540746773013719 (Abramowitz & Stegun, table 17.1)
    assert special.ellipk(0.5) == pytest.approx(1.8540746773013719, rel=1e-15)
    assert theory.period_ratio(math.pi / 2) == pytest.approx(
        2 / math.pi * 1.8540746773013719, rel=1e-14
    )


def test_period_tends_to_the_small_angle_period_and_grows_without_bound():
    assert theory.period(1.0, G, 1e-8) == pytest.approx(
        theory.small_angle_period(1.0, G), rel=1e-15
    )
    assert theory.period_ratio(3.14159) > 5
    with pytest.raises(ValueError):
        theory.period(1.0, G, math.pi)


@pytest.mark.parametrize("amplitude", [0.1, 0.3, 0.6])
def test_period_matches_its_series(amplitude):
    # the series' first omitted term is of order theta0^8 (coefficient ~ 2e-5)
    assert theory.period_ratio(amplitude) == pytest.approx(
        theory.period_series(amplitude), abs=3e-5 * amplitude**8 + 1e-15
    )


@pytest.mark.parametrize("amplitude", [0.5, 2.0, 3.0])
def test_period_matches_an_integration_of_the_equation_of_motion(amplitude):
    """Quarter period: the time from rest at theta0 to theta = 0 under
    theta'' = -(g/L) sin(theta), integrated by DOP853 at rtol 1e-12."""

    def crossing(t, y):
        return y[0]

    crossing.terminal = True
    solution = integrate.solve_ivp(
        lambda t, y: [y[1], -G * math.sin(y[0])],
        (0, 100),
        [amplitude, 0.0],
        method="DOP853",
        rtol=1e-12,
        atol=1e-14,
        events=crossing,
    )
    assert 4 * solution.t_events[0][0] == pytest.approx(theory.period(1.0, G, amplitude), rel=1e-9)


def test_center_of_percussion_of_a_thin_rod_hinged_at_its_end_is_two_thirds_down():
    length, mass = 1.2, 2.0
    inertia = theory.rod_inertia_about_point(mass, length, length / 2)
    assert inertia == pytest.approx(mass * length**2 / 3)
    assert theory.center_of_percussion(inertia, mass, length / 2) == pytest.approx(2 * length / 3)
    assert theory.pivot_impulse_ratio(inertia, mass, length / 2, 2 * length / 3) == pytest.approx(
        0.0, abs=1e-15
    )
    # struck at the hinge the pivot takes the whole blow back; at the end it pushes
    assert theory.pivot_impulse_ratio(inertia, mass, length / 2, 0.0) == -1.0
    assert theory.pivot_impulse_ratio(inertia, mass, length / 2, length) == pytest.approx(0.5)


def test_conical_pendulum_integration():
    """theta'' = h^2 cos/sin^3 - (g/L) sin, from the cone kicked by a small rate: the polar
    oscillation frequency of the integration against the closed form."""
    length, alpha, kick = 1.0, 0.8, 1e-6
    rate = theory.conical_rate(length, G, alpha)
    h = math.sin(alpha) ** 2 * rate
    omega = theory.conical_oscillation_frequency(length, G, alpha)

    def rhs(t, y):
        return [y[1], h**2 * math.cos(y[0]) / math.sin(y[0]) ** 3 - G / length * math.sin(y[0])]

    def upward(t, y):
        return y[0] - alpha

    upward.direction = 1
    solution = integrate.solve_ivp(
        rhs,
        (0, 12 * 2 * math.pi / omega),
        [alpha, kick * omega],
        method="DOP853",
        rtol=1e-12,
        atol=1e-16,
        events=upward,
    )
    times = solution.t_events[0][1:]  # the first event is the start itself
    assert 2 * math.pi / np.mean(np.diff(times)) == pytest.approx(omega, rel=1e-8)
    assert theory.conical_oscillation_frequency(1.0, G, 1e-6) == pytest.approx(
        2 * math.sqrt(G), rel=1e-10
    )


def test_double_pendulum_modes_for_equal_masses_and_lengths():
    # det(K - w^2 M) = 0 for m1 = m2, l1 = l2 = l: w^2 = (g/l)(2 -/+ sqrt 2), shapes +-sqrt 2
    omegas, shapes = theory.double_normal_modes(1.0, 1.0, 1.0, 1.0, G)
    np.testing.assert_allclose(
        omegas**2, G * np.array([2 - math.sqrt(2), 2 + math.sqrt(2)]), rtol=1e-14
    )
    np.testing.assert_allclose(shapes[1], [math.sqrt(2), -math.sqrt(2)], rtol=1e-14)


@pytest.mark.parametrize("m1,m2,l1,l2", [(1, 1, 1, 1), (20, 1, 1, 0.5), (1, 20, 0.7, 1.3)])
def test_double_pendulum_modes_solve_the_frequency_equation(m1, m2, l1, l2):
    omegas, shapes = theory.double_normal_modes(m1, m2, l1, l2, G)
    mass, stiffness = theory.double_mass_stiffness(m1, m2, l1, l2, G)
    for w, shape in zip(omegas, shapes.T, strict=True):
        assert abs(np.linalg.det(stiffness - w**2 * mass)) < 1e-9 * np.linalg.det(stiffness)
        np.testing.assert_allclose(stiffness @ shape, w**2 * mass @ shape, rtol=1e-12)


def test_double_pendulum_amplitude_shift_tends_to_the_simple_pendulums():
    # a vanishing lower bob leaves the upper rod a simple pendulum (the slow mode when
    # l2 < l1): its frequency falls by A^2/16 at amplitude A (7.10), its shape unchanged
    amplitude = 1e-3
    frequency, _ = theory.double_amplitude_shifts(1.0, 1e-9, 1.0, 0.5, G, amplitude, amplitude)
    assert frequency[0] == pytest.approx(-(amplitude**2) / 16, rel=1e-6)


def _double_equations(m1, m2, l1, l2):
    """The full equations of motion in absolute angles, M(q) q'' = f(q, q'), written
    from the Lagrangian (not from the cubic expansion the closed form uses)."""

    def rhs(t, y):
        t1, t2, w1, w2 = y
        d = t1 - t2
        mass = np.array(
            [
                [(m1 + m2) * l1**2, m2 * l1 * l2 * math.cos(d)],
                [m2 * l1 * l2 * math.cos(d), m2 * l2**2],
            ]
        )
        force = np.array(
            [
                -m2 * l1 * l2 * math.sin(d) * w2**2 - (m1 + m2) * G * l1 * math.sin(t1),
                m2 * l1 * l2 * math.sin(d) * w1**2 - m2 * G * l2 * math.sin(t2),
            ]
        )
        return [w1, w2, *np.linalg.solve(mass, force)]

    return rhs


@pytest.mark.parametrize("m1,m2,l1,l2", [(1, 1, 1, 1), (1, 20, 0.7, 1.3), (20, 1, 1, 0.5)])
def test_double_pendulum_amplitude_shift_against_an_integration(m1, m2, l1, l2):
    # released at rest in the slow mode's shape at 0.02 rad: the period of the exact
    # equations (DOP853 at rtol 1e-12, over 20 periods) against the Lindstedt shift
    # (relative 1e-5 to 1e-4 here; its own remainder is of relative order A^2 = 4e-4)
    omegas, shapes = theory.double_normal_modes(m1, m2, l1, l2, G)
    amplitude = 0.02
    start = (amplitude, amplitude * shapes[1, 0])
    frequency, _ = theory.double_amplitude_shifts(m1, m2, l1, l2, G, *start)

    def upward(t, y):
        return y[0]

    upward.direction = 1
    period = 2 * math.pi / omegas[0]
    solution = integrate.solve_ivp(
        _double_equations(m1, m2, l1, l2),
        (0, 20.2 * period),
        [*start, 0.0, 0.0],
        method="DOP853",
        rtol=1e-12,
        atol=1e-14,
        events=upward,
    )
    crossings = solution.t_events[0]
    measured = (crossings[-1] - crossings[0]) / (crossings.size - 1)
    assert period / measured - 1 == pytest.approx(frequency[0], rel=2e-2)


# ---- instantaneous tier ----------------------------------------------------------------------


@pytest.mark.parametrize("amplitude,length", [(0.3, 1.0), (2.9, 0.4)])
def test_initial_angular_acceleration_is_the_pendulum_equation(registry, amplitude, length):
    system = registry.get("simple_pendulum")
    p = system.params({"amplitude": amplitude, "length": length})
    model = build_model(system, p)
    data = mujoco.MjData(model)
    mujoco.mj_setState(
        model, data, initial_states(system, model, p)[0], mujoco.mjtState.mjSTATE_FULLPHYSICS
    )
    mujoco.mj_forward(model, data)
    assert data.qacc[0] == pytest.approx(-G / length * math.sin(amplitude), rel=1e-10)


def test_compiled_bar_inertia_is_the_box_formula(registry):
    system = registry.get("physical_pendulum")
    p = system.params({"bar_length": 0.8, "bar_width": 0.05, "pivot_offset": 0.3, "mass": 2.5})
    model = build_model(system, p)
    assert model.body("bar").inertia[1] == pytest.approx(2.5 * (0.8**2 + 0.05**2) / 12, rel=1e-12)


# ---- trajectory tier -------------------------------------------------------------------------


def assert_within_tolerance(result):
    for q in result.quantities:
        assert q.passed, (
            f"{result.system} {result.parameters}: {q.name} simulated "
            f"{q.simulated} predicted {q.predicted} error {q.error:.3g} > "
            f"{q.tolerance:.3g}"
        )


@pytest.mark.parametrize(
    "values",
    [
        {"amplitude": 0.01},
        {"amplitude": 1.5, "length": 0.2},
        {"amplitude": 3.0},
        {"amplitude": 3.1, "length": 5.0, "g": 1.62},
    ],
)
def test_simple_pendulum_at_several_points(registry, values):
    assert_within_tolerance(compare.run(registry.get("simple_pendulum"), values))


def test_the_small_angle_formula_fails_at_large_amplitude(registry):
    """The physics test: at 2.6 rad the simulated period is far from 2 pi sqrt(L/g)."""
    result = compare.run(registry.get("simple_pendulum"), {"amplitude": 2.6})
    period = next(q for q in result.quantities if q.name == "period").simulated
    # (2/pi) K(sin^2 1.3) = 1.742: the small-angle formula is 43 % short
    assert period / theory.small_angle_period(1.0, G) > 1.74


@pytest.mark.parametrize(
    "values",
    [
        {},
        {"amplitude": 3.0},
        {"pivot_offset": 0.05, "bar_length": 2.0},
        {"bar_width": 0.3, "mass": 10.0},
    ],
)
def test_physical_pendulum_at_several_points(registry, values):
    assert_within_tolerance(compare.run(registry.get("physical_pendulum"), values))


@pytest.mark.parametrize("strike", [0.1, 0.5, 2 / 3, 0.95])
def test_center_of_percussion_across_strike_points(registry, strike):
    result = compare.run(registry.get("center_of_percussion"), {"strike_distance": strike})
    assert_within_tolerance(result)
    ratio = next(q for q in result.quantities if q.name == "pivot_impulse_ratio")
    # below the COP (at 0.6667 m) the pivot pushes with the blow, above it it holds back
    assert np.sign(ratio.simulated) == np.sign(ratio.predicted) or abs(ratio.predicted) < 1e-3


#: the lead's hunt (seed 927, index 1): a 16 g bar 2.84 m long struck by 0.16 N s over
#: 13.7 ms at low g turns 0.061 rad during the blow (W tau = 0.123); the pivot ratio read
#: 2.08e-4 over the textbook's against a tolerance (gravity's impulse alone) of 1.31e-4
TURNING_BAR = {
    "bar_length": 2.8378589374724164,
    "bar_width": 0.0258967914814287,
    "pivot_offset": 0.06149102765343452,
    "mass": 0.01642844043508074,
    "g": 0.3793221348328622,
    "strike_distance": 0.6255021697268466,
    "blow_impulse": 0.15870700025116996,
    "blow_duration": 0.01370339990647472,
}


def test_center_of_percussion_gap_is_the_bar_turning_during_the_blow(registry):
    """The finite blow's gap is the bar's turn (2.150e-4) and gravity's impulse (9.8e-6):
    MuJoCo's read converges in h to it (2.08e-4, 2.16e-4, 2.20e-4 at h = tau/40, /80,
    /160 against 2.247e-4), and the tolerance is 5 times it."""
    from labs.pendulum.center_of_percussion import _finite_blow_gap

    system = registry.get("center_of_percussion")
    p = system.params(TURNING_BAR)
    gap = _finite_blow_gap(p)
    assert gap == pytest.approx(2.247e-4, rel=1e-3)
    fine = compare.run(system, TURNING_BAR, timestep=system.timestep(p) / 4)
    ratio = next(q for q in fine.quantities if q.name == "pivot_impulse_ratio")
    assert ratio.simulated - ratio.predicted == pytest.approx(gap, rel=0.04)
    result = compare.run(system, TURNING_BAR)
    assert_within_tolerance(result)
    ratio = next(q for q in result.quantities if q.name == "pivot_impulse_ratio")
    assert 4 < ratio.tolerance / ratio.error < 7


def test_center_of_percussion_refuses_a_blow_the_bar_swings_through(registry):
    """At 1 N s on a 10 g bar the blow's spin, P b / I_O = 150 rad/s, turns it 7.5 rad
    within 50 ms: not an impulse; 6.7 ms is the longest blow the bar allows."""
    system = registry.get("center_of_percussion")
    with pytest.raises(InputError, match=r"not short enough.*blow_duration <= 0\.006667 s"):
        system.params({"mass": 0.01, "blow_impulse": 1.0, "blow_duration": 0.05})
    system.params({"mass": 0.01, "blow_impulse": 1.0, "blow_duration": 0.0066})


@pytest.mark.parametrize(
    "values",
    [
        {},
        {"cone_angle": 0.05},
        {"cone_angle": 1.4, "length": 0.3},
        {"kick": 1e-3},
    ],
)
def test_spherical_pendulum_at_several_points(registry, values):
    assert_within_tolerance(compare.run(registry.get("spherical_pendulum"), values))


@pytest.mark.parametrize(
    "values",
    [
        {},
        {"upper_mass": 20.0, "lower_mass": 1.0},
        {"upper_mass": 1.0, "lower_mass": 20.0},
        {"upper_length": 0.5, "lower_length": 2.0, "large_amplitude": 3.0},
    ],
)
def test_double_pendulum_at_several_points(registry, values):
    assert_within_tolerance(compare.run(registry.get("double_pendulum"), values))


#: random_points(double_pendulum, 4, seed=0)[1] (tests/sampling.py), at full precision:
#: 3 w1 = 1.016 w2, the slow mode's third harmonic within a beat of the fast mode over
#: the run (|3 w1 - w2| T = 3.7 rad). It failed the fast shape at 5.87e-6 against
#: 2.05e-6, the tolerance counting the Lindstedt shift (4.1e-7) only; the fit read its fast
#: frequency 2.3e-6 off the shifted one. Refused now: one beat is the fit's resolution
NEAR_THIRD_HARMONIC = {
    "upper_length": 2.3731071094168255,
    "lower_length": 0.4183588774450918,
    "upper_mass": 2.6516462970659638,
    "lower_mass": 1.0073565464410625,
    "g": 0.135694153739871,
    "amplitude": 0.008818255637303828,
    "large_amplitude": 1.2475885943012595,
    "mode_amplitude": 0.01972100352830327,
    "slow_periods": 12.209517338198784,
}


def test_double_pendulum_within_a_beat_of_the_third_harmonic_is_refused(registry):
    # |3 w1 - w2| T = 3.66 rad < 2 pi: refused, naming the ratio and what to change; the
    # slow_periods it names (|3 w1 - w2| T = 2 pi) is accepted
    system = registry.get("double_pendulum")
    with pytest.raises(
        InputError, match=r"w2/w1 = 2\.9522.*3\.66 rad.*slow_periods to at least 21"
    ):
        system.params(NEAR_THIRD_HARMONIC)
    system.params({**NEAR_THIRD_HARMONIC, "slow_periods": 21.0})
    # at the exact resonance no run length resolves it: the lengths or masses must change.
    # Equal rods: w^2 = (g/l)(1 + mu)(1 -/+ s), s = sqrt(mu/(1 + mu)), mu = m2/m1, so
    # w2/w1 = 3 where (1 + s)/(1 - s) = 9: s = 0.8, mu = 16/9
    exact = {"upper_mass": 1.0, "lower_mass": 16 / 9, "upper_length": 1.0, "lower_length": 1.0}
    omegas, _ = theory.double_normal_modes(1.0, 16 / 9, 1.0, 1.0, G)
    assert omegas[1] / omegas[0] == pytest.approx(3.0, rel=1e-12)
    with pytest.raises(InputError, match="w2/w1 = 3.0000.*change the lengths or masses"):
        system.params(exact)


def test_double_pendulum_two_beats_from_the_third_harmonic(registry):
    # slow_periods doubled: |3 w1 - w2| T = 7.3 rad. The point passes; the fast frequency
    # is read 1.8e-6 off its Lindstedt frequency (the fit's reading of the third harmonic,
    # predicted) and within 3x of its tolerance; the shapes' errors are the amplitude's:
    # they fall 4x when the release amplitude halves and stay within SAFETY of their
    # tolerances
    system = registry.get("double_pendulum")
    base = {**NEAR_THIRD_HARMONIC, "slow_periods": 2 * NEAR_THIRD_HARMONIC["slow_periods"]}
    errors = []
    for scale in (1.0, 0.5):
        values = {**base, "amplitude": scale * base["amplitude"]}
        result = compare.run(system, values)
        assert_within_tolerance(result)
        quantities = {q.name: q for q in result.quantities}
        for name in ("slow_mode_shape", "fast_mode_shape", "fast_mode_frequency"):
            q = quantities[name]
            assert q.tolerance < 10 * q.error, (name, q.error, q.tolerance)
        errors.append(quantities["fast_mode_shape"].error)
    assert errors[0] / errors[1] == pytest.approx(4.0, rel=0.05)


#: random_points(double_pendulum, 4, seed=0)[0]: the seeded convergence study's first point
#: (tests/test_convergence_points.py), at full precision: a heavy upper bob on two short
#: rods, released at 6.5e-3 rad, where the modes shift by 4.3e-6 and 1.0e-5
SEEDED_STUDY_POINT = {
    "upper_length": 0.16145795862438292,
    "lower_length": 0.16243474114287315,
    "upper_mass": 19.161886114365654,
    "lower_mass": 3.1056898260156838,
    "g": 0.9070763048104629,
    "amplitude": 0.0064852442064836915,
    "large_amplitude": 0.13737010781904255,
    "mode_amplitude": 0.0807038089157059,
    "slow_periods": 33.3966229247802,
}


def test_double_pendulum_predicts_its_frequencies_at_the_release_amplitude(registry):
    # the graded frequencies are the shifted ones: each passes at the integrator's error
    # (within SAFETY of its tolerance), while its gap to the linear closed form, kept as an
    # informational quantity, is over 10x that tolerance: the linear prediction would fail
    system = registry.get("double_pendulum")
    result = compare.run(system, SEEDED_STUDY_POINT)
    assert_within_tolerance(result)
    quantities = {q.name: q for q in result.quantities}
    for mode in ("slow", "fast"):
        graded, linear = (
            quantities[f"{mode}_mode_frequency"],
            quantities[f"{mode}_linear_frequency"],
        )
        assert graded.graded and not linear.graded
        assert linear.simulated == graded.simulated
        assert graded.tolerance < 10 * graded.error, (mode, graded.error, graded.tolerance)
        assert linear.error > 10 * graded.tolerance, (mode, linear.error, graded.tolerance)


def test_double_pendulum_study_at_the_seeded_point_reads_order_four(registry):
    # against the linear frequency the study read 1.84 here (errors 4.95e-4 to 1.06e-5 on
    # the amplitude's floor); against the shifted one, 3.956 (4.85e-4 to 1.30e-7)
    result = compare.convergence(registry.get("double_pendulum"), SEEDED_STUDY_POINT)
    assert result.passed and abs(result.observed_order - 4) < 0.1, result


#: random_points(double_pendulum, 4, seed=0)[2]: the seeded convergence study's second
#: point, a light upper bob on a 4.2 m rod and a 0.13 m one, where the fast mode is
#: 1/37 as large on the upper rod as on the lower and its shape's tolerance stood 213x
#: its error (the fit's floor, 1e-11 x the columns' weight 1.0e4)
SECOND_STUDY_POINT = {
    "upper_length": 4.163998348059854,
    "lower_length": 0.12959819999211183,
    "upper_mass": 0.05261371552949246,
    "lower_mass": 0.3626276631091327,
    "g": 0.3122474132260348,
    "amplitude": 0.00010952350648036164,
    "large_amplitude": 0.10422670951500211,
    "mode_amplitude": 0.09659361118167065,
    "slow_periods": 30.4800536924974,
}
#: random_points(double_pendulum, 3, seed=1)[2] (tests/test_ranges.py's point): a 94 kg
#: bob on an 8.6 m rod over a 1 kg one on 0.2 m, the columns' weight 1.8e5, 1.42 M steps
HEAVY_UPPER_POINT = {
    "upper_length": 8.621804536034507,
    "lower_length": 0.195866268061965,
    "upper_mass": 94.00418777804119,
    "lower_mass": 1.0113511951579808,
    "g": 0.7667082030839865,
    "amplitude": 0.00038105871991218654,
    "large_amplitude": 0.20554337456847854,
    "mode_amplitude": 0.0018110696984062443,
    "slow_periods": 146.32609492333856,
}


def _fast_shapes(registry, points):
    system = registry.get("double_pendulum")
    shapes = []
    for values in points:
        result = compare.run(system, values)
        assert_within_tolerance(result)
        shapes.append(next(q for q in result.quantities if q.name == "fast_mode_shape"))
    return shapes


def test_double_pendulum_shape_where_a_mode_is_weak_in_a_column(registry):
    """The fit's floor is the run's round-off, 4 eps sqrt(N) x the columns' weight, under
    SAFETY with the rest. At SECOND_STUDY_POINT the fast shape's error is the
    amplitude's (it grows 4x as the amplitude doubles, the round-off 0.08 of its
    estimate): 24x under its tolerance (213x with the fixed 1e-11 resolution)."""
    study, doubled = _fast_shapes(
        registry, [SECOND_STUDY_POINT, {**SECOND_STUDY_POINT, "amplitude": 2.19047e-4}]
    )
    assert study.tolerance < 30 * study.error, study
    assert doubled.error > 3 * study.error, (study, doubled)


@pytest.mark.slow
def test_double_pendulum_shape_is_the_tones_under_a_heavy_upper_bob(registry):
    """At HEAVY_UPPER_POINT (1.42 M steps a case) both shapes pass, and the fast shape's
    error is the amplitude's, not round-off: 7.00e-8 at the point and 1.77e-8 at half its
    amplitude (3.97x, amplitude^2), 1.27 and 1.28 of the combination tones' estimate
    (5.51e-8, 1.38e-8), and under the round-off floor's estimate (1.86e-7: tolerance
    1.21e-6, 17x). On an earlier tree (87bc2de) it was round-off, 5.5e-7 at both
    amplitudes, its sign changing with the step; which change moved it is not traced.
    The ratio to the tones' estimate is the same at both amplitudes within 10 %: a
    round-off as large as the floor, or a tones' term off by its scaling, would fail."""
    from labs.pendulum import double_pendulum as lab

    points = [HEAVY_UPPER_POINT, {**HEAVY_UPPER_POINT, "amplitude": 1.9053e-4}]
    system = registry.get("double_pendulum")
    ratios = []
    for values, shape in zip(points, _fast_shapes(registry, points), strict=True):
        p = system.params(values)
        _, shift = lab._amplitude_shifts(p)
        tones = abs(float(shift[1]) + lab._double_tone_shifts(p)[1])
        assert shape.error < lab._fit_floor(p, system.timestep(p), 1), shape
        ratios.append(shape.error / tones)
    assert 1.0 < ratios[0] < 1.5, ratios
    assert ratios[0] == pytest.approx(ratios[1], rel=0.1), ratios


#: random_points(double_pendulum, 4, seed=949)[2] (tests/sampling.py), found failing by the
#: lead's hunt: a 0.093 m upper rod under a 7.77 m one (w2/w1 = 16.7), released at 4.3e-3
#: rad for 5.2 slow periods, 124 k steps a case
SHORT_UPPER_POINT = {
    "upper_length": 0.09288514572162444,
    "lower_length": 7.7739446210359455,
    "upper_mass": 25.930789654893186,
    "lower_mass": 59.095697957329286,
    "g": 0.4879478104463707,
    "amplitude": 0.004294044285403624,
    "large_amplitude": 2.2734217553010745,
    "mode_amplitude": 0.13544909716310932,
    "slow_periods": 5.226064407657152,
}


def test_double_pendulum_reads_the_far_tones_on_the_fits_own_grid(registry):
    """Failed on main: slow_mode_frequency 1.72e-10 against 1.07e-10. The tones at 3 w1 and
    w2 -+ 2 w1 move the slow frequency by -1.8e-9 through the window's ends, and by how
    much depends on the grid: predicted on the whole run's (4190 samples over T) where the
    fit read 2029 samples ending 0.035 s early, the error was that difference, -2.0e-11 to
    +3.0e-10 at steps 0.9 to 1.1 h, no h^4. On the fit's own grid (predict_measured) it is
    2.9e-13 (2.2e-13 to 3.2e-13 from h/2 to 2h). The closed form predicted on the run's
    grid (predict) still fails the run, and the grid's prediction leaves under a tenth of
    that gap: a model of the grid that missed the window's end or its spacing would not."""
    system = registry.get("double_pendulum")
    result = compare.run(system, SHORT_UPPER_POINT)
    assert_within_tolerance(result)
    slow = next(q for q in result.quantities if q.name == "slow_mode_frequency")
    on_the_run = system.predict(system.params(SHORT_UPPER_POINT))["slow_mode_frequency"]
    gap = abs(slow.simulated / on_the_run - 1)
    assert gap > slow.tolerance, (gap, slow)
    assert slow.error < gap / 10, (gap, slow)


#: points near SHORT_UPPER_POINT (l2/l1 = 83.7, 5 to 8 slow periods, the release at 3e-3
#: to 1e-2 rad) that failed on main as it did, the slow frequency 6.31e-10 against 2.33e-10
#: and 5.59e-10 against 1.30e-10; 5.6e-12 and 5.1e-12 on the fit's grid (3 of 10 such
#: points failed on main, none now)
NEAR_SHORT_UPPER_POINTS = [
    {
        **SHORT_UPPER_POINT,
        "upper_length": 0.07276245188831741,
        "lower_length": 6.08979258282935,
        "upper_mass": 22.372551211959415,
        "lower_mass": 68.51022720545117,
        "g": 0.9689122245193421,
        "amplitude": 0.008900112024670725,
        "slow_periods": 6.632531142287963,
    },
    {
        **SHORT_UPPER_POINT,
        "upper_length": 0.10890284630219656,
        "lower_length": 9.114532680647649,
        "upper_mass": 39.127582696424284,
        "lower_mass": 69.42387796629205,
        "g": 0.8573677488914108,
        "amplitude": 0.005792759309448297,
        "slow_periods": 7.36924291238529,
    },
]


@pytest.mark.slow
@pytest.mark.parametrize("values", NEAR_SHORT_UPPER_POINTS)
def test_double_pendulum_near_the_short_upper_rod(registry, values):
    """As at SHORT_UPPER_POINT: passes, and the closed form on the run's grid would not."""
    system = registry.get("double_pendulum")
    result = compare.run(system, values)
    assert_within_tolerance(result)
    slow = next(q for q in result.quantities if q.name == "slow_mode_frequency")
    on_the_run = system.predict(system.params(values))["slow_mode_frequency"]
    assert abs(slow.simulated / on_the_run - 1) > slow.tolerance, slow


#: the combination tones (n1, n2), at n1 w1 + n2 w2, that the cubic terms drive
_TONES = ((3, 0), (0, 3), (2, 1), (2, -1), (1, 2), (-1, 2))


def _fitted_mode_frequencies(t, angles, guess):
    """The two mode frequencies of a record fitted with each angle's constant and cos, sin
    at w1, w2 and at the six combination tones n1 w1 + n2 w2 (so that the tones, fitted,
    do not move the modes), by nonlinear least squares on (w1, w2)."""
    from scipy import optimize

    def basis(w):
        rates = [w[0], w[1], *(abs(n1 * w[0] + n2 * w[1]) for n1, n2 in _TONES)]
        return np.stack([np.ones_like(t)] + [f(r * t) for r in rates for f in (np.cos, np.sin)], 1)

    def residual(w):
        b = basis(w)
        coefficients, *_ = np.linalg.lstsq(b, angles, rcond=None)
        return (b @ coefficients - angles).ravel()

    fit = optimize.least_squares(
        residual, guess, method="lm", x_scale="jac", xtol=1e-15, ftol=1e-15, gtol=1e-15
    )
    return fit.x


@pytest.mark.parametrize("m1,m2,l1,l2", [(1, 1, 1, 1), (20, 1, 1, 0.5), (1, 20, 0.7, 1.3)])
def test_double_pendulum_both_modes_shift_against_an_integration(registry, m1, m2, l1, l2):
    # released at rest with theta1 = theta2 = A (both modes, as the run's release): the
    # exact equations (DOP853 at rtol 1e-12, 20 slow periods) fitted with the combination
    # tones against the Lindstedt frequencies w_i (1 + dw_i/w_i), self- and cross-terms.
    # The remainder is the amplitude^4 term: it falls 16x (15 to 17) from A = 0.02 to 0.01,
    # is under 3e-3 of the shift, and within SAFETY of the lab's estimate of it (measured
    # 1/45 to 4.2x of it: 5.1e-11 and 1.9e-10, 5.8e-10 and 2.3e-8, 4.4e-11 and 1.0e-8)
    from labs.engine.tolerance import SAFETY
    from labs.pendulum import double_pendulum as lab

    omegas, _ = theory.double_normal_modes(m1, m2, l1, l2, G)
    system = registry.get("double_pendulum")
    base = system.params(
        {"upper_mass": m1, "lower_mass": m2, "upper_length": l1, "lower_length": l2, "g": G}
    )
    remainders = []
    for amplitude in (0.02, 0.01):
        shift, _ = theory.double_amplitude_shifts(m1, m2, l1, l2, G, amplitude, amplitude)
        t = np.linspace(0, 20 * 2 * math.pi / omegas[0], 4001)
        solution = integrate.solve_ivp(
            _double_equations(m1, m2, l1, l2),
            (0, t[-1]),
            [amplitude, amplitude, 0.0, 0.0],
            method="DOP853",
            rtol=1e-12,
            atol=1e-14,
            t_eval=t,
        )
        fitted = _fitted_mode_frequencies(t, solution.y[:2].T, omegas * (1 + shift))
        remainder = fitted / omegas - 1 - shift
        np.testing.assert_array_less(np.abs(remainder), 3e-3 * np.abs(shift))
        # the lab's estimate, at the release (the parameter's range stops at 1e-2 rad)
        p = dataclasses.replace(base, amplitude=amplitude)
        estimate = [lab._double_frequency_truncation(p, mode) for mode in (0, 1)]
        np.testing.assert_array_less(np.abs(remainder), SAFETY * np.array(estimate))
        remainders.append(remainder)
    np.testing.assert_allclose(remainders[0] / remainders[1], 16.0, rtol=0.1)


def test_double_pendulum_third_harmonic_against_an_integration():
    # released at rest in the slow mode's shape at 0.02 rad (m1 = m2, l1 = l2): the exact
    # equations' (DOP853, rtol 1e-12) component at three times the slow frequency, fitted
    # over 40 periods with the slow and fast modes, against the closed-form tone in both
    # angles: they agree to 2.2e-4 (its own remainder is of relative order A^2 = 4e-4)
    m1, m2, l1, l2 = 1.0, 1.0, 1.0, 1.0
    omegas, shapes = theory.double_normal_modes(m1, m2, l1, l2, G)
    amplitude = 0.02
    start = (amplitude, amplitude * shapes[1, 0])
    frequencies, tones = theory.double_combination_tones(m1, m2, l1, l2, G, *start)
    frequency, _ = theory.double_amplitude_shifts(m1, m2, l1, l2, G, *start)
    slow = omegas[0] * (1 + frequency[0])
    t = np.linspace(0, 40 * 2 * math.pi / omegas[0], 20001)
    solution = integrate.solve_ivp(
        _double_equations(m1, m2, l1, l2),
        (0, t[-1]),
        [*start, 0.0, 0.0],
        method="DOP853",
        rtol=1e-12,
        atol=1e-14,
        t_eval=t,
    )
    basis = np.stack(
        [f(w * t) for w in (slow, 3 * slow, omegas[1]) for f in (np.cos, np.sin)], axis=1
    )
    coeffs, *_ = np.linalg.lstsq(basis, solution.y[:2].T, rcond=None)
    third = int(np.argmin(np.abs(frequencies - 3 * omegas[0])))
    np.testing.assert_allclose(coeffs[2], tones[third], rtol=2e-3)


# ---- invariants and orderings ------------------------------------------------------------


def test_rk4_keeps_energy_better_than_euler_and_implicit(registry):
    system = registry.get("simple_pendulum")
    drift = {
        name: next(
            q for q in compare.run(system, integrator=name).quantities if q.name == "energy_drift"
        ).simulated
        for name in ("RK4", "Euler", "implicit")
    }
    assert drift["RK4"] < 1e-3 * drift["Euler"]
    assert drift["RK4"] < 1e-3 * drift["implicit"]


def test_a_wrong_integrator_fails_the_comparison(registry):
    """The test can fail: semi-implicit Euler at the same step misses the period."""
    result = compare.run(registry.get("simple_pendulum"), integrator="Euler")
    assert not next(q for q in result.quantities if q.name == "period").passed


def test_bad_combinations_are_refused(registry):
    with pytest.raises(InputError, match="pivot_offset"):
        registry.get("physical_pendulum").params({"pivot_offset": 0.6})
    with pytest.raises(InputError, match="strike_distance"):
        registry.get("center_of_percussion").params({"strike_distance": 1.5})
