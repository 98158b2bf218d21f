"""Unbalanced rotors (7.10): the bearing reactions, static and dynamic.

Tiers: analytic (the reactions from d(m v_cm)/dt and dH/dt computed independently, by
finite differences of the rotating centre of mass and moment of momentum; the textbook's
numbers); instantaneous (MuJoCo's sensors at a written rate and acceleration against the
closed forms, to round-off); simulation (several points within their derived tolerances,
the spin-up's RK4 order, the w^2 law over a sweep); the check can fail (a rotor whose
product of inertia is wrong by its sign).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from analytic import unbalanced_rotor as theory
from labs.catalog import registry
from labs.engine import compare
from labs.engine.build import build_model
from labs.engine.errors import InputError

SYSTEM = registry().get("unbalanced_rotor")


def _rotation(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def test_reactions_from_finite_differences_of_the_momenta():
    # the rotor turns by phi(t) with rate w and acceleration alpha: differentiate m v_cm and
    # H in the world numerically, then express them in the rotor's frame at t
    m, e, w0, alpha = 2.0, 0.005, 50.0, 30.0
    tensor = np.array([[0.006, 0.0, -5e-4], [0.0, 0.006, 0.0], [-5e-4, 0.0, 0.01]])

    def state(t):
        phi, w = w0 * t + alpha * t**2 / 2, w0 + alpha * t
        rot = _rotation(phi)
        v_cm = rot @ np.array([0.0, e * w, 0.0])  # e along the rotor's x, v = w z x r
        h = rot @ tensor @ np.array([0.0, 0.0, w])
        return m * v_cm, h

    dt = 1e-6
    (p1, h1), (p0, h0) = state(dt), state(-dt)
    force = _rotation(0.0).T @ (p1 - p0) / (2 * dt)
    moment = (h1 - h0) / (2 * dt)
    np.testing.assert_allclose(
        force[:2], theory.static_force(m, e, np.array([w0]), np.array([alpha]))[0], rtol=1e-7
    )
    np.testing.assert_allclose(
        moment[:2],
        theory.dynamic_moment(-5e-4, 0.0, np.array([w0]), np.array([alpha]))[0],
        rtol=1e-7,
    )


def test_textbook_numbers():
    assert theory.steady_force(2.0, 0.005, 100.0) == pytest.approx(100.0)
    assert theory.steady_couple(-5e-4, 0.0, 100.0) == pytest.approx(5.0)
    assert theory.bearing_reaction(5.0, 0.2) == pytest.approx(25.0)
    t = np.array([0.0, 0.1, 1.0])
    np.testing.assert_allclose(theory.spin(100.0, 0.1, t), 100 * (1 - np.exp(-t / 0.1)), rtol=1e-15)


def test_the_sensors_read_the_closed_forms_at_a_written_state():
    p = SYSTEM.params()
    model = build_model(SYSTEM, p)
    data = mujoco.MjData(model)
    data.qvel[:] = [60.0, 60.0]
    data.ctrl[:] = p.spin
    mujoco.mj_forward(model, data)
    alpha = data.qacc.copy()
    # the motors: alpha = (w_f - w)/tau
    np.testing.assert_allclose(alpha, [(100.0 - 60.0) / 0.1] * 2, rtol=1e-12)
    force = data.sensor("static_force").data
    np.testing.assert_allclose(
        force[:2],
        theory.static_force(2.0, 0.005, np.array([60.0]), alpha[:1])[0],
        rtol=1e-12,
    )
    moment = data.sensor("dynamic_torque").data
    np.testing.assert_allclose(
        moment[:2],
        theory.dynamic_moment(-5e-4, 0.0, np.array([60.0]), alpha[1:])[0],
        rtol=1e-12,
    )
    # the dynamic rotor's centre of mass is on the axis: no force
    assert np.max(np.abs(data.sensor("dynamic_force").data)) < 1e-12


POINTS = [
    {},
    {"spin": 1000.0, "spin_up_time": 0.01},
    {"spin": 1.0, "spin_up_time": 10.0, "time_constants": 2},
    {"mass": 100.0, "offset": 0.05, "product_of_inertia": 2e-3, "bearing_spacing": 0.05},
]


@pytest.mark.parametrize(
    "values", POINTS, ids=lambda v: ",".join(f"{k}={x:g}" for k, x in v.items()) or "defaults"
)
def test_simulation_within_the_derived_tolerances(values):
    result = compare.run(SYSTEM, values)
    failed = [(q.name, q.error, q.tolerance) for q in result.graded if not q.passed]
    assert not failed


def test_the_reactions_grow_as_the_square_of_the_rate():
    # one step for both (the default step follows the rate through its estimate's
    # 1/(w tau) term): the runs end at the same time, the spin-up's same fraction
    step = SYSTEM.timestep(SYSTEM.params({"spin": 200.0}))
    results = compare.run_many(SYSTEM, [{"spin": 50.0}, {"spin": 200.0}], timestep=step)
    forces = [next(q.simulated for q in r.quantities if q.name == "steady_force") for r in results]
    assert forces[1] / forces[0] == pytest.approx(16.0, rel=1e-6)


def test_a_wrong_product_of_inertia_fails_the_couple():
    # the check can fail: the dynamic rotor built with +J_xz instead of -J_xz turns the
    # couple over, and its curve leaves the closed form by twice its size
    class Flipped(type(SYSTEM)):
        def edit(self, spec, p):
            super().edit(spec, p)
            spec.body("dynamic_rotor").fullinertia = [0.006, 0.006, 0.01, 0.0, 5e-4, 0.0]

    result = compare.run(Flipped.__new__(Flipped))
    curve = next(q for q in result.quantities if q.name == "dynamic_couple_curve")
    assert not curve.passed and curve.simulated > 1.9


def test_spin_up_converges_at_rk4_order():
    study = compare.convergence(SYSTEM)
    assert study.observed_order == pytest.approx(4.0, abs=0.3)


@pytest.mark.parametrize(
    ("values", "match"),
    [
        ({"offset": 0.1}, "offset"),
        ({"time_constants": 2.5}, "whole number"),
        ({"spin": 0.0}, "spin"),
        ({"axial_inertia": 1.0}, "A \\+ B >= C"),
    ],
)
def test_refusals(values, match):
    with pytest.raises(InputError, match=match):
        SYSTEM.params(values)
