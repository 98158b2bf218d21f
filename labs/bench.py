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


def _best(function: Any, repeat: int) -> float:
    best = math.inf
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        best = min(best, time.perf_counter() - start)
    return best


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
    engine = _best(lambda: compare.convergence(system), repeat)
    bare = _best(lambda: [_bare([m] * s.shape[0], s, n) for m, s, n in runs], repeat)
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
    engine = _best(lambda: compare.run_many(system, points), repeat)
    bare = _best(lambda: _bare(models, states, nstep), repeat)
    return {
        "case": f"{count}-point sweep of {parameter}, {system.name}",
        "steps": nstep * len(models),
        "rollout_s": bare,
        "engine_s": engine,
        "ratio": engine / bare,
    }


def benchmark(registry: Any, *, repeat: int = 3) -> list[dict[str, Any]]:
    """The benchmark cases: the simple pendulum's convergence study and a 256-point
    amplitude sweep (the first use of ``dynlab sweep``)."""
    pendulum = registry.get("simple_pendulum")
    return [bench_convergence(pendulum, repeat), bench_sweep(pendulum, "amplitude", 256, repeat)]
