"""The falling chain: the closed forms (the lumped chain against the continuous one), the
simulation against them, the table that holds what lands, and the two readings of the
table's force the lab's docstring compares: MuJoCo's soft limit, measured bouncing."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from analytic import falling_chain as theory
from labs.engine import compare


def _continuum_mean(length: float, mass: float, g: float, start: float, stop: float) -> float:
    # 3 rho g x with x = g t^2/2, averaged over [start, stop] by its antiderivative
    rho = mass / length
    return 3 * rho * g * g / 2 * (stop**3 - start**3) / 3 / (stop - start)


def test_the_links_land_in_free_fall():
    t = theory.landing_times(8, 2.0, 9.81)
    heights = (np.arange(8) + 0.5) * 2.0 / 8
    np.testing.assert_allclose(heights - 9.81 * t**2 / 2, 0.0, atol=1e-15)
    z = theory.lumped_positions(8, 2.0, 9.81, t)
    np.testing.assert_allclose(np.diag(z), 0.0, atol=1e-15)
    assert np.all(z[0, 1:] > 0)  # at the first landing the others still fall


def test_the_lumped_mean_force_against_a_brute_force_sum():
    # the impulses m v_k plus the weight on the table, summed on a fine grid
    links, length, mass, g = 7, 1.5, 2.0, 9.81
    start, stop = theory.window(links, length, g)
    t = theory.landing_times(links, length, g)
    grid = np.linspace(start, stop, 2_000_001)
    on_table = (grid[:, None] >= t[None, :]).sum(axis=1)
    weight = mass / links * g * np.trapezoid(on_table, grid) / (stop - start)
    arrivals = mass / links * g * t[(t >= start) & (t < stop)].sum() / (stop - start)
    assert theory.lumped_fallen_weight(links, length, mass, g, start, stop) == pytest.approx(
        weight, rel=1e-5
    )
    assert theory.lumped_mean_force(links, length, mass, g, start, stop) == pytest.approx(
        arrivals + weight, rel=1e-5
    )


def test_the_lumped_chain_tends_to_three_rho_g_x():
    length, mass, g = 1.0, 1.0, 9.81
    force_gaps, ratio_gaps = [], []
    for links in (10, 20, 40, 80):
        start, stop = theory.window(links, length, g)
        lumped = theory.lumped_mean_force(links, length, mass, g, start, stop)
        force_gaps.append(abs(lumped / _continuum_mean(length, mass, g, start, stop) - 1))
        ratio_gaps.append(abs(theory.lumped_force_ratio(links, length, g) - 3))
    # the mean force to the continuum's as N^-2, its ratio to the weight lying there as N^-4
    for coarse, fine in zip(force_gaps, force_gaps[1:], strict=False):
        assert coarse / fine == pytest.approx(4.0, rel=0.1)
    for coarse, fine in zip(ratio_gaps[1:], ratio_gaps[2:], strict=False):
        assert coarse / fine == pytest.approx(16.0, rel=0.1)
    assert ratio_gaps[-1] < 1e-8


def test_the_continuum_force_is_three_weights_then_the_chain_at_rest():
    t = np.array([0.1, 0.3, 0.5])
    force = theory.continuum_table_force(2.0, 1.0, 9.81, t)
    assert force[0] == pytest.approx(3 * 2.0 * 9.81 * 9.81 * 0.01 / 2)
    assert force[2] == pytest.approx(2.0 * 9.81)  # after sqrt(2 L/g) = 0.452 s


POINTS = [{}, {"links": 5, "length": 10.0, "g": 1.0}, {"mass": 0.01, "length": 0.1, "g": 30.0}]


def test_falling_chain_at_several_points(registry):
    system = registry.get("falling_chain")
    for values in POINTS:
        result = compare.run(system, values)
        failed = [(q.name, q.error, q.tolerance) for q in result.quantities if not q.passed]
        assert not failed, (values, failed)
        ratio = next(q for q in result.quantities if q.name == "force_ratio")
        assert ratio.simulated == pytest.approx(3.0, rel=3e-4)


def _default_run(registry, values=None):
    system = registry.get("falling_chain")
    p = system.params(values or {})
    point = compare._prepare(system, p, None, None, None)
    return system, p, compare.simulate_points(system, [point])[0][0]


def test_the_table_holds_what_lands(registry):
    # a landed link never comes back to the surface, and its speed dies on the table
    system, p, traj = _default_run(registry)
    links = int(p.links)
    landed_at = [int(np.nonzero(traj.qpos[:, k] <= 0)[0][0]) for k in range(links)]
    period = np.diff(theory.landing_times(links, p.length, p.g)).min()
    for k, i in enumerate(landed_at):
        assert np.all(traj.qpos[i:, k] < 0), k
        landing_speed = abs(traj.qvel[i - 1, k])
        later = traj.time >= traj.time[i] + period / 2
        assert np.abs(traj.qvel[later, k]).max() < 1e-12 * landing_speed, k


def test_a_force_plate_sampled_once_a_step_is_off_by_the_damper_jump(registry):
    # the callback's force law summed at the samples, against the momentum reading
    for links, low, high in ((5, 0.05, 0.2), (20, 0.01, 0.05)):
        system, p, traj = _default_run(registry, {"links": links})
        measured = system.measure([traj], p)["table_force"]
        force = system.time_history([traj], p)["table force"]["simulated"]
        start, stop = theory.window(links, p.length, p.g)
        inside = (traj.time >= start) & (traj.time < stop)
        plate = force[inside].sum() * traj.timestep / (stop - start)
        assert low < abs(plate / measured - 1) < high


def _limit_bounce(dampratio: float) -> float:
    # one link dropped 0.5 m onto a MuJoCo joint limit, solref (1 ms, dampratio), fixed
    # impedance 0.9-0.95: its largest upward speed after landing over its landing speed
    xml = f"""<mujoco><option timestep="2e-5" integrator="RK4"/><worldbody>
      <body><joint name="z" type="slide" axis="0 0 1" limited="true" range="0 2"
        solreflimit="0.001 {dampratio}" solimplimit="0.9 0.95 0.001 0.5 2"/>
      <inertial pos="0 0 0" mass="0.05" diaginertia="1e-6 1e-6 1e-6"/></body>
      </worldbody></mujoco>"""
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    data.qpos[0] = 0.5
    landing_speed, fastest_up = None, 0.0
    while data.time < 0.5:
        speed = -data.qvel[0]
        mujoco.mj_step(model, data)
        if landing_speed is None and data.qpos[0] <= 0:
            landing_speed = speed  # the speed at the last step in free fall
        if landing_speed is not None:
            fastest_up = max(fastest_up, data.qvel[0])
    return fastest_up / landing_speed


def test_a_mujoco_soft_limit_lets_a_landed_link_bounce():
    # measured 14 % critically damped, 1.4 % at damping ratio 4 (the lab's docstring)
    critical, overdamped = _limit_bounce(1.0), _limit_bounce(4.0)
    assert 0.07 < critical < 0.3
    assert 0.007 < overdamped < 0.03
