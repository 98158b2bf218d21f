"""A run lengthened with --duration passes or is refused (issue 12).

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
    # dalembert's random walk of the speed's round-off as sqrt(N)
    before = next(q for q in default.quantities if q.name == quantity).tolerance
    after = next(q for q in long.quantities if q.name == quantity).tolerance
    grown = {"kepler": 10.0, "dalembert": 10**0.5}[name]
    assert after / before == pytest.approx(grown, rel=0.01)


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
