"""The engine's own CPU a warm run (engine minus its bare rollout), of two source trees in
interleaved turns: ``python tools/own_cost.py TREE_A TREE_B SYSTEM... [--turns N]``.

Each tree runs in a process of its own (``PYTHONPATH=TREE``); the parent asks them in
turn (A, B, B, A, ...) for ``--batch`` warm runs of a system, each timed with
``time.process_time`` beside the bare ``rollout`` of the same point (labs/bench.py's
``_bare_as_engine``, its inputs made once, one thread), and prints, per system, the
medians of each tree's engine minus rollout (us) and their ratio, with the load average.
``--outside``: each run's CPU outside the engine's own rollout call (the run minus
``simulate._rollout``, timed inside it), which no bare side enters: trees whose bare side
differs (before 018d933 it made a lab's controls in each timed call) compare alike.
A benchmark, not a test.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys

CHILD = r"""
import json, os, sys, time
assert os.path.abspath(__import__("labs").__file__).startswith(os.getcwd()), "not the tree asked"
import mujoco
from labs.catalog import registry
from labs.engine import compare, simulate
from labs import bench
reg = registry()
points = {}
outside = sys.argv[1] == "outside"
rolled = [0.0]
inner = simulate._rollout


def timed_rollout(*args, **kwargs):
    start = time.process_time()
    try:
        return inner(*args, **kwargs)
    finally:
        rolled[0] += time.process_time() - start


if outside:
    simulate._rollout = timed_rollout
with simulate.threads_at_most(1):
    for line in sys.stdin:
        name, batch = line.split()
        system = reg.get(name)
        if name not in points:
            point = compare.prepare_default(system)
            data = mujoco.MjData(point.model)
            bare = bench._bare_as_engine(system, point, data)
            if not callable(bare):  # a tree before the bare call was made once (018d933)
                bare = lambda system=system, point=point, data=data: bench._bare_as_engine(
                    system, point, data
                )
            points[name] = (point, bare)
            compare.run(system)
        bare = points[name][1]
        own = []
        for _ in range(int(batch)):
            rolled[0] = 0.0
            start = time.process_time()
            compare.run(system)
            engine = time.process_time() - start
            if outside:
                own.append(engine - rolled[0])
                continue
            start = time.process_time()
            bare()
            own.append(engine - (time.process_time() - start))
        print(json.dumps(own), flush=True)
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("trees", nargs=2)
    parser.add_argument("systems", nargs="+")
    parser.add_argument("--turns", type=int, default=20)
    parser.add_argument("--batch", type=int, default=20)
    parser.add_argument(
        "--outside", action="store_true", help="CPU outside the engine's rollout call"
    )
    args = parser.parse_args()
    children = [
        subprocess.Popen(
            [sys.executable, "-c", CHILD, "outside" if args.outside else "bare"],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
            env={**os.environ, "PYTHONPATH": os.path.abspath(tree)},
            cwd=os.path.abspath(tree),
        )
        for tree in args.trees
    ]
    for name in args.systems:
        own: list[list[float]] = [[], []]
        for turn in range(args.turns):
            order = (0, 1) if turn % 2 == 0 else (1, 0)
            for k in order:
                children[k].stdin.write(f"{name} {args.batch}\n")
                children[k].stdin.flush()
                own[k] += json.loads(children[k].stdout.readline())
        a, b = (statistics.median(o) * 1e6 for o in own)
        print(
            f"{name:26s} own A {a:7.0f} us  B {b:7.0f} us  B/A {b / a:5.2f}  "
            f"({len(own[0])} runs each, load {os.getloadavg()[0]:.1f})",
            flush=True,
        )
    for child in children:
        child.stdin.close()
        child.wait()


if __name__ == "__main__":
    main()
