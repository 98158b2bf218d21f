"""Reading a record a block of samples at a time, to the same numbers as reading it whole.

A measurement that derives signals the length of the run (a top's tilt, azimuth, rates
and invariants: a dozen float64 values a sample) holds them all at once beside the record
itself, so its memory grows with the steps. Read a block at a time, it holds one block's
signals, however long the run; these helpers keep the numbers those of the whole run:

* :func:`record_blocks`: the trajectory in consecutive blocks of :data:`READ_SAMPLES`
  samples (views of its arrays, no copy; a streamed record's pages are read back one
  block at a time).
* :class:`Stitcher`: a block's signal with the last samples before it in front, for what
  looks at neighbouring samples (a peak refined on the 5 samples around it, a crossing
  between two): every sample pair or window of the whole run then lies inside exactly one
  stitched block.
* :class:`Unwrapping`: :func:`numpy.unwrap`'s arithmetic carried from one block to the
  next, bit for bit the whole run's unwrapped angle (its running sum of 2 pi corrections
  continues; ``numpy.cumsum`` adds in order, so the carried sum is the same number).
* :class:`Slope`: the least-squares slope of y against x, its centred sums accumulated
  block by block (Chan, Golub and LeVeque's pairwise update): the same fit as
  ``np.polyfit(x, y, 1)[0]`` but not the same rounding (polyfit solves by LAPACK's SVD
  over every sample at once); measured 0 to 4.4e-16 relative apart (2 eps) on the tops'
  precession rates, identical at their defaults (tests/test_memory.py).

Each is tested against the whole-run arithmetic in ``tests/test_memory.py``.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from labs.engine.simulate import Trajectory

#: samples read at a time: a top's signals of one block, with their temporaries, are
#: about 20 float64 values a sample, some 1.3 MB; the tops' default runs are 1.6 k to
#: 7.5 k samples (one block). Measuring the steady top's 75 k samples took the same CPU
#: time in blocks of 4096, 8192 and 65 536 samples as whole (18-32 ms, load 20)
READ_SAMPLES = 8192


def record_blocks(traj: Trajectory, samples: int | None = None) -> Iterator[Trajectory]:
    """The trajectory in consecutive blocks of ``samples`` (default :data:`READ_SAMPLES`)
    samples: views of its arrays, no copy. A streamed record's pages read back are let
    go of after each block (``traj.release``): the process then holds one block's pages
    of it, where reading a 2.35 M-step record whole had mapped 452 MiB of it back."""
    samples = samples or READ_SAMPLES
    for start in range(0, traj.time.size, samples):
        yield traj.rows(slice(start, start + samples))
        if traj.release is not None:
            traj.release()


class Stitcher:
    """A signal given a block at a time, each block returned with the last ``overlap``
    samples of the signal before it in front (copies of the same values), so that every
    ``overlap + 1`` consecutive samples of the whole run lie together in one returned
    block; between blocks it keeps only those ``overlap`` samples."""

    def __init__(self, overlap: int) -> None:
        self.overlap = overlap
        self._tail: np.ndarray | None = None

    def __call__(self, block: np.ndarray) -> np.ndarray:
        joined = block if self._tail is None else np.concatenate([self._tail, block])
        self._tail = joined[max(0, joined.shape[0] - self.overlap) :].copy()
        return joined


class Unwrapping:
    """:func:`numpy.unwrap` (period 2 pi) of an angle given a block at a time.

    ``numpy.unwrap(p)`` is ``p[0]``, then ``p[k] + S_k``, S_k the running sum (in order)
    of the corrections c_j = mod(d_j + pi, 2 pi) - pi - d_j of the differences
    d_j = p[j] - p[j - 1] of at least pi. Called on consecutive blocks, this carries the
    last raw angle and S to the next block, so each block's result is, bit for bit, that
    part of the whole run's unwrapped angle.
    """

    def __init__(self) -> None:
        self._last: float | None = None
        self._sum = 0.0

    def __call__(self, raw: np.ndarray) -> np.ndarray:
        raw = np.asarray(raw, dtype=float)
        if raw.size == 0:
            return raw.copy()
        first = self._last is None
        extended = raw if first else np.concatenate([[self._last], raw])
        differences = np.diff(extended)
        # numpy.unwrap's own steps, its period 2 pi and discontinuity pi
        period = 2 * np.pi
        high = period / 2
        low = -high
        wrapped = np.mod(differences - low, period) + low
        np.copyto(wrapped, high, where=(wrapped == low) & (differences > 0))
        corrections = wrapped - differences
        np.copyto(corrections, 0, where=abs(differences) < high)
        running = np.cumsum(np.concatenate([[self._sum], corrections]))
        unwrapped = np.array(raw, copy=True)
        if first:
            unwrapped[1:] = raw[1:] + running[1:]
        else:
            unwrapped[:] = raw + running[1:]
        self._last, self._sum = float(raw[-1]), float(running[-1])
        return unwrapped


class Slope:
    """The least-squares slope of y against x over samples added a block at a time.

    Each block's count n_b, means and centred sums S_xx, S_xy are combined with those so
    far: with d_x, d_y the differences of the means, S_xx += S_xx,b + d_x^2 n n_b/(n + n_b)
    and S_xy += S_xy,b + d_x d_y n n_b/(n + n_b) (Chan, Golub and LeVeque 1979); the slope
    is S_xy/S_xx. Centred sums keep the rounding at a few eps relative (no cancellation
    of large raw sums); the memory is one block's temporaries.
    """

    def __init__(self) -> None:
        self.count = 0
        self._mean_x = 0.0
        self._mean_y = 0.0
        self._sxx = 0.0
        self._sxy = 0.0

    def add(self, x: np.ndarray, y: np.ndarray) -> None:
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        n = x.size
        if n == 0:
            return
        mean_x, mean_y = float(np.mean(x)), float(np.mean(y))
        dx, dy = x - mean_x, y - mean_y
        sxx, sxy = float(np.dot(dx, dx)), float(np.dot(dx, dy))
        total = self.count + n
        weight = self.count * n / total
        delta_x, delta_y = mean_x - self._mean_x, mean_y - self._mean_y
        self._sxx += sxx + delta_x * delta_x * weight
        self._sxy += sxy + delta_x * delta_y * weight
        self._mean_x += delta_x * n / total
        self._mean_y += delta_y * n / total
        self.count = total

    @property
    def slope(self) -> float:
        if self.count < 2 or self._sxx == 0.0:
            raise ValueError(f"a slope needs two distinct abscissae, got {self.count} samples")
        return self._sxy / self._sxx
