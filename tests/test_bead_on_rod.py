"""Bead on a uniformly rotating rod: the closed forms against a DOP853 integration of the
bead's equations in polar coordinates, MuJoCo's accelerations at the release, the
simulation against the closed forms, the rod's rate held by the armature, refusals."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
from scipy import integrate

from analytic import bead_on_rod as theory
from labs.engine import compare
from labs.engine.build import build_model, initial_states
from labs.engine.errors import InputError


def test_closed_forms_match_an_integration_in_the_inertial_frame():
    """In inertial polar coordinates, theta = w t imposed: r'' = r w^2 and the push across
    the rod is m (r theta'' + 2 r' theta') = 2 m w r'."""
    r0, w, m = 0.1, 1.3, 2.0
    times = np.linspace(0, 2.0, 9)
    solution = integrate.solve_ivp(
        lambda t, y: [y[1], w * w * y[0]],
        (0, 2.0),
        [r0, 0.0],
        method="DOP853",
        rtol=1e-12,
        atol=1e-15,
        t_eval=times,
    )
    np.testing.assert_allclose(theory.distance(r0, w, times), solution.y[0], rtol=1e-10)
    np.testing.assert_allclose(
        theory.radial_speed(r0, w, times), solution.y[1], rtol=1e-9, atol=1e-15
    )
    np.testing.assert_allclose(
        theory.side_force(m, r0, w, times), 2 * m * w * solution.y[1], rtol=1e-9, atol=1e-15
    )
    assert theory.time_to_reach(r0, w, r0 * math.cosh(1.7)) == pytest.approx(1.7 / w)


def test_the_accelerations_at_the_release(registry):
    """r'' = w^2 r0 along the rod, and the rod's rate does not change."""
    system = registry.get("bead_on_rod")
    p = system.params({"rate": 2.0, "start": 0.3, "mass": 0.5, "at_time": 1.0})
    model = build_model(system, p)
    data = mujoco.MjData(model)
    mujoco.mj_setState(
        model, data, initial_states(system, model, p)[0], mujoco.mjtState.mjSTATE_FULLPHYSICS
    )
    mujoco.mj_forward(model, data)
    assert data.joint("slide").qacc[0] == pytest.approx(4.0 * 0.3, rel=1e-12)
    assert abs(data.joint("spin").qacc[0]) < 1e-12


POINTS = [
    {},
    {"at_time": 0.001},
    {"at_time": 0.1},
    {"rate": 100.0, "at_time": 0.03},
    {"rate": 0.1, "at_time": 20.0},
    {"start": 1.0, "rod_length": 10.0, "at_time": 2.9, "mass": 100.0},
]


def test_bead_on_rod_at_several_points(registry):
    system = registry.get("bead_on_rod")
    for values in POINTS:
        result = compare.run(system, values)
        failed = [(q.name, q.error, q.tolerance) for q in result.quantities if not q.passed]
        assert not failed, (values, failed)


def test_a_timestep_off_the_reading_time_is_interpolated_within_tolerance(registry):
    system = registry.get("bead_on_rod")
    for at_time in (0.1, 1.0, 2.9):
        result = compare.run(system, {"at_time": at_time}, timestep=0.0237)
        failed = [(q.name, q.error, q.tolerance) for q in result.quantities if not q.passed]
        assert not failed, (at_time, failed)


def test_the_side_force_is_the_coriolis_force_at_every_sample(registry):
    """The force sensor's push across the rod is 2 m w r' of the recorded r' throughout."""
    system = registry.get("bead_on_rod")
    result = compare.run(system, {"mass": 3.0, "rate": 1.5, "at_time": 1.5})
    traj = result.trajectories[0]
    np.testing.assert_allclose(
        traj.sensor("rod_push")[:, 1],
        2 * 3.0 * traj.sensor("rate") * traj.sensor("r_rate"),
        rtol=1e-9,
        atol=1e-14,
    )


def test_leaving_the_rod_is_refused(registry):
    system = registry.get("bead_on_rod")
    with pytest.raises(InputError, match="leaves the end of the rod"):
        system.params({"at_time": 3.7})
    with pytest.raises(InputError, match="start"):
        system.params({"start": 1.0, "rod_length": 0.5})


#: a heavy bead read early (the hunt's point, random_points(system, 2, seed=913)[0], and
#: the heavy corner): the rest of the run's errors are round-off, so the side force's
#: error is the armature's shortfall m r^2/I alone (2.2e-11, 1.0e-10), which its tolerance
#: left out (6.2e-14) until it counted it
HEAVY_EARLY_POINTS = [
    {
        "rate": 13.95019926892741,
        "start": 0.8424929005992764,
        "rod_length": 3.3008872746247144,
        "mass": 31.301297995879523,
        "at_time": 0.0012102984094646645,
    },
    {"mass": 100.0, "start": 1.0, "rod_length": 10.0, "rate": 0.1, "at_time": 0.01},
]


@pytest.mark.parametrize("values", HEAVY_EARLY_POINTS)
def test_the_side_force_is_short_by_the_armatures_give(registry, values):
    """MuJoCo's rod slows as the bead moves out ((I + m r^2) w is kept): the push falls
    short of 2 m w r' by m r^2/I (+ the rate's own fall), measured within 1 % here."""
    from labs.particles.bead_on_rod import armature_push_deficit

    system = registry.get("bead_on_rod")
    result = compare.run(system, values)
    assert result.passed, [(q.name, q.error, q.tolerance) for q in result.quantities]
    force = next(q for q in result.quantities if q.name == "side_force")
    shortfall = (force.predicted - force.simulated) / force.predicted
    p = system.params(values)
    assert shortfall == pytest.approx(armature_push_deficit(p), rel=0.01)
