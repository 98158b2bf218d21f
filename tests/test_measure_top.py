"""labs.engine.extrema on signals with known answers: peak refinement and Hermite values."""

import numpy as np
import pytest

from labs.engine.extrema import extrema, hermite_at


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
