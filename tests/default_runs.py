"""Every system's validation at its defaults, made once per test session and shared.

Several registry-wide files read the same default run of every system (its quantities,
its trajectories) and its convergence study: tests/test_tolerance_ratio.py,
tests/test_registry.py, tests/test_independence.py (the trajectories it measures twice),
tests/test_view_teaching.py (the run it records). Each made its own, so a default run was
simulated five times a suite. Here :func:`compare.validate` runs once per system and the
result is pickled into a folder that both pytest-xdist workers share (the session's base
temporary folder's parent, where xdist puts each worker's own); a worker that finds the
file loads it, one that finds another worker making it waits for it (a lock per system).
Every caller gets its own copy (unpickled afresh), so no test can change what another
reads. A validation's run is the default run, number for number (tests/test_registry.py:
``test_runs_without_warnings_and_reruns_identically`` compares it with a fresh
``compare.run``).
"""

from __future__ import annotations

import contextlib
import os
import pickle
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from labs.engine import compare

try:  # a lock per system across the workers (POSIX); without it each worker makes its own
    import fcntl
except ImportError:  # pragma: no cover - Windows
    fcntl = None


class DefaultValidations:
    """``validations(name)``: the system's :class:`compare.ValidationResult` at its
    defaults; ``validations.every(names)``: all of them, made cooperatively."""

    def __init__(self, registry: Any, folder: Path) -> None:
        self._registry = registry
        self._folder = folder
        folder.mkdir(parents=True, exist_ok=True)

    def __call__(self, name: str) -> compare.ValidationResult:
        with self._locked(name, wait=True):
            return self._load_or_make(name)

    def every(self, names: list[str]) -> dict[str, compare.ValidationResult]:
        """Each system's validation, in ``names``' order. Systems another worker is making
        now are left for last (this worker makes or loads the others meanwhile)."""
        found: dict[str, compare.ValidationResult] = {}
        busy = []
        for name in names:
            with self._locked(name, wait=False) as held:
                if held:
                    found[name] = self._load_or_make(name)
                else:
                    busy.append(name)
        for name in busy:
            found[name] = self(name)
        return {name: found[name] for name in names}

    def _path(self, name: str) -> Path:
        return self._folder / f"{name}.pickle"

    def _load_or_make(self, name: str) -> compare.ValidationResult:
        path = self._path(name)
        if path.exists():
            return pickle.loads(path.read_bytes())
        validation = compare.validate(self._registry.get(name))
        partial = path.with_suffix(f".{os.getpid()}.partial")
        partial.write_bytes(pickle.dumps(validation, protocol=pickle.HIGHEST_PROTOCOL))
        os.replace(partial, path)  # whole or absent: a reader never sees half a file
        return pickle.loads(path.read_bytes())  # the caller's own copy, as a loader's

    @contextlib.contextmanager
    def _locked(self, name: str, *, wait: bool) -> Iterator[bool]:
        """Hold the system's lock for the block (yields True), or yield False at once if
        ``wait`` is False and another process holds it."""
        if fcntl is None:
            yield True
            return
        with open(self._folder / f"{name}.lock", "a") as lock:
            try:
                fcntl.flock(lock, fcntl.LOCK_EX | (0 if wait else fcntl.LOCK_NB))
            except BlockingIOError:
                yield False
                return
            try:
                yield True
            finally:
                fcntl.flock(lock, fcntl.LOCK_UN)
