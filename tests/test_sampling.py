"""tests/sampling.py's accepted_points: seeded draws over the declared ranges that the lab's
own checks accept, found without simulating."""

from __future__ import annotations

import time

import pytest
import sampling
from sampling import accepted_points, accepts, random_points, run_cost

from labs.engine.errors import InputError


def test_accepted_points_are_accepted_seeded_and_draws_of_random_points(registry):
    """torque_free_asymmetric accepts about 1 raw draw in 270: 20 accepted points, each one
    its checks take, the same at the same seed and not at another, each a draw of
    random_points at a derived seed (so a failure found is reproduced by its seed)."""
    system = registry.get("torque_free_asymmetric")
    points = accepted_points(system, 20, seed=3)
    assert len(points) == 20 and len({tuple(v.values()) for v in points}) == 20
    for values in points:
        p = system.params(values)  # raises if refused
        assert p.inertia_1 < p.inertia_2 < p.inertia_3 <= p.inertia_1 + p.inertia_2
    assert accepted_points(system, 20, seed=3) == points
    assert accepted_points(system, 3, seed=4)[0] != points[0]
    draws = [
        v
        for k in range(2_000)
        for v in random_points(system, 2, seed=sampling.DERIVED_SEEDS + 100_000 * 3 + k)
        if v == points[0]
    ]
    assert draws == [points[0]]


def test_a_raw_draw_is_mostly_refused_and_the_search_is_cheap(registry):
    """The reason the sampler exists, and its cost: of 400 raw draws of the asymmetric body
    fewer than 2 % are bodies; 40 accepted points are found in well under 2 s of CPU (the
    preparation only: a run of each would cost about 4 s)."""
    system = registry.get("torque_free_asymmetric")
    raw = random_points(system, 400, seed=3001)
    assert sum(accepts(system, v) for v in raw) < 8
    start = time.process_time()
    accepted_points(system, 40, seed=9)
    assert time.process_time() - start < 2.0


def test_accepts_matches_the_run_and_run_cost_its_steps(registry):
    """accepts() is the run's own refusal: a refused draw raises InputError when run; an
    accepted one's run_cost is the steps x cases the run takes."""
    from labs.engine import compare

    system = registry.get("torque_free_asymmetric")
    refused = next(v for v in random_points(system, 50, seed=1) if not accepts(system, v))
    with pytest.raises(InputError):
        compare.run(system, refused)
    (values,) = accepted_points(system, 1, seed=1)
    result = compare.run(system, values)
    steps = len(result.trajectories[0].time) - 1
    assert run_cost(system, values) == steps * len(result.trajectories)


def test_too_few_accepted_draws_are_named(registry, monkeypatch):
    """A lab that accepts too few of its draws is a finding: LookupError naming it and the
    count, after MAX_DRAWS draws (lowered here to 200, where the asymmetric body accepts
    about one)."""
    system = registry.get("torque_free_asymmetric")
    monkeypatch.setattr(sampling, "MAX_DRAWS", 200)
    with pytest.raises(LookupError, match=r"torque_free_asymmetric: \d of 20\d random"):
        accepted_points(system, 10_000, seed=0)
