"""README.md's sample outputs are what the commands print (only timings may differ).

The samples are written by tools/readme_samples.py; after a change that alters an output,
run ``PYTHONPATH=. python tools/readme_samples.py`` and review the diff.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def _tool():
    spec = importlib.util.spec_from_file_location(
        "readme_samples", ROOT / "tools/readme_samples.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


TOOL = _tool()
SAMPLES = TOOL.samples((ROOT / "README.md").read_text())


def test_readme_has_samples():
    commands = [command for command, _ in SAMPLES]
    assert "dynlab run simple_pendulum --set amplitude=2.5" in commands
    assert len(commands) >= 3


@pytest.mark.parametrize("command,written", SAMPLES, ids=[c for c, _ in SAMPLES])
def test_sample_output_is_what_the_command_prints(command, written):
    printed = TOOL.run(command)
    assert TOOL.without_timings(printed) == TOOL.without_timings(written), (
        f"README.md's sample of {command!r} is out of date: "
        "run `PYTHONPATH=. python tools/readme_samples.py`"
    )


def test_only_timings_are_forgiven():
    line = "12/12 quantities within tolerance, 4/4 convergence orders as expected, 3.2 s"
    assert TOOL.without_timings(line) == TOOL.without_timings(line.replace("3.2 s", "41.7 s"))
    assert TOOL.without_timings(line) != TOOL.without_timings(line.replace("12/12", "11/12"))
    table = "period        s     3.295931184  3.295932087  2.7e-07"
    assert TOOL.without_timings(table) != TOOL.without_timings(table.replace("184", "185"))


def test_the_slowest_line_is_forgiven_and_only_it():
    summary = "3/3 graded quantities within tolerance, 1/1 convergence orders as expected, 0.2 s"
    slowest = "slowest: simple_pendulum 0.1 s, kepler 0.4 s,\n  fall 0.1 s"
    other = slowest.replace("0.1 s, kepler 0.4", "0.3 s, escape 0.2")
    assert TOOL.without_timings(f"{summary}\n{slowest}\n") == TOOL.without_timings(
        f"{summary}\n{other}\n"
    )
    assert TOOL.without_timings(f"{slowest}\nperiod 1.0\n") != TOOL.without_timings(
        f"{slowest}\nperiod 1.1\n"
    )
