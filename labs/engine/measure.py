"""Measurements accurate beyond the timestep.

* :func:`crossings`: the times a sampled signal crosses a level, found on the cubic
  Hermite interpolant built from the samples *and their derivatives* (a state always
  holds both), so the crossing time carries an O(dt^4) interpolation error instead of
  linear interpolation's O(dt^2).
* :func:`period`: the least-squares slope of crossing times against their index.
* :func:`rate`: the least-squares slope of an unwrapped angle against time.
* :func:`frequencies`: the frequencies of a sum of sinusoids, from FFT peaks refined by
  a nonlinear least-squares fit.

Each is tested on signals with known answers in ``tests/test_measure.py``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def _hermite_root(
    y0: np.ndarray, y1: np.ndarray, d0: np.ndarray, d1: np.ndarray, h: np.ndarray
) -> np.ndarray:
    """The roots in [0, 1] of cubic Hermite interpolants (values y, slopes d, steps h),
    one per element: Newton's method from the linear guess, safeguarded by the bracket,
    run on every element at once, each stopping as it would alone. A few elements (up to
    :data:`SCALAR_ROOTS`: an arrival, a handful of crossings) go through
    :func:`_hermite_root_scalar`, the same operations on Python floats, the same bits."""
    if y0.size <= SCALAR_ROOTS:
        return np.array(
            [
                _hermite_root_scalar(*args)
                for args in zip(
                    y0.tolist(), y1.tolist(), d0.tolist(), d1.tolist(), h.tolist(), strict=True
                )
            ],
            dtype=float,
        )
    # p(s) = h00 y0 + h10 h d0 + h01 y1 + h11 h d1, s in [0, 1]
    a = 2 * y0 - 2 * y1 + h * d0 + h * d1
    b = -3 * y0 + 3 * y1 - 2 * h * d0 - h * d1
    c = h * d0
    d = y0
    s = y0 / (y0 - y1)  # linear guess, inside the bracket
    active = np.ones(s.shape, dtype=bool)
    for _ in range(20):
        value = ((a * s + b) * s + c) * s + d
        slope = (3 * a * s + 2 * b) * s + c
        active &= slope != 0
        step = np.divide(value, slope, out=np.zeros_like(s), where=active)
        s_new = s - step
        active &= (s_new >= 0.0) & (s_new <= 1.0)
        s = np.where(active, s_new, s)
        active &= ~(np.abs(step) < 1e-15)
        if not active.any():
            break
    return s


#: roots :func:`_hermite_root` finds one at a time in Python floats: each array operation
#: of its vectorized loop costs about 1 us however few the elements, some 80 a root, where
#: the scalar loop costs 3-5 us a root
SCALAR_ROOTS = 16


def _hermite_root_scalar(y0: float, y1: float, d0: float, d1: float, h: float) -> float:
    """:func:`_hermite_root` of one element: its operations, in its order, on floats
    (IEEE double either way, so the same bits), the loop left where the element's own
    ``active`` flag would drop."""
    a = 2 * y0 - 2 * y1 + h * d0 + h * d1
    b = -3 * y0 + 3 * y1 - 2 * h * d0 - h * d1
    c = h * d0
    d = y0
    s = y0 / (y0 - y1)
    for _ in range(20):
        value = ((a * s + b) * s + c) * s + d
        slope = (3 * a * s + 2 * b) * s + c
        if not slope != 0:
            break
        step = value / slope
        s_new = s - step
        if not (s_new >= 0.0 and s_new <= 1.0):
            break
        s = s_new
        if abs(step) < 1e-15:
            break
    return s


def crossings(
    t: np.ndarray,
    x: np.ndarray,
    dxdt: np.ndarray | None = None,
    *,
    level: float = 0.0,
    direction: int = 0,
    first: int | None = None,
) -> np.ndarray:
    """Times where ``x(t)`` crosses ``level``.

    Args:
      t: (n,) sample times, uniformly or not.
      x: (n,) samples.
      dxdt: (n,) derivative samples; with them the crossing is the root of the cubic
        Hermite interpolant (O(dt^4)), without them of the linear one (O(dt^2)).
      level: the level crossed.
      direction: +1 upward crossings only, -1 downward only, 0 both.
      first: only the first this many crossings (each is found on its own interval, so
        they are the same numbers as the first of all of them); None: all.

    Returns:
      (m,) crossing times in increasing order.
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(x, dtype=float) - level
    k = np.flatnonzero(_crossing_mask(y, direction))
    if first is not None:
        k = k[: max(first, 0)]
    h = t[k + 1] - t[k]
    if dxdt is None:
        s = y[k] / (y[k] - y[k + 1])
    else:
        rate = np.asarray(dxdt, dtype=float)
        s = _hermite_root(y[k], y[k + 1], rate[k], rate[k + 1], h)
    return t[k] + s * h


def _crossing_mask(y: np.ndarray, direction: int) -> np.ndarray:
    """Whether each interval of the samples ``y`` (a signal less its level, along axis 0:
    (n,) or (n, columns)) holds a crossing of 0 in ``direction`` (+1 up, -1 down, 0 both):
    (n - 1,) or (n - 1, columns)."""
    below = y[:-1] < 0
    above_next = y[1:] >= 0
    # only the masks the direction asks are made (a short run's fixed cost: 4 array
    # operations of the 15 a crossing search makes)
    if direction > 0:
        return below & above_next
    down = (~below) & (~above_next)
    down &= y[:-1] > 0  # a sample exactly on the level starts no downward crossing
    return down if direction < 0 else (below & above_next) | down


def first_crossings(
    t: np.ndarray,
    x: np.ndarray,
    dxdt: np.ndarray,
    levels: tuple[float, ...],
    *,
    direction: int = 0,
) -> list[float | None]:
    """The first time each column of ``x`` ((n, columns), derivatives ``dxdt``) crosses
    its own level of ``levels`` in ``direction``, or None where it never does: for each
    column ``crossings(t, x[:, j], dxdt[:, j], level=levels[j], direction=direction,
    first=1)``, the same operations on the same numbers (the cubic Hermite root on Python
    floats, :func:`_hermite_root_scalar`), so the same bits (tests/test_measure.py), with
    the search of every column in one pass: a crossing search's fixed cost is some 15
    array operations (25 us a column at load 13: the brachistochrone's four beads'
    arrivals)."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(x, dtype=float) - np.asarray(levels, dtype=float)
    rate = np.asarray(dxdt, dtype=float)
    mask = _crossing_mask(y, direction)
    found = mask.any(axis=0).tolist()
    times: list[float | None] = []
    for column, (k, crossed) in enumerate(zip(mask.argmax(axis=0).tolist(), found, strict=True)):
        if not crossed:
            times.append(None)
            continue
        start, step = float(t[k]), float(t[k + 1] - t[k])
        s = _hermite_root_scalar(
            float(y[k, column]),
            float(y[k + 1, column]),
            float(rate[k, column]),
            float(rate[k + 1, column]),
            step,
        )
        times.append(start + s * step)
    return times


def period(crossing_times: np.ndarray, *, per_crossing: float = 1.0) -> float:
    """Period from successive crossing times: least-squares slope of t_k against k.

    ``per_crossing`` is the fraction of a period between successive crossings: 1 for
    same-direction crossings, 0.5 for crossings in both directions of a symmetric signal.
    """
    times = np.asarray(crossing_times, dtype=float)
    if times.size < 2:
        raise ValueError(f"need at least two crossings to measure a period, got {times.size}")
    return float(_index_slope(times) / per_crossing)


def _index_slope(times: np.ndarray) -> float:
    """``np.polyfit(np.arange(n), times, 1)[0]``, its operations without its wrapper: the
    same scaled Vandermonde matrix (kept per n: :data:`INDEX_FITS`), the same ``lstsq``
    with the same rcond, the slope divided by the same scale, so the same bits
    (tests/test_measure.py); a rank-deficient fit (none: n >= 2 distinct indices) goes
    through ``np.polyfit`` itself, with its warning. polyfit's checks and copies were
    25-40 us of a period's 50-80 (the similarity lab measures five a run)."""
    n = times.size
    held = _INDEX_FITS.get(n)
    if held is None:
        lhs = np.vander(np.arange(n) + 0.0, 2)
        scale = np.sqrt((lhs * lhs).sum(axis=0))
        lhs /= scale
        lhs.flags.writeable = False
        if len(_INDEX_FITS) >= INDEX_FITS:
            _INDEX_FITS.clear()
        held = _INDEX_FITS[n] = (lhs, scale)
    lhs, scale = held
    c, rank = lstsq(lhs, times + 0.0, n * _EPS)
    if rank != 2:
        return np.polyfit(np.arange(n), times, 1)[0]
    return c[0] / scale[0]


#: crossing counts whose scaled Vandermonde matrix :func:`_index_slope` keeps
INDEX_FITS = 256
_INDEX_FITS: dict[int, tuple[np.ndarray, np.ndarray]] = {}
_EPS = np.finfo(np.float64).eps


def lstsq(a: np.ndarray, b: np.ndarray, rcond: float | None) -> tuple[np.ndarray, int]:
    """``np.linalg.lstsq(a, b, rcond)``'s solution and rank for float64 ``a`` (m, n) and
    ``b`` (m,) or (m, k), the same bits: numpy's own LAPACK gufunc (``gelsd``) called as
    ``np.linalg.lstsq`` calls it, with its default rcond (eps max(m, n)) and in its error
    state (a failed SVD raises ``LinAlgError``), without its wrapper's type checks, result
    copies and residuals (30-35 us of its 45-50 for a crossing fit's 8 x 2 system, load
    13). Where that gufunc is not numpy's (numpy 1.x named it otherwise), or for anything
    but float64 arrays with rows and right-hand sides, ``np.linalg.lstsq`` itself."""
    if (
        _LSTSQ is None
        or a.dtype != np.float64
        or b.dtype != np.float64
        or a.ndim != 2
        or b.ndim not in (1, 2)
        or 0 in a.shape
        or 0 in b.shape
    ):
        x, _, rank, _ = np.linalg.lstsq(a, b, rcond)
        return x, int(rank)
    if rcond is None:
        rcond = _EPS * max(a.shape)
    column = b.ndim == 1
    with np.errstate(**_LSTSQ_ERRSTATE):
        x, _, rank, _ = _LSTSQ(a, b[:, None] if column else b, rcond, signature="ddd->ddid")
    return (x[:, 0] if column else x), int(rank)


def _lstsq_gufunc() -> tuple[object, dict] | tuple[None, None]:
    """numpy's lstsq gufunc and the error state ``np.linalg.lstsq`` calls it in, or None."""
    try:
        from numpy.linalg import _linalg, _umath_linalg

        return _umath_linalg.lstsq, {
            "call": _linalg._raise_linalgerror_lstsq,
            "invalid": "call",
            "over": "ignore",
            "divide": "ignore",
            "under": "ignore",
        }
    except (ImportError, AttributeError):
        return None, None


_LSTSQ, _LSTSQ_ERRSTATE = _lstsq_gufunc()


def polyfit(x: np.ndarray, y: np.ndarray, deg: int) -> np.ndarray:
    """``np.polyfit(x, y, deg)`` (coefficients, highest power first) for 1-D float64 ``x``
    and ``y`` and ``deg`` >= 1, the same bits, by its own operations without its costs
    beyond them: its scaled Vandermonde matrix (:func:`_scaled_vander`) and :func:`lstsq`
    with polyfit's rcond, n eps. Anything else, and a rank-deficient fit (polyfit's
    warning), goes through ``np.polyfit`` itself."""
    return polyfit_each(x, [y], deg)[0]


def polyfit_each(x: np.ndarray, ys: Sequence[np.ndarray], deg: int) -> list[np.ndarray]:
    """``[np.polyfit(x, y, deg) for y in ys]``, the same bits (:func:`polyfit`), the
    scaled Vandermonde matrix of ``x`` made once and the fits solved in one stacked call
    of numpy's lstsq gufunc (one ``gelsd`` per fit, as separate calls make them): a run's
    four line fits against its clock share it."""
    x = np.asarray(x)
    ys = [np.asarray(y) for y in ys]
    if (
        deg < 1
        or x.ndim != 1
        or x.size == 0
        or x.dtype != np.float64
        or _LSTSQ is None
        or any(y.ndim != 1 or y.size != x.size or y.dtype != np.float64 for y in ys)
    ):
        return [np.polyfit(x, y, deg) for y in ys]
    if not ys:
        return []
    lhs, scale = _scaled_vander(x, int(deg) + 1)
    rhs = np.empty((len(ys), x.size, 1))
    for k, y in enumerate(ys):
        np.add(y, 0.0, out=rhs[k, :, 0])  # polyfit's own copy (a -0.0 made +0.0)
    with np.errstate(**_LSTSQ_ERRSTATE):
        c, _, ranks, _ = _LSTSQ(
            np.broadcast_to(lhs, (len(ys), *lhs.shape)), rhs, x.size * _EPS, signature="ddd->ddid"
        )
    return [
        np.polyfit(x, y, deg) if rank != scale.size else c[k, :, 0] / scale
        for k, (y, rank) in enumerate(zip(ys, ranks.tolist(), strict=True))
    ]


def _scaled_vander(x: np.ndarray, order: int) -> tuple[np.ndarray, np.ndarray]:
    """np.polyfit's scaled Vandermonde matrix of ``x`` (n,) and its column scales: the
    columns x^k = x^(k-1) x, highest power first, as ``np.vander``'s
    ``multiply.accumulate`` makes them (its per-row loop over so few columns was 120 us of
    a 1027-sample line fit, load 13), each divided by sqrt(the sum of its squares), summed
    in row order, as ``(lhs * lhs).sum(axis=0)`` sums an (n, >= 2) array (a running sum:
    the same bits, tests/test_measure.py; that reduction's strided loop cost 100-290 us
    for 1027-3138 rows). Built by columns (Fortran order: each column's operations on
    contiguous memory; lstsq copies it into LAPACK's column order either way)."""
    n = x.size
    lhs = np.empty((order, n)).T
    lhs[:, -1] = 1.0
    np.add(x, 0.0, out=lhs[:, -2])  # polyfit's own copy (a -0.0 made +0.0)
    for k in range(order - 3, -1, -1):
        np.multiply(lhs[:, k + 1], lhs[:, -2], out=lhs[:, k])
    squares = np.empty(order)
    squares[-1] = n  # n ones, summed exactly
    for k in range(order - 1):
        column = lhs[:, k]
        squares[k] = np.cumsum(column * column)[-1]
    scale = np.sqrt(squares)
    for k in range(order):
        lhs[:, k] /= scale[k]
    return lhs, scale


def rate(t: np.ndarray, angle: np.ndarray) -> float:
    """Mean angular rate (rad/s): least-squares slope of the unwrapped angle against time."""
    return float(polyfit(np.asarray(t), np.unwrap(np.asarray(angle)), 1)[0])


def _strongest_peak(t: np.ndarray, y: np.ndarray) -> float:
    """Angular frequency of the largest peak of the Hann-windowed, 8x zero-padded spectrum
    (summed over columns), refined by parabolic interpolation of the three top bins."""
    n = y.shape[0]
    pad = 8 * int(2 ** np.ceil(np.log2(n)))
    window = np.hanning(n)[:, None]
    spectrum = np.abs(np.fft.rfft((y - y.mean(axis=0)) * window, n=pad, axis=0)).sum(axis=1)
    k = int(np.argmax(spectrum[1:-1])) + 1
    a, b, c = spectrum[k - 1], spectrum[k], spectrum[k + 1]
    shift = 0.5 * (a - c) / (a - 2 * b + c) if (a - 2 * b + c) != 0 else 0.0
    d_omega = 2 * np.pi / (pad * (t[1] - t[0]))
    return float((k + shift) * d_omega)


def frequencies(t: np.ndarray, signals: np.ndarray, count: int) -> tuple[np.ndarray, np.ndarray]:
    """Angular frequencies (rad/s) and amplitudes of the ``count`` strongest sinusoids.

    Fits every column of ``signals`` (n, m) (or a single (n,) signal) with
    ``sum_j a_j cos(w_j t) + b_j sin(w_j t) + c`` sharing the frequencies ``w_j``. The
    frequencies are found one at a time: the strongest spectral peak of what the
    components found so far leave unexplained (so a weak mode is not mistaken for a side
    lobe of a strong one), then all of them are refined together by nonlinear least
    squares.

    Returns:
      (count,) frequencies, ascending, and (count, m) signed amplitudes: the component
      of each column at each frequency, sign relative to the first column, so that
      ratios between columns are mode-shape ratios.
    """
    from scipy import optimize

    t = np.asarray(t, dtype=float)
    y = np.asarray(signals, dtype=float)
    if y.ndim == 1:
        y = y[:, None]
    n, m = y.shape
    t0 = t - t[0]

    def design(omegas: np.ndarray) -> np.ndarray:
        cols = [np.ones(n)]
        for w in omegas:
            cols += [np.cos(w * t0), np.sin(w * t0)]
        return np.stack(cols, axis=1)

    def residual(omegas: np.ndarray) -> np.ndarray:
        basis = design(omegas)
        coeffs, *_ = np.linalg.lstsq(basis, y, rcond=None)
        return (basis @ coeffs - y).ravel()

    def refine(guesses: list[float]) -> np.ndarray:
        # Levenberg-Marquardt (MINPACK): a handful of unknowns against thousands of
        # residuals, no bounds; it reaches the trust-region default's optimum (the labs'
        # measured frequencies identical, or within 2.3e-14 relative: bar_waves,
        # vibration_absorber) at about half its CPU time (double_pendulum's 22 853
        # samples: 0.19 s against 0.34 s)
        fit = optimize.least_squares(
            residual,
            np.array(guesses),
            method="lm",
            x_scale="jac",
            xtol=1e-15,
            ftol=1e-15,
            gtol=1e-15,
        )
        return fit.x

    omegas: np.ndarray = np.array([])
    remainder = y
    for _ in range(count):
        guess = _strongest_peak(t, remainder)
        omegas = refine([*omegas, guess])
        remainder = -residual(omegas).reshape(n, m)
    coeffs, *_ = np.linalg.lstsq(design(omegas), y, rcond=None)
    amplitudes = np.empty((count, m))
    for j in range(count):
        a, b = coeffs[1 + 2 * j], coeffs[2 + 2 * j]
        magnitude = np.hypot(a, b)
        # sign: in phase with the first column or opposite
        phase_ref = np.arctan2(b[0], a[0])
        phase = np.arctan2(b, a)
        sign = np.where(np.cos(phase - phase_ref) >= 0, 1.0, -1.0)
        amplitudes[j] = sign * magnitude
    order = np.argsort(omegas)
    return omegas[order], amplitudes[order]


def relative_drift(values: np.ndarray, reference: float | None = None) -> float:
    """max |v - v0| / |scale|, with scale ``reference`` or |v0|: a conserved quantity's drift."""
    values = np.asarray(values, dtype=float)
    scale = abs(values[0]) if reference is None else abs(reference)
    return float(np.max(np.abs(values - values[0])) / scale)
