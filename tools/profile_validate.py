"""CPU seconds of each system's validation, serial in this process: its run (planning,
simulation, measurement and comparison) and each rung of its convergence study with its
tolerance, the rung the run stands for not simulated, as ``dynlab validate`` skips it (its
tolerance alone, which validate's worker evaluates after the run).

    PYTHONPATH=. python tools/profile_validate.py [NAME,NAME,...] [--json FILE]

CPU time (``time.process_time``), not wall time: six sessions share this machine's two
cores, and the CPU seconds are what a pool of workers divides between the cores. The
sum is the validation's CPU time; its wall time on two free cores is at best half that
(the planning, the ``plan`` column, is the workers' too), plus the imports before the
workers fork.
"""

from __future__ import annotations

import argparse
import json
import time

from labs.catalog import registry
from labs.engine import compare, validation
from labs.engine.simulate import dm_control_indexing


def profile(system: object) -> dict:
    """The CPU seconds of one system's validation, by part, and its steps."""
    began = time.process_time()
    # planned as validate plans it: one model cache for the run and its ladder (with a
    # cache each, three vibration labs' initial states differed in the last bits and
    # their default step's rung was simulated again)
    planned = validation._plan(system, None)
    point, ladder, shared = planned.run, planned.ladder, planned.shared
    plan = time.process_time() - began
    began = time.process_time()
    compare.run_result(system, point, compare.simulate_points(system, [point])[0], None)
    run = time.process_time() - began
    rungs = []
    for k in range(len(ladder.rungs)):
        began = time.process_time()
        if k != shared:
            compare.rung_error(ladder, k)
        compare.rung_tolerance(ladder, k)
        rungs.append(time.process_time() - began)
    return {
        "system": system.name,  # type: ignore[attr-defined]
        "plan_s": plan,
        "run_s": run,
        "rungs_s": rungs,
        "total_s": plan + run + sum(rungs),
        "steps": point.nstep * point.states.shape[0],
        "rung_steps": [r.nstep * r.states.shape[0] for r in ladder.rungs],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("systems", nargs="?", default="", help="comma-separated names")
    parser.add_argument("--json", metavar="FILE", help="write the rows as JSON")
    args = parser.parse_args()
    systems = registry()
    names = args.systems.split(",") if args.systems else systems.names()
    dm_control_indexing()  # imported once, as validate's pool does before forking
    rows = []
    for name in names:
        row = profile(systems.get(name))
        rows.append(row)
        rungs = " ".join(f"{s:.2f}" for s in row["rungs_s"])
        print(
            f"{name:24s} {row['total_s']:6.2f} s  plan {row['plan_s']:.2f}  run "
            f"{row['run_s']:.2f}  rungs {rungs}",
            flush=True,
        )
    print(f"total {sum(r['total_s'] for r in rows):.1f} s CPU over {len(rows)} systems")
    if args.json:
        with open(args.json, "w") as handle:
            json.dump(rows, handle, indent=1)


if __name__ == "__main__":
    main()
