"""Hard-sphere scattering through MuJoCo's soft contact: the soft sphere's closed form
against a DOP853 integration, the hard-sphere limit, the simulation against them, the
contact's stiffness as MuJoCo applies it, refusals."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
from scipy import integrate

from analytic import hard_sphere_scattering as theory
from labs.engine import compare
from labs.engine.build import build_model, initial_states
from labs.engine.errors import InputError


@pytest.mark.parametrize("impact", [0.0, 0.3, 0.8])
def test_the_soft_sphere_matches_an_integration(impact):
    radius, speed, contact_time = 1.2, 2.0, 0.02
    k = theory.stiffness(contact_time)

    def rhs(t, y):
        r = math.hypot(y[0], y[1])
        push = k * (radius - r) / r if r < radius else 0.0
        return [y[2], y[3], push * y[0], push * y[1]]

    start = -math.sqrt(radius**2 - impact**2)
    inside = theory.soft_contact_duration(impact, radius, speed, contact_time)
    solution = integrate.solve_ivp(
        rhs,
        (0, inside),
        [start, impact, speed, 0.0],
        method="DOP853",
        rtol=1e-12,
        atol=1e-14,
        max_step=contact_time / 200,
        dense_output=True,
    )
    x, y, vx, vy = solution.y[:, -1]
    assert math.hypot(x, y) == pytest.approx(radius, abs=1e-9)  # back at the surface
    assert math.atan2(vy, vx) == pytest.approx(
        theory.soft_sphere_deflection(impact, radius, speed, contact_time), abs=1e-9
    )
    times = np.linspace(0, inside, 2001)
    r = np.hypot(*solution.sol(times)[:2])
    assert r.min() == pytest.approx(
        theory.soft_closest_approach(impact, radius, speed, contact_time), rel=1e-7
    )


def test_the_hard_sphere_limit_and_its_cross_section():
    radius = 2.0
    # theta = 2 acos(b/R): pi head-on, pi/2 at b = R/sqrt(2), 0 grazing
    assert theory.hard_sphere_deflection(0.0, radius) == pytest.approx(math.pi)
    assert theory.hard_sphere_deflection(radius / math.sqrt(2), radius) == pytest.approx(
        math.pi / 2
    )
    assert theory.hard_sphere_deflection(radius, radius) == 0.0
    # isotropic: b |db/dtheta| / sin(theta) = R^2/4 at every angle
    b = np.linspace(0.1, 1.9, 7)
    theta = theory.deflection_curve(b, radius)
    dbdtheta = radius / 2 * np.sin(theta / 2)
    np.testing.assert_allclose(
        b * dbdtheta / np.sin(theta), theory.hard_sphere_cross_section(radius)
    )
    # the soft sphere tends to it, short by v0 t_c b/R^2 to first order in t_c
    for contact_time in (1e-3, 1e-4):
        soft = theory.soft_sphere_deflection(1.0, radius, 3.0, contact_time)
        gap = theory.hard_sphere_deflection(1.0, radius) - soft
        assert gap == pytest.approx(3.0 * contact_time * 1.0 / radius**2, rel=5 * contact_time)


def test_the_contact_pushes_with_the_stiffness_asked_for(registry):
    system = registry.get("hard_sphere_scattering")
    p = system.params({"contact_time": 0.005})
    model = build_model(system, p)
    data = mujoco.MjData(model)
    mujoco.mj_setState(
        model, data, initial_states(system, model, p)[0], mujoco.mjtState.mjSTATE_FULLPHYSICS
    )
    radius = p.particle_radius + p.target_radius
    overlap = 1e-3
    direction = np.array([-0.6, 0.8])
    data.qpos[:] = [*((radius - overlap) * direction), 0.0]
    data.qvel[:] = 0
    mujoco.mj_forward(model, data)
    # k (pi/t_c)^2 times the overlap, along the line of centres
    k = (math.pi / 0.005) ** 2
    np.testing.assert_allclose(data.qacc, [*(k * overlap * direction), 0.0], rtol=1e-9)
    data.qpos[:] = [direction[0] * (radius - overlap), 0.0, direction[1] * (radius - overlap)]
    mujoco.mj_forward(model, data)
    np.testing.assert_allclose(
        data.qacc, [k * overlap * direction[0], 0.0, k * overlap * direction[1]], rtol=1e-9
    )


POINTS = [
    {},
    {"impact_parameter": 0.0},
    {"impact_parameter": 0.95},
    {"contact_time": 1e-3, "speed": 0.1},
    {"speed": 3.0, "contact_time": 0.003, "particle_radius": 0.5, "target_radius": 2.0},
    {"particle_radius": 1.0, "target_radius": 10.0, "impact_parameter": 2.0, "contact_time": 0.1},
]


def test_hard_sphere_scattering_at_several_points(registry):
    system = registry.get("hard_sphere_scattering")
    for values in POINTS:
        result = compare.run(system, values)
        failed = [(q.name, q.error, q.tolerance) for q in result.quantities if not q.passed]
        assert not failed, (values, failed)


def test_the_gap_to_hard_spheres_closes_as_the_contact_time(registry):
    study = compare.convergence(registry.get("hard_sphere_scattering"))
    assert study.passed
    assert study.observed_order == pytest.approx(1.0, abs=0.01)


def test_a_release_off_the_step_grid_costs_the_order(registry):
    # the step 3 % longer: the release's kink falls inside a step, an O(h^2) error
    system = registry.get("hard_sphere_scattering")
    p = system.params({})
    off = compare.run(system, {}, timestep=system.timestep(p) * 1.03)
    deflection = {q.name: q for q in off.quantities}["deflection"]
    assert not deflection.passed
    assert deflection.error > 10 * deflection.tolerance


def test_refusals(registry):
    system = registry.get("hard_sphere_scattering")
    with pytest.raises(InputError, match="impact_parameter"):
        system.params({"impact_parameter": 0.99})
    with pytest.raises(InputError, match="sink"):
        system.params({"contact_time": 0.1, "speed": 5.0})
