"""`dynlab bench`: the engine's cost against bare ``mujoco.rollout`` doing the same steps.

Each case times the engine end to end (parameters -> models -> initial states -> rollout
-> measurement -> comparison) and a bare ``rollout.rollout`` call over the very models and
initial states the engine built, for the same number of steps, with the same controls and
passive force (the controls made before the turns: the timed bare call is rollout's
alone, :func:`_bare_as_engine`); and, for a run, the engine's simulation alone
(``compare.simulate_points`` on the prepared point: rollout, the records, their checks and
the trajectories), the part of the engine that wraps rollout, without the lab's own
measurement and closed forms.

How it is timed, so that a shared machine's load does not decide the ratio: CPU time of
this process (``time.process_time``), not wall time, with every rollout on one thread
(``simulate.threads_at_most(1)``: a thread pool's spinning and waiting would count as CPU
time on one side only); the engine and the bare call alternate, turn by turn, ``repeat``
times at least and more for a short case (until each side has been timed for
:data:`MIN_SECONDS`, then on while the 95 % interval of the median ratio is wider than
:data:`SPREAD`, up to :data:`MAX_FACTOR` times that CPU), and the ratio shown is the
median of the turns' ratios, with that interval (``ratio_low``, ``ratio_high``,
``spread_met``) and their smallest and largest beside it, and the engine's own CPU time
beside the rollout's (``overhead_s``, the median of engine minus rollout). Speed is reported as
ratios, never asserted in tests.

That the two sides do the same physics is checked for every run (``same_physics``, by
:func:`same_physics`: every recorded state and sensor value equal, number for number,
each time the same step, the engine's t_0 + k h against MuJoCo's running sum), so that a ratio
below 1 cannot come from a bare call doing more than the engine.

The engine keeps its compiled models and scratch ``MjData`` between runs of a process
(labs/engine/kept.py), so its turns after the first compile nothing, as a validation's
ladder, a sweep or an interactive re-run at the same point does; the bare side rolls out
on an ``MjData`` allocated before the turns. What a process's first run pays is shown
beside them, not hidden: ``cold_s`` (and ``cold_ratio`` over the bare side), the median
of :data:`COLD_TURNS` runs each after everything kept was forgotten.

A lab whose measured values are MuJoCo's compiler's output, not the rollout's
(:data:`COMPILER_MEASURED`: the inertia lab reads the mass properties the compiler
integrates from its solids, and rolls out one step only to keep the engine's run
uniform) is timed as it works: its bare side is the compile of the edited spec and the
rollout (``bare`` in the JSON says which), and the engine compiles on every turn (no
model kept); both models are checked to be byte for byte the same.
"""

from __future__ import annotations

import dataclasses
import math
import statistics
import time
from collections.abc import Callable, Sequence
from typing import Any

import mujoco
import numpy as np
from mujoco import rollout

from labs.engine import compare, kept, simulate
from labs.engine.build import build_model, compile_spec, edited_spec, initial_states

#: CPU seconds each side of a case is timed for at least (more turns than ``repeat`` for a
#: short case): a 3 ms run's three turns spread by 0.2-0.7 in their ratio at load 25-35,
#: more than the engine's overhead they were to show, and the bouncing ball's three turns
#: of 0.2 s read 0.82 at load 16 where twelve read 1.05 (the same physics on both sides)
MIN_SECONDS = 1.5
#: the width of the median ratio's 95 % interval (:func:`median_interval`) a case is timed
#: down to, in more turns: at load 1-2 a short case's turns spread 0.6-2.2 and its median
#: over 1.5 s moved by 0.1 between two runs of the bench
SPREAD = 0.02
#: a case is given more turns toward :data:`SPREAD` until each side has been timed for
#: this many times ``min_seconds`` (6 s at the default), so that a long case (the sweep's
#: 8 s turns) stops at its ``repeat`` turns, and the whole bench at some 4 min of CPU
MAX_FACTOR = 4.0
#: the interval is looked at every this many turns (it sorts the ratios)
CHECK_TURNS = 16
#: the most turns a case is given
MAX_TURNS = 20_000
#: runs timed after forgetting everything kept (a process's first run): ``cold_s``
COLD_TURNS = 3
#: systems whose measured values come from MuJoCo's compiler, not from the rollout, and
#: why: their bare side compiles the edited spec before its rollout
COMPILER_MEASURED = {
    "inertia": "its 20 quantities are the mass properties MuJoCo's compiler integrates "
    "from the solids (body_inertia, body_iquat, body_ipos); its run is one step",
}


def median_interval(ratios: Sequence[float]) -> tuple[float, float]:
    """The distribution-free 95 % interval of the median of ``ratios``: the order
    statistics n/2 -+ 0.98 sqrt(n) (the binomial(n, 1/2) count of samples under the median,
    +-1.96 standard deviations), clipped to the samples; (-inf, inf) for none."""
    if not ratios:
        return -math.inf, math.inf
    ordered = sorted(ratios)
    n = len(ordered)
    half = 0.98 * math.sqrt(n)
    low = max(0, math.floor(n / 2 - half))
    high = min(n - 1, math.ceil(n / 2 + half) - 1)
    return ordered[low], ordered[max(low, high)]


def _turns(
    functions: tuple[Callable[[], Any], ...],
    repeat: int,
    min_seconds: float = MIN_SECONDS,
    setup: tuple[Callable[[], Any] | None, ...] = (),
    spread: float = SPREAD,
) -> tuple[list[float], ...]:
    """CPU seconds of each of ``functions`` over at least ``repeat`` turns, called in turn
    (in alternating order, so that a change of the machine's state falls on all alike),
    and more turns until each has been timed for ``min_seconds``; then more again while
    the 95 % interval of the median ratio of the first two (:func:`median_interval`) is
    wider than ``spread``, until each has been timed for :data:`MAX_FACTOR` x
    ``min_seconds`` (at most :data:`MAX_TURNS` turns in all). ``setup[k]``, if given, is
    called before each call of ``functions[k]``, untimed."""
    times: tuple[list[float], ...] = tuple([] for _ in functions)
    turn = 0

    def enough() -> bool:
        timed = min(sum(t) for t in times)
        if turn < repeat or timed < min_seconds:
            return False
        if len(functions) < 2 or timed >= MAX_FACTOR * min_seconds:
            return True
        if turn % CHECK_TURNS:
            return False
        low, high = median_interval(
            [e / b for e, b in zip(times[0], times[1], strict=True) if b > 0]
        )
        return high - low <= spread

    while turn < MAX_TURNS:
        if enough():
            break
        order = range(len(functions)) if turn % 2 == 0 else reversed(range(len(functions)))
        for k in order:
            if k < len(setup) and setup[k] is not None:
                setup[k]()
            start = time.process_time()
            functions[k]()
            times[k].append(time.process_time() - start)
        turn += 1
    return times


def _row(case: str, steps: int, engine: list[float], bare: list[float]) -> dict[str, Any]:
    """A case's medians, its median ratio of the turns and their spread."""
    ratios = [e / b for e, b in zip(engine, bare, strict=True) if b > 0]
    low, high = median_interval(ratios)
    return {
        "case": case,
        "steps": steps,
        "rollout_s": statistics.median(bare),
        "engine_s": statistics.median(engine),
        "ratio": statistics.median(ratios) if ratios else math.inf,
        "ratio_min": min(ratios, default=math.inf),
        "ratio_max": max(ratios, default=math.inf),
        "repeat": len(engine),
        # the 95 % interval of the median ratio (:func:`median_interval`), and whether it
        # came within SPREAD before the case's turns ran out (MAX_FACTOR x min_seconds)
        "ratio_low": low,
        "ratio_high": high,
        "spread_met": high - low <= SPREAD,
        # the engine's own work beside the rollout, in CPU seconds (median over the turns
        # of engine minus rollout): a run's fixed costs (a compile, the initial states, the
        # measurement, the closed forms) that no ratio of a short run can hide
        "overhead_s": statistics.median(e - b for e, b in zip(engine, bare, strict=True)),
    }


def _bare(
    models: list[mujoco.MjModel], states: np.ndarray, nstep: int, data: mujoco.MjData
) -> None:
    rollout.rollout(models if len(models) > 1 else models[0], data, states, nstep=nstep)


def _prepared(
    system: Any, p: Any, timestep: float, duration: float
) -> tuple[mujoco.MjModel, np.ndarray, int]:
    model = build_model(system, p, timestep=timestep)
    states = initial_states(system, model, p)
    return model, states, int(math.ceil(duration / timestep - 1e-9)) + 1


def bench_convergence(system: Any, repeat: int, min_seconds: float = MIN_SECONDS) -> dict[str, Any]:
    p = system.params()
    study = system.convergence
    runs = [_prepared(system, p, system.timestep(p) * f, system.duration(p)) for f in study.factors]
    datas = [mujoco.MjData(m) for m, _, _ in runs]
    engine, bare = _turns(
        (
            lambda: compare.convergence(system),
            lambda: [
                _bare([m] * s.shape[0], s, n, data)
                for (m, s, n), data in zip(runs, datas, strict=True)
            ],
        ),
        repeat,
        min_seconds,
    )
    steps = sum(n * s.shape[0] for _, s, n in runs)
    return _row(f"convergence study, {system.name}", steps, engine, bare)


def bench_sweep(
    system: Any, parameter: str, count: int, repeat: int, min_seconds: float = MIN_SECONDS
) -> dict[str, Any]:
    spec = next(q for q in system.parameters() if q.name == parameter)
    values = np.linspace(spec.min, spec.max, count)
    points = [{parameter: float(v)} for v in values]
    prepared = [
        _prepared(
            system,
            system.params(v),
            system.timestep(system.params(v)),
            system.duration(system.params(v)),
        )
        for v in points
    ]
    nstep = max(n for _, _, n in prepared)
    models = [m for m, s, _ in prepared for _ in range(s.shape[0])]
    states = np.concatenate([s for _, s, _ in prepared])
    data = mujoco.MjData(models[0])
    engine, bare = _turns(
        (lambda: compare.run_many(system, points), lambda: _bare(models, states, nstep, data)),
        repeat,
        min_seconds,
    )
    return _row(
        f"{count}-point sweep of {parameter}, {system.name}", nstep * len(models), engine, bare
    )


def _bare_as_engine(
    system: Any,
    point: Any,
    data: mujoco.MjData | None = None,
    spec: mujoco.MjSpec | None = None,
) -> Callable[[], tuple[np.ndarray, np.ndarray]]:
    """The rollout the engine makes for ``point``, bare, as a call to time: the same
    models, states, steps (one more than asked, as the engine records), controls and
    passive force; the call returns rollout's (states, sensordata). Its inputs (the lab's
    controls, held one step more, and the list of models) are made here, before the
    turns, as ``mujoco.rollout`` is given them: the timed call is the public
    ``rollout.rollout`` alone (with the passive force installed), where it had also
    evaluated the lab's ``controls`` hook each turn (forced_vibration's 188 us, the
    rotor's 6 us), a cost of the engine's side counted on the bare one. ``data``: the
    ``MjData`` to roll out on, allocated once before the turns (as the engine's is kept,
    labs/engine/kept.py); None: a fresh one each call. ``spec``: the edited spec the call
    compiles first (:data:`COMPILER_MEASURED`), rolled out instead of ``point.model``."""
    nstep = point.nstep + 1
    u = system.controls(point.model, point.p, point.nstep)
    ncase = point.states.shape[0]
    controls = None
    if u is not None:
        controls = np.broadcast_to(u, (ncase, u.shape[1], u.shape[-1]))
        if controls.shape[1] == point.nstep:
            controls = np.concatenate([controls, controls[:, -1:, :]], axis=1)
    control_spec = system.control_components()

    def bare() -> tuple[np.ndarray, np.ndarray]:
        rolled = point
        if spec is not None:
            rolled = dataclasses.replace(point, model=compile_spec(system, spec))
        with compare._applied_forces(system, [rolled]):
            return rollout.rollout(
                [rolled.model] * ncase if ncase > 1 else rolled.model,
                mujoco.MjData(rolled.model) if data is None else data,
                point.states,
                controls,
                control_spec=control_spec,
                nstep=nstep,
            )

    return bare


def same_physics(system: Any, point: Any) -> bool:
    """Whether the bare rollout (:func:`_bare_as_engine`) and the engine's simulation of
    ``point`` are the same physics: every recorded sample of every case, its qpos, qvel
    and act and its sensor values, equal number for number, and its time the same step.
    The engine's sample k (k >= 1) is the state after step k, rollout's row k - 1
    (labs/engine/simulate.py); a ratio below 1 could otherwise mean the engine had done
    less. The times differ by round-off alone: the engine's is the run's clock t_0 + k h,
    rollout's MuJoCo's running sum t += h (off it by about eps k relative after k steps),
    so each bare time must lie within 1e-9 of the engine's (the engine's own check that a
    row is one step on), far under a step, and the engine's be t_0 + k h exactly."""
    states, sensors = _bare_as_engine(system, point)()
    trajectories = compare.simulate_points(system, [point])[0]
    n = point.nstep
    for case, traj in enumerate(trajectories):
        engine = np.column_stack([traj.qpos, traj.qvel, traj.act])[1 : n + 1]
        if not np.array_equal(engine, states[case, :n, 1 : 1 + engine.shape[1]]):
            return False
        clock = traj.time[0] + traj.timestep * np.arange(traj.time.size)
        if not np.array_equal(traj.time, clock):
            return False
        slack = 1e-9 * max(1.0, abs(float(clock[-1])))
        if not np.all(np.abs(states[case, :n, 0] - traj.time[1 : n + 1]) <= slack):
            return False
        if not np.array_equal(traj.sensordata[: n + 1], sensors[case, : n + 1]):
            return False
    return len(trajectories) == states.shape[0]


def family_of(system: Any) -> str:
    """The lab package (or old module) a system is declared in: its family."""
    return type(system).__module__.removeprefix("labs.").split(".")[0]


def _saved(model: mujoco.MjModel) -> bytes:
    buffer = np.zeros(mujoco.mj_sizeModel(model), dtype=np.uint8)
    mujoco.mj_saveModel(model, None, buffer)
    return buffer.tobytes()


def bench_run(system: Any, repeat: int, min_seconds: float = MIN_SECONDS) -> dict[str, Any]:
    """One run at the defaults (``dynlab run``) against its rollout alone (for a lab of
    :data:`COMPILER_MEASURED`, its compile and rollout), the engine's simulation of the
    prepared point against the same, and the run of a process that kept nothing."""
    point = compare.prepare_default(system)
    data = mujoco.MjData(point.model)
    compiled = system.name in COMPILER_MEASURED
    spec = edited_spec(system, point.p, timestep=point.timestep) if compiled else None
    forget = (lambda: kept.clear(data=False)) if compiled else None

    def simulation() -> Any:
        if spec is None:
            return compare.simulate_points(system, [point])
        pt = dataclasses.replace(point, model=compile_spec(system, spec))
        return compare.simulate_points(system, [pt])

    engine, bare, simulated = _turns(
        (
            lambda: compare.run(system),
            _bare_as_engine(system, point, data, spec),
            simulation,
        ),
        repeat,
        min_seconds,
        setup=(forget, None, None),
    )
    row = _row(
        f"run, {system.name} ({family_of(system)})",
        (point.nstep + 1) * point.states.shape[0],
        engine,
        bare,
    )
    cold = []
    for _ in range(COLD_TURNS):
        kept.clear()
        start = time.process_time()
        compare.run(system)
        cold.append(time.process_time() - start)
    ratios = [s / b for s, b in zip(simulated, bare, strict=True) if b > 0]
    same = same_physics(system, point)
    if spec is not None:
        same = same and _saved(compile_spec(system, spec)) == _saved(point.model)
    row["system"] = system.name
    row["family"] = family_of(system)
    row["same_physics"] = same
    row["simulation_s"] = statistics.median(simulated)
    row["simulation_ratio"] = statistics.median(ratios) if ratios else math.inf
    row["simulation_ratio_min"] = min(ratios, default=math.inf)
    row["simulation_ratio_max"] = max(ratios, default=math.inf)
    row["cold_s"] = statistics.median(cold)
    row["cold_ratio"] = row["cold_s"] / row["rollout_s"] if row["rollout_s"] > 0 else math.inf
    row["bare"] = "compile + rollout" if compiled else "rollout"
    if compiled:
        row["bare_reason"] = COMPILER_MEASURED[system.name]
    return row


def representatives(registry: Any) -> list[Any]:
    """Each family's system with the most steps at its defaults (duration over step: the
    one whose cost matters most; registry order breaks a tie), in registry order."""
    best: dict[str, tuple[int, Any]] = {}
    for system in registry:
        p = system.params()
        steps = math.ceil(system.duration(p) / system.timestep(p))
        family = family_of(system)
        if family not in best or steps > best[family][0]:
            best[family] = (steps, system)
    chosen = {id(system) for _, system in best.values()}
    return [system for system in registry if id(system) in chosen]


def benchmark(
    registry: Any,
    *,
    repeat: int = 3,
    families: Sequence[str] | None = None,
    sweep_points: int = 256,
    min_seconds: float = MIN_SECONDS,
) -> list[dict[str, Any]]:
    """The benchmark cases, every rollout on one thread: a run at the defaults of each
    family's representative (:func:`representatives`; contacts, passive forces and
    controls included; only ``families`` if given), then the simple pendulum's
    convergence study and a ``sweep_points``-point amplitude sweep."""
    pendulum = registry.get("simple_pendulum")
    chosen = [
        system
        for system in representatives(registry)
        if families is None or family_of(system) in families
    ]
    with simulate.threads_at_most(1):
        return [
            *(bench_run(system, repeat, min_seconds) for system in chosen),
            bench_convergence(pendulum, repeat, min_seconds),
            bench_sweep(pendulum, "amplitude", sweep_points, repeat, min_seconds),
        ]
