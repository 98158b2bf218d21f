"""Charged particle in uniform B, and crossed E and B: the closed forms against a DOP853
integration of m a = q (E + v x B), the simulation against them, refusals."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
from scipy import integrate

from analytic import charged_particle as theory
from labs.engine import compare
from labs.engine.build import build_model, initial_states
from labs.engine.errors import InputError
from labs.engine.forces import passive_forces


@pytest.mark.parametrize(("electric", "speed"), [(0.0, 1.0), (0.4, 1.0), (3.0, 1.0)])
def test_the_trochoid_matches_an_integration(electric, speed):
    q, m, b = 2.0, 0.5, 1.5
    w = q * b / m

    def rhs(t, y):
        return [y[2], y[3], q / m * y[3] * b, q / m * (electric - y[2] * b)]

    times = np.linspace(0, 2 * theory.cyclotron_period(q, m, b), 17)
    solution = integrate.solve_ivp(
        rhs, (0, times[-1]), [0, 0, speed, 0], method="DOP853", rtol=1e-12, atol=1e-14, t_eval=times
    )
    x, y = theory.position(q, m, b, speed, electric, times)
    np.testing.assert_allclose(x, solution.y[0], atol=1e-10)
    np.testing.assert_allclose(y, solution.y[1], atol=1e-10)
    assert theory.cyclotron_period(q, m, b) == pytest.approx(2 * math.pi / w)
    # the width of the path is twice the radius
    assert np.ptp(solution.y[1]) == pytest.approx(
        2 * theory.gyration_radius(q, m, b, speed, electric), rel=1e-2
    )


def test_textbook_numbers_for_an_electron():
    # an electron (9.109e-31 kg, 1.602e-19 C) at 1e6 m/s in 1 mT: r = 5.686 mm, T = 35.7 ns
    m, q = 9.1093837e-31, 1.602176634e-19
    assert theory.gyration_radius(q, m, 1e-3, 1e6) == pytest.approx(5.686e-3, rel=1e-3)
    assert theory.cyclotron_period(q, m, 1e-3) == pytest.approx(35.72e-9, rel=1e-3)
    assert theory.drift_speed(1e3, 1e-3) == 1e6


def test_the_lorentz_force_at_the_launch(registry):
    system = registry.get("charged_particle")
    p = system.params({"charge": 2.0, "mass": 0.5, "field": 1.5, "electric": 0.7})
    model = build_model(system, p)
    data = mujoco.MjData(model)
    mujoco.mj_setState(
        model, data, initial_states(system, model, p)[0], mujoco.mjtState.mjSTATE_FULLPHYSICS
    )
    with passive_forces({id(model): lambda mm, dd: system.passive_force(mm, dd, p)}):
        mujoco.mj_forward(model, data)
    # v = (1, 0): q (E + v x B)/m = (0, q (E - v B)/m)
    np.testing.assert_allclose(data.qacc, [0.0, 2.0 * (0.7 - 1.5) / 0.5], atol=1e-13)


POINTS = [
    {},
    {"electric": 0.0},
    {"electric": 3.0},
    {"periods": 50.0},
    {"speed": 0.01, "electric": 0.0},
    {"charge": 100.0, "mass": 0.01, "field": 100.0, "speed": 100.0, "electric": 100.0},
    {"charge": 0.01, "mass": 100.0, "field": 0.01, "speed": 0.01, "electric": 0.0},
    {"speed": 0.2, "electric": 1.0, "field": 2.0, "periods": 1.0},
]


def test_charged_particle_at_several_points(registry):
    system = registry.get("charged_particle")
    for values in POINTS:
        result = compare.run(system, values)
        failed = [(q.name, q.error, q.tolerance) for q in result.quantities if not q.passed]
        assert not failed, (values, failed)


def test_the_period_does_not_depend_on_the_speed_and_the_radius_grows_with_it(registry):
    system = registry.get("charged_particle")
    results = compare.run_many(system, [{"speed": v, "electric": 0.0} for v in (0.5, 1.0, 2.0)])
    sim = [{q.name: q.simulated for q in r.quantities} for r in results]
    for s in sim[1:]:
        assert s["period"] == pytest.approx(sim[0]["period"], rel=1e-12)
    assert sim[1]["radius"] == pytest.approx(2 * sim[0]["radius"], rel=1e-9)
    assert sim[2]["radius"] == pytest.approx(4 * sim[0]["radius"], rel=1e-9)


def test_a_launch_at_the_drift_speed_is_refused(registry):
    with pytest.raises(InputError, match="drift"):
        registry.get("charged_particle").params({"speed": 0.41, "electric": 0.4})


#: the lead's hunt, random_points(system, 2, 926)[0]: a slow gyration (qB/m = 1.6e-5 rad/s)
#: under a fast drift (E/B = 9557 m/s) carries the particle 4.0e10 m in 10.5 periods, past
#: MuJoCo's mjMAXVAL 1e10 (mjWARN_BADQPOS stopped the run); now refused before the run
HUNTED_DRIFT = {
    "charge": 0.03742793173627633,
    "mass": 23.968879764247845,
    "field": 0.010325052903066427,
    "electric": 98.67745293392429,
    "speed": 26.783351486228987,
    "periods": 10.456869291963638,
}


def test_a_drift_past_mujocos_largest_coordinate_is_refused(registry):
    system = registry.get("charged_particle")
    assert mujoco.mjMAXVAL == 1e10  # the limit the refusal names
    with pytest.raises(InputError, match="periods = 10.4569: the particle drifts 4.04e"):
        compare.run(system, HUNTED_DRIFT)
    # two periods stay under it (1.6e10 m -> 0.78e10 m) and pass
    result = compare.run(system, {**HUNTED_DRIFT, "periods": 2.0})
    assert result.passed, [(q.name, q.error, q.tolerance) for q in result.quantities]
