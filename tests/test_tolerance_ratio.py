"""Every tolerance is within reach of the error it guards (issue 12: "every pass could
have failed").

For each graded quantity of every system, tolerance / error is the margin: a tolerance
100x above its error would pass a physics bug 100x the integrator's error. At the defaults
the registry's median margin is at most MEDIAN_LIMIT and no quantity's exceeds
RATIO_LIMIT unless its reason carries the marker ``bound:`` (labs/engine/tolerance.py:
BOUND) saying why a worst-case bound sits far above the typical error (round-off,
bounded as N ulps, which the typical run stays well under). The same holds at seeded random
in-range points (`pytest -m slow`).

An error of exactly 0 has no margin (tolerance/0 is not a size): MuJoCo's value and the
closed form rounded alike (a compiled mass property, a sum of exact float64 terms), or a
yes-or-no outcome the run and the theory agree on. Such readings are left out of the
margins, and counted, not hidden: at the defaults they are the quantities listed in
EXACT_AT_THE_DEFAULTS, each with why it can be exact and what would make it fail; at the
defaults and at the seeded points they are at most EXACT_SHARE_LIMIT of the graded readings.
"""

from __future__ import annotations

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


#: the share of graded readings whose error may be exactly 0: measured 10 of 288 (3.5 %) at
#: the defaults, 15 of 349 (4.3 %) at the slow test's seeded points (5 of them the inertia
#: lab's, whose mass properties round alike at 6 % to 43 % of its points, the box's moments
#: the most: 1290 of 3000 random points; 6 the bicycle's outcomes); a registry where a
#: tenth of the readings cannot show an error would be grading too little
EXACT_SHARE_LIMIT = 0.1

#: graded quantities whose error at the defaults is exactly 0, and why it can be: each still
#: fails if its physics or its model were wrong (what would, in brackets). The test fails
#: when one leaves the list or another joins.
EXACT_AT_THE_DEFAULTS = {
    # an outcome, 0 or 1 (the bicycle falling where the linear theory says it stays up)
    "bicycle_free_runs.slow_fell": "outcome",
    "bicycle_free_runs.stable_fell": "outcome",
    "bicycle_free_runs.fast_fell": "outcome",
    # a frictionless contact's tangential impulse is 0 to the bit (any friction on the
    # smooth pair); the Coulomb cone's excess is 0 while |f_t| <= mu f_n holds at every step
    # (the solver leaving the cone)
    "oblique_impact.smooth_tangential_change": "no tangential force",
    "oblique_impact.coulomb_excess": "inside the cone",
    # compiled mass properties: a few float64 products, rounded alike on both sides
    # (a wrong size, density or parallel-axis shift in the model)
    "inertia.composite_centre_x": "rounded alike",
    "spring_chain.mass_matrix_error": "rounded alike",
    "physical_pendulum.inertia_about_pivot": "rounded alike",
    "gyroscope.axial_inertia": "rounded alike",
    # the drift is RK4's fixed point and the turns are counted where the gyration adds
    # nothing to x (a wrong E/B or a field left out)
    "charged_particle.drift_speed": "fixed point",
}


def graded(system, result):
    quantities = {q.name: q for q in system.quantities}
    return [q for q in result.quantities if getattr(quantities[q.name], "graded", True)]


def margins(system, result) -> dict[str, float]:
    """tolerance / error of each graded quantity, the exact readings (:func:`exact`) left
    out."""
    return {q.name: q.tolerance / q.error for q in graded(system, result) if q.error > 0}


def exact(system, result) -> list[str]:
    """The graded quantities whose error is exactly 0, as ``system.quantity``."""
    return [f"{system.name}.{q.name}" for q in graded(system, result) if q.error == 0]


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
    particles) brought it under MEDIAN_LIMIT. Over the readings that are not exact: 5.83 over
    278 on a0db4ca (5.95 while the 10 exact ones counted, as 1e12 each)."""
    ratios = [r for s, result in default_runs.values() for r in margins(s, result).values()]
    assert statistics.median(ratios) <= MEDIAN_LIMIT, statistics.median(ratios)


def test_exact_readings_at_the_defaults_are_the_listed_few(default_runs):
    """Errors of exactly 0 are left out of the margins: they are the listed ones, each with
    why it can be exact, and a minority of the readings."""
    found = {name for s, result in default_runs.values() for name in exact(s, result)}
    assert not found - set(EXACT_AT_THE_DEFAULTS), (
        f"newly exact: {sorted(found - set(EXACT_AT_THE_DEFAULTS))}"
    )
    assert not set(EXACT_AT_THE_DEFAULTS) - found, (
        f"no longer exact: {sorted(set(EXACT_AT_THE_DEFAULTS) - found)}"
    )
    readings = sum(len(graded(s, result)) for s, result in default_runs.values())
    assert len(found) <= EXACT_SHARE_LIMIT * readings, (len(found), readings)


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
    at h and 5.8e-7 at h/2; an error of exactly 0 at h/2 alone is one too), not a loose
    tolerance; a tolerance far above both is."""
    found = loose(system, result)
    if not found:
        return []
    half = compare.run(system, values, timestep=0.5 * result.timestep)
    errors = {q.name: q.error for q in half.quantities}
    tolerances = {q.name: q.tolerance for q in result.quantities}
    return [
        name
        for name in found
        if 0 < errors[name.split(".", 1)[1]]
        and tolerances[name.split(".", 1)[1]] > RATIO_LIMIT * errors[name.split(".", 1)[1]]
    ]


@pytest.mark.slow
def test_margins_at_seeded_points(registry):
    """Two seeded random in-range points per system: no loose margin (at the default step
    and at half of it, :func:`loose_at_both_steps`), none failing (a point the lab refuses,
    InputError, is tests/test_ranges.py's concern); the readings of exactly 0 left out of the
    margins at most EXACT_SHARE_LIMIT of them (printed: ``-rA`` shows them)."""
    found, failed, exact_readings, readings = [], [], [], 0
    for system in registry:
        for values in random_points(system, 2, seed=12):
            try:
                result = compare.run(system, values)
            except InputError:
                continue
            readings += len(graded(system, result))
            exact_readings += exact(system, result)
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
    print(f"exact (error 0): {len(exact_readings)} of {readings} graded readings")
    for name in sorted(set(exact_readings)):
        print(f"  {name}: {exact_readings.count(name)}")
    assert not failed, failed
    assert not found, found
    assert len(exact_readings) <= EXACT_SHARE_LIMIT * readings, (len(exact_readings), readings)
