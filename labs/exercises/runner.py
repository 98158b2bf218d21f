"""The child process that runs a student's file and calls one function at given points.

Reads {"file", "function", "points"} as JSON on stdin and writes one JSON line on stdout:
{"status": "ok", "values": [...]} or {"status": "error", "kind": ..., "message": ...}.
A line {"status": "loaded"} comes first, once the file has run: the parent's time limit
counts from there, so the interpreter's start and the student's imports (scipy takes a
second on a loaded machine) are not charged to the task. The parent enforces the limit by
killing this process, so an endless loop or a crash costs one task, never the grade.
"""

from __future__ import annotations

import contextlib
import inspect
import io
import json
import math
import runpy
import sys
import traceback
from typing import Any


def _plain(value: Any) -> Any:
    """The value as JSON-able data: numbers (NaN kept), sequences, or a repr."""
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
        return float(value)
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return {"repr": repr(value)[:200]}


def _last_frame(error: BaseException, path: str) -> str:
    frames = [f for f in traceback.extract_tb(error.__traceback__) if f.filename == path]
    where = f" (line {frames[-1].lineno})" if frames else ""
    return f"{type(error).__name__}: {error}{where}"


def main() -> None:
    request = json.loads(sys.stdin.read())
    path, name, points = request["file"], request["function"], request["points"]
    out = sys.stdout
    sink = io.StringIO()  # what the student prints does not corrupt the reply
    try:
        with contextlib.redirect_stdout(sink):
            namespace = runpy.run_path(path, run_name="student")
    except BaseException as error:
        reply = {
            "status": "error",
            "kind": "load",
            "message": f"the file does not run: {_last_frame(error, path)}",
        }
        out.write(json.dumps(reply) + "\n")
        return
    out.write(json.dumps({"status": "loaded"}) + "\n")
    out.flush()
    function = namespace.get(name)
    if not callable(function):
        reply = {
            "status": "error",
            "kind": "missing",
            "message": f"the file defines no function {name}()",
        }
        out.write(json.dumps(reply) + "\n")
        return
    try:
        parameters = list(inspect.signature(function).parameters)
    except (TypeError, ValueError):
        parameters = []
    values = []
    for point in points:
        try:
            with contextlib.redirect_stdout(sink):
                values.append(_plain(function(**point)))
        except TypeError as error:
            if "argument" in str(error):
                reply = {
                    "status": "error",
                    "kind": "signature",
                    "message": f"{name}({', '.join(parameters)}) takes the wrong "
                    f"arguments: {error}",
                }
            else:
                reply = {
                    "status": "error",
                    "kind": "raised",
                    "message": f"raised {_last_frame(error, path)} at {point}",
                }
            out.write(json.dumps(reply) + "\n")
            return
        except BaseException as error:
            reply = {
                "status": "error",
                "kind": "raised",
                "message": f"raised {_last_frame(error, path)} at {point}",
            }
            out.write(json.dumps(reply) + "\n")
            return
    reply = {
        "status": "ok",
        "values": values,
        "nan": [isinstance(v, float) and math.isnan(v) for v in values],
    }
    out.write(json.dumps(reply) + "\n")


if __name__ == "__main__":
    main()
