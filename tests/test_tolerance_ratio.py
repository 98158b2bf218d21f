"""Every tolerance is within reach of the error it guards (issue 12: "every pass could
have failed").

For each graded quantity of every system, tolerance / error is the margin: a tolerance
100x above its error would pass a physics bug 100x the integrator's error. At the defaults
the registry's median margin is at most MEDIAN_LIMIT and no quantity's exceeds
RATIO_LIMIT unless its reason carries the marker ``bound:`` (labs/engine/tolerance.py:
BOUND) saying why a worst-case bound sits far above the typical error (round-off,
bounded as N ulps, which the typical run stays well under). A quantity reproduced exactly
(error 0) has an infinite margin and needs the marker too. The same holds at seeded random
in-range points (`pytest -m slow`).
"""

from __future__ import annotations

import math
import statistics

import pytest
from sampling import random_points

from labs.engine import compare
from labs.engine.errors import InputError
from labs.engine.tolerance import BOUND

MEDIAN_LIMIT = 10.0
RATIO_LIMIT = 100.0

#: quantities still more than RATIO_LIMIT above their error at the defaults, with no reason
#: saying why: issue 12's item 2 left open on this branch. Each is a tolerance whose
#: error model is a bound on the wrong rate (the tops' drifts seen in space), a fixed
#: idealization term far above the simulated error (the cradle's,
#: the gyrocompasses' settled state), or an error model not yet found.
#: The test fails when one is fixed (remove it here) or when another joins.
STILL_LOOSE: set[str] = set()
#: (empty: the last, pendulous_gyrocompass.period, 1.16e3x at the defaults under FLOOR, is
#: now the round-off worst cases alone, 448x, with a bound: reason; the step-independent
#: term near the poles that FLOOR held by 2.2x is the rotor's couple's round-off,
#: labs/gyrocompass/common.py _rotor_couple_roundoff)


def graded(system, result):
    quantities = {q.name: q for q in system.quantities}
    return [q for q in result.quantities if getattr(quantities[q.name], "graded", True)]


def margins(system, result) -> dict[str, float]:
    return {
        q.name: (q.tolerance / q.error if q.error > 0 else math.inf) for q in graded(system, result)
    }


def loose(system, result) -> list[str]:
    reasons = {q.name: q.reason for q in system.quantities}
    return [
        f"{system.name}.{name}"
        for name, ratio in margins(system, result).items()
        if ratio > RATIO_LIMIT and BOUND not in reasons[name]
    ]


@pytest.fixture(scope="module")
def default_runs(registry, default_validations):
    """Every system's default run (its validation's run, made once a session and shared:
    tests/default_runs.py), without its trajectories (only the quantities are read)."""
    validations = default_validations.every(registry.names())
    runs = {}
    for s in registry:
        run = validations[s.name].run
        run.trajectories = []
        runs[s.name] = (s, run)
    return runs


def test_median_margin_at_the_defaults(default_runs):
    """Was a strict xfail (median 19, then 10.04) until this round's error models (the tops,
    the torque-free body, the pendulums, Lagrange, vibration, compasses, impacts, rolling,
    particles) brought it under MEDIAN_LIMIT."""
    ratios = [r for s, result in default_runs.values() for r in margins(s, result).values()]
    finite = [min(r, 1e12) for r in ratios]
    assert statistics.median(finite) <= MEDIAN_LIMIT, statistics.median(finite)


def test_no_margin_above_the_limit_without_its_reason(default_runs):
    found = {name for s, result in default_runs.values() for name in loose(s, result)}
    assert not found - STILL_LOOSE, f"newly loose: {sorted(found - STILL_LOOSE)}"
    assert not STILL_LOOSE - found, f"now within the limit: {sorted(STILL_LOOSE - found)}"


def test_a_bound_reason_says_how(registry):
    """The marker is followed by the bound's derivation, not left bare."""
    for system in registry:
        for q in system.quantities:
            if BOUND in q.reason:
                assert len(q.reason.split(BOUND, 1)[1].strip()) > 40, (system.name, q.name)


def test_every_quantity_passes_at_the_defaults(default_runs):
    failed = [
        f"{s.name}.{q.name}"
        for s, result in default_runs.values()
        for q in graded(s, result)
        if not q.passed
    ]
    assert not failed


def loose_at_both_steps(system, values: dict, result) -> list[str]:
    """:func:`loose` at a point, each loose quantity checked again against its error at half
    the step: a tolerance is loose when it is more than RATIO_LIMIT above the error at the
    default step and at half of it. An error that vanishes at one step alone is a
    cancellation of a step-dependent part against a step-free one (Foucault's plane at a
    seeded point: RK4's (w0 h)^4/24 = -6.6e-7 against the physics gap's +6.2e-7 left 3.3e-8
    at h and 5.8e-7 at h/2), not a loose tolerance; a tolerance far above both is."""
    found = loose(system, result)
    if not found:
        return []
    half = compare.run(system, values, timestep=0.5 * result.timestep)
    errors = {q.name: q.error for q in half.quantities}
    tolerances = {q.name: q.tolerance for q in result.quantities}
    return [
        name
        for name in found
        if tolerances[name.split(".", 1)[1]] > RATIO_LIMIT * errors[name.split(".", 1)[1]]
    ]


@pytest.mark.slow
def test_margins_at_seeded_points(registry):
    """Two seeded random in-range points per system: no loose margin (at the default step
    and at half of it, :func:`loose_at_both_steps`), none failing (a point the lab refuses,
    InputError, is tests/test_ranges.py's concern)."""
    found, failed = [], []
    for system in registry:
        for values in random_points(system, 2, seed=12):
            try:
                result = compare.run(system, values)
            except InputError:
                continue
            found += [
                f"{n} at {values}"
                for n in loose_at_both_steps(system, values, result)
                if n not in STILL_LOOSE
            ]
            failed += [
                f"{system.name}.{q.name} at {values}"
                for q in graded(system, result)
                if not q.passed
            ]
    assert not failed, failed
    assert not found, found
