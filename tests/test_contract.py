"""The result contract: graded and informational quantities, exit codes, counts as integers,
and a result that carries what it needs (its section) without the registry."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from labs.engine import compare
from labs.engine.errors import EXIT_CODES, InputError, MeasurementFailed


def _quantity(name: str, error: float, *, graded: bool) -> compare.QuantityResult:
    return compare.QuantityResult(
        name=name,
        unit="1",
        simulated=1.0 + error,
        predicted=1.0,
        error=error,
        error_kind="relative",
        tolerance=1e-3,
        passed=error <= 1e-3,
        graded=graded,
    )


def test_an_informational_quantity_never_counts():
    """A run whose only failure is informational passes; a graded failure fails it."""
    result = compare.RunResult(
        system="x",
        parameters={},
        integrator="RK4",
        timestep=1e-3,
        duration=1.0,
        quantities=[_quantity("graded", 1e-4, graded=True), _quantity("gap", 0.5, graded=False)],
    )
    assert result.passed and [q.name for q in result.graded] == ["graded"]
    assert [q.verdict for q in result.quantities] == ["pass", "info"]
    assert result.to_json()["passed"] is True
    assert [q["graded"] for q in result.to_json()["quantities"]] == [True, False]
    result.quantities[0] = _quantity("graded", 0.5, graded=True)
    assert not result.passed and result.quantities[0].verdict == "FAIL"


def test_run_json_carries_graded_and_section(dynlab, registry):
    out = dynlab("run", "struck_ball", "--json")
    assert out.code == 0, out.stderr
    document = out.json()
    assert document["section"] == registry.get("struck_ball").section == "7.11"
    graded = {q["name"]: q["graded"] for q in document["quantities"]}
    assert graded == {
        "deceleration": True,
        "roll_start_time": True,
        "rolling_speed": True,
        "sliding_depth": True,
        "speed_ratio": False,
    }
    # every field of a quantity is still there (fields are only added)
    for q in document["quantities"]:
        assert set(q) >= {
            "name",
            "unit",
            "simulated",
            "predicted",
            "error",
            "error_kind",
            "tolerance",
            "passed",
            "reason",
            "description",
        }


def test_run_text_marks_informational_rows(dynlab):
    out = dynlab("run", "struck_ball")
    assert out.code == 0, out.stderr
    row = next(line for line in out.stdout.splitlines() if line.startswith("speed_ratio"))
    assert row.split()[-1] == "info"
    assert "informational" in out.stdout


def test_show_says_which_quantities_count_and_which_parameters_are_counts(dynlab):
    out = dynlab("show", "sleeping_top", "--json")
    document = out.json()
    integers = {p["name"] for p in document["parameters"] if p["integer"]}
    assert integers == {"sweep_points"}
    assert all(q["graded"] for q in document["quantities"])
    text = dynlab("show", "sleeping_top").stdout
    row = next(line for line in text.splitlines() if line.startswith("sweep_points"))
    assert row.split()[2] == "12" and "(whole number)" in row
    info = dynlab("show", "rolling_incline").stdout
    row = next(line for line in info.splitlines() if line.startswith("sphere_inertia_ratio"))
    assert " info " in row


@pytest.mark.parametrize(
    ("system", "parameter"),
    [
        ("sleeping_top", "sweep_points"),
        ("rolling_disk_stability", "sweep_points"),
        ("bouncing_ball", "bounces"),
        ("newtons_cradle", "n_balls"),
    ],
)
def test_a_count_must_be_a_whole_number(registry, system, parameter):
    lab = registry.get(system)
    spec = next(p for p in lab.parameters() if p.name == parameter)
    assert spec.integer
    fraction = spec.min + 0.5
    with pytest.raises(InputError, match=rf"{parameter} must be a whole number, got {fraction:g}"):
        lab.params({parameter: fraction})
    lab.params({parameter: float(int(spec.default))})  # a whole number is accepted


def test_a_fractional_count_on_the_command_line_exits_2(dynlab):
    out = dynlab("run", "rolling_disk_stability", "--set", "sweep_points=195.774")
    assert out.code == 2
    assert out.stderr.strip() == "dynlab: sweep_points must be a whole number, got 195.774"


def test_run_exits_1_when_a_graded_quantity_fails(dynlab):
    """Euler at the RK4-derived step misses the RK4-derived tolerances: a real failure."""
    out = dynlab("run", "simple_pendulum", "--integrator", "Euler")
    assert out.code == 1 and "FAIL" in out.stdout
    out = dynlab("run", "simple_pendulum", "--integrator", "Euler", "--json")
    assert out.code == 1 and out.json()["passed"] is False


def _period_without_crossings(trajectories, p):
    """The pendulum's own crossing finder, handed a record too short to hold two
    crossings: the measurement error a user meets when a run shows too little motion."""
    from labs.engine import measure

    t = trajectories[0].time[:3]
    return {"period": measure.period(measure.crossings(t, np.cos(t)))}


def test_a_quantity_that_cannot_be_measured_exits_4_naming_the_stage(registry, monkeypatch, capsys):
    """A run too short to measure is refused before any simulation (exit 2); a
    measurement that still fails on what the run shows is exit 4, naming the stage."""
    from labs import cli

    monkeypatch.setattr(registry.get("simple_pendulum"), "measure", _period_without_crossings)
    code = cli.main(["run", "simple_pendulum"])
    out = capsys.readouterr()
    assert code == 4 and out.out == ""
    message = out.err.strip()
    assert message.startswith("dynlab: simple_pendulum: could not measure"), message
    assert "--duration" in message and "Traceback" not in out.err


def test_a_run_too_short_to_measure_is_refused_before_simulating(dynlab):
    out = dynlab("run", "simple_pendulum", "--duration", "0.01")
    assert out.code == 2 and out.stdout == ""
    assert "too short to measure simple_pendulum" in out.stderr


def test_measurement_failed_is_not_a_simulation_failure(registry, monkeypatch):
    monkeypatch.setattr(registry.get("simple_pendulum"), "measure", _period_without_crossings)
    with pytest.raises(MeasurementFailed) as caught:
        compare.run(registry.get("simple_pendulum"))
    assert caught.value.exit_code == 4 != 3


def test_help_lists_the_exit_codes(dynlab):
    out = dynlab("--help")
    assert out.code == 0
    text = " ".join(out.stdout.split())
    for code, meaning in EXIT_CODES:
        assert f"{code} {' '.join(meaning.split())}" in text
    assert [code for code, _ in EXIT_CODES] == [0, 1, 2, 3, 4]


def test_a_result_needs_no_registry_for_its_section(registry):
    """The validation document takes the section from the result itself."""
    system = registry.get("simple_pendulum")
    run = compare.run(system, {"periods": 1.0})
    study = compare.ConvergenceResult("period", [1.0], [1.0], math.nan, 4.0, False)
    renamed = dataclasses.replace(run, system="not_in_any_registry", section="9.99")
    document = compare.ValidationResult(renamed, study).to_json()
    assert document["section"] == "9.99" and document["system"] == "not_in_any_registry"
    json.dumps(document)
