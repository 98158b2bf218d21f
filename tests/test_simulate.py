"""The engine's simulation: warnings become errors, sensors align with states, long runs
stream their records to disk with the same numbers."""

from __future__ import annotations

import mmap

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


@pytest.mark.parametrize("cases", [1, 3])
def test_the_samples_are_the_initial_state_and_rollouts_own_rows(monkeypatch, cases):
    # rollout writes into the records (one case) or they are moved down a row in place
    # in blocks (several; 7 rows a block here, so that blocks meet inside the run)
    from mujoco import rollout

    monkeypatch.setattr(simulate, "SHIFT_ROWS", 7)
    model = mujoco.MjModel.from_xml_string(STIFF.replace('stiffness="1e9"', 'stiffness="10"'))
    states = np.stack([initial(model, a) for a in (0.1, 0.2, 0.3)[:cases]])
    own, _ = rollout.rollout(model, mujoco.MjData(model), states, nstep=51)
    trajectories = simulate.simulate(model, states, 50)
    for k, traj in enumerate(trajectories):
        want = np.concatenate([states[k : k + 1], own[k, :-1]])
        assert traj.time.shape == (51,)
        # the time is the run's clock t_0 + k h (test_the_time_is_the_runs_own_clock),
        # rollout's a running sum: the same step to round-off
        np.testing.assert_allclose(traj.time, want[:, 0], rtol=0, atol=1e-12)
        np.testing.assert_array_equal(traj.qpos[:, 0], want[:, 1])
        np.testing.assert_array_equal(traj.qvel[:, 0], want[:, 2])


def _clock_run(monkeypatch, streamed: bool) -> tuple[np.ndarray, list]:
    """MuJoCo's own recorded times and the engine's trajectories of 3 cases x 3000 steps
    of h = 0.01 s from t_0 = 0.3 s (neither exact in binary), streamed 7 steps a time."""
    from mujoco import rollout

    model = mujoco.MjModel.from_xml_string(STIFF.replace('stiffness="1e9"', 'stiffness="10"'))
    states = np.stack([initial(model, a) for a in (0.1, 0.2, 0.3)])
    states[:, 0] = 0.3
    own, _ = rollout.rollout(model, mujoco.MjData(model), states, nstep=3000)
    if streamed:
        monkeypatch.setattr(simulate, "STREAM_BYTES", 0)
        monkeypatch.setattr(simulate, "STREAM_STEPS", 7)
    return own[:, :, 0], simulate.simulate(model, states, 3000)


@pytest.mark.parametrize("streamed", [False, True])
def test_the_time_is_the_runs_own_clock(monkeypatch, streamed):
    """Sample k's time is t_0 + k h, not MuJoCo's running sum t += h, whose round-off
    drifts (here it is off k h by up to a few 1e-14 s over 3000 steps: the test checks it
    is, so that the exact clock is not a coincidence of the sum)."""
    recorded, trajectories = _clock_run(monkeypatch, streamed)
    clock = 0.3 + 0.01 * np.arange(3001)
    assert np.any(recorded[0] != clock[1:])  # MuJoCo's sum drifted off k h
    np.testing.assert_allclose(recorded[0], clock[1:], rtol=0, atol=1e-9)
    for traj in trajectories:
        np.testing.assert_array_equal(traj.time, clock)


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


FIELDS = ("time", "qpos", "qvel", "act", "ctrl", "sensordata")


def _streamed(monkeypatch, system_name: str, steps_at_a_time: int):
    from labs.catalog import registry
    from labs.engine import compare

    system = registry().get(system_name)
    point = compare.prepare_default(system)
    in_memory = compare.simulate_points(system, [point])[0]
    monkeypatch.setattr(simulate, "STREAM_BYTES", 0)
    monkeypatch.setattr(simulate, "STREAM_STEPS", steps_at_a_time)
    return in_memory, compare.simulate_points(system, [point])[0]


@pytest.mark.parametrize(
    ("name", "steps"),
    [
        # contacts: the constraint solver's warm start carries across the stretches (given
        # as rollout's zero default instead, bouncing_ball's states differed by 3e-20 and
        # struck_ball's by 1e-11)
        ("bouncing_ball", 500),
        ("struck_ball", 97),
        ("falling_chain", 1000),  # mjcb_passive
        ("forced_vibration", 700),  # open-loop controls, recorded in ctrl
        ("sleeping_top", 499),  # 14 cases, sensors
    ],
)
def test_a_streamed_run_is_the_in_memory_run_number_for_number(monkeypatch, tmp_path, name, steps):
    monkeypatch.setattr(simulate.tempfile, "tempdir", str(tmp_path))
    in_memory, streamed = _streamed(monkeypatch, name, steps)
    assert len(streamed) == len(in_memory)
    for a, b in zip(in_memory, streamed, strict=True):
        for name_ in FIELDS:
            np.testing.assert_array_equal(getattr(a, name_), getattr(b, name_), err_msg=name_)
        owner = b.qpos
        while isinstance(owner, np.ndarray):
            owner = owner.base
        assert isinstance(owner.obj, mmap.mmap)  # a view of the record in its temporary file
    assert list(tmp_path.iterdir()) == []  # the records' files are never linked


def test_a_streamed_blow_up_is_named_as_in_memory(monkeypatch):
    monkeypatch.setattr(simulate, "STREAM_BYTES", 0)
    monkeypatch.setattr(simulate, "STREAM_STEPS", 3)
    model = mujoco.MjModel.from_xml_string(STIFF)
    with pytest.raises(SimulationFailed, match=r"mjWARN_BADQ(VEL|ACC).*Time = 0\.0100"):
        simulate.simulate(model, initial(model, 0.5)[None], 50)


def test_records_without_room_on_disk_are_refused_by_name(monkeypatch, tmp_path):
    from labs.engine.errors import InputError

    missing = tmp_path / "no such directory"
    monkeypatch.setattr(simulate.tempfile, "tempdir", str(missing))
    monkeypatch.setattr(simulate, "STREAM_BYTES", 0)
    model = mujoco.MjModel.from_xml_string(STIFF.replace('stiffness="1e9"', 'stiffness="10"'))
    with pytest.raises(InputError, match="temporary file in .*no such directory.*TMPDIR"):
        simulate.simulate(model, initial(model, 0.2)[None], 100)


def test_cases_rolled_out_alone_on_one_thread_are_one_rollouts(registry, monkeypatch):
    """On one thread each case is rolled out on its own, straight into its records (no
    case's rows moved down afterwards): the same records as one rollout of every case on
    two threads (a contact system, two cases)."""
    from labs.engine import compare

    system = registry.get("bouncing_ball")
    point = compare.prepare_default(system)
    together = compare.simulate_points(system, [point])[0]
    moved = []
    monkeypatch.setattr(simulate, "_shift_down", lambda rows: moved.append(rows))
    with simulate.threads_at_most(1):
        alone = compare.simulate_points(system, [point])[0]
    assert not moved and len(alone) == len(together) == 2
    for a, b in zip(together, alone, strict=True):
        for name in ("time", "qpos", "qvel", "act", "ctrl", "sensordata"):
            assert np.array_equal(getattr(a, name), getattr(b, name)), name


def test_short_cases_on_one_thread_are_one_call_with_the_per_case_records(registry, monkeypatch):
    """On one thread, a batch whose records are small (under simulate.ALONE_BYTES) is
    rolled out in one call of rollout's runner, its rows moved down afterwards: the
    same records as each case rolled out in a call of its own (the torque-free body's
    three cases)."""
    from labs.engine import compare

    system = registry.get("torque_free_asymmetric")
    point = compare.prepare_default(system)
    calls = []
    inner = simulate._rollout
    monkeypatch.setattr(simulate, "_rollout", lambda *a: calls.append(a[2].shape[0]) or inner(*a))
    with simulate.threads_at_most(1):
        together = compare.simulate_points(system, [point])[0]
        monkeypatch.setattr(simulate, "ALONE_BYTES", 0)
        alone = compare.simulate_points(system, [point])[0]
    assert calls == [3, 1, 1, 1]
    for a, b in zip(together, alone, strict=True):
        for name in ("time", "qpos", "qvel", "act", "ctrl", "sensordata"):
            assert np.array_equal(getattr(a, name), getattr(b, name)), name
