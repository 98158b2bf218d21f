"""`dynlab`: the command-line tool. Arguments in, formatted results out; no physics.

Exit codes (:data:`labs.engine.errors.EXIT_CODES`, also in every ``--help``): 0 success; 1 a
graded quantity outside its tolerance (run, validate); 2 bad input (the message names it and
what is valid); 3 MuJoCo flagged a simulation; 4 a quantity could not be measured from the run,
or a lab's own hook failed. Informational quantities (``graded`` false) are shown with the
result "info" and never change the exit code. With ``--json`` every command prints one JSON
document and nothing else on stdout. Text output fits the terminal's width (80 columns when
stdout is not a terminal); output cut short by a closed pipe (``dynlab list | head``) ends
quietly.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import sys
import textwrap
import time
from collections.abc import Sequence
from typing import Any

from labs.engine.errors import EXIT_CODES, DynlabError, InputError
from labs.engine.integrators import INTEGRATORS
from labs.math_text import plain

# ---- output helpers ------------------------------------------------------------------------


class Progress:
    """Progress on stderr: on a terminal a one-line bar (never with --json); otherwise
    (a log, a pipe, CI) one line per finished step that has a ``line`` to print, with
    --json too (stdout keeps its one document)."""

    def __init__(self, total: int, *, enabled: bool) -> None:
        self.total = max(1, total)
        self.done = 0
        terminal = sys.stderr.isatty()
        self.enabled = enabled and terminal
        self.lines = not terminal

    def step(
        self,
        label: str = "",
        line: str = "",
        began: float | None = None,
        *,
        seconds: float | None = None,
    ) -> None:
        """One step done: ``line`` printed with the seconds it took (``seconds``, or since
        ``began``)."""
        self.done = min(self.total, self.done + 1)
        if seconds is None and began is not None:
            seconds = time.perf_counter() - began
        if self.lines and line:
            took = f" ({seconds:.1f} s)" if seconds is not None else ""
            sys.stderr.write(f"dynlab: [{self.done}/{self.total}] {line.strip()}{took}\n")
            sys.stderr.flush()
        self.show(label)

    def show(self, label: str = "") -> None:
        if not self.enabled:
            return
        width = 30
        filled = int(width * self.done / self.total)
        bar = "#" * filled + "-" * (width - filled)
        sys.stderr.write(f"\r[{bar}] {self.done}/{self.total} {label[:50]:<50}")
        sys.stderr.flush()

    def close(self) -> None:
        if self.enabled:
            sys.stderr.write("\r" + " " * 100 + "\r")
            sys.stderr.flush()


def _print_json(document: Any) -> None:
    sys.stdout.write(json.dumps(document, indent=2, allow_nan=False) + "\n")


def _fmt(value: float) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "n/a"
    return f"{value:.10g}"


def _count(value: float) -> str:
    return str(int(value))


def _table(
    rows: list[list[str]],
    header: list[str],
    *,
    wrap: Sequence[int] = (),
    whole_words: bool = False,
) -> str:
    """Columns padded to their widest cell. ``wrap``: the indices of free-text columns whose
    cells are wrapped so that the table fits :func:`_width` where it can. When the last
    column is wrapped and would be left under :data:`NARROWEST` characters, its text goes
    on indented lines under each row instead. ``whole_words``: a wrapped cell is broken
    between words only (a name such as ``masses_on_spinning_rod`` stays whole, and the
    column is as wide as its longest word if the room is narrower)."""
    last = len(header) - 1
    if last in wrap and _room(rows, header, wrap)[last] < NARROWEST:
        return _table_with_text_below(rows, header, [i for i in wrap if i != last])
    groups = _wrapped_rows(rows, header, wrap, whole_words) if wrap else [[r] for r in rows]
    return "\n".join(line for group in _table_lines(groups, header) for line in group)


#: a wrapped column narrower than this is put under its row instead
NARROWEST = 16


def _table_lines(groups: list[list[list[str]]], header: list[str]) -> list[list[str]]:
    """The header and rule, then each group of rows (a row and its continuation rows), as
    lists of lines."""
    flat = [header, *(r for g in groups for r in g)]
    widths = [max(len(str(r[i])) for r in flat) for i in range(len(header))]

    def line(cells: Sequence[str]) -> str:
        return "  ".join(str(c).ljust(w) for c, w in zip(cells, widths, strict=True)).rstrip()

    return [[line(header), line(["-" * w for w in widths])]] + [
        [line(r) for r in g] for g in groups
    ]


def _table_with_text_below(rows: list[list[str]], header: list[str], wrap: Sequence[int]) -> str:
    narrowed = [r[:-1] for r in rows]
    groups = _wrapped_rows(narrowed, header[:-1], wrap) if wrap else [[r] for r in narrowed]
    head, *body = _table_lines(groups, header[:-1])
    indent = "    "
    out = list(head)
    for row, lines in zip(rows, body, strict=True):
        out += lines
        out += textwrap.wrap(
            str(row[-1]), _width(), initial_indent=indent, subsequent_indent=indent
        )
    return "\n".join(out)


def _outward(low: float, high: float) -> str:
    """``low-high`` at two decimals rounded outward (low down, high up), so that the
    printed span of the turns holds the median ratio printed at three: 0.9966 at two
    decimals is 1.00, above a median of 0.997."""
    if not (math.isfinite(low) and math.isfinite(high)):
        return f"{low:.2f}-{high:.2f}"
    return f"{math.floor(low * 100) / 100:.2f}-{math.ceil(high * 100) / 100:.2f}"


def _width() -> int:
    """The terminal's width in columns; 80 when stdout is not a terminal (or ``COLUMNS``)."""
    import shutil  # argparse has imported it already (its formatter checks each option)

    return max(40, shutil.get_terminal_size((80, 24)).columns)


def _room(rows: list[list[str]], header: list[str], columns: Sequence[int]) -> dict[int, int]:
    """The width each of ``columns`` may wrap to: the room the other columns leave, shared
    in proportion to their natural widths."""
    natural = [max(len(str(r[i])) for r in [header, *rows]) for i in range(len(header))]
    fixed = sum(natural[i] for i in range(len(header)) if i not in columns)
    room = _width() - fixed - 2 * (len(header) - 1)
    wanted = sum(natural[i] for i in columns) or 1
    return {i: room * natural[i] // wanted for i in columns}


def _wrapped_rows(
    rows: list[list[str]], header: list[str], columns: Sequence[int], whole_words: bool = False
) -> list[list[list[str]]]:
    """Each row with the cells of ``columns`` wrapped, each to its :func:`_room` (at least 12
    characters), as a group: the row, then continuation rows with the other cells blank.
    ``whole_words``: broken between words only (:func:`_table`)."""
    limit = {i: max(12, len(header[i]), r) for i, r in _room(rows, header, columns).items()}
    breaks = {"break_long_words": False, "break_on_hyphens": False} if whole_words else {}
    groups: list[list[list[str]]] = []
    for row in rows:
        pieces = {i: textwrap.wrap(str(row[i]), limit[i], **breaks) or [""] for i in columns}
        groups.append(
            [
                [
                    (pieces[i][k] if k < len(pieces[i]) else "")
                    if i in columns
                    else (str(cell) if k == 0 else "")
                    for i, cell in enumerate(row)
                ]
                for k in range(max(len(p) for p in pieces.values()))
            ]
        )
    return groups


def _paragraph(text: str) -> str:
    """Free text wrapped to the terminal's width."""
    return textwrap.fill(text, _width())


def _quantity_rows(result: Any) -> list[list[str]]:
    return [
        [
            q.name,
            q.unit,
            _fmt(q.simulated),
            _fmt(q.predicted),
            f"{q.error:.3g}",
            q.error_kind[:3],
            f"{q.tolerance:.3g}",
            q.verdict,
        ]
        for q in result.quantities
    ]


QUANTITY_HEADER = [
    "quantity",
    "unit",
    "simulated",
    "predicted",
    "error",
    "kind",
    "tolerance",
    "result",
]

#: where a row of the quantity table is wider than the terminal, each quantity takes two
#: lines: these columns of QUANTITY_HEADER go on the second, under the column named
UNDER = {"unit": "quantity", "predicted": "simulated", "kind": "error"}


def _quantity_table(rows: list[list[str]], header: list[str]) -> str:
    """The quantities, a row each; where such a row is wider than :func:`_width`, two lines
    each (:data:`UNDER`): the unit in brackets under the name, the predicted value under
    the simulated one (their digits aligned, so the agreement reads down the column) and
    the error's kind under the error: ``bouncing_ball``'s 91 columns become 66, the widest
    of the registry's (torque_free_asymmetric, 88) 76. ``header`` is QUANTITY_HEADER, or it
    with columns before it (``sweep``'s swept value)."""
    one_row = _table(rows, header)
    if max(map(len, one_row.splitlines())) <= _width():
        return one_row
    kept = [i for i, name in enumerate(header) if name not in UNDER]
    slot = {header.index(below): header.index(above) for below, above in UNDER.items()}

    unit = header.index("unit")

    def split(row: list[str]) -> list[list[str]]:
        first = [row[i] for i in kept]
        second = [""] * len(kept)
        for below, above in slot.items():
            second[kept.index(above)] = f"  [{row[below]}]" if below == unit else row[below]
        return [first, second]

    (title, *second), *groups = [split(header), *(split(r) for r in rows)]
    (line, rule), under, *body = _table_lines([[second[0]], *groups], title)
    return "\n".join([line, *under, rule] + [text for group in body for text in group])


# ---- argument parsing ------------------------------------------------------------------------


def _parse_assignment(text: str, option: str) -> tuple[str, str]:
    if "=" not in text:
        raise InputError(f"{option} expects NAME=VALUE, got {text!r}")
    name, value = text.split("=", 1)
    return name.strip(), value.strip()


def _parse_number(name: str, text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise InputError(f"parameter {name!r}: {text!r} is not a number") from None
    if not math.isfinite(value):
        raise InputError(f"parameter {name!r} must be finite, got {text!r}")
    return value


def _parse_sets(items: Sequence[str] | None) -> dict[str, float]:
    values: dict[str, float] = {}
    for item in items or ():
        name, text = _parse_assignment(item, "--set")
        values[name] = _parse_number(name, text)
    return values


def _parse_vary(text: str) -> tuple[str, list[float]]:
    name, spec = _parse_assignment(text, "--vary")
    parts = spec.split(":")
    if len(parts) != 3:
        raise InputError(f"--vary expects NAME=START:STOP:COUNT, got {text!r}")
    start, stop = _parse_number(name, parts[0]), _parse_number(name, parts[1])
    try:
        count = int(parts[2])
    except ValueError:
        raise InputError(f"--vary COUNT must be a whole number, got {parts[2]!r}") from None
    if not 1 <= count <= 4096:
        raise InputError(f"--vary COUNT must be from 1 to 4096, got {count}")
    return name, evenly_spaced(start, stop, count)


def evenly_spaced(start: float, stop: float, count: int) -> list[float]:
    """``count`` evenly spaced values from ``start`` to ``stop``, whose ends are exactly
    ``start`` and ``stop`` and whose every value lies between them.

    ``start + (stop - start) * i / (count - 1)`` rounds: 3.1 + (0.001 - 3.1) * 1 comes to
    0.00099999999999989, below a range that starts at 0.001, so the ends are set, not
    computed, and the inner values are kept within the ends.
    """
    if count == 1:
        return [start]
    low, high = min(start, stop), max(start, stop)
    inner = [start + (stop - start) * i / (count - 1) for i in range(1, count - 1)]
    return [start, *(min(high, max(low, v)) for v in inner), stop]


def _positive(name: str, value: float | None) -> float | None:
    if value is not None and not (value > 0 and math.isfinite(value)):
        raise InputError(f"--{name} must be a positive number of seconds, got {value:g}")
    return value


def _integrator(name: str | None) -> str | None:
    if name is not None and name not in INTEGRATORS:
        raise InputError(f"unknown integrator {name!r}; valid: {', '.join(INTEGRATORS)}")
    return name


#: the exit codes, as every ``--help`` lists them
#: the systems that declare a ``diagram`` (tests/test_cli.py checks this against the
#: registry; spelled out here so that ``--help`` imports no system)
#: the systems named in validate's "slowest" line and JSON field
SLOWEST = 5
DIAGRAM_SYSTEMS = ("bicycle_spectrum", "rolling_disk_stability")
SYSTEM_HELP = "a system's name, as `dynlab list` shows them (e.g. simple_pendulum)"


def _epilog() -> str:
    return (
        "exit codes:\n"
        + "\n".join(f"  {code}  {text}" for code, text in EXIT_CODES)
        + '\nA quantity shown as "info" is informational (the gap to an idealization)\n'
        "and never changes the exit code."
    )


def installed_version(name: str) -> str:
    """The installed version of distribution ``name`` ("not installed" if none).

    Read from the ``{name}-{version}.dist-info/METADATA`` that pip writes into a directory
    of ``sys.path`` (the installed-project layout of the packaging specifications), the
    first on the path, as an import would find it; a project installed any other way
    (an ``.egg-info``, a zip) is left to ``importlib.metadata``, whose import alone costs
    about 50 ms of CPU, more than the rest of ``--version``."""
    wanted = re.sub(r"[-_.]+", "_", name).lower()
    for directory in sys.path:
        try:
            entries = os.listdir(directory or ".")
        except OSError:
            continue
        for entry in entries:
            stem, dot, kind = entry.rpartition(".")
            if kind != "dist-info" or not dot:
                continue
            project = stem.partition("-")[0]
            if re.sub(r"[-_.]+", "_", project).lower() != wanted:
                continue
            try:
                with open(os.path.join(directory or ".", entry, "METADATA"), encoding="utf-8") as f:
                    for line in f:
                        if line.startswith("Version:"):
                            return line.partition(":")[2].strip()
                        if not line.strip():  # the headers end at the first blank line
                            break
            except OSError:
                pass
    from importlib import metadata

    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return "not installed"


def version_text() -> str:
    """dynlab's version and those of the simulator stack, read from the installed
    packages' metadata (no import: ``--version`` answers at once)."""
    import platform

    import labs

    stack = ", ".join(f"{n} {installed_version(n)}" for n in ("mujoco", "dm-control", "meshcat"))
    return f"dynlab {labs.__version__} ({stack}, Python {platform.python_version()})"


class _VersionAction(argparse.Action):
    """``--version``: the text is read from the packages' metadata when asked for, not
    each time the parser is built (importlib.metadata costs every other command ~35 ms)."""

    def __init__(self, option_strings: Sequence[str], dest: str, **kwargs: Any) -> None:
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, **kwargs)

    def __call__(self, parser: argparse.ArgumentParser, *args: Any, **kwargs: Any) -> None:
        print(version_text())
        parser.exit()


class _Formatter(argparse.HelpFormatter):
    """argparse's formatter, except that the exit-code table keeps its lines."""

    def _fill_text(self, text: str, width: int, indent: str) -> str:
        if text.startswith("exit codes:"):
            return text
        return super()._fill_text(text, width, indent)


_CONTAINMENT_HELP = """\
Containment: the submission runs once, in a child process of its own session and process
group (the whole group is killed at the end), under resource limits (2 GiB of address
space, 32 processes, 16 MB files, 64 open files, CPU seconds), replying on a pipe of its
own; the time limit counts loading the file too. On Linux as root it also runs as a uid of
its own, with no network and a private temporary directory. Elsewhere it runs as your
user: the checker limits resources but is not a sandbox."""


def _time_limit_option(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--time-limit",
        type=float,
        default=10.0,
        metavar="S",
        help="seconds per task; loading the file and all tasks share S x tasks (default 10)",
    )


def _checked_time_limit(value: float) -> float:
    if not (value > 0 and math.isfinite(value)):
        raise InputError(f"--time-limit must be a positive number of seconds, got {value:g}")
    return value


class _Parser(argparse.ArgumentParser):
    """argparse, with its usage errors reported as one line and exit code 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise InputError(message)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="dynlab",
        description="MuJoCo course lab for Housner & Hudson's Applied Mechanics: Dynamics. "
        "Simulate the textbook's systems and compare them with the closed forms.",
        epilog=_epilog(),
        formatter_class=_Formatter,
    )
    parser.add_argument(
        "--version", action=_VersionAction, help="show program's version number and exit"
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    def command(name: str, help_text: str) -> argparse.ArgumentParser:
        p = sub.add_parser(
            name,
            help=help_text,
            description=help_text,
            epilog=_epilog(),
            formatter_class=_Formatter,
        )
        p.add_argument("--json", action="store_true", help="print one JSON document only")
        return p

    command("list", "list the systems with title, book section and tags")
    p = command("show", "a system's parameters (unit, default, range, meaning) and quantities")
    p.add_argument("system", help=SYSTEM_HELP)

    def simulation_options(p: argparse.ArgumentParser) -> None:
        p.add_argument(
            "--set", action="append", metavar="NAME=VALUE", help="set a parameter (repeatable)"
        )
        p.add_argument(
            "--integrator", choices=None, metavar="NAME", help=f"one of {', '.join(INTEGRATORS)}"
        )
        p.add_argument("--timestep", type=float, metavar="S", help="timestep in seconds")
        p.add_argument("--duration", type=float, metavar="S", help="simulated time in seconds")
        accuracy_option(p)

    def accuracy_option(p: argparse.ArgumentParser) -> None:
        p.add_argument(
            "--accuracy",
            type=float,
            metavar="TOL",
            help="estimated relative error the default step is chosen for "
            "(default: each system's own target, 1e-6 on the smooth systems); it moves the "
            "run's step only: validate's convergence study stays on the default step's ladder",
        )

    p = command("run", "simulate a system; print measured against predicted")
    p.add_argument("system", help=SYSTEM_HELP)
    simulation_options(p)

    p = command("validate", "every system (or those named) with its convergence study")
    p.add_argument(
        "systems", nargs="*", metavar="SYSTEM", help="systems to validate (default: every one)"
    )
    p.add_argument("--report", metavar="DIR", help="also write the HTML report to DIR")
    accuracy_option(p)

    p = command("sweep", "a system at each value of one parameter, in one batched run")
    p.add_argument("system", help=SYSTEM_HELP)
    p.add_argument(
        "--vary",
        required=True,
        metavar="NAME=START:STOP:COUNT",
        help="the parameter to vary and COUNT (1-4096) evenly spaced values from START to "
        "STOP, both included exactly (e.g. amplitude=0.05:3.1:64)",
    )
    p.add_argument("--plot", metavar="FILE", help="write a plot (.png or .svg)")
    simulation_options(p)

    p = command("bench", "the engine's cost against bare mujoco.rollout, as ratios")
    p.add_argument(
        "--repeat",
        type=int,
        default=3,
        help="median of at least N interleaved turns (default 3; a short case gets more)",
    )
    p.add_argument(
        "--min-seconds",
        type=float,
        default=1.5,
        metavar="S",
        help="CPU seconds each side of a case is timed for at least, in more turns "
        "(0-60, default 1.5)",
    )
    p.add_argument(
        "--family",
        action="append",
        metavar="NAME",
        help="time only this family's representative run (repeatable; default: every family)",
    )
    p.add_argument(
        "--sweep-points",
        type=int,
        default=256,
        metavar="N",
        help="points of the amplitude sweep (1-4096, default 256)",
    )

    p = command(
        "diagram",
        "a system's diagram; systems with one: " + ", ".join(DIAGRAM_SYSTEMS),
    )
    p.add_argument("system", help="one of " + ", ".join(DIAGRAM_SYSTEMS))
    p.add_argument("--out", required=True, metavar="FILE", help="output .png or .svg")

    p = command(
        "record",
        "a lecture clip of a run: MuJoCo's renderer offscreen (no display), captioned, "
        "written as .mp4 or .gif; MUJOCO_GL chooses the OpenGL (default egl, or osmesa)",
    )
    p.add_argument("system", help=SYSTEM_HELP)
    simulation_options(p)
    p.add_argument("--out", required=True, metavar="FILE", help="output .mp4 or .gif")
    p.add_argument("--width", type=int, default=640, metavar="PX", help="default 640")
    p.add_argument("--height", type=int, default=480, metavar="PX", help="default 480")
    p.add_argument("--fps", type=float, default=30.0, help="frames per second (default 30)")
    p.add_argument(
        "--speed",
        type=float,
        default=1.0,
        help="clip time per simulated time: 1 true speed (default), 0.25 four times slower",
    )

    p = command("check", "grade a student's functions for an exercise, with hints")
    p.epilog = _epilog() + "\n\n" + _CONTAINMENT_HELP
    p.add_argument("exercise", nargs="?", help="the exercise (dynlab check --list)")
    p.add_argument(
        "file",
        nargs="?",
        help="the student's worksheet (.py or .ipynb), or a folder holding one",
    )
    p.add_argument("--list", action="store_true", help="list the exercises and exit")
    p.add_argument(
        "--gradescope",
        metavar="FILE",
        help="also write Gradescope's autograder results.json to FILE",
    )
    _time_limit_option(p)

    p = command("grade", "grade a folder of submissions in parallel: scores, feedback, summary")
    p.epilog = _epilog() + "\n\n" + _CONTAINMENT_HELP
    p.add_argument("exercise", help="the exercise (dynlab check --list)")
    p.add_argument(
        "directory",
        metavar="DIR",
        help="one .py/.ipynb per student, or one folder per student holding one",
    )
    p.add_argument(
        "--jobs", type=int, default=None, metavar="N", help="submissions at once (default: cores)"
    )
    p.add_argument(
        "--out",
        metavar="OUTDIR",
        default=None,
        help="where scores.csv, summary.txt/.json and feedback/ go (default grades-EXERCISE)",
    )
    _time_limit_option(p)

    p = command("view", "show a run in the browser (meshcat)")
    p.add_argument("system", help=SYSTEM_HELP)
    simulation_options(p)
    p.add_argument("--html", metavar="FILE", help="write a self-contained offline page instead")
    p.add_argument("--live", action="store_true", help="stream an open-ended simulation")
    p.add_argument(
        "--interactive",
        action="store_true",
        help="sliders per parameter that re-simulate, with a readout",
    )
    p.add_argument(
        "--case",
        type=int,
        metavar="N",
        default=None,
        help="show case N (1-based) of the run (default: the system's own; an offline "
        "page of a system with several cases offers them all in a menu)",
    )
    p.add_argument("--no-browser", action="store_true", help="print the URL only")
    return parser


# ---- commands ----------------------------------------------------------------------------


def _registry():
    from labs.catalog import registry

    return registry()


#: the book's topics no lab covers, with the reason: (sections, topic, why)
OUT_OF_SCOPE = (
    (
        "8.4-8.8",
        "fluid flow",
        "MuJoCo simulates rigid bodies, joints and contacts, not fluids: its drag and "
        "buoyancy models are forces on rigid bodies, with no flow field to compare with "
        "the book's",
    ),
)


def cmd_list(args: argparse.Namespace) -> int:
    from labs.catalog import listing

    systems = listing()
    if args.json:
        _print_json(
            {
                "systems": systems,
                "out_of_scope": [
                    {"section": section, "topic": topic, "reason": why}
                    for section, topic, why in OUT_OF_SCOPE
                ],
            }
        )
        return 0
    rows = [[s["name"], s["section"], s["title"], ", ".join(s["tags"])] for s in systems]
    print(_table(rows, ["system", "section", "title", "tags"], wrap=(2, 3)))
    for section, topic, why in OUT_OF_SCOPE:
        print("\n" + _paragraph(f"not a lab: {topic} (book {section}): {why}"))
    return 0


def cmd_show(args: argparse.Namespace) -> int:
    # the documents come from the catalog (labs/catalog.py): computed from the
    # declarations once per source tree, so that `show` imports no lab
    from labs.catalog import description, listing

    document = description(args.system)
    if args.json:
        _print_json(document)
        return 0
    study, cost = document["convergence"], document["accuracy"]
    print(
        _paragraph(f"{document['name']}: {document['title']} (book section {document['section']})")
    )
    print(f"model: models/{document['model']}   integrator: {document['integrator']}")
    if document["notes"]:
        print(f"\n{_paragraph(plain(document['notes']))}")
    if document["related"]:
        titles = {s["name"]: s["title"] for s in listing()}
        also = "; ".join(
            f"{name} ({titles.get(name, 'not a system')})" for name in document["related"]
        )
        print(f"\n{_paragraph(f'see also: {also}')}")
    how = "its target" if cost["stated"] else "estimated at the default step"
    if study["parameter"] is not None:
        how += f"; set by {study['parameter']}, so --accuracy does not apply"
    print(
        "\n"
        + _paragraph(
            f"accuracy: {cost['target']:.3g} relative error of {study['quantity']} ({how}), "
            f"timestep {cost['timestep']:.4g} s, {cost['steps']} steps at the defaults"
        )
    )
    print("\nparameters:")
    print(
        _table(
            [
                [
                    p["name"],
                    p["unit"],
                    _count(p["default"]) if p["integer"] else _fmt(p["default"]),
                    f"[{_fmt(p['min'])}, {_fmt(p['max'])}]"
                    + (" (whole number)" if p["integer"] else ""),
                    plain(p["description"]),
                ]
                for p in document["parameters"]
            ],
            ["name", "unit", "default", "range", "meaning"],
            wrap=(4,),
        )
    )
    print("\nquantities:")
    print(
        _table(
            [
                [
                    q["name"],
                    q["unit"],
                    q["error_kind"],
                    "graded" if q["graded"] else "info",
                    plain(q["description"]),
                ]
                for q in document["quantities"]
            ],
            ["name", "unit", "error", "counts", "meaning"],
            wrap=(4,),
        )
    )
    return 0


def _accuracy(value: float | None) -> float | None:
    if value is not None and not (0 < value < 1 and math.isfinite(value)):
        raise InputError(f"--accuracy must be a relative error between 0 and 1, got {value:g}")
    return value


def _run_options(args: argparse.Namespace) -> dict[str, Any]:
    if args.accuracy is not None and args.timestep is not None:
        raise InputError("--accuracy chooses the timestep: give one of --accuracy, --timestep")
    return {
        "integrator": _integrator(args.integrator),
        "timestep": _positive("timestep", args.timestep),
        "duration": _positive("duration", args.duration),
        "accuracy": _accuracy(args.accuracy),
    }


def _accuracy_words(system: Any, result: Any, asked: float | None) -> str:
    """The run's accuracy as `show` states it: a target (the lab's or ``--accuracy``'s),
    an estimate at the lab's own step (a lab without a target), or nothing (--timestep)."""
    if result.accuracy is None:
        return ""
    if asked is None and system.accuracy is None:
        return f" (estimated accuracy {result.accuracy:.3g})"
    return f" (accuracy target {result.accuracy:.3g})"


def cmd_run(args: argparse.Namespace) -> int:
    from labs.engine import compare

    system = _registry().get(args.system)
    options = _run_options(args)
    result = compare.run(system, _parse_sets(args.set), **options)
    code = 0 if result.passed else 1
    if args.json:
        _print_json(result.to_json())
        return code
    print_run(system, result, options["accuracy"])
    return code


def print_run(system: Any, result: Any, asked: float | None) -> None:
    """``dynlab run``'s text: the system, its parameters, the run, the quantities' table
    (:func:`_quantity_table`) and the informational quantities' meanings, each line within
    the terminal's width (80 columns off a terminal)."""
    print(_paragraph(f"{system.name}: {system.title} (book section {system.section})"))
    print(
        _paragraph(
            "parameters: " + ", ".join(f"{k}={_fmt(v)}" for k, v in result.parameters.items())
        )
    )
    print(
        _paragraph(
            f"integrator {result.integrator}, timestep {result.timestep:.4g} s, "
            f"duration {result.duration:.4g} s, {result.steps} steps"
            + _accuracy_words(system, result, asked)
        )
    )
    print(_quantity_table(_quantity_rows(result), QUANTITY_HEADER))
    _print_informational(result)


def _print_informational(result: Any) -> None:
    info = [q for q in result.quantities if not q.graded]
    if info:
        print("\ninformational (the gap to an idealization; not counted):")
        for q in info:
            print(
                textwrap.fill(
                    f"{q.name}: {plain(q.reason)}",
                    _width(),
                    initial_indent="  ",
                    subsequent_indent="    ",
                )
            )


def cmd_validate(args: argparse.Namespace) -> int:
    # nothing here renders through MuJoCo (the report's views are meshcat's): without a
    # GL backend asked for, its import skips glfw's (cffi, pycparser: 0.03 s of the serial
    # planning), as the engine's dm_control import already asks
    os.environ.setdefault("MUJOCO_GL", "disable")
    registry = _registry()
    systems = [registry.get(n) for n in args.systems] if args.systems else list(registry)
    if args.report is None:
        return _validate(args, systems, None)
    from labs.output import directory_target, report_lock

    # the folder is checked and locked before any simulation, held until it is written
    target = directory_target(args.report, "--report")
    with report_lock(target):
        return _validate(args, systems, target)


def _validate(args: argparse.Namespace, systems: list, report: Any) -> int:
    if report is None:
        return _validate_into(args, systems, None, None)
    from labs.report.writer import staged_report

    # the report's page parts are made by the validation's workers, right after each run
    with staged_report(report) as staging:
        return _validate_into(args, systems, report, staging)


def _order_verdict(c: Any) -> str:
    """'pass', 'FAIL', or 'pass: above the expected order, every rung within its
    tolerance' (compare.order_verdict)."""
    if not c.passed:
        return "FAIL"
    if c.passed_by == "within tolerance":
        return "pass: above the expected order, every rung within its tolerance"
    return "pass"


def _validate_into(args: argparse.Namespace, systems: list, report: Any, staging: Any) -> int:
    from labs.engine import validation

    progress = Progress(len(systems), enabled=not args.json)
    start = time.perf_counter()

    def finished(_index: int, timed: Any) -> None:
        name = timed.validation.run.system
        verdict = "pass" if timed.validation.passed else "FAIL"
        progress.step(name, f"validated {name}: {verdict} ", seconds=timed.seconds)

    progress.show(systems[0].name if systems else "")
    try:
        timings = validation.validate_all(
            systems,
            accuracy=_accuracy(args.accuracy),
            finished=finished,
            keep_trajectories=False,
            follow_up=staging,
        )
    finally:
        progress.close()
    results = [t.validation for t in timings]
    slowest = sorted(timings, key=lambda t: -t.seconds)[:SLOWEST]
    validated = time.perf_counter()
    passed = all(v.passed for v in results)
    document = {
        "passed": passed,
        "systems": [v.to_json() for v in results],
        "slowest": [
            {"system": t.validation.run.system, "seconds": round(t.seconds, 3)} for t in slowest
        ],
    }
    if staging is not None:
        staging.finish(
            results,
            [t.follow_up for t in timings],
            wall_time=validated - start,
            timed=True,
        )
    wall = time.perf_counter() - start
    # the figures the index shows (measured as it was written; the rename after it is
    # milliseconds), so that the printed time and the report's are the same numbers
    pages = staging.pages_time if staging is not None else None
    if pages is not None:
        wall = validated - start + pages
    if args.json:
        _print_json(document)
    else:
        for v in results:
            c = v.convergence
            print(f"\n{v.run.system} ({'pass' if v.passed else 'FAIL'})")
            print(_quantity_table(_quantity_rows(v.run), QUANTITY_HEADER))
            errors = ", ".join(f"{e:.2e}" for e in c.errors)
            # the verdict kept whole: a line breaks before "observed order", never in it
            verdict = (
                f"observed order {c.observed_order:.2f}, expected {c.expected_order:g} "
                f"({_order_verdict(c)})"
            )
            line = f"convergence of {c.quantity}: errors {errors}; " + verdict.replace(" ", "\0")
            print(textwrap.fill(line, _width(), subsequent_indent="  ").replace("\0", " "))
        total = sum(len(v.run.graded) for v in results)
        good = sum(q.passed for v in results for q in v.run.graded)
        info = sum(len(v.run.quantities) - len(v.run.graded) for v in results)
        orders = sum(v.convergence.passed for v in results)
        print("\nsummary")
        print(
            _table(
                [
                    [
                        v.run.system,
                        v.run.section,
                        f"{sum(q.passed for q in v.run.graded)}/{len(v.run.graded)}",
                        f"{v.convergence.observed_order:.2f}/{v.convergence.expected_order:g}",
                        "pass" if v.passed else "FAIL",
                    ]
                    for v in results
                ],
                ["system", "section", "quantities", "order", "result"],
            )
        )
        timing = (
            f"{wall:.1f} s (validation with the report's figures, sweeps and views "
            f"{validated - start:.1f} s, pages {wall - (validated - start):.1f} s)"
            if report is not None
            else f"{wall:.1f} s"
        )
        # broken between its clauses only (and inside the timing, never in "1.2 s")
        clauses = [
            f"{good}/{total} graded quantities within tolerance ({info} informational),",
            f"{orders}/{len(results)} convergence orders as expected,",
        ]
        line = " ".join(c.replace(" ", "\0") for c in clauses) + " "
        line += re.sub(r"(\d) s\b", "\\1\0s", timing)
        print(textwrap.fill(line, _width(), subsequent_indent="  ").replace("\0", " "))
        # each "name 1.2 s" kept whole: the line breaks between systems, never inside one
        # (an 80-column terminal showed "2.1\n  s"); NUL stands for their spaces meanwhile
        items = [f"{t.validation.run.system} {t.seconds:.1f} s" for t in slowest]
        line = "slowest: " + ", ".join(item.replace(" ", "\0") for item in items)
        print(textwrap.fill(line, _width(), subsequent_indent="  ").replace("\0", " "))
        if report is not None:
            print(f"report written to {report / 'index.html'}")
    return 0 if passed else 1


def cmd_sweep(args: argparse.Namespace) -> int:
    from labs.engine import compare

    system = _registry().get(args.system)
    name, values = _parse_vary(args.vary)
    base = _parse_sets(args.set)
    if name in base:
        raise InputError(f"parameter {name!r} is both --set and --vary")
    with compare.lab_hook(system, "params"):  # names the bad parameter before any work
        system.params({name: values[0]} | base)
    plot = None
    if args.plot is not None:
        from labs.output import file_target

        plot = file_target(args.plot, "--plot", suffixes=(".png", ".svg"))
    options = _run_options(args)
    results = compare.run_many(system, [base | {name: v} for v in values], **options)
    document = {
        "system": system.name,
        "vary": name,
        "values": values,
        "runs": [r.to_json() for r in results],
    }
    if plot is not None:
        _plot_sweep(document, str(plot))
    if args.json:
        _print_json(document)
        return 0
    print(_sweep_table(name, values, results))
    if plot is not None:
        print(f"plot written to {_written(args.plot, plot)}")
    return 0


def _sweep_table(name: str, values: list[float], results: list[Any]) -> str:
    """One row per swept value and quantity: simulated, predicted, error, tolerance, result."""
    rows = [
        [_fmt(v) if k == 0 else "", *row]
        for v, r in zip(values, results, strict=True)
        for k, row in enumerate(_quantity_rows(r))
    ]
    return _quantity_table(rows, [name, *QUANTITY_HEADER])


def _plot_sweep(document: dict[str, Any], path: str) -> None:
    from labs.plots import sweep_figure

    sweep_figure(document, path)


def cmd_bench(args: argparse.Namespace) -> int:
    from labs.bench import benchmark, family_of

    if args.repeat < 1:
        raise InputError(f"--repeat must be at least 1, got {args.repeat}")
    if not 1 <= args.sweep_points <= 4096:
        raise InputError(f"--sweep-points must be 1 to 4096, got {args.sweep_points}")
    if not 0 <= args.min_seconds <= 60:
        raise InputError(f"--min-seconds must be 0 to 60, got {args.min_seconds:g}")
    registry = _registry()
    known = sorted({family_of(system) for system in registry})
    unknown = [name for name in args.family or () if name not in known]
    if unknown:
        raise InputError(f"unknown family {unknown[0]!r}; valid: {', '.join(known)}")
    load_before = _load_average()
    rows = benchmark(
        registry,
        repeat=args.repeat,
        families=args.family,
        sweep_points=args.sweep_points,
        min_seconds=args.min_seconds,
    )
    load = {"before": load_before, "after": _load_average()}
    if args.json:
        total_engine = sum(r["engine_s"] for r in rows)
        total_bare = sum(r["rollout_s"] for r in rows)
        _print_json(
            {
                "machine": _machine(),
                "load_average": load,
                "cases": rows,
                "engine_over_rollout": total_engine / total_bare,
            }
        )
        return 0
    print(f"machine: {_machine()}")
    if load["before"] and load["after"]:
        print(
            "load average (1, 5, 15 min): "
            + " before, ".join(", ".join(f"{x:.1f}" for x in load[k]) for k in ("before", "after"))
            + " after"
        )
    print(
        textwrap.fill(
            f"CPU ms of this process, every rollout on one thread, median of at least "
            f"{args.repeat} interleaved turns (more for a short case, {args.min_seconds:g} s "
            "of CPU a side); own: the engine's CPU minus rollout's; ratio: engine/rollout, "
            "the median of the turns' ratios, turns: their smallest and largest; sim: the engine's "
            "simulation alone (rollout, records, checks; no measurement) over rollout; "
            "the engine keeps compiled models and scratch MjData between runs: cold: a "
            "run after forgetting them (a process's first run) over rollout",
            _width(),
        )
    )
    print(
        _table(
            [
                [
                    r["case"],
                    str(r["steps"]),
                    f"{r['rollout_s'] * 1e3:.1f}",
                    f"{r['overhead_s'] * 1e3:.1f}",
                    f"{r['ratio']:.3f}",
                    _outward(r["ratio_min"], r["ratio_max"]),
                    f"{r['simulation_ratio']:.3f}" if "simulation_ratio" in r else "",
                    f"{r['cold_ratio']:.3f}" if "cold_ratio" in r else "",
                ]
                for r in rows
            ],
            # the engine's ms (rollout + own; --json: engine_s) is left out, so that the
            # case's words fit 80 columns unbroken
            ["case", "steps", "rollout", "own", "ratio", "turns", "sim", "cold"],
            wrap=[0],
            whole_words=True,
        )
    )
    for r in rows:
        if r.get("bare", "rollout") != "rollout":
            print(
                textwrap.fill(
                    f"{r['case']}: the bare side is {r['bare']} (the engine compiles on "
                    f"every turn): {r['bare_reason']}",
                    _width(),
                )
            )
    differ = [r["case"] for r in rows if r.get("same_physics") is False]
    if differ:
        print(
            "NOT the same physics on both sides (the ratio compares different runs): "
            + "; ".join(differ)
        )
    total_engine = sum(r["engine_s"] for r in rows)
    total_bare = sum(r["rollout_s"] for r in rows)
    print(f"engine/rollout: {total_engine / total_bare:.3f}")
    return 0


def _load_average() -> list[float]:
    """The machine's load average over 1, 5 and 15 minutes ([] where the OS has none)."""
    try:
        return [float(x) for x in os.getloadavg()]
    except (AttributeError, OSError):
        return []


def _machine() -> str:
    import platform

    import mujoco

    return (
        f"{platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()},"
        f" MuJoCo {mujoco.__version__}"
    )


def cmd_diagram(args: argparse.Namespace) -> int:
    system = _registry().get(args.system)
    if not hasattr(system, "diagram"):
        with_diagram = [s.name for s in _registry() if hasattr(s, "diagram")]
        raise InputError(
            f"system {system.name!r} has no diagram; systems with one: "
            f"{', '.join(with_diagram) or 'none'}"
        )
    from labs.atomic import atomic_path
    from labs.output import file_target

    target = file_target(args.out, "--out", suffixes=(".png", ".svg"))
    progress = Progress(1, enabled=not args.json)
    try:
        with atomic_path(target) as temporary:
            summary = system.diagram(str(temporary), progress=lambda label: progress.show(label))
    finally:
        progress.close()
    if args.json:
        _print_json({"system": system.name, "file": args.out, **summary})
    else:
        print(f"diagram written to {_written(args.out, target)}")
    return 0


def cmd_view(args: argparse.Namespace) -> int:
    from labs.engine import compare

    system = _registry().get(args.system)
    options = _run_options(args)
    values = _parse_sets(args.set)
    try:
        import labs.view as view
    except ImportError as error:
        raise DynlabError(f"the viewer is not available: {error}") from None
    if args.interactive and (args.live or args.html is not None):
        raise InputError("--interactive cannot be combined with --live or --html")
    if args.interactive and args.case is not None:
        raise InputError("--interactive shows the system's own case: drop --case")
    html_target = None
    if args.html is not None:
        from labs.output import file_target

        html_target = file_target(args.html, "--html")
    result = compare.run(system, values, **options)
    case = None
    if args.case is not None:
        count = len(result.trajectories)
        if not 1 <= args.case <= count:
            labels = "".join(f"; {i + 1}: {label}" for i, label in enumerate(system.view_cases))
            raise InputError(
                f"--case {args.case}: {system.name}'s run has case"
                f"{'s 1 to ' + str(count) if count > 1 else ' 1 only'}{labels}"
            )
        case = args.case - 1
    if args.interactive:
        from labs.view.interactive import serve_interactive

        serve_interactive(
            system,
            result,
            timestep=options["timestep"],
            duration=options["duration"],
            open_browser=not args.no_browser,
            announce=not args.json,
            on_ready=_announce_json(args, system.name, "interactive"),
        )
        return 0
    if html_target is not None:
        from labs.atomic import write_text_atomically

        # BLAS on one thread (as in the measurements): the recording's small products
        # spun two threads, 1.22 s of CPU over 6 pages against 0.79 s, bytes identical
        with compare.one_blas_thread():
            page = view.static_html(system, result, case=case)
        write_text_atomically(html_target, page)
        if args.json:
            _print_json({"system": system.name, "html": args.html})
        else:
            print(f"view written to {_written(args.html, html_target)}")
        return 0
    with compare.one_blas_thread():  # for the server's life, as the interactive one
        view.serve(
            system,
            result,
            case=case,
            open_browser=not args.no_browser,
            live=args.live,
            announce=not args.json,
            on_ready=_announce_json(args, system.name, "live" if args.live else "recording"),
        )
    return 0


def _announce_json(args: argparse.Namespace, system: str, mode: str) -> Any:
    """With ``--json``, the served view's one document, printed once the server listens:
    ``{"system", "mode", "url", "pid"}`` (the pid is this process, which Ctrl-C or SIGTERM
    stops); None without ``--json`` (the text line is printed instead)."""
    if not args.json:
        return None

    def announce(server: Any) -> None:
        _print_json({"system": system, "mode": mode, "url": server.url, "pid": os.getpid()})
        sys.stdout.flush()

    return announce


def cmd_record(args: argparse.Namespace) -> int:
    # MuJoCo reads MUJOCO_GL when first imported (by the registry, below): without a
    # display, EGL is the offscreen context that works (labs/view/clip.py)
    os.environ.setdefault("MUJOCO_GL", "egl")
    from labs.view.clip import ClipSettings, check_output, check_settings, record_clip

    out = check_output(args.out)
    settings = check_settings(
        ClipSettings(width=args.width, height=args.height, fps=args.fps, speed=args.speed),
        out.suffix.lower(),
    )
    if os.environ["MUJOCO_GL"].lower() in ("disable", "disabled", "off", "false", "0"):
        raise InputError(
            f"MUJOCO_GL={os.environ['MUJOCO_GL']} turns rendering off; "
            "unset it or set MUJOCO_GL=egl or osmesa"
        )
    from labs.engine import compare

    system = _registry().get(args.system)
    result = compare.run(system, _parse_sets(args.set), **_run_options(args))
    summary = record_clip(system, result, out, settings)
    if args.json:
        _print_json({"system": system.name, "parameters": result.parameters, **summary})
    else:
        print(
            f"clip written to {args.out}: {summary['frames']} frames, {args.width}x"
            f"{args.height}, {args.fps:g} fps, {summary['seconds']:.2f} s "
            f"({summary['simulated_seconds']:.3g} s simulated at {args.speed:g}x)"
        )
    return 0


def _written(given: str, target: Any) -> str:
    """The path as given, and the file written when a symbolic link led elsewhere."""
    from pathlib import Path

    if Path(given).absolute() == target:
        return given
    return f"{given} (through the symbolic link, to {target})"


def cmd_check(args: argparse.Namespace) -> int:
    import labs.exercises as exercises

    if args.list:
        return _list_exercises(args)
    if args.exercise is None or args.file is None:
        raise InputError(
            "dynlab check needs an EXERCISE and a FILE; valid exercises: "
            f"{', '.join(exercises.names())}"
        )
    from pathlib import Path

    from labs.atomic import write_text_atomically
    from labs.exercises.checker import check_file
    from labs.exercises.grading import check_writable_file, gradescope, resolve
    from labs.output import refuse_stream

    exercise = exercises.get(args.exercise)
    time_limit = _checked_time_limit(args.time_limit)
    if args.gradescope:
        refuse_stream(args.gradescope, "--gradescope", "results.json")
        check_writable_file(Path(args.gradescope))
    progress = Progress(len(exercise.tasks), enabled=not args.json)
    start = time.monotonic()
    try:
        progress.show("loading")
        reports = check_file(
            exercise,
            resolve(args.file),
            time_limit=time_limit,
            on_task=lambda task: progress.step(task.function),
        )
    except InputError as error:
        if args.gradescope:  # the student sees why nothing was graded, with a score of 0
            document = gradescope(exercise, [], time.monotonic() - start, problem=str(error))
            write_text_atomically(args.gradescope, json.dumps(document, indent=2))
        raise
    finally:
        progress.close()
    passed = all(r.passed for r in reports)
    if args.gradescope:
        document = gradescope(exercise, reports, time.monotonic() - start)
        write_text_atomically(args.gradescope, json.dumps(document, indent=2, allow_nan=False))
    if args.json:
        _print_json(
            {
                "exercise": exercise.name,
                "file": args.file,
                "passed": passed,
                "right": sum(r.passed for r in reports),
                "tasks": [r.to_json() for r in reports],
            }
        )
    else:
        print(f"{exercise.title} (book section {exercise.section})")
        for r in reports:
            mark = {"right": "right", "wrong": "WRONG", "error": "ERROR"}[r.status]
            print(f"  {r.signature}: {mark}: {r.message}")
            if r.hint:
                print(f"      hint: {r.hint}")
        print(f"{sum(r.passed for r in reports)}/{len(reports)} tasks right")
    return 0 if passed else 1


def _list_exercises(args: argparse.Namespace) -> int:
    import labs.exercises as exercises

    rows = []
    for name in exercises.names():
        exercise = exercises.get(name)
        rows.append(
            {
                "name": name,
                "title": exercise.title,
                "section": exercise.section,
                "worksheet": exercise.worksheet,
                "tasks": [t.signature() for t in exercise.tasks],
            }
        )
    if args.json:
        _print_json({"exercises": rows})
    else:
        print(
            _table(
                [[r["name"], r["section"], str(len(r["tasks"])), r["title"]] for r in rows],
                ["exercise", "section", "tasks", "title"],
            )
        )
    return 0


def cmd_grade(args: argparse.Namespace) -> int:
    import os
    from pathlib import Path

    import labs.exercises as exercises
    from labs.exercises import grading
    from labs.output import refuse_stream

    exercise = exercises.get(args.exercise)
    time_limit = _checked_time_limit(args.time_limit)
    jobs = args.jobs if args.jobs is not None else (os.cpu_count() or 1)
    if jobs < 1:
        raise InputError(f"--jobs must be a whole number of at least 1, got {jobs}")
    submissions = grading.find_submissions(args.directory)
    if args.out is not None:
        refuse_stream(args.out, "--out", "grades", wanted="folder")
    out = Path(args.out if args.out is not None else f"grades-{exercise.name}")
    grading.check_writable(out)
    progress = Progress(len(submissions), enabled=not args.json)
    start = time.monotonic()
    try:
        progress.show("simulating")
        results = grading.grade_class(
            exercise,
            submissions,
            jobs=jobs,
            time_limit=time_limit,
            on_done=lambda graded: progress.step(graded.submission.student),
            hide=(Path(args.directory).resolve(),),
        )
    finally:
        progress.close()
    seconds = time.monotonic() - start
    document = grading.write_outputs(exercise, results, out)
    document |= {
        "out": str(out),
        "jobs": jobs,
        "seconds": round(seconds, 2),
        "submissions_per_minute": round(60 * len(results) / seconds, 1) if seconds else None,
        "scores": {g.submission.student: g.score for g in results},
    }
    if args.json:
        _print_json(document)
    else:
        sys.stdout.write(grading.summary_text(document))
        print(
            f"\n{len(results)} submissions in {seconds:.1f} s with {jobs} jobs; scores in "
            f"{out / 'scores.csv'}, feedback in {out / 'feedback'}"
        )
    return 0


COMMANDS = {
    "check": cmd_check,
    "grade": cmd_grade,
    "list": cmd_list,
    "show": cmd_show,
    "run": cmd_run,
    "validate": cmd_validate,
    "sweep": cmd_sweep,
    "bench": cmd_bench,
    "diagram": cmd_diagram,
    "view": cmd_view,
    "record": cmd_record,
}


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``dynlab`` console script; returns the exit code."""
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        if args.command is None:  # `dynlab` alone: the help, not an error
            parser.print_help()
            return 0
        code = COMMANDS[args.command](args)
        sys.stdout.flush()  # a closed pipe shows here, inside the handler below
        return code
    except DynlabError as error:
        sys.stderr.write(_error_text(f"dynlab: {error}", sys.stderr))
        return error.exit_code
    except KeyboardInterrupt:
        sys.stderr.write("dynlab: interrupted\n")
        return 130
    except BrokenPipeError:
        return _closed_pipe()


def _error_text(message: str, stream: Any) -> str:
    """``message`` as printed on ``stream``: on a terminal each of its lines wrapped to the
    terminal's width, under a two-space indent (a refusal reads in an 80-column window);
    anywhere else (a pipe, a log, a test) as it is, one line, for scripts that match it."""
    if not stream.isatty():
        return message + "\n"
    width = _terminal_columns(stream)
    return "".join(
        textwrap.fill(line, width, subsequent_indent="  ", break_on_hyphens=False) + "\n"
        for line in message.splitlines() or [""]
    )


def _terminal_columns(stream: Any) -> int:
    """``stream``'s terminal width (``COLUMNS`` first, as :func:`_width`), at least 40."""
    import shutil

    if os.environ.get("COLUMNS", "").isdigit():
        return max(40, int(os.environ["COLUMNS"]))
    try:
        return max(40, os.get_terminal_size(stream.fileno()).columns)
    except OSError:
        return max(40, shutil.get_terminal_size((80, 24)).columns)


def _closed_pipe() -> int:
    """The reader of stdout went away (``dynlab list | head``): end quietly, as a tool
    killed by SIGPIPE would (128 + 13), without the interpreter's second error when it
    flushes stdout at exit."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    return 141


if __name__ == "__main__":
    sys.exit(main())
