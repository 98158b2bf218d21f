"""A run lengthened or shortened with --duration passes or is refused (issue 12).

A run shorter than the lab can be measured over is refused before it is simulated
(exit 2), naming the shortest run and why (labs/engine/budget.py ``shortest_duration``):
a lab whose readings follow its run declares the parameter that counts it
(``param(..., run_length=True)``: periods, orbits) and may be shortened to that
parameter's minimum; any other is measured over its own run alone (``System.run_covers``
says what it covers). Before, the shortest run was taken over every ``state`` parameter
at its minimum, initial conditions included, so a shorter launch angle's flight let
projectile run 1.3 s of its 2.56 s flight and fail to find the landing (exit 4), as did
bead_on_rod, escape and gas_pressure, and sleeping_top at 0.8x its run read a NaN tilt.

The drift tolerances count the run's steps (labs/engine/tolerance.py: ``run_duration``,
``default_steps``, ``roundoff_over_run``, ``run_scale``). They were counted over the
default run's length, so a run lengthened with ``--duration`` was judged against a
tolerance too tight for it: at 10x the default, dalembert's car acceleration read
9.5e-13 against 7.3e-13, kepler's energy drift 1.7e-6 against 1.5e-6 (the same runs
lengthened through the labs' own ``periods``/``orbits`` passed). Now compare.py sets the
run's length around the step's choice, the prediction and the tolerances, and a lab whose
windows are read over a run-length parameter refuses ``--duration`` (exit 2).

The registry-wide test at 3x the default duration is ``slow`` (about 100 s of CPU):
``pytest -m slow tests/test_duration.py``.
"""

from __future__ import annotations

import math

import pytest

from labs.catalog import registry as load_registry
from labs.engine import compare
from labs.engine.budget import rounded_up, shortest_duration
from labs.engine.errors import InputError
from labs.engine.tolerance import default_steps, run_duration, run_length, run_scale

SYSTEMS = [s.name for s in load_registry()]


def lengthened(system, factor: float) -> compare.RunResult:
    return compare.run(system, duration=factor * system.duration(system.params(None)))


@pytest.mark.parametrize(
    ("name", "quantity"), [("kepler", "energy_drift"), ("dalembert", "car_acceleration")]
)
def test_ten_times_the_default_duration_passes_with_a_tolerance_for_its_length(
    registry, name, quantity
):
    system = registry.get(name)
    default, long = compare.run(system), lengthened(system, 10)
    assert long.steps >= 10 * (default.steps - 1)
    failing = [f"{q.name} {q.error:.3g} > {q.tolerance:.3g}" for q in long.graded if not q.passed]
    assert not failing, failing
    # the drift's tolerance grew with the run: kepler's linearly in the orbits (N C h^4),
    # dalembert's worst-case rounding of the speed, eps a (N/4 + 4), linear in N beside the
    # increments' flat 4 eps a, and the bob's reaction 24 (m/M) L sin(A)/T^2, falling as 1/T^2
    before = next(q for q in default.quantities if q.name == quantity).tolerance
    after = next(q for q in long.quantities if q.name == quantity).tolerance
    grown = 10.0 if name == "kepler" else _dalembert_growth(system, default, long)
    assert after / before == pytest.approx(grown, rel=0.01)


def _dalembert_growth(system, default: compare.RunResult, long: compare.RunResult) -> float:
    from labs.accelerated_frames.dalembert import MASS_RATIO
    from labs.engine.tolerance import EPS

    p = system.params(None)
    reaction = 24 * MASS_RATIO * p.length * math.sin(p.amplitude)

    def bound(result: compare.RunResult) -> float:
        duration = result.steps * result.timestep
        return EPS * p.acceleration * (result.steps / 4 + 4) + reaction / duration**2

    return bound(long) / bound(default)


def test_the_default_duration_given_explicitly_changes_nothing(registry):
    system = registry.get("kepler")
    p = system.params(None)
    own, asked = compare.run(system), compare.run(system, duration=system.duration(p))
    assert [q.to_json() for q in own.quantities] == [q.to_json() for q in asked.quantities]
    assert (own.timestep, own.steps) == (asked.timestep, asked.steps)


def test_the_run_length_is_seen_only_inside_its_block(registry):
    system = registry.get("kepler")
    p = system.params(None)
    dt = system.timestep(p)
    assert run_scale(p) == 1.0 and run_duration(p) == system.duration(p)
    with run_length(3 * system.duration(p)):
        assert run_scale(p) == pytest.approx(3.0)
        assert default_steps(p, dt) == math.ceil(3 * system.duration(p) / dt - 1e-9)
        assert run_duration(p) == 3 * system.duration(p)
    assert run_scale(p) == 1.0 and default_steps(p, dt) == compare.run(system).steps


def test_a_lab_reading_its_windows_over_a_length_parameter_refuses_duration(dynlab):
    result = dynlab("run", "bicycle_free_runs", "--duration", "120", "--json")
    assert result.code == 2, result.stderr
    message = result.stderr.strip()
    assert "\n" not in message and "Traceback" not in message
    assert "--duration 120 s" in message and "duration_s (8 to 30 s" in message
    assert "--set duration_s=" in message
    # its own length given as --duration is the lab's run, not refused
    assert dynlab("run", "bicycle_free_runs", "--duration", "12", "--json").code == 0


#: the labs that refuse --duration, and the parameter their message names instead (None:
#: the run's length is the lab's own physics, which the message names)
REFUSING = {
    "bicycle_free_runs": "duration_s",
    "rolling_incline": "duration_s",
    "phase_portrait": "periods",
    "pendulum_similarity": "periods",
    "thrown_pair": None,
}


@pytest.mark.parametrize("name", sorted(REFUSING))
def test_a_lab_judged_over_its_own_length_refuses_another(registry, name):
    system = registry.get(name)
    own = system.duration(system.params(None))
    for factor in (10.0, 0.999):
        with pytest.raises(InputError) as refused:
            compare.run(system, duration=factor * own)
        message = str(refused.value)
        assert "\n" not in message and message.startswith(f"--duration {factor * own:g} s")
        parameter = REFUSING[name]
        assert (f"--set {parameter}=" in message) if parameter else "its run is" in message
    assert compare.run(system, duration=own).passed


def test_only_the_labs_that_say_so_refuse_a_duration(registry):
    declared = {s.name for s in registry if s.length_parameter is not None or s.duration_fixed_by}
    assert declared == set(REFUSING)


@pytest.mark.slow
@pytest.mark.parametrize("name", SYSTEMS)
def test_three_times_the_default_duration_passes_or_is_refused(registry, name):
    system = registry.get(name)
    try:
        result = lengthened(system, 3)
    except InputError as error:
        message = str(error)
        assert "\n" not in message and "duration" in message, message
        return
    failing = [f"{q.name} {q.error:.3g} > {q.tolerance:.3g}" for q in result.graded if not q.passed]
    assert not failing, failing


def refused_or_passed(system, duration: float) -> str:
    """'refused: <message>' or 'passed'; a failing, unmeasurable or NaN run fails the test."""
    try:
        result = compare.run(system, duration=duration)
    except InputError as error:
        return f"refused: {error}"
    failing = [f"{q.name} {q.error:.3g} > {q.tolerance:.3g}" for q in result.graded if not q.passed]
    assert not failing, failing
    unread = [q.name for q in result.quantities if not math.isfinite(q.simulated)]
    assert not unread, f"{system.name} at --duration {duration:g} s read NaN: {unread}"
    return "passed"


@pytest.mark.parametrize("name", SYSTEMS)
def test_a_shorter_duration_is_refused_naming_the_shortest_run_or_passes(registry, name):
    """Just below the shortest run and at 0.5, 0.1 and 0.01 of the default: refused before
    the run, in one line naming the shortest run, or passes (about 2.5 s of CPU for all)."""
    system = registry.get(name)
    p = system.params(None)
    own = system.duration(p)
    shortest, _ = shortest_duration(system, p)
    assert shortest <= own
    below = refused_or_passed(system, 0.999 * shortest)
    assert below.startswith("refused: "), f"{name} ran below its shortest run {shortest:g} s"
    for factor in (0.5, 0.1, 0.01):
        outcome = refused_or_passed(system, factor * own)
        assert outcome == "passed" or factor * own < shortest * (1 - 1e-9), outcome
        if outcome != "passed":
            message = outcome.removeprefix("refused: ")
            assert "\n" not in message
            if system.length_parameter is None and not system.duration_fixed_by:
                assert f"too short to measure {name}" in message, message
                least = rounded_up(shortest)
                assert f"at least {least} s" in message, message
                assert f"--duration {least} or longer" in message, message
                assert float(least) >= shortest


@pytest.mark.slow
@pytest.mark.parametrize("name", SYSTEMS)
def test_the_shortest_run_passes(registry, name):
    """At the shortest run the refusal names, every system passes (about 9 s of CPU)."""
    system = registry.get(name)
    assert refused_or_passed(system, shortest_duration(system, system.params(None))[0]) == (
        "passed"
    )


@pytest.mark.parametrize(
    ("name", "factor"),
    [
        ("bead_on_rod", 0.5),
        ("escape", 0.5),
        ("gas_pressure", 0.9),
        ("projectile", 0.5),
        ("sleeping_top", 0.8),
    ],
)
def test_the_runs_that_failed_to_measure_are_refused_before_running(registry, dynlab, name, factor):
    """Were exit 4 (bead_on_rod, escape, gas_pressure, projectile) or a NaN tilt
    (sleeping_top): now exit 2 saying what the run must cover and its length."""
    system = registry.get(name)
    own = system.duration(system.params(None))
    result = dynlab("run", name, "--duration", f"{factor * own:.6g}", "--json")
    assert result.code == 2 and result.stdout == "", (result.code, result.stderr)
    message = result.stderr.strip()
    assert "\n" not in message and "Traceback" not in message
    assert f"the run must last at least {rounded_up(own)} s at these parameters: " in message
    assert system.run_covers in message


def test_a_run_length_parameter_names_its_minimum(dynlab):
    result = dynlab("run", "simple_pendulum", "--duration", "1")
    assert result.code == 2
    message = result.stderr.strip()
    assert "the run must last at least 2.14 s, periods = 1 (number of periods simulated)" in (
        message
    )
    assert "--duration 2.14 or longer" in message
    # the limit as printed is measured: one period (2.1395 s) at the default amplitude
    assert dynlab("run", "simple_pendulum", "--duration", "2.14").code == 0


def test_the_shortest_run_is_counted_at_the_runs_own_step(registry):
    """A lab that pads its run by steps past its reading (bead_on_rod: at_time + 2 dt)
    needs a longer run at a coarser --accuracy: its default 2.05 s left the four samples
    around at_time outside the run (exit 4); now refused naming the run at that step."""
    system = registry.get("bead_on_rod")
    p = system.params(None)
    dt = system.timestep_for(p, 1e-4)
    assert dt > system.timestep(p)
    needed = shortest_duration(system, p, dt)[0]
    assert needed == pytest.approx(p.at_time + 2 * dt)
    with pytest.raises(InputError, match=f"at least {rounded_up(needed)} s"):
        compare.run(system, duration=system.duration(p), accuracy=1e-4)
    assert compare.run(system, duration=float(rounded_up(needed)), accuracy=1e-4).passed
