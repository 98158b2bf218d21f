"""Projectile with linear drag: the closed forms against independent checks, the lab's
simulation against them, the applied-force engine (mjcb_passive) it relies on.

Tiers: analytic (textbook numbers, the drag-free limit, scipy DOP853 integrations of
m a = -m g - c v at rtol 1e-12); instantaneous (MuJoCo's acceleration at t = 0 with the
drag installed); trajectory (several parameter points, the best angle found by a sweep of
simulations); invariants (the drag-free bound); refusals.
"""

from __future__ import annotations

import math

import mpmath
import mujoco
import numpy as np
import pytest
from sampling import random_points
from scipy import integrate

from analytic import projectile as theory
from labs.engine import compare
from labs.engine.build import build_model, initial_states
from labs.engine.errors import InputError
from labs.engine.forces import passive_forces

G = 9.81


def integrate_flight(speed, angle, drag, mass, g=G):
    """(time of flight, range, apex height) from DOP853 on m a = -m g e_z - c v."""
    k = drag / mass

    def rhs(t, y):
        return [y[2], y[3], -k * y[2], -g - k * y[3]]

    def landing(t, y):
        return y[1]

    landing.terminal = True
    landing.direction = -1

    def apex(t, y):
        return y[3]

    state = [0.0, 0.0, speed * math.cos(angle), speed * math.sin(angle)]
    solution = integrate.solve_ivp(
        rhs,
        (0, 10 * (2 * speed / g + 1)),
        state,
        method="DOP853",
        rtol=1e-12,
        atol=1e-14,
        events=(landing, apex),
        # the start sits on z = 0: the landing event is searched from just after it
        first_step=1e-6,
    )
    landed = solution.t_events[0][-1]
    return landed, solution.y_events[0][-1][0], solution.y_events[1][0][1]


# ---- analytic tier -------------------------------------------------------------------------


def test_drag_free_textbook_numbers():
    # 20 m/s at 45 degrees, g = 9.81: R = 400/9.81, T = 40 sin(pi/4)/9.81, H = R/4
    assert theory.range_free(20, math.pi / 4, G) == pytest.approx(400 / 9.81, rel=1e-15)
    assert theory.flight_time_free(20, math.pi / 4, G) == pytest.approx(
        40 * math.sqrt(0.5) / 9.81, rel=1e-15
    )
    assert theory.apex_free(20, math.pi / 4, G) == pytest.approx(100 / 9.81, rel=1e-15)
    # complementary angles share a range
    assert theory.range_free(20, 0.3, G) == pytest.approx(
        theory.range_free(20, math.pi / 2 - 0.3, G), rel=1e-14
    )


@pytest.mark.parametrize("drag", [1e-12, 1e-7, 1e-4])
def test_weak_drag_tends_to_the_drag_free_flight(drag):
    # first-order corrections are of size k T, k = c/m: their bound here is 10 k T
    args = (20.0, 0.9, G, drag, 1.0)
    bound = 10 * drag * theory.flight_time_free(20.0, 0.9, G)
    assert theory.flight_time(*args) == pytest.approx(
        theory.flight_time_free(20.0, 0.9, G), rel=bound
    )
    assert theory.range_drag(*args) == pytest.approx(theory.range_free(20.0, 0.9, G), rel=bound)
    assert theory.apex(*args) == pytest.approx(theory.apex_free(20.0, 0.9, G), rel=bound)
    assert theory.range_drag(*args) < theory.range_free(20.0, 0.9, G)


@pytest.mark.parametrize(
    ("speed", "angle", "drag", "mass"),
    [
        (20.0, math.pi / 4, 0.5, 1.0),
        (10.0, 0.3, 5.0, 1.0),
        (50.0, 1.5, 2.0, 1.0),
        (5.0, 1.0, 1e-3, 2.0),
    ],
)
def test_closed_forms_match_an_integration(speed, angle, drag, mass):
    landed, distance, height = integrate_flight(speed, angle, drag, mass)
    args = (speed, angle, G, drag, mass)
    assert theory.flight_time(*args) == pytest.approx(landed, rel=1e-10)
    assert theory.range_drag(*args) == pytest.approx(distance, rel=1e-10)
    assert theory.apex(*args) == pytest.approx(height, rel=1e-10)


def test_the_lambert_form_agrees_where_the_drag_is_not_weak():
    for drag in (0.05, 0.5, 5.0, 40.0):
        args = (20.0, 0.8, G, drag, 1.0)
        assert theory.flight_time_lambert(*args) == pytest.approx(
            theory.flight_time(*args), rel=1e-12
        )


def test_best_angle_is_45_degrees_without_drag_and_falls_with_it():
    assert theory.best_angle(20.0, G, 0.0, 1.0) == pytest.approx(math.pi / 4, abs=1e-15)
    assert theory.best_angle(20.0, G, 1e-9, 1.0) == pytest.approx(math.pi / 4, abs=1e-7)
    angles = [theory.best_angle(20.0, G, c, 1.0) for c in (0.1, 0.5, 2.0, 10.0)]
    assert all(a < b for a, b in zip(angles[1:], angles[:-1], strict=True))
    # the optimum's derivative vanishes: a central difference of the range there
    best, step = angles[1], 1e-4
    slope = (
        theory.range_drag(20.0, best + step, G, 0.5, 1.0)
        - theory.range_drag(20.0, best - step, G, 0.5, 1.0)
    ) / (2 * step)
    assert abs(slope) < 1e-6


def test_position_lands_at_the_range_and_peaks_at_the_apex():
    args = (20.0, math.pi / 4, G, 0.5, 1.0)
    landed = theory.flight_time(*args)
    x, z = theory.position(*args, np.array([landed, theory.apex_time(*args)]))
    assert z[0] == pytest.approx(0.0, abs=1e-13)
    assert x[0] == pytest.approx(theory.range_drag(*args), rel=1e-15)
    assert z[1] == pytest.approx(theory.apex(*args), rel=1e-14)


def exact_flight(speed, angle, g, drag, mass):
    """(time of flight, range, apex height) in 50-digit arithmetic (mpmath), from the
    same closed forms: the root of F(u) = beta (1 - e^{-u}) - u, u = k T, by Newton from
    u = beta (F is concave with F(0) = 0 and F(beta) < 0, so the iterates fall to the root
    from above); an independent evaluation, not an independent derivation."""
    with mpmath.workdps(50):
        v0, a, g, c, m = (mpmath.mpf(x) for x in (speed, angle, g, drag, mass))
        vx, vz = v0 * mpmath.cos(a), v0 * mpmath.sin(a)
        k = c / m
        if k == 0:
            return 2 * vz / g, 2 * vx * vz / g, vz**2 / (2 * g)
        e = k * vz / g
        beta = 1 + e
        u = beta
        for _ in range(500):
            step = (beta * -mpmath.expm1(-u) - u) / (beta * mpmath.exp(-u) - 1)
            u -= step
            if abs(step) < mpmath.mpf(10) ** -45 * u:
                break
        else:
            raise AssertionError("Newton did not converge")
        return u / k, vx / k * -mpmath.expm1(-u), vz**2 / g * (e - mpmath.log1p(e)) / e**2


#: float64's unit round-off, 2^-52
EPS = 2.0**-52


@pytest.mark.parametrize(("count", "seed"), [(4, 919), (2, 922)])
def test_closed_forms_keep_their_digits_at_the_hunted_points(registry, count, seed):
    """The lead's hunt: (919, 0), a 3.3 ms flight with k T = 1.1e-3, and (922, 0), a flat
    2.4-degree throw with k v_z0/g = 1.2e-3, both just above where the old series of
    (e^{-u} - 1 + u)/u^2 and (eps - ln(1 + eps))/eps^2 stopped (1e-3): their direct forms
    lost eps/u there, and the closed forms were off by 6.2e-14 (time of flight, range) and
    8.9e-14 (apex), the simulation not (it is within 3e-16 of the 40-digit values). Now
    every closed form is within 3 ulps of the 40-digit one."""
    values = random_points(registry.get("projectile"), count, seed)[0]
    args = tuple(values[k] for k in ("speed", "angle", "g", "drag", "mass"))
    closed = (theory.flight_time(*args), theory.range_drag(*args), theory.apex(*args))
    for value, exact in zip(closed, exact_flight(*args), strict=True):
        assert abs(value - float(exact)) <= 3 * EPS * abs(float(exact))


def test_closed_forms_keep_their_digits_over_the_range(registry):
    """120 seeded in-range points: every closed form within 3 ulps of its 40-digit value
    (measured: at most 2.1 ulps on the time of flight, 2.8 on the range, 1.8 on the apex,
    over 600 points; 338, 339 and 659 ulps before the series were extended)."""
    system = registry.get("projectile")
    worst = 0.0
    for seed in range(60):
        for values in random_points(system, 2, seed):
            if values["drag"] / values["mass"] * values["speed"] / values["g"] > 20:
                continue  # refused by the lab (MAX_DRAG_NUMBER)
            args = tuple(values[k] for k in ("speed", "angle", "g", "drag", "mass"))
            closed = (theory.flight_time(*args), theory.range_drag(*args), theory.apex(*args))
            for value, exact in zip(closed, exact_flight(*args), strict=True):
                worst = max(worst, abs(value - float(exact)) / abs(float(exact)))
    assert worst <= 3 * EPS


@pytest.mark.parametrize(("count", "seed"), [(4, 919), (2, 922)])
def test_the_hunted_points_pass_at_round_off(registry, count, seed):
    """Both points pass, each quantity within 4 ulps of its prediction (they failed at
    6.2e-14 and 8.9e-14 against tolerances of 3.8e-14 and 3.9e-14: the closed forms')."""
    system = registry.get("projectile")
    result = compare.run(system, random_points(system, count, seed)[0])
    for q in result.quantities:
        assert q.passed, (q.name, q.error, q.tolerance)
        assert q.error <= 4 * EPS, (q.name, q.error)


#: the drag-free flight's derived worst-case round-off over eps N (labs/engine/tolerance.py:
#: half an ulp per coordinate a step, linear in N), and a flat allowance for the landing's
#: Hermite root, the clock and the increments' roundings (a few eps)
DRAG_FREE_ROUNDOFF = {"range": 11 / 24, "time_of_flight": 5 / 24, "apex_height": 1 / 3}
FLAT_ULPS = 8


@pytest.mark.parametrize("refine", [1, 10, 100])
def test_drag_free_round_off_is_within_its_derived_worst_case(registry, refine):
    """Without drag RK4 is exact on the parabola: what is left against the 40-digit closed
    forms is the state's rounding, at most 11/24, 5/24 and 1/3 eps N (range, time of flight,
    apex) plus a few eps. Measured over 16 points at N = 400 to 40 000: at most 0.17, 0.058
    and 0.088 eps N, the same at every N (not sqrt(N)); roundoff's 4 eps N bounds it."""
    system = registry.get("projectile")
    for seed in range(4):
        values = {**random_points(system, 1, seed)[0], "drag": 0.0}
        p = system.params(values)
        result = compare.run(system, values, timestep=system.timestep(p) / refine)
        nstep = math.ceil(system.duration_for(p, result.timestep) / result.timestep)
        args = tuple(values[k] for k in ("speed", "angle", "g", "drag", "mass"))
        flight, distance, height = (float(x) for x in exact_flight(*args))
        exact = {"range": distance, "time_of_flight": flight, "apex_height": height}
        for q in result.quantities:
            error = abs(q.simulated - exact[q.name]) / exact[q.name]
            bound = (DRAG_FREE_ROUNDOFF[q.name] * nstep + FLAT_ULPS) * EPS
            assert error <= bound, (seed, refine, q.name, error / (EPS * nstep))
            assert q.tolerance >= bound, (seed, refine, q.name)


# ---- the applied-force engine --------------------------------------------------------------


def test_the_drag_acts_on_the_acceleration_at_every_evaluation(registry):
    """qacc = -g e_z - (c/m) v at the launch, with the lab's force installed; none without."""
    system = registry.get("projectile")
    p = system.params({"drag": 2.0, "mass": 0.5})
    model = build_model(system, p)
    state = initial_states(system, model, p)[0]
    data = mujoco.MjData(model)
    mujoco.mj_setState(model, data, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    velocity = data.qvel.copy()
    with passive_forces({id(model): lambda m, d: system.passive_force(m, d, p)}):
        mujoco.mj_forward(model, data)
        np.testing.assert_allclose(data.qacc, [0.0, -G] - 4.0 * velocity, rtol=1e-12, atol=1e-12)
    mujoco.mj_forward(model, data)
    np.testing.assert_allclose(data.qacc, [0.0, -G], atol=1e-12)


def test_the_previous_callback_is_restored_even_on_error():
    seen = []

    def outer(model, data):
        seen.append(model)

    # compiled first: a Python callback installed during compile is called with a model
    # the bindings cannot hand over, and the compile fails
    model = mujoco.MjModel.from_xml_string(
        "<mujoco><worldbody><body><joint type='slide'/><geom size='0.1'/></body>"
        "</worldbody></mujoco>"
    )
    data = mujoco.MjData(model)
    mujoco.set_mjcb_passive(outer)
    try:
        with pytest.raises(RuntimeError), passive_forces({}):
            # a model the table does not hold is passed on to the previous callback
            mujoco.mj_forward(model, data)
            assert seen
            raise RuntimeError("inside the block")
        assert mujoco.get_mjcb_passive() is outer
    finally:
        mujoco.set_mjcb_passive(None)


def test_a_run_leaves_no_callback_behind(registry):
    assert mujoco.get_mjcb_passive() is None
    compare.run(registry.get("projectile"))
    assert mujoco.get_mjcb_passive() is None


# ---- trajectory tier -----------------------------------------------------------------------


POINTS = [
    {},
    {"drag": 0.0},
    {"drag": 5.0, "angle": 0.3},
    {"drag": 0.01, "speed": 100.0},
    {"drag": 1.9, "mass": 0.1, "speed": 10.0},
    {"drag": 2.0, "speed": 50.0, "angle": 1.5},
    {"drag": 0.5, "speed": 3.0, "angle": 0.02},
    {"drag": 50.0, "mass": 100.0, "speed": 0.1, "angle": 1.55},
]


def test_projectile_at_several_points(registry):
    results = [compare.run(registry.get("projectile"), values) for values in POINTS]
    for values, result in zip(POINTS, results, strict=True):
        failed = [(q.name, q.error, q.tolerance) for q in result.quantities if not q.passed]
        assert not failed, (values, failed)


def test_without_drag_the_parabola_is_exact_to_roundoff(registry):
    result = compare.run(registry.get("projectile"), {"drag": 0.0})
    for q in result.quantities:
        assert q.error < 1e-14, q.name


def test_the_tolerance_estimate_is_the_error_within_a_factor_of_two(registry):
    """rk4_error_estimates is the leading term itself: measured/estimated in [0.5, 2]."""
    from labs.particles.projectile import rk4_error_estimates

    system = registry.get("projectile")
    for values in ({}, {"drag": 5.0, "angle": 0.3}, {"speed": 100.0, "drag": 0.05}):
        result = compare.run(system, values)
        estimates = rk4_error_estimates(system.params(values), result.timestep)
        for q in result.quantities:
            assert 0.5 < q.error / estimates[q.name] < 2, (values, q.name)


def test_range_with_drag_stays_below_the_drag_free_bound(registry):
    system = registry.get("projectile")
    angles = np.linspace(0.1, 1.5, 8)
    results = compare.run_many(system, [{"angle": float(a)} for a in angles])
    for angle, result in zip(angles, results, strict=True):
        simulated = next(q.simulated for q in result.quantities if q.name == "range")
        assert simulated < theory.range_free(20.0, angle, G)


def test_the_best_angle_found_by_a_sweep_of_simulations(registry):
    """The range's maximum over simulated launches at 0.01 rad spacing, refined by the
    parabola through the three best: its own error is about spacing^2 R'''/(3 R'') ~ 1e-5
    rad; the same fit of the closed form's ranges on the same grid bounds it."""
    system = registry.get("projectile")
    angles = np.arange(0.55, 0.70, 0.01)
    results = compare.run_many(system, [{"angle": float(a)} for a in angles])
    ranges = np.array(
        [next(q.simulated for q in r.quantities if q.name == "range") for r in results]
    )

    def vertex(values):
        i = int(np.argmax(values))
        a, b, c = values[i - 1 : i + 2]
        return angles[i] + 0.01 * 0.5 * (a - c) / (a - 2 * b + c)

    exact = [theory.range_drag(20.0, float(a), G, 0.5, 1.0) for a in angles]
    best = theory.best_angle(20.0, G, 0.5, 1.0)
    assert vertex(ranges) == pytest.approx(vertex(exact), abs=1e-6)
    assert vertex(ranges) == pytest.approx(best, abs=abs(vertex(exact) - best) + 1e-6)
    assert abs(vertex(exact) - best) < 5e-5
    assert best < math.pi / 4 - 0.1


# ---- refusals ------------------------------------------------------------------------------


def test_drag_too_strong_for_a_flight_is_refused(registry):
    with pytest.raises(InputError, match="terminal speeds"):
        registry.get("projectile").params({"drag": 50.0, "mass": 0.01})


def test_the_tool_refuses_bad_input_without_a_traceback(dynlab):
    result = dynlab("run", "projectile", "--set", "drag=40", "--set", "mass=0.02")
    assert result.code == 2
    assert "terminal speeds" in result.stderr and "Traceback" not in result.stderr
