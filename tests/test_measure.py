"""The measurement helpers on signals with known answers."""

from __future__ import annotations

import numpy as np
import pytest

from labs.engine import measure


def sampled(omega: float, dt: float, duration: float, phase: float = 0.3):
    t = np.arange(0, duration, dt)
    return t, np.sin(omega * t + phase), omega * np.cos(omega * t + phase)


def exact_crossings(omega: float, duration: float, phase: float = 0.3) -> np.ndarray:
    """Times where sin(w t + phase) = 1/2: w t + phase = pi/6 or 5 pi/6 (mod 2 pi)."""
    k = np.arange(0, 100)
    times = np.sort(
        np.concatenate(
            [(np.pi / 6 + 2 * np.pi * k - phase), (5 * np.pi / 6 + 2 * np.pi * k - phase)]
        )
        / omega
    )
    return times[(times > 0) & (times < duration)]


def test_hermite_crossings_are_fourth_order_and_linear_second_order():
    # at the level 1/2 neither the second nor the fourth derivative vanishes (at a zero of
    # sin both would, and the orders seen would be one higher)
    omega, duration = 2.0, 20.0
    errors_h, errors_l = [], []
    for dt in (0.1, 0.05, 0.025):
        t, x, v = sampled(omega, dt, duration)
        exact = exact_crossings(omega, t[-1])
        errors_h.append(np.max(np.abs(measure.crossings(t, x, v, level=0.5) - exact)))
        errors_l.append(np.max(np.abs(measure.crossings(t, x, level=0.5) - exact)))
    order_h = np.log2(errors_h[0] / errors_h[1]), np.log2(errors_h[1] / errors_h[2])
    order_l = np.log2(errors_l[0] / errors_l[1]), np.log2(errors_l[1] / errors_l[2])
    # cubic Hermite interpolation errs as h^4 f''''/384; linear as h^2 f''/8
    assert all(3.7 < o < 4.3 for o in order_h), order_h
    assert all(1.7 < o < 2.3 for o in order_l), order_l
    assert errors_h[-1] < 1e-6


def test_a_few_roots_found_one_at_a_time_are_the_vectorized_loops_bits(monkeypatch):
    """The scalar path of the crossings' Newton loop (measure.SCALAR_ROOTS roots or fewer)
    does the vectorized loop's operations in its order: the same bits, on brackets of
    every scale, up and down, and with flat slopes (where Newton stops at once)."""
    rng = np.random.default_rng(1)
    for trial in range(2000):
        n = int(rng.integers(1, measure.SCALAR_ROOTS + 1))
        y0 = -rng.random(n) * 10 ** rng.uniform(-12, 1, n)
        y1 = rng.random(n) * 10 ** rng.uniform(-12, 1, n)
        if trial % 2:
            y0, y1 = -y0, -y1
        d0 = rng.normal(size=n) * 10 ** rng.uniform(-3, 3, n)
        d1 = rng.normal(size=n) * 10 ** rng.uniform(-3, 3, n)
        if trial % 7 == 0:
            d0[:], d1[:] = 0.0, 0.0
        h = np.full(n, 10 ** rng.uniform(-5, -1))
        scalar = measure._hermite_root(y0, y1, d0, d1, h)
        monkeypatch.setattr(measure, "SCALAR_ROOTS", -1)
        vectorized = measure._hermite_root(y0, y1, d0, d1, h)
        monkeypatch.undo()
        assert np.array_equal(scalar, vectorized), trial
        assert np.all((scalar >= 0) & (scalar <= 1))


def test_crossing_directions():
    t, x, v = sampled(1.0, 0.01, 30.0, phase=0.0)
    up = measure.crossings(t, x, v, direction=+1)
    down = measure.crossings(t, x, v, direction=-1)
    both = measure.crossings(t, x, v)
    assert up.size + down.size == both.size
    np.testing.assert_allclose(np.diff(up), 2 * np.pi, rtol=1e-9)
    np.testing.assert_allclose(down, np.pi * (2 * np.arange(down.size) + 1), rtol=1e-9)


def test_crossings_of_a_level():
    t = np.linspace(0, 10, 1001)
    x = 2 * t
    np.testing.assert_allclose(measure.crossings(t, x, 2 * np.ones_like(t), level=7.0), [3.5])


def test_period_from_crossings():
    t, x, v = sampled(3.0, 0.02, 40.0)
    assert measure.period(measure.crossings(t, x, v), per_crossing=0.5) == pytest.approx(
        2 * np.pi / 3.0, rel=1e-9
    )
    with pytest.raises(ValueError, match="two crossings"):
        measure.period(np.array([1.0]))


def test_rate_of_a_wrapped_angle():
    t = np.linspace(0, 10, 2000)
    angle = np.angle(np.exp(1j * (1.7 * t + 0.4)))  # wrapped to (-pi, pi]
    assert measure.rate(t, angle) == pytest.approx(1.7, rel=1e-12)


def test_frequencies_and_signed_amplitudes_of_two_modes():
    t = np.arange(0, 60, 0.01)
    w1, w2 = 2.397, 5.787
    first = 1.0 * np.cos(w1 * t) + 0.5 * np.cos(w2 * t)
    second = 1.4142 * np.cos(w1 * t) - 0.7071 * np.cos(w2 * t)
    omegas, amplitudes = measure.frequencies(t, np.stack([first, second], 1), 2)
    np.testing.assert_allclose(omegas, [w1, w2], rtol=1e-10)
    np.testing.assert_allclose(amplitudes[:, 1] / amplitudes[:, 0], [1.4142, -1.4142], rtol=1e-8)


@pytest.mark.parametrize("fraction", [0.0, 0.25, 0.5, 0.75])
def test_fitted_frequencies_do_not_depend_on_a_whole_number_of_periods(fraction):
    """No spectral leakage in the fitted frequencies: a window of 12 + ``fraction`` slow
    periods (three modes, two columns, 2001 samples) gives the exact frequencies. The
    Hann-windowed spectral peak the fit starts from is off by 4.5e-6 to 1.2e-5 relative
    here, with the fraction; the least-squares fit of the whole model is not (measured
    0 here, at most 2.2e-16 over 24 random modes, phases and fractions). 1e-14: ten
    times the fit's stopping step (``xtol`` 1e-15). What leaks into a lab's fit is what
    its model leaves out (spring_chain: RK4's decay of the modes, carried in its
    tolerance)."""
    w = np.array([2.397, 5.787, 13.31])
    shapes = np.array([[1.0, 0.5, 0.2], [1.4142, -0.7071, 0.3]])
    t = np.linspace(0, (12 + fraction) * 2 * np.pi / w[0], 2001)
    signals = np.cos(np.outer(t, w) + [0.3, 1.1, 2.0]) @ shapes.T
    omegas, _ = measure.frequencies(t, signals, 3)
    np.testing.assert_allclose(omegas, w, rtol=1e-14, atol=0)


def test_relative_drift():
    assert measure.relative_drift(np.array([2.0, 2.1, 1.8])) == pytest.approx(0.1)


def test_a_weak_mode_beside_a_strong_one_is_found():
    """A component 1000x weaker than its neighbour is below the window's side lobes."""
    t = np.arange(0, 80, 0.01)
    signal = np.cos(2.2 * t) + 1e-3 * np.sin(20.17 * t + 0.4)
    omegas, amplitudes = measure.frequencies(t, signal, 2)
    np.testing.assert_allclose(omegas, [2.2, 20.17], rtol=1e-9)
    np.testing.assert_allclose(np.abs(amplitudes[:, 0]), [1.0, 1e-3], rtol=1e-6)


def test_a_few_peaks_refined_in_floats_are_the_vectorized_bits(monkeypatch):
    """extrema's refinement on Python floats (up to SCALAR_PEAKS peaks: Newton's loop,
    the flat-top fallback, the time and the value) gives the vectorized loop's numbers
    bit for bit: noisy, flat-topped, steep and sparse signals, 1 to 40 cycles."""
    from labs.engine import extrema as module

    rng = np.random.default_rng(3)
    scalar_trials = 0
    for trial in range(300):
        n = int(rng.integers(40, 400))
        t = np.cumsum(rng.uniform(0.5, 1.5, n)) * 10 ** rng.uniform(-4, 0)
        cycles = rng.uniform(1.0, 40.0)
        x = np.sin(2 * np.pi * cycles * t / t[-1] + rng.uniform(0, 6)) * 10 ** rng.uniform(-9, 3)
        if trial % 3 == 0:
            x = x + rng.normal(size=n) * 1e-3 * np.abs(x).max()
        if trial % 5 == 0:
            x = np.round(x, 1)  # flat tops: a zero curvature, a root off the window
        for kind in ("max", "min"):
            scalar = module.extrema(t, x, kind=kind)
            monkeypatch.setattr(module, "SCALAR_PEAKS", -1)
            vectorized = module.extrema(t, x, kind=kind)
            monkeypatch.undo()
            scalar_trials += 0 < scalar[0].size <= module.SCALAR_PEAKS
            for a, b in zip(scalar, vectorized, strict=True):
                assert np.array_equal(a, b, equal_nan=True), (trial, kind)
    assert scalar_trials > 300


def test_a_period_is_polyfits_slope_bit_for_bit():
    """period() fits the crossing times against their index with polyfit's own operations
    (measure._index_slope): the same bits as np.polyfit, whatever the count and spacing."""
    rng = np.random.default_rng(11)
    for n in [2, 3, 5, 8, 13, 40, 257, 3000]:
        for noise in (0.0, 1e-9, 1e-3, 0.3):
            times = np.cumsum(rng.uniform(0.5, 2.0) + rng.normal(scale=noise, size=n))
            for per in (1.0, 0.5):
                expected = float(np.polyfit(np.arange(n), times, 1)[0] / per)
                assert measure.period(times, per_crossing=per) == expected


def test_polyfit_is_numpys_bit_for_bit():
    """measure.polyfit (np.polyfit's operations without np.vander's per-row loop and the
    strided column sums, labs/engine/measure.py) gives np.polyfit's bits: run clocks,
    random abscissae over many decades, 1 to 3 degrees, 2 to 20 001 samples; and
    measure.polyfit_each, several fits against one abscissa in one stacked solve, each
    fit's own."""
    _check_polyfit([2, 3, 4, 8, 13, 313, 1027, 3138, 20_001], 60)


@pytest.mark.slow
def test_polyfit_is_numpys_bit_for_bit_over_a_million_samples():
    """measure.polyfit against np.polyfit over 10^6 samples (a long run's record)."""
    _check_polyfit([1_000_003], 9)


def _check_polyfit(sizes: list[int], least: int) -> None:
    rng = np.random.default_rng(23 + len(sizes))
    trials = 0
    for n in sizes:
        for deg in (1, 2, 3):
            if n <= deg:
                continue
            clock = rng.uniform(1e-5, 1e-2) * np.arange(n) + rng.choice([0.0, rng.normal()])
            spread = rng.normal(scale=10 ** rng.uniform(-6, 6), size=n)
            for x in (clock, np.sort(spread), spread):
                y = rng.normal(size=n) * 10 ** rng.uniform(-8, 8) + rng.normal() * x
                assert np.array_equal(measure.polyfit(x, y, deg), np.polyfit(x, y, deg))
                trials += 1
            if n < 100_000:
                ys = [rng.normal(size=n) * 10 ** rng.uniform(-8, 8) for _ in range(4)]
                ys[1] = ys[1] + 2.0 * clock  # a trend
                ys[2] = np.full(n, 3.0)  # a constant
                each = measure.polyfit_each(clock, ys, deg)
                for y, fitted in zip(ys, each, strict=True):
                    assert np.array_equal(fitted, np.polyfit(clock, y, deg))
    assert trials >= least


def test_lstsq_is_numpys_bit_for_bit():
    """measure.lstsq (numpy's LAPACK gufunc without its wrapper) gives np.linalg.lstsq's
    solution and rank, for one right-hand side or several, full rank or not."""
    rng = np.random.default_rng(29)
    for m, n in [(8, 2), (40, 3), (1200, 18), (5, 5), (3, 4)]:
        a = rng.normal(size=(m, n))
        if n > 2:
            a[:, -1] = a[:, 0]  # rank deficient
        for b in (rng.normal(size=m), rng.normal(size=(m, 3))):
            for rcond in (None, m * np.finfo(float).eps):
                x, rank = measure.lstsq(a, b, rcond)
                expected, _, expected_rank, _ = np.linalg.lstsq(a, b, rcond)
                assert np.array_equal(x, expected) and rank == expected_rank


def test_the_first_crossings_are_the_first_of_all():
    t = np.linspace(0.0, 20.0, 2001)
    x, v = np.sin(3.0 * t), 3.0 * np.cos(3.0 * t)
    every = measure.crossings(t, x, v)
    for count in (0, 1, 5, every.size, every.size + 3):
        assert np.array_equal(measure.crossings(t, x, v, first=count), every[:count])


def test_first_crossings_of_columns_are_each_columns_own_bit_for_bit():
    """first_crossings searches every column at once: each column's first crossing is
    crossings(..., first=1)'s, bit for bit, in each direction, and None where a column
    never crosses its level."""
    rng = np.random.default_rng(5)
    t = np.cumsum(rng.uniform(0.5, 1.5, 300)) * 5e-2
    columns = 6
    phases = rng.uniform(0, 6, columns)
    x = np.sin(np.outer(t, rng.uniform(0.5, 4.0, columns)) + phases)
    v = np.cos(np.outer(t, rng.uniform(0.5, 4.0, columns)) + phases)
    levels = (*rng.uniform(-0.9, 0.9, columns - 1).tolist(), 2.0)  # the last never crossed
    for direction in (-1, 0, 1):
        found = measure.first_crossings(t, x, v, levels, direction=direction)
        for j, level in enumerate(levels):
            own = measure.crossings(t, x[:, j], v[:, j], level=level, direction=direction, first=1)
            assert found[j] == (float(own[0]) if own.size else None), (direction, j)
        if direction == 0:
            assert found[-1] is None and all(time is not None for time in found[:-1])
