"""The rocket: the closed forms against a DOP853 integration of m v' = u mu - m g, the
simulation against them, and the two other ways of changing the mass that the lab's
docstring rejects, measured."""

from __future__ import annotations

import math
import time

import mujoco
import numpy as np
import pytest
from scipy import integrate

from analytic import rocket as theory
from labs.engine import compare
from labs.engine.build import build_model
from labs.engine.errors import InputError
from labs.engine.forces import passive_forces


@pytest.mark.parametrize("g", [0.0, 9.81])
def test_the_closed_forms_match_an_integration(g):
    u, mu, m0, r = 1500.0, 4.0, 500.0, 3.0

    def rhs(t, y):  # y = (z, v, m): m v' = u mu - m g, m' = -mu
        return [y[1], u * mu / y[2] - g, -mu]

    t_b = theory.burnout_time(mu, m0, r)
    assert t_b == pytest.approx((m0 - m0 / r) / mu)
    times = np.linspace(0, t_b, 9)
    solution = integrate.solve_ivp(
        rhs, (0, t_b), [0, 0, m0], method="DOP853", rtol=1e-12, atol=1e-9, t_eval=times
    )
    np.testing.assert_allclose(
        theory.height(u, mu, m0, g, times), solution.y[0], rtol=1e-9, atol=1e-7
    )
    np.testing.assert_allclose(
        theory.speed(u, mu, m0, g, times), solution.y[1], rtol=1e-10, atol=1e-9
    )
    assert solution.y[1][-1] == pytest.approx(theory.burnout_speed(u, mu, m0, r, g), rel=1e-10)
    if g == 0:
        assert solution.y[1][-1] == pytest.approx(u * math.log(r), rel=1e-10)
    else:
        v_b = solution.y[1][-1]
        assert theory.apex(u, mu, m0, r, g) == pytest.approx(solution.y[0][-1] + v_b**2 / (2 * g))


POINTS = [
    {},
    {"mass_ratio": 1.1},
    {"mass_ratio": 20.0},
    {"burn_rate": 100.0, "g": 30.0},
    {"exhaust_speed": 100.0, "burn_rate": 110.0, "launch_mass": 1000.0, "g": 10.0},
    {"launch_mass": 1.0, "burn_rate": 0.1, "exhaust_speed": 200.0, "g": 1.0},
]


def test_rocket_at_several_points(registry):
    system = registry.get("rocket")
    for values in POINTS:
        result = compare.run(system, values)
        failed = [(q.name, q.error, q.tolerance) for q in result.quantities if not q.passed]
        assert not failed, (values, failed)


def test_free_of_gravity_the_burn_rate_does_not_matter_and_under_g_it_does(registry):
    system = registry.get("rocket")
    slow, fast = compare.run_many(system, [{"burn_rate": 10.0}, {"burn_rate": 40.0}])
    s = {q.name: q.simulated for q in slow.quantities}
    f = {q.name: q.simulated for q in fast.quantities}
    assert f["free_burnout_speed"] == pytest.approx(s["free_burnout_speed"], rel=1e-8)
    # a 4x faster burn loses a quarter of g t_b: 9.81 * 75 * 3/4 = 552 m/s gained
    assert f["burnout_speed"] - s["burnout_speed"] == pytest.approx(9.81 * 75 * 0.75, rel=1e-6)


def _burn(model, data, force, steps):
    with passive_forces({id(model): force}):
        for _ in range(steps):
            mujoco.mj_step(model, data)


def test_the_jump_at_burnout_needs_its_mean(registry):
    # the lab's callback against the same thrust cut off sharply (off once t >= t_b):
    # the step that ends at t_b then misses a(t_b) h/6 of the speed
    system = registry.get("rocket")
    p = system.params({})
    model = build_model(system, p)
    t_b = 75.0
    h = model.opt.timestep
    steps = round(t_b / h) + 4
    pull_b = p.exhaust_speed * p.burn_rate / (p.launch_mass / p.mass_ratio)

    def sharp(m, d):
        if d.time < t_b:
            d.qfrc_passive[0] += (
                m.body_mass[1]
                * p.exhaust_speed
                * p.burn_rate
                / (p.launch_mass - p.burn_rate * d.time)
            )

    speeds = []
    for force in (lambda m, d: system.passive_force(m, d, p), sharp):
        data = mujoco.MjData(model)
        _burn(model, data, force, steps)
        speeds.append(data.qvel[0])
    exact = theory.rocket_equation(p.exhaust_speed, p.mass_ratio)
    assert abs(speeds[0] - exact) / exact < 1e-8
    # sharp: the last burn step's final stage may fall on either side of t_b by round-off
    assert abs(speeds[1] - exact) == pytest.approx(pull_b * h / 6, rel=1e-3)


def test_writing_the_body_mass_during_the_run_changes_nothing(registry):
    # MuJoCo builds the mass matrix from what the compiler derived: a body_mass written
    # after compiling is not read, outside the callback either
    system = registry.get("rocket")
    p = system.params({})
    model = build_model(system, p)
    data = mujoco.MjData(model)
    steps = round(75.0 / model.opt.timestep)

    def with_mass_written(m, d):
        m.body_mass[1] = p.launch_mass - p.burn_rate * min(d.time, 75.0)
        d.qfrc_passive[0] += p.exhaust_speed * p.burn_rate  # the thrust u mu itself

    probe = mujoco.MjData(model)
    model.body_mass[1] = p.launch_mass / 2
    mujoco.mj_forward(model, probe)
    assert probe.M[0] == pytest.approx(p.launch_mass)  # the mass matrix kept m0
    model.body_mass[1] = p.launch_mass
    _burn(model, data, with_mass_written, steps)
    # the body accelerated as if it kept m0: u mu t_b/m0 = 1500 m/s, not u ln r = 2773
    assert model.body_mass[1] == pytest.approx(p.launch_mass / p.mass_ratio)  # written
    assert data.qvel[0] == pytest.approx(
        p.exhaust_speed * p.burn_rate * 75.0 / p.launch_mass, rel=1e-6
    )


def test_recompiling_each_step_is_first_order_and_costs_a_compile(registry):
    # the mass held over each step (its value at the step's start), recompiled through MjSpec
    system = registry.get("rocket")
    p = system.params({})
    errors, costs = [], []
    exact = theory.rocket_equation(p.exhaust_speed, p.mass_ratio)
    for steps in (16, 32):
        h = 75.0 / steps
        v = 0.0
        spent = 0.0
        for n in range(steps):
            spec = mujoco.MjSpec.from_file(str(system_model_path()))
            spec.option.timestep = h
            spec.body("free_rocket").mass = p.launch_mass - p.burn_rate * n * h
            start = time.perf_counter()
            model = spec.compile()
            spent += time.perf_counter() - start
            data = mujoco.MjData(model)
            data.qvel[0] = v
            data.qfrc_applied[0] = p.exhaust_speed * p.burn_rate
            mujoco.mj_step(model, data)
            v = data.qvel[0]
        errors.append(abs(v - exact) / exact)
        costs.append(spent / steps)
    assert errors[0] / errors[1] == pytest.approx(2.0, rel=0.1)  # first order
    assert errors[1] > 1e-3  # against the lab's 1.4e-9 at its 64 steps
    assert min(costs) > 1e-5  # a compile a step: tens of microseconds at least


def system_model_path():
    from checkout import CHECKOUT

    return CHECKOUT / "models" / "particles" / "rocket.xml"


def test_refusals(registry):
    with pytest.raises(InputError, match="thrust"):
        registry.get("rocket").params({"burn_rate": 0.1})


def test_a_coast_too_long_for_the_step_is_refused(registry):
    with pytest.raises(InputError, match="coast"):
        registry.get("rocket").params(
            {"launch_mass": 1.0, "burn_rate": 0.1, "exhaust_speed": 5000.0, "g": 0.5}
        )
