"""The report's size and time, measured: ``python -m labs.report.benchmark [--keep DIR]
[SYSTEM ...]``.

Validates every system (or those named) and writes the report to a temporary folder as
``dynlab validate --report`` does (each page's parts made by the validation's worker
right after the system's run), and prints the wall time, the CPU time over all processes
and the report's share of it by part (measured in the workers), the machine's load
average (the machine may be shared: a loaded one is slower), and the report's size by
kind of file. ``--keep DIR`` writes the report to ``DIR`` (to look at it) instead of a
temporary folder. Targets (README): the whole report at most 5 MB, the report part at most
15 s beside the validation, on a 2-core machine.
"""

from __future__ import annotations

import os
import resource
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path


def _kind(path: Path) -> str:
    if path.name == "view.html":
        return "3-D views (scene only)"
    if path.suffix == ".js":
        return "viewer script (one shared copy)"
    if path.suffix == ".svg":
        return "figures (SVG)"
    if path.suffix == ".html":
        return "pages (HTML)"
    return "results.json and other"


def _cpu() -> float:
    """CPU seconds (user + system) of this process and its finished children."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def main(argv: list[str]) -> int:
    from labs.catalog import registry
    from labs.engine.validation import validate_all
    from labs.report.writer import staged_report

    keep = None
    if argv[:1] == ["--keep"] and len(argv) > 1:
        keep, argv = Path(argv[1]), argv[2:]
    systems = [registry().get(n) for n in argv] if argv else list(registry())
    load_before = os.getloadavg()
    cpu_start = _cpu()
    start = time.perf_counter()
    parts: Counter[str] = Counter()
    sizes: Counter[str] = Counter()
    with tempfile.TemporaryDirectory() as scratch:
        # as `dynlab validate --report`: the pages' parts made by the validation's workers
        with staged_report(keep or Path(scratch) / "report") as staging:
            timed = validate_all(systems, keep_trajectories=False, follow_up=staging)
            validated = time.perf_counter()
            pages_cpu = time.process_time()
            out = staging.finish(
                [t.validation for t in timed],
                [t.follow_up for t in timed],
                wall_time=validated - start,
                timed=True,
            )
            pages_cpu = time.process_time() - pages_cpu
        written = time.perf_counter()
        cpu_written = _cpu()
        for t in timed:
            parts.update(t.follow_up.cpu)
        for path in out.rglob("*"):
            if path.is_file():
                sizes[_kind(path)] += path.stat().st_size
    load_after = os.getloadavg()
    total = sum(sizes.values())
    report_cpu = sum(parts.values()) + pages_cpu
    print(f"systems: {len(systems)}")
    print(
        f"wall: {written - start:.1f} s (validation with the pages' parts "
        f"{validated - start:.1f} s, pages {written - validated:.1f} s)"
    )
    print(
        f"CPU: {cpu_written - cpu_start:.1f} s over all processes, of which the report's "
        f"{report_cpu:.1f} s: "
        + ", ".join(f"{kind} {seconds:.1f}" for kind, seconds in parts.most_common())
        + f", pages {pages_cpu:.1f} (the rest is the validation's)"
    )
    print(
        "load average (1 min) before and after: "
        f"{load_before[0]:.2f}, {load_after[0]:.2f} on {os.cpu_count()} CPUs"
    )
    print(f"report size: {total / 1e6:.2f} MB")
    for kind, size in sizes.most_common():
        print(f"  {kind}: {size / 1e6:.2f} MB")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
