"""The test suite's own behaviour: a run without a browser says so in its summary."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).parent


def test_skipped_browser_tests_are_named_in_the_summary(tmp_path):
    shutil.copy(HERE / "conftest.py", tmp_path / "conftest.py")
    (tmp_path / "test_page.py").write_text(
        "import pytest\n"
        "pytestmark = pytest.mark.skipif(True, reason='no /usr/bin/chromium')\n"
        "def test_one():\n    pass\n"
        "def test_two():\n    pass\n"
    )
    (tmp_path / "test_other.py").write_text(
        "import pytest\n"
        "def test_plain():\n    pass\n"
        "@pytest.mark.skip(reason='not a browser matter')\n"
        "def test_skipped():\n    pass\n"
    )
    completed = subprocess.run(
        [sys.executable, "-m", "pytest", "-p", "no:cacheprovider", str(tmp_path)],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
        timeout=120,
    )
    assert completed.returncode == 0, completed.stdout
    assert "browser tests skipped" in completed.stdout
    assert "2 browser test(s) or module(s) did not run" in completed.stdout
    assert "apt-get install chromium" in completed.stdout


def test_a_run_with_nothing_skipped_says_nothing_of_browsers(tmp_path):
    shutil.copy(HERE / "conftest.py", tmp_path / "conftest.py")
    (tmp_path / "test_plain.py").write_text("def test_plain():\n    pass\n")
    completed = subprocess.run(
        [sys.executable, "-m", "pytest", "-p", "no:cacheprovider", str(tmp_path)],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
        timeout=120,
    )
    assert completed.returncode == 0, completed.stdout
    assert "browser tests skipped" not in completed.stdout


def test_the_scheduling_lists_name_test_files_that_exist():
    """A renamed file would silently drop out of its group or of the dearest-first order."""
    import conftest

    for module in conftest.ONE_WORKER_MODULES + conftest.DEAREST_MODULES:
        assert (HERE / module).is_file(), module


def _document(validation) -> str:
    import json

    return json.dumps(validation.to_json(), sort_keys=True)


def test_a_default_validation_is_made_once_and_each_caller_gets_its_own(registry, tmp_path):
    """The shared default validations (tests/default_runs.py): the first call makes the
    system's validation and writes it; a second reader (another worker) loads the same
    numbers and trajectories, in an object of its own."""
    import numpy as np
    from default_runs import DefaultValidations

    from labs.engine import compare

    first = DefaultValidations(registry, tmp_path)("simple_pendulum")
    assert (tmp_path / "simple_pendulum.pickle").is_file()
    second = DefaultValidations(registry, tmp_path)("simple_pendulum")
    assert second is not first and second.run is not first.run
    fresh = compare.validate(registry.get("simple_pendulum"))
    assert _document(first) == _document(second) == _document(fresh)
    np.testing.assert_array_equal(second.run.trajectories[0].qpos, fresh.run.trajectories[0].qpos)


def test_every_default_validation_leaves_the_ones_another_worker_makes_for_last(registry, tmp_path):
    """While another process holds a system's lock, ``every`` makes the others first, then
    waits for that one and loads what the other wrote."""
    import fcntl
    import threading
    import time

    from default_runs import DefaultValidations

    shared = DefaultValidations(registry, tmp_path)
    names = ["simple_pendulum", "physical_pendulum"]
    found = {}
    with open(tmp_path / "simple_pendulum.lock", "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # "another worker" is making simple_pendulum
        waiting = threading.Thread(target=lambda: found.update(shared.every(names)))
        waiting.start()
        deadline = time.monotonic() + 300
        while not (tmp_path / "physical_pendulum.pickle").exists():
            assert time.monotonic() < deadline and waiting.is_alive()
            time.sleep(0.05)
        assert waiting.is_alive() and not found  # made the free one, waits for the other
        made = DefaultValidations(registry, tmp_path)._load_or_make("simple_pendulum")
        fcntl.flock(lock, fcntl.LOCK_UN)
    waiting.join(300)
    assert list(found) == names
    assert _document(found["simple_pendulum"]) == _document(made)
