"""Shared fixtures: the registry, and running the `dynlab` tool as a user would."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

os.environ.setdefault("MUJOCO_GL", "disable")


@pytest.fixture(scope="session")
def registry():
    from labs.catalog import registry as load

    return load()


class ToolResult:
    def __init__(self, completed: subprocess.CompletedProcess) -> None:
        self.code = completed.returncode
        self.stdout = completed.stdout
        self.stderr = completed.stderr

    def json(self):
        return json.loads(self.stdout)


@pytest.fixture(scope="session")
def dynlab():
    """Run `dynlab ARGS...` in a subprocess (the installed tool's module), from /tmp."""

    def call(*args: str, timeout: float = 300) -> ToolResult:
        completed = subprocess.run(
            [sys.executable, "-m", "labs.cli", *args],
            capture_output=True,
            text=True,
            timeout=timeout,
            cwd="/tmp" if os.path.isdir("/tmp") else None,
            env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
        )
        return ToolResult(completed)

    return call
