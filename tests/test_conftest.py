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
