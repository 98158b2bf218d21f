"""Grading a whole class: every submission in a folder, in parallel, each contained as in
``dynlab check``; a CSV of scores, one feedback file per student, a summary, and the
Gradescope autograder document.

A folder of submissions holds, for each student, either one file (``ada.py``,
``ada.ipynb``: the student is the file's stem) or one folder (``ada/``) holding exactly one
``.py`` or ``.ipynb`` (notebook checkpoints and hidden files are ignored). A folder with
none or several is that student's failure, with a message saying what was found.

Gradescope's autograder reads ``/autograder/results/results.json``: ``score``,
``max_score``, ``output``, ``execution_time`` and ``tests``, each test with ``name``,
``score``, ``max_score``, ``status`` ("passed" or "failed"), ``output`` and
``visibility`` (Gradescope's documented "Autograder Specifications"). One point per task.
"""

from __future__ import annotations

import csv
import io
import os
import re
import time
from collections import Counter
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from labs.engine.errors import InputError
from labs.exercises.submission import SUFFIXES
from labs.exercises.task import Exercise, TaskReport, json_safe

#: folders a student's folder may hold that are not the submission
IGNORED = (".ipynb_checkpoints", "__pycache__", "__MACOSX")


@dataclass
class Submission:
    student: str
    path: Path | None
    problem: str = ""  # why there is nothing to grade (no file, several files)


@dataclass
class Graded:
    submission: Submission
    reports: list[TaskReport] = field(default_factory=list)
    problem: str = ""
    seconds: float = 0.0

    @property
    def score(self) -> int:
        return sum(r.passed for r in self.reports)


def _candidates(folder: Path) -> list[Path]:
    return sorted(
        p
        for p in folder.rglob("*")
        if p.is_file()
        and p.suffix in SUFFIXES
        and not any(part.startswith(".") or part in IGNORED for part in p.relative_to(folder).parts)
    )


def resolve(path: str | os.PathLike) -> Path:
    """The one file to grade at ``path``: the file itself, or the single .py/.ipynb in a
    folder (Gradescope puts a student's upload in /autograder/submission/)."""
    path = Path(path)
    if path.is_dir():
        found = _candidates(path)
        if len(found) != 1:
            raise InputError(_folder_problem(path, found))
        return found[0]
    if not path.is_file():
        raise InputError(f"no such file: {str(path)!r}")
    return path


def _folder_problem(folder: Path, found: list[Path]) -> str:
    if not found:
        return f"{str(folder)!r} holds no {' or '.join(SUFFIXES)} file to grade"
    names = ", ".join(str(p.relative_to(folder)) for p in found[:5])
    return f"{str(folder)!r} holds {len(found)} files to grade ({names}); hand in one"


def find_submissions(directory: str | os.PathLike) -> list[Submission]:
    """Every student's submission in ``directory`` (sorted by student)."""
    directory = Path(directory)
    if not directory.is_dir():
        raise InputError(f"no such folder of submissions: {str(directory)!r}")
    found = []
    for entry in sorted(directory.iterdir()):
        if entry.name.startswith((".", "_")) or entry.name in IGNORED:
            continue
        if entry.is_file() and entry.suffix in SUFFIXES:
            found.append(Submission(entry.stem, entry))
        elif entry.is_dir():
            files = _candidates(entry)
            if len(files) == 1:
                found.append(Submission(entry.name, files[0]))
            else:
                found.append(Submission(entry.name, None, _folder_problem(entry, files)))
    if not found:
        raise InputError(
            f"{str(directory)!r} holds no submissions: one .py or .ipynb per student, or one "
            "folder per student holding one"
        )
    return found


def prepare(exercise: Exercise) -> None:
    """Run the exercise's simulations once, before grading in threads (the checker keeps
    each simulated value: every student is compared with the same run)."""
    from labs.exercises.checker import _simulated

    for task in exercise.tasks:
        for point in task.simulation.points if task.simulation else ():
            _simulated(task, point)


def grade_class(
    exercise: Exercise,
    submissions: list[Submission],
    *,
    jobs: int,
    time_limit: float,
    on_done: Callable[[Graded], None] | None = None,
    hide: tuple[Path, ...] = (),
) -> list[Graded]:
    """Grade every submission, ``jobs`` at a time (each its own contained child that
    cannot see its own folder nor the folders ``hide``: the class's)."""
    from labs.exercises.checker import check_file

    prepare(exercise)

    def one(submission: Submission) -> Graded:
        start = time.monotonic()
        if submission.path is None:
            graded = Graded(submission, problem=submission.problem)
        else:
            try:
                reports = check_file(
                    exercise,
                    submission.path,
                    time_limit=time_limit,
                    hide=(submission.path.resolve().parent, *hide),
                )
                graded = Graded(submission, reports)
            except InputError as error:  # unreadable, too large, not a notebook
                graded = Graded(submission, problem=str(error))
        graded.seconds = time.monotonic() - start
        if on_done:
            on_done(graded)
        return graded

    with ThreadPoolExecutor(max_workers=jobs) as pool:
        return list(pool.map(one, submissions))


# ---- what is written ---------------------------------------------------------------------


def scores_csv(exercise: Exercise, results: list[Graded]) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(
        ["student", "file", *[t.function for t in exercise.tasks], "score", "max_score", "problem"]
    )
    for graded in results:
        by_task = {r.task: r for r in graded.reports}
        writer.writerow(
            [
                graded.submission.student,
                graded.submission.path.name if graded.submission.path else "",
                *[
                    int(by_task[t.function].passed) if t.function in by_task else 0
                    for t in exercise.tasks
                ],
                graded.score,
                len(exercise.tasks),
                graded.problem,
            ]
        )
    return buffer.getvalue()


def feedback(exercise: Exercise, graded: Graded) -> str:
    lines = [
        f"{exercise.title} (book section {exercise.section})",
        f"student: {graded.submission.student}",
        f"file: {graded.submission.path.name if graded.submission.path else '(none)'}",
        "",
    ]
    if graded.problem:
        lines += [f"not graded: {graded.problem}", ""]
    for report in graded.reports:
        mark = {"right": "right", "wrong": "WRONG", "error": "ERROR"}[report.status]
        lines.append(f"{report.signature}: {mark}: {report.message}")
        if report.hint:
            lines.append(f"    hint: {report.hint}")
    lines += ["", f"{graded.score}/{len(exercise.tasks)} tasks right"]
    return "\n".join(lines) + "\n"


def summary(exercise: Exercise, results: list[Graded]) -> dict[str, Any]:
    """Which tasks most students missed, each with its most common hint (or message)."""
    tasks = []
    for task in exercise.tasks:
        reports = [next((r for r in g.reports if r.task == task.function), None) for g in results]
        missed = [r for r in reports if r is None or not r.passed]
        advice = Counter(
            (r.hint or r.message) if r is not None else "not graded" for r in missed
        ).most_common(1)
        tasks.append(
            {
                "task": task.function,
                "right": len(results) - len(missed),
                "missed": len(missed),
                "most_common_hint": advice[0][0] if advice else "",
                "students_with_that_hint": advice[0][1] if advice else 0,
            }
        )
    tasks.sort(key=lambda t: -t["missed"])
    scores = [g.score for g in results]
    return {
        "exercise": exercise.name,
        "students": len(results),
        "max_score": len(exercise.tasks),
        "mean_score": sum(scores) / len(scores) if scores else 0.0,
        "all_right": sum(s == len(exercise.tasks) for s in scores),
        "not_graded": sum(bool(g.problem) for g in results),
        "tasks": tasks,
    }


def summary_text(document: dict[str, Any]) -> str:
    lines = [
        f"{document['exercise']}: {document['students']} students, mean "
        f"{document['mean_score']:.2f}/{document['max_score']}, {document['all_right']} all "
        f"right, {document['not_graded']} not graded",
        "",
        "tasks, most missed first:",
    ]
    for task in document["tasks"]:
        lines.append(f"  {task['task']}: missed by {task['missed']} of {document['students']}")
        if task["missed"]:
            lines.append(
                f"      most common ({task['students_with_that_hint']}): {task['most_common_hint']}"
            )
    return "\n".join(lines) + "\n"


def gradescope(
    exercise: Exercise, reports: list[TaskReport], seconds: float, *, problem: str = ""
) -> dict[str, Any]:
    """Gradescope's autograder results document for one submission (one point per task).
    With ``problem`` (nothing could be graded: no file, not a notebook) every task scores 0
    and says why."""
    if problem:
        return {
            "score": 0.0,
            "max_score": float(len(exercise.tasks)),
            "execution_time": round(seconds, 3),
            "output": f"not graded: {problem}",
            "visibility": "visible",
            "tests": [
                {
                    "name": task.signature(),
                    "number": str(number),
                    "score": 0.0,
                    "max_score": 1.0,
                    "status": "failed",
                    "output": f"not graded: {problem}",
                    "visibility": "visible",
                }
                for number, task in enumerate(exercise.tasks, start=1)
            ],
        }
    tests = []
    for number, report in enumerate(reports, start=1):
        output = f"{report.status}: {report.message}"
        if report.hint:
            output += f"\nhint: {report.hint}"
        tests.append(
            {
                "name": report.signature,
                "number": str(number),
                "score": 1.0 if report.passed else 0.0,
                "max_score": 1.0,
                "status": "passed" if report.passed else "failed",
                "output": output,
                "visibility": "visible",
            }
        )
    return json_safe(
        {
            "score": float(sum(r.passed for r in reports)),
            "max_score": float(len(reports)),
            "execution_time": round(seconds, 3),
            "output": f"{exercise.title} (book section {exercise.section}): "
            f"{sum(r.passed for r in reports)}/{len(reports)} tasks right",
            "visibility": "visible",
            "tests": tests,
        }
    )


def safe_name(student: str) -> str:
    """A student's name as a file name (no separators, no leading dot)."""
    cleaned = re.sub(r"[^A-Za-z0-9_.@+-]+", "_", student).lstrip(".")
    return cleaned or "student"


def check_writable(directory: Path) -> None:
    """Refuse an output folder that cannot be written, before any grading (exit 2)."""
    try:
        directory.mkdir(parents=True, exist_ok=True)
        probe = directory / f".dynlab-probe-{os.getpid()}"
        probe.write_text("")
        probe.unlink()
    except OSError as error:
        raise InputError(
            f"cannot write the output folder {str(directory)!r}: {error.strerror or error}"
        ) from None


def check_writable_file(path: Path) -> None:
    """Refuse an output file whose folder cannot be written, before grading (exit 2)."""
    if path.is_dir():
        raise InputError(f"{str(path)!r} is a folder; give a file name such as results.json")
    check_writable(path.parent if str(path.parent) else Path("."))


def write_outputs(exercise: Exercise, results: list[Graded], out: Path) -> dict[str, Any]:
    """Write scores.csv, summary.txt, summary.json and feedback/<student>.txt under ``out``."""
    import json

    from labs.atomic import write_text_atomically

    document = summary(exercise, results)
    # the atomic writer makes no folders (every target is checked before any work, in
    # labs.output): OUTDIR was checked and made by the command, its feedback folder is ours
    (out / "feedback").mkdir(parents=True, exist_ok=True)
    used: set[str] = set()
    for graded in results:
        name = safe_name(graded.submission.student)
        while name in used:  # two students whose names clean to the same file
            name += "_"
        used.add(name)
        write_text_atomically(out / "feedback" / f"{name}.txt", feedback(exercise, graded))
    write_text_atomically(out / "scores.csv", scores_csv(exercise, results))
    write_text_atomically(out / "summary.txt", summary_text(document))
    write_text_atomically(
        out / "summary.json", json.dumps(json_safe(document), indent=2, allow_nan=False) + "\n"
    )
    return document
