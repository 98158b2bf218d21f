"""Runs, sweeps and convergence studies: simulation measured against prediction.

Data flows one way: parameters -> model (MjSpec) -> initial states -> rollout ->
trajectories -> ``System.measure`` -> compared with ``System.predict`` -> results whose
``to_json`` is the ``dynlab --json`` contract (fields are only ever added).
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import math
import sys
import threading
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

import analytic
from labs.engine import budget, kept, measure, tolerance
from labs.engine.build import build_model, check_positive, initial_states
from labs.engine.errors import DynlabError, InputError, MeasurementFailed
from labs.engine.forces import THREADS, has_passive_force, passive_forces
from labs.engine.simulate import Trajectory, simulate
from labs.engine.system import Convergence, System

Progress = Callable[[str], None] | None


@dataclass
class QuantityResult:
    name: str
    unit: str
    simulated: float
    predicted: float
    error: float
    error_kind: str
    tolerance: float
    passed: bool
    reason: str = ""
    description: str = ""
    #: False: informational (the gap to an idealization); never counted as a pass or a fail.
    #: ``passed`` then says only whether the gap lies within its expected size.
    graded: bool = True

    @property
    def verdict(self) -> str:
        """'pass', 'FAIL' or 'info' (an informational quantity)."""
        if not self.graded:
            return "info"
        return "pass" if self.passed else "FAIL"

    def to_json(self) -> dict[str, Any]:
        return {k: _finite_or_none(v) for k, v in asdict(self).items()}


@dataclass
class RunResult:
    system: str
    parameters: dict[str, float]
    integrator: str
    timestep: float
    duration: float
    quantities: list[QuantityResult]
    trajectories: list[Trajectory] = field(default_factory=list, repr=False)
    wall_time: float = 0.0
    #: the system's book section, carried so that a result needs no registry to be shown
    section: str = ""
    #: the accuracy target the step was chosen for (the estimated relative error of the
    #: convergence quantity; None when --timestep set the step) and the steps it cost
    accuracy: float | None = None
    steps: int = 0

    @property
    def graded(self) -> list[QuantityResult]:
        """The quantities that count (informational ones left out)."""
        return [q for q in self.quantities if q.graded]

    @property
    def passed(self) -> bool:
        return all(q.passed for q in self.graded)

    def to_json(self) -> dict[str, Any]:
        return {
            "system": self.system,
            "section": self.section,
            "parameters": dict(self.parameters),
            "integrator": self.integrator,
            "timestep": self.timestep,
            "duration": self.duration,
            "accuracy": self.accuracy,
            "steps": self.steps,
            "passed": self.passed,
            "quantities": [q.to_json() for q in self.quantities],
        }


@dataclass
class ConvergenceResult:
    quantity: str
    timesteps: list[float]
    errors: list[float]
    observed_order: float
    expected_order: float
    passed: bool
    #: the parameter the ladder scales when it is not the timestep, and its values
    parameter: str | None = None
    parameter_values: list[float] | None = None
    #: each rung's tolerance of the convergence quantity (its own step and parameters)
    tolerances: list[float] | None = None
    #: how the study passed: "order" (within ORDER_SLACK of the expected order),
    #: "within tolerance" (above it, every rung's error under its own tolerance:
    #: :func:`convergence_result`), or "" (it failed)
    passed_by: str = ""

    def to_json(self) -> dict[str, Any]:
        return {k: _finite_or_none(v) for k, v in asdict(self).items()}


def _finite_or_none(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, list):
        return [_finite_or_none(v) for v in value]
    return value


def _compare(
    system: System,
    p: Any,
    timestep: float,
    measured: Mapping[str, float],
    predicted: Mapping[str, float],
) -> list[QuantityResult]:
    results = []
    for q, allowed in zip(system.quantities, _tolerances(system, p, timestep), strict=True):
        sim, pred = q.present(p, measured[q.name]), float(predicted[q.name])
        error = q.error(sim, pred)
        results.append(
            QuantityResult(
                name=q.name,
                unit=q.unit,
                simulated=sim,
                predicted=pred,
                error=error,
                error_kind=q.error_kind,
                tolerance=allowed,
                passed=bool(math.isfinite(error) and error <= allowed),
                reason=q.reason,
                description=q.description,
                graded=q.graded,
            )
        )
    return results


def _tolerances(system: System, p: Any, timestep: float) -> tuple[float, ...]:
    """Every quantity's tolerance at ``p`` and ``timestep`` over the run being judged
    (:meth:`Quantity.tolerance_at`, in the order of ``system.quantities``), kept per point
    (:data:`TOLERANCE_SETS`): one look-up a run where each quantity's own was one (a hash
    of the point) a quantity."""
    key = (id(system), kept.exact(p), timestep, tolerance.current_run_length())
    held = _TOLERANCE_SETS.get(key)
    if held is not None and held[0] is system:
        return held[1]
    values = tuple(q.tolerance_at(p, timestep) for q in system.quantities)
    if len(_TOLERANCE_SETS) >= TOLERANCE_SETS:
        _TOLERANCE_SETS.clear()
    _TOLERANCE_SETS[key] = (system, values)
    return values


#: points whose tolerances are kept (:func:`_tolerances`)
TOLERANCE_SETS = 1024
_TOLERANCE_SETS: dict[Any, tuple[System, tuple[float, ...]]] = {}
analytic.forget_on_change(_TOLERANCE_SETS.clear)


def _params_dict(p: Any) -> dict[str, float]:
    """The point's parameters by name, a new dict (the result's own); the names and values
    made once a point (:data:`PARAMS_DICTS` kept): ``{name: float(value)}`` over the
    fields, 11-15 us a run."""
    key = kept.exact(p)
    held = _PARAMS_DICTS.get(key)
    if held is None:
        # the fields' values directly: ``asdict`` deep-copies each float first
        held = {f.name: float(getattr(p, f.name)) for f in dataclasses.fields(p)}
        if len(_PARAMS_DICTS) >= PARAMS_DICTS:
            _PARAMS_DICTS.clear()
        _PARAMS_DICTS[key] = held
    return dict(held)


#: points whose parameter dicts are kept (:func:`_params_dict`)
PARAMS_DICTS = 256
_PARAMS_DICTS: dict[Any, dict[str, float]] = {}


@dataclass(frozen=True)
class _Prepared:
    p: Any
    model: Any
    states: np.ndarray
    nstep: int
    duration: float
    timestep: float
    accuracy: float | None = None
    #: the target is the lab's own (``accuracy`` is then None until :func:`run_result`
    #: asks the system): its estimate evaluates the lab's tolerance, a closed form that
    #: can cost 0.1 s, which a validation's planning need not pay before its pool starts
    own_target: bool = False
    #: the run's length the user set (``--duration``), or None: the lab's own. The
    #: prediction and the tolerances are evaluated over it
    #: (:func:`labs.engine.tolerance.run_length`); the step stays the one chosen for the
    #: lab's own run, and ``accuracy`` the target it was chosen for
    asked_duration: float | None = None
    #: float64 values a trajectory records per step (:func:`_row_size`), read once a point
    row_size: int = 0

    def target(self, system: System) -> float | None:
        """The accuracy target the step was chosen for (None: ``--timestep`` set it)."""
        return system.default_accuracy(self.p) if self.own_target else self.accuracy


def _copy_at(model: Any, dt: float) -> Any:
    """A copy of ``model`` with its step set to ``dt`` (s)."""
    import copy

    copied = copy.copy(model)
    copied.opt.timestep = check_positive("timestep", dt)
    return copied


class _ModelCache:
    """Compiled models of one batch by the parameters that reach them, and a scratch
    MjData for every model of the same sizes (for writing initial states).

    A model asked for at another timestep (a convergence study's rungs, a sweep of the
    step) is a copy of the one compiled with the same parameters, its ``opt.timestep``
    set: the compiler uses no timestep (every system's ladder, copied against compiled,
    gives byte-identical MJB files), and a copy costs 0.3 ms of CPU where a compile costs
    0.6 ms (a small model; 5.5 ms for the inertia lab's). The compiled models and the
    scratch ``MjData`` are the process's (labs/engine/kept.py): a run after the first at
    the same point compiles nothing and allocates no ``MjData``."""

    def __init__(self) -> None:
        self._models: dict[tuple, Any] = {}
        self._compiled: dict[tuple, Any] = {}
        self._file: str = ""

    def model(self, system: System, p: Any, integrator: str | None, dt: float) -> Any:
        key = (system.model_key(p), integrator, dt)
        self._file = system.model_file
        if key not in self._models:
            compiled = self._compiled.get(key[:2])
            if compiled is None:
                # the kept compile's timestep is the first asked of it: another is a copy
                compiled = kept.compiled(
                    (type(system), system.model_file, key[0], integrator or system.integrator),
                    lambda: build_model(system, p, integrator=integrator, timestep=dt),
                )
                self._compiled[key[:2]] = compiled
            if compiled.opt.timestep == dt:
                model = compiled
            else:
                model = kept.at_step(compiled, dt, lambda: _copy_at(compiled, dt))
            self._models[key] = model
        return self._models[key]

    def data(self, model: Any) -> Any:
        """The thread's scratch MjData for ``model``'s sizes (labs/engine/kept.py), its
        ``data.model`` (kept.py's private copy of a model of those sizes) at ``model``'s
        step: a lab's ``initial_states`` may read the step there (the base-driven
        vibration labs' start velocity, the hard-sphere approach); a convergence rung at
        another step had been started with the step of the model the MjData was made for."""
        data = kept.scratch(model, self._file)[0]
        data.model.opt.timestep = model.opt.timestep
        return data


def _prepare(
    system: System,
    p: Any,
    integrator: str | None,
    timestep: float | None,
    duration: float | None,
    cache: _ModelCache | None = None,
    accuracy: float | None = None,
    own: bool = False,
) -> _Prepared:
    """One point prepared: its step, length, model and initial states, against the budget.

    ``own``: the step and the duration are the lab's own (a convergence rung: its step
    times a declared factor, its duration), so the refusals of a step or a duration the
    user set are not asked (each evaluates the lab's closed forms again, a third of
    validate's planning).

    A point prepared is kept (:func:`labs.engine.kept.prepared`, read-only: the dataclass
    is frozen, its states not writeable), keyed by the system and every input bit for bit
    (:func:`labs.engine.kept.exact`): its step, length, model, states and budget are
    functions of those alone (the lab's hooks are closed forms of the frozen ``Params``;
    the compiler is deterministic), so a run after the first at the same point asks none
    of them again (50-220 us a run); a refusal is never kept, it is raised again. The key
    holds the identities of what the system instance holds of its own too (a hook a test
    replaced on it, the checked points it was given afresh), so such a system is
    prepared anew."""
    own_state = tuple(map(id, vars(system).values()))
    key = (kept.exact(p), integrator, timestep, duration, accuracy, own, own_state)
    return kept.prepared(
        system,
        key,
        lambda: _prepare_point(system, p, integrator, timestep, duration, cache, accuracy, own),
    )


def _prepare_point(
    system: System,
    p: Any,
    integrator: str | None,
    timestep: float | None,
    duration: float | None,
    cache: _ModelCache | None,
    accuracy: float | None,
    own: bool,
) -> _Prepared:
    """:func:`_prepare` of a point not kept."""
    cache = cache or _ModelCache()
    asked = None
    if timestep is not None:
        dt = check_positive("timestep", timestep)
        if not own:
            budget.check_timestep(system, p, dt)
        target = None
    else:
        if accuracy is not None:
            check_positive("accuracy", accuracy, "relative error")
        # the step is the one chosen for the lab's own run (its estimate over the default
        # length: a --duration of 1e308 s is the budget's to refuse, not a step's to meet)
        with lab_hook(system, "timestep"):
            dt = system.timestep_for(p, accuracy)
        target = accuracy
    if duration is not None:
        length = check_positive("duration", duration)
        if not own:
            budget.check_duration(system, p, length, dt)
            asked = length
    else:
        with lab_hook(system, "duration"):
            length = system.duration_for(p, dt)
    steps = length / dt - 1e-9
    with lab_hook(system, "edit"):
        model = cache.model(system, p, integrator, dt)
    with lab_hook(system, "initial_states"):
        states = kept.states(
            model, (type(system), p), lambda: initial_states(system, model, p, cache.data(model))
        )
    # the point alone against the budget, before any integer or array is made of its steps
    row_size = _row_size(model, system)
    budget.check_budget(
        system,
        [p],
        steps,
        states.shape[0],
        row_size,
        {"timestep": timestep, "duration": duration},
    )
    nstep = max(1, int(math.ceil(steps)))
    own = timestep is None and accuracy is None
    return _Prepared(p, model, states, nstep, nstep * dt, dt, target, own, asked, row_size)


@contextlib.contextmanager
def lab_hook(system: System, hook: str) -> Iterator[None]:
    """A failure of the lab's own ``hook`` (``edit``, ``check``, ...) inside the block,
    reported as one line naming the system, the hook and where in the lab's code it
    failed, exit 4 (:class:`MeasurementFailed`: the lab's code failed, not the input),
    never a traceback. The tool's own errors (an :class:`InputError` a ``check()``
    raises on purpose, MuJoCo's flags) pass through unchanged."""
    try:
        yield
    except DynlabError:
        raise
    except Exception as error:
        raise MeasurementFailed(
            f"{system.name}: the lab's {hook}() hook failed{_where(error)} "
            f"({type(error).__name__}: {_one_line(error)}); this is a fault in the lab's "
            "code, not in the parameters given: report it with the command that ran"
        ) from None


def _one_line(error: BaseException, limit: int = 300) -> str:
    """The error's text on one line (MuJoCo's bindings list their overloads on several),
    cut at ``limit`` characters."""
    text = " ".join(str(error).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _where(error: BaseException) -> str:
    """' at <file> line N': the innermost frame of ``error``'s traceback outside the
    engine (the lab's module, or the test defining a lab), or '' if there is none."""
    import os
    import traceback

    where = ""
    for frame in traceback.extract_tb(error.__traceback__):
        path = frame.filename.replace(os.sep, "/")
        if "/labs/engine/" in path or not path.endswith(".py"):
            continue
        for root in ("/labs/", "/tests/", "/analytic/"):
            if root in path:
                path = path[path.rindex(root) + 1 :]
                break
        where = f" at {path} line {frame.lineno}"
    return where


def _row_size(model: Any, system: System) -> int:
    """float64 values a trajectory records per step: full physics state, controls (the
    components of the system's control spec: mjSTATE_CTRL's nu, or e.g. 6 per body for
    applied Cartesian forces), sensors: the width ``simulate`` records and streams by."""
    import mujoco

    return (
        mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        + max(mujoco.mj_stateSize(model, system.control_components()), 1)
        + model.nsensordata
    )


def check_points(system: System, points: Sequence[_Prepared], options: Mapping) -> None:
    """The budget over one batch: all its cases run the batch's largest nstep."""
    nstep = max(pt.nstep for pt in points)
    ncase = sum(pt.states.shape[0] for pt in points)
    row_size = points[0].row_size or _row_size(points[0].model, system)
    budget.check_budget(system, [pt.p for pt in points], nstep, ncase, row_size, options)


def simulate_points(system: System, points: Sequence[_Prepared]) -> list[list[Trajectory]]:
    """Simulate several prepared parameter points in one batched rollout.

    All cases of all points share one nstep (the largest): a point asked for less simply
    runs longer, which its measurement may use or ignore.
    """
    nstep, models, states, control, owners = _batch(system, points)
    spec = None if system.control_spec is None else system.control_components()
    with _applied_forces(system, points) as nthread:
        trajectories = simulate(
            models,
            states,
            nstep,
            controls=control,
            nthread=nthread,
            scratch=system.model_file,
            **({} if spec is None else {"control_spec": spec}),
        )
    grouped: list[list[Trajectory]] = [[] for _ in points]
    for owner, traj in zip(owners, trajectories, strict=True):
        grouped[owner].append(traj)
    return grouped


def _batch(system: System, points: Sequence[_Prepared]) -> tuple:
    """(nstep, models, initial states, controls, owners) of one batched rollout of
    ``points``: every case's model, its initial state and its controls (the lab's
    ``controls`` hook at the batch's nstep), and the point it belongs to.

    A batch of kept points (frozen, their states read-only: labs/engine/kept.py) is kept
    too, the last :data:`BATCHES` by the points' identities and the system's own state
    (as ``_prepare``'s key: a hook replaced on the system makes another batch), its arrays
    read-only: its states and controls are functions of those points alone (the hook is a
    closed form of the model, the point and nstep), so a run after the first at the same
    point concatenates and asks nothing again, and rollout's held controls are kept with
    it (labs/engine/simulate.py ``_held_controls``)."""
    key = (id(system), tuple(map(id, points)), tuple(map(id, vars(system).values())))
    held = _BATCHES.get(key)
    if held is not None:
        # the entry holds the system, the points and the system's own state it was made
        # of, so no other object can have their ids meanwhile: a key found is those very
        # objects (an identity check of each point had cost 2-8 us a run)
        return held[2]
    nstep = max(pt.nstep for pt in points)
    models, states, controls, owners = [], [], [], []
    for i, pt in enumerate(points):
        ncase = pt.states.shape[0]
        models += [pt.model] * ncase
        states.append(pt.states)
        owners += [i] * ncase
        u = system.controls(pt.model, pt.p, nstep)
        if u is not None:
            controls.append(np.broadcast_to(u, (ncase, nstep, u.shape[-1])))
    control = np.concatenate(controls) if controls else None
    if controls and len(controls) != len(points):
        raise ValueError(f"{system.name}: controls given for some points only")
    batch = (nstep, models, np.concatenate(states), control, owners)
    if all(isinstance(pt, _Prepared) and not pt.states.flags.writeable for pt in points):
        batch[2].flags.writeable = False
        if control is not None:
            control.flags.writeable = False
        if len(_BATCHES) >= BATCHES:
            _BATCHES.clear()
        _BATCHES[key] = (system, tuple(points), batch, tuple(vars(system).values()))
    return batch


#: batches of kept points kept (:func:`_batch`; each holds its points, models and states)
BATCHES = 8
_BATCHES: dict[Any, tuple[System, tuple, tuple, tuple]] = {}
analytic.forget_on_change(_BATCHES.clear)


def simulate_by_state_size(system: System, points: Sequence[_Prepared]) -> list[list[Trajectory]]:
    """:func:`simulate_points` for points whose models may differ in size (a bar lumped
    into 50 and into 200 masses): one batched rollout per state size, in the points'
    order (rollout takes models of one state size only)."""
    sizes: dict[int, list[int]] = {}
    for i, pt in enumerate(points):
        sizes.setdefault(int(pt.states.shape[1]), []).append(i)
    grouped: list[list[Trajectory]] = [[] for _ in points]
    for indices in sizes.values():
        for i, trajectories in zip(
            indices, simulate_points(system, [points[i] for i in indices]), strict=True
        ):
            grouped[i] = trajectories
    return grouped


def _applied_forces(
    system: System, points: Sequence[_Prepared]
) -> contextlib.AbstractContextManager[int | None]:
    """The system's passive force installed for the block, and the rollout threads to use
    (one with a Python callback: labs/engine/forces.py; None: the engine's default); for
    a system without one, a block that does nothing, one kept ``nullcontext`` (a
    generator's context had been made, entered and left every run)."""
    if not has_passive_force(system):
        return _NO_FORCE
    return _installed_forces(system, points)


_NO_FORCE = contextlib.nullcontext(None)


@contextlib.contextmanager
def _installed_forces(system: System, points: Sequence[_Prepared]) -> Iterator[int]:
    """:func:`_applied_forces` of a system with a passive force."""
    table = {id(pt.model): _bound_force(system.passive_force, pt.p) for pt in points}
    with passive_forces(table):
        yield THREADS


def _bound_force(force: Callable[[Any, Any, Any], None], p: Any) -> Callable[[Any, Any], None]:
    """``force(model, data, p)`` as a callback of (model, data): one Python call between
    the dispatcher and the lab's force (a partial of a module function calling the
    system's method had been two, four times a step)."""

    def call(model: Any, data: Any) -> None:
        force(model, data, p)

    return call


def run(
    system: System,
    values: Mapping[str, float] | None = None,
    *,
    integrator: str | None = None,
    timestep: float | None = None,
    duration: float | None = None,
    accuracy: float | None = None,
) -> RunResult:
    """Simulate ``system`` at ``values`` (over its defaults) and compare with the prediction.

    ``accuracy`` asks for the step whose estimated error meets it (default: the lab's own
    target); ``timestep`` sets the step itself.
    """
    return run_many(
        system,
        [values or {}],
        integrator=integrator,
        timestep=timestep,
        duration=duration,
        accuracy=accuracy,
    )[0]


def run_many(
    system: System,
    points: Sequence[Mapping[str, float]],
    *,
    integrator: str | None = None,
    timestep: float | None = None,
    duration: float | None = None,
    accuracy: float | None = None,
) -> list[RunResult]:
    """Every parameter point in ``points``, simulated in one batched rollout, after the
    whole batch is checked against the budget (labs/engine/budget.py)."""
    start = time.perf_counter()
    # one BLAS limit for the whole batch (the checks, the preparation's closed forms, the
    # measurements and comparisons; MuJoCo uses no BLAS): the blocks inside are no-ops
    with one_blas_thread():
        key = _run_key(system, points, integrator, timestep, duration, accuracy)
        if key is None:
            prepared = _checked_points(system, points, integrator, timestep, duration, accuracy)
        else:
            prepared = [
                kept.prepared(
                    system,
                    key,
                    lambda: _checked_points(
                        system, points, integrator, timestep, duration, accuracy
                    )[0],
                )
            ]
        grouped = simulate_by_state_size(system, prepared)
        results = [
            run_result(system, pt, trajectories, integrator)
            for pt, trajectories in zip(prepared, grouped, strict=True)
        ]
    elapsed = time.perf_counter() - start
    for r in results:
        r.wall_time = elapsed / len(results)
    return results


def _checked_points(
    system: System,
    points: Sequence[Mapping[str, float]],
    integrator: str | None,
    timestep: float | None,
    duration: float | None,
    accuracy: float | None,
) -> list[_Prepared]:
    """Every point of ``points`` checked (``System.params``), prepared (:func:`_prepare`)
    and the batch checked against the budget (:func:`check_points`)."""
    cache = _ModelCache()
    prepared = []
    for v in points:
        with lab_hook(system, "check"):
            p = system.params(v)
        prepared.append(_prepare(system, p, integrator, timestep, duration, cache, accuracy))
    check_points(system, prepared, {"timestep": timestep, "duration": duration})
    return prepared


def _run_key(
    system: System,
    points: Sequence[Mapping[str, float]],
    integrator: str | None,
    timestep: float | None,
    duration: float | None,
    accuracy: float | None,
) -> tuple | None:
    """The key a one-point run's checked, prepared point is kept under
    (:func:`labs.engine.kept.prepared`, beside :func:`_prepare`'s), or None (not kept:
    several points, or a value not a plain ``int`` or ``float``).

    The point :func:`_checked_points` makes is a function of these inputs alone, bit for
    bit, and of the system's own state (as :func:`_prepare`'s key: a hook replaced on the
    instance makes another key): ``System.params`` turns the values into the frozen
    ``Params`` and checks them, ``_prepare`` is kept by those, and the budget's check of a
    batch of that point alone is a function of it; a refusal raises before anything is
    kept, so it is raised again each time. A re-run at the same point so skips the
    values' checks, the ``Params`` and its hash, ``_prepare``'s key and the budget (22, 17
    and 11 us of a warm rotor run after its rollout, load 8), for this key and one
    look-up (9 and 6 us there).
    Each value enters with its type and, where zero, its sign (0.0 == -0.0 == 0: the
    integer 0 and 0.0 make the same ``Params``, -0.0 another)."""
    if len(points) != 1:
        return None
    values = points[0] or {}
    numbers = (*values.values(), timestep, duration, accuracy)
    for number in numbers:
        if number is not None and type(number) not in _PLAIN_NUMBERS:
            return None
    signs = tuple(math.copysign(1.0, n) for n in numbers if n == 0) if 0 in numbers else ()
    own_state = tuple(map(id, vars(system).values()))
    return ("run", tuple(values.items()), integrator, *numbers[-3:], signs, own_state)


_PLAIN_NUMBERS = (float, int)


@functools.cache
def _blas_threads(scipy_loaded: bool) -> Any:
    """The process's BLAS thread pools, found once per state of ``scipy_loaded``
    (threadpoolctl lists the loaded libraries: 5-50 ms; a limit set through it afterwards
    costs 0.1 ms). scipy bundles an OpenBLAS of its own, loaded with ``scipy.linalg``
    (lazily: half the systems' runs never import it), which a controller found before
    that import does not see: its two threads were never limited. A lab whose tolerances
    import scipy.linalg (``vibration_isolation``'s matrix exponentials) then spent 44 ms
    of CPU a run in them at load 10, against 1 ms with one thread, and `dynlab bench
    --family vibration` read 1.65. So the pools are listed again once scipy's is loaded
    (the run that loads it inside the limit is the one not limited)."""
    from threadpoolctl import ThreadpoolController

    return ThreadpoolController()


def one_blas_thread() -> Any:
    """BLAS (numpy's and scipy's OpenBLAS) on one thread, the one limit every part of
    dynlab sets: a threadpoolctl limiter, used as a context (``with one_blas_thread():``,
    the previous limits restored on leaving the block: the measurements and closed forms
    run there) or held (the interactive server sets it when it starts and gives the
    threads back with ``restore_original_limits()`` when it closes). The labs' ``check``
    hooks run under it too (``params``): bicycle_free_runs' check evaluates the linear
    theory's lean at 4001 times, 7.7 ms of CPU with two threads against 1.7 ms with one
    (load 20).

    Their least-squares fits (``np.polyfit``, ``np.linalg.lstsq``, scipy's fits) are a few
    columns against 10^3-10^5 samples, too small to split: on this 2-core machine (load
    15-25) OpenBLAS's two threads spun and waited, and the same measurements took 2.2x
    the CPU time (five labs' measure and compare: 3.58 s against 1.65 s; the pendulous
    gyrocompass's 0.80 s against 0.16 s), with every number bit-identical (their JSON
    documents compared). ``validate``'s two worker processes had each started two BLAS
    threads on the two cores. An interactive re-run is recorded from small arrays (the
    pendulum's 276 keyframes: 4668 framing points projected on 102 directions, 3x3
    products): its recording took 89-97 ms of CPU with two threads and 67-72 ms with one
    (three runs of ten each, in turns, load average 40), the wall time 574-907 ms
    against 440-535 ms. MuJoCo uses no BLAS.

    Inside a block already limited (a run's measurement inside ``run_many``'s block, or
    the server's held limit) it is a no-op (the libraries' threads are already one: the
    limit's six ctypes calls were 19 us of a run), unless scipy's OpenBLAS was loaded
    since every limit in force was set: that one is then limited too."""
    scipy = "scipy.linalg" in sys.modules
    if _LIMITS[0] and (_LIMITS[1] or not scipy):
        return _NESTED
    return _BlasLimit(_blas_libraries(scipy), scipy)


@functools.cache
def _blas_libraries(scipy_loaded: bool) -> tuple[Any, ...]:
    """The BLAS libraries' controllers of :func:`_blas_threads` (user_api "blas")."""
    return tuple(
        lib for lib in _blas_threads(scipy_loaded).lib_controllers if lib.user_api == "blas"
    )


class _BlasLimit:
    """Every BLAS library on one thread from construction until :meth:`restore_original_limits`
    (or the end of a ``with`` block): threadpoolctl's own per-library calls (2-3 us each),
    without its limiter's bookkeeping, which cost 54 us a block (two blocks a run: a tenth
    of a 116-step run's rollout)."""

    def __init__(self, libraries: tuple[Any, ...], scipy: bool) -> None:
        self._original = []
        for lib in libraries:
            threads = lib.get_num_threads()
            if threads != 1:
                lib.set_num_threads(1)
                if threads is not None:  # None: the library cannot say (nothing to restore)
                    self._original.append((lib, threads))
        self._scipy = scipy
        self._held = True
        with _LIMITS_LOCK:
            _LIMITS[0] += 1
            _LIMITS[1] += scipy

    def __enter__(self) -> _BlasLimit:
        return self

    def __exit__(self, *_: Any) -> None:
        self.restore_original_limits()

    def restore_original_limits(self) -> None:
        """The thread counts each library had before the limit."""
        original, self._original = self._original, []
        for lib, threads in reversed(original):
            lib.set_num_threads(threads)
        if self._held:
            self._held = False
            with _LIMITS_LOCK:
                _LIMITS[0] -= 1
                _LIMITS[1] -= self._scipy


class _NestedLimit:
    """:func:`one_blas_thread` inside a limit already in force: nothing to set or restore."""

    def __enter__(self) -> _NestedLimit:
        return self

    def __exit__(self, *_: Any) -> None:
        pass

    def restore_original_limits(self) -> None:
        pass


_NESTED = _NestedLimit()
#: the limits in force in this process (:class:`_BlasLimit` not yet restored): how many,
#: and how many of them were set with scipy's OpenBLAS loaded (and so limit it too)
_LIMITS = [0, 0]
_LIMITS_LOCK = threading.Lock()


def run_result(
    system: System, pt: _Prepared, trajectories: list[Trajectory], integrator: str | None
) -> RunResult:
    """The comparison of one prepared point's simulated ``trajectories``."""
    with one_blas_thread():
        measured = _measure(system, trajectories, pt)
        with tolerance.run_length(pt.asked_duration):
            quantities = _compare(
                system, pt.p, pt.timestep, measured, _predict_measured(system, pt, measured)
            )
        accuracy = pt.target(system)
    return RunResult(
        system=system.name,
        parameters=_params_dict(pt.p),
        integrator=integrator or system.integrator,
        timestep=pt.timestep,
        duration=pt.duration,
        quantities=quantities,
        trajectories=trajectories,
        section=system.section,
        accuracy=accuracy,
        steps=pt.nstep,
    )


def _predict_measured(system: System, pt: _Prepared, measured: dict[str, float]) -> dict:
    """The lab's prediction at the run's measured state, a closed form refusing that state
    reported (exit 4, naming it) rather than a traceback: the run left the regime the lab's
    closed forms describe (a disk that fell handed its steady circle a negative tilt)."""
    try:
        if type(system).predict_measured is System.predict_measured:
            return _prediction(system, pt.p)
        return system.predict_measured(pt.p, measured)
    except DynlabError:
        raise
    except MEASUREMENT_ERRORS as error:
        raise MeasurementFailed(
            f"{system.name}: the closed form cannot be evaluated at the run's measured state "
            f"({type(error).__name__}: {error}): the simulated motion left the regime the lab "
            "compares; move the parameters back toward their defaults"
        ) from None


def _prediction(system: System, p: Any) -> dict:
    """``system.predict(p)`` over the run being judged (the run's length,
    :func:`labs.engine.tolerance.run_length`), for a lab whose comparison does not read the
    measured state (``predict_measured`` not overridden): the lab's closed forms of the
    frozen ``Params`` alone (0.02-0.2 ms a run: the inertia lab's 17, the torque-free
    body's elliptic functions), kept for the last :data:`PREDICTIONS` points, keyed
    exactly (:func:`labs.engine.kept.exact`), by the system's ``predict`` and its own state
    (a hook replaced on the class or the instance predicts anew), and forgotten when a
    closed form of ``analytic`` is replaced (``mock.patch``, ``monkeypatch``: the
    replacement clears the kept points, :func:`analytic.forget_on_change`, so the key
    carries nothing of it and a run pays nothing for it). The dict is the kept one: the
    comparison only reads it. A refusal is never kept."""
    key = (
        id(system),
        type(system).predict,
        tuple(map(id, vars(system).values())),
        kept.exact(p),
        tolerance.current_run_length(),
    )
    held = _PREDICTIONS.get(key)
    if held is not None and held[0] is system:
        return held[1]
    value = system.predict(p)
    if len(_PREDICTIONS) >= PREDICTIONS:
        _PREDICTIONS.clear()
    _PREDICTIONS[key] = (system, value)
    return value


#: points whose predictions are kept (:func:`_prediction`)
PREDICTIONS = 1024
_PREDICTIONS: dict[Any, tuple[System, dict]] = {}
analytic.forget_on_change(_PREDICTIONS.clear)


def _measure(
    system: System, trajectories: list[Trajectory], pt: _Prepared, study: bool = False
) -> dict[str, float]:
    """The point's measurement (``study``: the convergence quantity's alone, from the cases
    a rung simulates: :meth:`System.measure_study`), a measurement error reported."""
    # a point run longer than asked (shared nstep of a batch) is measured on its own length
    n = pt.nstep + 1
    trimmed = [
        Trajectory(
            model=tr.model,
            time=tr.time[:n],
            qpos=tr.qpos[:n],
            qvel=tr.qvel[:n],
            act=tr.act[:n],
            ctrl=tr.ctrl[:n],
            sensordata=tr.sensordata[:n],
            release=tr.release,
        )
        if tr.time.size > n
        else tr
        for tr in trajectories
    ]
    try:
        if study:
            return system.measure_study(trimmed, pt.p)
        return system.measure(trimmed, pt.p)
    except DynlabError:
        raise
    except MEASUREMENT_ERRORS as error:
        raise MeasurementFailed(
            f"{system.name}: could not measure {_stage(error)} over {pt.duration:.4g} s "
            f"of simulation ({type(error).__name__}: {error}); lengthen --duration or move "
            "the parameters back toward their defaults"
        ) from None


def _stage(error: BaseException) -> str:
    """What was being measured when ``error`` was raised, in words, and where.

    The innermost frame of the traceback in the measurement code (a lab under ``labs/``
    or the engine's measurement helpers) names the stage: ``measure.period`` -> "the
    period", a lab's ``_fit_decay`` -> "the decay"; the innermost frame in the lab itself
    gives the line ("the period (labs/pendulum/simple_pendulum.py line 167)").
    """
    import os
    import traceback

    stage, where = "the run", ""
    for frame in traceback.extract_tb(error.__traceback__):
        path = frame.filename.replace(os.sep, "/")
        if "/labs/" not in path:
            continue
        module = path[path.rindex("/labs/") + 1 :]
        if module.startswith("labs/engine/") and module not in _MEASUREMENT_HELPERS:
            continue
        words = frame.name.strip("_").replace("_", " ")
        for prefix in ("measured ", "measure ", "fitted ", "fit ", "find "):
            if words.startswith(prefix):
                words = words[len(prefix) :]
        stage = "the run" if words in ("measure", "<lambda>") else f"the {words}"
        if not module.startswith("labs/engine/"):
            where = f" ({module} line {frame.lineno})"
    return stage + where


_MEASUREMENT_HELPERS = ("labs/engine/measure.py", "labs/engine/extrema.py")


#: what measurement code raises on a trajectory it cannot read (no crossing, empty window,
#: a fit on too few samples): reported as :class:`MeasurementFailed`, never a traceback
MEASUREMENT_ERRORS = (ValueError, IndexError, ZeroDivisionError, FloatingPointError, KeyError)


@dataclass
class Ladder:
    """A convergence study prepared: every rung compiled and checked against the budget
    before any is simulated. ``scales`` are the timesteps, or the values of the
    parameter the study scales."""

    system: System
    quantity: Any
    rungs: list[_Prepared]
    scales: list[float]
    #: the study at the ladder's point (:meth:`System.convergence_at`); None: the system's
    study: Convergence | None = None


def convergence_ladder(
    system: System,
    values: Mapping[str, float] | None = None,
    *,
    integrator: str | None = None,
    cache: _ModelCache | None = None,
) -> Ladder:
    """The rungs of the system's convergence study at ``values``; ``cache``: the compiled
    models to reuse (a validation's run's: its model is not compiled again for the
    ladder)."""
    with lab_hook(system, "check"), one_blas_thread():
        p = system.params(values)
        study = system.convergence_at(p)
    quantity = system.quantity(study.quantity)
    scales: list[float] = []
    cache = cache or _ModelCache()
    rungs = []
    if study.parameter is None:
        if max(study.factors) > budget.COARSEST_FACTOR:
            raise ValueError(
                f"{system.name}: a convergence factor above {budget.COARSEST_FACTOR:.3g} "
                "(RK4's error reaches the motion's size there)"
            )
        with lab_hook(system, "timestep"):
            step = system.timestep(p)
    for factor in study.factors:
        if study.parameter is None:
            # each rung pads its run at its own step (System.duration_for), as a run
            # asked at that step would: a reading a few steps past an event needs them
            point, dt = p, step * factor
            with lab_hook(system, "duration"):
                length = system.duration_for(p, dt)
            scales.append(dt)
        else:
            value = _rung_value(system, study.parameter, getattr(p, study.parameter) * factor)
            point = dataclasses.replace(p, **{study.parameter: value})
            with lab_hook(system, "check"), one_blas_thread():
                system.checked(point)
            with lab_hook(system, "timestep"):
                dt, length = system.timestep(point), system.duration(point)
            scales.append(value)
        pt = _prepare(system, point, integrator, dt, length, cache, own=True)
        cases = system.study_cases(point)
        if cases is not None:
            # the cases the study's quantity is read from, alone (each case is simulated
            # on its own: the same numbers as in the whole batch)
            pt = dataclasses.replace(pt, states=pt.states[cases])
        check_points(system, [pt], {})
        rungs.append(pt)
    return Ladder(system, quantity, rungs, scales, study)


def _rung_value(system: System, name: str, value: float) -> float:
    """A rung's value of the parameter the study scales; a count (``integer=True``) must
    be a whole number there (to 1e-9 of itself, rounded to it): a lab reading int() of
    1.25 links would run another rung than the one the fit is told of."""
    parameter = next(q for q in system.parameters() if q.name == name)
    if not getattr(parameter, "integer", False):
        return value
    if abs(value - round(value)) > 1e-9 * abs(value):
        raise InputError(
            f"{system.name}: the convergence study's rung at {name} = {value:g} is not a "
            f"whole number; choose {name} so that every rung of the study is one"
        )
    return float(round(value))


def rung_error(ladder: Ladder, index: int) -> float:
    """Simulate rung ``index`` of ``ladder``: the convergence quantity's error there (its
    measurement and prediction alone: :meth:`System.measure_study`,
    :meth:`System.predict_study`)."""
    system, quantity, pt = ladder.system, ladder.quantity, ladder.rungs[index]
    trajectories = simulate_points(system, [pt])[0]
    with one_blas_thread():
        measured = _measure(system, trajectories, pt, study=True)
        if (
            type(system).predict_study is System.predict_study
            and type(system).predict_measured is System.predict_measured
        ):
            # predict(p)[quantity], as System.predict_study gives it, kept per point
            predicted = _prediction(system, pt.p)[system.convergence.quantity]
        else:
            predicted = system.predict_study(pt.p, measured)
    simulated = quantity.present(pt.p, measured[quantity.name])
    return quantity.error(simulated, float(predicted))


def rung_tolerances(ladder: Ladder) -> list[float]:
    """The convergence quantity's tolerance at each rung (its parameters and step, over
    the lab's own run, as the rung runs it)."""
    return [rung_tolerance(ladder, k) for k in range(len(ladder.rungs))]


def rung_tolerance(ladder: Ladder, index: int) -> float:
    """The convergence quantity's tolerance at rung ``index`` (:func:`rung_tolerances`)."""
    pt = ladder.rungs[index]
    with tolerance.run_length(None), one_blas_thread():
        return ladder.quantity.tolerance_at(pt.p, pt.timestep)


def order_verdict(
    order: float, expected: float, errors: Sequence[float], tolerances: Sequence[float]
) -> str:
    """How a study with these errors passes, or "" if it fails.

    "order": the observed order is the expected one within :data:`ORDER_SLACK`.
    "within tolerance": it is higher, and every rung's error is under that rung's own
    tolerance (SAFETY x the lab's error model at the rung): the errors fall faster than
    the model's leading term because that term is small at the point (free_vibration's
    RK4 damped frequency, whose h^4 coefficient changes sign at zeta about 0.33; the
    amplitude-like extremes of the spinning rod and the sleeping top, where RK4's h^4
    error is a phase and the amplitude's is h^5), so the model over-covers them and no
    physics is hidden. A lower order is never passed this way: a floor under the errors
    (a closed form off by 1e-4, a first-order integrator) flattens the slope.
    """
    if not math.isfinite(order):
        return ""
    if abs(order - expected) <= ORDER_SLACK:
        return "order"
    within = len(errors) == len(tolerances) and all(
        math.isfinite(e) and e <= t for e, t in zip(errors, tolerances, strict=True)
    )
    if order > expected + ORDER_SLACK and within:
        return "within tolerance"
    return ""


def convergence_result(
    ladder: Ladder, errors: Sequence[float], tolerances: Sequence[float] | None = None
) -> ConvergenceResult:
    """The study's observed log-log order from the errors of every rung, and its verdict
    (:func:`order_verdict`); ``tolerances``: each rung's (:func:`rung_tolerance`), if
    evaluated already (a validation's workers do, where the lab's closed forms are
    cached from the rung's run)."""
    study = ladder.study or ladder.system.convergence
    order = observed_order(ladder.scales, errors)
    tolerances = rung_tolerances(ladder) if tolerances is None else list(tolerances)
    verdict = order_verdict(order, study.expected_order, errors, tolerances)
    return ConvergenceResult(
        quantity=ladder.quantity.name,
        timesteps=[pt.timestep for pt in ladder.rungs],
        errors=list(errors),
        observed_order=order,
        expected_order=study.expected_order,
        parameter=study.parameter,
        parameter_values=list(ladder.scales) if study.parameter else None,
        passed=bool(verdict),
        tolerances=tolerances,
        passed_by=verdict,
    )


def convergence(
    system: System,
    values: Mapping[str, float] | None = None,
    *,
    integrator: str | None = None,
    progress: Progress = None,
) -> ConvergenceResult:
    """The convergence quantity at the ladder of timesteps; observed log-log order.

    One BLAS limit for the whole study (:func:`one_blas_thread`; MuJoCo uses no BLAS),
    so that the blocks of its ladder, rungs and tolerances inside are no-ops: nine limits
    set and restored through threadpoolctl had cost the simple pendulum's study 163 us
    of CPU (load 13), a sixth of what it spends beside its rollouts."""
    with one_blas_thread():
        ladder = convergence_ladder(system, values, integrator=integrator)
        errors = []
        for k, pt in enumerate(ladder.rungs):
            if progress:
                progress(f"{system.name}: dt = {pt.timestep:.3g} s")
            errors.append(rung_error(ladder, k))
        return convergence_result(ladder, errors)


#: how far the observed order may sit from the expected one. A study's errors follow
#: C dt^p (1 + O(dt)); over a ladder of 2x steps starting in the asymptotic range the
#: fitted slope moves by a few tenths at most, so 0.3 separates order 4 from order 3
#: (the ladder is moved into that range from the lab's error model:
#: labs/engine/asymptotic.py). A higher order passes only with every rung within its
#: tolerance (:func:`order_verdict`).
ORDER_SLACK = 0.3


def observed_order(timesteps: Sequence[float], errors: Sequence[float]) -> float:
    """Least-squares slope of log(error) against log(timestep)."""
    dt = np.asarray(timesteps, dtype=float)
    err = np.asarray(errors, dtype=float)
    if np.any(err <= 0) or not np.all(np.isfinite(err)):
        return float("nan")
    return float(measure.polyfit(np.log(dt), np.log(err), 1)[0])


@dataclass
class ValidationResult:
    run: RunResult
    convergence: ConvergenceResult

    @property
    def passed(self) -> bool:
        return self.run.passed and self.convergence.passed

    def to_json(self) -> dict[str, Any]:
        document = self.run.to_json()
        document["convergence"] = self.convergence.to_json()
        document["passed"] = self.passed
        return document


def shared_rung(point: _Prepared, ladder: Ladder) -> int | None:
    """The rung of ``ladder`` that is the run ``point`` itself (the same parameters, step,
    length and initial states: the default step's rung at factor 1), or None. Its error is
    the run's own error of the convergence quantity, so it is not simulated twice (a rung
    narrowed to :meth:`System.study_cases` matches the run's cases it keeps)."""
    cases = ladder.system.study_cases(point.p)
    states = point.states if cases is None else point.states[cases]
    for k, rung in enumerate(ladder.rungs):
        if (
            rung.p == point.p
            and rung.timestep == point.timestep
            and rung.nstep == point.nstep
            and np.array_equal(rung.states, states)
        ):
            return k
    return None


def run_error(result: RunResult, ladder: Ladder) -> float:
    """The convergence quantity's error in ``result`` (the run a shared rung stands for)."""
    return next(q.error for q in result.quantities if q.name == ladder.quantity.name)


def prepare_default(
    system: System, accuracy: float | None = None, cache: _ModelCache | None = None
) -> _Prepared:
    """The run at the defaults, prepared and checked against the budget (its model kept
    in ``cache``, if given, for the convergence ladder's rungs)."""
    with lab_hook(system, "check"), one_blas_thread():
        p = system.params(None)
    point = _prepare(system, p, None, None, None, cache or _ModelCache(), accuracy)
    check_points(system, [point], {"timestep": None, "duration": None})
    return point


def validate(
    system: System, *, progress: Progress = None, accuracy: float | None = None
) -> ValidationResult:
    """The system at its defaults (at the step for ``accuracy``, default the lab's own
    target), with its convergence study (always on the default step's ladder).

    The rung of the study that is the run itself is taken from the run, not simulated
    again (:func:`shared_rung`)."""
    if progress:
        progress(f"{system.name}: run")
    start = time.perf_counter()
    cache = _ModelCache()
    point = prepare_default(system, accuracy, cache)
    result = run_result(system, point, simulate_points(system, [point])[0], None)
    result.wall_time = time.perf_counter() - start
    ladder = convergence_ladder(system, cache=cache)
    shared = shared_rung(point, ladder)
    errors = []
    for k, rung in enumerate(ladder.rungs):
        if k == shared:
            errors.append(run_error(result, ladder))
            continue
        if progress:
            progress(f"{system.name}: dt = {rung.timestep:.3g} s")
        errors.append(rung_error(ladder, k))
    return ValidationResult(result, convergence_result(ladder, errors))
