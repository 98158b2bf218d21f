"""labs.view.polyline: a trail drawn through fewer points stays within its tolerance."""

from __future__ import annotations

import math

import numpy as np

from labs.view.polyline import simplified


def _distance_to_polyline(points: np.ndarray, vertices: np.ndarray) -> np.ndarray:
    """Each point's distance to the nearest segment of the polyline through ``vertices``."""
    a, b = vertices[:-1], vertices[1:]
    chord = b - a  # (m, d)
    offsets = points[:, None, :] - a[None]  # (n, m, d)
    length2 = np.maximum(np.sum(chord * chord, axis=1), 1e-300)
    along = np.clip(np.sum(offsets * chord, axis=2) / length2, 0.0, 1.0)
    nearest = a[None] + along[..., None] * chord[None]
    return np.min(np.linalg.norm(points[:, None, :] - nearest, axis=2), axis=1)


def test_a_circle_keeps_every_point_within_the_tolerance_with_the_chords_it_needs():
    radius, tolerance = 1.0, 5e-4
    angle = np.linspace(0.0, 6 * math.pi, 3001)  # three turns
    helix = np.column_stack([radius * np.cos(angle), radius * np.sin(angle), 0.01 * angle])
    kept = simplified(helix, tolerance)
    assert kept[0] == 0 and kept[-1] == len(helix) - 1 and np.all(np.diff(kept) > 0)
    assert np.max(_distance_to_polyline(helix, helix[kept])) <= tolerance
    # a chord of angle t strays r (1 - cos(t/2)) ~ r t^2/8 from its arc: t = sqrt(8 tol/r)
    # at most, so at least 6 pi / t chords, and RDP needs at most about twice that
    least = 6 * math.pi / math.sqrt(8 * tolerance / radius)
    assert least <= len(kept) - 1 <= 2.2 * least


def test_a_straight_line_keeps_its_ends_and_a_corner_its_corner():
    line = np.column_stack([np.linspace(0, 1, 500), np.linspace(0, 2, 500), np.zeros(500)])
    assert list(simplified(line, 1e-9)) == [0, 499]
    corner = np.vstack([line[:250], line[249] + (line[1:251] - line[0]) * [1, -1, 0]])
    kept = simplified(corner, 1e-6)
    assert list(kept) == [0, 249, len(corner) - 1]


def test_without_a_tolerance_or_with_few_points_everything_is_kept():
    points = np.random.default_rng(1).normal(size=(40, 3))
    assert list(simplified(points, 0.0)) == list(range(40))
    assert list(simplified(points[:2], 1.0)) == [0, 1]
    points[17] = np.nan
    assert 17 in simplified(points, 10.0)
