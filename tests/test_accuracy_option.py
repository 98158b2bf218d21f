"""`--accuracy TOL`: every target a user can ask passes or is refused with its reason.

The step for a target comes from the lab's error model (``System.timestep_for``). Where the
model holds only over some steps (error constants measured at tau_p/10 to tau_p/40), a
target that asks a step outside them is refused (exit 2) naming ``--accuracy``, the valid
targets and why; where a reading needs an event on a step boundary (a pulse's end, a
contact's release, a rocket's burnout), the step is the next finer one on that grid; where
a run must reach past a reading by a few steps, it does so at the run's own step
(``System.duration_for``). Nothing here compares with a closed form the run itself could
not fail: every pass is the lab's own graded comparison at the chosen step.
"""

from __future__ import annotations

import math
import re

import pytest
from sampling import corner_points, random_points

from labs.catalog import registry
from labs.engine import compare
from labs.engine.errors import DynlabError, InputError

#: the target the report's coarser sweeps use and the brief's survey asked first
TARGET = 1e-4


def _outcome(name: str, values: dict[str, float], accuracy: float | None) -> tuple[int, str]:
    """(exit code, what failed): 0 passed, 1 a graded quantity failed, else the error's."""
    system = registry().get(name)
    try:
        result = compare.run(system, values, accuracy=accuracy)
    except DynlabError as error:
        return error.exit_code, str(error)
    failed = [f"{q.name} {q.error:.3g} > {q.tolerance:.3g}" for q in result.graded if not q.passed]
    return (1 if failed else 0), "; ".join(failed)


def test_every_system_passes_or_refuses_at_1e4() -> None:
    """At the defaults, ``--accuracy 1e-4`` passes or is refused (exit 2), for every system:
    never a failing quantity (exit 1), a flagged run (3) or an unmeasurable one (4)."""
    bad = {}
    for name in registry().names():
        code, what = _outcome(name, {}, TARGET)
        if code not in (0, 2):
            bad[name] = (code, what)
    assert not bad, bad


@pytest.mark.parametrize("accuracy", [1e-3, 1e-5])
def test_particle_labs_pass_or_refuse(accuracy: float) -> None:
    """The labs the survey found failing (kepler, rutherford, bead_on_rod, projectile,
    rocket, gas_pressure) and the aligned-step ones (impact, pulse), at 1e-3 and 1e-5."""
    names = (
        "kepler rutherford bead_on_rod projectile rocket gas_pressure struck_rod "
        "newtons_cradle rectangular_pulse"
    ).split()
    bad = {}
    for name in names:
        code, what = _outcome(name, {}, accuracy)
        if code not in (0, 2):
            bad[name] = (code, what)
    assert not bad, bad


def test_kepler_refuses_past_its_measured_steps_and_passes_at_the_limit(dynlab) -> None:
    """kepler's error constants were measured for steps up to tau_p/10: 1e-4 asks about
    tau_p/4 and is refused, naming --accuracy and the valid limit; at that limit it runs at
    tau_p/10 and passes."""
    result = dynlab("run", "kepler", "--accuracy", "1e-4")
    assert result.code == 2, result.stderr
    assert "Traceback" not in result.stderr
    assert "--accuracy" in result.stderr and "tau_p/10" in result.stderr
    limit = float(re.search(r"ask --accuracy <= ([0-9.e+-]+)", result.stderr).group(1))
    system = registry().get("kepler")
    p = system.params({})
    tau = math.sqrt(system.predict(p)["perihelion"] ** 3 / p.mu)
    # the printed limit (3 digits) rounded down, so that its step is inside the range
    run = compare.run(system, {}, accuracy=limit * (1 - 1e-3))
    assert run.timestep <= tau / 10 * (1 + 1e-9)
    assert run.timestep > tau / 10 * 0.99
    assert run.passed, [(q.name, q.error, q.tolerance) for q in run.quantities]
    # and just past the limit the refusal holds
    with pytest.raises(InputError, match="coarser than its error model"):
        compare.run(system, {}, accuracy=limit * 1.01)


def test_bead_on_rod_reads_past_its_time_at_a_coarse_step() -> None:
    """bead_on_rod's run ends two of its own steps past at_time: at 1e-3 (a step 20x the
    default) the side force's four samples are in the run and every quantity passes."""
    system = registry().get("bead_on_rod")
    for accuracy in (1e-3, 1e-4):
        run = compare.run(system, {}, accuracy=accuracy)
        assert run.timestep > 10 * system.timestep(system.params({}))
        assert run.duration >= system.params({}).at_time + run.timestep
        assert run.passed, [(q.name, q.error, q.tolerance) for q in run.quantities]


def test_aligned_steps_stay_on_their_grid() -> None:
    """A step chosen for --accuracy keeps the lab's event on a step boundary: the gas's
    contact time, the pulse's length, the impact's release in a multiple of 8 steps."""
    for name in ("gas_pressure", "rectangular_pulse", "struck_rod", "newtons_cradle", "fall"):
        system = registry().get(name)
        p = system.params({})
        event, multiple = system.step_grid(p)
        default = system.timestep(p)
        # a target off the default's grid both ways: 3x finer and (where the error model
        # allows it) about 1.7x coarser
        for estimate in (system.default_accuracy(p) / 3**4, system.default_accuracy(p) * 8):
            try:
                step = system.timestep_for(p, estimate)
            except InputError:
                continue
            cells = event / (multiple * step)
            assert abs(cells - round(cells)) < 1e-9 * cells, (name, cells)
            assert step != default


def test_default_step_is_untouched() -> None:
    """No target: the lab's own step, whatever grid or range it declares."""
    for name in ("gas_pressure", "kepler", "rocket", "struck_rod"):
        system = registry().get(name)
        p = system.params({})
        assert system.timestep_for(p, None) == system.timestep(p)


@pytest.mark.slow
def test_every_point_passes_or_refuses_at_1e4() -> None:
    """Seeded in-range points and the report sweep's grid of every system at 1e-4. A point
    that fails at the lab's own step too is tests/test_ranges.py's (the parameters', not
    the target's): it is left out here, so that this test is about --accuracy alone."""
    import numpy as np

    bad = {}
    for system in registry():
        points = random_points(system, 3, seed=7)
        if system.report_sweep is not None:
            parameter, start, stop, count = system.report_sweep
            points += [{parameter: float(v)} for v in np.linspace(start, stop, int(count))]
        for values in points:
            code, what = _outcome(system.name, values, TARGET)
            if code not in (0, 2) and _outcome(system.name, values, None)[0] in (0, 2):
                bad.setdefault(system.name, []).append((values, code, what))
    assert not bad, bad


def test_a_timestep_past_the_error_models_steps_is_refused_as_an_accuracy_is() -> None:
    """--timestep meets the same step range as --accuracy: the spherical pendulum's tilt
    holds to round-off only up to 2x its default step (85x its bound at 8x), so 4x is
    refused naming the longest step, and that step passes."""
    system = registry().get("spherical_pendulum")
    default = compare.run(system, {}).timestep
    with pytest.raises(InputError, match="error model holds for") as refusal:
        compare.run(system, {}, timestep=4 * default)
    longest = float(re.search(r"use at most ([0-9.e+-]+) s", str(refusal.value)).group(1))
    assert 1.9 * default < longest <= 2.0 * default * (1 + 1e-9)
    assert compare.run(system, {}, timestep=longest).passed


@pytest.mark.slow
@pytest.mark.parametrize("accuracy", [1e-4, 1e-6, 1e-8])
def test_forced_vibration_passes_or_refuses_down_to_1e8(accuracy: float) -> None:
    """issue 12: forced_vibration's phase failed at 1e-6 and finer (a drive frequency read
    to 1e-11 moved a phase fitted against t = 0 by 4e-9 to 9e-9 rad). Its defaults, both
    corners and seeded in-range points now pass or are refused at 1e-4, 1e-6 and 1e-8
    (the seeded points at 1e-8 cost minutes of CPU: the lightly damped ones take 9 M steps,
    so only the corners go that far)."""
    system = registry().get("forced_vibration")
    points = [{}, *corner_points(system)]
    if accuracy > 1e-8:
        points += random_points(system, 3, seed=12)
    bad = []
    for values in points:
        code, what = _outcome(system.name, values, accuracy)
        if code not in (0, 2):
            bad.append((values, code, what))
    assert not bad, bad
