"""The report's figures as standalone SVG text (matplotlib, Agg, no pyplot state).

Text is SVG text in the browser's sans-serif font (glyphs drawn as paths made every
figure 40 kB before its first data point), a fixed ``svg.hashsalt`` and no date in the
metadata, so the same numbers give the same bytes. A long line is thinned to the minimum
and maximum of each of about 600 buckets (:func:`_envelope`): at the figure's width (about
1100 px) that draws the same line as every sample, at a tenth of the bytes.
"""

from __future__ import annotations

import io
import math
from collections.abc import Sequence

import matplotlib

matplotlib.use("Agg")

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import NullFormatter

from labs.report.invariants import Invariant

_STYLE = {
    "svg.hashsalt": "dynlab-report",
    "svg.fonttype": "none",
    "font.family": "sans-serif",
    "font.sans-serif": ["DejaVu Sans", "Arial", "Helvetica"],
    "font.size": 9.0,
    "axes.grid": True,
    "grid.alpha": 0.3,
}
SIMULATED, PREDICTED, TOLERANCE = "#c0392b", "#1f4e79", "#7f8c8d"


def _svg(figure: Figure) -> str:
    buffer = io.StringIO()
    with matplotlib.rc_context(_STYLE):
        figure.savefig(buffer, format="svg", metadata={"Date": None})
    return buffer.getvalue()


def _figure(
    width: float = 6.0, height: float = 3.6, *, rows: int = 1, cols: int = 1
) -> tuple[Figure, np.ndarray]:
    with matplotlib.rc_context(_STYLE):
        # fixed margins in inches, room for tick labels, axis labels and titles: a layout
        # engine or a tight bounding box lays the text out again, 1.7x the cost of a figure
        figure = Figure(figsize=(width, height))
        axes = np.atleast_1d(figure.subplots(rows, cols, squeeze=False)).ravel()
        figure.subplots_adjust(
            left=0.85 / width,
            right=1 - 0.2 / width,
            bottom=0.5 / height,
            top=1 - 0.35 / height,
            wspace=0.5 if cols > 1 else 0.2,
            hspace=0.3,
        )
    return figure, axes


def warm_up() -> None:
    """Draw a small log-log figure once: the first one loads matplotlib's fonts and
    mathtext parser (about 1.5 s), which forked workers then inherit instead of each
    paying it again."""
    with matplotlib.rc_context(_STYLE):
        figure, (ax,) = _figure()
        ax.loglog([1e-3, 1e-2], [1e-6, 1e-4], "o-", label="x")
        ax.legend()
        ax.set_xlabel("x (s)")
        _svg(figure)


def convergence(
    scales: Sequence[float],
    errors: Sequence[float | None],
    *,
    observed_order: float | None,
    expected_order: float,
    quantity: str,
    axis_label: str,
) -> str:
    """log-log error against the ladder's step (or parameter), the fitted line of slope
    ``observed_order`` and a line of slope ``expected_order`` through the smallest step."""
    with matplotlib.rc_context(_STYLE):
        figure, (ax,) = _figure()
        points = [
            (s, e)
            for s, e in zip(scales, errors, strict=True)
            if e is not None and e > 0 and math.isfinite(e)
        ]
        if points:
            x, y = np.array(points).T
            ax.loglog(x, y, "o", color=SIMULATED, label=f"|error| of {quantity}")
            span = np.geomspace(x.min() / 1.3, x.max() * 1.3, 50)
            if len(points) >= 2 and observed_order is not None and math.isfinite(observed_order):
                slope, intercept = np.polyfit(np.log(x), np.log(y), 1)
                ax.loglog(
                    span,
                    np.exp(intercept) * span**slope,
                    "-",
                    color=SIMULATED,
                    lw=1,
                    label=f"fitted order {slope:.3f}",
                )
            anchor = int(np.argmin(x))
            ax.loglog(
                span,
                y[anchor] * (span / x[anchor]) ** expected_order,
                "--",
                color=PREDICTED,
                lw=1,
                label=f"expected slope {expected_order:g}",
            )
            ax.legend(loc="best")
        else:
            ax.text(
                0.5, 0.5, "no positive finite error to plot", ha="center", transform=ax.transAxes
            )
        ax.xaxis.set_minor_formatter(NullFormatter())  # minor labels collide on a decade
        ax.set_xlabel(axis_label)
        ax.set_ylabel("error")
        ax.set_title(f"convergence of {quantity}")
        return _svg(figure)


def invariant_drift(lines: Sequence[tuple[str, Invariant]]) -> str:
    """(value - value0) / scale over time, one labelled line per invariant (the cases of a
    run, the components of one angular momentum), all of one family."""
    with matplotlib.rc_context(_STYLE):
        figure, (ax,) = _figure(height=3.0)
        first = lines[0][1]
        for label, invariant in lines:
            ax.plot(
                *_envelope(np.asarray(invariant.time), np.asarray(invariant.drift)),
                lw=1,
                label=f"{label} (/ {invariant.scale:.4g} {invariant.unit})",
                **({"color": SIMULATED} if len(lines) == 1 else {}),
            )
        ax.axhline(0.0, color=TOLERANCE, lw=0.8)
        if len(lines) > 1:
            ax.legend(loc="best", fontsize=7)
            ax.set_ylabel("relative change")
        else:
            ax.set_ylabel(f"change / {first.scale:.4g} {first.unit}")
        ax.set_xlabel("time (s)")
        ax.set_title(f"{first.family}: drift relative to {first.scale_meaning}")
        ax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 3))
        return _svg(figure)


def _envelope(x: np.ndarray, y: np.ndarray, buckets: int = 600) -> tuple[np.ndarray, ...]:
    """``(x, y)`` thinned to the first, smallest, largest and last sample of each of
    ``buckets`` runs of samples, in order: every peak and trough stays where it was (an
    every-k-th thinning would alias an oscillation), at most 4 points a bucket."""
    n = x.shape[0]
    if n <= 4 * buckets:
        return x, y
    edges = np.linspace(0, n, buckets + 1).astype(int)
    keep = [edges[:-1], edges[1:] - 1]
    finite = np.where(np.isfinite(y), y, 0.0)
    for low, high in zip(edges[:-1], edges[1:], strict=True):
        part = finite[low:high]
        keep.append(np.array([low + int(np.argmin(part)), low + int(np.argmax(part))]))
    index = np.unique(np.concatenate(keep))
    return x[index], y[index]


def time_history(label: str, curve: dict) -> str:
    """Simulated and predicted against time, and their difference."""
    with matplotlib.rc_context(_STYLE):
        figure, (top, bottom) = _figure(height=4.6, rows=2)
        t, sim, pred = (
            np.asarray(curve[k], dtype=float) for k in ("time", "simulated", "predicted")
        )
        unit = curve.get("unit", "")
        top.plot(*_envelope(t, pred), "-", color=PREDICTED, lw=2.2, alpha=0.6, label="predicted")
        top.plot(*_envelope(t, sim), "-", color=SIMULATED, lw=0.9, label="simulated")
        top.set_ylabel(f"{label} ({unit})" if unit else label)
        top.legend(loc="best")
        top.set_title(f"{label}: simulated against predicted")
        bottom.plot(*_envelope(t, sim - pred), color=SIMULATED, lw=0.9)
        bottom.set_xlabel("time (s)")
        bottom.set_ylabel("simulated - predicted")
        bottom.ticklabel_format(axis="y", style="sci", scilimits=(-2, 3))
        return _svg(figure)


def sweep(parameter: str, unit: str, values: Sequence[float], quantities: Sequence[dict]) -> str:
    """For each quantity: simulated and predicted against the swept parameter (top) and
    the error with its tolerance (bottom, log scale where positive)."""
    n = max(1, len(quantities))
    with matplotlib.rc_context(_STYLE):
        figure, axes = _figure(width=3.2 * n, height=5.0, rows=2, cols=n)
        x = np.asarray(values, dtype=float)
        for i, q in enumerate(quantities):
            top, bottom = axes[i], axes[n + i]
            top.plot(x, _floats(q["predicted"]), "-", color=PREDICTED, label="predicted")
            top.plot(x, _floats(q["simulated"]), "o", ms=3.5, color=SIMULATED, label="simulated")
            top.set_title(q["name"])
            top.set_ylabel(q["unit"])
            top.legend(loc="best", fontsize=7)
            errors, tolerances = _floats(q["error"]), _floats(q["tolerance"])
            positive = np.all(errors[np.isfinite(errors)] > 0) and np.all(tolerances > 0)
            draw = bottom.semilogy if positive else bottom.plot
            draw(x, errors, "o", ms=3.5, color=SIMULATED, label="error")
            draw(x, tolerances, "--", color=TOLERANCE, label="tolerance")
            bottom.set_xlabel(f"{parameter} ({unit})")
            bottom.legend(loc="best", fontsize=7)
        return _svg(figure)


def _floats(values: Sequence[float | None]) -> np.ndarray:
    return np.array([math.nan if v is None else float(v) for v in values])
