"""What the engine keeps between runs (labs/engine/kept.py) changes no number.

A run after the first at the same point takes its compiled model from the process's
cache and rolls out on a used ``MjData``. Real runs, compared number for number with a
cold one (nothing kept): a contact system with two cases (the bouncing ball: solver warm
start, contacts) and an open-loop control (the unbalanced rotor), with the kept scratch
data written over with junk in between (state, controls, applied forces, warm start).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from labs.engine import compare, kept, simulate
from labs.engine.build import build_model


def _records(result: compare.RunResult) -> list[np.ndarray]:
    return [
        np.column_stack([t.time, t.qpos, t.qvel, t.act, t.ctrl, t.sensordata])
        for t in result.trajectories
    ]


def _dirty(data: mujoco.MjData) -> None:
    rng = np.random.default_rng(7)
    for name in ("qpos", "qvel", "act", "ctrl", "qfrc_applied", "xfrc_applied", "qacc_warmstart"):
        array = getattr(data, name)
        array[...] = rng.normal(size=array.shape)
    data.time = 123.0


@pytest.mark.parametrize("name", ["bouncing_ball", "unbalanced_rotor"])
def test_a_run_on_kept_models_and_used_data_is_a_cold_runs(registry, name):
    system = registry.get(name)
    with simulate.threads_at_most(1):
        kept.clear()
        cold = compare.run(system)
        model = cold.trajectories[0].model
        for data in kept.scratch(model, system.model_file, 2):
            _dirty(data)
        warm = compare.run(system)
    assert warm.trajectories[0].model is model  # kept, not compiled again
    assert warm.to_json() == cold.to_json()
    for a, b in zip(_records(cold), _records(warm), strict=True):
        assert np.array_equal(a, b)


def test_a_kept_model_is_the_compilers(registry):
    """The kept model is byte for byte a fresh compile of the same point."""
    system = registry.get("unbalanced_rotor")
    kept.clear()
    point = compare.prepare_default(system)
    fresh = build_model(system, point.p, timestep=point.timestep)

    def saved(model: mujoco.MjModel) -> bytes:
        buffer = np.zeros(mujoco.mj_sizeModel(model), dtype=np.uint8)
        mujoco.mj_saveModel(model, None, buffer)
        return buffer.tobytes()

    assert compare.prepare_default(system).model is point.model
    assert saved(point.model) == saved(fresh)


def test_scratch_data_is_kept_per_file_and_sizes(registry):
    model = compare.prepare_default(registry.get("unbalanced_rotor")).model
    first = kept.scratch(model, "a.xml")[0]
    assert kept.scratch(model, "a.xml")[0] is first
    assert kept.scratch(model, "b.xml")[0] is not first
    other = compare.prepare_default(registry.get("bouncing_ball")).model
    assert kept.scratch(other, "a.xml")[0] is not first


def test_the_kept_models_are_bounded(monkeypatch):
    monkeypatch.setattr(kept, "MODELS", 2)
    kept.clear()
    for key in range(3):
        kept.compiled(("test", key), lambda k=key: f"model {k}")
    assert kept.compiled(("test", 0), lambda: "compiled again") == "compiled again"
    assert kept.compiled(("test", 2), lambda: "never") == "model 2"
    kept.clear()


def test_a_copy_at_another_step_is_kept_and_bounded(registry, monkeypatch):
    """A kept model's copy at another step (a sweep's point, a ladder's rung) is made once
    and given again; the copies are bounded by their bytes, the oldest dropped."""
    model = build_model(registry.get("simple_pendulum"), registry.get("simple_pendulum").params())
    made = []

    def copy_at(dt: float):
        copied = mujoco.MjModel.__copy__(model)
        copied.opt.timestep = dt
        made.append(dt)
        return copied

    kept.clear()
    first = kept.at_step(model, 1e-3, lambda: copy_at(1e-3))
    assert kept.at_step(model, 1e-3, lambda: copy_at(1e-3)) is first
    assert first is not model and first.opt.timestep == 1e-3 and made == [1e-3]
    monkeypatch.setattr(kept, "COPY_BYTES", 1.5 * mujoco.mj_sizeModel(model))
    kept.at_step(model, 2e-3, lambda: copy_at(2e-3))  # the first copy is dropped for it
    assert kept.at_step(model, 1e-3, lambda: copy_at(1e-3)) is not first
    assert made == [1e-3, 2e-3, 1e-3]
    kept.clear()


@pytest.mark.parametrize("name", ["bouncing_ball", "pendulum_similarity"])
def test_kept_initial_states_are_a_fresh_start_read_only(registry, name):
    """A point's initial states are written once a model (kept.states): the second
    preparation gives the same read-only array, equal to the hook's own on a fresh MjData,
    and a model at another step gets its own."""
    from labs.engine.build import initial_states

    system = registry.get(name)
    kept.clear()
    first = compare.prepare_default(system)
    second = compare.prepare_default(system)
    assert second.states is first.states and not first.states.flags.writeable
    fresh = initial_states(system, first.model, first.p)
    assert np.array_equal(fresh, first.states)
    with pytest.raises(ValueError):
        first.states[0, 0] = 1.0
    halved = compare._prepare(system, first.p, None, first.timestep / 2, None)
    assert halved.states is not first.states
    kept.clear()
    assert compare.prepare_default(system).states is not first.states


def test_a_kept_preparation_is_keyed_exactly_and_read_only(registry, monkeypatch):
    """A point prepared is kept (the same object again, frozen, its states read-only);
    points equal as floats but not as bits (0.0 and -0.0) are two keys; a system whose
    hook was replaced on it is prepared anew (the replaced step reaches the run)."""
    import dataclasses

    system = registry.get("brachistochrone")
    kept.clear()
    first = compare.prepare_default(system)
    assert compare.prepare_default(system) is first
    with pytest.raises(dataclasses.FrozenInstanceError):
        first.nstep = 1
    zero = system.params({"late_start": 0.0})
    negative = dataclasses.replace(zero, late_start=-0.0)
    assert zero == negative and kept.exact(zero) != kept.exact(negative)
    assert kept.exact(zero) == kept.exact(system.params({"late_start": 0.0}))
    step = system.timestep
    monkeypatch.setattr(system, "timestep", lambda p: step(p) / 2)
    halved = compare.prepare_default(system)
    assert halved is not first and halved.timestep == first.timestep / 2
    monkeypatch.undo()
    assert compare.prepare_default(system) is first
    kept.clear()
    assert compare.prepare_default(system) is not first


def test_a_runs_checked_point_is_kept_by_its_values_exactly(registry, monkeypatch):
    """A one-point run's checked, prepared point is kept by its values bit for bit
    (compare._run_key): a re-run checks and prepares nothing, an integer and its float
    alike; 0.0 and -0.0 are two keys; a check replaced on the system is asked, its refusal
    raised each time (never kept); kept.clear() forgets the point."""
    from labs.engine.errors import InputError

    system = registry.get("brachistochrone")
    made = []
    checked_points = compare._checked_points

    def counted(*args):
        made.append(args[1])
        return checked_points(*args)

    monkeypatch.setattr(compare, "_checked_points", counted)
    system.params()  # the system's own state as after any run (its checked points)
    kept.clear()
    first = compare.run(system, {"late_start": 0.0})
    assert compare.run(system, {"late_start": 0}).to_json() == first.to_json()
    assert len(made) == 1
    negative = compare.run(system, {"late_start": -0.0})
    assert len(made) == 2 and math.copysign(1.0, negative.parameters["late_start"]) == -1.0

    def refused(p):
        raise InputError("late_start: refused by the test")

    monkeypatch.setattr(system, "check", refused)
    for _ in range(2):
        with pytest.raises(InputError, match="refused by the test"):
            compare.run(system, {"late_start": 0.125})
    assert len(made) == 4
    monkeypatch.undo()
    monkeypatch.setattr(compare, "_checked_points", counted)
    compare.run(system, {"late_start": 0.0})
    assert len(made) == 4
    kept.clear()
    compare.run(system, {"late_start": 0.0})
    assert len(made) == 5
    kept.clear()


def test_kept_preparations_are_bounded_in_bytes(registry, monkeypatch):
    """Past PREPARED_BYTES the least recently used preparation is let go of."""
    system = registry.get("brachistochrone")
    kept.clear()
    first = compare.prepare_default(system)
    monkeypatch.setattr(kept, "PREPARED_BYTES", 1.5 * mujoco.mj_sizeModel(first.model))
    other = compare._prepare(system, system.params({"late_start": 0.25}), None, None, None)
    assert compare._prepare(system, other.p, None, None, None) is other
    assert compare.prepare_default(system) is not first
    kept.clear()


def _reset_counter(monkeypatch) -> list[int]:
    """Counts the mj_resetData calls of kept.rollout_scratch (a rollout's data) from here
    on; the real function is called."""
    import sys

    calls = [0]
    reset = mujoco.mj_resetData

    def counted(model, data):
        calls[0] += sys._getframe(1).f_code.co_name == "rollout_scratch"
        reset(model, data)

    monkeypatch.setattr(mujoco, "mj_resetData", counted)
    return calls


@pytest.mark.parametrize("name", ["bouncing_ball", "unbalanced_rotor"])
def test_a_kept_data_is_reset_unless_the_reset_changes_nothing(registry, name, monkeypatch):
    """A run's kept MjData is reset before its rollout unless its last use was the engine's
    rollout of the very model, with no other inputs written (kept.rollout_scratch): the
    run again at the point resets nothing and records a cold run's numbers; after it the
    data's inputs are a fresh reset's but for the controls the rollout was given, and its
    warm start is not read (rollout zeroes it). Any other use of the data, or another
    model of the same file and sizes, resets it again."""
    system = registry.get(name)
    with simulate.threads_at_most(1):
        kept.clear()
        cold = compare.run(system)
        calls = _reset_counter(monkeypatch)
        warm = compare.run(system)
        assert calls[0] == 0
        model = warm.trajectories[0].model
        (data,) = kept.scratch(model, system.model_file)
        fresh = mujoco.MjData(model)
        given = (
            system.control_components()
            if system.controls(model, system.params(), 1) is not None
            else 0
        )
        others = int(mujoco.mjtState.mjSTATE_USER) & ~int(given)
        assert np.array_equal(_state(model, data, others), _state(model, fresh, others))
        # the warm start is not read (rollout zeroes it): junk there, the mark kept
        kept.mark_rolled_out([data], model, given)
        data.qacc_warmstart[:] = np.random.default_rng(3).normal(size=model.nv)
        warmstarted = compare.run(system)
        assert calls[0] == 0
        (data,) = kept.scratch(model, system.model_file)
        _dirty(data)  # kept.scratch handed it out: it is reset before the next rollout
        again = compare.run(system)
        assert calls[0] == 1
        other = compare.run(system, {"mass": 3.0} if name == "unbalanced_rotor" else {"g": 9.0})
        assert other.trajectories[0].model is not model
        assert calls[0] == 2  # another model: reset
    for result in (warm, warmstarted, again):
        assert result.to_json() == cold.to_json()
        for a, b in zip(_records(cold), _records(result), strict=True):
            assert np.array_equal(a, b)


def _state(model: mujoco.MjModel, data: mujoco.MjData, spec: int) -> np.ndarray:
    state = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, state, spec)
    return state


def _fields(data: mujoco.MjData) -> dict[str, np.ndarray]:
    """Every array and the time of an MjData."""
    fields = {"time": np.array(data.time)}
    for name in dir(data):
        if not name.startswith("_"):
            value = getattr(data, name, None)
            if isinstance(value, np.ndarray):
                fields[name] = value.copy()
    return fields


@pytest.mark.parametrize(
    "name", ["simple_pendulum", "bouncing_ball", "unbalanced_rotor", "damped_gyrocompass"]
)
def test_a_reset_with_a_copy_at_another_step_is_the_same(registry, name):
    """mj_resetData with a model's copy at another step (kept.at_step) leaves every field of
    an MjData as the model's own reset does (kept._resets_alike: a convergence ladder's
    rungs skip their resets on it), and a study run again on the kept data, its rungs'
    resets skipped, is a cold study's, number for number."""
    system = registry.get(name)
    model = compare.prepare_default(system).model
    copied = kept.at_step(
        model, model.opt.timestep * 0.5, lambda: compare._copy_at(model, 0.5 * model.opt.timestep)
    )
    assert kept._resets_alike(model, copied) and kept._resets_alike(copied, model)
    dirty, other = mujoco.MjData(model), mujoco.MjData(model)
    _dirty(dirty)
    _dirty(other)
    mujoco.mj_resetData(model, dirty)
    mujoco.mj_resetData(copied, other)
    mine, theirs = _fields(dirty), _fields(other)
    assert mine.keys() == theirs.keys() and len(mine) > 20
    for field, value in mine.items():
        assert np.array_equal(value, theirs[field], equal_nan=True), field
    assert not kept._resets_alike(model, compare.prepare_default(registry.get("dalembert")).model)


def test_a_studys_rungs_on_kept_data_reset_once_and_read_a_cold_studys_errors(
    registry, monkeypatch
):
    """The simple pendulum's convergence study with every rung's kept data reset (no two
    models alike), and again with the rungs' resets skipped (copies of one model at
    other steps, kept._resets_alike): the same errors and order, bit for bit."""
    system = registry.get("simple_pendulum")
    with simulate.threads_at_most(1):
        kept.clear()
        with monkeypatch.context() as strict:
            strict.setattr(kept, "_resets_alike", lambda last, model: last is model)
            calls = _reset_counter(strict)
            cold = compare.convergence(system)
            assert calls[0] == len(cold.errors)
        calls = _reset_counter(monkeypatch)
        warm = compare.convergence(system)
    assert calls[0] == 0
    assert warm.errors == cold.errors and warm.observed_order == cold.observed_order
