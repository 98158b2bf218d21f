"""What `show`, the run and `--accuracy` say of a lab's accuracy agree with its default step.

A lab whose default step is chosen to meet a target declares it (``System.accuracy``):
``default_accuracy`` is then that target, and the convergence quantity's estimate at the
default step (its tolerance over SAFETY) meets it. A lab without one states an estimate,
and `show` says so. Everywhere ``--accuracy`` applies, asking for the lab's own accuracy
gives back its default step: the error model that scales the step is the one that set it.
"""

from __future__ import annotations

import pytest
from sampling import random_points

from labs.catalog import show_document
from labs.engine.errors import InputError
from labs.engine.tolerance import FLOOR, SAFETY

#: seeded in-range points per system, beside its defaults (no run: steps only)
POINTS = 3
#: how closely a step solved for a target meets it: the vibration labs' iteration stops
#: within 1e-3 of it (labs/vibration/common.py STEP_MISS), the others solve it to rounding
MISS = 1e-3


def _points(system):
    """The defaults and seeded in-range points the lab accepts (its check refuses some)."""
    for values in [{}, *random_points(system, POINTS, seed=11)]:
        try:
            p = system.params(values)
            system.check(p)
        except InputError:
            continue
        yield values, p


def test_a_stated_target_is_what_the_default_step_meets(registry):
    stated = [s for s in registry if s.accuracy is not None]
    assert len(stated) >= 30, [s.name for s in stated]
    for system in stated:
        for values, p in _points(system):
            assert system.default_accuracy(p) == system.accuracy, (system.name, values)
        p = system.params({})
        # at the defaults the convergence quantity's own estimate (its tolerance over
        # SAFETY, the measurement's FLOOR aside) meets the target; at other points a term
        # the step cannot buy (an amplitude's shift of a frequency) may add to it
        quantity = system.quantity(system.convergence.quantity)
        tolerance = quantity.tolerance_at(p, system.timestep(p))
        bound = (SAFETY * system.accuracy + FLOOR) * (1 + MISS)
        assert tolerance <= bound, (system.name, tolerance / SAFETY)


def test_the_default_step_is_the_step_for_its_own_accuracy(registry):
    checked = 0
    for system in registry:
        if system.convergence.parameter is not None:
            continue  # the step cannot buy accuracy: --accuracy is refused
        for values, p in _points(system):
            default = system.timestep(p)
            again = system.timestep_for(p, system.default_accuracy(p))
            assert again == pytest.approx(default, rel=1e-9), (system.name, values)
            checked += 1
    assert checked > 100


def test_show_says_which_accuracy_is_a_target_and_which_an_estimate(registry, dynlab):
    for system in registry:
        shown = show_document(system)["accuracy"]
        assert shown["stated"] is (system.accuracy is not None), system.name
        assert shown["target"] == system.default_accuracy(system.params({})), system.name
    rocket = dynlab("show", "rocket")
    assert rocket.code == 0 and "2e-09 relative error of free_burnout_speed (its target)" in (
        " ".join(rocket.stdout.split())
    )
    kepler = dynlab("show", "kepler")
    assert kepler.code == 0 and "(estimated at the default step)" in " ".join(kepler.stdout.split())


def test_the_report_says_an_estimate_as_show_does(registry):
    from labs.engine import compare
    from labs.report.writer import _accuracy_row

    kepler, pendulum = registry.get("kepler"), registry.get("simple_pendulum")
    label, text = _accuracy_row(compare.run(kepler), kepler)
    assert label == "accuracy" and "estimated at the default step" in text
    label, text = _accuracy_row(compare.run(kepler, accuracy=1e-7), kepler)
    assert label == "accuracy target" and text.startswith("1e-07 relative")
    label, text = _accuracy_row(compare.run(pendulum), pendulum)
    assert label == "accuracy target" and text.startswith("1e-06 relative")
