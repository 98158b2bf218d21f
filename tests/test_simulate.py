"""The engine's simulation: warnings become errors, sensors align with states."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from labs.engine import simulate
from labs.engine.errors import SimulationFailed

STIFF = """<mujoco><compiler angle="radian"/><option integrator="RK4" timestep="0.01"/>
<worldbody><body name="b"><joint name="j" type="hinge" axis="0 1 0" stiffness="1e9"/>
<geom name="g" type="sphere" size="0.1" pos="0 0 -1" mass="1"/></body></worldbody>
<sensor><jointpos name="q" joint="j"/><jointvel name="v" joint="j"/></sensor></mujoco>"""


def initial(model: mujoco.MjModel, angle: float) -> np.ndarray:
    data = mujoco.MjData(model)
    data.qpos[0] = angle
    return simulate.state_of(model, data)


def test_a_blown_up_run_is_an_error_naming_the_warning_and_time():
    model = mujoco.MjModel.from_xml_string(STIFF)
    with pytest.raises(SimulationFailed, match=r"mjWARN_BADQ(VEL|ACC).*Time = 0\.0100"):
        simulate.simulate(model, initial(model, 0.5)[None], 50)


def test_the_previous_warning_handler_is_restored():
    model = mujoco.MjModel.from_xml_string(STIFF)
    before = mujoco.get_mju_user_warning()
    with pytest.raises(SimulationFailed):
        simulate.simulate(model, initial(model, 0.5)[None], 5)
    assert mujoco.get_mju_user_warning() is before


def test_sensors_are_sampled_at_the_recorded_states():
    model = mujoco.MjModel.from_xml_string(STIFF.replace('stiffness="1e9"', 'stiffness="10"'))
    (traj,) = simulate.simulate(model, initial(model, 0.2)[None], 100)
    assert traj.time.shape == (101,)
    np.testing.assert_allclose(traj.time, 0.01 * np.arange(101), atol=1e-12)
    np.testing.assert_array_equal(traj.sensor("q"), traj.qpos[:, 0])
    np.testing.assert_array_equal(traj.sensor("v"), traj.qvel[:, 0])
    np.testing.assert_array_equal(traj.named.qpos["j"], traj.qpos[:, 0])


def test_batched_cases_match_single_runs():
    model = mujoco.MjModel.from_xml_string(STIFF.replace('stiffness="1e9"', 'stiffness="10"'))
    states = np.stack([initial(model, a) for a in (0.1, 0.2, 0.3)])
    batched = simulate.simulate(model, states, 200)
    for k in range(3):
        (single,) = simulate.simulate(model, states[k : k + 1], 200, nthread=1)
        np.testing.assert_array_equal(batched[k].qpos, single.qpos)


def test_bad_control_shapes_are_refused():
    model = mujoco.MjModel.from_xml_string(STIFF)
    with pytest.raises(ValueError, match="controls must be"):
        simulate.simulate(model, initial(model, 0.0)[None], 10, controls=np.zeros((1, 3, 2)))


def test_a_malformed_or_missing_model_file_is_named(tmp_path):
    from labs.engine.build import build_model
    from labs.engine.errors import InputError
    from labs.pendulum.simple_pendulum import SimplePendulum

    bad = tmp_path / "broken.xml"
    bad.write_text("<mujoco><worldbody><body name='b'><geom type='sphere'/></worldbody>")

    class Broken(SimplePendulum):
        model_file = str(bad)  # an absolute path joins onto models/ as itself

    with pytest.raises(InputError, match=r"malformed model file .*broken\.xml"):
        build_model(Broken(), Broken().params())

    class Missing(SimplePendulum):
        model_file = str(tmp_path / "nowhere.xml")

    with pytest.raises(InputError, match=r"nowhere\.xml does not exist"):
        build_model(Missing(), Missing().params())
