"""The report's figures as standalone SVG text (matplotlib, Agg, no pyplot state).

Text is SVG text in the browser's sans-serif font (glyphs drawn as paths made every
figure 40 kB before its first data point), a fixed ``svg.hashsalt`` and no date in the
metadata, so the same numbers give the same bytes. A long line is thinned to the minimum
and maximum of each of 500 buckets (:func:`_envelope`): at the figure's width (about
1100 px) that draws the same line as every sample, at a tenth of the bytes.
"""

from __future__ import annotations

import io
import math
import re
from collections.abc import Sequence

import matplotlib

matplotlib.use("Agg")

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter, NullLocator

from labs.report.invariants import Invariant
from labs.report.units import axis_label as labelled
from labs.report.units import unit_text

_STYLE = {
    "svg.hashsalt": "dynlab-report",
    "svg.fonttype": "none",
    "font.family": "sans-serif",
    "font.sans-serif": ["DejaVu Sans"],
    "font.size": 9.0,
    "axes.grid": True,
    "axes.formatter.useoffset": False,
    "grid.alpha": 0.3,
    # a long line's vertices merged where they stray less than 0.25 pt (a third of a
    # pixel at the page's 1.33 px/pt) from the line drawn; matplotlib's default is 1/9
    "path.simplify_threshold": 0.25,
}
SIMULATED, PREDICTED, TOLERANCE = "#c0392b", "#1f4e79", "#7f8c8d"


_PROLOGUE = re.compile(r"\A.*?(?=<svg)", re.S)  # the XML declaration and the DOCTYPE
_METADATA = re.compile(r"<metadata>.*?</metadata>\s*", re.S)
_NO_ROTATION = re.compile(r' transform="rotate\(-?0 [-\d.]+ [-\d.]+\)"')
_COORDINATE = re.compile(r'\s(x|y|transform)="([^"]*)"')
_PATH_DATA = re.compile(r'\sd="([^"]*)"')
_PATH_TOKEN = re.compile(r"[MLCQz]|-?\d+(?:\.\d*)?(?:e-?\d+)?")
_LONG_DECIMAL = re.compile(r"(-?\d+\.\d)\d+")
_STYLE_ATTRIBUTE = re.compile(r' style="([^"]*)"')
_GROUP_ID = re.compile(r'<g id="[^"]*">')
_GROUP_TAG = re.compile(r"<g\b[^>]*>|</g>")
_ID = re.compile(r'\sid="([^"]+)"')


def _tenths(value: str) -> int:
    return round(float(value) * 10)


def _decimal(tenths: int) -> str:
    """A length in tenths of a point as SVG's shortest decimal: 12.3, -.5, 40."""
    sign, tenths = ("-" if tenths < 0 else ""), abs(tenths)
    whole, tenth = divmod(tenths, 10)
    if not tenth:
        return f"{sign}{whole}"
    return f"{sign}{whole if whole else ''}.{tenth}"


def _joined(numbers: list[str]) -> str:
    """Numbers one after another, a space only where a sign or a point does not part them."""
    out = numbers[0]
    for previous, n in zip(numbers, numbers[1:], strict=False):
        out += n if n[0] == "-" or (n[0] == "." and "." in previous) else f" {n}"
    return out


def _path_data(data: str) -> str:
    """matplotlib's path data ("M 61.2 161.3 \nL 777.6 161.3 \n...") in SVG's short
    form: coordinates to 0.1 pt, a run of line segments as relative steps after one "l"
    ("M61.2 161.3l716.4 0 0-136.1"); each step is taken between the rounded points, so
    rounding never accumulates along a line. Curves (markers) are kept absolute."""
    tokens = _PATH_TOKEN.findall(data)
    out: list[str] = []
    x = y = 0
    command = ""
    numbers: list[str] = []
    i = 0

    def flush() -> None:
        if numbers:
            out.append(_joined(numbers))
            numbers.clear()

    while i < len(tokens):
        token = tokens[i]
        if token == "z":
            flush()
            out.append("z")
            command = "z"
            i += 1
        elif token == "M" or token == "L":
            nx, ny = _tenths(tokens[i + 1]), _tenths(tokens[i + 2])
            if token == "M":
                flush()
                out.append("M")
                numbers += [_decimal(nx), _decimal(ny)]
                command = "M"
            else:
                if command != "l":
                    flush()
                    out.append("l")
                    command = "l"
                numbers += [_decimal(nx - x), _decimal(ny - y)]
            x, y = nx, ny
            i += 3
        else:  # C or Q: absolute control points, rounded
            count = 6 if token == "C" else 4
            flush()
            out.append(token)
            points = [_tenths(v) for v in tokens[i + 1 : i + 1 + count]]
            numbers += [_decimal(v) for v in points]
            x, y = points[-2], points[-1]
            command = token
            i += 1 + count
    flush()
    return "".join(out)


def _without_plain_groups(svg: str) -> str:
    """Drop every ``<g>`` without attributes and its ``</g>`` (matplotlib nests them about
    each artist: without an id, transform, clip or style they change nothing drawn)."""
    kept: list[bool] = []

    def tag(match: re.Match) -> str:
        if match.group(0) == "</g>":
            return "</g>" if kept.pop() else ""
        kept.append(match.group(0) != "<g>")
        return match.group(0) if kept[-1] else ""

    return _GROUP_TAG.sub(tag, svg)


def _short_ids(svg: str) -> str:
    """matplotlib's ids (a hash: "p58e0b28735", "m89686075b3") as "i0", "i1", ... and every
    reference to them (``url(#...)``, ``xlink:href="#..."``) with them."""
    names = {old: f"i{k}" for k, old in enumerate(dict.fromkeys(_ID.findall(svg)))}
    if not names:
        return svg
    pattern = re.compile(r'(id="|#)(' + "|".join(map(re.escape, names)) + r')(?=["\)])')
    return pattern.sub(lambda m: m.group(1) + names[m.group(2)], svg)


def _compact(svg: str) -> str:
    """matplotlib's SVG, smaller, the same drawing: the XML declaration without DOCTYPE
    or metadata (an ``<img>`` needs neither), coordinates to 0.1 pt (a tenth of a pixel;
    matplotlib writes 6 decimals) and paths in relative steps (:func:`_path_data`), no
    zero rotations, no indentation or line breaks, the ids of groups dropped (nothing
    refers to them) and the groups that are left without attributes, the other ids
    shortened, and each distinct inline style written once, as a class in a style sheet
    (every tick and grid line repeated its style). Text content is left as it is."""
    svg = _PROLOGUE.sub('<?xml version="1.0" encoding="utf-8"?>\n', svg, count=1)
    svg = _METADATA.sub("", svg, count=1)
    svg = _NO_ROTATION.sub("", svg)
    svg = _PATH_DATA.sub(lambda m: f' d="{_path_data(m.group(1))}"', svg)
    svg = _COORDINATE.sub(
        lambda m: f' {m.group(1)}="{_LONG_DECIMAL.sub(lambda d: d.group(1), m.group(2))}"', svg
    )
    svg = _GROUP_ID.sub("<g>", svg)
    classes: dict[str, str] = {}

    def classed(match: re.Match) -> str:
        name = classes.setdefault(match.group(1), f"s{len(classes)}")
        return f' class="{name}"'

    svg = _STYLE_ATTRIBUTE.sub(classed, svg)
    sheet = "".join(
        f".{name}{{{style.replace(': ', ':').replace('; ', ';')}}}"
        for style, name in classes.items()
    )
    head, tag, rest = svg.partition("<defs>")
    if tag:  # matplotlib writes one <defs> near the top: the sheet goes in it
        svg = f"{head}<defs><style>{sheet}</style>{rest}"
    else:
        svg = svg.replace("</svg>", f"<style>{sheet}</style></svg>")
    head, _, body = svg.partition("\n")  # the XML declaration on a line of its own
    body = "".join(line.strip() for line in body.split("\n"))
    body = _unclipped_segments(body)
    # SVG 2's href (every browser since 2019) for xlink:href, and no xlink namespace
    body = body.replace(" xlink:href=", " href=").replace(
        ' xmlns:xlink="http://www.w3.org/1999/xlink"', "", 1
    )
    return f"{head}\n{_short_ids(_without_plain_groups(body))}\n"


_CLIP_RECT = re.compile(
    r'<clipPath id="([^"]+)"><rect x="([-\d.]+)" y="([-\d.]+)" width="([\d.]+)" '
    r'height="([\d.]+)"/></clipPath>'
)
_SEGMENT = re.compile(
    r'<path d="M([-\d.]+) ([-\d.]+)l([-\d.]+) ([-\d.]+)" clip-path="url\(#([^)]+)\)"'
)


def _unclipped_segments(svg: str) -> str:
    """Drop the clip of a one-segment path (a grid line) whose ends lie in its clip
    rectangle: a straight segment between two points of a rectangle lies in it, so the
    clip cut nothing but the square cap's 0.4 pt past an end on the rectangle's edge,
    where the axes' frame is drawn over it."""
    rects = {
        m.group(1): tuple(float(v) for v in m.group(2, 3, 4, 5)) for m in _CLIP_RECT.finditer(svg)
    }

    def inside(x: float, y: float, rect: tuple[float, ...]) -> bool:
        left, top, width, height = rect
        return left - 0.05 <= x <= left + width + 0.05 and top - 0.05 <= y <= top + height + 0.05

    def segment(match: re.Match) -> str:
        x, y, dx, dy = (float(v) for v in match.group(1, 2, 3, 4))
        rect = rects.get(match.group(5))
        if rect and inside(x, y, rect) and inside(x + dx, y + dy, rect):
            return f'<path d="M{match.group(1)} {match.group(2)}l{match.group(3)} {match.group(4)}"'
        return match.group(0)

    return _SEGMENT.sub(segment, svg)


def _svg(figure: Figure) -> str:
    buffer = io.StringIO()
    with matplotlib.rc_context(_STYLE):
        figure.savefig(buffer, format="svg", metadata={"Date": None})
    return _compact(buffer.getvalue())


#: every figure is as wide as the page's column (11 in at 96 px/in: 1056 px), so that an
#: <img> at 100 % shows its text at the size it was drawn
WIDTH = 11.0


def _figure(
    width: float = WIDTH, height: float = 3.8, *, rows: int = 1, cols: int = 1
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


_SUPERSCRIPT = str.maketrans("0123456789-", "⁰¹²³⁴⁵⁶⁷⁸⁹⁻")


def _power_of_ten(value: float, _position: int | None = None) -> str:
    """A log axis's tick as text, ``10⁻³`` or ``2×10⁻³``: matplotlib's default typesets
    each one with mathtext, which was a third of the report's drawing time."""
    if not (value > 0 and math.isfinite(value)):
        return ""
    exponent = math.floor(math.log10(value) + 1e-9)
    mantissa = value / 10.0**exponent
    power = f"10{str(exponent).translate(_SUPERSCRIPT)}"
    if abs(mantissa - 1) < 1e-6:
        return power
    return f"{mantissa:.2g}×{power}"


def _plain_log_ticks(ax: object) -> None:
    """Label a log axis's decades as text, without minor ticks (each tick is an object
    to lay out: a log-log figure's 60 minor ticks were a fifth of its drawing time)."""
    for axis in (ax.xaxis, ax.yaxis):  # type: ignore[attr-defined]
        if axis.get_scale() == "log":
            axis.set_major_formatter(FuncFormatter(_power_of_ten))
            axis.set_minor_formatter(NullFormatter())
            axis.set_minor_locator(NullLocator())


def _title(ax: object, text: str, **style: object) -> None:
    """A title at a fixed height: matplotlib otherwise measures every tick label of the
    axes to place it (a quarter of the drawing time)."""
    ax.set_title(text, y=1.0, pad=5.0, **style)  # type: ignore[attr-defined]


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
    error_label: str = "|error|",
) -> str:
    """log-log error against the ladder's step (or parameter), the fitted line of slope
    ``observed_order`` and a line of slope ``expected_order`` through the smallest step.
    ``error_label``: the y axis, e.g. "relative |error| (dimensionless)"."""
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
            # a power law is a straight line on log-log axes: its two ends draw it
            span = np.array([x.min() / 1.3, x.max() * 1.3])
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
        _plain_log_ticks(ax)
        # a ladder spans about one decade: label 1, 2 and 5 of each (no minor ticks)
        ax.xaxis.set_major_locator(LogLocator(base=10.0, subs=(1.0, 2.0, 5.0)))
        ax.set_xlabel(axis_label)
        ax.set_ylabel(error_label)
        _title(ax, f"convergence of {quantity}")
        return _svg(figure)


def invariant_drift(lines: Sequence[tuple[str, Invariant]]) -> str:
    """(value - value0) / scale over time, one labelled line per invariant (the cases of a
    run, the components of one angular momentum), all of one family."""
    with matplotlib.rc_context(_STYLE):
        figure, (ax,) = _figure(height=3.4)
        first = lines[0][1]
        for label, invariant in lines:
            ax.plot(
                *_envelope(np.asarray(invariant.time), np.asarray(invariant.drift)),
                lw=1,
                label=f"{label} (/ {invariant.scale:.4g} {unit_text(invariant.unit)})",
                **({"color": SIMULATED} if len(lines) == 1 else {}),
            )
        ax.axhline(0.0, color=TOLERANCE, lw=0.8)
        if len(lines) > 1:
            ax.legend(loc="best", fontsize=7)
            ax.set_ylabel("relative change (dimensionless)")
        else:
            ax.set_ylabel(f"change / {first.scale:.4g} {unit_text(first.unit)}")
        ax.set_xlabel("time (s)")
        _title(ax, f"{first.family}: drift relative to {first.scale_meaning}")
        ax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 3))
        return _svg(figure)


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
    keep = [np.array([0, n - 1])]
    for low, high in zip(edges[:-1], edges[1:], strict=True):
        part = finite[low:high]
        keep.append(np.array([low + int(np.argmin(part)), low + int(np.argmax(part))]))
    index = np.unique(np.concatenate(keep))
    return x[index], y[index]


def time_history(label: str, curve: dict) -> str:
    """Simulated and predicted against time, and their difference."""
    with matplotlib.rc_context(_STYLE):
        figure, (top, bottom) = _figure(height=5.2, rows=2)
        t, sim, pred = (
            np.asarray(curve[k], dtype=float) for k in ("time", "simulated", "predicted")
        )
        unit = curve.get("unit", "")
        top.plot(*_envelope(t, pred), "-", color=PREDICTED, lw=2.2, alpha=0.6, label="predicted")
        top.plot(*_envelope(t, sim), "-", color=SIMULATED, lw=0.9, label="simulated")
        top.set_ylabel(labelled(label, unit))
        top.legend(loc="best")
        _title(top, f"{label}: simulated against predicted")
        bottom.plot(*_envelope(t, sim - pred), color=SIMULATED, lw=0.9)
        bottom.set_xlabel("time (s)")
        bottom.set_ylabel(labelled("simulated − predicted", unit))
        bottom.ticklabel_format(axis="y", style="sci", scilimits=(-2, 3))
        return _svg(figure)


#: panels a row in a sweep's grid; the figure is as wide as the page (11 in, 1056 px)
SWEEP_COLUMNS = 3


def sweep(parameter: str, unit: str, values: Sequence[float], quantities: Sequence[dict]) -> str:
    """A grid of panels, three a row at the page's width: one per quantity, simulated
    (points) and predicted (line) against the swept parameter, its worst error against
    tolerance in the title; and a last panel with every quantity's error divided by its
    tolerance (log scale; at most 1 passes)."""
    n = len(quantities)
    cols = min(SWEEP_COLUMNS, n + 1)
    rows = -(-(n + 1) // cols)
    width = WIDTH
    with matplotlib.rc_context(_STYLE):
        figure, axes = _figure(width=width, height=2.7 * rows, rows=rows, cols=cols)
        figure.subplots_adjust(
            left=0.8 / width,
            right=1 - 0.2 / width,
            wspace=0.45,
            hspace=0.75,
            bottom=0.55 / (2.7 * rows),
        )
        x = np.asarray(values, dtype=float)
        xlabel = labelled(parameter, unit)
        for i, q in enumerate(quantities):
            ax = axes[i]
            ratio = _floats(q["error"]) / _floats(q["tolerance"])
            worst = np.nanmax(ratio) if np.any(np.isfinite(ratio)) else math.nan
            ax.plot(x, _floats(q["predicted"]), "-", color=PREDICTED, label="predicted")
            ax.plot(x, _floats(q["simulated"]), "o", ms=3.5, color=SIMULATED, label="simulated")
            _title(ax, f"{q['name']}: error ≤ {worst:.2g} × tolerance", fontsize=8.5)
            ax.set_ylabel(labelled(q["name"], q["unit"]), fontsize=8)
            ax.set_xlabel(xlabel, fontsize=8)
            if i == 0:
                ax.legend(loc="best", fontsize=7)
        ax = axes[n]
        positive = False
        for q in quantities:
            ratio = _floats(q["error"]) / _floats(q["tolerance"])
            ratio = np.where(ratio > 0, ratio, np.nan)
            positive = positive or bool(np.any(np.isfinite(ratio)))
            ax.plot(x, ratio, "o-", ms=2.5, lw=0.8, label=q["name"])
        ax.axhline(1.0, color=TOLERANCE, ls="--", lw=1, label="tolerance")
        if positive:
            ax.set_yscale("log")
            _plain_log_ticks(ax)
        _title(ax, "every quantity: error / tolerance (≤ 1 passes)", fontsize=8.5)
        ax.set_ylabel("error / tolerance (dimensionless)", fontsize=8)
        ax.set_xlabel(xlabel, fontsize=8)
        if n <= 6:
            ax.legend(loc="best", fontsize=6.5)
        for ax in axes[n + 1 :]:
            ax.set_visible(False)
        return _svg(figure)


def _floats(values: Sequence[float | None]) -> np.ndarray:
    return np.array([math.nan if v is None else float(v) for v in values])
