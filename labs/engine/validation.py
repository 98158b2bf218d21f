"""Validating many systems at once: every run and every convergence rung one task on a
pool of processes, one per core.

Each system's validation is its run at the defaults and the rungs of its convergence
study (3-4 runs at other steps), all independent. They are prepared here (compiled and
checked against the budget, in registry order, so that bad input is refused before any
simulation, as in the serial :func:`labs.engine.compare.validate`), then simulated and
measured by worker processes forked from this one: a fork inherits the compiled models,
so nothing is compiled twice and nothing but results crosses a pipe. The tasks start in
order of their cost, dearest first, so that no long task starts last: steps times cases
times the model's own cost of a step, measured at planning (:func:`_step_seconds`: the
best of two short bursts of steps from the run's initial state), since a step's cost
spans 6 to 140 us over the registry (a particle, a 100-mass bar, a Python force), so
that steps times cases alone ranks a 100-mass bar's 3 200 steps (0.8 s) with a
pendulum's. Replayed from a validation's measured task times over two workers, both
orders end within 0.01 s of half the total today: the 87 tasks (of 248) under 20 ms at the
end fill any gap. What neither estimate sees is a measurement's own cost (a closed form
integrated per rung: 0.4 s on struck_ball's 1 400 steps).

Why processes and not rollout's threads: one validation is mostly one rollout of one case
at a time (a run, then each rung), which rollout cannot split; MuJoCo's warning handler
and ``mjcb_passive`` are process-global (labs/engine/simulate.py and forces.py hold a
lock over a rollout, so threads over systems would queue); and the measurements (fits,
closed forms integrated by scipy) hold the GIL.

A follow-up (``dynlab validate --report``'s page parts: :class:`FollowUp`) runs in the
worker right after a system's run, on that run's trajectories, so that they are never
simulated again nor cross a pipe: only its small result travels back.

The results are the serial ones, number for number: every task runs the same code on
the same inputs in a process of its own, and they are put back in registry order. A
failure (bad input, a flagged simulation, a measurement that could not be made) is raised
as the serial loop would meet it: the first in registry order.
"""

from __future__ import annotations

import math
import multiprocessing
import os
import signal
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

from labs.engine import compare
from labs.engine.errors import DynlabError
from labs.engine.simulate import dm_control_indexing
from labs.engine.system import System


@dataclass
class _Plan:
    """One system's validation, prepared: its run's point and its convergence ladder."""

    system: System
    run: compare._Prepared
    ladder: compare.Ladder
    #: the rung that is the run itself (its error is the run's), or None
    shared: int | None
    #: seconds of a step of the run's model and of each rung's (:func:`_step_seconds`),
    #: measured only when a pool is to be ordered by them (empty otherwise)
    step_seconds: dict[str, float] = field(default_factory=dict)
    #: the planning's models and its scratch ``MjData`` (the probes step on it)
    cache: compare._ModelCache | None = field(default=None, repr=False)


class FollowUp(Protocol):
    """Work on a system's run done in the worker that ran it, right after it."""

    def cost(self, system: System, steps: int) -> int:
        """Its cost in steps of the run (``steps``: the run's steps times its cases)."""
        ...

    def part(self, system: System, run: compare.RunResult) -> Any:
        """Its result (small: it is pickled back to the parent)."""
        ...


@dataclass
class Timed:
    """A validation and the seconds its tasks took (simulation and measurement, summed
    over its run and rungs: its cost, whichever worker ran them)."""

    validation: compare.ValidationResult
    seconds: float
    #: the follow-up's result and the seconds it took (not counted in ``seconds``)
    follow_up: Any = None
    follow_up_seconds: float = 0.0


@dataclass
class _Done:
    """What the workers returned for one system so far."""

    run: compare.RunResult | None = None
    errors: dict[int, float] = field(default_factory=dict)
    seconds: float = 0.0
    follow_up: Any = None
    follow_up_seconds: float = 0.0
    failure: DynlabError | None = None
    failed_at: int = 0


def _plan(system: System, accuracy: float | None) -> _Plan:
    """The system's run and ladder prepared, on one BLAS thread throughout
    (:func:`labs.engine.compare.one_blas_thread`): a step or a duration is solved from the
    lab's closed forms there too, not only its ``check`` (the vibration labs' error models
    take matrix exponentials: scipy's ``expm`` of a 3x3 cost 7-8 ms of CPU with OpenBLAS's
    two threads spinning against 0.04 ms with one, load 10; 20 of them in a planning)."""
    # one model cache for the run and its ladder: the run's model is not compiled twice
    # (64 of the 169 compiles of a validation's planning, 0.17 s of its 1.7 s of CPU)
    cache = compare._ModelCache()
    with compare.one_blas_thread():
        point = compare.prepare_default(system, accuracy, cache)
        ladder = compare.convergence_ladder(system, cache=cache)
    return _Plan(system, point, ladder, compare.shared_rung(point, ladder), cache=cache)


#: steps a burst of :func:`_step_seconds` takes, and the bursts (the fastest counts: a
#: burst the scheduler interrupted is slower, never faster)
PROBE_STEPS = 4
PROBE_BURSTS = 2


def _size(model: Any) -> tuple[int, ...]:
    """What a step's cost depends on, of a model: its sizes (a rung at another step or
    contact stiffness steps at the run's cost; one at another count of lumps does not)."""
    return (model.nq, model.nv, model.nbody, model.ngeom, model.njnt, model.nsensor)


def _step_seconds(system: System, point: compare._Prepared, data: Any) -> float:
    """Seconds of one step of ``point``'s model from its first initial state, as the run
    steps it (its passive force installed): the best of :data:`PROBE_BURSTS` bursts of
    :data:`PROBE_STEPS` ``mj_step`` calls on ``data``, a scratch ``MjData`` of the
    model's sizes (0.03 s of CPU over the registry's 64 runs and their rungs of other
    sizes, where allocating an ``MjData`` for each had added 0.06 s).
    The state the bursts reach is thrown away; a warning they raise is ignored (the
    run itself is checked)."""
    import mujoco

    from labs.engine.simulate import STATE_SPEC, mujoco_warnings_collected

    model = point.model
    mujoco.mj_setState(model, data, point.states[0], STATE_SPEC)
    best = math.inf
    with compare._applied_forces(system, [point]), mujoco_warnings_collected():
        for _ in range(PROBE_BURSTS):
            began = time.perf_counter()
            for _ in range(PROBE_STEPS):
                mujoco.mj_step(model, data)
            best = min(best, time.perf_counter() - began)
    return best / PROBE_STEPS


def _measure_step_costs(plan: _Plan) -> None:
    """:attr:`_Plan.step_seconds` of the run's model and of each rung's, one probe per
    model size."""
    by_size: dict[tuple[int, ...], float] = {}
    cache = plan.cache or compare._ModelCache()
    for key, point in [("run", plan.run)] + [
        (str(k), rung) for k, rung in enumerate(plan.ladder.rungs)
    ]:
        size = _size(point.model)
        if size not in by_size:
            by_size[size] = _step_seconds(plan.system, point, cache.data(point.model))
        plan.step_seconds[key] = by_size[size]


# The tasks run in processes forked from this one: a fork inherits the plans (compiled
# models, initial states) without pickling them.
_PLANS: list[_Plan] | None = None
_KEEP_TRAJECTORIES = True
_FOLLOW_UP: FollowUp | None = None

#: task (system index, step): step -1 is the run, k >= 0 the convergence ladder's rung k
Task = tuple[int, int]


def _execute(task: Task) -> tuple[Task, object, float, Any, float]:
    """Run one task; a DynlabError is returned (raised later, in registry order). The
    run's task ends with the follow-up, if any: (task, value, seconds, follow-up's result,
    its seconds)."""
    plans = _PLANS
    assert plans is not None
    index, step = task
    plan = plans[index]
    began = time.perf_counter()
    try:
        if step < 0:
            trajectories = compare.simulate_points(plan.system, [plan.run])[0]
            value: object = compare.run_result(plan.system, plan.run, trajectories, None)
        else:
            value = compare.rung_error(plan.ladder, step)
    except DynlabError as error:
        value = error
    seconds = time.perf_counter() - began
    extra, extra_seconds = None, 0.0
    if isinstance(value, compare.RunResult):
        value.wall_time = seconds
        if _FOLLOW_UP is not None:
            extra = _FOLLOW_UP.part(plan.system, value)
            extra_seconds = time.perf_counter() - began - seconds
        if not _KEEP_TRAJECTORIES:
            value.trajectories = []
    return task, value, seconds, extra, extra_seconds


def _ignore_interrupts() -> None:
    """In a worker: Ctrl-C is the parent's to handle (it stops the pool; a worker's own
    KeyboardInterrupt would print a traceback per worker)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _steps(plans: Sequence[_Plan], task: Task) -> int:
    """The task's steps times its cases, and its follow-up's cost in such steps."""
    index, step = task
    point = plans[index].run if step < 0 else plans[index].ladder.rungs[step]
    steps = point.nstep * point.states.shape[0]
    if step < 0 and _FOLLOW_UP is not None:
        steps += _FOLLOW_UP.cost(plans[index].system, steps)
    return steps


def _cost(plans: Sequence[_Plan], task: Task) -> float:
    """The task's estimated seconds: its steps (:func:`_steps`) at its model's measured
    cost of a step (its steps alone when that was not measured)."""
    index, step = task
    per_step = plans[index].step_seconds.get("run" if step < 0 else str(step), 1.0)
    return _steps(plans, task) * per_step


#: steps (times cases) below which the tasks run in this process: at 5-10 us a step they
#: take under half a second, about what starting two workers costs on a loaded machine
POOL_STEPS = 50_000


def workers(count: int) -> int:
    """Processes for ``count`` tasks: one per core this process may run on."""
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        cores = os.cpu_count() or 1
    return max(1, min(cores, count))


def _results(plans: list[_Plan], tasks: list[Task], processes: int) -> Iterator[tuple]:
    """Each task's (task, value, seconds), in the order they finish."""
    global _PLANS
    _PLANS = plans
    try:
        if processes == 1:
            for task in tasks:
                yield _execute(task)
            return
        # imported once here rather than in every worker (the measurements' named views)
        dm_control_indexing()
        context = multiprocessing.get_context("fork")
        pool = context.Pool(processes, initializer=_ignore_interrupts)
        try:
            yield from pool.imap_unordered(_execute, tasks)
            pool.close()
        finally:
            pool.terminate()
            pool.join()
    finally:
        _PLANS = None


def validate_all(
    systems: Sequence[System],
    *,
    accuracy: float | None = None,
    finished: Callable[[int, Timed], None] | None = None,
    keep_trajectories: bool = True,
    processes: int | None = None,
    follow_up: FollowUp | None = None,
) -> list[Timed]:
    """Every system validated as :func:`labs.engine.compare.validate` does, in parallel.

    Args:
      systems: the systems, in the order their results are returned.
      accuracy: the run's accuracy target (None: each system's own).
      finished: called as each system's last task finishes, with its index and result.
      keep_trajectories: False drops the runs' trajectories in the workers (the JSON
        documents do not need them; a report does), so that only numbers cross the pipe.
      processes: worker processes (default: one per core; 1 runs every task here).
      follow_up: run on each system's run by the worker that ran it, right after it
        (its trajectories then stay in the worker, whatever ``keep_trajectories``);
        its result is the system's :attr:`Timed.follow_up`.

    Raises:
      DynlabError: the first failure in registry order, after the tasks finish.
    """
    global _KEEP_TRAJECTORIES, _FOLLOW_UP
    plans = [_plan(system, accuracy) for system in systems]
    _FOLLOW_UP = follow_up
    tasks: list[Task] = []
    remaining: list[int] = []
    for i, plan in enumerate(plans):
        own = [(i, -1)] + [(i, k) for k in range(len(plan.ladder.rungs)) if k != plan.shared]
        tasks += own
        remaining.append(len(own))
    try:
        fork_supported = "fork" in multiprocessing.get_all_start_methods()
    except ValueError:  # pragma: no cover
        fork_supported = False
    count = processes or (workers(len(tasks)) if fork_supported else 1)
    try:
        if processes is None and sum(_steps(plans, task) for task in tasks) < POOL_STEPS:
            count = 1  # a pool's start (forks, an import of dm_control) would cost more
        if count > 1:
            # the order matters only to a pool: one process runs every task anyway
            for plan in plans:
                _measure_step_costs(plan)
            tasks.sort(key=lambda task: -_cost(plans, task))
    except BaseException:
        _FOLLOW_UP = None
        raise
    done = [_Done() for _ in plans]
    timed: list[Timed | None] = [None] * len(plans)
    _KEEP_TRAJECTORIES = keep_trajectories and follow_up is None
    try:
        for (index, step), value, seconds, extra, extra_seconds in _results(plans, tasks, count):
            record = done[index]
            record.seconds += seconds
            if step < 0:
                record.follow_up, record.follow_up_seconds = extra, extra_seconds
            if isinstance(value, DynlabError):
                if record.failure is None or step < record.failed_at:
                    record.failure, record.failed_at = value, step
            elif step < 0:
                record.run = value  # type: ignore[assignment]
                if plans[index].shared is not None:
                    shared_error = compare.run_error(record.run, plans[index].ladder)
                    record.errors[plans[index].shared] = shared_error
            else:
                record.errors[step] = value  # type: ignore[assignment]
            remaining[index] -= 1
            if remaining[index] == 0 and record.failure is None:
                plan = plans[index]
                errors = [record.errors[k] for k in range(len(plan.ladder.rungs))]
                study = compare.convergence_result(plan.ladder, errors)
                assert record.run is not None
                timed[index] = Timed(
                    compare.ValidationResult(record.run, study),
                    record.seconds,
                    record.follow_up,
                    record.follow_up_seconds,
                )
                if finished:
                    finished(index, timed[index])
    finally:
        _KEEP_TRAJECTORIES = True
        _FOLLOW_UP = None
    for record in done:
        if record.failure is not None:
            raise record.failure
    return [t for t in timed if t is not None]
