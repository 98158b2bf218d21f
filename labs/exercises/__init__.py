"""Lab exercises: worksheets for students (``worksheets/``, jupytext percent scripts) and
the checker that grades a student's functions with hints that point at the physics.

The reference solutions are for instructors: they live in the repository's
``instructors/solutions/`` (one ``<exercise>.py`` each), outside the installed package, so a
student's ``pip install`` does not carry them; the checker grades against ``analytic/`` and
never needs them.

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
    "vibration": "vibration",
    "lagrange": "lagrange",
    "bicycle": "bicycle",
    "projectile": "projectile",
    "kepler": "kepler",
    "charged_particle": "charged_particle",
    "inertia": "inertia",
    "bar_waves": "bar_waves",
    "brachistochrone": "brachistochrone",
}
WORKSHEETS = Path(__file__).resolve().parent / "worksheets"
#: the instructors' reference solutions, in a source checkout only (not installed)
SOLUTIONS = Path(__file__).resolve().parents[2] / "instructors" / "solutions"


def names() -> list[str]:
    return [n for n in MODULES if _available(n)]


def _available(name: str) -> bool:
    return (Path(__file__).resolve().parent / f"{MODULES[name]}.py").is_file()


def get(name: str) -> Any:
    """The :class:`~labs.exercises.task.Exercise` called ``name``."""
    if name not in MODULES or not _available(name):
        import difflib

        close = difflib.get_close_matches(name, names(), n=1, cutoff=0.5)
        # "rolling" is a prefix of "rolling_disk" but too short for a 0.5 similarity
        close = close or [n for n in names() if n.startswith(name) or name.startswith(n)][:1]
        suggestion = f" (did you mean {close[0]!r}?)" if close else ""
        raise InputError(
            f"unknown exercise {name!r}{suggestion}; valid: {', '.join(names())} "
            "(dynlab check --list)"
        )
    return importlib.import_module(f"labs.exercises.{MODULES[name]}").EXERCISE


def check(name: str, namespace: dict[str, Any]) -> bool:
    """Grade the worksheet's functions in ``namespace`` and print the result (notebooks).
    Inside ``dynlab check`` (a handed-in worksheet's last cell) it does nothing: the checker
    grades the functions itself, contained."""
    import os

    from labs.exercises.checker import check_namespace
    from labs.exercises.runner import CHECKER_ENVIRONMENT

    if os.environ.get(CHECKER_ENVIRONMENT):
        print("graded by dynlab check")
        return True

    reports = check_namespace(get(name), namespace)
    for report in reports:
        mark = {"right": "right", "wrong": "WRONG", "error": "ERROR"}[report.status]
        print(f"{report.signature}: {mark}: {report.message}")
        if report.hint:
            print(f"    hint: {report.hint}")
    return all(r.passed for r in reports)
