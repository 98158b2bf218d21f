"""Lab exercises: worksheets for students (``worksheets/``, jupytext percent scripts),
reference solutions for instructors (``solutions/``, kept apart), and the checker that
grades a student's functions with hints that point at the physics.

``dynlab check EXERCISE FILE`` grades a file; in a notebook,
``labs.exercises.check("pendulum", globals())`` grades and prints.
"""

from __future__ import annotations

import importlib
from pathlib import Path
from typing import Any

from labs.engine.errors import InputError

#: exercise name -> module under labs.exercises declaring ``EXERCISE``
MODULES = {
    "pendulum": "pendulum",
    "tops": "tops",
    "gyrocompass": "gyrocompass",
    "impacts": "impacts",
    "rolling_disk": "rolling_disk",
    "bicycle": "bicycle",
}
WORKSHEETS = Path(__file__).resolve().parent / "worksheets"
SOLUTIONS = Path(__file__).resolve().parent / "solutions"


def names() -> list[str]:
    return [n for n in MODULES if _available(n)]


def _available(name: str) -> bool:
    return (Path(__file__).resolve().parent / f"{MODULES[name]}.py").is_file()


def get(name: str) -> Any:
    """The :class:`~labs.exercises.task.Exercise` called ``name``."""
    if name not in MODULES or not _available(name):
        raise InputError(f"unknown exercise {name!r}; valid: {', '.join(names())}")
    return importlib.import_module(f"labs.exercises.{MODULES[name]}").EXERCISE


def check(name: str, namespace: dict[str, Any]) -> bool:
    """Grade the worksheet's functions in ``namespace`` and print the result (notebooks)."""
    from labs.exercises.checker import check_namespace

    reports = check_namespace(get(name), namespace)
    for report in reports:
        mark = {"right": "right", "wrong": "WRONG", "error": "ERROR"}[report.status]
        print(f"{report.signature}: {mark}: {report.message}")
        if report.hint:
            print(f"    hint: {report.hint}")
    return all(r.passed for r in reports)
