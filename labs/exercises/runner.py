"""The child process that runs a student's submission once and answers every task of it.

Started by the checker as ``python -m labs.exercises.runner FD`` in a session of its own,
with stdout and stderr going to a file (what the student prints goes there, never into a
reply). Reads one JSON request on stdin::

    {"token", "filename", "cells": [[label, first_line, source], ...],
     "tasks": [{"function", "points"}, ...], "containment": {...}}

then, on the dedicated pipe FD, writes one JSON line per step, each carrying the token:

- ``{"status": "ready"}`` once containment is in place and the common modules (numpy,
  scipy) are imported: nothing of the student's has run yet, and the parent's deadline for
  the student's code counts from here;
- ``{"status": "loaded", "errors": [...]}`` once every cell has run (a cell that raises is
  reported and the next cells still run, as "Run all" would in a notebook that skips
  errors);
- ``{"status": "ok", "task": i, "values": [...]}`` or ``{"status": "error", "task": i,
  "kind", "message"}`` for each task in turn.

Numbers go as JSON numbers with inf and nan written ``Infinity``/``NaN`` (Python's json
reads them back). The parent enforces the time limit by killing the process group, and
treats a missing, late or malformed line as that task's failure.
"""

from __future__ import annotations

import inspect
import json
import os
import sys
import traceback
from typing import Any

#: the variable a notebook's ``labs.exercises.check()`` reads to know it runs in the checker
CHECKER_ENVIRONMENT = "DYNLAB_CHECKER"


def _plain(value: Any) -> Any:
    """The value as JSON-able data: numbers (inf and NaN kept), sequences, or a repr."""
    try:
        import numpy as np

        if isinstance(value, np.ndarray):
            value = value.tolist()
        elif isinstance(value, np.generic):
            value = value.item()
    except ImportError:
        pass
    if isinstance(value, bool):
        return {"repr": repr(value)}
    if isinstance(value, (int, float)):
        try:
            return float(value)
        except OverflowError:
            return {"repr": repr(value)[:200]}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value[:100]]
    try:
        return {"repr": repr(value)[:200]}
    except Exception:
        return {"repr": f"<{type(value).__name__}>"}


class Where:
    """Turns a line of the compiled cell into the student's place: "line 12" in a script,
    "cell 4, line 2" in a notebook."""

    def __init__(self, filename: str, notebook: bool) -> None:
        self.filename = filename
        self.notebook = notebook
        self.cells: dict[str, tuple[str, int]] = {}

    def code_name(self, index: int, label: str, first_line: int) -> str:
        name = f"<{self.filename} {label or 'file'} #{index}>"
        self.cells[name] = (label, first_line)
        return name

    def of(self, error: BaseException) -> str:
        frames = [f for f in traceback.extract_tb(error.__traceback__) if f.filename in self.cells]
        if isinstance(error, SyntaxError) and error.filename in self.cells:
            return self._place(error.filename, error.lineno or 1)
        if not frames:
            return ""
        return self._place(frames[-1].filename, frames[-1].lineno or 1)

    def _place(self, name: str, line: int) -> str:
        label, first_line = self.cells[name]
        if self.notebook:
            return f" ({label}, line {line})"
        return f" (line {first_line + line - 1})"

    def describe(self, error: BaseException) -> str:
        try:
            text = str(error)
        except Exception:
            text = "<unprintable>"
        return f"{type(error).__name__}: {text[:300]}{self.of(error)}"


def _load(request: dict, where: Where) -> tuple[dict[str, Any], list[str]]:
    namespace: dict[str, Any] = {"__name__": "student", "__builtins__": __builtins__}
    errors = []
    for index, (label, first_line, source) in enumerate(request["cells"]):
        name = where.code_name(index, label, first_line)
        try:
            code = compile(source, name, "exec")
            exec(code, namespace)
        except BaseException as error:
            if isinstance(error, SystemExit):
                errors.append(f"the file called exit(){where.of(error)}")
                break
            errors.append(where.describe(error))
    return namespace, errors


def _answer(index: int, task: dict, namespace: dict[str, Any], where: Where) -> dict:
    name, points = task["function"], task["points"]
    function = namespace.get(name)
    if not callable(function):
        return {
            "status": "error",
            "task": index,
            "kind": "missing",
            "message": f"the file defines no function {name}()",
        }
    try:
        parameters = list(inspect.signature(function).parameters)
    except (TypeError, ValueError):
        parameters = []
    values = []
    for point in points:
        try:
            values.append(_plain(function(**point)))
        except TypeError as error:
            kind, message = "raised", f"raised {where.describe(error)} at {point}"
            if "argument" in str(error):
                kind = "signature"
                message = f"{name}({', '.join(parameters)}) takes the wrong arguments: {error}"
            return {"status": "error", "task": index, "kind": kind, "message": message}
        except BaseException as error:
            return {
                "status": "error",
                "task": index,
                "kind": "raised",
                "message": f"raised {where.describe(error)} at {point}",
            }
    return {"status": "ok", "task": index, "values": values}


def main() -> None:
    channel = os.fdopen(int(sys.argv[1]), "w", buffering=1)
    request = json.loads(sys.stdin.read())
    token = request["token"]

    def send(reply: dict) -> None:
        channel.write(json.dumps({**reply, "token": token}) + "\n")
        channel.flush()

    from labs.exercises import containment

    achieved = containment.enter(request["containment"])
    # the common imports are the grader's cost, not the student's time
    import math  # noqa: F401

    import numpy  # noqa: F401
    import scipy.integrate  # noqa: F401
    import scipy.optimize  # noqa: F401
    import scipy.special  # noqa: F401

    os.environ[CHECKER_ENVIRONMENT] = "1"
    sys.stdin = open(os.devnull)  # the student's input() reads nothing
    send({"status": "ready", "containment": achieved})
    where = Where(request["filename"], request.get("notebook", False))
    namespace, errors = _load(request, where)
    send({"status": "loaded", "errors": errors})
    for index, task in enumerate(request["tasks"]):
        send(_answer(index, task, namespace, where))
    channel.close()
    os._exit(0)  # no atexit handler or thread of the student's runs after the replies


if __name__ == "__main__":
    main()
