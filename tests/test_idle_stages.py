"""The stages of MuJoCo's step that can only compute zeros are turned off at compile
(labs/engine/build.py ``skip_idle_stages``): where, and that every number stays the same.

Each run here is compared with the same point's model compiled plainly (its file's own
flags), sample for sample: a stage turned off that did work (a contact, a limit, a
spring, a Python passive force, which MuJoCo skips with springs and dampers both off)
would change the trajectory.
"""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

from labs.engine import build, compare

D = mujoco.mjtDisableBit
CONSTRAINT = D.mjDSBL_CONSTRAINT | D.mjDSBL_CONTACT
PASSIVE = D.mjDSBL_SPRING | D.mjDSBL_DAMPER

#: system: (constraint stages off, spring and damper off)
EXPECTED = {
    "double_pendulum": (True, True),  # two hinges, no contact, no spring
    "sleeping_top": (True, True),
    "kepler": (True, False),  # a Python inverse-square force: the passive stage stays
    "free_vibration": (True, False),  # a spring and a damper
    "bouncing_ball": (False, True),  # a contact
    "gas_pressure": (False, False),  # slide limits (the walls); its file turns these off
}

#: steps compared a run (the runs' first steps; a difference shows within a few)
STEPS = 400


def _plain(system, point) -> mujoco.MjModel:
    """The point's model as MuJoCo compiles its edited spec, without the engine's flags."""
    spec = build.edited_spec(system, point.p, timestep=point.timestep)
    return spec.compile()


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_the_idle_stages_off_are_those_that_compute_nothing(registry, name):
    system = registry.get(name)
    point = compare.prepare_default(system)
    added = point.model.opt.disableflags & ~_plain(system, point).opt.disableflags
    constraint, passive = EXPECTED[name]
    assert bool(added & CONSTRAINT == CONSTRAINT) is constraint
    assert bool(added & PASSIVE == PASSIVE) is passive
    assert added & ~(CONSTRAINT | PASSIVE) == 0


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_skipping_the_idle_stages_leaves_every_number_as_it_was(registry, name):
    system = registry.get(name)
    point = dataclasses.replace(compare.prepare_default(system), nstep=STEPS)
    plain = dataclasses.replace(point, model=_plain(system, point))
    flagged = compare.simulate_points(system, [point])[0]
    reference = compare.simulate_points(system, [plain])[0]
    assert len(flagged) == len(reference)
    for ours, theirs in zip(flagged, reference, strict=True):
        np.testing.assert_array_equal(ours.qpos, theirs.qpos)
        np.testing.assert_array_equal(ours.qvel, theirs.qvel)
        np.testing.assert_array_equal(ours.sensordata, theirs.sensordata)
        # the runs moved: a trajectory that stood still would compare equal anyway
        assert np.ptp(ours.qvel, axis=0).max() > 0
