"""A polyline through fewer of its points, within a tolerance of the original.

:func:`simplified` is Ramer-Douglas-Peucker: keep the two ends, then recursively the point
farthest from the chord of each span while it lies farther than the tolerance. Every
dropped point then lies within the tolerance of the kept polyline; a trail that curves
keeps its points where it curves and loses them where it runs straight.

Each span is split on its own, whatever the others do, so the spans are split a level at
a time, all of a level in one pass over their points (numpy), rather than one span a
call: the same points are kept, and a trail of 2000 points that keeps a few hundred
costs one pass a level (about a dozen) instead of one Python iteration a kept point (a
slider move's recording of the pendulum spent 12 ms in its one trail so).
"""

from __future__ import annotations

import numpy as np


def simplified(points: np.ndarray, tolerance: float) -> np.ndarray:
    """Indices (ascending, first and last included) of the points of ``points`` (n, d)
    to keep so that every other point lies within ``tolerance`` (the points' units) of
    the polyline through the kept ones. A non-finite point is always kept."""
    points = np.asarray(points, dtype=float)
    n = points.shape[0]
    if n <= 2 or not tolerance > 0:
        return np.arange(n)
    keep = np.zeros(n, dtype=bool)
    keep[[0, -1]] = True
    keep |= ~np.all(np.isfinite(points), axis=1)
    # spans between kept points; each is split at its farthest point while it strays
    anchors = np.flatnonzero(keep)
    starts, ends = anchors[:-1], anchors[1:]
    while True:
        wide = ends - starts >= 2
        starts, ends = starts[wide], ends[wide]
        if starts.size == 0:
            break
        middles = _farthest_beyond(points, starts, ends, tolerance)
        split = middles >= 0
        keep[middles[split]] = True
        starts, ends, middles = starts[split], ends[split], middles[split]
        starts, ends = np.concatenate([starts, middles]), np.concatenate([middles, ends])
    return np.flatnonzero(keep)


def _farthest_beyond(
    points: np.ndarray, starts: np.ndarray, ends: np.ndarray, tolerance: float
) -> np.ndarray:
    """For each span ``starts[j] .. ends[j]`` (at least one point inside), the index of
    its inner point farthest from the chord (the first such, as ``np.argmax``), or -1
    where that point lies within ``tolerance`` (or a distance is not a number).

    The distance of a point to the chord segment: its offset from the start minus its
    projection on the chord, the projection's parameter clipped to [0, 1] (the distance
    to the start where the chord has no length)."""
    inner = ends - starts - 1
    span = np.repeat(np.arange(starts.size), inner)
    first = np.cumsum(inner) - inner  # each span's first position among the inner points
    index = np.arange(span.size) - first[span] + starts[span] + 1
    chord = points[ends] - points[starts]
    offsets = points[index] - points[starts][span]
    length2 = _dot(chord, chord)
    along = _dot(offsets, chord[span]) / np.where(length2 > 0, length2, 1.0)[span]
    along = np.where(length2[span] > 0, np.clip(along, 0.0, 1.0), 0.0)
    gap = offsets - along[:, None] * chord[span]
    distances = np.sqrt(_dot(gap, gap))
    largest = np.maximum.reduceat(distances, first)
    at_largest = np.flatnonzero(distances == largest[span])
    spans, where = np.unique(span[at_largest], return_index=True)
    middles = np.full(starts.size, -1)
    middles[spans] = index[at_largest[where]]
    middles[~(largest > tolerance)] = -1
    return middles


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise dot products of (m, d) arrays, summed in order."""
    total = a[:, 0] * b[:, 0]
    for k in range(1, a.shape[1]):
        total = total + a[:, k] * b[:, k]
    return total
