"""``dynlab bench``'s two sides do the same physics, and short cases get more turns.

The bench's ratio compares the engine with a bare ``mujoco.rollout`` call over the very
models and initial states the engine built (labs/bench.py); a ratio below 1 could mean
the engine did less. :func:`labs.bench.same_physics` compares every recorded sample of
both sides, number for number (MuJoCo is deterministic: the same inputs give the same
bits), so these checks are exact; it is checked here on a contact system with two cases
(the bouncing ball), an open-loop control (the unbalanced rotor), a Python passive force
(d'Alembert's frame), and refused when the bare side is given another step.
"""

from __future__ import annotations

import copy
import dataclasses
import json
import math
import os
import subprocess
import sys
import time

import numpy as np
import pytest

from labs.bench import (
    MAX_FACTOR,
    _bare_as_engine,
    _turns,
    bench_run,
    median_interval,
    same_physics,
)
from labs.engine import compare, simulate


@pytest.mark.parametrize("name", ["bouncing_ball", "unbalanced_rotor", "dalembert"])
def test_the_bare_rollout_is_the_engines_physics(registry, name):
    system = registry.get(name)
    with simulate.threads_at_most(1):
        point = compare.prepare_default(system)
        assert same_physics(system, point)


def test_another_step_on_the_bare_side_is_not_the_same_physics(registry, monkeypatch):
    """The engine's real record of the default point, against a bare rollout of the same
    point at half the step: the check must tell them apart."""
    system = registry.get("unbalanced_rotor")
    with simulate.threads_at_most(1):
        point = compare.prepare_default(system)
        engine = compare.simulate_points(system, [point])
        model = copy.copy(point.model)
        model.opt.timestep = point.timestep * 0.5
        halved = dataclasses.replace(point, model=model)
        monkeypatch.setattr(compare, "simulate_points", lambda _system, _points: engine)
        assert not same_physics(system, halved)


def test_a_short_case_is_timed_in_more_turns():
    def busy() -> None:
        start = time.process_time()
        while time.process_time() - start < 0.002:
            pass

    (times,) = _turns((busy,), 3, min_seconds=0.05)
    assert len(times) > 3 and sum(times) >= 0.05
    (times,) = _turns((busy,), 3, min_seconds=0.0)
    assert len(times) == 3


def test_the_medians_interval_is_its_order_statistics():
    """n = 100: the order statistics 50 -+ 9.8, samples 40 and 59 (0-based) of 0..99."""
    assert median_interval([float(v) for v in reversed(range(100))]) == (40.0, 59.0)
    assert median_interval([1.0]) == (1.0, 1.0)
    assert median_interval([]) == (-math.inf, math.inf)


def _busy(seconds: float) -> None:
    start = time.process_time()
    while time.process_time() - start < seconds:
        pass


def test_a_wide_median_interval_gets_more_turns_up_to_the_cap():
    """Two sides of 2 ms and 1 ms: timed down to an interval they cannot meet (0), they
    run until each has had MAX_FACTOR x min_seconds; to one any interval meets, they stop
    at the first look after min_seconds."""
    engine, bare = _turns((lambda: _busy(0.002), lambda: _busy(0.001)), 3, 0.02, spread=0.0)
    assert min(sum(engine), sum(bare)) >= MAX_FACTOR * 0.02
    engine, bare = _turns((lambda: _busy(0.002), lambda: _busy(0.001)), 3, 0.02, spread=1e9)
    assert 0.02 <= sum(bare) < MAX_FACTOR * 0.02 and len(bare) < 50


def test_a_setup_runs_before_each_timed_call_untimed():
    calls = []
    (times,) = _turns(
        (lambda: calls.append("run"),), 3, 0.0, setup=(lambda: calls.append("setup"),)
    )
    assert calls == ["setup", "run"] * 3 and len(times) == 3


def test_a_compiler_measured_lab_compiles_on_both_sides(registry):
    """The inertia lab's values are the compiler's: its bare side compiles the edited spec
    (byte for byte the engine's model) before its rollout; another lab's is rollout alone.
    Each row carries the run of a process that kept nothing (``cold_s``)."""
    with simulate.threads_at_most(1):
        inertia = bench_run(registry.get("inertia"), 1, 0.0)
        rotor = bench_run(registry.get("unbalanced_rotor"), 1, 0.0)
    assert inertia["bare"] == "compile + rollout" and inertia["bare_reason"]
    assert rotor["bare"] == "rollout" and "bare_reason" not in rotor
    for row in (inertia, rotor):
        assert row["same_physics"]
        assert row["cold_s"] > 0 and row["cold_ratio"] == row["cold_s"] / row["rollout_s"]


#: a fresh process: the limit made before scipy.linalg is loaded, then scipy.linalg loaded
#: (as a lab's tolerance imports it, inside the limit), then the limit asked for again
_LATE_SCIPY = """
import json
from threadpoolctl import threadpool_info
from labs.engine import compare
import sys
assert "scipy.linalg" not in sys.modules
with compare.one_blas_thread():
    import scipy.linalg  # noqa: F401
with compare.one_blas_thread():
    inside = [i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"]
print(json.dumps({"inside": inside, "libraries": len(inside)}))
"""


def test_the_blas_limit_reaches_scipys_blas_loaded_after_it():
    """scipy's own OpenBLAS, loaded with scipy.linalg after the first limit was set, is
    limited too from the next limit on (it had kept its two threads: labs/engine/compare.py
    _blas_threads): every BLAS library of the process on one thread."""
    done = subprocess.run(
        [sys.executable, "-c", _LATE_SCIPY],
        capture_output=True,
        text=True,
        env=dict(os.environ),
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    found = json.loads(done.stdout)
    assert found["libraries"] >= 1
    assert found["inside"] == [1] * found["libraries"]


def test_the_bare_call_evaluates_no_hook_of_the_lab(registry, monkeypatch):
    """The timed bare side is rollout alone: the lab's controls (the rotor's motor
    commands) are made before the turns, not by the call, whose records stay the
    engine's physics."""
    system = registry.get("unbalanced_rotor")
    with simulate.threads_at_most(1):
        point = compare.prepare_default(system)
        engine = compare.simulate_points(system, [point])[0][0]
        bare = _bare_as_engine(system, point)
        asked = []
        monkeypatch.setattr(system, "controls", lambda *args: asked.append(args))
        states, _ = bare()
        assert not asked
        n = point.nstep
        assert np.array_equal(states[0, :n, 1 : 1 + point.model.nq], engine.qpos[1 : n + 1])
