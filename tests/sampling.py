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
