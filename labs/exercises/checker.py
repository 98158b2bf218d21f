"""Grading a student's functions: against the analytic module, against the simulation,
with a hint that points at the physics when an answer is wrong.

Each task runs in its own child process (:mod:`labs.exercises.runner`) under a time limit,
so student code that raises, hangs, returns NaN or the wrong shape, or takes the wrong
arguments fails that task with a clear message, and the other tasks are still graded.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from labs.exercises.task import (
    Exercise,
    Hypothesis,
    Task,
    TaskReport,
    as_values,
    relative_difference,
)

#: default time limit per task, seconds: generous for a few dozen calls of a closed form
TIME_LIMIT = 10.0

Evaluator = Callable[[Task], dict[str, Any]]


#: time allowed for the interpreter to start and the student's file to run (its imports)
LOAD_LIMIT = 120.0


def _read_line(process: subprocess.Popen, deadline: float) -> str | None:
    """The child's next stdout line, or None if the deadline passes first."""
    import selectors
    import time

    selector = selectors.DefaultSelector()
    selector.register(process.stdout, selectors.EVENT_READ)
    try:
        remaining = deadline - time.monotonic()
        if remaining <= 0 or not selector.select(timeout=remaining):
            return None
        return process.stdout.readline()
    finally:
        selector.close()


def _subprocess_evaluator(path: Path, time_limit: float) -> Evaluator:
    def evaluate(task: Task) -> dict[str, Any]:
        import time

        points = list(task.points) + [
            dict(p) for p in (task.simulation.points if task.simulation else ())
        ]
        import tempfile

        request = json.dumps({"file": str(path), "function": task.function, "points": points})
        # stderr to a file: a student's flood of warnings must not fill a pipe and stall it
        errors = tempfile.TemporaryFile(mode="w+")
        process = subprocess.Popen(
            [sys.executable, "-m", "labs.exercises.runner"],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=errors,
            text=True,
            env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
        )
        try:
            process.stdin.write(request)
            process.stdin.close()
            line = _read_line(process, time.monotonic() + LOAD_LIMIT)
            if line is None:
                return {
                    "status": "error",
                    "kind": "timeout",
                    "message": f"the file did not finish loading within {LOAD_LIMIT:g} s",
                }
            reply = json.loads(line) if line.strip() else None
            if reply and reply.get("status") == "loaded":
                line = _read_line(process, time.monotonic() + time_limit)
                if line is None:
                    return {
                        "status": "error",
                        "kind": "timeout",
                        "message": f"{task.function}() ran past the time limit of "
                        f"{time_limit:g} s (an endless loop?)",
                    }
                reply = json.loads(line) if line.strip() else None
            if reply is None:
                process.wait(timeout=5)
                errors.seek(0)
                tail = (errors.read().strip().splitlines() or ["no output"])[-1]
                return {
                    "status": "error",
                    "kind": "crash",
                    "message": f"the student process died ({tail})",
                }
            return reply
        finally:
            if process.poll() is None:
                process.kill()
            process.wait()
            process.stdout.close()
            errors.close()

    return evaluate


def _namespace_evaluator(namespace: Mapping[str, Any]) -> Evaluator:
    """In-process evaluation, for a student's own notebook."""

    def evaluate(task: Task) -> dict[str, Any]:
        function = namespace.get(task.function)
        if not callable(function):
            return {
                "status": "error",
                "kind": "missing",
                "message": f"no function {task.function}() is defined",
            }
        points = list(task.points) + [
            dict(p) for p in (task.simulation.points if task.simulation else ())
        ]
        values = []
        for point in points:
            try:
                values.append(function(**point))
            except TypeError as error:
                return {
                    "status": "error",
                    "kind": "signature",
                    "message": f"{task.function}() takes the wrong arguments: {error}",
                }
            except Exception as error:
                return {
                    "status": "error",
                    "kind": "raised",
                    "message": f"raised {type(error).__name__}: {error} at {point}",
                }
        return {"status": "ok", "values": values}

    return evaluate


def _values(task: Task, raw: list[Any]) -> tuple[list[tuple[float, ...]] | None, str]:
    shaped = []
    for point, value in zip(
        list(task.points) + list(task.simulation.points if task.simulation else ()),
        raw,
        strict=True,
    ):
        values = as_values(value, task.outputs)
        if values is None:
            shape = "one number" if task.outputs == 1 else f"a tuple of {task.outputs} numbers"
            return None, f"{task.function}() must return {shape}; got {_short(value)} at {point}"
        if any(math.isnan(v) for v in values):
            return None, f"{task.function}() returned NaN at {point}"
        shaped.append(values)
    return shaped, ""


def _short(value: Any) -> str:
    if isinstance(value, dict) and "repr" in value:
        return value["repr"]
    return repr(value)[:80]


def _reference(task: Task, point: Mapping[str, float]) -> tuple[float, ...]:
    values = as_values(task.reference(**point), task.outputs)
    assert values is not None, f"reference of {task.function} has the wrong shape"
    return values


def _generic_hypotheses(task: Task) -> list[Hypothesis]:
    """Mistakes any task can have: factors of 2 pi and 2, a sign, degrees for radians."""
    ref = task.reference

    def scaled(factor: float) -> Callable[..., Any]:
        def function(**point: float) -> Any:
            values = as_values(ref(**point), task.outputs)
            return tuple(factor * v for v in values) if task.outputs > 1 else factor * values[0]

        return function

    found = [
        Hypothesis(
            "2 pi too large",
            scaled(2 * math.pi),
            "off by a factor of 2 pi: rad/s or Hz? (omega = 2 pi f, T = 2 pi / omega)",
        ),
        Hypothesis(
            "2 pi too small",
            scaled(1 / (2 * math.pi)),
            "off by a factor of 1/(2 pi): rad/s or Hz? (omega = 2 pi f, T = 2 pi / omega)",
        ),
        Hypothesis("2 too large", scaled(2.0), "twice the answer: a factor of 2 too many?"),
        Hypothesis("2 too small", scaled(0.5), "half the answer: a factor of 2 missing?"),
        Hypothesis(
            "sign",
            scaled(-1.0),
            "the right size with the wrong sign: check the direction you took as positive",
        ),
    ]
    for angle in task.angles:

        def in_degrees(angle: str = angle, **point: float) -> Any:
            return ref(**{**point, angle: math.radians(point[angle])})

        found.append(
            Hypothesis(
                f"degrees ({angle})",
                in_degrees,
                f"{angle} is given in radians; it looks converted as if it were degrees",
            )
        )
    return found


def _matches(
    task: Task,
    hypothesis: Hypothesis,
    points: list[dict[str, float]],
    student: list[tuple[float, ...]],
) -> bool:
    for point, values in zip(points, student, strict=True):
        try:
            expected = as_values(hypothesis.function(**point), task.outputs)
        except (ValueError, ZeroDivisionError, OverflowError):
            return False
        if expected is None or relative_difference(values, expected) > max(task.tolerance, 1e-6):
            return False
    return True


def grade_task(task: Task, outcome: dict[str, Any]) -> TaskReport:
    report = TaskReport(task=task.function, signature=task.signature(), status="error", message="")
    if outcome.get("status") != "ok":
        report.message = outcome.get("message", "the task could not be evaluated")
        return report
    shaped, problem = _values(task, outcome["values"])
    if shaped is None:
        report.message = problem
        return report
    points = [dict(p) for p in task.points]
    student, at_simulation = shaped[: len(points)], shaped[len(points) :]
    errors = [
        relative_difference(v, _reference(task, p)) for p, v in zip(points, student, strict=True)
    ]
    worst = max(range(len(points)), key=lambda i: errors[i])
    report.checked_points = len(points)
    report.worst = {
        "point": points[worst],
        "student": list(student[worst]),
        "reference": list(_reference(task, points[worst])),
        "relative_error": _finite(errors[worst]),
    }
    if task.simulation:
        for point, values in zip(task.simulation.points, at_simulation, strict=True):
            simulated = float(task.simulation.measure(point))
            error = relative_difference((values[0],), (simulated,))
            report.simulation.append(
                {
                    "point": dict(point),
                    "student": values[0],
                    "simulated": simulated,
                    "relative_error": _finite(error),
                    "tolerance": task.simulation.tolerance,
                    "passed": error <= task.simulation.tolerance,
                }
            )
    right = errors[worst] <= task.tolerance and all(s["passed"] for s in report.simulation)
    if right:
        report.status = "right"
        report.message = (
            f"right at all {len(points)} points (worst relative error "
            f"{errors[worst]:.1e}, tolerance {task.tolerance:g})"
        )
        if report.simulation:
            report.message += "; agrees with the simulation"
        return report
    report.status = "wrong"
    where = ", ".join(f"{k}={v:g}" for k, v in points[worst].items())
    report.message = (
        f"off by {100 * errors[worst]:.3g} % at {where} (tolerance {100 * task.tolerance:g} %)"
    )
    for hypothesis in (*task.hypotheses, *_generic_hypotheses(task)):
        if _matches(task, hypothesis, points, student):
            signed = student[worst][0] / _reference(task, points[worst])[0] - 1
            report.hint = hypothesis.hint.format(
                worst=f"{100 * abs(signed):.0f} % {'short' if signed < 0 else 'long'}", where=where
            )
            break
    else:
        report.hint = _partial_hint(task, points, errors)
    return report


def _partial_hint(task: Task, points: list[dict[str, float]], errors: list[float]) -> str:
    right = [p for p, e in zip(points, errors, strict=True) if e <= task.tolerance]
    if right:
        return (
            f"right at {len(right)} of {len(points)} points (e.g. "
            f"{', '.join(f'{k}={v:g}' for k, v in right[0].items())}): which "
            "approximation stops holding at the others?"
        )
    return f"compare with the formula in the book, section by section; {task.reason}"


def _finite(value: float) -> float | None:
    return value if math.isfinite(value) else None


def grade(exercise: Exercise, evaluate: Evaluator) -> list[TaskReport]:
    return [grade_task(task, evaluate(task)) for task in exercise.tasks]


def check_file(
    exercise: Exercise, path: str | os.PathLike, *, time_limit: float = TIME_LIMIT
) -> list[TaskReport]:
    """Grade the functions defined in the student's Python file ``path``."""
    return grade(exercise, _subprocess_evaluator(Path(path).resolve(), time_limit))


def check_namespace(exercise: Exercise, namespace: Mapping[str, Any]) -> list[TaskReport]:
    """Grade the functions in a namespace (a notebook's ``globals()``), in process."""
    return grade(exercise, _namespace_evaluator(namespace))
