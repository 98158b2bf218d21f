"""The default step meets the lab's accuracy target, and --accuracy asks for another.

The simple pendulum's step solves its own period error model (phase error plus the
period shift of the amplitude RK4's energy loss removes) for 1e-6: with a step from
sqrt(g/L) alone its error was 3.6e-5 at 2.9 rad and 2.0e-4 at 3.05 rad.
"""

from __future__ import annotations

import pytest

from labs.engine import compare
from labs.engine.errors import InputError


@pytest.mark.parametrize("amplitude", [0.001, 1.0, 2.9, 3.05])
def test_the_pendulum_default_meets_one_in_a_million(registry, amplitude):
    result = compare.run(registry.get("simple_pendulum"), {"amplitude": amplitude})
    period = result.quantities[0]
    assert period.name == "period" and period.error <= 1e-6, period.error
    assert result.accuracy == 1e-6
    assert result.steps == round(result.duration / result.timestep)


def test_a_tighter_accuracy_buys_a_smaller_error(registry):
    pendulum = registry.get("simple_pendulum")
    fine = compare.run(pendulum, {"amplitude": 3.05}, accuracy=1e-8)
    assert fine.quantities[0].error <= 1e-8 and fine.accuracy == 1e-8
    # a lab without a stated target scales its step by the order of its error model
    chain = registry.get("spring_chain")
    default, tight = compare.run(chain), compare.run(chain, accuracy=1e-9)
    assert tight.steps > default.steps
    assert tight.quantities[2].error < default.quantities[2].error / 10  # omega_3


def test_accuracy_set_by_a_contact_model_is_refused(registry):
    with pytest.raises(InputError, match="contact_timeconst.*--accuracy does not apply"):
        compare.run(registry.get("rolling_incline"), accuracy=1e-8)


def test_show_and_run_state_the_target_and_its_steps(dynlab):
    shown = dynlab("show", "simple_pendulum", "--json").json()["accuracy"]
    assert shown["target"] == 1e-6 and shown["stated"] is True and shown["steps"] > 0
    ran = dynlab("run", "simple_pendulum", "--accuracy", "1e-7", "--json").json()
    assert ran["accuracy"] == 1e-7 and ran["steps"] > shown["steps"]
    both = dynlab("run", "simple_pendulum", "--accuracy", "1e-7", "--timestep", "0.01")
    assert both.code == 2 and "one of --accuracy, --timestep" in both.stderr


#: the vibration labs whose error is RK4's alone: their default step solves their
#: convergence quantity's estimate for the target (labs/vibration/common.py accuracy_step)
VIBRATION_AT_TARGET = (
    "free_vibration",
    "damping_regimes",
    "vibration_isolation",
    "seismometer",
    "accelerometer",
    "step_response",
)


@pytest.mark.parametrize("name", VIBRATION_AT_TARGET)
def test_the_vibration_labs_default_step_meets_one_in_a_million(registry, name):
    """At T/100 their errors were 5e-9 to 1.3e-7, finer than the target asks (free_vibration
    601 steps, now 362); at the target's step each reads 5e-7 to 1.1e-6, and its study
    still shows RK4's order."""
    from labs.engine.tolerance import FLOOR, SAFETY

    system = registry.get(name)
    p = system.params(None)
    quantity = system.quantity(system.convergence.quantity)
    estimate = (quantity.tolerance_at(p, system.timestep(p)) - FLOOR) / SAFETY
    assert system.accuracy == 1e-6 and estimate == pytest.approx(1e-6, rel=2e-3)
    validation = compare.validate(system)
    assert validation.passed and validation.run.accuracy == 1e-6
    error = next(q.error for q in validation.run.quantities if q.name == quantity.name)
    assert 3e-7 < error < 1.5e-6
