"""Extrema and values between samples, accurate beyond the timestep.

Companions of :mod:`labs.engine.measure` (kept in their own module):

* :func:`extrema`: the local maxima (or minima) of a sampled signal, each refined on the
  polynomial through the ``points`` samples around it. A sample maximum is off by
  O(dt^2) (the peak falls between samples); the interpolating quartic through five
  samples has an O(dt^5) error (O(dt^6) at a symmetric peak), below RK4's O(dt^4).
* :func:`hermite_at`: a signal's value at arbitrary times from the cubic Hermite
  interpolant of its samples and their derivatives (O(dt^4)), e.g. an angle at the
  crossing times of another signal.
* :func:`quintic_at` and :func:`quintic_stationary`: the quintic Hermite interpolant of
  samples and their first and second derivatives (a position, velocity and acceleration
  recorded at each step), its values and its stationary points (a peak's time and value):
  an O(dt^6) interpolation error, below RK4's O(dt^4).
* :func:`wide_hermite_at` and :func:`wide_hermite_crossing`: the degree-7 Hermite
  interpolant of the values and first derivatives at the four samples around a time (two
  a side): an O(dt^8) error from a state's own samples, where a cubic Hermite reading of
  a signal that swings fast (an axis looping at W, W h = 0.05) errs by (W h)^4/384 of the
  swing, larger than RK4's error of what is read.

All are tested on signals with known answers in ``tests/test_measure_top.py``.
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
    # the interior samples against their neighbours, by slices (views: no index arrays)
    stop = max(half, y.size - half)
    middle = y[half:stop]
    is_peak = (middle >= y[half - 1 : stop - 1]) & (middle > y[half + 1 : stop + 1])
    peaks = np.flatnonzero(is_peak) + half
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
    sign = 1.0 if kind == "max" else -1.0
    # Newton's method from each sample peak, each peak stopping on its own
    if peaks.size <= SCALAR_PEAKS:
        return _refined_scalar(t[peaks], h, coefficients, d1, d2, sign)
    root = _newton(d1, d2, peaks.size)
    root[~((root >= -1.0) & (root <= 1.0))] = 0.0  # a flat top: fall back on the sample
    return t[peaks] + root * h, sign * _horner(coefficients, root)


#: peaks :func:`extrema` refines one at a time in Python floats (:func:`_refined_scalar`):
#: each array operation of the vectorized loop costs about 1 us however few the peaks,
#: some 12 an iteration, where a peak's scalar iteration costs 1-2 us. Measured (a sine
#: of 2000 samples with 4 to 96 peaks, CPU time, load 13): vectorized 144, 159, 188, 204,
#: 219 us at 4, 16, 32, 48, 64 peaks, scalar 67, 107, 161, 224, 278 us: even near 42
#: (it was 16, the Newton loop alone in floats: the torque-free body's 23 peaks went
#: through the vectorized loop at 174 us where the scalar one takes 133)
SCALAR_PEAKS = 40


def _refined_scalar(
    times: np.ndarray,
    h: np.ndarray,
    coefficients: np.ndarray,
    d1: np.ndarray,
    d2: np.ndarray,
    sign: float,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`extrema`'s refinement of a few peaks (sample times ``times``, steps ``h``,
    window polynomials ``coefficients`` and their derivatives ``d1``, ``d2``, highest
    power first) on Python floats: :func:`_newton_scalar`, the flat-top fallback, the
    time t_k + s h and :func:`_horner`'s value, each the vectorized operations in their
    order on IEEE doubles, so the same bits (tests/test_measure.py), without the dozen
    array operations of the vectorized tail (about 1 us each however few the peaks)."""
    peak_times, values = [], []
    for t0, step, row, slope, curvature in zip(
        times.tolist(), h.tolist(), coefficients.tolist(), d1.tolist(), d2.tolist(), strict=True
    ):
        root = _newton_scalar(slope, curvature)
        if not (root >= -1.0 and root <= 1.0):
            root = 0.0  # a flat top: fall back on the sample
        value = 0.0
        for column in row:
            value = value * root + column
        peak_times.append(t0 + root * step)
        values.append(sign * value)
    return np.array(peak_times, dtype=float), np.array(values, dtype=float)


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


#: the quintic Hermite interpolant's error bound: f - p = f^(6)(xi) s^3 (s - 1)^3 h^6/6!,
#: |s^3 (1 - s)^3| <= 1/64 at s = 1/2, so |f - p| <= h^6 max|f^(6)| / 46080
QUINTIC = 1 / 46080


def _quintic_coefficients(
    t: np.ndarray,
    x: np.ndarray,
    dxdt: np.ndarray,
    d2xdt2: np.ndarray,
    k: np.ndarray,
    d2xdt2_end: np.ndarray | None,
) -> tuple[np.ndarray, np.ndarray]:
    """(coefficients, h): the quintic Hermite polynomial of each interval k in s = (t -
    t_k)/h, lowest power first, (m, 6): p(0) = x_k, p'(0) = h x'_k, p''(0) = h^2 x''_k and
    the same at s = 1 from sample k + 1 (its second derivative ``d2xdt2_end[k]`` if
    given: the interval's own limit where x'' jumps at the sample)."""
    h = t[k + 1] - t[k]
    x0, x1 = x[k], x[k + 1]
    d0, d1 = h * dxdt[k], h * dxdt[k + 1]
    end = d2xdt2[k + 1] if d2xdt2_end is None else d2xdt2_end[k]
    c0, c1 = h * h * d2xdt2[k], h * h * end
    dx = x1 - x0
    a3 = 10 * dx - 6 * d0 - 4 * d1 - 1.5 * c0 + 0.5 * c1
    a4 = -15 * dx + 8 * d0 + 7 * d1 + 1.5 * c0 - c1
    a5 = 6 * dx - 3 * d0 - 3 * d1 - 0.5 * c0 + 0.5 * c1
    return np.stack([x0, d0, 0.5 * c0, a3, a4, a5], axis=-1), h


def _interval(t: np.ndarray, at: np.ndarray) -> np.ndarray:
    """The sample interval k (t_k <= at < t_k+1, the last one at the end) of each time."""
    if np.any(at < t[0]) or np.any(at > t[-1]):
        raise ValueError("a requested time lies outside the samples")
    return np.clip(np.searchsorted(t, at, side="right") - 1, 0, t.size - 2)


def quintic_at(
    t: np.ndarray,
    x: np.ndarray,
    dxdt: np.ndarray,
    d2xdt2: np.ndarray,
    at: np.ndarray,
    *,
    d2xdt2_end: np.ndarray | None = None,
) -> np.ndarray:
    """x at the times ``at`` (inside [t[0], t[-1]]) from the quintic Hermite interpolant
    of the samples x, x' and x'' (each (n,)): an error of at most h^6 max|x^(6)|/46080
    (:data:`QUINTIC`). ``d2xdt2_end`` ((n - 1,)): x'' at the end of each interval as that
    interval sees it, where x'' jumps at a sample (a force switched on a step boundary);
    by default x'' at the sample."""
    t = np.asarray(t, dtype=float)
    at = np.atleast_1d(np.asarray(at, dtype=float))
    k = _interval(t, at)
    coefficients, h = _quintic_coefficients(
        t, np.asarray(x, float), np.asarray(dxdt, float), np.asarray(d2xdt2, float), k, d2xdt2_end
    )
    return _horner(coefficients[:, ::-1], (at - t[k]) / h)


def quintic_stationary(
    t: np.ndarray,
    x: np.ndarray,
    dxdt: np.ndarray,
    d2xdt2: np.ndarray,
    near: np.ndarray,
    *,
    d2xdt2_end: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Times and values of the stationary points of the quintic Hermite interpolant
    (:func:`quintic_at`), each found by Newton's method on p'(s) = 0 in the interval of
    its starting time ``near`` (e.g. where the velocity samples cross zero). A peak's
    value is then off by the interpolant's error there, at most h^6 max|x^(6)|/46080 (a
    cubic Hermite reading of x and x' alone: h^4 max|x^(4)|/384). A root that leaves the
    interval by more than half of it (no stationary point there) falls back on ``near``."""
    t = np.asarray(t, dtype=float)
    near = np.atleast_1d(np.asarray(near, dtype=float))
    k = _interval(t, near)
    coefficients, h = _quintic_coefficients(
        t, np.asarray(x, float), np.asarray(dxdt, float), np.asarray(d2xdt2, float), k, d2xdt2_end
    )
    high_first = coefficients[:, ::-1]
    d1 = high_first[:, :-1] * np.arange(5, 0, -1)
    d2 = d1[:, :-1] * np.arange(4, 0, -1)
    start = (near - t[k]) / h
    root = start.copy()
    active = np.ones(root.size, dtype=bool)
    for _ in range(30):
        if not active.any():
            break
        slope, curvature = _horner(d1, root), _horner(d2, root)
        moving = active & (curvature != 0)
        step = np.zeros(root.size)
        step[moving] = slope[moving] / curvature[moving]
        root = root - step
        active = moving & ~(np.abs(step) < 1e-14)
    lost = ~((root >= -0.5) & (root <= 1.5))
    root[lost] = start[lost]
    return t[k] + root * h, _horner(high_first, root)


#: samples either side of the interval :func:`wide_hermite_at` reads (four in all)
WIDE_HALF = 2
#: its error bound: f - p = f^(8)(xi)/8! prod_i (t - t_i)^2 over the nodes k-1..k+2, and
#: |prod (s - s_i)| <= 9/16 on the middle interval (at s = 1/2), so |f - p| <=
#: (9/16)^2 h^8 max|f^(8)|/8! = h^8 max|f^(8)|/127 431 (an end interval, its stencil
#: moved inside the record: |prod| <= 1, h^8 max|f^(8)|/40 320)
WIDE = (9 / 16) ** 2 / 40320


def _wide_coefficients(
    t: np.ndarray, x: np.ndarray, dxdt: np.ndarray, at: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(coefficients, k, h): for each time, the degree-7 polynomial in s = (t - t_k)/h
    (highest power first, (m, 8)) with p(s_i) = x_i and p'(s_i) = h x'_i at the four
    samples i = k - 1 .. k + 2 (moved inside the record at its ends), t_k <= at < t_k+1."""
    if t.size < 2 * WIDE_HALF:
        raise ValueError(f"need at least {2 * WIDE_HALF} samples, got {t.size}")
    k = _interval(t, at)
    low = np.clip(k - WIDE_HALF + 1, 0, t.size - 2 * WIDE_HALF)
    nodes = low[:, None] + np.arange(2 * WIDE_HALF)
    h = t[k + 1] - t[k]
    s = (t[nodes] - t[k, None]) / h[:, None]
    powers = np.arange(4 * WIDE_HALF - 1, -1, -1)
    values = s[..., None] ** powers
    slopes = powers * s[..., None] ** np.maximum(powers - 1, 0)
    system = np.concatenate([values, slopes], axis=1)
    right = np.concatenate([x[nodes], h[:, None] * dxdt[nodes]], axis=1)
    return np.linalg.solve(system, right[..., None])[..., 0], k, h


def wide_hermite_at(t: np.ndarray, x: np.ndarray, dxdt: np.ndarray, at: np.ndarray) -> np.ndarray:
    """x at the times ``at`` (inside [t[0], t[-1]]) from the degree-7 Hermite interpolant
    of the samples x and their derivatives dxdt at the four samples around each time: an
    error of at most h^8 max|x^(8)|/127 431 (:data:`WIDE`)."""
    t = np.asarray(t, dtype=float)
    at = np.atleast_1d(np.asarray(at, dtype=float))
    coefficients, k, h = _wide_coefficients(
        t, np.asarray(x, dtype=float), np.asarray(dxdt, dtype=float), at
    )
    return _horner(coefficients, (at - t[k]) / h)


def wide_hermite_crossing(
    t: np.ndarray, x: np.ndarray, dxdt: np.ndarray, near: np.ndarray, level: float = 0.0
) -> np.ndarray:
    """The times x crosses ``level`` on :func:`wide_hermite_at`'s interpolant, each by
    Newton's method from its estimate ``near`` (a cubic Hermite crossing,
    :func:`labs.engine.measure.crossings`) in that estimate's interval; one whose root
    leaves the interval by more than half of it falls back on ``near``."""
    t = np.asarray(t, dtype=float)
    near = np.atleast_1d(np.asarray(near, dtype=float))
    coefficients, k, h = _wide_coefficients(
        t, np.asarray(x, dtype=float), np.asarray(dxdt, dtype=float), near
    )
    coefficients = coefficients.copy()
    coefficients[:, -1] -= level
    slope = coefficients[:, :-1] * np.arange(4 * WIDE_HALF - 1, 0, -1)
    start = (near - t[k]) / h
    root = start.copy()
    for _ in range(20):
        derivative = _horner(slope, root)
        step = np.divide(
            _horner(coefficients, root), derivative, out=np.zeros_like(root), where=derivative != 0
        )
        root = root - step
        if np.all(np.abs(step) < 1e-15):
            break
    lost = ~((root >= -0.5) & (root <= 1.5))
    root[lost] = start[lost]
    return t[k] + root * h
