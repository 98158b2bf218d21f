"""The critical path of ``dynlab validate``, in CPU seconds: the serial head (this
process's CPU until the workers fork: imports, the planning done here, the probes of its
plans' cost of a step), the planning in the workers (each system's CPU there, up to the
barrier after which the tasks start), each task's CPU in the worker that ran it, this
process's CPU beside the workers (after the fork: putting the results together), and the
estimate

    head + max(longest plan, plans / 2) + max(longest task, (tasks + beside) / 2)

of the wall time on two free cores.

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
from typing import Any

from labs import cli
from labs.engine import validation

_PLAN_HERE, _EXECUTE, _WORKERS = validation._plan_here, validation._execute, validation._Workers


def _timed_plan(index: int) -> tuple:
    """A planning in a worker, with its CPU seconds there (module level, as the worker
    looks the function up by name)."""
    cpu = time.process_time()
    index, summary, seconds = _PLAN_HERE(index)
    if isinstance(summary, validation._Summary):
        summary.costs = {
            task: (cost, time.process_time() - cpu) for task, cost in summary.costs.items()
        }
    return index, summary, seconds


def _timed_execute(task: validation.Task) -> tuple:
    """A task as validate runs it, with its CPU seconds in the worker (a plan it had to
    make first included) and whether it had to."""
    replanned = validation._PLANS[task[0]] is None
    cpu = time.process_time()
    task, value, *rest = _EXECUTE(task)
    return task, (value, time.process_time() - cpu, replanned), *rest


def main() -> None:
    began = time.perf_counter()
    marks: dict = {"tasks": [], "plans": {}}

    class Workers(_WORKERS):  # type: ignore[misc, valid-type]
        def __init__(self, count: int) -> None:
            marks["head"] = time.process_time()
            marks["head_wall"] = time.perf_counter() - began
            marks["names"] = [system.name for system in validation._SYSTEMS]
            # the workers' functions timed in the workers alone (the fork inherits them)
            validation._plan_here, validation._execute = _timed_plan, _timed_execute
            try:
                super().__init__(count)
            finally:
                validation._plan_here, validation._execute = _PLAN_HERE, _EXECUTE

        def drive(self, choose: Any) -> Any:
            for worker, reply in super().drive(choose):
                if len(reply) == 3:  # a planning: its costs carry its CPU
                    index, summary, seconds = reply
                    if isinstance(summary, validation._Summary):
                        cpu = next(iter(summary.costs.values()))[1]
                        marks["plans"][index] = cpu
                        summary.costs = {t: c for t, (c, _) in summary.costs.items()}
                else:
                    task, (value, cpu, replanned), *rest = reply
                    marks["tasks"].append((task, cpu, replanned))
                    reply = (task, value, *rest)
                if "tasks_start" not in marks and len(reply) != 3:
                    marks["tasks_start"] = time.perf_counter() - began
                yield worker, reply

    validation._Workers = Workers  # type: ignore[misc]
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            code = cli.main(["validate", *sys.argv[1:]])
    finally:
        validation._Workers = _WORKERS  # type: ignore[misc]
    beside = time.process_time() - marks.get("head", 0.0)
    if "head" not in marks:
        print(f"exit {code}: no pool (the tasks ran in this process)")
        return
    names, tasks, plans = marks["names"], marks["tasks"], marks["plans"]
    total = sum(cpu for _, cpu, _ in tasks)
    (index, step), longest, _ = max(tasks, key=lambda item: item[1])
    planning = sum(plans.values())
    longest_plan = max(plans.values(), default=0.0)
    head = marks["head"]
    by_system: dict[str, float] = {}
    for (i, _), cpu, _ in tasks:
        by_system[names[i]] = by_system.get(names[i], 0.0) + cpu
    slowest = sorted(by_system.items(), key=lambda item: -item[1])[:5]
    replanned = sum(again for *_, again in tasks)
    path = head + max(longest_plan, planning / 2) + max(longest, (total + beside) / 2)
    print(
        f"exit {code}, load average {os.getloadavg()[0]:.1f}: serial head {head:.2f} s CPU "
        f"({marks['head_wall']:.1f} s wall); {len(plans)} plans in the workers {planning:.2f} s "
        f"CPU (the longest {longest_plan:.2f} s; tasks from {marks.get('tasks_start', 0):.1f} s "
        f"wall); {len(tasks)} tasks {total:.2f} s CPU ({replanned} on a worker that planned "
        f"their system again), the longest {names[index]} "
        f"{'run' if step < 0 else f'rung {step}'} {longest:.2f} s; this process beside the "
        f"workers {beside:.2f} s CPU; critical path {path:.2f} s; "
        f"wall {time.perf_counter() - began:.1f} s"
    )
    print("slowest (CPU): " + ", ".join(f"{name} {cpu:.2f} s" for name, cpu in slowest))


if __name__ == "__main__":
    main()
