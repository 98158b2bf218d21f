"""The cathode-ray tube: the closed forms against a DOP853 integration of the fringed field,
the simulation against them, what the step grid buys, refusals."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
from scipy import integrate

from analytic import cathode_ray_tube as theory
from labs.engine import compare
from labs.engine.build import build_model, initial_states
from labs.engine.errors import InputError
from labs.engine.forces import passive_forces


@pytest.mark.parametrize("fringe", [0.005, 0.01, 0.002])
def test_the_fringed_path_matches_an_integration(fringe):
    va, vd, length, gap, qm = 800.0, 30.0, 0.03, 0.006, 2.0
    v0 = theory.launch_speed(qm, va)
    pull = qm * vd / gap

    def rhs(t, y):
        return [y[1], pull * theory.field_profile(v0 * t - fringe / 2, length, fringe)]

    # to the field's end; the straight drift beyond it is checked from the slope there
    x = np.array([0.0, length / 2, length, length + fringe / 2])
    times = (x + fringe / 2) / v0
    solution = integrate.solve_ivp(
        rhs,
        (0, times[-1]),
        [0, 0],
        method="DOP853",
        rtol=1e-12,
        atol=1e-16,
        t_eval=times,
        max_step=fringe / v0 / 20,
    )
    expected = theory.deflection_along(x, vd, va, length, gap, fringe)
    np.testing.assert_allclose(expected, solution.y[0], rtol=1e-9, atol=1e-15)
    # the slope after the field and the spot on the screen are the sharp plates'
    slope = solution.y[1][-1] / v0
    assert slope == pytest.approx(theory.exit_slope(vd, va, length, gap), rel=1e-9)
    screen = 0.2 - length / 2
    spot = solution.y[0][-1] + slope * (0.2 - x[-1])
    assert spot == pytest.approx(theory.screen_deflection(vd, va, length, gap, screen), rel=1e-9)
    assert theory.deflection_along([0.2], vd, va, length, gap, fringe)[0] == pytest.approx(
        spot, rel=1e-9
    )
    # the plates' end: the book's y1 plus c w^2 V_d/(2 d V_a), c = 1/144
    assert theory.fringe_constant() == pytest.approx(1 / 144, rel=1e-12)
    assert expected[2] - theory.sharp_exit_deflection(vd, va, length, gap) == pytest.approx(
        vd * fringe**2 / (288 * gap * va), rel=1e-9
    )


def test_the_sharp_path_and_textbook_numbers():
    # an electron through 1000 V: v0 = sqrt(2 e V/m) = 1.8755e7 m/s
    assert theory.launch_speed(1.602176634e-19 / 9.1093837e-31, 1000.0) == pytest.approx(
        1.8755e7, rel=1e-4
    )
    # 2 cm plates 5 mm apart at 50 V, screen 20 cm on, 1000 V gun: D = l L V_d/(2 d V_a) = 2 cm
    assert theory.screen_deflection(50, 1000, 0.02, 0.005, 0.2) == pytest.approx(0.02)
    # the sharp path's straight part extends back to the plates' centre
    y = theory.sharp_deflection_along(np.array([0.02, 0.12]), 50, 1000, 0.02, 0.005)
    slope = (y[1] - y[0]) / 0.1
    assert y[0] - slope * 0.01 == pytest.approx(0.0, abs=1e-15)
    assert y[0] == pytest.approx(theory.sharp_exit_deflection(50, 1000, 0.02, 0.005))


def test_the_pull_between_the_plates(registry):
    system = registry.get("cathode_ray_tube")
    p = system.params({"plate_voltage": 40.0, "charge_to_mass": 3.0})
    model = build_model(system, p)
    data = mujoco.MjData(model)
    mujoco.mj_setState(
        model, data, initial_states(system, model, p)[0], mujoco.mjtState.mjSTATE_FULLPHYSICS
    )
    with passive_forces({id(model): lambda mm, dd: system.passive_force(mm, dd, p)}):
        mujoco.mj_forward(model, data)
        assert data.qacc[1] == 0.0  # the launch, where the rising fringe starts
        data.qpos[0] = p.plate_length / 2
        mujoco.mj_forward(model, data)
        # q E/m = 3 * 40/0.005 across the tube, nothing along it
        np.testing.assert_allclose(data.qacc, [0.0, 3.0 * 40.0 / 0.005], rtol=1e-14)
        data.qpos[0] = p.plate_length  # the plates' end: half the field
        mujoco.mj_forward(model, data)
        assert data.qacc[1] == pytest.approx(0.5 * 3.0 * 40.0 / 0.005, rel=1e-12)


POINTS = [
    {},
    {"plate_voltage": 0.1},
    {"fringe_ratio": 2.0},
    {"fringe_ratio": 64.0, "screen_distance": 1.0},
    {"accelerating_voltage": 1e5, "plate_voltage": 1000.0, "plate_length": 0.2, "plate_gap": 0.05},
    {"accelerating_voltage": 10.0, "plate_voltage": 0.5, "charge_to_mass": 0.01},
    {"plate_length": 0.005, "plate_gap": 0.001, "screen_distance": 0.01, "charge_to_mass": 100.0},
]


def test_cathode_ray_tube_at_several_points(registry):
    system = registry.get("cathode_ray_tube")
    for values in POINTS:
        result = compare.run(system, values)
        failed = [(q.name, q.error, q.tolerance) for q in result.quantities if not q.passed]
        assert not failed, (values, failed)


def test_the_spot_is_linear_in_the_plate_voltage_and_free_of_q_over_m(registry):
    system = registry.get("cathode_ray_tube")
    points = [{"plate_voltage": v} for v in (10.0, 20.0, 40.0)] + [
        {"plate_voltage": 10.0, "charge_to_mass": 50.0}
    ]
    spots = [
        {q.name: q.simulated for q in r.quantities}["screen_deflection"]
        for r in compare.run_many(system, points)
    ]
    assert spots[1] == pytest.approx(2 * spots[0], rel=1e-12)
    assert spots[2] == pytest.approx(4 * spots[0], rel=1e-12)
    assert spots[3] == pytest.approx(spots[0], rel=1e-12)


def test_a_step_off_the_fringes_grid_costs_the_exactness(registry):
    # 3 % off the grid, the fringes' ends fall inside steps: the slope and the spot, exact
    # to round-off on the grid, are off by 1e-9, above their round-off tolerances
    system = registry.get("cathode_ray_tube")
    p = system.params({})
    on = {q.name: q for q in compare.run(system, {}).quantities}
    off = {
        q.name: q for q in compare.run(system, {}, timestep=system.timestep(p) * 1.03).quantities
    }
    for name in ("screen_deflection", "exit_angle"):
        assert on[name].error < 1e-13
        assert off[name].error > 1e-10 > on[name].tolerance / 2
        assert not off[name].passed


def test_the_gap_to_sharp_plates_closes_as_the_fringe_squared(registry):
    study = compare.convergence(registry.get("cathode_ray_tube"))
    assert study.passed
    assert study.observed_order == pytest.approx(-2.0, abs=1e-3)


def test_refusals(registry):
    system = registry.get("cathode_ray_tube")
    with pytest.raises(InputError, match="into a plate"):
        system.params({"plate_voltage": 200.0})
    with pytest.raises(InputError, match="screen_distance"):
        system.params({"screen_distance": 0.01, "plate_length": 0.05})
    with pytest.raises(InputError, match="whole number"):
        system.params({"fringe_ratio": 4.5})
    assert math.isfinite(system.timestep(system.params({})))
