"""A small SVG line-plot writer for the report's figures: panels in a grid, each with
linear or logarithmic axes, ticks at nice numbers, a title, axis labels, lines, markers,
horizontal reference lines and a legend.

Why not matplotlib: its layout of text and ticks was most of a report's drawing time
(31 CPU seconds for 53 systems' figures); here a figure is a few string joins, about a
millisecond. The drawing is in CSS pixels (an ``<img>`` at the page's 1056 px column
shows it at the size it was written); text is SVG text in the browser's sans-serif
font, its width estimated from its characters (:func:`_text_width`: narrow, wide and
the rest at :data:`CHAR_WIDTH` em), which only sizes the legend's box, the left margin
and a label too long for its room. The same numbers give the same bytes.
"""

from __future__ import annotations

import html
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

#: a character's width in em, estimated (see the module's docstring): most lowercase
#: letters and digits of DejaVu Sans are 0.55-0.64 em
CHAR_WIDTH = 0.6
GRID, FRAME, TEXT = "#e3e3e3", "#444", "#222"
_SUPERSCRIPT = str.maketrans("0123456789-", "⁰¹²³⁴⁵⁶⁷⁸⁹⁻")


@dataclass
class Series:
    """One line and/or set of markers: ``x``, ``y`` in data units (non-finite values
    break the line; on a log axis so do values <= 0)."""

    x: Sequence[float] | np.ndarray
    y: Sequence[float] | np.ndarray
    color: str
    label: str | None = None
    width: float = 1.2  # px; 0 draws no line
    dash: str | None = None  # SVG stroke-dasharray, e.g. "6 4"
    marker: float = 0.0  # radius of a filled circle at each point (px); 0: none
    opacity: float = 1.0


@dataclass
class Level:
    """A horizontal line across the panel at ``y`` (zero, a tolerance of 1)."""

    y: float
    color: str
    dash: str | None = None
    width: float = 1.0
    label: str | None = None


@dataclass
class Panel:
    """One set of axes: what it draws and how it is labelled."""

    series: list[Series]
    xlabel: str
    ylabel: str
    title: str = ""
    xlog: bool = False
    ylog: bool = False
    levels: list[Level] = field(default_factory=list)
    legend: bool = True
    #: shown in the middle when there is nothing to draw
    empty_message: str = "no finite value to plot"
    #: log x ticks at 1, 2 and 5 of each decade (a ladder spans about one decade)
    x_subdecades: bool = False


# ---- numbers -----------------------------------------------------------------------------


def _nice_step(span: float, target: int) -> float:
    """The step of 1, 2, 2.5 or 5 times a power of ten that cuts ``span`` into about
    ``target`` parts."""
    raw = span / max(target, 1)
    power = 10.0 ** math.floor(math.log10(raw))
    for factor in (1.0, 2.0, 2.5, 5.0, 10.0):
        if factor * power >= raw * 0.999:
            return factor * power
    return 10.0 * power  # pragma: no cover - the loop always returns


def linear_ticks(
    low: float, high: float, target: int = 5, pad: float = 0.03
) -> tuple[float, float, list[float]]:
    """(axis low, axis high, ticks): the data range widened by ``pad`` of its span each
    side (a marker at the end is not cut by the frame), ticks at a nice step inside it;
    widened to the nearest ticks when fewer than three fall inside. A range narrower
    than 1e-4 of its size is widened to that (its labels would need more than six
    digits; a line that flat is drawn flat)."""
    size = max(abs(low), abs(high))
    if high - low < 1e-4 * size or high == low:
        half = max(0.5e-4 * size, 0.5 if size == 0 else 0.0)
        middle = (low + high) / 2
        low, high = middle - half, middle + half
    span = high - low
    low, high = low - pad * span, high + pad * span
    step = _nice_step(high - low, target)
    first = math.ceil(low / step - 1e-9)
    last = math.floor(high / step + 1e-9)
    if last - first < 2:
        first, last = math.floor(low / step + 1e-9), math.ceil(high / step - 1e-9)
        low, high = first * step, last * step
    ticks = [k * step for k in range(first, last + 1)]
    return low, high, ticks


def log_ticks(
    low: float, high: float, subdecades: bool = False, pad: float = 0.04
) -> tuple[float, float, list[float]]:
    """(axis low, axis high, ticks) of a log axis: the data range widened by ``pad`` of
    its span in decades (at least 0.1 decade) each side; ticks at whole decades, and at
    1, 2 and 5 of each decade too when asked or when the range spans under two decades;
    every second or third decade over more than eight. Widened to whole decades when
    fewer than two ticks fall inside."""
    lo, hi = math.log10(low), math.log10(high)
    margin = max(pad * (hi - lo), 0.1)
    lo, hi = lo - margin, hi + margin
    first, last = math.floor(lo), math.ceil(hi)
    stride = max(1, math.ceil((last - first) / 8))
    decades = [k for k in range(first, last + 1) if k % stride == 0]
    if subdecades or hi - lo < 2:
        candidates = [m * 10.0**k for k in decades for m in (1, 2, 5)]
    else:
        candidates = [10.0**k for k in decades]
    ticks = [t for t in candidates if lo - 1e-9 <= math.log10(t) <= hi + 1e-9]
    if len(ticks) < 2:
        lo, hi = math.floor(lo), math.ceil(hi)
        ticks = [t for t in candidates if lo - 1e-9 <= math.log10(t) <= hi + 1e-9]
    return 10.0**lo, 10.0**hi, ticks


def power_of_ten(value: float) -> str:
    """A log tick as text: ``10⁻³`` or ``2×10⁻³``."""
    exponent = math.floor(math.log10(value) + 1e-9)
    mantissa = value / 10.0**exponent
    power = f"10{str(exponent).translate(_SUPERSCRIPT)}"
    if abs(mantissa - 1) < 1e-6:
        return power
    return f"{mantissa:.2g}×{power}"


def linear_labels(ticks: list[float]) -> tuple[list[str], str]:
    """Tick labels and the shared factor written once at the axis's end ("×10⁻⁶", or "").

    Ticks whose size is under 0.01 or at least 10⁴ are written as multiples of a power
    of ten; the others with the decimals their step needs."""
    step = ticks[1] - ticks[0] if len(ticks) > 1 else 1.0
    size = max(abs(t) for t in ticks)
    exponent = 0
    if size and (size < 1e-2 or size >= 1e4):
        exponent = math.floor(math.log10(size))
    scale = 10.0**-exponent
    decimals = max(0, -math.floor(math.log10(step * scale) + 1e-9))
    if abs(round(step * scale * 10**decimals) - step * scale * 10**decimals) > 1e-6:
        decimals += 1  # a step of 2.5
    labels = []
    for t in ticks:
        v = t * scale
        text = f"{v:.{decimals}f}"
        if float(text) == 0:
            text = "0"
        labels.append(text.replace("-", "−"))
    factor = f"×10{str(exponent).translate(_SUPERSCRIPT)}" if exponent else ""
    return labels, factor


# ---- drawing -----------------------------------------------------------------------------


def _esc(text: str) -> str:
    return html.escape(text, quote=True)


def _n(value: float) -> str:
    """A coordinate to 0.1 px, shortest form."""
    text = f"{value:.1f}"
    if text.endswith(".0"):
        text = text[:-2]
    if text == "-0":
        return "0"
    return text


#: widths (em) of DejaVu Sans's narrow and wide characters; the rest count CHAR_WIDTH
_NARROW = dict.fromkeys("ijl|.,:;'!()[]{}ft/ ", 0.33)
_WIDE = dict.fromkeys("mwMW", 0.86) | dict.fromkeys("ABCDEFGHKNOPQRSTUVXYZ", 0.7)


def _text_width(text: str, size: float) -> float:
    """``text``'s width (px) at ``size``, estimated from its characters' classes."""
    return size * sum(_NARROW.get(c) or _WIDE.get(c) or CHAR_WIDTH for c in text)


class _Axis:
    """A data-to-pixel map of one axis."""

    def __init__(self, low: float, high: float, start: float, stop: float, log: bool) -> None:
        self.log = log
        self.low, self.high = (math.log10(low), math.log10(high)) if log else (low, high)
        self.start, self.stop = start, stop

    def __call__(self, values: np.ndarray) -> np.ndarray:
        v = np.asarray(values, dtype=float)
        if self.log:
            with np.errstate(divide="ignore", invalid="ignore"):
                v = np.where(v > 0, np.log10(np.where(v > 0, v, 1.0)), np.nan)
        span = self.high - self.low
        return self.start + (v - self.low) / span * (self.stop - self.start)


def _finite(values: np.ndarray, log: bool) -> np.ndarray:
    ok = np.isfinite(values)
    if log:
        ok &= values > 0
    return ok


#: a vertex is left out where the line drawn without it strays less than this (px) from it
SIMPLIFY = 0.25


def _simplified(x: list[int], y: list[int], tolerance: float) -> list[int]:
    """Indices of the vertices of the polyline (``x``, ``y`` in tenths of a pixel) that
    keep every left-out vertex within ``tolerance`` tenths of the line drawn: one pass,
    each segment grown from its anchor while every vertex passed lies within the
    tolerance of the segment's direction and ahead of the anchor."""
    n = len(x)
    if n <= 2:
        return list(range(n))
    kept = [0]
    anchor = 0
    k = 1
    while k < n:
        ax, ay = x[anchor], y[anchor]
        # the segment's direction: its farthest point so far
        end = k
        j = k + 1
        while j < n:
            dx, dy = x[j] - ax, y[j] - ay
            length = math.hypot(dx, dy)
            if length == 0:
                j += 1
                continue
            ok = True
            for m in range(anchor + 1, j):
                px, py = x[m] - ax, y[m] - ay
                along = (px * dx + py * dy) / length
                if abs(px * dy - py * dx) / length > tolerance or along < -tolerance:
                    ok = False
                    break
                if along > length + tolerance:
                    ok = False
                    break
            if not ok:
                break
            end = j
            j += 1
            if j - anchor > 64:  # a long straight run: start a new segment
                break
        kept.append(end)
        anchor = end
        k = end + 1
    return kept


def _polyline(xs: np.ndarray, ys: np.ndarray) -> str:
    """Path data through the finite points, broken where a point is not, each run
    simplified (:data:`SIMPLIFY`): its first point absolute, the rest as relative steps
    in tenths of a pixel (each step taken between rounded points, so rounding never
    accumulates)."""
    ok = np.isfinite(xs) & np.isfinite(ys)
    tx = np.round(np.where(ok, xs, 0) * 10).astype(np.int64).tolist()
    ty = np.round(np.where(ok, ys, 0) * 10).astype(np.int64).tolist()
    runs: list[str] = []
    flags = ok.tolist()
    k, n = 0, len(flags)
    while k < n:
        if not flags[k]:
            k += 1
            continue
        stop = k
        while stop < n and flags[stop]:
            stop += 1
        rx, ry = tx[k:stop], ty[k:stop]
        index = _simplified(rx, ry, SIMPLIFY * 10)
        runs.append(f"M{_tenths(rx[index[0]])} {_tenths(ry[index[0]])}")
        steps = [
            f"{_tenths(rx[b] - rx[a])} {_tenths(ry[b] - ry[a])}"
            for a, b in zip(index, index[1:], strict=False)
        ]
        if steps:
            runs.append("l" + " ".join(steps))
        k = stop
    return "".join(runs)


def _tenths(tenths: int) -> str:
    whole, tenth = divmod(abs(tenths), 10)
    sign = "-" if tenths < 0 else ""
    return f"{sign}{whole}" if not tenth else f"{sign}{whole}.{tenth}"


def _fitting(text: str, size: float, room: float) -> float:
    """``size``, or the smaller size (down to 7 px) at which ``text`` fits in ``room``."""
    wide = _text_width(text, size)
    if wide <= room:
        return size
    return round(max(7.0, size * room / wide), 1)


def _along(px: np.ndarray, py: np.ndarray, parts: int = 8) -> np.ndarray:
    """Points along a drawn line (each segment cut in ``parts``; NaN where it breaks): the
    legend's box avoids the lines, not only their vertices."""
    if px.size < 2:
        return np.column_stack([px, py])
    f = np.arange(parts) / parts
    xs = (px[:-1, None] + np.diff(px)[:, None] * f).ravel()
    ys = (py[:-1, None] + np.diff(py)[:, None] * f).ravel()
    xs, ys = np.append(xs, px[-1]), np.append(ys, py[-1])
    ok = np.isfinite(xs) & np.isfinite(ys)
    return np.column_stack([xs[ok], ys[ok]])


@dataclass
class _Box:
    left: float
    top: float
    width: float
    height: float


@dataclass
class _Scales:
    """A panel's data and its axes' ranges, ticks and labels."""

    xs: list[np.ndarray]
    ys: list[np.ndarray]
    empty: bool
    x: tuple[float, float, list[float], list[str], str]  # low, high, ticks, labels, factor
    y: tuple[float, float, list[float], list[str], str]

    def tick_width(self, font: float) -> float:
        """The widest y tick label (px) at the panel's tick size."""
        return max((_text_width(t, font * 0.92) for t in self.y[3]), default=0.0)


def _scales(panel: Panel) -> _Scales:
    xs_all = [np.asarray(s.x, dtype=float) for s in panel.series]
    ys_all = [np.asarray(s.y, dtype=float) for s in panel.series]
    kept = [
        _finite(x, panel.xlog) & _finite(y, panel.ylog) for x, y in zip(xs_all, ys_all, strict=True)
    ]
    xs_ok = [x[k] for x, k in zip(xs_all, kept, strict=True)]
    ys_ok = [y[k] for y, k in zip(ys_all, kept, strict=True)]
    xdata = np.concatenate(xs_ok) if xs_ok else np.zeros(0)
    ydata = np.concatenate(ys_ok) if ys_ok else np.zeros(0)
    levels = [v.y for v in panel.levels if math.isfinite(v.y) and (v.y > 0 or not panel.ylog)]
    empty = xdata.size == 0
    if empty:
        xdata, ydata = np.array([0.0, 1.0]), np.array([0.0, 1.0])
        if panel.xlog:
            xdata = np.array([1.0, 10.0])
        if panel.ylog:
            ydata = np.array([1.0, 10.0])
    yvalues = np.concatenate([ydata, np.asarray(levels, dtype=float)])
    if panel.xlog:
        x0, x1, xticks = log_ticks(float(xdata.min()), float(xdata.max()), panel.x_subdecades)
        xlabels, xfactor = [power_of_ten(t) for t in xticks], ""
    else:
        x0, x1, xticks = linear_ticks(float(xdata.min()), float(xdata.max()), 6)
        xlabels, xfactor = linear_labels(xticks)
    if panel.ylog:
        y0, y1, yticks = log_ticks(float(yvalues.min()), float(yvalues.max()))
        ylabels, yfactor = [power_of_ten(t) for t in yticks], ""
    else:
        y0, y1, yticks = linear_ticks(float(yvalues.min()), float(yvalues.max()), 5)
        ylabels, yfactor = linear_labels(yticks)
    return _Scales(
        xs_all,
        ys_all,
        empty,
        (x0, x1, xticks, xlabels, xfactor),
        (y0, y1, yticks, ylabels, yfactor),
    )


def _panel(
    panel: Panel, scales: _Scales, box: _Box, font: float, clip: str, tick_width: float
) -> tuple[list[str], list[Series | Level]]:
    """The SVG elements of one panel laid out in ``box`` (its whole cell), and the legend
    entries that did not fit inside it (for the figure's key); ``tick_width``: the room
    for the y tick labels (the widest of its column, so that the axes of a column line
    up)."""
    out: list[str] = []
    xs_all, ys_all, empty = scales.xs, scales.ys, scales.empty
    x0, x1, xticks, xlabels, xfactor = scales.x
    y0, y1, yticks, ylabels, yfactor = scales.y
    small = font * 0.92
    left = box.left + font * 1.6 + tick_width + 8
    right = box.left + box.width - max(10.0, _text_width(xlabels[-1], small) / 2 + 2)
    top = box.top + (font * 1.7 if panel.title else font * 0.8) + (font if yfactor else 0)
    bottom = box.top + box.height - font * 2.9
    width, height = right - left, bottom - top
    xmap = _Axis(x0, x1, left, right, panel.xlog)
    ymap = _Axis(y0, y1, bottom, top, panel.ylog)

    # grid and ticks
    grid, ticks_text = [], []
    for t, label in zip(xticks, xlabels, strict=True):
        x = float(xmap(np.array([t]))[0])
        grid.append(f"M{_n(x)} {_n(top)}V{_n(bottom)}")
        ticks_text.append(
            f'<text x="{_n(x)}" y="{_n(bottom + small + 4)}" text-anchor="middle">'
            f"{_esc(label)}</text>"
        )
    for t, label in zip(yticks, ylabels, strict=True):
        y = float(ymap(np.array([t]))[0])
        grid.append(f"M{_n(left)} {_n(y)}H{_n(right)}")
        ticks_text.append(
            f'<text x="{_n(left - 5)}" y="{_n(y + small * 0.35)}" text-anchor="end">'
            f"{_esc(label)}</text>"
        )
    out.append(f'<path class="g" d="{"".join(grid)}"/>')
    out.append(f'<g class="t" font-size="{small:g}">{"".join(ticks_text)}</g>')
    if yfactor:
        out.append(
            f'<text x="{_n(left)}" y="{_n(top - 4)}" font-size="{small:g}">{_esc(yfactor)}</text>'
        )
    if xfactor:
        out.append(
            f'<text x="{_n(right)}" y="{_n(bottom + small * 2 + 6)}" text-anchor="end" '
            f'font-size="{small:g}">{_esc(xfactor)}</text>'
        )

    # data, clipped to the axes
    out.append(
        f'<clipPath id="{clip}"><rect x="{_n(left)}" y="{_n(top)}" width="{_n(width)}" '
        f'height="{_n(height)}"/></clipPath><g clip-path="url(#{clip})">'
    )
    points: list[np.ndarray] = []  # what is drawn, for the legend's place
    for level in panel.levels:
        if not math.isfinite(level.y) or (panel.ylog and level.y <= 0):
            continue
        y = float(ymap(np.array([level.y]))[0])
        across = np.linspace(left, right, 64)
        points.append(np.column_stack([across, np.full(across.size, y)]))
        dash = f' stroke-dasharray="{level.dash}"' if level.dash else ""
        out.append(
            f'<path d="M{_n(left)} {_n(y)}H{_n(right)}" stroke="{level.color}" '
            f'stroke-width="{level.width:g}"{dash} fill="none"/>'
        )
    for series, x, y in zip(panel.series, xs_all, ys_all, strict=True):
        px, py = xmap(x), ymap(y)
        keep = _finite(x, panel.xlog) & _finite(y, panel.ylog)
        px, py = np.where(keep, px, np.nan), np.where(keep, py, np.nan)
        points.append(_along(px, py) if series.width > 0 else np.column_stack([px, py])[keep])
        opacity = f' stroke-opacity="{series.opacity:g}"' if series.opacity < 1 else ""
        if series.width > 0:
            dash = f' stroke-dasharray="{series.dash}"' if series.dash else ""
            out.append(
                f'<path d="{_polyline(px, py)}" stroke="{series.color}" '
                f'stroke-width="{series.width:g}"{dash}{opacity} fill="none" '
                'stroke-linejoin="round"/>'
            )
        if series.marker > 0:
            dots = "".join(
                f'<circle cx="{_n(a)}" cy="{_n(b)}" r="{series.marker:g}"/>'
                for a, b in zip(px[keep], py[keep], strict=True)
            )
            out.append(f'<g fill="{series.color}">{dots}</g>')
    out.append("</g>")
    if empty:
        out.append(
            f'<text x="{_n(left + width / 2)}" y="{_n(top + height / 2)}" '
            f'text-anchor="middle">{_esc(panel.empty_message)}</text>'
        )
    out.append(
        f'<rect class="f" x="{_n(left)}" y="{_n(top)}" width="{_n(width)}" height="{_n(height)}"/>'
    )
    # labels, each in a size that fits its room (a long name in a narrow panel)
    if panel.title:
        size = _fitting(panel.title, font * 1.05, box.width - 8)
        out.append(
            f'<text x="{_n(box.left + box.width / 2)}" y="{_n(box.top + font * 1.05)}" '
            f'text-anchor="middle" font-size="{size:g}">{_esc(panel.title)}</text>'
        )
    size = _fitting(panel.xlabel, font, width)
    out.append(
        f'<text x="{_n(left + width / 2)}" y="{_n(box.top + box.height - font * 0.45)}" '
        f'text-anchor="middle" font-size="{size:g}">{_esc(panel.xlabel)}</text>'
    )
    cy = top + height / 2
    size = _fitting(panel.ylabel, font, height + font * 2)
    out.append(
        f'<text transform="translate({_n(box.left + font * 0.95)} {_n(cy)}) rotate(-90)" '
        f'text-anchor="middle" font-size="{size:g}">{_esc(panel.ylabel)}</text>'
    )
    if panel.legend:
        inside = _legend(panel, _Box(left, top, width, height), small, points)
        if inside is None:
            return out, _entries(panel)
        out += inside
    return out, []


def _entries(panel: Panel) -> list[Series | Level]:
    return [s for s in panel.series if s.label] + [v for v in panel.levels if v.label]


def _legend(panel: Panel, axes: _Box, size: float, points: list[np.ndarray]) -> list[str] | None:
    """The legend's box in the corner of the axes that covers no drawn point (lines,
    markers, reference lines); None when every corner would cover some, or the box does
    not fit the axes: then :func:`figure` draws the entries in its key below the grid."""
    entries = _entries(panel)
    if not entries:
        return []
    line = size * 1.35
    sample = 22.0
    box_w = sample + 14 + max(_text_width(e.label or "", size) for e in entries)
    box_h = line * len(entries) + 6
    if box_w > axes.width - 12 or box_h > axes.height - 12:
        return None
    drawn = np.concatenate(points) if points else np.zeros((0, 2))
    corners = [
        (axes.left + axes.width - box_w - 6, axes.top + 6),  # upper right first
        (axes.left + 6, axes.top + 6),
        (axes.left + axes.width - box_w - 6, axes.top + axes.height - box_h - 6),
        (axes.left + 6, axes.top + axes.height - box_h - 6),
    ]

    def covered(corner: tuple[float, float]) -> int:
        x, y = corner
        inside = (
            (drawn[:, 0] >= x)
            & (drawn[:, 0] <= x + box_w)
            & (drawn[:, 1] >= y)
            & (drawn[:, 1] <= y + box_h)
        )
        return int(np.count_nonzero(inside))

    x, y = min(corners, key=covered)  # the first of the least covered
    if covered((x, y)):
        return None
    out = [
        f'<rect x="{_n(x)}" y="{_n(y)}" width="{_n(box_w)}" height="{_n(box_h)}" '
        'fill="#fff" fill-opacity="0.85" stroke="#ccc"/>'
    ]
    for k, entry in enumerate(entries):
        out += _entry(entry, x, y + 3 + line * (k + 0.5), size, sample)
    return out


def _entry(entry: Series | Level, x: float, cy: float, size: float, sample: float) -> list[str]:
    """A legend's line: the sample of the line or marker at ``x`` and its label."""
    out = []
    dash = f' stroke-dasharray="{entry.dash}"' if entry.dash else ""
    if entry.width > 0:
        out.append(
            f'<path d="M{_n(x + 5)} {_n(cy)}h{_n(sample)}" stroke="{entry.color}" '
            f'stroke-width="{max(entry.width, 1.0):g}"{dash} fill="none"/>'
        )
    if isinstance(entry, Series) and entry.marker > 0:
        out.append(
            f'<circle cx="{_n(x + 5 + sample / 2)}" cy="{_n(cy)}" r="{entry.marker:g}" '
            f'fill="{entry.color}"/>'
        )
    out.append(
        f'<text x="{_n(x + sample + 10)}" y="{_n(cy + size * 0.35)}" '
        f'font-size="{size:g}">{_esc(entry.label or "")}</text>'
    )
    return out


def _key(
    keyed: list[tuple[str, list[Series | Level]]], top: float, width: float, font: float
) -> tuple[list[str], float]:
    """The legends that did not fit their panels, below the grid: each under its panel's
    title, its entries in as many columns as the width holds. Returns the elements and
    their height (px)."""
    size, sample = font * 0.92, 22.0
    line = size * 1.45
    out: list[str] = []
    y = top + 4
    for title, entries in keyed:
        if title:
            out.append(f'<text x="8" y="{_n(y + font)}" font-size="{font:g}">{_esc(title)}</text>')
            y += font * 1.5
        column = sample + 24 + max(_text_width(e.label or "", size) for e in entries)
        columns = max(1, min(len(entries), int((width - 16) // column)))
        rows = -(-len(entries) // columns)
        for k, entry in enumerate(entries):
            col, row = divmod(k, rows)  # down each column, as a reader reads a list
            out += _entry(entry, 8 + col * column, y + line * (row + 0.5), size, sample)
        y += line * rows + 8
    return out, y - top


def figure(
    panels: Sequence[Panel],
    *,
    columns: int = 1,
    width: float = 1056.0,
    panel_height: float = 340.0,
    font: float = 12.0,
) -> str:
    """The panels in a grid of ``columns``, row by row, as one standalone SVG document;
    a legend that fits no corner of its panel without covering what is drawn goes to a
    key below the grid."""
    rows = -(-len(panels) // columns)
    cell = width / columns
    height = rows * panel_height
    body: list[str] = []
    scales = [_scales(panel) for panel in panels]
    room = [
        max(scales[k].tick_width(font) for k in range(col, len(panels), columns))
        for col in range(columns)
    ]
    keyed: list[tuple[str, list[Series | Level]]] = []
    for k, panel in enumerate(panels):
        row, col = divmod(k, columns)
        box = _Box(col * cell + 4, row * panel_height + 2, cell - 12, panel_height - 4)
        drawn, outside = _panel(panel, scales[k], box, font, f"c{k}", room[col])
        body += drawn
        if outside:
            keyed.append((f"key: {panel.title}" if len(panels) > 1 else "", outside))
    if keyed:
        key, key_height = _key(keyed, height, width, font)
        body += key
        height += key_height
    style = (
        f"text{{fill:{TEXT}}}.g{{stroke:{GRID};stroke-width:1;fill:none}}"
        f".f{{fill:none;stroke:{FRAME};stroke-width:1}}.t{{fill:{TEXT}}}"
    )
    return (
        '<?xml version="1.0" encoding="utf-8"?>\n'
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{_n(width)}" height="{_n(height)}" '
        f'viewBox="0 0 {_n(width)} {_n(height)}" font-family="DejaVu Sans, Arial, sans-serif" '
        f'font-size="{font:g}"><style>{style}</style>'
        f'<rect width="100%" height="100%" fill="#fff"/>{"".join(body)}</svg>\n'
    )
