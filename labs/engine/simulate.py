"""Batched simulation through ``mujoco.rollout``, with every MuJoCo warning an error.

A :class:`Trajectory` holds one case's samples at ``t_k = t_0 + k dt``, k = 0..nstep
(its ``time`` is that clock, not MuJoCo's running sum of steps: :func:`_clock_rows`):
the state (``qpos``, ``qvel``, ``act``), the controls in force, and the sensor values,
all evaluated at the same state (rollout evaluates a step's sensors before integrating,
so the engine rolls one step more and keeps the states *before* each step).

Why rollout: stepping and recording happen in C on a thread pool; a Python loop that
records every step is 1.2-1.9x slower (FIDELITY.md). Rollout does not raise on a blown-up
run: MuJoCo resets the state and rollout repeats it. So the engine installs a warning
handler for the call (restored afterwards) and also checks that every recorded time
advanced by exactly one step: either sign of trouble raises :class:`SimulationFailed`.

Bounded memory. A batch whose records (states, sensors, controls) would exceed
:data:`STREAM_BYTES` is streamed: each case is rolled out :data:`STREAM_STEPS` steps at a
time, each stretch continuing from the last one's state and solver warm start (rollout
zeroes the warm start unless it is given, and that is all a FULLPHYSICS state leaves
out), and its rows are written into arrays mapped from an unlinked temporary file (gone
with the arrays, or with the process), whose pages are released from this process as
each stretch is written. The trajectories are the in-memory path's, number for number
(tests/test_simulate.py compares them, contact systems included); the process keeps one
stretch in memory, the disk holds the rest, and a measurement reads the record back from
the page cache, which the kernel can reclaim. A trajectory of a streamed record carries
``release``, which lets go of the pages read back (labs.engine.blocks.record_blocks calls
it after each block), so that its reader holds one block of the record, not all it read.
"""

from __future__ import annotations

import contextlib
import functools
import math
import mmap
import os
import re
import tempfile
import threading
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from functools import cached_property

import mujoco
import numpy as np
from mujoco import rollout

from labs.engine import kept
from labs.engine.budget import recorded_bytes
from labs.engine.errors import InputError, SimulationFailed

STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS

#: recorded bytes of one batch past which its records go to a temporary file (a top's
#: run records about 400 bytes a step: 256 MB is some 600 k steps)
STREAM_BYTES = 256e6
#: steps a streamed case is rolled out at a time (its rows stay in memory meanwhile)
STREAM_STEPS = 20_000
#: rollout threads when the caller names none; None: one per CPU, at most one per case
#: (:func:`threads_at_most` lowers it for a block: ``dynlab bench`` times on one thread)
_THREADS: int | None = None


@contextlib.contextmanager
def threads_at_most(count: int) -> Iterator[None]:
    """Rollouts inside the block that name no thread count use at most ``count``."""
    global _THREADS
    previous, _THREADS = _THREADS, count
    try:
        yield
    finally:
        _THREADS = previous


@functools.cache
def _cpus() -> int:
    """The machine's CPUs, read once (``os.cpu_count()`` reads /sys each call: 5-45 us,
    every run without a thread count set)."""
    return os.cpu_count() or 1


_warning_lock = threading.Lock()


def mujoco_warnings_collected() -> _WarningsCollected:
    """Collect MuJoCo's warning messages for the duration of the block (``with
    mujoco_warnings_collected() as messages:``).

    mju_user_warning is process-global: the previous handler is always restored.
    """
    return _WarningsCollected()


class _WarningsCollected:
    """:func:`mujoco_warnings_collected`'s block: the lock held and MuJoCo's warning
    handler replaced from entering to leaving (a class, where a generator's context had
    been made, entered and left at every rollout: its making alone 3.5-5 us of a warm
    run after a rollout, load 8-11)."""

    def __init__(self) -> None:
        self._messages: list[str] = []
        self._previous = None

    def __enter__(self) -> list[str]:
        _warning_lock.acquire()
        try:
            self._previous = mujoco.get_mju_user_warning()
            mujoco.set_mju_user_warning(self._messages.append)
        except BaseException:
            _warning_lock.release()
            raise
        return self._messages

    def __exit__(self, *_: object) -> None:
        try:
            mujoco.set_mju_user_warning(self._previous)
        finally:
            _warning_lock.release()


def dm_control_indexing() -> tuple:
    """dm_control's ``index`` and ``wrapper`` modules (imported on first use: 0.3 s)."""
    # the engine never renders through dm_control: without this, its import probes
    # for an OpenGL backend (and warns on a machine without a display)
    os.environ.setdefault("MUJOCO_GL", "disable")
    from dm_control.mujoco import index, wrapper

    return index, wrapper


class NamedView:
    """Named columns of a trajectory's arrays, by dm_control's axis indexers.

    ``traj.named.qpos['pivot']`` is the pivot joint's qpos over time, shape (n,) or (n, k);
    ``traj.named.sensordata['bob_pos']`` the sensor's (n, 3) values. dm_control's indexers
    are used because they know every MuJoCo axis (ragged qpos of ball and free joints,
    sensor dimensions) by name, which keeps measurement code readable.
    """

    _axes = {"qpos": "nq", "qvel": "nv", "sensordata": "nsensordata"}

    def __init__(self, trajectory: Trajectory) -> None:
        index, wrapper = dm_control_indexing()
        self._traj = trajectory
        self._indexers = index.make_axis_indexers(wrapper.MjModel(trajectory.model))

    def __getattr__(self, field_name: str) -> _Columns:
        if field_name not in self._axes:
            raise AttributeError(field_name)
        axis = self._indexers[self._axes[field_name]]
        return _Columns(getattr(self._traj, field_name), axis)


@dataclass
class _Columns:
    array: np.ndarray
    axis: object

    def __getitem__(self, name: str) -> np.ndarray:
        columns = self.array[:, self.axis.convert_key_item(name)]  # type: ignore[attr-defined]
        return columns[:, 0] if columns.shape[1] == 1 else columns


@dataclass
class Trajectory:
    """One simulated case: (n,) times and (n, ...) arrays at the same samples."""

    model: mujoco.MjModel
    time: np.ndarray
    qpos: np.ndarray
    qvel: np.ndarray
    act: np.ndarray
    ctrl: np.ndarray
    sensordata: np.ndarray
    extra: dict = field(default_factory=dict)
    #: a streamed record's (arrays mapped from a temporary file): lets go of the pages of
    #: the record this process has touched (they stay in the page cache, read back when
    #: touched again), so a reader of blocks holds one block's pages; None in memory
    release: Callable[[], None] | None = field(default=None, repr=False, compare=False)

    @property
    def timestep(self) -> float:
        return float(self.model.opt.timestep)

    def __getstate__(self) -> dict:
        # the named view (dm_control's indexers) is rebuilt on demand, never pickled: a
        # trajectory crosses from a worker process to the parent (labs/engine/validation.py)
        state = dict(self.__dict__)
        state.pop("named", None)
        state["release"] = None  # the mapping's pages travel as a copy
        return state

    @cached_property
    def named(self) -> NamedView:
        return NamedView(self)

    def rows(self, rows: slice) -> Trajectory:
        """The samples ``rows`` of this trajectory: views of its arrays, no copy (``extra``
        and ``release`` stay with the whole)."""
        return type(self)(
            model=self.model,
            time=self.time[rows],
            qpos=self.qpos[rows],
            qvel=self.qvel[rows],
            act=self.act[rows],
            ctrl=self.ctrl[rows],
            sensordata=self.sensordata[rows],
        )

    def sensor(self, name: str) -> np.ndarray:
        """Sensor ``name`` over time: (n,) for scalar sensors, else (n, dim)."""
        adr, dim = _sensor_columns(self.model, name)
        values = self.sensordata[:, adr : adr + dim]
        return values[:, 0] if dim == 1 else values


#: (model id, sensor name) -> (model, adr, dim): a model's sensor columns, read once (the
#: binding's ``model.sensor(name)`` view is 4-8 us a call, and a measurement reads a
#: trajectory's sensors 10-30 times a run); each model held, so that its id is not reused
_SENSOR_COLUMNS: dict[tuple[int, str], tuple[mujoco.MjModel, int, int]] = {}
#: entries kept before the table is started again
SENSOR_COLUMNS = 4096


def _sensor_columns(model: mujoco.MjModel, name: str) -> tuple[int, int]:
    """(adr, dim) of sensor ``name`` of ``model`` (a model's sensors never change)."""
    held = _SENSOR_COLUMNS.get((id(model), name))
    if held is not None and held[0] is model:
        return held[1], held[2]
    sensor = model.sensor(name)
    adr, dim = int(sensor.adr[0]), int(sensor.dim[0])
    if len(_SENSOR_COLUMNS) >= SENSOR_COLUMNS:
        _SENSOR_COLUMNS.clear()
    _SENSOR_COLUMNS[(id(model), name)] = (model, adr, dim)
    return adr, dim


def state_of(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    """The full physics state vector of ``data`` (mjSTATE_FULLPHYSICS)."""
    state = np.empty(mujoco.mj_stateSize(model, STATE_SPEC))
    mujoco.mj_getState(model, data, state, STATE_SPEC)
    return state


_STATE_PARTS = (
    ("time", mujoco.mjtState.mjSTATE_TIME),
    ("qpos", mujoco.mjtState.mjSTATE_QPOS),
    ("qvel", mujoco.mjtState.mjSTATE_QVEL),
    ("act", mujoco.mjtState.mjSTATE_ACT),
)
#: model id -> (model, ((name, start, stop), ...)): a model's state layout, read once (its
#: sizes never change; each model held, so that its id is not reused)
_SLICES: dict[int, tuple[mujoco.MjModel, tuple[tuple[str, int, int], ...]]] = {}


def _state_slices(model: mujoco.MjModel) -> tuple[tuple[str, int, int], ...]:
    """(name, start, stop) of time, qpos, qvel and act in a FULLPHYSICS row of ``model``."""
    held = _SLICES.get(id(model))
    if held is not None and held[0] is model:
        return held[1]
    slices, offset = [], 0
    for name, flag in _STATE_PARTS:
        size = mujoco.mj_stateSize(model, flag)
        slices.append((name, offset, offset + size))
        offset += size
    if len(_SLICES) >= SENSOR_COLUMNS:
        _SLICES.clear()
    _SLICES[id(model)] = (model, tuple(slices))
    return _SLICES[id(model)][1]


def simulate(
    models: mujoco.MjModel | Sequence[mujoco.MjModel],
    initial_states: np.ndarray,
    nstep: int,
    *,
    controls: np.ndarray | None = None,
    control_spec: int = mujoco.mjtState.mjSTATE_CTRL,
    nthread: int | None = None,
    stream: bool = False,
    scratch: str | None = None,
) -> list[Trajectory]:
    """Simulate ``nbatch`` cases for ``nstep`` steps each and return their trajectories.

    Args:
      models: one model for all cases, or one per case (same sizes, e.g. compiled from
        one spec with different parameters or timesteps).
      initial_states: (nbatch, nstate) FULLPHYSICS states.
      nstep: steps per case; each trajectory has nstep + 1 samples.
      controls: (nbatch or 1, nstep or 1, ncontrol) open-loop inputs, or None; held
        constant over each step (RK4's four stages see the same value).
      control_spec: the mjtState components the controls hold: mjSTATE_CTRL (actuators)
        by default, or e.g. mjSTATE_XFRC_APPLIED for Cartesian forces on bodies, which
        the force sensors then see as external (an actuator's force is not).
      nthread: threads for rollout (default: one per CPU, at most one per case).
      stream: the records streamed to a temporary file whatever their size (past
        :data:`STREAM_BYTES` they always are): for runs made inside a measurement and
        read a block at a time, whose memory must not grow with their length.
      scratch: the model file, to roll out on this thread's kept ``MjData`` of the models'
        sizes (labs/engine/kept.py: 0.5 ms an ``MjData`` saved); None: fresh ones.

    Raises:
      SimulationFailed: MuJoCo warned during the run, or a recorded time did not advance
        by one step (a run that MuJoCo reset); the message names the warning and time.
    """
    initial_states = np.atleast_2d(np.asarray(initial_states, dtype=float))
    nbatch = initial_states.shape[0]
    model_list = [models] * nbatch if isinstance(models, mujoco.MjModel) else list(models)
    if len(model_list) != nbatch:
        raise ValueError(f"{len(model_list)} models for {nbatch} initial states")
    if nstep < 1:
        raise ValueError(f"nstep must be >= 1, got {nstep}")
    nu = mujoco.mj_stateSize(model_list[0], int(control_spec))
    if controls is not None:
        controls = np.asarray(controls, dtype=float)
        if controls.ndim != 3 or controls.shape[1] not in (1, nstep) or controls.shape[2] != nu:
            raise ValueError(
                f"controls must be (nbatch or 1, {nstep} or 1, {nu}), got {controls.shape}"
            )
    width = initial_states.shape[1] + model_list[0].nsensordata + nu
    if stream or recorded_bytes(nstep, nbatch, width) > STREAM_BYTES:
        if controls is not None and controls.shape[1] == nstep:
            # one more step than asked (see the module docstring): hold the last control
            controls = np.concatenate([controls, controls[:, -1:, :]], axis=1)
        return _simulate_streamed(model_list, initial_states, nstep, controls, control_spec, nu)
    # (nbatch, nstep + 1, nu): every case's controls, one more step than asked (the last
    # held), as rollout reads them; read-only, and the trajectories' ``ctrl`` are its rows
    held = None if controls is None else _held_controls(controls, nbatch, nstep, nu)
    nthread = nthread or min(_THREADS or _cpus(), nbatch)
    given = 0 if held is None else int(control_spec)
    if scratch is None:
        datas = [mujoco.MjData(model_list[0]) for _ in range(nthread)]
    else:
        # rollout sets each case's physics state and the inputs it is given, no others: a
        # kept MjData still held the last run's (step_response's step force in ctrl drove
        # free_vibration's oscillator off its rest: no crossings, exit 4 in validate), so
        # each is reset unless it provably holds a reset's inputs (kept.rollout_scratch)
        datas = kept.rollout_scratch(model_list[0], scratch, nthread, given)
    # one thread: each case of a large batch rolled out on its own, straight into its
    # records after its initial state (the thread runs the cases one after another either
    # way, on the same MjData, each from its own state: the same numbers), so that no
    # case's rows are moved down afterwards (a copy of the record: 3 MB a case of the
    # bouncing ball's); a small batch in one call, its rows moved down (ALONE_BYTES)
    alone = (
        nbatch > 1
        and len(datas) == 1
        and recorded_bytes(nstep, nbatch, initial_states.shape[1]) > ALONE_BYTES
    )
    records, written = _state_records(initial_states, nstep, alone)
    sensordata = np.empty((nbatch, nstep + 1, model_list[0].nsensordata))
    with mujoco_warnings_collected() as messages:
        if alone:
            for case in range(nbatch):
                one = slice(case, case + 1)
                _rollout(
                    model_list[one],
                    datas,
                    initial_states[one],
                    None if held is None else held[one],
                    int(control_spec),
                    written[one],
                    sensordata[one],
                )
        else:
            _rollout(
                model_list, datas, initial_states, held, int(control_spec), written, sensordata
            )
    if messages:
        raise SimulationFailed(f"MuJoCo warning: {_first_warning(messages)}")
    if scratch is not None and mujoco.get_mjcb_passive() is None:
        # no callback of a lab's ran inside the steps: the rollout wrote the inputs
        # ``given`` and nothing else a reset sets
        kept.mark_rolled_out(datas, model_list[0], given)
    trajectories = []
    for case in range(nbatch):
        model = model_list[case]
        if nbatch > 1 and not alone:
            _shift_down(records[case])
            records[case, 0] = initial_states[case]
        rows = records[case, : nstep + 1]
        _check_and_clock_rows(model, rows, case)
        ctrl = np.zeros((nstep + 1, nu)) if held is None else held[case]
        trajectories.append(_trajectory(model, rows, ctrl, sensordata[case]))
    return trajectories


def _held_controls(controls: np.ndarray, nbatch: int, nstep: int, nu: int) -> np.ndarray:
    """``controls`` ((nbatch or 1, nstep or 1, nu)) as rollout reads them: (nbatch,
    nstep + 1, nu), C-contiguous float64, the last step's control held for the step more
    (a single step's for all), read-only, never the caller's memory. The same numbers as
    concatenating the last row and tiling (copies of the inputs); for a read-only input (a
    batch's controls kept by labs/engine/compare.py) the result is kept too, by identity
    (a read-only array's values cannot change; :data:`HELD_CONTROLS` inputs and
    :data:`HELD_BYTES` at most), so a run at a kept point makes none of those copies."""
    readonly = not controls.flags.writeable
    key = (id(controls), nbatch, nstep)
    if readonly:
        found = _HELD.get(key)
        if found is not None and found[0] is controls:
            return found[1]
    source = controls
    if controls.shape[1] == nstep:
        controls = np.concatenate([controls, controls[:, -1:, :]], axis=1)
    # a broadcast of one step to nstep + 1 >= 2 rows is copied; a concatenation is new
    full = np.ascontiguousarray(np.broadcast_to(controls, (nbatch, nstep + 1, nu)), dtype=float)
    full.flags.writeable = False
    if readonly and full.nbytes <= HELD_BYTES:
        global _held_bytes
        if len(_HELD) >= HELD_CONTROLS or _held_bytes + full.nbytes > HELD_BYTES:
            _HELD.clear()
            _held_bytes = 0
        _HELD[key] = (source, full)
        _held_bytes += full.nbytes
    return full


#: read-only controls whose held form (:func:`_held_controls`) is kept, and the most bytes
#: of such forms kept
HELD_CONTROLS = 16
HELD_BYTES = 16e6
_HELD: dict[tuple[int, int, int], tuple[np.ndarray, np.ndarray]] = {}
_held_bytes = 0


#: the rollout runner of one thread, kept (``mujoco.rollout.rollout`` makes and closes one
#: a call); one a thread, since a runner holds its own state
_runners = threading.local()


def _rollout(
    models: list[mujoco.MjModel],
    datas: list[mujoco.MjData],
    initial_states: np.ndarray,
    controls: np.ndarray | None,
    control_spec: int,
    state: np.ndarray,
    sensordata: np.ndarray,
) -> None:
    """``rollout`` of ``models`` (one a case) from ``initial_states`` (nbatch, nstate) for
    ``state.shape[1]`` steps into ``state`` and ``sensordata``, the outputs given, with
    its Python wrapper's shape checks and copies skipped (``skip_checks``: 50-60 us a
    call, where the wrapper also tiled every input into a copy): the shapes and the
    memory layout it would have checked are asserted here instead, so the C++ rollout
    reads and writes exactly what the checked call would (the same numbers:
    tests/test_bench.py compares every sample with a checked call's)."""
    nbatch, nstate = initial_states.shape
    nstep = state.shape[1]
    nu = mujoco.mj_stateSize(models[0], control_spec)
    initial_states = np.ascontiguousarray(initial_states, dtype=np.float64)
    if controls is not None and not (
        controls.shape == (nbatch, nstep, nu)
        and controls.dtype == np.float64
        and controls.flags.c_contiguous
    ):
        controls = np.ascontiguousarray(
            np.broadcast_to(controls, (nbatch, nstep, nu)), dtype=np.float64
        )
    if not (
        len(models) == nbatch
        and state.shape == (nbatch, nstep, nstate)
        and sensordata.shape == (nbatch, nstep, models[0].nsensordata)
        and state.dtype == sensordata.dtype == np.float64
        and state.flags.c_contiguous
        and sensordata.flags.c_contiguous
        and state.flags.writeable
        and sensordata.flags.writeable
        and nstate == mujoco.mj_stateSize(models[0], STATE_SPEC)
    ):
        raise ValueError("rollout's inputs or outputs do not have the run's shapes")
    first = models[0]
    for m in models[1:]:
        if m is not first and (
            mujoco.mj_stateSize(m, STATE_SPEC) != nstate
            or mujoco.mj_stateSize(m, control_spec) != nu
            or m.nv != first.nv
            or m.nsensordata != first.nsensordata
        ):
            raise ValueError("models are not compatible")
    if len(datas) == 1:
        runner = getattr(_runners, "runner", None)
        if runner is None:
            runner = _runners.runner = rollout.Rollout(nthread=0)
        runner.rollout(
            models, datas, initial_states, controls,
            control_spec=control_spec, skip_checks=True, nstep=nstep,
            state=state, sensordata=sensordata,
        )  # fmt: skip
        return
    with rollout.Rollout(nthread=len(datas)) as runner:
        runner.rollout(
            models, datas, initial_states, controls,
            control_spec=control_spec, skip_checks=True, nstep=nstep,
            state=state, sensordata=sensordata,
        )  # fmt: skip


#: a batch's state record (bytes, every case's) past which, on one thread, each case is
#: rolled out in a call of its own rather than all in one call with their rows moved down
#: afterwards (:func:`_shift_down`): a call of rollout's runner costs some 66 us more than
#: a case in a call (the torque-free body's 3 cases of 422 steps: 132 us more in 3 calls
#: than in one, median of 600 interleaved pairs, load 17), about the time moving 0.8 MB
#: takes (2 MB: 155 us; 32 KB: 15 us). A sweep's batch (the 64-point amplitude sweep's
#: 6 MB) stays a call a case, as it was measured: its bench ratio read 1.08 and 1.10 in
#: one call against 1.03 and 1.07 (3 turns each, load 10-17; in-process, interleaved, 8
#: turns: 1.457 against 1.495 s, no clear difference)
ALONE_BYTES = 512 * 1024

#: rows moved at a time by :func:`_shift_down` (its one temporary: 4096 rows)
SHIFT_ROWS = 4096


def _state_records(
    initial_states: np.ndarray, nstep: int, alone: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """(records, written): the array each case's samples end up in, and the part of it
    rollout writes its states into (rollout's output array, given to it: no copy).

    Rollout's row j is the state after step j + 1; a case's samples are its initial state
    and rows 0 .. nstep - 1 (the module docstring). One case, or cases each rolled out on
    its own (``alone``): the records have a row before rollout's, the initial state, so
    rollout writes straight into rows 1 .. nstep + 1 (a case's own rows are contiguous)
    and sample k is row k. Several in one rollout: its (nbatch, nstep + 1, nstate) output
    must be contiguous, so each case's rows are moved down one in place afterwards
    (:func:`_shift_down`) and the initial state put first. The samples are the same
    numbers as rollout's (copies); the memory is one record, where concatenating the
    initial state to rollout's rows had held two at the end of a run (a top's 75 k steps:
    20.3 MB over the imports for its 13.2 MB record)."""
    nbatch, nstate = initial_states.shape
    if nbatch == 1 or alone:
        records = np.empty((nbatch, nstep + 2, nstate))
        records[:, 0] = initial_states
        return records, records[:, 1:]
    records = np.empty((nbatch, nstep + 1, nstate))
    return records, records


def _shift_down(rows: np.ndarray) -> None:
    """``rows[1:] = rows[:-1]`` in place, :data:`SHIFT_ROWS` rows at a time from the end
    (numpy copies an overlapping source first: this bounds that copy)."""
    stop = rows.shape[0] - 1
    while stop > 0:
        start = max(0, stop - SHIFT_ROWS)
        rows[start + 1 : stop + 1] = rows[start:stop]
        stop = start


def _trajectory(
    model: mujoco.MjModel, rows: np.ndarray, ctrl: np.ndarray, sensordata: np.ndarray
) -> Trajectory:
    """A case's trajectory: views of its FULLPHYSICS ``rows`` (time, qpos, qvel, act, by
    the model's kept slices), its controls and sensor values."""
    (_, t0, _), (_, q0, q1), (_, v0, v1), (_, a0, a1) = _state_slices(model)
    return Trajectory(
        model=model,
        time=rows[:, t0],
        qpos=rows[:, q0:q1],
        qvel=rows[:, v0:v1],
        act=rows[:, a0:a1],
        ctrl=ctrl,
        sensordata=sensordata,
    )


#: rows :func:`_check_rows` looks at a time (its temporaries: 4 float64 a row and a
#: flag per value, 56 B a row of a top's record: 3.7 MB for 65 536 rows)
CHECK_ROWS = 65_536


def _check_rows(
    model: mujoco.MjModel, rows: np.ndarray, start: float, first: int, nstep: int, case: int
) -> None:
    """Refuse rows (samples ``first``, ``first + 1``, ... of a run of ``nstep`` steps from
    the time ``start``) whose time did not advance by one step a row, or not finite;
    read :data:`CHECK_ROWS` rows at a time (the check's temporaries had been those of
    every row at once: 56 B a step of a top's record, beside its 184)."""
    timestep = model.opt.timestep
    last = start + timestep * nstep
    slack = 1e-9 * max(1.0, last)
    for offset in range(0, rows.shape[0], CHECK_ROWS):
        block = rows[offset : offset + CHECK_ROWS]
        at = first + offset
        expected = start + _step_times(timestep, at, block.shape[0])
        gap = np.abs(block[:, 0] - expected)
        # the sum of the block is finite exactly when every value is (a NaN or an infinity
        # carries into it; finite values could overflow it only past 1e300, no physics'
        # state): one pass and no temporaries, where isfinite made a flag per value
        if gap.max() <= slack and math.isfinite(block.sum()):
            continue
        stalled = np.flatnonzero(~(gap <= slack))
        if stalled.size or not np.all(np.isfinite(block)):
            when = expected[stalled[0]] if stalled.size else float("nan")
            raise SimulationFailed(
                f"simulation diverged (MuJoCo reset the state) near t = {when:.4f} s "
                f"in case {case}; reduce the timestep or check the parameters"
            )


_STEP_TIMES: dict[tuple[float, int, int], np.ndarray] = {}


def _step_times(timestep: float, first: int, count: int) -> np.ndarray:
    """``timestep * np.arange(first, first + count)`` (s), read-only; for a short run (at
    most :data:`STEP_TIMES_ROWS` rows) kept, the last :data:`STEP_TIMES` (step, first,
    count) asked (the same product, the same bits: a short run's fixed cost asks its own
    every run; a long run's is nothing beside its rollout)."""
    if count > STEP_TIMES_ROWS:
        return timestep * np.arange(first, first + count)
    key = (timestep, first, count)
    held = _STEP_TIMES.get(key)
    if held is None:
        held = timestep * np.arange(first, first + count)
        held.flags.writeable = False
        if len(_STEP_TIMES) >= STEP_TIMES:
            _STEP_TIMES.clear()
        _STEP_TIMES[key] = held
    return held


#: the longest run whose step times :func:`_step_times` keeps, and how many it keeps (at
#: most 8 MB)
STEP_TIMES_ROWS = 4096
STEP_TIMES = 256


def _check_and_clock_rows(model: mujoco.MjModel, rows: np.ndarray, case: int) -> None:
    """:func:`_check_rows` then :func:`_clock_rows` of a case's samples 0..n - 1 from its
    own start time: for a record of at most :data:`CHECK_ROWS` rows in one pass over
    it, the clock t_0 + k h made once for both (the same operations as the two, the
    same bits); a longer one, or a row refused, by the two."""
    start = float(rows[0, 0])
    count = rows.shape[0]
    if count > CHECK_ROWS:
        _check_rows(model, rows, start, 0, count - 1, case)
        _clock_rows(model, rows, start, 0)
        return
    timestep = model.opt.timestep
    slack = 1e-9 * max(1.0, start + timestep * (count - 1))
    expected = _step_times(timestep, 0, count)
    if start != 0:
        # from t_0 = 0 the clock is h k itself: (+-0) + x is x for every x >= +0, the
        # same bits without the sum's array
        expected = start + expected
    times = rows[:, 0]
    gap = np.subtract(times, expected)
    if np.abs(gap, out=gap).max() <= slack and math.isfinite(rows.sum()):
        times[:] = expected
        return
    _check_rows(model, rows, start, 0, count - 1, case)  # raises, naming the row
    _clock_rows(model, rows, start, 0)


def _clock_rows(model: mujoco.MjModel, rows: np.ndarray, start: float, first: int) -> None:
    """Set the time of rows (samples ``first``, ``first + 1``, ...) to the run's own clock
    t_k = t_0 + k h (s), in place, :data:`CHECK_ROWS` rows at a time; called after
    :func:`_check_rows` has found each row one step on (within its slack).

    MuJoCo's ``data.time`` is a running sum, t += h rounded at each step, so its round-off
    drifts with the run, up to about eps k relative after k steps (1e-12 relative over a
    gyrocompass run's 192 580 steps: -3.7e-13 s at its end), and a rate fitted on it reads
    the drift as an error (that run's slow period: -1.49e-12 on MuJoCo's time, 2.1e-14 on
    k h). The dynamics never reads the time (controls come by step index), so sample k is
    exactly k steps on: t_0 + k h, h * k and the sum each rounded once, is its time. The
    states are rollout's otherwise; a run continued from a row carries this time."""
    timestep = model.opt.timestep
    for offset in range(0, rows.shape[0], CHECK_ROWS):
        at = first + offset
        block = rows[offset : offset + CHECK_ROWS]
        block[:, 0] = start + _step_times(timestep, at, block.shape[0])


def _simulate_streamed(
    model_list: list[mujoco.MjModel],
    initial_states: np.ndarray,
    nstep: int,
    controls: np.ndarray | None,
    control_spec: int,
    nu: int,
) -> list[Trajectory]:
    """:func:`simulate` with the records in a temporary file, each case rolled out
    :data:`STREAM_STEPS` steps at a time (the module docstring): the same numbers."""
    nbatch, nstate = initial_states.shape
    records = _Records()
    states = records.array((nbatch, nstep + 1, nstate))
    sensors = records.array((nbatch, nstep + 1, model_list[0].nsensordata))
    ctrl = records.array((nbatch, nstep + 1, nu))
    with mujoco_warnings_collected() as messages:
        for case in range(nbatch):
            model = model_list[case]
            data = mujoco.MjData(model)
            own = None if controls is None else controls[min(case, controls.shape[0] - 1)]
            start = float(initial_states[case, 0])
            _check_rows(model, initial_states[case : case + 1], start, 0, nstep, case)
            states[case, 0] = initial_states[case]
            state, warmstart, done = initial_states[case : case + 1], None, 0
            while done < nstep + 1:  # one step more than asked, as in simulate
                count = min(STREAM_STEPS, nstep + 1 - done)
                if own is not None:
                    held = own if own.shape[0] == 1 else own[done : done + count]
                    ctrl[case, done : done + count] = held
                stretch, stretch_sensors = rollout.rollout(
                    model,
                    data,
                    state,
                    None if own is None else held[None],
                    control_spec=int(control_spec),
                    nstep=count,
                    initial_warmstart=warmstart,
                )
                if messages:
                    raise SimulationFailed(f"MuJoCo warning: {_first_warning(messages)}")
                # stretch row j is the state after step done + j + 1: sample done + j + 1
                kept = min(count, nstep - done)
                _check_rows(model, stretch[0, :kept], start, done + 1, nstep, case)
                states[case, done + 1 : done + 1 + kept] = stretch[0, :kept]
                _clock_rows(model, states[case, done + 1 : done + 1 + kept], start, done + 1)
                sensors[case, done : done + count] = stretch_sensors[0]
                state, warmstart = stretch[:, -1], data.qacc_warmstart[None].copy()
                done += count
                records.release()
    trajectories = [
        _trajectory(model_list[case], states[case], ctrl[case], sensors[case])
        for case in range(nbatch)
    ]
    for trajectory in trajectories:
        trajectory.release = records.release
    return trajectories


class _Records:
    """Arrays mapped from unlinked temporary files: the disk holds them, this process
    keeps only the pages it touches, and :meth:`release` lets go of those."""

    def __init__(self) -> None:
        self._maps: list[mmap.mmap] = []

    def array(self, shape: tuple[int, ...]) -> np.ndarray:
        """A zeroed float64 array of ``shape`` in a new temporary file, its room reserved
        (a full disk is refused here, not met as a SIGBUS while writing)."""
        nbytes = 8 * int(np.prod(shape))
        if nbytes == 0:
            return np.zeros(shape)
        try:
            with tempfile.TemporaryFile(prefix="dynlab-record-") as handle:
                os.posix_fallocate(handle.fileno(), 0, nbytes)
                mapped = mmap.mmap(handle.fileno(), nbytes)
        except OSError as error:
            raise InputError(
                f"cannot keep the run's records ({nbytes / 1e6:.4g} MB) in a temporary file "
                f"in {tempfile.gettempdir()}: {error.strerror or error}; set TMPDIR to a "
                "writable directory with room, or shorten the run"
            ) from None
        self._maps.append(mapped)
        return np.frombuffer(mapped, dtype=np.float64).reshape(shape)

    def release(self) -> None:
        """Drop the pages written so far from this process (a shared file mapping keeps
        them in the page cache, so nothing is lost; they are read back when touched)."""
        for mapped in self._maps:
            mapped.madvise(mmap.MADV_DONTNEED)


_WARNING_NAMES = {
    "QACC": "mjWARN_BADQACC",
    "QVEL": "mjWARN_BADQVEL",
    "QPOS": "mjWARN_BADQPOS",
    "CTRL": "mjWARN_BADCTRL",
    "contact": "mjWARN_CONTACTFULL",
    "constraint": "mjWARN_CNSTRFULL",
    "Inertia": "mjWARN_INERTIA",
}


def _first_warning(messages: list[str]) -> str:
    """The first message, prefixed with the mjtWarning name it stands for."""
    message = messages[0]
    for key, name in _WARNING_NAMES.items():
        if re.search(key, message):
            return f"{name}: {message}"
    return message
