"""Gas pressure: the soft wall's closed form against an integration and the book's limit,
the one-bounce error constant the tolerances rest on, the simulation against the closed
form, the ideal gas (no sphere-sphere contacts), the seeded draw, refusals."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
from scipy import integrate

from analytic import gas_pressure as theory
from labs.engine import compare
from labs.engine.build import build_model, initial_states
from labs.engine.errors import InputError
from labs.particles import gas_pressure as lab


def test_the_soft_wall_force_matches_an_integration():
    # one particle between two linear-spring walls, DOP853; the impulse on the wall x = L
    # over whole periods, from the spring force k (x - (L - r)) integrated in time
    side, radius, speed, contact_time = 1.0, 0.1, 2.0, 0.05
    k = (math.pi / contact_time) ** 2

    def rhs(t, y):
        x = y[0]
        push = -k * (x - (side - radius)) if x > side - radius else 0.0
        if x < radius:
            push = k * (radius - x)
        right = k * (x - (side - radius)) if x > side - radius else 0.0
        return [y[1], push, right]

    period = theory.soft_wall_period(np.array([speed]), side, radius, contact_time)[0]
    # start at the middle, moving right: whole periods from there end there too
    solution = integrate.solve_ivp(
        rhs,
        (0, 5 * period),
        [side / 2, speed, 0.0],
        method="DOP853",
        rtol=1e-12,
        atol=1e-13,
        max_step=contact_time / 50,
    )
    x, v, impulse = solution.y[:, -1]
    assert x == pytest.approx(side / 2, abs=1e-8) and v == pytest.approx(speed, rel=1e-8)
    force = theory.soft_wall_forces(1.0, np.array([speed]), side, radius, contact_time)[0]
    assert impulse / (5 * period) == pytest.approx(force, rel=1e-8)
    assert force == pytest.approx(speed**2 / ((side - 2 * radius) + contact_time * speed))


def test_the_soft_wall_tends_to_the_book():
    # isotropic velocities (v_x^2 = v^2/3 exactly), points and hard walls: the book's p
    velocities = np.array([[1.0, 1.0, 1.0], [-2.0, 2.0, -2.0]])
    book = theory.book_pressure(2, 3.0, float((velocities**2).sum(axis=1).mean()), 8.0)
    gaps = []
    for scale in (1e-2, 1e-3, 1e-4):
        soft = theory.soft_wall_pressure(3.0, velocities[:, 0], 2.0, scale, scale)
        gaps.append(abs(soft / book - 1))
    assert gaps[-1] < 1e-4
    for coarse, fine in zip(gaps, gaps[1:], strict=False):
        assert coarse / fine == pytest.approx(10.0, rel=1e-2)  # first order in r and t_c


def _one_bounce(steps_per_contact: int, phase: float) -> float:
    # v^2 after / before of one particle bounced off the lab's wall, its touch-down a
    # fraction ``phase`` of a step before a sample
    contact_time = 0.01
    k = (math.pi / contact_time) ** 2
    h = contact_time / steps_per_contact
    wall = (
        f'limited="true" range="-1 0.95" solreflimit="{-k} 0" solimplimit="0.99 0.99 0.001 0.5 2"'
    )
    xml = f"""<mujoco><option timestep="{h}" integrator="RK4" gravity="0 0 0"
      tolerance="1e-15" iterations="50"><flag contact="disable"/></option><worldbody>
      <body><joint type="slide" axis="1 0 0" {wall}/><joint type="slide" axis="0 1 0"/>
        <joint type="slide" axis="0 0 1"/>
        <inertial pos="0 0 0" mass="1" diaginertia="1e-6 1e-6 1e-6"/>
        <geom type="sphere" size="0.05" contype="0" conaffinity="0" mass="0"/></body>
      </worldbody></mujoco>"""
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    data.qpos[0] = 0.95 - (3 + phase) * h
    data.qvel[0] = 1.0
    for _ in range(int(6 + 1.5 * steps_per_contact)):
        mujoco.mj_step(model, data)
    assert data.qpos[0] < 0.95 and data.qvel[0] < 0  # out of the wall, going back
    return data.qvel[0] ** 2 - 1.0


def test_one_bounce_changes_the_energy_by_at_most_the_constant_at_order_four():
    worst = {}
    for steps in (20, 40):
        w_h = math.pi / steps
        changes = [_one_bounce(steps, phase) for phase in np.linspace(0, 1, 9)[:-1]]
        worst[steps] = max(abs(c) for c in changes) / w_h**4
        assert worst[steps] <= lab.BOUNCE_ENERGY
    # the measured constants, 0.0351 and 0.0316 (the lab's comment): order 4, not 2 or 5
    assert worst[40] / worst[20] == pytest.approx(1.0, abs=0.2)
    assert worst[40] > 0.5 * lab.BOUNCE_ENERGY


POINTS = [
    {},
    {"particles": 39, "seed": 7},
    {"side": 3.0, "contact_time": 0.03, "radius": 0.2, "speed_scale": 2.0, "mass": 0.1},
]


def test_gas_pressure_at_several_points(registry):
    system = registry.get("gas_pressure")
    for values in POINTS:
        result = compare.run(system, values)
        failed = [(q.name, q.error, q.tolerance) for q in result.quantities if not q.passed]
        assert not failed, (values, failed)


def test_the_gas_is_ideal_and_the_wall_pushes_with_the_stiffness_asked_for(registry):
    system = registry.get("gas_pressure")
    p = system.params({"particles": 3})
    model = build_model(system, p)
    data = mujoco.MjData(model)
    mujoco.mj_setState(
        model, data, initial_states(system, model, p)[0], mujoco.mjtState.mjSTATE_FULLPHYSICS
    )
    # two particles at the same place, 1 mm into the wall x = L, the third 9 mm clear of
    # it and overlapping them: no force between particles, and the wall's push (the x
    # slides' limits, one constraint each) k times the overlap on each of the two
    inside = p.side - p.radius + 1e-3
    data.qpos[:] = [inside, 0.5, 0.5, inside, 0.5, 0.5, inside - 0.01, 0.5, 0.5]
    data.qvel[:] = 0
    mujoco.mj_forward(model, data)
    assert data.ncon == 0 and data.nefc == 2
    k = (math.pi / p.contact_time) ** 2
    expected = np.zeros(9)
    expected[[0, 3]] = -k * 1e-3
    np.testing.assert_allclose(data.qacc, expected, rtol=1e-9, atol=1e-9)


def test_the_draw_is_seeded(registry):
    system = registry.get("gas_pressure")
    first = lab._draw(system.params({"seed": 5}))[1]
    again = lab._draw(system.params({"seed": 5}))[1]
    other = lab._draw(system.params({"seed": 6}))[1]
    np.testing.assert_array_equal(first, again)
    assert not np.allclose(first, other)
    assert np.all(np.abs(first) >= lab.SLOWEST)
    # each draw and its cyclic permutations: the book's <v_x^2> = <v^2>/3 holds exactly
    assert (first[:, 0] ** 2).sum() == pytest.approx((first**2).sum() / 3, rel=1e-15)


def test_refusals(registry, dynlab):
    system = registry.get("gas_pressure")
    with pytest.raises(InputError, match="multiple of 3"):
        system.params({"particles": 10})
    with pytest.raises(InputError, match="radius"):
        system.params({"radius": 0.3})
    with pytest.raises(InputError, match="sink"):
        system.params({"contact_time": 0.1, "radius": 0.01, "speed_scale": 5.0})
    done = dynlab("run", "gas_pressure", "--set", "radius=0.3")
    assert done.code == 2 and "Traceback" not in done.stderr
