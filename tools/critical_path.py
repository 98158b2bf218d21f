"""The critical path of ``dynlab validate``, in CPU seconds: the serial head (this
process's CPU until the pool of workers starts: imports, planning, the probes of each
model's cost of a step), each task's CPU in the worker that ran it, and the estimate
head + max(longest task, half the tasks' total) of the wall time on two free cores.

    PYTHONPATH=. python tools/critical_path.py [NAME ...]

CPU time, not wall time: on a shared machine the wall time is the load's, and the CPU
seconds are what two cores divide (tools/profile_validate.py gives each system's CPU
serially). The validation itself is ``dynlab validate``'s own (its output discarded).
"""

from __future__ import annotations

import contextlib
import io
import os
import sys
import time

from labs import cli
from labs.engine import validation

_EXECUTE = validation._execute


def _timed_execute(task: validation.Task) -> tuple:
    """A task as validate runs it, with its CPU seconds in the worker (module level: the
    pool sends the function to its workers by name)."""
    cpu = time.process_time()
    out = _EXECUTE(task)
    return (*out, time.process_time() - cpu)


def main() -> None:
    began = time.perf_counter()
    execute, results = validation._execute, validation._results
    marks: dict = {"tasks": []}

    def timed_results(plans: list, tasks: list, processes: int):  # type: ignore[no-untyped-def]
        marks["head"] = time.process_time()
        marks["head_wall"] = time.perf_counter() - began
        marks["names"] = [plan.system.name for plan in plans]
        for *out, cpu in results(plans, tasks, processes):
            marks["tasks"].append((out[0], cpu))
            yield tuple(out)

    validation._execute, validation._results = _timed_execute, timed_results  # type: ignore[assignment]
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            code = cli.main(["validate", *sys.argv[1:]])
    finally:
        validation._execute, validation._results = execute, results
    names, tasks = marks["names"], marks["tasks"]
    total = sum(cpu for _, cpu in tasks)
    (index, step), longest = max(tasks, key=lambda item: item[1])
    head = marks["head"]
    by_system: dict[str, float] = {}
    for (i, _), cpu in tasks:
        by_system[names[i]] = by_system.get(names[i], 0.0) + cpu
    slowest = sorted(by_system.items(), key=lambda item: -item[1])[:5]
    print(
        f"exit {code}, load average {os.getloadavg()[0]:.1f}: serial head {head:.2f} s CPU "
        f"({marks['head_wall']:.1f} s wall); {len(tasks)} tasks {total:.2f} s CPU, the longest "
        f"{names[index]} {'run' if step < 0 else f'rung {step}'} {longest:.2f} s; critical path "
        f"{head + max(longest, total / 2):.2f} s; wall {time.perf_counter() - began:.1f} s"
    )
    print("slowest (CPU): " + ", ".join(f"{name} {cpu:.2f} s" for name, cpu in slowest))


if __name__ == "__main__":
    main()
