"""Seeded points over a system's declared parameter ranges, for the registry-wide tests.

A range that spans more than a decade of positive values is sampled uniformly in its
logarithm (a stiffness from 1 to 1e4 N/m is as likely to be 10 as 5000), any other one
uniformly; a count (an integer parameter) is rounded to a whole number; a parameter whose
range starts at its default 0 is 0 at every second point. Corners put every parameter at
one end of its range.
"""

from __future__ import annotations

import math
import random
import zlib
from typing import Any


def _draw(rng: random.Random, low: float, high: float) -> float:
    if low > 0 and high / low > 10:
        return math.exp(rng.uniform(math.log(low), math.log(high)))
    return rng.uniform(low, high)


def random_points(system: Any, count: int, seed: int = 0) -> list[dict[str, float]]:
    """``count`` points, every parameter drawn over its range; the same for the same seed
    and system name (the name is mixed into the seed, so systems differ).

    A parameter whose range starts at its default 0 (an effect off by default: the
    pendulous compass's tilt_damping, spring_chain's k4, heavy_top_steady's root,
    rectangular_pulse's damping_ratio) is 0 at every second point (odd indices), its draw
    made and discarded so that the other parameters are the same: a draw over the range
    never hits the default itself (the undamped compass was never sampled)."""
    rng = random.Random(seed * 1_000_003 + zlib.crc32(system.name.encode()))
    points = []
    for index in range(count):
        point = {}
        for q in system.parameters():
            value = _whole(q, _draw(rng, q.min, q.max))
            point[q.name] = 0.0 if index % 2 and q.min == 0 == q.default else value
        points.append(point)
    return points


def _whole(parameter: Any, value: float) -> float:
    """A count (``integer=True``) rounded to the nearest whole number in its range: a
    fractional count is refused, and a point refused for it tests nothing else."""
    if not getattr(parameter, "integer", False):
        return value
    return float(min(max(round(value), parameter.min), parameter.max))


def corner_points(system: Any) -> list[dict[str, float]]:
    """Every parameter at its minimum, and every one at its maximum."""
    parameters = system.parameters()
    return [{q.name: q.min for q in parameters}, {q.name: q.max for q in parameters}]


def one_at_a_time(system: Any) -> list[dict[str, float]]:
    """Each parameter alone at each end of its range, the others at their defaults."""
    points = []
    for q in system.parameters():
        for value in (q.min, q.max):
            if value != q.default:
                points.append({q.name: value})
    return points


#: where :func:`accepted_points`' derived seeds start: far past the seeds the tests and
#: the hunts give :func:`random_points` directly (0 to a few thousand), so that its draws
#: are not theirs
DERIVED_SEEDS = 1_000_000_000
#: draws :func:`accepted_points` makes at most before it gives up: the asymmetric body
#: accepts about 1 draw in 270 (three moments drawn log-uniformly over six decades must
#: come out ordered and within the triangle inequality)
MAX_DRAWS = 40_000


def accepted_points(system: Any, count: int, seed: int = 0) -> list[dict[str, float]]:
    """``count`` points of :func:`random_points` that the lab's own checks accept, the
    same for the same seed and system: the draws of ``random_points(system, 2, s)`` at
    the derived seeds s = DERIVED_SEEDS + 100_000 seed + k, k = 0, 1, ..., kept when the
    point's preparation (labs/engine/compare.py ``_prepare``: the parameter ranges and
    ``check()``, the default step and length, the initial states, the budget) raises no
    InputError. Nothing is simulated: a point costs its closed forms and a compile (the
    compile is kept for its run). Pairs keep random_points' odd-index rule (an effect off
    by default is off at every second draw).

    Raises LookupError naming the system if fewer than ``count`` of MAX_DRAWS draws are
    accepted: a lab that refuses nearly all of its declared ranges is a finding."""
    accepted: list[dict[str, float]] = []
    draws = 0
    k = 0
    while len(accepted) < count:
        for values in random_points(system, 2, seed=DERIVED_SEEDS + 100_000 * seed + k):
            draws += 1
            if not accepts(system, values):
                continue
            accepted.append(values)
            if len(accepted) == count:
                break
        if draws >= MAX_DRAWS and len(accepted) < count:
            raise LookupError(
                f"{system.name}: {len(accepted)} of {draws} random in-range draws accepted, "
                f"{count} asked"
            )
        k += 1
    return accepted


def accepts(system: Any, values: dict[str, float]) -> bool:
    """Whether the lab's own checks accept ``values`` at its default step and length: the
    point prepared for a run (labs/engine/compare.py ``_prepare``) without an InputError,
    and nothing simulated."""
    from labs.engine import compare
    from labs.engine.errors import InputError

    try:
        compare._prepare(system, system.params(values), None, None, None)
    except InputError:
        return False
    return True


def run_cost(system: Any, values: dict[str, float]) -> int:
    """Steps x cases of the point's run at its default step and length (its preparation
    only, nothing simulated): what its simulation costs, within the model's cost a step."""
    from labs.engine import compare

    point = compare._prepare(system, system.params(values), None, None, None)
    return point.nstep * point.states.shape[0]
