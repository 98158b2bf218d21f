"""A lumped bar striking a wall (8.3): contact time and rebound.

Tiers: analytic (the modal solution of the lumped impact against scipy's solve_ivp on the
piecewise-linear equations; its approach to the continuum's 2L/c and v as the lumps
multiply, and the wall's compliance lengthening the contact); instantaneous (MuJoCo's
mass matrix and forces, the wall a dead-band tendon spring, against the lumped bar's);
simulation (points within their derived tolerances, RK4's order); refusals.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from scipy import integrate

from analytic import bar_waves as theory
from labs.catalog import registry
from labs.engine import compare
from labs.engine.build import build_model
from labs.engine.errors import InputError

SYSTEM = registry().get("bar_impact")


def test_modal_solution_against_direct_integration():
    n, k, m, kappa, v = 10, 400.0, 0.1, 1.0, 1.0
    k_matrix, m_matrix = theory.free_free_lumped_matrices(k, m, n, 0.0)
    masses = np.diag(m_matrix)

    def rhs(t, y):
        u, w = y[: n + 1], y[n + 1 :]
        force = -k_matrix @ u
        force[0] += kappa * k * max(0.0, -u[0])
        return np.concatenate([w, force / masses])

    def leaves(t, y):
        return y[0] if t > 1e-9 else -1.0

    leaves.terminal, leaves.direction = True, 1
    y0 = np.concatenate([np.zeros(n + 1), -v * np.ones(n + 1)])
    solution = integrate.solve_ivp(
        rhs, (0, 1.0), y0, method="DOP853", rtol=1e-12, atol=1e-15, events=leaves
    )
    end = float(solution.t_events[0][0])
    speed = float(masses @ solution.y_events[0][0][n + 1 :] / masses.sum())
    contact, exit_speed = theory.lumped_impact(k, m, n, kappa * k, v)
    assert contact == pytest.approx(end, rel=1e-9)
    assert exit_speed == pytest.approx(speed, rel=1e-9)


def test_the_lumped_impact_approaches_the_continuum():
    length, c = 1.0, 5000.0
    gaps, losses = [], []
    for n in (25, 50, 100, 200):
        k, m = n * n * c * c / length**2, 1.0  # sqrt(k/m) = N c/L
        contact, speed = theory.lumped_impact(k, m, n, k, 1.0)
        gaps.append(contact / theory.continuum_contact_time(length, c) - 1)
        losses.append(1 - speed)
    assert all(g > 0 for g in gaps) and all(a > b for a, b in zip(gaps[:-1], gaps[1:], strict=True))
    assert all(loss > 0 for loss in losses) and losses[-1] < 0.005
    # a softer wall spring lengthens the contact
    k = 100**2 * c * c
    soft, _ = theory.lumped_impact(k, 1.0, 100, 0.25 * k, 1.0)
    stiff, _ = theory.lumped_impact(k, 1.0, 100, 1.0 * k, 1.0)
    assert soft > stiff


def test_mujoco_forces_are_the_lumped_bars_and_the_walls():
    p = SYSTEM.params({"lumps": 30, "wall_stiffness": 0.5})
    model = build_model(SYSTEM, p)
    data = mujoco.MjData(model)
    n = 30
    k = theory.lump_stiffness(p.youngs_modulus, 1e-4, p.length, n)
    m = theory.lump_mass(p.density, 1e-4, p.length, n)
    k_matrix, m_matrix = theory.free_free_lumped_matrices(k, m, n, 0.5 * k)
    data.qpos[:] = np.random.default_rng(5).normal(scale=1e-6, size=n + 1)
    data.qpos[0] = -2e-6  # pressed into the wall: the wall spring acts
    mujoco.mj_forward(model, data)
    full = np.zeros((n + 1, n + 1))
    mujoco.mj_fullM(model, data, full)
    np.testing.assert_allclose(full, m_matrix, rtol=1e-14, atol=0)
    np.testing.assert_allclose(
        data.qfrc_passive, -k_matrix @ data.qpos, rtol=0, atol=1e-9 * k * 1e-6
    )
    # off the wall (u_0 > 0) the wall's spring is slack: the bar's own springs only
    data.qpos[0] = 2e-6
    mujoco.mj_forward(model, data)
    free, _ = theory.free_free_lumped_matrices(k, m, n, 0.0)
    np.testing.assert_allclose(data.qfrc_passive, -free @ data.qpos, rtol=0, atol=1e-9 * k * 1e-6)


POINTS = [{}, {"lumps": 25, "wall_stiffness": 1.25}, {"lumps": 80, "wall_stiffness": 0.25}]


@pytest.mark.parametrize(
    "values", POINTS, ids=lambda v: ",".join(f"{k}={x:g}" for k, x in v.items()) or "defaults"
)
def test_simulation_within_the_derived_tolerances(values):
    result = compare.run(SYSTEM, values)
    failed = [(q.name, q.error, q.tolerance) for q in result.graded if not q.passed]
    assert not failed
    shown = {q.name: q for q in result.quantities if not q.graded}
    assert shown["contact_time_continuum"].simulated > shown["contact_time_continuum"].predicted
    assert 0.98 < shown["restitution"].simulated < 1


def test_contact_time_converges_at_rk4_order():
    study = compare.convergence(SYSTEM)
    assert study.observed_order == pytest.approx(4.0, abs=0.3)


@pytest.mark.parametrize(("values", "match"), [({"wall_stiffness": 1.5}, "wall_stiffness")])
def test_refusals(values, match):
    with pytest.raises(InputError, match=match):
        SYSTEM.params(values)


def test_the_wall_force_drawn_is_the_wall_springs():
    # the view's plot and the report's curve: kappa k max(0, -u_0), read from the wall's
    # own tendon, positive only while the leading node is in the wall
    p = SYSTEM.params({"wall_stiffness": 0.5})
    result = compare.run(SYSTEM, {"wall_stiffness": 0.5})
    (traj,) = result.trajectories
    force = SYSTEM.time_history(result.trajectories, p)["wall force"]["simulated"]
    k = theory.lump_stiffness(p.youngs_modulus, 1e-4, p.length, int(p.lumps))
    np.testing.assert_allclose(force, 0.5 * k * np.maximum(0.0, -traj.qpos[:, 0]), rtol=1e-15)
    assert force.max() > 0 and force[-1] == 0
