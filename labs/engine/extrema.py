"""Extrema and values between samples, accurate beyond the timestep.

Companions of :mod:`labs.engine.measure` (kept in their own module):

* :func:`extrema`: the local maxima (or minima) of a sampled signal, each refined on the
  polynomial through the ``points`` samples around it. A sample maximum is off by
  O(dt^2) (the peak falls between samples); the interpolating quartic through five
  samples has an O(dt^5) error (O(dt^6) at a symmetric peak), below RK4's O(dt^4).
* :func:`hermite_at`: a signal's value at arbitrary times from the cubic Hermite
  interpolant of its samples and their derivatives (O(dt^4)), e.g. an angle at the
  crossing times of another signal.

Both are tested on signals with known answers in ``tests/test_measure_top.py``.
"""

from __future__ import annotations

import numpy as np


def extrema(
    t: np.ndarray, x: np.ndarray, *, kind: str = "max", points: int = 5
) -> tuple[np.ndarray, np.ndarray]:
    """Times and values of the interior local maxima (``kind="max"``) or minima of x(t).

    Each sample extremum k (x[k] >= both neighbours, for a maximum) is refined on the
    degree ``points - 1`` polynomial through the ``points`` samples centred on it: its
    stationary point nearest t[k], found by Newton's method from t[k]. Extrema within
    ``points // 2`` samples of either end are skipped.

    Returns:
      (times, values), each (m,), in increasing time.
    """
    if kind not in ("max", "min"):
        raise ValueError(f"kind must be 'max' or 'min', got {kind!r}")
    if points < 3 or points % 2 == 0:
        raise ValueError(f"points must be odd and >= 3, got {points}")
    t = np.asarray(t, dtype=float)
    y = np.asarray(x, dtype=float) * (1.0 if kind == "max" else -1.0)
    half = points // 2
    interior = np.arange(half, y.size - half)
    is_peak = (y[interior] >= y[interior - 1]) & (y[interior] > y[interior + 1])
    peaks = interior[is_peak]
    # every peak at once (a Python loop of np.polyfit and np.polyval had cost about 75 us
    # a peak: 1.1 ms of the spinning rod's 14 peaks a run): the interpolating polynomial
    # of each window solves its (points x points) Vandermonde system, highest power first
    window = peaks[:, None] + np.arange(-half, half + 1)
    h = t[peaks + 1] - t[peaks]
    s = (t[window] - t[peaks, None]) / h[:, None]  # local coordinate: about -half..half
    powers = np.arange(points - 1, -1, -1)
    vandermonde = s[..., None] ** powers
    coefficients = np.linalg.solve(vandermonde, y[window][..., None])[..., 0]
    d1 = coefficients[:, :-1] * powers[:-1]
    d2 = d1[:, :-1] * powers[1:-1]
    # Newton's method from each sample peak, each peak stopping on its own
    if peaks.size <= SCALAR_PEAKS:
        root = np.array(
            [_newton_scalar(a, b) for a, b in zip(d1.tolist(), d2.tolist(), strict=True)],
            dtype=float,
        ).reshape(peaks.size)
    else:
        root = _newton(d1, d2, peaks.size)
    root[~((root >= -1.0) & (root <= 1.0))] = 0.0  # a flat top: fall back on the sample
    sign = 1.0 if kind == "max" else -1.0
    return t[peaks] + root * h, sign * _horner(coefficients, root)


#: peaks :func:`extrema` refines one at a time in Python floats (:func:`_newton_scalar`):
#: each array operation of the vectorized loop costs about 1 us however few the peaks,
#: some 12 an iteration, where a peak's scalar iteration costs 1-2 us
SCALAR_PEAKS = 16


def _newton(d1: np.ndarray, d2: np.ndarray, count: int) -> np.ndarray:
    """The stationary points of the rows' polynomials (first and second derivatives'
    coefficients ``d1``, ``d2``, highest power first), by Newton's method from 0, every
    row at once, each stopping on its own."""
    root = np.zeros(count)
    active = np.ones(count, dtype=bool)
    for _ in range(30):
        if not active.any():
            break
        slope, curvature = _horner(d1, root), _horner(d2, root)
        moving = active & (curvature != 0)
        step = np.zeros(count)
        step[moving] = slope[moving] / curvature[moving]
        root = root - step
        active = moving & ~(np.abs(step) < 1e-14)
    return root


def _newton_scalar(d1: list[float], d2: list[float]) -> float:
    """:func:`_newton` of one row: its operations, in its order, on floats (IEEE double
    either way, so the same bits), the loop left where the row's own ``active`` flag
    would drop (a zero curvature leaves the root where it is)."""
    root = 0.0
    for _ in range(30):
        slope = curvature = 0.0
        for column in d1:
            slope = slope * root + column
        for column in d2:
            curvature = curvature * root + column
        if not curvature != 0:
            break
        step = slope / curvature
        root = root - step
        if abs(step) < 1e-14:
            break
    return root


def _horner(coefficients: np.ndarray, at: np.ndarray) -> np.ndarray:
    """Each row's polynomial (highest power first, as np.polyval) at its own point."""
    value = np.zeros(at.shape)
    for column in coefficients.T:
        value = value * at + column
    return value


def hermite_at(t: np.ndarray, x: np.ndarray, dxdt: np.ndarray, at: np.ndarray) -> np.ndarray:
    """x at the times ``at`` (inside [t[0], t[-1]]) from the cubic Hermite interpolant of
    the samples x and their derivatives dxdt: an O(dt^4) interpolation error."""
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    dxdt = np.asarray(dxdt, dtype=float)
    at = np.atleast_1d(np.asarray(at, dtype=float))
    if np.any(at < t[0]) or np.any(at > t[-1]):
        raise ValueError("hermite_at: a requested time lies outside the samples")
    k = np.clip(np.searchsorted(t, at, side="right") - 1, 0, t.size - 2)
    h = t[k + 1] - t[k]
    s = (at - t[k]) / h
    h00 = 2 * s**3 - 3 * s**2 + 1
    h10 = s**3 - 2 * s**2 + s
    h01 = -2 * s**3 + 3 * s**2
    h11 = s**3 - s**2
    return h00 * x[k] + h10 * h * dxdt[k] + h01 * x[k + 1] + h11 * h * dxdt[k + 1]
