"""Pendulums: the closed forms against independent checks, the simulation against them.

Tiers: analytic (published values, limits, scipy integrations of the equations written
another way); instantaneous (MuJoCo's acceleration at t = 0 against the equation of
motion); trajectory (the lab's measured quantities at several parameter points, including
the extremes: 3.0 rad, a 1:20 mass ratio); invariants and orderings.
"""

from __future__ import annotations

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
#: 2.05e-6, the tolerance counting the Lindstedt shift (4.1e-7) only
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


def test_double_pendulum_near_a_third_harmonic_resonance(registry):
    # the point passes, and its shapes' errors are the amplitude's: they fall 4x when the
    # release amplitude halves (5.874e-6 -> 1.477e-6) and the tolerances stay within
    # SAFETY of them at both (the model predicts -5.80e-6 against -5.87e-6 measured)
    system = registry.get("double_pendulum")
    errors = []
    for scale in (1.0, 0.5):
        values = {**NEAR_THIRD_HARMONIC, "amplitude": scale * NEAR_THIRD_HARMONIC["amplitude"]}
        result = compare.run(system, values)
        assert_within_tolerance(result)
        shapes = {q.name: q for q in result.quantities if q.name.endswith("_shape")}
        for q in shapes.values():
            assert q.tolerance < 10 * q.error, (q.name, q.error, q.tolerance)
        errors.append(shapes["fast_mode_shape"].error)
    assert errors[0] / errors[1] == pytest.approx(4.0, rel=0.05)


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
