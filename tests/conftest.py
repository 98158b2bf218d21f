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


@pytest.fixture(scope="session")
def default_validations(registry, tmp_path_factory):
    """Each system's ``compare.validate`` at its defaults, made once for the whole run
    (tests/default_runs.py): under pytest-xdist the folder is the one both workers share."""
    from default_runs import DefaultValidations

    base = tmp_path_factory.getbasetemp()
    shared = base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base
    return DefaultValidations(registry, shared / "default-validations")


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


#: words in a skip's reason that mark a browser test (tests/test_view.py and the others skip
#: with "no /usr/bin/chromium", or when ``playwright`` cannot be imported)
BROWSER_SKIP_WORDS = ("chromium", "playwright")


def browser_skips(skipped: list) -> int:
    """How many of pytest's ``skipped`` reports are browser tests that did not run."""
    count = 0
    for report in skipped:
        reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
        if any(word in reason.lower() for word in BROWSER_SKIP_WORDS):
            count += 1
    return count


def pytest_terminal_summary(terminalreporter) -> None:
    """Say loudly, at the end of the run, that the browser tests were skipped and why: a
    machine without Debian's chromium (or without playwright) otherwise passes quietly."""
    count = browser_skips(terminalreporter.stats.get("skipped", []))
    if count:
        terminalreporter.write_sep("=", "browser tests skipped", yellow=True, bold=True)
        terminalreporter.write_line(
            f"{count} browser test(s) or module(s) did not run: they need Debian's chromium at "
            "/usr/bin/chromium (`apt-get install chromium`) and the test extras' playwright "
            "(`pip install '.[test]'`); .ci/run installs both.",
            yellow=True,
        )


#: modules whose module-scoped fixtures simulate (validations, every system's default run,
#: the bicycle's eigenvalue ladder): under `pytest -n 2 --dist loadgroup` (the README's test
#: command) each runs on one worker, so those fixtures are built once, not once a worker;
#: every other test is handed to whichever worker is free
ONE_WORKER_MODULES = (
    "test_report.py",
    "test_tolerance_ratio.py",
    "test_view.py",
    "test_bicycle.py",
)


#: modules whose tests cost the most CPU time in all (measured with ``--durations``; the
#: dearest first), handed out first so that the last tests either worker takes are short
#: ones and the two finish together (longest first). xdist's ``loadgroup`` hands out the
#: groups of :data:`ONE_WORKER_MODULES` before any single test (it orders its units by
#: their number of tests), then single tests in the order collected here
DEAREST_MODULES = (
    "test_view_teaching.py",  # one browser page a system: 40-130 s each at load ~35
    "test_exercises.py",  # a Jupyter kernel and a worksheet's runs each: 5 s of CPU
    "test_registry.py",  # a default run again and the validations (shared)
    "test_ranges.py",  # a seeded random point a system
    "test_independence.py",
)


def _module(item) -> str:
    return item.nodeid.split("::", 1)[0].rsplit("/", 1)[-1]


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(items) -> None:
    """Group the tests of :data:`ONE_WORKER_MODULES` by module for pytest-xdist (before its
    own hook reads the groups), and put the modules of :data:`DEAREST_MODULES` first, in
    that order (the others, and the tests inside every module, keep their order)."""
    rank = {module: k for k, module in enumerate(DEAREST_MODULES)}
    items.sort(key=lambda item: rank.get(_module(item), len(rank)))
    for item in items:
        module = _module(item)
        if module in ONE_WORKER_MODULES:
            item.add_marker(pytest.mark.xdist_group(module.removesuffix(".py")))
