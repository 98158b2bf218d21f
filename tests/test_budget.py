"""The engine's one budget and its refusals (labs/engine/budget.py), through the tool.

Each refused case is exit 2 with one line naming the budget and what to lower, nothing on
stdout and no half-written output; the check runs before any simulation (a run of the
refused size would take minutes and gigabytes): test_the_budget_is_checked_before_any_
simulation replaces the simulator with one that fails if called.
"""

from __future__ import annotations

import pytest

from labs.engine import budget, compare
from labs.engine.errors import InputError

HEAVY = ["--set", "spin=2000", "--set", "tilt=3.0"]


def refused(result) -> str:
    assert result.code == 2, (result.code, result.stderr[-2000:])
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    return lines[0]


def test_a_run_over_the_budget_names_it_and_what_to_lower(dynlab):
    line = refused(dynlab("run", "heavy_top_steady", *HEAVY, "--set", "periods=20", "--json"))
    assert "30.8 M steps x 1 case" in line
    assert "the budget is 2 GB" in line
    # the parameters that lengthen the run are named from the lab's own time scales
    assert "lower" in line and "spin" in line and "periods" in line
    assert "raise --timestep" in line


def test_a_sweep_is_checked_as_one_batch(registry):
    system = registry.get("heavy_top_steady")
    points = [{"spin": 2000.0, "tilt": 3.0, "arm": 0.03 + 0.02 * i / 63} for i in range(64)]
    with pytest.raises(InputError, match="x 64 cases"):
        compare.run_many(system, points)


def test_validate_and_view_go_through_the_same_budget(registry, dynlab, tmp_path):
    with pytest.raises(InputError, match="needs 42.7 M steps.*budget is"):
        compare.validate(registry.get("simple_pendulum"), accuracy=1e-30)
    page = tmp_path / "view.html"
    line = refused(
        dynlab("view", "heavy_top_steady", *HEAVY, "--set", "periods=20", "--html", str(page))
    )
    assert "budget" in line and not page.exists()


@pytest.mark.parametrize("options", [{"duration": 1e9}, {"duration": 1e308}, {"timestep": 1e-300}])
def test_absurd_lengths_are_refused_not_tracebacks(registry, options):
    with pytest.raises(InputError, match="budget is"):
        compare.run(registry.get("simple_pendulum"), **options)


def test_a_timestep_coarse_against_the_time_scale_is_refused(registry, dynlab):
    line = refused(dynlab("run", "forced_vibration", "--timestep", "1e3", "--json"))
    assert "coarse" in line and "default step is 0.01 s" in line
    # 30x the default still runs (RK4 stays stable): the limit is not below what works
    compare.run(registry.get("forced_vibration"), timestep=0.3)


def test_a_duration_too_short_to_measure_is_refused(registry):
    with pytest.raises(InputError, match="too short to measure spring_chain: .* at least"):
        compare.run(registry.get("spring_chain"), duration=1e-6)
    # the shortest run its own ranges allow (periods = 4 of the slowest mode) is not refused
    system = registry.get("spring_chain")
    compare.run(system, duration=system.duration(system.params({"periods": 4.0})))


def test_the_budget_is_checked_before_any_simulation(registry, monkeypatch):
    system = registry.get("heavy_top_steady")

    def no_simulation(*args, **kwargs):
        raise AssertionError("simulated a batch over the budget")

    monkeypatch.setattr(compare, "simulate", no_simulation)
    with pytest.raises(InputError, match="budget"):
        compare.run(system, {"spin": 2000.0, "tilt": 3.0, "periods": 20.0})
    # the largest in-range default run fits: 3.08 M steps of the top, under both budgets
    p = system.params({"spin": 2000.0, "tilt": 3.0})
    nstep = system.duration(p) / system.timestep(p)
    assert 2.5e6 < nstep < budget.STEPS_BUDGET


def test_the_recorded_size_counts_every_case_and_step():
    assert budget.recorded_bytes(999, 2, 10) == 1000 * 2 * 10 * 8
