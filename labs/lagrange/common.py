"""What the lagrange labs share: the helpers, parameter bases and tolerances that more
than one of the family's systems (or its tests) use."""

from __future__ import annotations

import math

import numpy as np

from labs.engine import measure


def _cases(trajectories: list, count: int) -> list:
    if len(trajectories) != count:
        raise ValueError(f"expected {count} cases, got {len(trajectories)}")
    return trajectories


#: samples handed to measure.frequencies: its least-squares fit costs in proportion to
#: them, and a noise-free sum of sinusoids fixes its frequencies as well from a couple of
#: thousand samples as from all, provided each period keeps SAMPLES_PER_PERIOD of them
FIT_SAMPLES = 2000


SAMPLES_PER_PERIOD = 20


def _fastest_peak(t: np.ndarray, signals: np.ndarray, count: int) -> float:
    """The fastest of the ``count`` strongest peaks of the recorded signals' spectrum,
    rad/s: local maxima of the Hann-windowed spectrum summed over the columns, at the
    full sampling rate. It is read from the trajectory alone (no closed form), and only
    sets how finely the fit samples: one bin (2 pi / T) of error in it changes the
    samples per period by a fraction of a sample."""
    y = np.asarray(signals, dtype=float).reshape(t.size, -1)
    window = np.hanning(t.size)[:, None]
    spectrum = np.abs(np.fft.rfft((y - y.mean(axis=0)) * window, axis=0)).sum(axis=1)
    inner = spectrum[1:-1]
    peaks = np.flatnonzero((inner >= spectrum[:-2]) & (inner > spectrum[2:])) + 1
    if peaks.size == 0:
        raise ValueError("the recorded signals have no spectral peak to fit")
    strongest = peaks[np.argsort(spectrum[peaks])[-count:]]
    return float((np.max(strongest) + 1) * 2 * math.pi / (t.size * (t[1] - t[0])))


def _fit_frequencies(
    t: np.ndarray, signals: np.ndarray, count: int
) -> tuple[np.ndarray, np.ndarray]:
    """measure.frequencies on every k-th sample: k = n / FIT_SAMPLES, but no more than
    keeps SAMPLES_PER_PERIOD samples in a period of the fastest of the ``count``
    strongest frequencies the recorded signals hold (:func:`_fastest_peak`; one bin
    above it)."""
    fastest = _fastest_peak(t, signals, count)
    per_period = 2 * math.pi / (fastest * (t[1] - t[0]))
    stride = max(1, min(math.ceil(t.size / FIT_SAMPLES), int(per_period / SAMPLES_PER_PERIOD)))
    return measure.frequencies(t[::stride], signals[::stride], count)


def _leading(inside: np.ndarray) -> slice:
    """The samples before ``inside`` first turns False (the first stretch only)."""
    outside = np.flatnonzero(~inside)
    return slice(0, int(outside[0]) if outside.size else inside.size)


def _frequency_from_crossings(
    t: np.ndarray, x: np.ndarray, rate: np.ndarray, level: float = 0.0
) -> float:
    """2 pi / period from upward crossings of ``level`` (Hermite, O(dt^4))."""
    return 2 * math.pi / measure.period(measure.crossings(t, x, rate, level=level, direction=1))
