"""How many submissions per minute `dynlab grade` handles on this machine.

    PYTHONPATH=. python instructors/benchmark_grading.py [--students 24] [--jobs N]

Builds a class of pendulum submissions (a third right: the reference solution; a third
wrong: the small-angle period; a third that do not run), grades it with ``--jobs`` children
at a time and prints the rate. Every submission costs a child of its own: the interpreter,
containment and the numpy/scipy imports (about 1 s of CPU), then the student's file and
the tasks; the simulations the answers are compared with run once per class.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import labs.exercises as exercises
from labs.exercises import grading


def build_class(folder: Path, students: int) -> None:
    right = (exercises.SOLUTIONS / "pendulum.py").read_text()
    wrong = right.replace(
        "return 4 * math.sqrt(length / g) * ellipk(k * k)",
        "return 2 * math.pi * math.sqrt(length / g)",
    )
    broken = "def period(length, g, amplitude)\n    return 1\n"
    for number in range(students):
        source = (right, wrong, broken)[number % 3]
        (folder / f"student{number:03d}.py").write_text(source)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--students", type=int, default=24)
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    args = parser.parse_args()
    exercise = exercises.get("pendulum")
    with tempfile.TemporaryDirectory() as directory:
        folder = Path(directory)
        build_class(folder, args.students)
        submissions = grading.find_submissions(folder)
        start = time.monotonic()
        grading.prepare(exercise)
        simulated = time.monotonic() - start
        results = grading.grade_class(exercise, submissions, jobs=args.jobs, time_limit=10.0)
        seconds = time.monotonic() - start
    scores = sorted({g.score for g in results})
    print(
        f"{len(results)} submissions, {args.jobs} jobs, {os.cpu_count()} cores: "
        f"{seconds:.1f} s ({simulated:.1f} s of it the class's simulations), "
        f"{60 * len(results) / seconds:.1f} submissions per minute; "
        f"{60 * len(results) / (seconds - simulated):.1f} per minute after the simulations; "
        f"scores seen {scores}; load average {os.getloadavg()[0]:.1f}"
    )


if __name__ == "__main__":
    main()
