"""What the engine keeps between runs in one process: compiled models and scratch ``MjData``.

A run's fixed costs beside a short rollout are MuJoCo's: compiling the model (0.6 ms for a
small model, 5.5 ms for the inertia lab's meshes; CPU, load 7) and allocating an
``MjData`` (0.5 ms: MuJoCo's default arena of 13.6 MB), twice a run (one to write the
initial states, one for rollout). A process that runs the same system again (a
validation's run and its ladder, a sweep, an interactive re-run, ``dynlab bench``'s turns)
finds them here:

* :func:`compiled`: the model compiled from a system's spec with the parameters that reach
  it (:meth:`~labs.engine.system.System.model_key`) and an integrator, kept for the last
  :data:`MODELS` such keys (least recently used dropped). The compiler is deterministic,
  so a kept model is the one a compile would give; nothing in dynlab writes into a
  compiled model (a model at another timestep is a copy, labs/engine/compare.py).
* :func:`states`: a point's initial states on a kept model (read-only).
* :func:`prepared`: a point prepared (step, length, model, states, budget), read-only.
* :func:`scratch`: ``MjData`` of a model's sizes, per thread, reused for every model of
  the same file and sizes (the names a hook looks up through ``data.joint(...)`` are the
  file's). Every use starts from a state written into it: ``mj_resetData`` before the
  initial states and before each rollout (labs/engine/simulate.py: rollout sets each
  case's full physics state and the inputs it is given, not the others, so a ``ctrl``
  another lab's run left had driven the next run), unless the data provably holds what
  the reset would give that rollout (:func:`rollout_scratch`), so that the engine's
  records of a run on a used ``MjData`` equal a fresh one's number for number
  (tests/test_kept.py, tests/test_validation.py).

The models, copies, states and prepared points are forgotten when a closed form of
``analytic`` is replaced (:func:`forget_models`; tests/test_kept_closed_forms.py).
"""

from __future__ import annotations

import math
import operator
import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Any

import analytic

#: compiled models kept (distinct systems x parameter points x integrators): a registry's
#: validation plans 64 systems, a sweep of a model parameter compiles one per point
MODELS = 64
#: model files x sizes a thread keeps scratch ``MjData`` for (each holds MuJoCo's arena,
#: 13.6 MB by default, of which a short run touches a few pages)
DATAS = 4

_models: OrderedDict[Hashable, Any] = OrderedDict()
_models_lock = threading.Lock()
_local = threading.local()
_sizes_of: Callable[[Any], tuple[int, ...]] | None = None
_sizes_by_model: dict[int, tuple[Any, tuple[int, ...]]] = {}
#: bytes of model copies at other steps kept (:func:`at_step`: a pendulum's is 0.2 MB, a
#: 256-point amplitude sweep's 52 MB)
COPY_BYTES = 64e6
_copies: OrderedDict[tuple[int, float], tuple[Any, Any, int]] = OrderedDict()
_copy_bytes = 0


def compiled(key: Hashable, build: Callable[[], Any]) -> Any:
    """The model kept under ``key``, or ``build()``'s, then kept (a failed build is not)."""
    with _models_lock:
        model = _models.get(key)
        if model is not None:
            _models.move_to_end(key)
            return model
    model = build()
    with _models_lock:
        _models[key] = model
        while len(_models) > MODELS:
            _models.popitem(last=False)
    return model


def at_step(model: Any, timestep: float, make: Callable[[], Any]) -> Any:
    """The copy of the kept ``model`` at ``timestep``: ``make()``'s (a copy with its
    ``opt.timestep`` set: 0.3-1.2 ms for the pendulum), then kept, the last
    :data:`COPY_BYTES` of such copies (least recently used dropped). A sweep of the
    amplitude gives each point its own step, and so its own copy; a convergence ladder its
    rungs'. Nothing writes into a kept copy, as into a kept compile."""
    import mujoco

    global _copy_bytes
    key = (id(model), timestep)
    with _models_lock:
        held = _copies.get(key)
        if held is not None and held[0] is model:
            _copies.move_to_end(key)
            return held[1]
    made = make()
    size = int(mujoco.mj_sizeModel(made))
    with _models_lock:
        if key not in _copies:
            _copies[key] = (model, made, size)
            _copy_bytes += size
            _step_copies[id(made)] = (made, model)
        while _copy_bytes > COPY_BYTES and _copies:
            _, dropped, dropped_size = _copies.popitem(last=False)[1]
            _copy_bytes -= dropped_size
            _step_copies.pop(id(dropped), None)
    return made


#: id(copy) -> (copy, the kept model it copies at another step): the copies :func:`at_step`
#: keeps (each held, so that its id is not reused), for :func:`_resets_alike`
_step_copies: dict[int, tuple[Any, Any]] = {}


def _step_source(model: Any) -> Any:
    """The kept model ``model`` is a copy of at another step (:func:`at_step`), or itself."""
    held = _step_copies.get(id(model))
    return held[1] if held is not None and held[0] is model else model


def _resets_alike(last: Any, model: Any) -> bool:
    """Whether ``mj_resetData(last, data)`` leaves ``data`` as ``mj_resetData(model,
    data)`` does: the same model, or copies of one kept model at other steps
    (:func:`at_step`: a copy with its ``opt.timestep`` set, which a reset does not read:
    time 0, qpos0, the zeroed velocities, inputs and warm start, the mocap poses and
    eq_active0 are the model's arrays, equal in both; tests/test_kept.py compares every
    field), without history buffers or plugins, whose reset this does not follow. A
    convergence ladder's rungs are such copies, each one after the other on the same
    kept data: their resets (70 us each after a rollout, load 14) are skipped."""
    if last is model:
        return True
    return _step_source(last) is _step_source(model) and model.nhistory == 0 and model.nplugin == 0


#: initial states kept (:func:`states`): points x models, as :data:`MODELS`
STATES = 256
_states: OrderedDict[Hashable, tuple[Any, Any]] = OrderedDict()


def states(model: Any, key: Hashable, make: Callable[[], Any]) -> Any:
    """The initial states of a point on ``model`` (its ``key``: the system's class and
    the parameters), ``make()``'s the first time, then kept, read-only, for the last
    :data:`STATES` points: a lab's start is a function of its model and parameters alone
    (its hook writes them into a reset ``MjData``, ``mj_forward`` completes them:
    labs/engine/build.py), so a run after the first at the same point and step need not
    write them again (40-200 us a run: a reset, the hook, a forward per case)."""
    full = (id(model), key)
    with _models_lock:
        held = _states.get(full)
        if held is not None and held[0] is model:
            _states.move_to_end(full)
            return held[1]
    made = make()
    made.flags.writeable = False
    with _models_lock:
        _states[full] = (model, made)
        while len(_states) > STATES:
            _states.popitem(last=False)
    return made


#: prepared points kept (:func:`prepared`): as :data:`STATES`, and the bytes of their models
#: and states at most (each point's counted whole, a model shared by several counted in
#: each: a sweep of a model parameter holds a compile a point, which the prepared points
#: would otherwise keep past :data:`MODELS` and :data:`COPY_BYTES`)
PREPARED = 256
PREPARED_BYTES = 64e6
_prepared: OrderedDict[Hashable, tuple[Any, Any, int]] = OrderedDict()
_prepared_bytes = 0


def prepared(system: Any, key: Hashable, make: Callable[[], Any]) -> Any:
    """A point prepared for ``system`` (labs/engine/compare.py ``_prepare``: its step,
    length, model, initial states and budget), ``make()``'s the first time, then kept for
    the last :data:`PREPARED` keys within :data:`PREPARED_BYTES` (``key``: every input of
    the preparation, exactly: :func:`exact`); a failed ``make()`` (a refusal) is not kept."""
    import mujoco

    global _prepared_bytes
    full = (id(system), key)
    with _models_lock:
        held = _prepared.get(full)
        if held is not None and held[0] is system:
            _prepared.move_to_end(full)
            return held[1]
    made = make()
    size = int(mujoco.mj_sizeModel(made.model)) + int(made.states.nbytes)
    with _models_lock:
        if full not in _prepared:
            _prepared[full] = (system, made, size)
            _prepared_bytes += size
        while _prepared and (len(_prepared) > PREPARED or _prepared_bytes > PREPARED_BYTES):
            _prepared_bytes -= _prepared.popitem(last=False)[1][2]
    return made


_fields_of: dict[type, Callable[[Any], tuple]] = {}


def exact(p: Any) -> Hashable:
    """A key equal for two frozen ``Params`` exactly when their values are the same bits:
    the class and the values, and where a value is zero its sign (0.0 == -0.0, and the two
    can give other numbers: atan2, copysign). NaN, never equal to itself, never finds a
    kept entry (none is in range)."""
    cls = type(p)
    getter = _fields_of.get(cls)
    if getter is None:
        import dataclasses

        names = [f.name for f in dataclasses.fields(p)]
        if len(names) > 1:
            getter = operator.attrgetter(*names)
        elif names:
            single = operator.attrgetter(names[0])
            getter = lambda q: (single(q),)  # noqa: E731
        else:
            getter = lambda q: ()  # noqa: E731
        _fields_of[cls] = getter
    values = getter(p)
    if 0.0 in values:
        return cls, values, tuple(math.copysign(1.0, v) if v == 0 else 0.0 for v in values)
    return cls, values


def sizes(model: Any) -> tuple[int, ...]:
    """Every size of ``model`` (its integer ``n...`` fields: an ``MjData`` of these sizes
    serves it), read once a model object (11 us; a model's sizes never change), for the
    last :data:`MODELS` models asked (each held, so that its ``id`` is not reused)."""
    global _sizes_of
    held = _sizes_by_model.get(id(model))
    if held is not None and held[0] is model:
        return held[1]
    if _sizes_of is None:
        names = [a for a in dir(model) if a.startswith("n") and isinstance(getattr(model, a), int)]
        _sizes_of = operator.attrgetter(*names)  # one call for the 99 sizes
    found = _sizes_of(model)
    if len(_sizes_by_model) >= MODELS:
        _sizes_by_model.clear()
    _sizes_by_model[id(model)] = (model, found)
    return found


def scratch(model: Any, tag: Hashable, count: int = 1) -> list[Any]:
    """``count`` ``MjData`` of ``model``'s sizes for this thread, kept under ``tag`` (the
    model file) and the sizes; the same objects on the next call with the same key. Each
    one's ``data.model`` is its own copy of the first model it was made for. Whoever takes
    them may write anything into them: they lose their mark (:func:`rollout_scratch`)."""
    datas = _scratch(model, tag, count)
    marks = _marks()
    for data in datas:
        marks.pop(id(data), None)
    return datas


def rollout_scratch(model: Any, tag: Hashable, count: int, given: int) -> list[Any]:
    """:func:`scratch` for a rollout of ``model`` (the batch's first) that sets the input
    components ``given`` (an mjtState mask: the controls' spec, 0 without controls), each
    ``MjData`` reset with ``mj_resetData(model, data)`` unless it provably holds what a
    reset would give to that rollout, so that the reset is skipped (25-70 us after a
    rollout, 5 us repeated at once). Rollout sets each case's FULLPHYSICS state (time,
    qpos, qvel, act, history, plastic, plugin state), zeroes the solver's warm start
    (none given) and sets the inputs it is given, at every step; nothing else of an
    ``MjData`` carries from one step to the next but the other inputs (USER: ctrl,
    qfrc_applied, xfrc_applied, eq_active, mocap, userdata), which neither rollout nor a
    step writes, and the sleep state (only with mjENBL_SLEEP). So a data whose last use
    was a rollout that raised no warning (:func:`mark_rolled_out`), after a reset with
    this very ``model`` (or one whose reset is the same, :func:`_resets_alike`: a copy
    of it at another step) and with inputs outside ``given`` left untouched, holds a
    reset's USER state for it: its reset changes no number (tests/test_kept.py). Any
    other use (:func:`scratch`), a warning (its counters are cleared by the reset alone),
    another model or other inputs: reset."""
    import mujoco

    datas = _scratch(model, tag, count)
    marks = _marks()
    for data in datas:
        held = marks.pop(id(data), None)
        if (
            held is None
            or held[0] is not data
            or not _resets_alike(held[1], model)
            or held[2] & ~given
            or _sleeps(model)
        ):
            mujoco.mj_resetData(model, data)
    return datas


def _sleeps(model: Any) -> bool:
    """Whether ``model`` enables MuJoCo's sleeping (its sleep state is kept in the data),
    read once a model object (``model.opt`` is a 1-2 us view; each model held)."""
    held = _sleep_of.get(id(model))
    if held is not None and held[0] is model:
        return held[1]
    import mujoco

    sleeps = bool(model.opt.enableflags & mujoco.mjtEnableBit.mjENBL_SLEEP)
    if len(_sleep_of) >= MODELS:
        _sleep_of.clear()
    _sleep_of[id(model)] = (model, sleeps)
    return sleeps


_sleep_of: dict[int, tuple[Any, bool]] = {}


def mark_rolled_out(datas: list[Any], model: Any, written: int) -> None:
    """``datas`` (from :func:`rollout_scratch` for ``model``) were rolled out without a
    warning, writing the input components ``written`` and no other."""
    marks = _marks()
    for data in datas:
        marks[id(data)] = (data, model, written)


def _marks() -> dict[int, tuple[Any, Any, int]]:
    """This thread's marks: id(data) -> (data, the model of its last reset, the input
    components rollouts wrote since)."""
    marks = getattr(_local, "marks", None)
    if marks is None:
        marks = _local.marks = {}
    return marks


def _scratch(model: Any, tag: Hashable, count: int) -> list[Any]:
    import copy

    import mujoco

    kept = getattr(_local, "datas", None)
    if kept is None:
        kept = _local.datas = OrderedDict()
    key = (tag, sizes(model))
    datas = kept.setdefault(key, [])
    kept.move_to_end(key)
    while len(kept) > DATAS:
        marks = _marks()
        for dropped in kept.popitem(last=False)[1]:
            marks.pop(id(dropped), None)
    while len(datas) < count:
        # made for a private copy of the model (0.3 ms, once): a user may set its step
        # (labs/engine/compare.py: a lab's initial state reads it from ``data.model``)
        # without touching a model in use
        datas.append(mujoco.MjData(copy.copy(model)))
    return datas[:count]


def forget_models() -> None:
    """Forget every kept model, its copies at other steps, initial states and prepared
    points, keeping the scratch data (its marks name the models they were reset for, so
    a forgotten model's data is reset before its next use): called when a closed form of
    ``analytic`` is replaced (:func:`analytic.forget_on_change`), since a lab's edit of its
    model (the brachistochrone's curve, the bar's lumps), its initial states and its step
    may evaluate closed forms."""
    global _copy_bytes, _prepared_bytes
    with _models_lock:
        _models.clear()
        _copies.clear()
        _step_copies.clear()
        _states.clear()
        _prepared.clear()
        _copy_bytes = _prepared_bytes = 0


analytic.forget_on_change(forget_models)


def clear(*, data: bool = True) -> None:
    """Forget every kept model and (unless ``data`` is False) this thread's scratch data:
    the process's state before its first run."""
    forget_models()
    _sizes_by_model.clear()
    _local.marks = {}
    if data:
        _local.datas = OrderedDict()
