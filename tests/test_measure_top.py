"""labs.engine.extrema on signals with known answers: peak refinement, cubic and quintic
Hermite values and peaks."""

import numpy as np
import pytest

from labs.engine.extrema import QUINTIC, extrema, hermite_at, quintic_at, quintic_stationary


def test_extrema_of_a_sinusoid_beat_the_sample_maximum():
    # x = 1 + 0.3 sin(w t + phase): maxima 1.3 at w t + phase = pi/2 + 2 pi k
    w, phase, dt = 2.0, 0.37, 0.05
    t = np.arange(0, 20, dt)
    x = 1 + 0.3 * np.sin(w * t + phase)
    times, values = extrema(t, x)
    exact_times = (np.pi / 2 - phase + 2 * np.pi * np.arange(-1, times.size + 1)) / w
    exact_times = exact_times[exact_times > t[2]][: times.size]
    nearest = np.array([x[np.argmin(np.abs(t - tk))] for tk in times])
    # a sample maximum is off by up to 0.3 (w dt / 2)^2 / 2 = 4e-4 (here at least 1e-5 at
    # some peak); the quartic through 5 samples by about 0.3 (w dt)^6 / 3000 = 1e-9
    assert np.max(np.abs(values - 1.3)) < 1e-8
    assert np.max(1.3 - nearest) > 1e-5
    np.testing.assert_allclose(times, exact_times, atol=1e-5)
    lows_t, lows = extrema(t, x, kind="min")
    assert np.max(np.abs(lows - 0.7)) < 1e-8 and abs(lows_t.size - times.size) <= 1


def test_extrema_refinement_error_falls_fast_with_the_step():
    errors = []
    for dt in (0.2, 0.1, 0.05):
        t = np.arange(0, 10, dt)
        _, values = extrema(t, np.cos(1.3 * t + 0.1))
        errors.append(np.max(np.abs(values - 1)))
    # the quartic's peak error falls as dt^5 or faster (dt^6 at a symmetric peak, where
    # odd terms cancel: measured 19x then 56x-64x per halving); ask for 12x, three times
    # the sample maximum's 4x
    assert errors[0] / errors[1] > 12 and errors[1] / errors[2] > 12


def test_extrema_arguments_are_checked():
    t = np.linspace(0, 1, 50)
    with pytest.raises(ValueError, match="kind"):
        extrema(t, t, kind="top")
    with pytest.raises(ValueError, match="points"):
        extrema(t, t, points=4)
    times, values = extrema(t, t)  # monotonic: no interior maximum
    assert times.size == 0 and values.size == 0


def test_hermite_is_exact_on_cubics_and_fourth_order_on_smooth_signals():
    t = np.linspace(0, 2, 21)
    cubic = 2 * t**3 - t**2 + 0.5 * t - 1
    slope = 6 * t**2 - 2 * t + 0.5
    at = np.array([0.0, 0.013, 0.77, 1.999, 2.0])
    np.testing.assert_allclose(
        hermite_at(t, cubic, slope, at), 2 * at**3 - at**2 + 0.5 * at - 1, atol=1e-13
    )
    errors = []
    for n in (21, 41):
        t = np.linspace(0, 2, n)
        at = np.linspace(0.01, 1.99, 97)
        errors.append(
            np.max(np.abs(hermite_at(t, np.sin(3 * t), 3 * np.cos(3 * t), at) - np.sin(3 * at)))
        )
    assert 12 < errors[0] / errors[1] < 20  # O(dt^4): 16x per halving
    with pytest.raises(ValueError, match="outside"):
        hermite_at(t, np.sin(t), np.cos(t), [2.5])


def test_quintic_is_exact_on_quintics_and_sixth_order_within_its_bound():
    t = np.linspace(0, 2, 21)
    x = t**5 - 2 * t**4 + 0.5 * t**2 - 1
    v = 5 * t**4 - 8 * t**3 + t
    a = 20 * t**3 - 24 * t**2 + 1
    at = np.array([0.0, 0.013, 0.77, 1.999, 2.0])
    exact = at**5 - 2 * at**4 + 0.5 * at**2 - 1
    np.testing.assert_allclose(quintic_at(t, x, v, a, at), exact, atol=1e-13)
    errors = []
    for n in (21, 41):
        t = np.linspace(0, 2, n)
        at = np.linspace(0.01, 1.99, 197)
        s, c = np.sin(3 * t), np.cos(3 * t)
        error = np.max(np.abs(quintic_at(t, s, 3 * c, -9 * s, at) - np.sin(3 * at)))
        # within the bound h^6 max|x^(6)|/46080 = h^6 3^6/46080, and near it
        h = t[1] - t[0]
        assert 0.3 < error / (QUINTIC * h**6 * 3**6) <= 1
        errors.append(error)
    assert 50 < errors[0] / errors[1] < 80  # O(dt^6): 64x per halving
    with pytest.raises(ValueError, match="outside"):
        quintic_at(t, s, c, -s, [2.5])


def test_quintic_takes_an_interval_own_second_derivative_where_it_jumps():
    """x = t^2/2 up to t = 1 and 1/2 + (t - 1) after (x'' jumps from 1 to 0 at a sample):
    with each interval's own x'' at its end, both pieces are reproduced exactly; with the
    sample's (the right limit) the interval before the jump is off."""
    t = np.linspace(0, 2, 11)
    x = np.where(t < 1, 0.5 * t**2, 0.5 + (t - 1))
    v = np.where(t < 1, t, 1.0)
    a = np.where(t < 1, 1.0, 0.0)  # at t = 1 the right limit, as a run records it
    end = a[1:].copy()
    end[4] = 1.0  # the interval [0.8, 1] ends under x'' = 1
    at = np.array([0.85, 0.9, 0.95, 1.3])
    exact = np.where(at < 1, 0.5 * at**2, 0.5 + (at - 1))
    np.testing.assert_allclose(quintic_at(t, x, v, a, at, d2xdt2_end=end), exact, atol=1e-15)
    assert np.max(np.abs(quintic_at(t, x, v, a, at) - exact)) > 1e-5


def test_quintic_peaks_of_a_damped_sinusoid():
    w, zeta, dt = 2.0, 0.1, 0.05
    t = np.arange(0, 12, dt)
    lam = complex(-zeta * w, w * np.sqrt(1 - zeta**2))
    z = np.exp(lam * t)
    x, v, a = z.imag, (lam * z).imag, (lam * lam * z).imag
    up = np.flatnonzero((v[:-1] > 0) & (v[1:] <= 0))
    near = t[up] + dt * v[up] / (v[up] - v[up + 1])  # linear guesses, off by O(dt^2)
    times, values = quintic_stationary(t, x, v, a, near)
    phase = np.angle(lam)  # v = |lam| e^(Re lam t) sin(wd t + phase) = 0
    exact_t = (np.pi - phase + 2 * np.pi * np.arange(times.size)) / lam.imag
    exact = np.exp(lam * exact_t).imag
    np.testing.assert_allclose(times, exact_t, atol=1e-9)
    # the value's error is the interpolant's, under h^6 w^6 |x|/46080 = 9e-12 |x|
    assert np.max(np.abs(values - exact) / exact) < QUINTIC * (w * dt) ** 6


def test_wide_hermite_is_exact_on_septics_and_eighth_order_within_its_bound():
    from labs.engine.extrema import WIDE, wide_hermite_at, wide_hermite_crossing

    t = np.linspace(0.0, 1.0, 11)
    coefficients = [0.3, -1.0, 0.5, 2.0, -0.7, 0.1, 1.5, -2.0]
    septic, slope = np.polyval(coefficients, t), np.polyval(np.polyder(coefficients), t)
    at = np.array([0.0, 0.03, 0.47, 0.55, 0.99, 1.0])  # the ends' intervals too
    np.testing.assert_allclose(
        wide_hermite_at(t, septic, slope, at), np.polyval(coefficients, at), atol=1e-13
    )
    # sin(w t), w h = 0.3: within the middle interval's bound (w h)^8 WIDE, and each halving
    # of h divides the error by about 2^8
    errors = []
    for n in (41, 81):
        t = np.linspace(0.0, 4.0, n)
        w, h = 12.0, t[1] - t[0]
        at = np.linspace(1.0, 3.0, 97)
        error = np.max(
            np.abs(wide_hermite_at(t, np.sin(w * t), w * np.cos(w * t), at) - np.sin(w * at))
        )
        assert error <= (w * h) ** 8 * WIDE
        errors.append(error)
    assert 150 < errors[0] / errors[1] < 400
    # the crossing of 0.2 by sin(w t), refined from a poor estimate in its interval
    t = np.linspace(0.0, 1.0, 41)
    w = 12.0
    exact = np.arcsin(0.2) / w
    near = exact + 0.3 * (t[1] - t[0])
    found = wide_hermite_crossing(t, np.sin(w * t), w * np.cos(w * t), [near], level=0.2)
    assert found[0] == pytest.approx(exact, abs=(w * (t[1] - t[0])) ** 8 * WIDE / w * 4)
    with pytest.raises(ValueError, match="outside"):
        wide_hermite_at(t, np.sin(t), np.cos(t), [2.0])
