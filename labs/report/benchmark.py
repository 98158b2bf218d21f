"""The report's size and time, measured: ``python -m labs.report.benchmark [SYSTEM ...]``.

Validates every system (or those named), writes the report to a temporary folder, and
prints the validation's and the report's wall times, the workers used, the machine's load
average (the machine may be shared: a loaded one is slower), and the report's size by
kind of file. Targets (README): the whole report at most 5 MB, the report part at most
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
    from labs.report import write_report
    from labs.report.writer import _workers

    systems = [registry().get(n) for n in argv] if argv else list(registry())
    load_before = os.getloadavg()
    cpu_start = _cpu()
    start = time.perf_counter()
    validations = [t.validation for t in validate_all(systems)]  # as `dynlab validate`
    validated = time.perf_counter()
    cpu_validated = _cpu()
    with tempfile.TemporaryDirectory() as scratch:
        out = write_report(validations, Path(scratch) / "report", wall_time=0.0)
        written = time.perf_counter()
        cpu_written = _cpu()
        sizes: Counter[str] = Counter()
        for path in out.rglob("*"):
            if path.is_file():
                sizes[_kind(path)] += path.stat().st_size
    load_after = os.getloadavg()
    total = sum(sizes.values())
    print(f"systems: {len(systems)}, report workers: {_workers(len(systems))}")
    print(f"validation CPU time: {cpu_validated - cpu_start:.1f} s")
    print(f"validation: {validated - start:.1f} s, report: {written - validated:.1f} s (wall)")
    print(
        f"report CPU time: {cpu_written - cpu_validated:.1f} s over all processes "
        "(on an otherwise idle machine the wall time is about this over the workers)"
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
