"""README.md's sample outputs are what the commands print (only timings may differ).

The samples are written by tools/readme_samples.py; after a change that alters an output,
run ``PYTHONPATH=. python tools/readme_samples.py`` and review the diff.
"""

from __future__ import annotations

import importlib.util
import re
import shlex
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


def _shown_commands(text: str) -> list[str]:
    """Every concrete ``dynlab`` command in the README's code blocks: a line (after a
    backslash's continuation) that starts with ``dynlab`` or calls ``.venv/bin/dynlab``,
    without its ``#`` comment; a synopsis with a placeholder (``SYSTEM``, ``DIR``) is not
    a command."""
    commands, block, pending = [], False, ""
    for raw in text.splitlines():
        line = raw.strip()
        if line.startswith("```"):
            block, pending = not block, ""
            continue
        if not block:
            continue
        line = pending + line
        if line.endswith("\\"):
            pending = line[:-1].rstrip() + " "
            continue
        pending = ""
        for part in re.split(r"&&|\|\||;", line):  # each command of a shell list
            part = part.split(" #")[0].strip().removeprefix(".venv/bin/")
            if (part == "dynlab" or part.startswith("dynlab ")) and not re.search(
                r"\b[A-Z]{3,}\b", part
            ):
                commands.append(part)
    return commands


COMMANDS = _shown_commands((ROOT / "README.md").read_text())


def test_the_readme_shows_commands():
    assert "dynlab validate --report report" in COMMANDS  # after `&&`, .venv/bin/ dropped
    # a backslash's continuation joined
    assert any(c.startswith("dynlab check pendulum /autograder/submission --") for c in COMMANDS)
    assert len(COMMANDS) >= 15


@pytest.mark.parametrize("command", COMMANDS)
def test_every_command_the_readme_shows_is_valid(command, registry):
    """Each command parses as the tool parses it, and names what exists: the system,
    every parameter it sets or varies (within its range), the exercise, the family. The
    commands themselves run elsewhere (the samples above, tests/test_cli.py): this catches
    a renamed system, option or parameter in the README's text."""
    import labs.exercises as exercises
    from labs.cli import _parse_sets, _parse_vary, build_parser

    args = build_parser().parse_args(shlex.split(command)[1:])
    if getattr(args, "system", None):
        system = registry.get(args.system)
        values = _parse_sets(getattr(args, "set", None))
        if getattr(args, "vary", None):
            name, points = _parse_vary(args.vary)
            for value in (points[0], points[-1]):
                system.params({**values, name: value})
        system.params(values)
    if getattr(args, "exercise", None):
        exercises.get(args.exercise)
    for family in getattr(args, "family", None) or ():
        assert family in {type(s).__module__.split(".")[1] for s in registry}, family
