"""Rewrite the sample outputs in README.md from real runs of the commands they show.

A sample is marked in README.md as::

    <!-- sample: dynlab run simple_pendulum --set amplitude=2.5 -->
    ```text
    ...what the command printed...
    ```

This script runs each marked command (``dynlab`` is ``python -m labs.cli`` from this
checkout, 80 columns wide, as when the output is not a terminal) and writes its stdout
into the block below the marker. tests/test_readme.py runs the same commands and compares,
allowing only the timings (:data:`TIMINGS`) to differ. Run it after a change that alters
an output::

    PYTHONPATH=. python tools/readme_samples.py
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"

#: a marker comment, then a fenced block: the command and the output
SAMPLE = re.compile(
    r"(?P<marker><!-- sample: (?P<command>[^\n]*?) -->\n```text\n)(?P<output>.*?)(?P<end>```)",
    re.S,
)
#: wall-clock figures in outputs: the only text a sample may differ by (validate's
#: "slowest" line is all timings: which systems it names depends on them)
TIMINGS = (
    re.compile(r"(?<=convergence orders as expected, )\d+(\.\d+)? s"),
    re.compile(r"(?m)(?<=^slowest: ).*(\n  .*)*$"),
)


def samples(text: str) -> list[tuple[str, str]]:
    """(command, output as written) of every marked sample in ``text``."""
    return [(m["command"], m["output"]) for m in SAMPLE.finditer(text)]


def run(command: str) -> str:
    """The stdout of ``command`` (which starts with ``dynlab``) as a user sees it when it is
    not a terminal: 80 columns. Non-zero exit codes are outputs too (a failing quantity)."""
    words = shlex.split(command)
    if not words or words[0] != "dynlab":
        raise ValueError(f"a sample's command starts with dynlab: {command!r}")
    completed = subprocess.run(
        [sys.executable, "-m", "labs.cli", *words[1:]],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env={**os.environ, "PYTHONPATH": str(ROOT), "COLUMNS": "80"},
        timeout=600,
    )
    if completed.returncode not in (0, 1):
        raise RuntimeError(f"{command!r} exited {completed.returncode}: {completed.stderr}")
    return completed.stdout


def without_timings(output: str) -> str:
    for pattern in TIMINGS:
        output = pattern.sub("<time> s", output)
    return output


def rewrite(text: str) -> str:
    """``text`` with every sample's output replaced by a fresh run of its command."""
    return SAMPLE.sub(lambda m: m["marker"] + run(m["command"]) + m["end"], text)


def main() -> int:
    text = README.read_text()
    found = samples(text)
    if not found:
        sys.stderr.write("no marked samples in README.md\n")
        return 2
    README.write_text(rewrite(text))
    for command, _ in found:
        print(f"rewrote: {command}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
