"""A convergence study's verdict off the defaults (issue 12): where its ladder starts, and
when an order above the expected one passes.

labs/engine/asymptotic.py moves a timestep ladder finer until the lab's own error model
is asymptotic over it; labs/engine/compare.py's ``order_verdict`` passes an order above
expected + ORDER_SLACK only with every rung's error under that rung's tolerance. Both
must still fail a wrong closed form and a wrong integrator: those are injected here.
"""

from __future__ import annotations

import math

import pytest
from sampling import random_points

from labs.engine import asymptotic, compare
from labs.engine.errors import InputError

#: the seeded point (seed 0, its second of 4) of the spinning rod whose study reads order
#: 4.91 of 4, every rung at 0.01-0.07 of its tolerance: the fastest spin is set by the
#: swing's extreme radius, where RK4's error is its amplitude's, h^5, the h^4 one a phase
ROD_POINT = (0, 1)


def _rod_point(registry):
    system = registry.get("masses_on_spinning_rod")
    seed, index = ROD_POINT
    return system, dict(random_points(system, 4, seed=seed)[index])


def test_verdict_rules_on_numbers():
    """Order within the slack: "order"; above it with every rung under its tolerance:
    "within tolerance"; above it with a rung over, or below the slack at all: fail."""
    h = [8.0, 4.0, 2.0, 1.0]
    fourth = [1e-6 * x**4 for x in h]
    fifth = [1e-7 * x**5 for x in h]
    loose = [10 * e for e in fourth]
    assert compare.order_verdict(compare.observed_order(h, fourth), 4, fourth, loose) == "order"
    assert compare.order_verdict(5.0, 4, fifth, loose) == "within tolerance"
    over = loose[:-1] + [fifth[-1] / 2]
    assert compare.order_verdict(5.0, 4, fifth, over) == ""
    assert compare.order_verdict(3.5, 4, fourth, loose) == ""
    assert compare.order_verdict(math.nan, 4, fourth, loose) == ""


def test_an_order_above_expected_passes_within_tolerance(registry):
    system, values = _rod_point(registry)
    result = compare.convergence(system, values)
    assert result.observed_order > result.expected_order + compare.ORDER_SLACK, result
    assert result.passed and result.passed_by == "within tolerance", result
    assert all(e < t for e, t in zip(result.errors, result.tolerances, strict=True))
    assert result.to_json()["passed_by"] == "within tolerance"


def test_a_closed_form_off_by_1e_4_fails_the_study(registry, monkeypatch):
    """The closed form scaled by 1 + 1e-4 during the study: a floor of 1e-4 under every
    rung's error, over the finer rungs' tolerances, flattens the slope."""
    system, values = _rod_point(registry)
    kind = type(system)
    original = kind.predict_study

    def off(self, p, measured):
        return original(self, p, measured) * (1 + 1e-4)

    monkeypatch.setattr(kind, "predict_study", off)
    result = compare.convergence(system, values)
    assert not result.passed, result
    assert result.observed_order < result.expected_order - compare.ORDER_SLACK, result


def test_a_first_order_integrator_fails_the_study(registry):
    """MuJoCo's Euler (semi-implicit, order 1 to 2) on the same ladder: its errors are far
    over RK4's tolerances and its order far under 4."""
    system, values = _rod_point(registry)
    result = compare.convergence(system, values, integrator="Euler")
    assert not result.passed, result
    assert result.observed_order < 2.5, result


def test_free_vibration_ladder_moves_into_rk4s_asymptotic_range(registry):
    """At a seeded point (zeta 0.359, w_n 0.28 rad/s) the damped frequency's h^4 and h^6
    terms compete on the default ladder (2, 1, 1/2, 1/4) x h: RK4's exact ln T4(h lambda)/h
    has slope 3.06 there (the run read 2.69, coarsest rung at w h = 0.32). One halving
    brings the model to 3.77; the study reads 3.75, by its order."""
    system = registry.get("free_vibration")
    values = dict(random_points(system, 4, seed=0)[0])
    assert values["damping_ratio"] == pytest.approx(0.3589, abs=1e-4)
    p = system.params(values)
    assert system.convergence_at(p).factors == (1.0, 0.5, 0.25, 0.125)
    result = compare.convergence(system, values)
    assert result.passed_by == "order", result


def test_no_ladder_moves_at_the_defaults(registry):
    """The rule moves no lab's ladder at its defaults (validate's studies unchanged): the
    study each lab runs there (its ``convergence_at``, the rule by default; the spinning
    rod keeps its declared ladder, its error model being of mixed order) is the declared
    one."""
    moved = []
    for system in registry:
        p = system.params(None)
        if system.convergence_at(p) != system.convergence:
            moved.append(system.name)
    assert not moved, moved


def test_a_moved_ladder_under_the_floor_is_refused(registry):
    """A ladder the rule would move to where its finest rung's estimate is under the
    measurement floor is refused, naming the timestep: free_vibration's seeded point with
    the coarsest asymptotic step set 64x finer than its ladder."""
    system = registry.get("free_vibration")
    p = system.params(dict(random_points(system, 4, seed=0)[0]))
    study = system.convergence
    longest = system.timestep(p) * max(study.factors) / 2**asymptotic.HALVINGS
    with pytest.raises(InputError, match="timestep"):
        asymptotic.asymptotic_study(system, p, study, longest=longest / 1e3)


def test_bead_reading_is_a_sample_many_steps_in_on_every_rung(registry):
    """bead_on_rod's step divides at_time into a multiple of 8 steps, at least 64: at_time
    is a sample on every rung (4, 2, 1, 1/2) x h, 16 or more steps in on the coarsest. At
    the defaults the step is 1/40 s, as before."""
    system = registry.get("bead_on_rod")
    assert system.timestep(system.params(None)) == 1 / 40
    for values in random_points(system, 4, seed=1):
        p = system.Params(**values)  # the step's rule alone: some are off the rod
        h = system.timestep(p)
        for factor in system.convergence.factors:
            steps = p.at_time / (h * factor)
            assert abs(steps - round(steps)) < 1e-9 * steps and steps >= 16


def test_bead_study_is_refused_where_its_error_is_round_off(registry):
    """The two seeded points whose studies read 5.90 and 2.77 (w t = 0.0126 and 0.0074:
    the step had been twice at_time, the rungs 1 to 8 steps in): 64 steps in, RK4's error
    of the distance is under 10x round-off on the finest rung; the study is refused
    naming at_time and the rate, the run is not."""
    system = registry.get("bead_on_rod")
    for values in random_points(system, 4, seed=0)[:2]:
        p = system.params(values)
        with pytest.raises(InputError, match="rate = .* at_time = .*round-off"):
            system.convergence_at(p)
        assert compare.run(system, values).passed
