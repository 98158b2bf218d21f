"""Grading a student's functions: against the analytic module, against the simulation,
with a hint that points at the physics when an answer is wrong.

A submission runs once in a contained child process (:mod:`labs.exercises.runner`,
:mod:`labs.exercises.containment`) that answers every task under one deadline, so student
code that raises, hangs, returns NaN or the wrong shape, takes the wrong arguments, forks,
floods memory or writes to the checker's pipe fails that task with a clear message, and
the other tasks are still graded.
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

import analytic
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
#: time for the child to start, contain itself and import numpy and scipy: the grader's
#: own cost (about 1 s alone, several on a loaded machine), not charged to the student
STARTUP_LIMIT = 60.0
#: the most a child may write on its reply pipe before the parent stops reading
MAX_REPLY_BYTES = 4 << 20

Evaluator = Callable[[Task], dict[str, Any]]


def _error(kind: str, message: str) -> dict[str, Any]:
    return {"status": "error", "kind": kind, "message": message}


class _Channel:
    """The parent's end of the reply pipe: whole lines, read without blocking, against a
    deadline (a child that writes half a line and sleeps cannot stall the parent)."""

    def __init__(self, fd: int) -> None:
        self.fd = fd
        os.set_blocking(fd, False)
        self.buffer = b""
        self.received = 0
        self.closed = False

    def line(self, deadline: float) -> bytes | None:
        """The next line, or None at the deadline or when the child has closed the pipe."""
        import select
        import time

        while b"\n" not in self.buffer:
            if self.closed:
                return None
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                return None
            readable, _, _ = select.select([self.fd], [], [], remaining)
            if not readable:
                return None
            try:
                chunk = os.read(self.fd, 65536)
            except BlockingIOError:
                continue
            if not chunk:
                self.closed = True
                continue
            self.received += len(chunk)
            if self.received > MAX_REPLY_BYTES:
                self.closed = True
                self.buffer = b""
                return None
            self.buffer += chunk
        line, self.buffer = self.buffer.split(b"\n", 1)
        return line

    def close(self) -> None:
        os.close(self.fd)


def _reply(channel: _Channel, deadline: float, token: str) -> dict[str, Any] | None:
    """The child's next reply (a JSON object carrying the token), or None at the deadline
    or when the pipe closes. Lines without the token are not the checker's (student code
    that wrote to the pipe) and are skipped; a reply glued to a student's unterminated
    line is read from its own opening brace."""
    while True:
        line = channel.line(deadline)
        if line is None:
            return None
        for candidate in (line, line[line.rfind(b'{"status"') :]):
            try:
                reply = json.loads(candidate)
            except (ValueError, RecursionError):
                continue
            if isinstance(reply, dict) and reply.get("token") == token:
                return reply


def _start_child(uid: int | None, directory: str, output: Any) -> tuple[subprocess.Popen, int]:
    import shutil

    read_end, write_end = os.pipe()
    environment = {
        "PATH": os.environ.get("PATH", "/usr/bin:/bin"),
        "PYTHONPATH": os.pathsep.join(p for p in sys.path if p),
        "HOME": directory,
        "TMPDIR": directory,
        "LANG": "C.UTF-8",
        "MPLBACKEND": "Agg",
        "MUJOCO_GL": "disable",
        # one BLAS thread: the process limit counts threads, and grading runs in parallel
        "OPENBLAS_NUM_THREADS": "1",
        "OMP_NUM_THREADS": "1",
        "MKL_NUM_THREADS": "1",
        # malloc reserves an arena per thread (64 MB of address space each): hold them to
        # two so the address-space limit (containment.Limits) is spent on the student's data
        "MALLOC_ARENA_MAX": "2",
        "PYTHONDONTWRITEBYTECODE": "1",
    }
    python = sys.executable or shutil.which("python3")
    try:
        process = subprocess.Popen(
            [python, "-m", "labs.exercises.runner", str(write_end)],
            stdin=subprocess.PIPE,
            stdout=output,
            stderr=output,
            pass_fds=(write_end,),
            start_new_session=True,
            cwd=directory,
            env=environment,
        )
    finally:
        os.close(write_end)
    return process, read_end


def evaluate_submission(
    tasks: tuple[Task, ...],
    cells: list[Any],
    *,
    filename: str,
    notebook: bool = False,
    time_limit: float = TIME_LIMIT,
    on_task: Callable[[int], None] | None = None,
    hide: tuple[str, ...] = (),
) -> list[dict[str, Any]]:
    """Run the submission's ``cells`` once in a contained child and call each task's
    function at its points; one outcome per task ({"status": "ok", "values"} or an error).

    The student's code (loading the file and every task) gets one deadline,
    ``time_limit`` seconds per task, counted from the moment the child is ready; each task
    also gets at most ``time_limit`` of it. A task that runs over, a child that dies or a
    malformed reply fails that task; the tasks after it are answered by a fresh child with
    what is left of the deadline. The folders ``hide`` (where the submissions are) are
    covered over in the child where the OS allows it (Linux as root).
    """
    outcomes: list[dict[str, Any] | None] = [None] * len(tasks)
    budget = time_limit * len(tasks)
    pending = list(range(len(tasks)))
    while pending:
        if budget <= 0:
            for index in pending:
                outcomes[index] = _error(
                    "timeout",
                    f"no time left: loading the file and the tasks before this one used the "
                    f"whole limit ({time_limit:g} s per task, {len(tasks)} tasks)",
                )
                if on_task:
                    on_task(index)
            break
        answered, used = _run_child(
            tasks, pending, cells, filename, notebook, time_limit, budget, hide
        )
        budget -= used
        for index, outcome in answered.items():
            outcomes[index] = outcome
            if on_task:
                on_task(index)
        pending = [i for i in pending if i not in answered]
    return [o if o is not None else _error("crash", "not evaluated") for o in outcomes]


def _run_child(
    tasks: tuple[Task, ...],
    indices: list[int],
    cells: list[Any],
    filename: str,
    notebook: bool,
    time_limit: float,
    budget: float,
    hide: tuple[str, ...],
) -> tuple[dict[int, dict[str, Any]], float]:
    """One child for the tasks ``indices``: their outcomes (at least the first one's) and
    the seconds of student time used."""
    import secrets
    import shutil
    import tempfile
    import time

    from labs.exercises import containment

    token = secrets.token_hex(16)
    request = {
        "token": token,
        "filename": filename,
        "notebook": notebook,
        "cells": [[c.label, c.first_line, c.source] for c in cells],
        "tasks": [
            {
                "function": tasks[i].function,
                "points": list(tasks[i].points)
                + [dict(p) for p in (tasks[i].simulation.points if tasks[i].simulation else ())],
            }
            for i in indices
        ],
    }
    uid = containment.UIDS.take()
    directory = containment.private_directory(uid)
    request["containment"] = containment.child_settings(
        directory, uid, cpu_seconds=math.ceil(STARTUP_LIMIT + budget), hide=list(hide)
    )
    # the student's prints and tracebacks: to a file, read only for a dead child's last words
    output = tempfile.TemporaryFile()
    answered: dict[int, dict[str, Any]] = {}
    process, read_end = _start_child(uid, directory, output)
    channel = _Channel(read_end)

    def last_words() -> str:
        output.seek(0, os.SEEK_END)
        size = output.tell()
        output.seek(max(0, size - 4000))
        text = output.read().decode("utf-8", "replace").strip().splitlines()
        return text[-1][:200] if text else "no output"

    def failed(kind: str, message: str) -> None:
        answered[indices[len(answered)]] = _error(kind, message)

    def every(kind: str, message: str) -> None:
        for index in indices:
            answered[index] = _error(kind, message)

    try:
        try:
            process.stdin.write(json.dumps(request).encode())
            process.stdin.close()
        except BrokenPipeError:
            pass
        ready = _reply(channel, time.monotonic() + STARTUP_LIMIT, token)
        if ready is None or ready.get("status") != "ready":
            every("crash", f"the checker's child process did not start ({last_words()})")
            return answered, 0.0
        start = time.monotonic()
        deadline = start + budget
        loaded = _reply(channel, deadline, token)
        if loaded is None or loaded.get("status") != "loaded":
            if time.monotonic() >= deadline:
                every(
                    "timeout",
                    f"the file did not finish loading within the time limit ({time_limit:g} s "
                    f"per task x {len(tasks)} tasks, loading included: an endless loop at "
                    "the top level?)",
                )
            else:
                every("crash", _died("while loading the file", channel, last_words()))
            return answered, time.monotonic() - start
        errors = [str(e) for e in loaded.get("errors", [])][:5]
        for position, index in enumerate(indices):
            task_start = time.monotonic()
            task_deadline = min(deadline, task_start + time_limit)
            reply = _reply(channel, task_deadline, token)
            function = tasks[index].function
            if reply is None:
                if time.monotonic() >= task_deadline:
                    limit = "the time limit" if task_deadline < deadline else "the whole limit"
                    failed(
                        "timeout",
                        f"{function}() ran past {limit} of {task_deadline - task_start:.3g} s "
                        "(an endless loop, or a sleep?)",
                    )
                else:
                    failed("crash", _died(f"in {function}()", channel, last_words()))
                break
            if reply.get("task") != position or reply.get("status") not in ("ok", "error"):
                failed(
                    "reply",
                    f"the checker got a malformed reply for {function}() (did the code write "
                    "to the checker's pipe?)",
                )
                break
            outcome = {k: v for k, v in reply.items() if k not in ("token", "task")}
            if outcome.get("kind") == "missing" and errors:
                outcome["message"] = f"the file does not run: {errors[0]}"
            elif errors:
                outcome["load_errors"] = errors
            answered[index] = _checked_outcome(outcome, function)
        return answered, time.monotonic() - start
    finally:
        containment.kill_everything(process, uid)
        containment.UIDS.give_back(uid)
        channel.close()
        output.close()
        shutil.rmtree(directory, ignore_errors=True)


def _died(when: str, channel: _Channel, words: str) -> str:
    if channel.received > MAX_REPLY_BYTES:
        return f"the student process wrote more than {MAX_REPLY_BYTES >> 20} MB to the checker"
    return f"the student process died {when} ({words})"


def _checked_outcome(outcome: dict[str, Any], function: str) -> dict[str, Any]:
    """A reply's outcome with the shape the grader relies on, or an error saying why not."""
    if outcome.get("status") == "ok":
        if not isinstance(outcome.get("values"), list):
            return _error("reply", f"the checker got a malformed reply for {function}()")
        return outcome
    return {
        "status": "error",
        "kind": str(outcome.get("kind", "raised")),
        "message": str(outcome.get("message", "the task could not be evaluated"))[:1000],
    }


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
    expected = list(task.points) + list(task.simulation.points if task.simulation else ())
    if len(raw) != len(expected):
        return None, f"the checker got {len(raw)} values for {len(expected)} points"
    for point, value in zip(expected, raw, strict=True):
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

    def converted(angle: str) -> Callable[..., Any]:
        # a closure, not a default argument: a task's argument may itself be called "angle"
        def in_degrees(**point: float) -> Any:
            return ref(**{**point, angle: math.radians(point[angle])})

        return in_degrees

    for angle in task.angles:
        found.append(
            Hypothesis(
                f"degrees ({angle})",
                converted(angle),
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
        if outcome.get("kind") == "raised":
            report.hint = task.failure_hint
        return report
    shaped, problem = _values(task, outcome["values"])
    if shaped is None:
        report.message = problem
        if "returned NaN" in problem:
            report.hint = task.failure_hint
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
            simulated, tolerance = _simulated(task, point)
            error = relative_difference((values[0],), (simulated,))
            report.simulation.append(
                {
                    "point": dict(point),
                    "student": values[0],
                    "simulated": simulated,
                    "relative_error": _finite(error),
                    "tolerance": tolerance,
                    "passed": error <= tolerance,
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
    if math.isfinite(errors[worst]):
        report.message = (
            f"off by {100 * errors[worst]:.3g} % at {where} (tolerance {100 * task.tolerance:g} %)"
        )
    else:
        got = ", ".join(f"{v:g}" for v in student[worst])
        report.message = (
            f"returned {got} at {where}, where the answer is "
            f"{', '.join(f'{v:g}' for v in _reference(task, points[worst]))}"
        )
    for hypothesis in (*task.hypotheses, *_generic_hypotheses(task)):
        if _matches(task, hypothesis, points, student):
            reference = _reference(task, points[worst])[0]
            signed = student[worst][0] / reference - 1 if reference else math.inf
            report.hint = hypothesis.hint.format(
                worst=f"{100 * abs(signed):.0f} % {'short' if signed < 0 else 'long'}", where=where
            )
            break
    else:
        report.hint = _partial_hint(task, points, errors)
    return report


#: (simulated value, the check's tolerance) by (task function, point): a simulation is
#: deterministic, so a class graded in one process runs each lab once, not once per student
#: (forgotten when a closed form is replaced: a lab's start and tolerance may use them)
_SIMULATED: dict[tuple[int, tuple[tuple[str, float], ...]], tuple[float, float]] = {}
analytic.forget_on_change(_SIMULATED.clear)


def _simulated(task: Task, point: Mapping[str, float]) -> tuple[float, float]:
    key = (id(task.simulation), tuple(sorted(point.items())))
    if key not in _SIMULATED:
        value, tolerance = task.simulation.measured(point)
        _SIMULATED[key] = (float(value), float(tolerance))
    return _SIMULATED[key]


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
    exercise: Exercise,
    path: str | os.PathLike,
    *,
    time_limit: float = TIME_LIMIT,
    on_task: Callable[[Task], None] | None = None,
    hide: tuple[str | os.PathLike, ...] | None = None,
) -> list[TaskReport]:
    """Grade the functions defined in the student's file ``path`` (.py or .ipynb), run once
    in a contained child process (see :func:`evaluate_submission`). The student's code
    cannot see the folders ``hide`` (by default the file's own folder; a class's folder
    when grading a class) where the OS allows it."""
    from labs.exercises import submission

    path = Path(path)
    cells = submission.read(path)
    outcomes = evaluate_submission(
        exercise.tasks,
        cells,
        filename=path.name,
        notebook=path.suffix == ".ipynb",
        time_limit=time_limit,
        on_task=(lambda i: on_task(exercise.tasks[i])) if on_task else None,
        hide=tuple(str(h) for h in (hide if hide is not None else (path.resolve().parent,))),
    )
    return [grade_task(t, o) for t, o in zip(exercise.tasks, outcomes, strict=True)]


def check_namespace(exercise: Exercise, namespace: Mapping[str, Any]) -> list[TaskReport]:
    """Grade the functions in a namespace (a notebook's ``globals()``), in process."""
    return grade(exercise, _namespace_evaluator(namespace))
