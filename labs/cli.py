"""`dynlab`: the command-line tool. Arguments in, formatted results out; no physics.

Exit codes: 0 success; 1 a quantity outside its tolerance (validate); 2 bad input (the
message names it and what is valid); 3 MuJoCo flagged a simulation. With ``--json`` every
command prints one JSON document and nothing else on stdout.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import sys
import time
from collections.abc import Sequence
from typing import Any

from labs.engine.errors import DynlabError, InputError
from labs.engine.system import INTEGRATORS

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

    def step(self, label: str = "", line: str = "", began: float | None = None) -> None:
        self.done = min(self.total, self.done + 1)
        if self.lines and line:
            took = f" ({time.perf_counter() - began:.1f} s)" if began is not None else ""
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


def _plain(text: str) -> str:
    """Math in a description is TeX between $...$ (the report typesets it): here the TeX
    is kept, the dollars dropped."""
    import re

    return re.sub(r"\$([^$]+)\$", r"\1", text)


def _table(rows: list[list[str]], header: list[str]) -> str:
    widths = [max(len(str(r[i])) for r in [header, *rows]) for i in range(len(header))]
    lines = ["  ".join(str(c).ljust(w) for c, w in zip(header, widths, strict=True))]
    lines.append("  ".join("-" * w for w in widths))
    lines += ["  ".join(str(c).ljust(w) for c, w in zip(r, widths, strict=True)) for r in rows]
    return "\n".join(lines)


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
            "pass" if q.passed else "FAIL",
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
    if count == 1:
        return name, [start]
    return name, [start + (stop - start) * i / (count - 1) for i in range(count)]


def _positive(name: str, value: float | None) -> float | None:
    if value is not None and not (value > 0 and math.isfinite(value)):
        raise InputError(f"--{name} must be a positive number of seconds, got {value:g}")
    return value


def _integrator(name: str | None) -> str | None:
    if name is not None and name not in INTEGRATORS:
        raise InputError(f"unknown integrator {name!r}; valid: {', '.join(INTEGRATORS)}")
    return name


class _Parser(argparse.ArgumentParser):
    """argparse, with its usage errors reported as one line and exit code 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise InputError(message)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="dynlab",
        description="MuJoCo course lab for Housner & Hudson's Applied Mechanics: Dynamics. "
        "Simulate the textbook's systems and compare them with the closed forms.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True

    def command(name: str, help_text: str) -> argparse.ArgumentParser:
        p = sub.add_parser(name, help=help_text, description=help_text)
        p.add_argument("--json", action="store_true", help="print one JSON document only")
        return p

    command("list", "list the systems with title, book section and tags")
    p = command("show", "a system's parameters (unit, default, range, meaning) and quantities")
    p.add_argument("system")

    def simulation_options(p: argparse.ArgumentParser) -> None:
        p.add_argument(
            "--set", action="append", metavar="NAME=VALUE", help="set a parameter (repeatable)"
        )
        p.add_argument(
            "--integrator", choices=None, metavar="NAME", help=f"one of {', '.join(INTEGRATORS)}"
        )
        p.add_argument("--timestep", type=float, metavar="S", help="timestep in seconds")
        p.add_argument("--duration", type=float, metavar="S", help="simulated time in seconds")

    p = command("run", "simulate a system; print measured against predicted")
    p.add_argument("system")
    simulation_options(p)

    p = command("validate", "every system (or those named) with its convergence study")
    p.add_argument("systems", nargs="*", metavar="SYSTEM")
    p.add_argument("--report", metavar="DIR", help="also write the HTML report to DIR")

    p = command("sweep", "a system at each value of one parameter, in one batched run")
    p.add_argument("system")
    p.add_argument("--vary", required=True, metavar="NAME=START:STOP:COUNT")
    p.add_argument("--plot", metavar="FILE", help="write a plot (.png or .svg)")
    simulation_options(p)

    p = command("bench", "the engine's cost against bare mujoco.rollout, as ratios")
    p.add_argument("--repeat", type=int, default=3, help="best of N timings (default 3)")

    p = command("diagram", "a system's diagram (e.g. the rolling disk's stability diagram)")
    p.add_argument("system")
    p.add_argument("--out", required=True, metavar="FILE", help="output .png or .svg")

    p = command("check", "grade a student's functions for an exercise, with hints")
    p.add_argument("exercise", help="pendulum, tops, gyrocompass, impacts or rolling_disk")
    p.add_argument("file", help="the student's Python file defining the task functions")
    p.add_argument(
        "--time-limit",
        type=float,
        default=10.0,
        metavar="S",
        help="seconds allowed per task (default 10)",
    )

    p = command("view", "show a run in the browser (meshcat)")
    p.add_argument("system")
    simulation_options(p)
    p.add_argument("--html", metavar="FILE", help="write a self-contained offline page instead")
    p.add_argument("--live", action="store_true", help="stream an open-ended simulation")
    p.add_argument(
        "--interactive",
        action="store_true",
        help="sliders per parameter that re-simulate, with a readout",
    )
    p.add_argument("--no-browser", action="store_true", help="print the URL only")
    return parser


# ---- commands ----------------------------------------------------------------------------


def _registry():
    from labs.catalog import registry

    return registry()


def cmd_list(args: argparse.Namespace) -> int:
    systems = list(_registry())
    if args.json:
        _print_json(
            {
                "systems": [
                    {"name": s.name, "title": s.title, "section": s.section, "tags": list(s.tags)}
                    for s in systems
                ]
            }
        )
        return 0
    rows = [[s.name, s.section, s.title, ", ".join(s.tags)] for s in systems]
    print(_table(rows, ["system", "section", "title", "tags"]))
    return 0


def cmd_show(args: argparse.Namespace) -> int:
    system = _registry().get(args.system)
    parameters = [p.to_json() for p in system.parameters()]
    quantities = [
        {
            "name": q.name,
            "unit": q.unit,
            "description": q.description,
            "error_kind": q.error_kind,
            "reason": q.reason,
        }
        for q in system.quantities
    ]
    study = system.convergence
    document = {
        "name": system.name,
        "title": system.title,
        "section": system.section,
        "tags": list(system.tags),
        "model": system.model_file,
        "integrator": system.integrator,
        "notes": system.notes,
        "parameters": parameters,
        "quantities": quantities,
        "convergence": {
            "quantity": study.quantity,
            "factors": list(study.factors),
            "expected_order": study.expected_order,
            "parameter": study.parameter,
        },
    }
    if args.json:
        _print_json(document)
        return 0
    print(f"{system.name}: {system.title} (book section {system.section})")
    print(f"model: models/{system.model_file}   integrator: {system.integrator}")
    if system.notes:
        print(f"\n{_plain(system.notes)}")
    print("\nparameters:")
    print(
        _table(
            [
                [
                    p["name"],
                    p["unit"],
                    _fmt(p["default"]),
                    f"[{_fmt(p['min'])}, {_fmt(p['max'])}]",
                    _plain(p["description"]),
                ]
                for p in parameters
            ],
            ["name", "unit", "default", "range", "meaning"],
        )
    )
    print("\nquantities:")
    print(
        _table(
            [[q["name"], q["unit"], q["error_kind"], _plain(q["description"])] for q in quantities],
            ["name", "unit", "error", "meaning"],
        )
    )
    return 0


def _run_options(args: argparse.Namespace) -> dict[str, Any]:
    return {
        "integrator": _integrator(args.integrator),
        "timestep": _positive("timestep", args.timestep),
        "duration": _positive("duration", args.duration),
    }


def cmd_run(args: argparse.Namespace) -> int:
    from labs.engine import compare

    system = _registry().get(args.system)
    options = _run_options(args)
    result = compare.run(system, _parse_sets(args.set), **options)
    if args.json:
        _print_json(result.to_json())
        return 0
    print(f"{system.name}: {system.title} (book section {system.section})")
    print("parameters: " + ", ".join(f"{k}={_fmt(v)}" for k, v in result.parameters.items()))
    print(
        f"integrator {result.integrator}, timestep {result.timestep:.4g} s, "
        f"duration {result.duration:.4g} s"
    )
    print(_table(_quantity_rows(result), QUANTITY_HEADER))
    return 0


def cmd_validate(args: argparse.Namespace) -> int:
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
    from labs.engine import compare

    progress = Progress(len(systems), enabled=not args.json)
    start = time.perf_counter()
    results = []
    try:
        for system in systems:
            progress.show(system.name)
            began = time.perf_counter()
            results.append(compare.validate(system, progress=lambda label: progress.show(label)))
            verdict = "pass" if results[-1].passed else "FAIL"
            progress.step(system.name, f"validated {system.name}: {verdict} ", began)
    finally:
        progress.close()
    validated = time.perf_counter()
    passed = all(v.passed for v in results)
    document = {"passed": passed, "systems": [v.to_json() for v in results]}
    if report is not None:
        from labs.report import write_report

        report_progress = Progress(len(results), enabled=not args.json)
        try:
            write_report(
                results,
                report,
                wall_time=validated - start,
                progress=lambda label: report_progress.step(
                    label, label.replace("report: ", "report page ") + " written"
                ),
            )
        finally:
            report_progress.close()
    wall = time.perf_counter() - start
    if args.json:
        _print_json(document)
    else:
        for v in results:
            c = v.convergence
            print(f"\n{v.run.system} ({'pass' if v.passed else 'FAIL'})")
            print(_table(_quantity_rows(v.run), QUANTITY_HEADER))
            errors = ", ".join(f"{e:.2e}" for e in c.errors)
            print(
                f"convergence of {c.quantity}: errors {errors}; observed order "
                f"{c.observed_order:.2f}, expected {c.expected_order:g} "
                f"({'pass' if c.passed else 'FAIL'})"
            )
        total = sum(len(v.run.quantities) for v in results)
        good = sum(q.passed for v in results for q in v.run.quantities)
        orders = sum(v.convergence.passed for v in results)
        print("\nsummary")
        print(
            _table(
                [
                    [
                        v.run.system,
                        v.to_json()["section"],
                        f"{sum(q.passed for q in v.run.quantities)}/{len(v.run.quantities)}",
                        f"{v.convergence.observed_order:.2f}/{v.convergence.expected_order:g}",
                        "pass" if v.passed else "FAIL",
                    ]
                    for v in results
                ],
                ["system", "section", "quantities", "order", "result"],
            )
        )
        timing = (
            f"{wall:.1f} s (validation {validated - start:.1f} s, "
            f"report {start + wall - validated:.1f} s)"
            if report is not None
            else f"{wall:.1f} s"
        )
        print(
            f"{good}/{total} quantities within tolerance, {orders}/{len(results)} "
            f"convergence orders as expected, {timing}"
        )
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
    system.params({name: values[0]} | base)  # names the bad parameter before any work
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
    header = [name] + [f"{q.name} sim/pred" for q in system.quantities]
    rows = [
        [_fmt(v)] + [f"{_fmt(q.simulated)} / {_fmt(q.predicted)}" for q in r.quantities]
        for v, r in zip(values, results, strict=True)
    ]
    print(_table(rows, header))
    if plot is not None:
        print(f"plot written to {_written(args.plot, plot)}")
    return 0


def _plot_sweep(document: dict[str, Any], path: str) -> None:
    from labs.plots import sweep_figure

    sweep_figure(document, path)


def cmd_bench(args: argparse.Namespace) -> int:
    from labs.bench import benchmark

    if args.repeat < 1:
        raise InputError(f"--repeat must be at least 1, got {args.repeat}")
    rows = benchmark(_registry(), repeat=args.repeat)
    if args.json:
        total_engine = sum(r["engine_s"] for r in rows)
        total_bare = sum(r["rollout_s"] for r in rows)
        _print_json(
            {"machine": _machine(), "cases": rows, "engine_over_rollout": total_engine / total_bare}
        )
        return 0
    print(f"machine: {_machine()}")
    print(
        _table(
            [
                [
                    r["case"],
                    str(r["steps"]),
                    f"{r['rollout_s'] * 1e3:.1f}",
                    f"{r['engine_s'] * 1e3:.1f}",
                    f"{r['ratio']:.3f}",
                ]
                for r in rows
            ],
            ["case", "steps", "rollout ms", "engine ms", "engine/rollout"],
        )
    )
    total_engine = sum(r["engine_s"] for r in rows)
    total_bare = sum(r["rollout_s"] for r in rows)
    print(f"engine/rollout: {total_engine / total_bare:.3f}")
    return 0


def _machine() -> str:
    import os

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
    html_target = None
    if args.html is not None:
        from labs.output import file_target

        html_target = file_target(args.html, "--html")
    result = compare.run(system, values, **options)
    if args.interactive:
        from labs.view.interactive import serve_interactive

        serve_interactive(
            system,
            result,
            timestep=options["timestep"],
            duration=options["duration"],
            open_browser=not args.no_browser,
        )
        return 0
    if html_target is not None:
        from labs.atomic import write_text_atomically

        write_text_atomically(html_target, view.static_html(system, result))
        if args.json:
            _print_json({"system": system.name, "html": args.html})
        else:
            print(f"view written to {_written(args.html, html_target)}")
        return 0
    view.serve(system, result, open_browser=not args.no_browser, live=args.live)
    return 0


def _written(given: str, target: Any) -> str:
    """The path as given, and the file written when a symbolic link led elsewhere."""
    from pathlib import Path

    if Path(given).absolute() == target:
        return given
    return f"{given} (through the symbolic link, to {target})"


def cmd_check(args: argparse.Namespace) -> int:
    import os

    import labs.exercises as exercises
    from labs.exercises.checker import check_file

    exercise = exercises.get(args.exercise)
    if not os.path.isfile(args.file):
        raise InputError(f"no such file: {args.file!r}")
    if not (args.time_limit > 0 and math.isfinite(args.time_limit)):
        raise InputError(
            f"--time-limit must be a positive number of seconds, got {args.time_limit:g}"
        )
    progress = Progress(len(exercise.tasks), enabled=not args.json)
    reports = []
    try:
        for task in exercise.tasks:
            progress.show(task.function)
            reports += check_file(_only(exercise, task), args.file, time_limit=args.time_limit)
            progress.step(task.function)
    finally:
        progress.close()
    passed = all(r.passed for r in reports)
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


def _only(exercise: Any, task: Any) -> Any:
    import dataclasses

    return dataclasses.replace(exercise, tasks=(task,))


COMMANDS = {
    "check": cmd_check,
    "list": cmd_list,
    "show": cmd_show,
    "run": cmd_run,
    "validate": cmd_validate,
    "sweep": cmd_sweep,
    "bench": cmd_bench,
    "diagram": cmd_diagram,
    "view": cmd_view,
}


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``dynlab`` console script; returns the exit code."""
    try:
        args = build_parser().parse_args(argv)
        return COMMANDS[args.command](args)
    except DynlabError as error:
        sys.stderr.write(f"dynlab: {error}\n")
        return error.exit_code
    except KeyboardInterrupt:
        sys.stderr.write("dynlab: interrupted\n")
        return 130


if __name__ == "__main__":
    sys.exit(main())
