"""The report's figures as standalone SVG text, drawn by :mod:`labs.report.svgplot`.

Every figure is as wide as the page's column (1056 px), so an ``<img>`` at 100 % shows
its text at the size it was written; every axis is labelled with its quantity and unit.
A long line is thinned to the minimum and maximum of each of 500 buckets
(:func:`_envelope`): at the figure's width that draws the same line as every sample, at
a tenth of the bytes. The same numbers give the same bytes.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from labs.report.invariants import Invariant
from labs.report.svgplot import Level, Panel, Series, figure
from labs.report.units import axis_label as labelled
from labs.report.units import unit_text

SIMULATED, PREDICTED, TOLERANCE = "#c0392b", "#1f4e79", "#7f8c8d"
#: colours of several lines in one panel (matplotlib's "tab10", which the report used)
PALETTE = (
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
    "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf",
)  # fmt: skip
#: the page's column (px): figures are drawn at the width they are shown
WIDTH = 1056.0


def convergence(
    scales: Sequence[float],
    errors: Sequence[float | None],
    *,
    observed_order: float | None,
    expected_order: float,
    quantity: str,
    axis_label: str,
    error_label: str = "|error|",
) -> str:
    """log-log error against the ladder's step (or parameter), the fitted line of slope
    ``observed_order`` and a line of slope ``expected_order`` through the smallest step.
    ``error_label``: the y axis, e.g. "relative |error| (dimensionless)"."""
    points = [
        (s, e)
        for s, e in zip(scales, errors, strict=True)
        if e is not None and e > 0 and math.isfinite(e) and s > 0
    ]
    series: list[Series] = []
    if points:
        x, y = np.array(points).T
        series.append(Series(x, y, SIMULATED, f"|error| of {quantity}", width=0, marker=4.5))
        # a power law is a straight line on log-log axes: its two ends draw it
        span = np.array([x.min() / 1.3, x.max() * 1.3])
        if len(points) >= 2 and observed_order is not None and math.isfinite(observed_order):
            slope, intercept = np.polyfit(np.log(x), np.log(y), 1)
            series.append(
                Series(
                    span,
                    np.exp(intercept) * span**slope,
                    SIMULATED,
                    f"fitted order {slope:.3f}",
                    width=1.3,
                )
            )
        anchor = int(np.argmin(x))
        series.append(
            Series(
                span,
                y[anchor] * (span / x[anchor]) ** expected_order,
                PREDICTED,
                f"expected slope {expected_order:g}",
                width=1.3,
                dash="6 4",
            )
        )
    panel = Panel(
        series,
        axis_label,
        error_label,
        title=f"convergence of {quantity}",
        xlog=True,
        ylog=True,
        x_subdecades=True,
        empty_message="no positive finite error to plot",
    )
    return figure([panel], width=WIDTH, panel_height=360)


def invariant_drift(lines: Sequence[tuple[str, Invariant]]) -> str:
    """(value - value0) / scale over time, one labelled line per invariant (the cases of a
    run, the components of one angular momentum), all of one family."""
    first = lines[0][1]
    series = []
    for k, (label, invariant) in enumerate(lines):
        series.append(
            Series(
                *_envelope(np.asarray(invariant.time), np.asarray(invariant.drift)),
                SIMULATED if len(lines) == 1 else PALETTE[k % len(PALETTE)],
                f"{label} (/ {invariant.scale:.4g} {unit_text(invariant.unit)})".replace(" )", ")"),
                width=1.2,
            )
        )
    if len(lines) > 1:
        ylabel = "relative change (dimensionless)"
    else:
        ylabel = f"change / {first.scale:.4g} {unit_text(first.unit)}".rstrip()
    panel = Panel(
        series,
        "time (s)",
        ylabel,
        title=f"{first.family}: drift relative to {first.scale_meaning}",
        levels=[Level(0.0, TOLERANCE)],
        legend=len(lines) > 1,
    )
    return figure([panel], width=WIDTH, panel_height=330)


def _envelope(x: np.ndarray, y: np.ndarray, buckets: int = 500) -> tuple[np.ndarray, ...]:
    """``(x, y)`` thinned to the smallest and largest sample of each of ``buckets`` runs
    of samples (and the first and last sample), in order: every peak and trough stays
    where it was (an every-k-th thinning would alias an oscillation). At the figure's
    1056 px, a bucket is about 2 px wide: the line drawn is the line of every sample."""
    n = x.shape[0]
    if n <= 2 * buckets:
        return x, y
    edges = np.linspace(0, n, buckets + 1).astype(int)
    finite = np.where(np.isfinite(y), y, 0.0)
    starts = edges[:-1]  # every bucket holds at least 2 samples (n > 2 buckets)
    # each bucket's first smallest and first largest sample (as argmin and argmax pick),
    # for all buckets at once: a numpy call per bucket was a quarter of the figures' time
    bucket = np.repeat(np.arange(buckets), np.diff(edges))
    keep = [np.array([0, n - 1])]
    for extreme in (np.minimum, np.maximum):
        at = np.flatnonzero(finite == extreme.reduceat(finite, starts)[bucket])
        keep.append(at[np.unique(bucket[at], return_index=True)[1]])
    index = np.unique(np.concatenate(keep))
    return x[index], y[index]


def time_history(label: str, curve: dict) -> str:
    """Simulated and predicted against time, and their difference."""
    t, sim, pred = (np.asarray(curve[k], dtype=float) for k in ("time", "simulated", "predicted"))
    unit = curve.get("unit", "")
    top = Panel(
        [
            Series(*_envelope(t, pred), PREDICTED, "predicted", width=3.0, opacity=0.55),
            Series(*_envelope(t, sim), SIMULATED, "simulated", width=1.2),
        ],
        "time (s)",
        labelled(label, unit),
        title=f"{label}: simulated against predicted",
    )
    bottom = Panel(
        [Series(*_envelope(t, sim - pred), SIMULATED, width=1.2)],
        "time (s)",
        labelled("simulated − predicted", unit),
        levels=[Level(0.0, TOLERANCE)],
        legend=False,
    )
    return figure([top, bottom], width=WIDTH, panel_height=260)


#: panels a row in a sweep's grid; the figure is as wide as the page (1056 px)
SWEEP_COLUMNS = 3


def sweep(parameter: str, unit: str, values: Sequence[float], quantities: Sequence[dict]) -> str:
    """A grid of panels, three a row at the page's width: one per quantity, simulated
    (points) and predicted (line) against the swept parameter, its worst error against
    tolerance in the title; and a last panel with every quantity's error divided by its
    tolerance (log scale; at most 1 passes)."""
    x = np.asarray(values, dtype=float)
    xlabel = labelled(parameter, unit)
    panels = []
    for i, q in enumerate(quantities):
        ratio = _floats(q["error"]) / _floats(q["tolerance"])
        worst = np.nanmax(ratio) if np.any(np.isfinite(ratio)) else math.nan
        panels.append(
            Panel(
                [
                    Series(x, _floats(q["predicted"]), PREDICTED, "predicted", width=1.5),
                    Series(x, _floats(q["simulated"]), SIMULATED, "simulated", width=0, marker=3),
                ],
                xlabel,
                labelled(q["name"], q["unit"]),
                title=f"{q['name']}: error ≤ {worst:.2g} × tolerance",
                legend=i == 0,
            )
        )
    ratios = []
    for k, q in enumerate(quantities):
        ratio = _floats(q["error"]) / _floats(q["tolerance"])
        ratios.append(
            Series(
                x,
                np.where(ratio > 0, ratio, np.nan),
                PALETTE[k % len(PALETTE)],
                q["name"],
                width=1.0,
                marker=2.2,
                # past the palette's ten colours the lines are dashed: no two look alike
                dash=None if k < len(PALETTE) else "5 2",
            )
        )
    panels.append(
        Panel(
            ratios,
            xlabel,
            "error / tolerance (dimensionless)",
            title="every quantity: error / tolerance (≤ 1 passes)",
            ylog=True,
            levels=[Level(1.0, TOLERANCE, dash="5 3", label="tolerance")],
            legend=True,  # in a corner if one is free, else in the key below the grid
            empty_message="every error is 0",
        )
    )
    columns = min(SWEEP_COLUMNS, len(panels))
    return figure(panels, columns=columns, width=WIDTH, panel_height=290, font=11.0)


def _floats(values: Sequence[float | None]) -> np.ndarray:
    return np.array([math.nan if v is None else float(v) for v in values])
