"""The `dynlab` tool as a user runs it: every command, the JSON contract, every bad input."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import time

import pytest

RUN_FIELDS = {"system", "parameters", "integrator", "timestep", "duration", "quantities"}
QUANTITY_FIELDS = {
    "name",
    "unit",
    "simulated",
    "predicted",
    "error",
    "error_kind",
    "tolerance",
    "passed",
}
CONVERGENCE_FIELDS = {"quantity", "timesteps", "errors", "observed_order", "expected_order"}


def test_help_answers_at_once(dynlab):
    start = time.perf_counter()
    result = dynlab("--help")
    assert result.code == 0 and "validate" in result.stdout
    # no MuJoCo, numpy or plotting import is needed to print help
    assert time.perf_counter() - start < 5


def test_list(dynlab):
    text = dynlab("list")
    assert text.code == 0 and "simple_pendulum" in text.stdout and "7.10" in text.stdout
    document = dynlab("list", "--json").json()
    entry = next(s for s in document["systems"] if s["name"] == "simple_pendulum")
    assert set(entry) >= {"name", "title", "section", "tags"}


def test_list_says_fluid_flow_is_not_a_lab_and_why(dynlab):
    text = dynlab("list").stdout
    assert "not a lab: fluid flow (book 8.4-8.8)" in " ".join(text.split())
    assert "not fluids" in " ".join(text.split())
    (fluids,) = dynlab("list", "--json").json()["out_of_scope"]
    assert fluids["section"] == "8.4-8.8" and "rigid bodies" in fluids["reason"]
    assert not any(
        s["section"].startswith("8.4") for s in dynlab("list", "--json").json()["systems"]
    )


def test_show(dynlab):
    text = dynlab("show", "simple_pendulum")
    assert text.code == 0 and "amplitude" in text.stdout and "rad" in text.stdout
    document = dynlab("show", "simple_pendulum", "--json").json()
    parameter = next(p for p in document["parameters"] if p["name"] == "amplitude")
    assert set(parameter) >= {"name", "unit", "default", "min", "max", "description"}
    assert parameter["unit"] == "rad" and parameter["max"] == 3.1
    assert {q["name"] for q in document["quantities"]} >= {"period", "period_ratio"}


def test_run_text_and_json(dynlab):
    text = dynlab("run", "simple_pendulum", "--set", "amplitude=2.0")
    assert text.code == 0 and "period" in text.stdout and "pass" in text.stdout
    result = dynlab(
        "run", "simple_pendulum", "--set", "amplitude=2.0", "--set", "length=0.5", "--json"
    )
    assert result.code == 0 and result.stderr == ""
    document = result.json()
    assert set(document) >= RUN_FIELDS
    assert document["parameters"]["amplitude"] == 2.0
    assert document["parameters"]["length"] == 0.5
    assert document["integrator"] == "RK4"
    for q in document["quantities"]:
        assert set(q) >= QUANTITY_FIELDS
        assert q["error_kind"] in ("relative", "absolute")
        assert q["passed"] is True


def test_run_options(dynlab):
    document = dynlab(
        "run",
        "simple_pendulum",
        "--integrator",
        "Euler",
        "--timestep",
        "0.001",
        "--duration",
        "9",
        "--json",
    ).json()
    assert document["integrator"] == "Euler" and document["timestep"] == 0.001
    assert document["duration"] == pytest.approx(9.0)


def test_validate_named_systems(dynlab):
    result = dynlab("validate", "simple_pendulum", "physical_pendulum", "--json")
    assert result.code == 0, result.stderr
    document = result.json()
    assert document["passed"] is True
    assert [s["system"] for s in document["systems"]] == ["simple_pendulum", "physical_pendulum"]
    for entry in document["systems"]:
        assert set(entry) >= RUN_FIELDS | {"convergence"}
        assert set(entry["convergence"]) >= CONVERGENCE_FIELDS
        assert len(entry["convergence"]["timesteps"]) == len(entry["convergence"]["errors"])
    # the slowest systems (at most five), dearest first, with the seconds they took
    slowest = document["slowest"]
    assert {s["system"] for s in slowest} == {"simple_pendulum", "physical_pendulum"}
    seconds = [s["seconds"] for s in slowest]
    assert seconds == sorted(seconds, reverse=True) and all(s > 0 for s in seconds)
    text = dynlab("validate", "simple_pendulum")
    assert text.code == 0 and "summary" in text.stdout and "observed order" in text.stdout
    assert re.search(r"^slowest: simple_pendulum \d+\.\d s$", text.stdout, re.M), text.stdout


def test_sweep_table_json_and_plot(dynlab, tmp_path):
    plot = tmp_path / "period.png"
    result = dynlab(
        "sweep", "simple_pendulum", "--vary", "amplitude=0.05:3.1:7", "--plot", str(plot), "--json"
    )
    assert result.code == 0, result.stderr
    document = result.json()
    assert document["system"] == "simple_pendulum" and document["vary"] == "amplitude"
    assert len(document["values"]) == len(document["runs"]) == 7
    assert document["values"][0] == 0.05 and document["values"][-1] == 3.1
    periods = [
        next(q for q in r["quantities"] if q["name"] == "period")["simulated"]
        for r in document["runs"]
    ]
    assert periods == sorted(periods)  # the period grows with the amplitude
    assert all(set(r) >= RUN_FIELDS for r in document["runs"])
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    svg = tmp_path / "period.svg"
    text = dynlab("sweep", "simple_pendulum", "--vary", "amplitude=0.1:1:3", "--plot", str(svg))
    assert text.code == 0 and "<svg" in svg.read_text()[:500]


def test_bench_prints_ratios(dynlab, registry):
    # two families' runs (a contact and a passive force), the study and a small sweep: the
    # whole bench is a benchmark, minutes of CPU time, not a test
    from labs.bench import family_of, representatives

    chosen = representatives(registry)
    assert {family_of(s) for s in chosen} == {family_of(s) for s in registry}
    # --min-seconds 0.3: a case's extra turns toward the median's interval stop at 4 x 0.3 s
    # a side (the default's 6 s a side timed out at load 20)
    result = dynlab(
        "bench",
        "--repeat",
        "2",
        "--min-seconds",
        "0.3",
        "--family",
        "impact",
        "--family",
        "waves",
        "--sweep-points",
        "4",
    )
    assert result.code == 0, result.stderr
    last = result.stdout.strip().splitlines()[-1]
    assert last.startswith("engine/rollout: ")
    assert float(last.split(":")[1]) > 0
    lines = result.stdout.splitlines()
    assert all(len(line) <= 80 for line in lines)
    timed = [s for s in chosen if family_of(s) in ("impact", "waves")]
    for system in timed:
        (row,) = [line for line in lines if line.startswith(f"run, {system.name}")]
        ratio, turns, simulation, cold = row.split()[-4:]
        low, high = (float(x) for x in turns.split("-"))
        assert 0 < low <= float(ratio) <= high and float(simulation) > 0 and float(cold) > 0
    assert sum(line.startswith("run, ") for line in lines) == len(timed) == 2
    assert any(line.startswith("4-point sweep of") for line in lines)  # the name may wrap
    # ... between words only: a system's name stays whole
    assert any("simple_pendulum" in line for line in lines)
    refused = dynlab("bench", "--family", "no_such_family")
    assert refused.code == 2 and "valid: accelerated_frames" in refused.stderr


@pytest.mark.parametrize(
    "args,needle",
    [
        (["run", "no_such_system"], "valid: "),
        (["show", "no_such_system"], "simple_pendulum"),
        (["run", "simple_pendulum", "--set", "colour=3"], "valid: length"),
        (["run", "simple_pendulum", "--set", "amplitude=big"], "not a number"),
        (["run", "simple_pendulum", "--set", "amplitude=4"], "[0.001, 3.1] rad"),
        (["run", "simple_pendulum", "--set", "amplitude"], "NAME=VALUE"),
        (["run", "simple_pendulum", "--integrator", "Verlet"], "RK4"),
        (["run", "simple_pendulum", "--timestep", "0"], "positive"),
        (["run", "simple_pendulum", "--timestep", "-1"], "positive"),
        (["run", "simple_pendulum", "--duration", "0"], "positive"),
        (["run", "simple_pendulum", "--timestep", "x"], "invalid float"),
        (["sweep", "simple_pendulum", "--vary", "amplitude=0:1"], "START:STOP:COUNT"),
        (["sweep", "simple_pendulum", "--vary", "amplitude=0.1:5:3"], "out of range"),
        (["sweep", "simple_pendulum", "--vary", "amplitude=0.1:1:3", "--plot", "x.pdf"], ".png"),
        (["validate", "no_such_system"], "valid: "),
        (["frobnicate"], "invalid choice"),
        (["diagram", "simple_pendulum", "--out", "x.png"], "no diagram"),
        (["run", "physical_pendulum", "--set", "pivot_offset=0.9"], "bar_length/2"),
    ],
)
def test_bad_input_is_one_line_exit_2_and_nothing_on_stdout(dynlab, args, needle):
    result = dynlab(*args, "--json") if args[0] != "frobnicate" else dynlab(*args)
    assert result.code == 2, (result.code, result.stderr)
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], result.stderr


def test_a_run_mujoco_flags_exits_3_naming_the_warning(dynlab):
    result = dynlab(
        "run", "heavy_top_steady", "--integrator", "Euler", "--timestep", "0.02", "--json"
    )
    assert result.code == 3
    assert result.stdout == ""
    assert "mjWARN_BADQ" in result.stderr and "Time =" in result.stderr


def test_json_documents_are_strict_json(dynlab):
    result = dynlab("run", "spherical_pendulum", "--json")
    json.loads(result.stdout, parse_constant=lambda name: pytest.fail(f"non-JSON {name}"))


# ---- general behaviour: help, version, widths, pipes ----------------------------------------

COMMAND_NAMES = [
    "list", "show", "run", "validate", "sweep", "bench", "diagram", "check", "view", "record"
]  # fmt: skip


def test_dynlab_alone_prints_the_help(dynlab):
    result = dynlab()
    assert result.code == 0 and result.stderr == ""
    assert result.stdout.startswith("usage: dynlab")
    assert all(name in result.stdout for name in COMMAND_NAMES)


def test_version_names_dynlab_and_the_simulator_stack(dynlab):
    from importlib import metadata

    import labs

    result = dynlab("--version")
    assert result.code == 0
    line = result.stdout.strip()
    assert line.startswith(f"dynlab {labs.__version__} (")
    assert f"mujoco {metadata.version('mujoco')}" in line
    assert f"meshcat {metadata.version('meshcat')}" in line


@pytest.mark.parametrize("command", [None, *COMMAND_NAMES])
def test_every_help_lists_the_exit_codes(command):
    from labs.cli import EXIT_CODES, build_parser

    parser = build_parser()
    if command is not None:
        parser = parser._subparsers._group_actions[0].choices[command]
    text = parser.format_help()
    for code, meaning in EXIT_CODES:
        assert f"  {code}  {meaning}" in text, (command, code)


def test_positionals_and_vary_have_help():
    from labs.cli import build_parser

    commands = build_parser()._subparsers._group_actions[0].choices
    for name, parser in commands.items():
        for action in parser._actions:
            assert action.help, f"{name}: {action.dest} has no help text"
    assert "STOP, both included exactly" in commands["sweep"].format_help()


def test_diagram_help_names_exactly_the_systems_with_a_diagram(registry):
    from labs.cli import DIAGRAM_SYSTEMS, build_parser

    assert set(DIAGRAM_SYSTEMS) == {s.name for s in registry if hasattr(s, "diagram")}
    text = build_parser()._subparsers._group_actions[0].choices["diagram"].format_help()
    assert all(name in text for name in DIAGRAM_SYSTEMS)


def _output_of(argv, capsys):
    from labs.cli import main

    code = main(argv)
    out = capsys.readouterr().out
    assert code == 0
    return out.splitlines()


@pytest.mark.parametrize("columns", [80, 120])
def test_list_and_every_show_fit_the_terminal(registry, capsys, monkeypatch, columns):
    # shutil.get_terminal_size reads COLUMNS first; without it and without a terminal it is 80
    monkeypatch.setenv("COLUMNS", str(columns))
    lines = _output_of(["list"], capsys)
    assert max(map(len, lines)) <= columns
    # the table ends at the first blank line (the out-of-scope notes follow it)
    table = lines[: lines.index("")] if "" in lines else lines
    names = {line.split()[0] for line in table[2:] if not line.startswith(" ")}
    assert names == {s.name for s in registry}  # wrapping leaves one name per system
    for system in registry:
        lines = _output_of(["show", system.name], capsys)
        assert max(map(len, lines)) <= columns, system.name
        assert all(line == line.rstrip() for line in lines)


def test_show_keeps_every_word_of_the_notes_and_meanings(capsys, monkeypatch):
    from labs.catalog import registry as load

    monkeypatch.setenv("COLUMNS", "60")
    system = load().get("heavy_top_nutation")
    words = " ".join(_output_of(["show", system.name], capsys)).split()
    text = " ".join(words)
    # the TeX of a description is shown with its dollars dropped (labs.math_text.plain)
    from labs.math_text import plain

    assert " ".join(plain(system.notes).split()) in text
    for p in system.parameters():
        assert " ".join(plain(p.description).split()) in text


def test_a_closed_pipe_ends_quietly():
    """`dynlab list | head -1`: the reader goes before the output is written."""
    import os
    import subprocess
    import sys

    process = subprocess.Popen(
        [sys.executable, "-m", "labs.cli", "list"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
    )
    process.stdout.close()
    stderr = process.stderr.read().decode()
    assert process.wait(timeout=60) == 141
    assert stderr == ""


# ---- sweep: exact ends, the table ---------------------------------------------------------------


def test_sweep_ends_are_exactly_the_values_given_for_every_parameter(registry):
    from labs.cli import evenly_spaced

    checked = 0
    for system in registry:
        for p in system.parameters():
            for start, stop in ((p.max, p.min), (p.min, p.max)):
                for count in (2, 3, 7, 64):
                    values = evenly_spaced(start, stop, count)
                    assert len(values) == count
                    assert values[0] == start and values[-1] == stop
                    assert all(p.min <= v <= p.max for v in values), (system.name, p.name)
                    assert values == sorted(values, reverse=start > stop)
            checked += 1
    assert checked > 200


def test_sweep_from_the_top_of_a_range_down_to_its_bottom(dynlab):
    result = dynlab("sweep", "simple_pendulum", "--vary", "amplitude=3.1:0.001:3", "--json")
    assert result.code == 0, result.stderr
    assert result.json()["values"] == [3.1, 1.5505, 0.001]


def test_a_refused_value_is_printed_with_all_its_digits(dynlab):
    result = dynlab("run", "simple_pendulum", "--set", "amplitude=3.1000000001")
    assert result.code == 2
    assert "3.1000000001 is out of range [0.001, 3.1] rad" in result.stderr


def test_sweep_table_has_tolerance_and_result(dynlab, monkeypatch):
    monkeypatch.setenv("COLUMNS", "120")  # a row a quantity; at 80 columns two (below)
    result = dynlab("sweep", "simple_pendulum", "--vary", "amplitude=0.5:1:2")
    assert result.code == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[0].split() == [
        "amplitude",
        "quantity",
        "unit",
        "simulated",
        "predicted",
        "error",
        "kind",
        "tolerance",
        "result",
    ]
    rows = [line.split() for line in lines[2:]]
    assert [r[0] for r in rows if r[1] == "period"] == ["0.5", "1"]
    assert all(r[-1] == "pass" for r in rows)
    assert len(rows) == 2 * 3  # every quantity at every value
    monkeypatch.setenv("COLUMNS", "80")
    narrow = dynlab("sweep", "simple_pendulum", "--vary", "amplitude=0.5:1:2").stdout.splitlines()
    assert max(map(len, narrow)) <= 80
    assert narrow[0].split() == ["amplitude", "quantity", "simulated", "error", "tolerance"] + [
        "result"
    ]
    assert narrow[1].split() == ["[unit]", "predicted", "kind"]
    pairs = [line.split() for line in narrow[3:]]
    assert [r[0] for r in pairs[0::2] if r[1] == "period"] == ["0.5", "1"]
    assert [r[0] for r in pairs[1::2]] == ["[s]", "[1]", "[1]"] * 2  # period's unit, ...
    assert all(r[-1] == "pass" for r in pairs[0::2]) and len(pairs) == 2 * 2 * 3


# ---- view --json in server mode ------------------------------------------------------------------


def test_view_json_serving_prints_one_document_with_url_and_pid():
    import os
    import signal
    import subprocess
    import sys
    import urllib.request

    process = subprocess.Popen(
        [sys.executable, "-m", "labs.cli", "view", "simple_pendulum", "--json", "--no-browser"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
    )
    try:
        lines = []
        while not lines or lines[-1] != "}\n":
            line = process.stdout.readline()
            assert line, process.stderr.read()
            lines.append(line)
        document = json.loads("".join(lines))
        assert document["system"] == "simple_pendulum" and document["mode"] == "recording"
        assert document["pid"] == process.pid
        with urllib.request.urlopen(document["url"], timeout=30) as response:
            assert response.status == 200
    finally:
        process.send_signal(signal.SIGTERM)
        process.wait(timeout=30)
    assert process.stdout.read() == ""  # nothing after the document


@pytest.mark.parametrize("columns", [80, 120])
def test_every_run_text_fits_the_terminal(
    registry, default_validations, capsys, monkeypatch, columns
):
    """``dynlab run``'s text at every system's defaults (the session's cached default runs)
    within the width, each quantity's simulated and predicted value on the page: on one row
    where it fits, else the predicted value under the simulated one."""
    from labs.cli import print_run

    monkeypatch.setenv("COLUMNS", str(columns))
    for system in registry:
        result = default_validations(system.name).run
        print_run(system, result, None)
        lines = capsys.readouterr().out.splitlines()
        assert max(map(len, lines)) <= columns, (system.name, max(lines, key=len))
        text = "\n".join(lines)
        for q in result.quantities:
            assert q.name in text, (system.name, q.name)
            for value in (q.simulated, q.predicted):
                assert f"{value:.10g}" in text, (system.name, q.name, value)


def test_a_wide_quantity_table_puts_the_predicted_value_under_the_simulated(monkeypatch):
    from labs.cli import QUANTITY_HEADER, _quantity_table

    row = ["a_long_quantity_name", "m", "-0.003681586907", "-0.003681587529"]
    row += ["6.22e-10", "abs", "3.27e-09", "pass"]
    monkeypatch.setenv("COLUMNS", "120")
    assert len(_quantity_table([row], QUANTITY_HEADER).splitlines()) == 3  # header, rule, row
    monkeypatch.setenv("COLUMNS", "80")
    title, second, rule, first, under = _quantity_table([row], QUANTITY_HEADER).splitlines()
    column = title.index("simulated")
    assert second.split() == ["[unit]", "predicted", "kind"]
    assert second.index("predicted") == column
    assert first.index("-0.003681586907") == column == under.index("-0.003681587529")
    assert under.split() == ["[m]", "-0.003681587529", "abs"]
    assert under.index("abs") == first.index("6.22e-10") == title.index("error")
    assert first.split() == ["a_long_quantity_name", "-0.003681586907", "6.22e-10"] + [
        "3.27e-09",
        "pass",
    ]


def test_an_error_on_a_terminal_is_wrapped_and_in_a_pipe_one_line():
    """The refusal's text itself is one line (scripts and tests match it); on a terminal
    dynlab wraps it to the terminal's width."""
    import fcntl
    import pty
    import struct
    import termios

    argv = [sys.executable, "-m", "labs.cli", "run", "heavy_top_steady", "--duration", "1e9"]
    env = {k: v for k, v in os.environ.items() if k != "COLUMNS"}
    env["PYTHONPATH"] = os.pathsep.join(sys.path)
    piped = subprocess.run(argv, capture_output=True, text=True, env=env, cwd="/tmp")
    assert piped.returncode == 2 and piped.stderr.count("\n") == 1
    assert len(piped.stderr) > 100  # long enough to need wrapping at 80 columns
    leader, follower = pty.openpty()
    fcntl.ioctl(follower, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 60, 0, 0))
    on_tty = subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=follower, env=env, cwd="/tmp")
    os.close(follower)
    shown = b""
    try:
        while chunk := os.read(leader, 4096):
            shown += chunk
    except OSError:  # the terminal's far side closed
        pass
    os.close(leader)
    lines = shown.decode().replace("\r", "").splitlines()
    assert on_tty.returncode == 2
    assert len(lines) > 1 and max(map(len, lines)) <= 60
    assert all(line.startswith("  ") for line in lines[1:])
    assert " ".join(line.strip() for line in lines) == piped.stderr.strip()


def test_the_bench_turns_are_rounded_outward_around_the_ratio():
    """The turns' span is printed at two decimals, the median ratio at three: rounded to
    nearest, a smallest turn of 0.9966 printed 1.00 above its median 0.997 (a CI run)."""
    from labs.cli import _outward

    assert _outward(0.9966, 1.0703) == "0.99-1.08"
    assert _outward(1.0, 1.0) == "1.00-1.00"
    low, high = (float(x) for x in _outward(0.99651, 0.99749).split("-"))
    assert low <= float(f"{0.997:.3f}") <= high
