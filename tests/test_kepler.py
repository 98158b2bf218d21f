"""Planetary motion: the closed forms against independent checks, the simulation against
them, and why the force goes through mjcb_passive rather than xfrc_applied.

Tiers: analytic (the Earth's year, Kepler's equation, a DOP853 orbit at rtol 1e-12);
instantaneous (MuJoCo's acceleration at the perihelion is -mu/rp^2 toward the centre);
trajectory (several points, the period independent of the eccentricity); the applied-force
finding (a force held over RK4's four stages costs RK4 its order).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
from scipy import integrate

from analytic import kepler as theory
from labs.engine import compare
from labs.engine.build import build_model, initial_states
from labs.engine.forces import passive_forces

# ---- analytic tier -------------------------------------------------------------------------


def test_the_earths_year():
    # a = 1.496e11 m, G M_sun = 1.32712e20 m^3/s^2: 365.2 days (the sidereal year is 365.256)
    year = theory.period(1.32712e20, 1.496e11) / 86400
    assert year == pytest.approx(365.256, rel=1e-3)


def test_apsides_energy_and_momentum_are_consistent_at_the_perihelion():
    mu, a, e = 2.0, 1.5, 0.6
    rp, vp = theory.perihelion(a, e), theory.perihelion_speed(mu, a, e)
    assert vp**2 / 2 - mu / rp == pytest.approx(theory.energy(mu, a), rel=1e-14)
    assert rp * vp == pytest.approx(theory.angular_momentum(mu, a, e), rel=1e-14)
    assert theory.perihelion(a, e) + theory.aphelion(a, e) == pytest.approx(2 * a)
    assert theory.escape_speed(mu, rp) == pytest.approx(math.sqrt(2) * math.sqrt(mu / rp))
    with pytest.raises(ValueError):
        theory.aphelion(a, 1.0)


@pytest.mark.parametrize("e", [0.0, 0.5, 0.9])
def test_keplers_equation_orbit_matches_an_integration(e):
    mu, a = 1.0, 1.0
    period = theory.period(mu, a)
    times = np.linspace(0, period, 9)

    def rhs(t, y):
        r3 = (y[0] ** 2 + y[1] ** 2) ** 1.5
        return [y[2], y[3], -mu * y[0] / r3, -mu * y[1] / r3]

    start = [theory.perihelion(a, e), 0.0, 0.0, theory.perihelion_speed(mu, a, e)]
    solution = integrate.solve_ivp(
        rhs, (0, period), start, method="DOP853", rtol=1e-12, atol=1e-14, t_eval=times
    )
    x, y = theory.position(mu, a, e, times)
    np.testing.assert_allclose(x, solution.y[0], atol=1e-9)
    np.testing.assert_allclose(y, solution.y[1], atol=1e-9)
    # and after one period the orbit is back at the perihelion
    assert x[-1] == pytest.approx(theory.perihelion(a, e), abs=1e-12)


# ---- instantaneous tier --------------------------------------------------------------------


def test_the_attraction_at_the_perihelion(registry):
    system = registry.get("kepler")
    p = system.params({"mu": 3.0, "semi_major_axis": 2.0, "eccentricity": 0.4})
    model = build_model(system, p)
    data = mujoco.MjData(model)
    mujoco.mj_setState(
        model, data, initial_states(system, model, p)[0], mujoco.mjtState.mjSTATE_FULLPHYSICS
    )
    with passive_forces({id(model): lambda m, d: system.passive_force(m, d, p)}):
        mujoco.mj_forward(model, data)
    rp = theory.perihelion(2.0, 0.4)
    np.testing.assert_allclose(data.qacc, [-3.0 / rp**2, 0.0], rtol=1e-13, atol=1e-15)


# ---- trajectory tier -----------------------------------------------------------------------


POINTS = [
    {},
    {"eccentricity": 0.0},
    {"eccentricity": 0.05, "orbits": 1.0},
    {"eccentricity": 0.9, "orbits": 1.0},
    {"eccentricity": 0.2, "orbits": 20.0},
    {"mu": 50.0, "semi_major_axis": 0.2, "eccentricity": 0.7},
    {"mu": 0.1, "semi_major_axis": 10.0, "eccentricity": 0.3, "orbits": 1.0},
]


def test_kepler_at_several_points(registry):
    system = registry.get("kepler")
    for values in POINTS:
        result = compare.run(system, values)
        failed = [(q.name, q.error, q.tolerance) for q in result.quantities if not q.passed]
        assert not failed, (values, failed)


def test_the_period_does_not_depend_on_the_eccentricity(registry):
    """Kepler's third law: T depends on a alone. The periods measured at e = 0 ... 0.8
    agree with each other within the sum of their tolerances."""
    system = registry.get("kepler")
    results = compare.run_many(
        system, [{"eccentricity": e, "orbits": 2.0} for e in (0.0, 0.2, 0.4, 0.6, 0.8)]
    )
    periods = [next(q for q in r.quantities if q.name == "period") for r in results]
    reference = periods[0]
    for q in periods[1:]:
        assert abs(q.simulated - reference.simulated) / reference.simulated <= (
            q.tolerance + reference.tolerance
        )


# ---- why mjcb_passive ----------------------------------------------------------------------


def _orbit_energy_error(registry, dt: float, *, held: bool) -> float:
    """|E - E0|/|E0| after one orbit (e = 0.5), the attraction either evaluated at every
    RK4 stage (mjcb_passive) or computed once a step and held (xfrc_applied)."""
    system = registry.get("kepler")
    p = system.params({"orbits": 1.0})
    model = build_model(system, p, timestep=dt)
    data = mujoco.MjData(model)
    mujoco.mj_setState(
        model, data, initial_states(system, model, p)[0], mujoco.mjtState.mjSTATE_FULLPHYSICS
    )
    steps = round(theory.period(1.0, 1.0) / dt)

    def energy():
        return 0.5 * float(data.qvel @ data.qvel) - 1.0 / float(np.hypot(*data.qpos))

    start = energy()
    body = model.body("planet").id
    if held:
        for _ in range(steps):
            x, y = data.qpos
            pull = 1.0 / (x * x + y * y) ** 1.5
            data.xfrc_applied[body, :3] = [-pull * x, -pull * y, 0.0]
            mujoco.mj_step(model, data)
    else:
        with passive_forces({id(model): lambda m, d: system.passive_force(m, d, p)}):
            for _ in range(steps):
                mujoco.mj_step(model, data)
    return abs(energy() - start) / abs(start)


def test_a_force_held_over_the_step_costs_rk4_its_order(registry):
    """Held over the four stages, the force makes RK4 first order: halving the step about
    halves the energy error (measured 1.77x from dt = 2e-3 to 1e-3: 2.3 % and 1.3 % an
    orbit); evaluated at every stage the error falls by 2^4 or more (measured 27x, to
    3.6e-14), and is over 1000x smaller at the same step."""
    held = [_orbit_energy_error(registry, dt, held=True) for dt in (0.002, 0.001)]
    staged = [_orbit_energy_error(registry, dt, held=False) for dt in (0.002, 0.001)]
    assert 1.5 < held[0] / held[1] < 2.5
    assert staged[0] / staged[1] > 14
    assert held[1] > 1000 * staged[1]
