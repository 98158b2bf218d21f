"""The view's marks (a rolling body's spoke or belt, the cradle's strings and frame, a
compass's see-through case) change nothing in the physics, and follow the body's size.

Each system's model is compiled twice at the same parameters, with and without its mark
geoms, and stepped from the same initial states: the trajectories agree to round-off. If a
mark collided or weighed anything (a default mass, a contact), they would not.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from labs.engine.build import build_model, initial_states, load_spec
from labs.engine.simulate import STATE_SPEC, state_of

#: system -> the geoms that are marks only
MARKS = {
    "rolling_disk_circle": ("disk_spoke",),
    "rolling_incline": ("sphere_band", "cylinder_spoke", "hoop_spoke"),
    "struck_ball": ("ball_band",),
    "newtons_cradle": tuple(
        f"ball{i}_string_{side}" for i in range(1, 6) for side in ("front", "back")
    )
    + ("frame_bar_front", "frame_bar_back", "frame_end_left", "frame_end_right"),
}
#: steps simulated (the cradle's first impacts, a disk's first 0.1 s)
STEPS = 1000


def _without(system, p, names):
    spec = load_spec(system.model_file)
    system.edit(spec, p)
    for name in names:
        geom = spec.geom(name)
        if geom is not None:  # the cradle's balls beyond n_balls are gone with their strings
            spec.delete(geom)
    spec.option.timestep = system.timestep(p)
    spec.option.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{system.integrator.upper()}")
    return spec.compile()


def _run(model, state):
    data = mujoco.MjData(model)
    mujoco.mj_setState(model, data, state, STATE_SPEC)
    mujoco.mj_forward(model, data)
    for _ in range(STEPS):
        mujoco.mj_step(model, data)
    return state_of(model, data)


@pytest.mark.parametrize("name", sorted(MARKS))
def test_marks_leave_the_motion_alone(registry, name):
    system = registry.get(name)
    p = system.params({})
    marked = build_model(system, p)
    bare = _without(system, p, MARKS[name])
    assert bare.ngeom < marked.ngeom
    assert np.array_equal(marked.body_mass, bare.body_mass)
    np.testing.assert_allclose(marked.body_inertia, bare.body_inertia, rtol=1e-15, atol=0)
    states = initial_states(system, marked, p)
    for state in states:
        with_marks, without = _run(marked, state), _run(bare, state)
        # the same arithmetic on the same bodies and contacts: equal to round-off, far
        # below any measured quantity's tolerance (the smallest is 1e-10 relative)
        np.testing.assert_allclose(with_marks, without, rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("radius", [0.02, 0.2])
def test_the_disk_spoke_follows_the_radius(registry, radius):
    system = registry.get("rolling_disk_circle")
    model = build_model(system, system.params({"radius": radius}))
    spoke = model.geom("disk_spoke")
    half_length, half_width, _ = spoke.size
    # from 0.05 r to 0.85 r along the radius: inside the rim at any radius
    assert spoke.pos[0] - half_length == pytest.approx(0.05 * radius)
    assert spoke.pos[0] + half_length == pytest.approx(0.85 * radius)
    assert half_width == pytest.approx(0.08 * radius)
    assert model.geom("disk_spoke").contype == 0 and model.geom("disk_spoke").conaffinity == 0
