"""`dynlab bench`: the engine's cost against bare ``mujoco.rollout`` doing the same steps.

Each case times the engine end to end (parameters -> models -> initial states -> rollout
-> measurement -> comparison) and then a bare ``rollout.rollout`` call over the very
models and initial states the engine built, for the same number of steps, with the same
threads. Both are best-of-N wall times measured in the same process, so the ratio is
robust to a shared machine's load. Speed is reported as ratios, never asserted in tests.
"""

from __future__ import annotations

import math
import os
import time
from typing import Any

import mujoco
import numpy as np
from mujoco import rollout

from labs.engine import compare
from labs.engine.build import build_model, initial_states


def _best_pair(engine: Any, bare: Any, repeat: int) -> tuple[float, float]:
    """Best-of-``repeat`` wall times of ``engine`` and ``bare``, timed in turns (engine,
    bare, engine, ...) so that a change of the machine's load falls on both alike."""
    times = [math.inf, math.inf]
    for _ in range(repeat):
        for k, function in enumerate((engine, bare)):
            start = time.perf_counter()
            function()
            times[k] = min(times[k], time.perf_counter() - start)
    return times[0], times[1]


def _bare(models: list[mujoco.MjModel], states: np.ndarray, nstep: int) -> None:
    nthread = min(os.cpu_count() or 1, len(models))
    datas = [mujoco.MjData(models[0]) for _ in range(nthread)]
    rollout.rollout(
        models if len(models) > 1 else models[0],
        datas if nthread > 1 else datas[0],
        states,
        nstep=nstep,
    )


def _prepared(
    system: Any, p: Any, timestep: float, duration: float
) -> tuple[mujoco.MjModel, np.ndarray, int]:
    model = build_model(system, p, timestep=timestep)
    states = initial_states(system, model, p)
    return model, states, int(math.ceil(duration / timestep - 1e-9)) + 1


def bench_convergence(system: Any, repeat: int) -> dict[str, Any]:
    p = system.params()
    study = system.convergence
    runs = [_prepared(system, p, system.timestep(p) * f, system.duration(p)) for f in study.factors]
    engine, bare = _best_pair(
        lambda: compare.convergence(system),
        lambda: [_bare([m] * s.shape[0], s, n) for m, s, n in runs],
        repeat,
    )
    steps = sum(n * s.shape[0] for _, s, n in runs)
    return {
        "case": f"convergence study, {system.name}",
        "steps": steps,
        "rollout_s": bare,
        "engine_s": engine,
        "ratio": engine / bare,
    }


def bench_sweep(system: Any, parameter: str, count: int, repeat: int) -> dict[str, Any]:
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
    engine, bare = _best_pair(
        lambda: compare.run_many(system, points), lambda: _bare(models, states, nstep), repeat
    )
    return {
        "case": f"{count}-point sweep of {parameter}, {system.name}",
        "steps": nstep * len(models),
        "rollout_s": bare,
        "engine_s": engine,
        "ratio": engine / bare,
    }


def _bare_as_engine(system: Any, point: Any) -> None:
    """The rollout the engine makes for ``point``, bare: the same models, states, steps
    (one more than asked, as the engine records), controls, passive force and threads."""
    nstep = point.nstep + 1
    u = system.controls(point.model, point.p, point.nstep)
    ncase = point.states.shape[0]
    controls = None
    if u is not None:
        controls = np.broadcast_to(u, (ncase, u.shape[1], u.shape[-1]))
        if controls.shape[1] == point.nstep:
            controls = np.concatenate([controls, controls[:, -1:, :]], axis=1)
    with compare._applied_forces(system, [point]) as nthread:
        threads = nthread or min(os.cpu_count() or 1, ncase)
        datas = [mujoco.MjData(point.model) for _ in range(threads)]
        rollout.rollout(
            [point.model] * ncase if ncase > 1 else point.model,
            datas if threads > 1 else datas[0],
            point.states,
            controls,
            control_spec=system.control_components(),
            nstep=nstep,
        )


def family_of(system: Any) -> str:
    """The lab package (or old module) a system is declared in: its family."""
    return type(system).__module__.removeprefix("labs.").split(".")[0]


def bench_run(system: Any, repeat: int) -> dict[str, Any]:
    """One run at the defaults (``dynlab run``) against its rollout alone."""
    point = compare.prepare_default(system)
    engine, bare = _best_pair(
        lambda: compare.run(system), lambda: _bare_as_engine(system, point), repeat
    )
    return {
        "case": f"run, {system.name} ({family_of(system)})",
        "steps": (point.nstep + 1) * point.states.shape[0],
        "rollout_s": bare,
        "engine_s": engine,
        "ratio": engine / bare,
    }


def benchmark(registry: Any, *, repeat: int = 3) -> list[dict[str, Any]]:
    """The benchmark cases: a run at the defaults of each family's first system (in
    registry order: contacts, passive forces and controls included), then the simple
    pendulum's convergence study and a 256-point amplitude sweep."""
    first: dict[str, Any] = {}
    for system in registry:
        first.setdefault(family_of(system), system)
    pendulum = registry.get("simple_pendulum")
    return [
        *(bench_run(system, repeat) for system in first.values()),
        bench_convergence(pendulum, repeat),
        bench_sweep(pendulum, "amplitude", 256, repeat),
    ]
