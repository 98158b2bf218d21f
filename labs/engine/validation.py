"""Validating many systems at once: every run and every convergence rung one task on a
pool of processes, one per core, which plan the systems too.

Each system's validation is its run at the defaults and the rungs of its convergence
study (3-4 runs at other steps), all independent. Planning a system (its step, length and
initial states from its closed forms, its models compiled, every point checked against
the budget) is a worker's job too: the workers are forked once the parent has imported
what they all need (numpy, MuJoCo, scipy, dm_control: :func:`_preload`), both plan the
systems, one at a time as each is free, and the tasks start once every system is planned,
so that bad input is still refused before any simulation (the first refusal in registry
order, as in the serial :func:`labs.engine.compare.validate`). A plan stays in the worker
that made it: its compiled models are not pickled; only a summary of its ladder and each
task's estimated cost come back (:class:`_Summary`). The parent plans alone only a
validation too small for a pool (:data:`POOL_STEPS`), the first systems until its tasks
reach that (the workers inherit those plans). Planning in the parent before forking had
been its serial head: 2.4-2.7 s of CPU at load 15-17, of which the 64 plans 1.1 s.

Which worker runs which task is the parent's choice (:class:`_Schedule`): each system's
tasks go to the worker that planned it, systems moved between the workers where that
shortens the longest load (the worker it goes to plans it again, its own plan the same
numbers), dearest first, and a worker out of tasks takes over a system of another's when
that ends sooner. The cost of a task is its steps times cases times the model's own cost
of a step, measured at planning (:func:`_step_seconds`: the best of two short bursts of
steps from the run's initial state), since a step's cost spans 6 to 140 us over the
registry (a particle, a 100-mass bar, a Python force), so that steps times cases alone
ranks a 100-mass bar's 3 200 steps (0.8 s) with a pendulum's. What the estimate does not
see is a measurement's own cost (a closed form integrated per rung: 0.4 s on struck_ball's
1 400 steps): the take-overs at the end absorb it.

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
import multiprocessing.connection
import os
import signal
import time
import traceback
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
    #: each rung's tolerance, as the workers evaluated it
    tolerances: dict[int, float] = field(default_factory=dict)
    seconds: float = 0.0
    follow_up: Any = None
    follow_up_seconds: float = 0.0
    failure: DynlabError | None = None
    failed_at: int = 0
    #: the rung the run stands for (its plan's :attr:`_Plan.shared`)
    shared: int | None = None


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


# The workers are forked from this process: a fork inherits the systems, the settings and
# the plans made here (compiled models, initial states) without pickling them. A plan a
# worker makes stays in that worker: only its summary and its tasks' costs come back.
_SYSTEMS: Sequence[System] = ()
_ACCURACY: float | None = None
_PLANS: list[_Plan | None] = []
_KEEP_TRAJECTORIES = True
_FOLLOW_UP: FollowUp | None = None

#: task (system index, step): step -1 is the run, k >= 0 the convergence ladder's rung k
Task = tuple[int, int]


@dataclass
class _Rung:
    """A rung as the parent needs it to put a study together: its step and parameters
    (:func:`labs.engine.compare.rung_tolerances` reads the tolerance at each rung)."""

    timestep: float
    p: Any


@dataclass
class _Summary:
    """What the parent needs of a plan made in a worker: the study's ladder without its
    models and states (:func:`labs.engine.compare.convergence_result` reads its steps,
    scales and study), the rung the run stands for, and each task's estimated seconds."""

    study: Any
    scales: list[float]
    timesteps: list[float]
    shared: int | None
    costs: dict[Task, float]
    #: each rung's parameters (a study over a parameter changes them rung by rung)
    points: list[Any]

    def ladder(self, system: System) -> compare.Ladder:
        quantity = system.quantity(self.study.quantity)
        rungs: list[Any] = [_Rung(dt, p) for dt, p in zip(self.timesteps, self.points, strict=True)]
        return compare.Ladder(system, quantity, rungs, self.scales, self.study)


def _planned(index: int) -> _Plan:
    """System ``index``'s plan, made in this process if it holds none (a worker given a
    task of a system another worker planned: the same code on the same inputs in a process
    of its own gives the same plan, as every worker's plans are the serial ones)."""
    plan = _PLANS[index]
    if plan is None:
        plan = _PLANS[index] = _plan(_SYSTEMS[index], _ACCURACY)
    return plan


def _tasks_of(index: int, plan: _Plan) -> list[Task]:
    """The system's tasks: its run and every rung of its ladder but the run's own."""
    rungs = range(len(plan.ladder.rungs))
    return [(index, -1)] + [(index, k) for k in rungs if k != plan.shared]


def _summary(index: int, plan: _Plan) -> _Summary:
    """The plan's :class:`_Summary` (its tasks' costs: :func:`_cost`)."""
    ladder = plan.ladder
    return _Summary(
        ladder.study or plan.system.convergence,
        list(ladder.scales),
        [rung.timestep for rung in ladder.rungs],
        plan.shared,
        {task: _cost(_PLANS, task) for task in _tasks_of(index, plan)},  # type: ignore[arg-type]
        [rung.p for rung in ladder.rungs],
    )


def _plan_here(index: int) -> tuple[int, _Summary | DynlabError, float]:
    """Plan system ``index`` in this worker and probe its models' cost of a step:
    (index, the plan's summary or the error its planning raised, the planning's
    seconds of CPU: the schedule's cost of planning it again elsewhere)."""
    began = time.process_time()
    try:
        plan = _planned(index)
        _measure_step_costs(plan)
        summary: _Summary | DynlabError = _summary(index, plan)
    except DynlabError as error:
        summary = error
    return index, summary, time.process_time() - began


def _execute(task: Task) -> tuple[Task, object, float, Any, float, float | None]:
    """Run one task; a DynlabError is returned (raised later, in registry order). The
    run's task ends with the follow-up, if any: (task, value, seconds, follow-up's result,
    its seconds, the tolerance of the task's rung). The seconds are the simulation's, the
    measurement's and the tolerance's (a plan made here for the task is not counted).

    The tolerance is the study's quantity's at the task's rung (the run's task: at the
    rung the run stands for, if any; :func:`labs.engine.compare.rung_tolerance`),
    evaluated here, where the lab's closed forms are cached from the rung's own run and
    prediction: in the parent, which holds no plan, the same closed forms were evaluated
    again (2.8 s of its CPU at load 20, beside the workers: a rolling disk's wobble and a
    struck ball's soft-contact start integrated by scipy a second time)."""
    index, step = task
    plan = _planned(index)
    began = time.perf_counter()
    rung = plan.shared if step < 0 else step
    tolerance: float | None = None
    try:
        if step < 0:
            trajectories = compare.simulate_points(plan.system, [plan.run])[0]
            value: object = compare.run_result(plan.system, plan.run, trajectories, None)
        else:
            value = compare.rung_error(plan.ladder, step)
        if rung is not None:
            tolerance = compare.rung_tolerance(plan.ladder, rung)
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
    return task, value, seconds, extra, extra_seconds, tolerance


def _ignore_interrupts() -> None:
    """In a worker: Ctrl-C is the parent's to handle (it stops the workers; a worker's own
    KeyboardInterrupt would print a traceback per worker)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _steps(plans: Sequence[_Plan | None], task: Task) -> int:
    """The task's steps times its cases, and its follow-up's cost in such steps."""
    index, step = task
    plan = plans[index]
    assert plan is not None
    point = plan.run if step < 0 else plan.ladder.rungs[step]
    steps = point.nstep * point.states.shape[0]
    if step < 0 and _FOLLOW_UP is not None:
        steps += _FOLLOW_UP.cost(plan.system, steps)
    return steps


def _cost(plans: Sequence[_Plan | None], task: Task) -> float:
    """The task's estimated seconds: its steps (:func:`_steps`) at its model's measured
    cost of a step (its steps alone when that was not measured)."""
    index, step = task
    plan = plans[index]
    assert plan is not None
    per_step = plan.step_seconds.get("run" if step < 0 else str(step), 1.0)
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


class _Schedule:
    """Which task a worker takes next: the systems are what moves between workers (a
    worker that takes a task of a system it holds no plan of plans it first).

    Each system is given to one worker first (:meth:`_assign`): one planned in a worker to
    that worker, those planned in the parent (every worker holds them) dearest first to the
    least loaded; then, while it shortens the longest load, the system whose move from the
    most loaded worker to the least loaded ends soonest (the one it goes to planning it
    first: its ``q`` seconds of planning added to that load). A worker runs its systems
    dearest first, each system's tasks dearest first. With none left, it takes over the
    system of another's that ends soonest, if that ends sooner than leaving it: the
    system's ``R`` seconds of tasks left (``q``: 0 if the worker holds its plan), from the
    others' ``S`` seconds left (their queues and what their running tasks have left) over
    ``n`` of them, end at ``max(q + R, (S - R) / n)`` from now against ``S / n``. The
    costs are estimates (:func:`_cost` leaves out a measurement's own cost); this takes
    up what they missed at the end, where the systems left are the small ones."""

    def __init__(
        self,
        costs: dict[Task, float],
        holders: dict[int, set[int]],
        plan_seconds: dict[int, float],
        count: int,
    ) -> None:
        self.costs = costs
        self.holders = holders
        self.plan_seconds = plan_seconds
        self.count = count
        self.tasks: dict[int, list[Task]] = {}
        for task in sorted(costs, key=lambda task: -costs[task]):
            self.tasks.setdefault(task[0], []).append(task)
        self.totals = {index: sum(costs[t] for t in tasks) for index, tasks in self.tasks.items()}
        self.order = sorted(self.tasks, key=lambda index: -self.totals[index])
        self.owner = self._assign()
        #: each busy worker's task and when it began
        self.running: dict[int, tuple[Task, float]] = {}

    def _replan(self, index: int, worker: int) -> float:
        """Seconds ``worker`` spends planning system ``index`` before its first task."""
        return 0.0 if worker in self.holders[index] else self.plan_seconds.get(index, 0.0)

    def _assign(self) -> dict[int, int]:
        totals = self.totals
        load = [0.0] * self.count
        owner: dict[int, int] = {}

        def give(index: int, worker: int) -> None:
            owner[index] = worker
            load[worker] += totals[index] + self._replan(index, worker)

        shared = [index for index in self.order if len(self.holders[index]) > 1]
        for index in self.order:
            if index not in shared:
                give(index, min(self.holders[index]))
        for index in shared:
            give(index, min(self.holders[index], key=load.__getitem__))
        # each move lowers the sorted loads (a function of the assignment): it ends
        for _ in range(len(totals)):
            high = max(range(self.count), key=load.__getitem__)
            low = min(range(self.count), key=load.__getitem__)

            def ends(index: int, high: int = high, low: int = low) -> float:
                moved = load[low] + totals[index] + self._replan(index, low)
                return max(load[high] - totals[index] - self._replan(index, high), moved)

            movable = [index for index in self.order if owner[index] == high]
            best = min(movable, key=ends, default=None)
            if best is None or ends(best) >= load[high]:
                break
            load[high] -= totals[best] + self._replan(best, high)
            give(best, low)
        return owner

    def next(self, worker: int, now: float | None = None) -> Task | None:
        """The task ``worker`` takes next, at ``now`` (s, ``time.perf_counter``'s: a task
        another worker began at ``t`` is left its cost less ``now - t``); None: none for it."""
        now = time.perf_counter() if now is None else now
        self.running.pop(worker, None)
        left = [index for index in self.order if self.tasks[index]]
        mine = next((index for index in left if self.owner[index] == worker), None)
        if mine is None and left:
            others = max(1, self.count - 1)
            remaining = {index: sum(self.costs[t] for t in self.tasks[index]) for index in left}
            busy = sum(
                max(0.0, self.costs[t] - (now - began)) for t, began in self.running.values()
            )
            untaken = (busy + sum(remaining.values())) / others

            def ends(index: int) -> float:
                cost = remaining[index]
                return max(self._replan(index, worker) + cost, untaken - cost / others)

            best = min(left, key=ends)
            if ends(best) < untaken:
                mine = best
                self.owner[mine] = worker
        if mine is None:
            return None
        self.holders[mine].add(worker)  # it plans the system if it has not
        task = self.tasks[mine].pop(0)
        self.running[worker] = (task, now)
        return task


class _Crash(Exception):
    """A worker's unexpected exception (a fault, not a refusal), with its traceback there."""


def _serve(connection: Any) -> None:
    """A worker: ("plan", index) or ("task", task) from the parent, one at a time, each
    answered with its result (:func:`_plan_here`, :func:`_execute`); None ends it. An
    unexpected exception goes back as ("crash", (exception, traceback)) for the parent
    to raise."""
    _ignore_interrupts()
    while True:
        try:
            message = connection.recv()
        except EOFError:  # the parent has gone
            return
        if message is None:
            return
        kind, work = message
        try:
            reply: tuple = (kind, _plan_here(work) if kind == "plan" else _execute(work))
            connection.send(reply)
        except Exception as error:
            text = "".join(traceback.format_exception(error))
            try:
                connection.send(("crash", (error, text)))
            except Exception:  # the exception itself does not pickle
                connection.send(("crash", (RuntimeError(str(error)), text)))


class _Workers:
    """Worker processes forked from this one (:func:`_serve`), each on a pipe of its own,
    so that the parent chooses which worker takes which work."""

    def __init__(self, count: int) -> None:
        context = multiprocessing.get_context("fork")
        self.connections: list[Any] = []
        self.processes: list[Any] = []
        for _ in range(count):
            ours, theirs = context.Pipe()
            process = context.Process(target=_serve, args=(theirs,), daemon=True)
            process.start()
            theirs.close()
            self.connections.append(ours)
            self.processes.append(process)

    def drive(self, choose: Callable[[int], tuple | None]) -> Iterator[tuple[int, Any]]:
        """Give each idle worker ``choose(worker)``'s work (None: nothing for it) until no
        worker is busy; (worker, reply) as the replies come."""
        busy: set[int] = set()
        while True:
            for worker, connection in enumerate(self.connections):
                if worker not in busy:
                    work = choose(worker)
                    if work is not None:
                        connection.send(work)
                        busy.add(worker)
            if not busy:
                return
            ready = multiprocessing.connection.wait([self.connections[w] for w in busy])
            for worker in sorted(busy):
                if self.connections[worker] not in ready:
                    continue
                busy.discard(worker)
                try:
                    kind, reply = self.connections[worker].recv()
                except EOFError:
                    code = self.processes[worker].exitcode
                    raise RuntimeError(f"a validation worker ended (exit code {code})") from None
                if kind == "crash":
                    error, text = reply
                    raise error from _Crash(text)
                yield worker, reply

    def close(self) -> None:
        for connection in self.connections:
            connection.send(None)
        for process in self.processes:
            process.join()

    def terminate(self) -> None:
        for process in self.processes:
            if process.is_alive():
                process.terminate()
        for process in self.processes:
            process.join()


def _preload() -> None:
    """What every worker would import for itself, imported here once before the fork:
    dm_control's named views (the measurements'), the four scipy packages the closed forms
    use, and the BLAS limiter's view of scipy's OpenBLAS (:func:`compare.one_blas_thread`
    lists the libraries once per process)."""
    dm_control_indexing()
    import scipy.integrate  # noqa: F401
    import scipy.linalg  # noqa: F401
    import scipy.optimize  # noqa: F401
    import scipy.special  # noqa: F401

    with compare.one_blas_thread():
        pass


def _pooled(count: int, known: dict[int, _Summary]) -> Iterator[tuple]:
    """Plan the systems this process has not in ``count`` workers, then run every task
    there; each task's (task, value, seconds, ...) in the order they finish. ``known``:
    the summaries of the plans made here (every worker holds those), filled in with the
    workers' own. A planning's failure is raised before any task runs: the first in
    registry order."""
    _preload()
    pool = _Workers(count)
    try:
        unplanned = [i for i, plan in enumerate(_PLANS) if plan is None]
        everyone = set(range(count))
        holders = {i: set(everyone) for i in known}
        plan_seconds: dict[int, float] = {}
        failures: dict[int, DynlabError] = {}

        def to_plan(_worker: int) -> tuple | None:
            return ("plan", unplanned.pop(0)) if unplanned else None

        for worker, (index, summary, seconds) in pool.drive(to_plan):
            if isinstance(summary, DynlabError):
                failures[index] = summary
            else:
                known[index], holders[index] = summary, {worker}
                plan_seconds[index] = seconds
        if failures:
            raise failures[min(failures)]
        costs = {task: cost for summary in known.values() for task, cost in summary.costs.items()}
        schedule = _Schedule(costs, holders, plan_seconds, count)

        def to_run(worker: int) -> tuple | None:
            task = schedule.next(worker)
            return None if task is None else ("task", task)

        for _worker, result in pool.drive(to_run):
            yield result
        pool.close()
    finally:
        pool.terminate()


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
      processes: worker processes (default: one per core, once the planned tasks reach
        :data:`POOL_STEPS`; 1 runs every task here). Given, every system is planned in
        the workers.
      follow_up: run on each system's run by the worker that ran it, right after it
        (its trajectories then stay in the worker, whatever ``keep_trajectories``);
        its result is the system's :attr:`Timed.follow_up`.

    Raises:
      DynlabError: the first failure in registry order: a planning's before any task
        runs, a task's after the tasks finish.
    """
    global _SYSTEMS, _ACCURACY, _PLANS, _KEEP_TRAJECTORIES, _FOLLOW_UP
    _SYSTEMS, _ACCURACY, _FOLLOW_UP = systems, accuracy, follow_up
    _PLANS = [None] * len(systems)
    _KEEP_TRAJECTORIES = keep_trajectories and follow_up is None
    try:
        return _validate_all(systems, accuracy, finished, processes)
    finally:
        _SYSTEMS, _ACCURACY, _PLANS, _KEEP_TRAJECTORIES, _FOLLOW_UP = (), None, [], True, None


def _validate_all(
    systems: Sequence[System],
    accuracy: float | None,
    finished: Callable[[int, Timed], None] | None,
    processes: int | None,
) -> list[Timed]:
    try:
        fork_supported = "fork" in multiprocessing.get_all_start_methods()
    except ValueError:  # pragma: no cover
        fork_supported = False
    # (a system has two tasks at least: its run and a rung of its study)
    count = processes or (workers(2 * len(systems)) if fork_supported else 1)
    # planned here in registry order (a refusal raised before anything else runs): every
    # system for one process; for a pool, none when the processes are given, else until the
    # planned tasks reach POOL_STEPS (a pool's start would cost more than fewer steps)
    planned_steps = 0
    for i, system in enumerate(systems):
        if count > 1 and (processes is not None or planned_steps >= POOL_STEPS):
            break
        plan = _PLANS[i] = _plan(system, accuracy)
        planned_steps += sum(_steps(_PLANS, task) for task in _tasks_of(i, plan))
    if processes is None and _PLANS and _PLANS[-1] is not None and planned_steps < POOL_STEPS:
        count = 1
    known: dict[int, _Summary] = {}
    if count == 1:
        results: Iterator[tuple] = (
            _execute(task)
            for i, plan in enumerate(_PLANS)
            for task in _tasks_of(i, plan)  # type: ignore[arg-type]
        )
    else:
        for i, plan in enumerate(_PLANS):
            if plan is not None:
                _measure_step_costs(plan)  # the order matters only to a pool
                known[i] = _summary(i, plan)
        results = _pooled(count, known)
    done = [_Done() for _ in systems]
    remaining: dict[int, int] = {}
    ladders: dict[int, compare.Ladder] = {}
    timed: list[Timed | None] = [None] * len(systems)
    for (index, step), value, seconds, extra, extra_seconds, rung_tolerance in results:
        record = done[index]
        if index not in ladders:  # its first task's result: its plan is known by now
            plan = _PLANS[index]
            if plan is not None:
                ladders[index], shared = plan.ladder, plan.shared
                remaining[index] = len(_tasks_of(index, plan))
            else:
                ladders[index], shared = known[index].ladder(systems[index]), known[index].shared
                remaining[index] = len(known[index].costs)
            record.shared = shared
        record.seconds += seconds
        if step < 0:
            record.follow_up, record.follow_up_seconds = extra, extra_seconds
        if isinstance(value, DynlabError):
            if record.failure is None or step < record.failed_at:
                record.failure, record.failed_at = value, step
        elif step < 0:
            record.run = value  # type: ignore[assignment]
            if record.shared is not None:
                shared_error = compare.run_error(record.run, ladders[index])
                record.errors[record.shared] = shared_error
        else:
            record.errors[step] = value  # type: ignore[assignment]
        if rung_tolerance is not None:
            record.tolerances[record.shared if step < 0 else step] = rung_tolerance
        remaining[index] -= 1
        if remaining[index] == 0 and record.failure is None:
            ladder = ladders[index]
            rungs = range(len(ladder.rungs))
            errors = [record.errors[k] for k in rungs]
            tolerances = [record.tolerances[k] for k in rungs]
            study = compare.convergence_result(ladder, errors, tolerances)
            assert record.run is not None
            timed[index] = Timed(
                compare.ValidationResult(record.run, study),
                record.seconds,
                record.follow_up,
                record.follow_up_seconds,
            )
            if finished:
                finished(index, timed[index])
    for record in done:
        if record.failure is not None:
            raise record.failure
    return [t for t in timed if t is not None]
