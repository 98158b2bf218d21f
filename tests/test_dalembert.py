"""D'Alembert (7.17): a pendulum in a car of constant acceleration.

Tiers: analytic (the rest angle from the balance of forces, the period against a scipy
DOP853 integration of the car-frame equation and the textbook's numbers); simulation
(several parameter points within their derived tolerances, the car's own acceleration,
RK4's order); refusals.
"""

from __future__ import annotations

import math

import pytest
from scipy import integrate

from analytic import dalembert as theory
from labs.catalog import registry
from labs.engine import compare
from labs.engine.errors import InputError

SYSTEM = registry().get("dalembert")


def test_rest_angle_balances_weight_and_inertial_force():
    g, a = 9.81, 3.0
    angle = theory.equilibrium_angle(g, a)
    # at rest in the car the string's pull T along the string balances m g and m a:
    # tension T sin(angle) = m a, T cos(angle) = m g, T = m g_eff
    tension = theory.effective_gravity(g, a)
    assert tension * math.sin(angle) == pytest.approx(a, rel=1e-15)
    assert tension * math.cos(angle) == pytest.approx(g, rel=1e-15)
    assert theory.equilibrium_angle(9.81, 9.81) == pytest.approx(math.pi / 4, rel=1e-15)


def _integrated_period(length, g, a, amplitude):
    """The period from DOP853 on the car-frame equation
    L theta'' = -g sin(theta) + a cos(theta), released at rest at theta_e + amplitude:
    twice the time to the first stop (theta' = 0) after release."""

    def rhs(t, y):
        return [y[1], (-g * math.sin(y[0]) + a * math.cos(y[0])) / length]

    def stopped(t, y):
        return y[1]

    stopped.direction = 1
    stopped.terminal = True
    start = theory.equilibrium_angle(g, a) + amplitude
    solution = integrate.solve_ivp(
        rhs, (0, 100), [start, 0.0], method="DOP853", rtol=1e-12, atol=1e-14, events=stopped
    )
    return 2 * solution.t_events[0][0]


@pytest.mark.parametrize(
    ("g", "a", "amplitude"), [(9.81, 3.0, 0.1), (9.81, 9.81, 0.8), (1.0, 30.0, 0.5)]
)
def test_period_against_the_car_frame_equation(g, a, amplitude):
    expected = _integrated_period(1.0, g, a, amplitude)
    assert theory.period(1.0, g, a, amplitude) == pytest.approx(expected, rel=1e-9)
    # the small-oscillation limit is the book's 2 pi sqrt(L / sqrt(g^2 + a^2))
    small = _integrated_period(1.0, g, a, 1e-4)
    assert theory.small_oscillation_period(1.0, g, a) == pytest.approx(small, rel=1e-8)


def test_textbook_number():
    # a = g: g_eff = sqrt 2 g, T0 = 2 pi sqrt(L/(sqrt 2 g)) = 1.6869 s for L = 1 m
    assert theory.small_oscillation_period(1.0, 9.81, 9.81) == pytest.approx(1.68689, abs=1e-5)


POINTS = [
    {},
    {"acceleration": 0.0, "amplitude": 0.5},
    {"acceleration": 30.0, "g": 1.0, "length": 0.1, "amplitude": 1.0, "periods": 3},
    {"acceleration": 9.81, "length": 10.0, "amplitude": 0.01, "periods": 20},
]


@pytest.mark.parametrize(
    "values", POINTS, ids=lambda v: ",".join(f"{k}={x:g}" for k, x in v.items()) or "defaults"
)
def test_simulation_within_the_derived_tolerances(values):
    result = compare.run(SYSTEM, values)
    failed = [(q.name, q.error, q.tolerance) for q in result.graded if not q.passed]
    assert not failed


def test_the_swing_centre_moves_with_the_acceleration_not_the_amplitude():
    angles = [
        {q.name: q.simulated for q in compare.run(SYSTEM, {"amplitude": amp}).quantities}[
            "equilibrium_angle"
        ]
        for amp in (0.05, 0.9)
    ]
    assert angles[0] == pytest.approx(angles[1], abs=1e-8)
    assert angles[0] == pytest.approx(math.atan(3.0 / 9.81), abs=1e-8)
    still = compare.run(SYSTEM, {"acceleration": 0.0})
    centre = next(q for q in still.quantities if q.name == "equilibrium_angle")
    assert abs(centre.simulated) <= centre.tolerance  # the extrema's 1e-9, nothing more


def test_period_converges_at_rk4_order():
    study = compare.convergence(SYSTEM)
    assert study.observed_order == pytest.approx(4.0, abs=0.3)


@pytest.mark.parametrize(
    ("values", "match"),
    [
        ({"acceleration": -1.0}, "acceleration"),
        ({"periods": 2.5}, "whole number"),
        ({"amplitude": 2.0}, "amplitude"),
    ],
)
def test_refusals(values, match):
    with pytest.raises(InputError, match=match):
        SYSTEM.params(values)


def test_the_car_speeds_rounding_grows_with_the_steps_not_their_root(registry):
    """At a = 30 m/s^2 over 64x the default run (N = 65 641) the fitted acceleration was
    off by 5.5e-11 m/s^2 against the sqrt(N) walk's 1.8e-11: the speed's rounding is of one
    sign under a constant increment, eps a N/4 at worst on the slope (0.126 eps a N here)."""
    system = registry.get("dalembert")
    p = system.params({"acceleration": 30.0})
    result = compare.run(system, {"acceleration": 30.0}, duration=64 * system.duration(p))
    q = next(q for q in result.quantities if q.name == "car_acceleration")
    assert q.passed, (q.error, q.tolerance)
    assert q.error > 2e-11  # the sqrt(N) walk's tolerance, 1.8e-11, would fail it
