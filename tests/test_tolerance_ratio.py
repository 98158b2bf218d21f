"""Every tolerance is within reach of the error it guards (issue 12: "every pass could
have failed").

For each graded quantity of every system, tolerance / error is the margin: a tolerance
100x above its error would pass a physics bug 100x the integrator's error. At the defaults
the registry's median margin is at most MEDIAN_LIMIT and no quantity's exceeds
RATIO_LIMIT unless its reason carries the marker ``bound:`` (labs/engine/tolerance.py:
BOUND) saying why a worst-case bound sits far above the typical error (round-off, which
adds up as sqrt(N) but is bounded as N). A quantity reproduced exactly (error 0) has an
infinite margin and needs the marker too. The same holds at seeded random in-range points
(`pytest -m slow`).
"""

from __future__ import annotations

import math
import statistics

import pytest

from labs.engine import compare
from labs.engine.errors import InputError
from labs.engine.tolerance import BOUND
from tests.sampling import random_points

MEDIAN_LIMIT = 10.0
RATIO_LIMIT = 100.0

#: what the lead re-enables after the merge: its measurement is being rewritten on the
#: `trust` branch (issue 12), and its margins follow that measurement
SKIPPED = {"rolling_disk_stability"}


def graded(system, result):
    quantities = {q.name: q for q in system.quantities}
    return [q for q in result.quantities if getattr(quantities[q.name], "graded", True)]


def margins(system, result) -> dict[str, float]:
    return {
        q.name: (q.tolerance / q.error if q.error > 0 else math.inf)
        for q in graded(system, result)
    }


def loose(system, result) -> list[str]:
    reasons = {q.name: q.reason for q in system.quantities}
    return [
        f"{system.name}.{name} ({ratio:.3g}x)"
        for name, ratio in margins(system, result).items()
        if ratio > RATIO_LIMIT and BOUND not in reasons[name]
    ]


@pytest.fixture(scope="module")
def default_runs(registry):
    return {s.name: (s, compare.run(s)) for s in registry if s.name not in SKIPPED}


def test_median_margin_at_the_defaults(default_runs):
    ratios = [r for s, result in default_runs.values() for r in margins(s, result).values()]
    finite = [min(r, 1e12) for r in ratios]
    assert statistics.median(finite) <= MEDIAN_LIMIT, statistics.median(finite)


def test_no_margin_above_the_limit_without_its_reason(default_runs):
    found = [name for s, result in default_runs.values() for name in loose(s, result)]
    assert not found, found


def test_every_quantity_passes_at_the_defaults(default_runs):
    failed = [
        f"{s.name}.{q.name}" for s, result in default_runs.values() for q in graded(s, result)
        if not q.passed
    ]
    assert not failed


@pytest.mark.slow
def test_margins_at_seeded_points(registry):
    """Two seeded random in-range points per system: no loose margin, none failing (a
    point the lab refuses, InputError, is tests/test_ranges.py's concern)."""
    found, failed = [], []
    for system in registry:
        if system.name in SKIPPED:
            continue
        for values in random_points(system, 2, seed=12):
            try:
                result = compare.run(system, values)
            except InputError:
                continue
            found += loose(system, result)
            failed += [f"{system.name}.{q.name} at {values}" for q in graded(system, result)
                       if not q.passed]
    assert not failed, failed
    assert not found, found
