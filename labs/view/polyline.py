"""A polyline through fewer of its points, within a tolerance of the original.

:func:`simplified` is Ramer-Douglas-Peucker: keep the two ends, then recursively the point
farthest from the chord of each span while it lies farther than the tolerance. Every
dropped point then lies within the tolerance of the kept polyline; a trail that curves
keeps its points where it curves and loses them where it runs straight.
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
    stack = list(zip(anchors[:-1], anchors[1:], strict=True))
    while stack:
        a, b = stack.pop()
        if b - a < 2:
            continue
        chord = points[b] - points[a]
        offsets = points[a + 1 : b] - points[a]
        length2 = float(chord @ chord)
        if length2 > 0:
            along = np.clip(offsets @ chord / length2, 0.0, 1.0)
            distances = np.linalg.norm(offsets - along[:, None] * chord, axis=1)
        else:
            distances = np.linalg.norm(offsets, axis=1)
        far = int(np.argmax(distances))
        if distances[far] > tolerance:
            middle = a + 1 + far
            keep[middle] = True
            stack += [(a, middle), (middle, b)]
    return np.flatnonzero(keep)
