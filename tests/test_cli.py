"""The `dynlab` tool as a user runs it: every command, the JSON contract, every bad input."""

from __future__ import annotations

import json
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
    text = dynlab("validate", "simple_pendulum")
    assert text.code == 0 and "summary" in text.stdout and "observed order" in text.stdout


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


def test_bench_prints_ratios(dynlab):
    result = dynlab("bench", "--repeat", "1")
    assert result.code == 0, result.stderr
    last = result.stdout.strip().splitlines()[-1]
    assert last.startswith("engine/rollout: ")
    assert float(last.split(":")[1]) > 0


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
