"""HTML of the report: the index and one page per system, every string escaped.

The pages are plain HTML with one shared style sheet (``assets/report.css``): no script,
no font or style from a network, so they open from a file system or any static host.
Figures are separate SVG files shown with ``<img>``; the 3-D view is a meshcat page in an
``<iframe>`` that loads the report's one copy of the viewer's script and style.

Math in a reason or description string is TeX between ``$...$`` (the project's
convention); :func:`rich` typesets those spans as MathML (latex2mathml, no script: the
browser lays MathML out). Numbers are shown with the digits their tolerance resolves
(:func:`fitted`), units as users write them (:mod:`labs.report.units`).
"""

from __future__ import annotations

import functools
import html
import math
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

from labs.math_text import MATH
from labs.report.units import unit_text

STYLE = """
body { font-family: system-ui, sans-serif; margin: 1.5rem auto; max-width: 75rem;
       color: #222; line-height: 1.4; padding: 0 1rem; overflow-wrap: anywhere; }
div.scroll { overflow-x: auto; max-width: 100%; margin: 0.5rem 0 1.2rem; }
div.scroll > table { margin: 0; }
table { border-collapse: collapse; margin: 0.5rem 0 1.2rem; font-size: 0.85rem; }
td, th { overflow-wrap: normal; }
td.unit { white-space: nowrap; }  /* a unit, a geom's vector: one line */
td.prose { font-size: 0.8rem; min-width: 7rem; }
td.prose math { font-size: 0.95em; }
math { font-size: 1.05em; }
ul.contents { columns: 2 18rem; }
ul.summary { list-style: none; padding-left: 0; }
ul.summary li { margin: 0.2rem 0; }
.info { color: #555; font-style: italic; }
h2 { margin-top: 2rem; border-bottom: 1px solid #ddd; }
th, td { border: 1px solid #ccc; padding: 0.25rem 0.35rem; text-align: left;
         vertical-align: top; }
th { background: #f0f2f5; }
td.num, table.nums td { text-align: right; font-variant-numeric: tabular-nums;
  white-space: nowrap; }
table.nums td.t { text-align: left; }
.pass { color: #146c2e; font-weight: 600; }
.fail { color: #b00020; font-weight: 700; }
tr.failed td { background: #fdecee; }
tr.informational td { color: #555; background: #f3f3f3; }
.note { color: #555; font-size: 0.9rem; }
figure { margin: 0.5rem 0 1.5rem; overflow-x: auto; }
figure img { width: 100%; max-width: 66rem; height: auto; border: 1px solid #eee; }
/* a phone: a figure at the size it was drawn (1056 px), scrolled inside its box, not
   shrunk to a third with its text unreadable */
@media (max-width: 44rem) { figure img { width: auto; max-width: none; }
  /* and a description or reason a readable column, not a word a line beside numbers */
  td.prose { min-width: 15rem; } }
iframe.view { width: 100%; height: 34rem; border: 1px solid #ccc; }
code { background: #f4f4f4; padding: 0 0.2rem; }
div.wide { overflow-x: auto; }
div.sweep-grid { display: flex; flex-wrap: wrap; gap: 0 1.5rem; }
div.sweep-quantity { max-width: 100%; }
div.sweep-quantity h3 { font-size: 1rem; margin: 0.8rem 0 0; }
details > summary { cursor: pointer; }
"""


def esc(value: Any) -> str:
    """``value`` as text safe in HTML content and in quoted attributes."""
    return html.escape(str(value), quote=True)


def number(value: Any) -> str:
    """A number for a table: 6 significant digits; non-finite or missing as a dash."""
    if value is None:
        return "\u2014"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            return "\u2014" if math.isnan(value) else ("inf" if value > 0 else "-inf")
        return f"{value:.6g}"
    return str(value)


def fitted(value: Any, resolution: float | None) -> str:
    """``value`` with the significant digits that resolve ``resolution`` (the absolute
    tolerance it is judged by) and one more, at most 16 (a double's; a round-off bound of
    1e-12 on a value of 3 needs 13); a value below the resolution (a roundoff drift, a zero)
    with 2 significant digits. Without a resolution: :func:`number`."""
    if not isinstance(value, float) or isinstance(value, bool) or not math.isfinite(value):
        return number(value)
    if resolution is None or not (resolution > 0 and math.isfinite(resolution)):
        return number(value)
    if value == 0.0:
        return "0"
    if abs(value) < resolution:
        return f"{value:.2g}"
    digits = math.floor(math.log10(abs(value))) - math.floor(math.log10(resolution)) + 2
    return f"{value:.{max(2, min(16, digits))}g}"


def brief(value: Any) -> str:
    """An error or a tolerance: 2 significant digits (1.0e-05, not 1.00931e-05)."""
    if isinstance(value, float) and not isinstance(value, bool) and math.isfinite(value):
        return f"{value:.2g}"
    return number(value)


def brief3(value: Any) -> str:
    """An observed order: 3 significant digits."""
    if isinstance(value, float) and math.isfinite(value):
        return f"{value:.3g}"
    return number(value)


def resolution(q: dict) -> float | None:
    """The absolute size a quantity's tolerance allows (a relative one times |predicted|)."""
    tolerance, predicted = q.get("tolerance"), q.get("predicted")
    if not isinstance(tolerance, int | float) or not math.isfinite(tolerance):
        return None
    if str(q.get("error_kind", "")).startswith("rel"):
        if not isinstance(predicted, int | float) or not math.isfinite(predicted):
            return None
        return tolerance * abs(predicted) or None
    return tolerance or None


def graded(q: dict) -> bool:
    """False for an informational quantity (shown, not counted): ``"graded": false``."""
    return q.get("graded", True) is not False


def verdict(passed: bool) -> str:
    return '<span class="pass">pass</span>' if passed else '<span class="fail">FAIL</span>'


def quantity_verdict(q: dict) -> str:
    """pass / FAIL, or "informational" for a quantity that is not graded."""
    if not graded(q):
        return '<span class="info">informational</span>'
    return verdict(q["passed"])


_MATHML_TAGS = frozenset(
    "math mrow mi mn mo ms mtext mspace msup msub msubsup mfrac msqrt mroot mover munder "
    "munderover mtable mtr mtd mstyle mpadded mphantom menclose semantics annotation".split()
)
_TAG = re.compile(r"</?([A-Za-z][\w-]*)")
_BARE_AMP = re.compile(r"&(?!#x[0-9A-Fa-f]+;|#\d+;|[A-Za-z]+;)")


@functools.cache
def _mathml(tex: str) -> str | None:
    """``tex`` as inline MathML, or None if latex2mathml fails or emits anything but
    MathML elements (its output is checked, never trusted as HTML). Cached: the 64
    systems' texts hold 1860 spans, 1057 of them different, at 0.34 ms a conversion
    (the parent writes the pages alone, after the pool)."""
    try:
        from latex2mathml.converter import convert

        out = convert(tex)
    except Exception:  # a TeX error: the span is shown as written
        return None
    if any(tag.lower() not in _MATHML_TAGS for tag in _TAG.findall(out)):
        return None
    out = _BARE_AMP.sub("&amp;", out).replace("\n", "")
    # shorter, the same MathML: HTML's parser puts <math> in the MathML namespace and
    # inline is its default display; a character reference (&#x003C9;, 10 bytes) as the
    # character (2 in UTF-8), except the three that HTML needs escaped
    out = out.replace(_MATH_OPEN, "<math>", 1)
    return _CHARACTER.sub(_character, out)


_MATH_OPEN = '<math xmlns="http://www.w3.org/1998/Math/MathML" display="inline">'
_CHARACTER = re.compile(r"&#x([0-9A-Fa-f]+);")


def _character(match: re.Match) -> str:
    char = chr(int(match.group(1), 16))
    return match.group(0) if char in "&<>\"'" or not char.isprintable() else char


def rich(value: Any) -> str:
    """Text as HTML, every ``$...$`` span typeset as MathML (TeX that does not convert is
    shown as written, in code); everything else escaped."""
    text_value = str(value)
    out, last = [], 0
    for match in MATH.finditer(text_value):
        out.append(esc(text_value[last : match.start()]))
        math_html = _mathml(match.group(1))
        out.append(math_html if math_html else f"<code>{esc(match.group(1))}</code>")
        last = match.end()
    out.append(esc(text_value[last:]))
    return "".join(out)


def quantity_class(q: dict) -> str:
    """A quantity row's class: "informational" (never counted), "failed" or none."""
    if not graded(q):
        return "informational"
    return "" if q["passed"] else "failed"


def table(
    headers: Sequence[str],
    rows: Iterable[Sequence[tuple[str, str]]],
    *,
    row_classes: Sequence[str] | None = None,
    numeric: bool = False,
) -> str:
    """A table; each cell is (html, css class) with the html already escaped; no header
    row when ``headers`` is empty. ``numeric``: a table of mostly numbers (a sweep's),
    whose cells are numbers by default (``table.nums``): a "num" cell carries no class,
    any other cell the class "t" (text)."""
    out = ['<div class="scroll"><table class="nums">' if numeric else '<div class="scroll"><table>']
    if headers:
        out.append("<tr>" + "".join(f"<th>{esc(h)}</th>" for h in headers) + "</tr>")

    def cell(h: str, c: str) -> str:
        if numeric:
            c = "" if c == "num" else (c or "t")
        return f'<td class="{esc(c)}">{h}</td>' if c else f"<td>{h}</td>"

    for i, row in enumerate(rows):
        klass = row_classes[i] if row_classes else ""
        attr = f' class="{esc(klass)}"' if klass else ""
        cells = "".join(cell(h, c) for h, c in row)
        out.append(f"<tr{attr}>{cells}</tr>")
    out.append("</table></div>")
    return "\n".join(out)


def text(value: Any) -> tuple[str, str]:
    return esc(value), ""


def num(value: Any) -> tuple[str, str]:
    return esc(number(value)), "num"


def math_text(value: Any) -> tuple[str, str]:
    return rich(value), ""


def unit(value: Any) -> tuple[str, str]:
    """A unit, kept on one line ("kg m²" broke between its factors)."""
    return esc(unit_text(str(value)) or "\u2013"), "unit"


#: an identifier longer than this may break after its underscores (:func:`ident`)
LONG_NAME = 14


def ident(value: Any) -> tuple[str, str]:
    """An identifier (a quantity's or parameter's name); a long one may break after each
    underscore in a narrow column (``composite_moment_greatest``), and is copied whole."""
    shown = esc(value)
    return (shown.replace("_", "_<wbr>") if len(str(value)) > LONG_NAME else shown), ""


def prose(value: Any) -> tuple[str, str]:
    """A description or reason (text and MathML) in a comparison table, a size smaller
    than its numbers, so that the table fits a desktop's width."""
    return rich(value), "prose"


#: the report's one style sheet, relative to its folder (every page links it)
STYLESHEET = "assets/report.css"


def document(title: str, body: str, *, root: str = "") -> str:
    """An HTML page; ``root`` is the report's folder relative to the page ("../" from
    systems/), where the shared style sheet :data:`STYLESHEET` (:data:`STYLE`) is."""
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
        f"<title>{esc(title)}</title>\n"
        f'<link rel="stylesheet" href="{esc(root + STYLESHEET)}">\n</head>\n<body>\n'
        f"{body}\n</body>\n</html>\n"
    )


@dataclass
class Figure:
    """An SVG file of the system's folder with a caption."""

    file: str
    caption: str


@dataclass
class SystemPage:
    """Everything a system's page shows (already measured; the page only formats)."""

    name: str
    title: str
    section: str
    notes: str
    passed: bool
    run: dict  # RunResult.to_json() with convergence (ValidationResult.to_json())
    parameters: list[dict]  # Parameter.to_json() with "value"
    model_settings: list[tuple[str, str]]
    contact_rows: list[list[str]]
    joint_rows: list[list[str]]
    invariants: list[tuple[str, str, float | None, str]]  # name, why, max drift, figure
    not_conserved: list[str]
    figures: dict[str, list[Figure]] = field(default_factory=dict)
    #: headers and rows; a cell is a number, or (html, css class) shown as it is
    sweep_table: tuple[list[str], list[list[Any]]] | None = None
    sweep_note: str = ""
    view_file: str | None = None
    view_note: str = ""
    wall_time: float = 0.0
    #: "see also": (name, title, has a page in this report) of the related systems
    related: list[tuple[str, str, bool]] = field(default_factory=list)


def _quantity_rows(quantities: list[dict]) -> tuple[list, list[str]]:
    rows, classes = [], []
    for q in quantities:
        shown = resolution(q)
        rows.append(
            [
                ident(q["name"]),
                prose(q.get("description", "")),
                (esc(fitted(q["predicted"], shown)), "num"),
                (esc(fitted(q["simulated"], shown)), "num"),
                unit(q["unit"]),
                (esc(brief(q["error"])), "num"),
                text(q["error_kind"]),
                (esc(brief(q["tolerance"])), "num"),
                (quantity_verdict(q), ""),
                prose(q.get("reason", "")),
            ]
        )
        classes.append(quantity_class(q))
    return rows, classes


def _figures(figures: list[Figure], folder: str) -> str:
    return "\n".join(
        f'<figure><img src="{esc(folder)}/{esc(f.file)}" alt="{esc(f.caption)}">'
        f'<figcaption class="note">{esc(f.caption)}</figcaption></figure>'
        for f in figures
    )


def system_page(page: SystemPage) -> str:
    """The page of one system, to be written at ``systems/<name>.html``."""
    folder = page.name
    run = page.run
    conv = run["convergence"]
    parts = [
        '<p><a href="../index.html">&larr; all systems</a></p>',
        f"<h1>{esc(page.title)} <small>({esc(page.name)})</small></h1>",
        f"<p>Housner &amp; Hudson section {esc(page.section)}. Overall: "
        f"{verdict(page.passed)}. Integrator {esc(run['integrator'])}, timestep "
        f"{esc(number(run['timestep']))} s, simulated {esc(number(run['duration']))} s "
        f"(wall time {page.wall_time:.3g} s for the run).</p>",
    ]
    if page.notes:
        parts.append(f'<p class="note">{rich(page.notes)}</p>')
    if page.related:
        links = ", ".join(
            f'<a href="{esc(name)}.html">{esc(title)}</a> ({esc(name)})'
            if linked
            else f"{esc(title)} ({esc(name)}, not in this report)"
            for name, title, linked in page.related
        )
        parts.append(f'<p class="see-also">See also: {links}.</p>')
    extra = _run_extras(run)
    if extra:
        parts.append(table(["run setting", "value"], extra))

    parts.append("<h2>Parameters</h2>")
    parts.append(
        table(
            ["parameter", "value", "unit", "default", "min", "max", "meaning"],
            [
                [
                    ident(p["name"]),
                    num(p["value"]),
                    unit(p["unit"]),
                    num(p["default"]),
                    num(p["min"]),
                    num(p["max"]),
                    prose(p["description"]),
                ]
                for p in page.parameters
            ],
        )
    )

    parts.append("<h2>Model settings</h2>")
    parts.append(table(["setting", "value"], [[text(k), text(v)] for k, v in page.model_settings]))
    if page.contact_rows:
        parts.append("<h3>Geoms that can touch</h3>")
        parts.append(
            table(
                ["geom", "type", "condim", "friction", "solref", "solimp", "margin", "priority"],
                [[(esc(c), "unit") for c in row] for row in page.contact_rows],
            )
        )
    else:
        parts.append(
            '<p class="note">No pair of geoms can collide in this model '
            "(contype/conaffinity), so no contact setting applies.</p>"
        )
    if page.joint_rows:
        parts.append("<h3>Joints</h3>")
        parts.append(
            table(
                ["joint", "type", "damping", "stiffness", "armature", "frictionloss", "range"],
                [[(esc(c), "unit") for c in row] for row in page.joint_rows],
            )
        )

    parts.append("<h2>Comparison</h2>")
    rows, classes = _quantity_rows(run["quantities"])
    parts.append(
        table(
            [
                "quantity",
                "meaning",
                "predicted",
                "simulated",
                "unit",
                "error",
                "error kind",
                "tolerance",
                "result",
                "tolerance's reason",
            ],
            rows,
            row_classes=classes,
        )
    )

    parts.append("<h2>Convergence</h2>")
    scaled = conv.get("parameter")
    ladder = conv.get("parameter_values") if scaled else conv["timesteps"]
    label = f"{scaled}" if scaled else "timestep (s)"
    parts.append(
        f"<p>{esc(conv['quantity'])}: observed order {esc(brief3(conv['observed_order']))}"
        f", expected {esc(number(conv['expected_order']))}: {verdict(conv['passed'])}"
        + (
            f" (the ladder scales the parameter <code>{esc(scaled)}</code>; the timestep follows)"
            if scaled
            else ""
        )
        + ".</p>"
    )
    if scaled:
        parts.append(
            table(
                [label, "timestep (s)", "error"],
                [
                    [num(s), num(dt), num(e)]
                    for s, dt, e in zip(ladder, conv["timesteps"], conv["errors"], strict=True)
                ],
            )
        )
    else:
        parts.append(
            table(
                [label, "error"],
                [
                    [num(dt), num(e)]
                    for dt, e in zip(conv["timesteps"], conv["errors"], strict=True)
                ],
            )
        )
    parts.append(_figures(page.figures.get("convergence", []), folder))

    parts.append("<h2>Conserved quantities</h2>")
    if page.invariants:
        parts.append(
            table(
                ["quantity", "why conserved", "max |drift| (relative)"],
                [[text(n), text(w), num(d)] for n, w, d, _ in page.invariants],
            )
        )
    if page.not_conserved:
        parts.append(
            "<ul>"
            + "".join(
                f'<li class="note">Not conserved here: {esc(r)}</li>' for r in page.not_conserved
            )
            + "</ul>"
        )
    parts.append(_figures(page.figures.get("invariants", []), folder))

    if page.figures.get("history"):
        parts.append("<h2>Simulated against predicted over time</h2>")
        parts.append(_figures(page.figures["history"], folder))

    if page.sweep_table or page.sweep_note:
        parts.append("<h2>Sweep</h2>")
        if page.sweep_note and not page.figures.get("sweep"):
            parts.append(f'<p class="note">{esc(page.sweep_note)}</p>')
        parts.append(_figures(page.figures.get("sweep", []), folder))
        if page.sweep_table:
            parts.append(_sweep_tables(*page.sweep_table))

    parts.append("<h2>3-D view</h2>")
    if page.view_file:
        parts.append(
            f'<iframe class="view" src="{esc(folder)}/{esc(page.view_file)}" '
            f'title="{esc(page.title)}: 3-D view"></iframe>'
        )
    if page.view_note:
        parts.append(f'<p class="note">{esc(page.view_note)}</p>')
    return document(f"{page.title}: dynlab validation", "\n".join(parts), root="../")


#: the columns of a quantity in a sweep's table (labs/report/writer.py _sweep)
SWEEP_COLUMNS = ("predicted", "simulated", "error", "tolerance", "result")


def _sweep_tables(headers: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    """A sweep's numbers, one small table per quantity (the parameter, then its predicted,
    simulated, error, tolerance and result) side by side as the width allows: one table
    of all of them was 5 columns a quantity, up to 16 000 px wide (inertia's 17)."""
    width = len(SWEEP_COLUMNS)
    blocks = []
    for start in range(1, len(headers), width):
        name = headers[start].removesuffix(" " + SWEEP_COLUMNS[0])
        body = table(
            [headers[0], *SWEEP_COLUMNS],
            [
                [row[0] if isinstance(row[0], tuple) else num(row[0])]
                + [c if isinstance(c, tuple) else num(c) for c in row[start : start + width]]
                for row in rows
            ],
            numeric=True,
        )
        blocks.append(f'<div class="sweep-quantity"><h3>{esc(name)}</h3>{body}</div>')
    return (
        f'<details class="sweep-tables"><summary>the sweep\'s numbers: {len(rows)} points, '
        f"{len(blocks)} quantities</summary>"
        f'<div class="sweep-grid">{"".join(blocks)}</div></details>'
    )


_KNOWN_RUN_FIELDS = frozenset(
    "system parameters integrator timestep duration passed quantities convergence section "
    "wall_time".split()
)


def _run_extras(run: dict) -> list[list[tuple[str, str]]]:
    """Scalar fields of a run's document beyond the known ones (e.g. an accuracy target
    another part of dynlab adds), shown as they are."""
    return [
        [text(k), num(v) if isinstance(v, int | float) else text(v)]
        for k, v in run.items()
        if k not in _KNOWN_RUN_FIELDS and isinstance(v, str | int | float | bool)
    ]


#: Housner & Hudson's chapters (the book's own grouping of the systems), from its table of
#: contents: 2.3 is moving frames (the bead on the rod, Foucault), 4 the particle's special
#: problems (4.1 resisting medium, 4.2 projectile, 4.3 planetary motion, 4.4 impact,
#: 4.5 scattering, 4.9-4.11 charged particles), 7 the rigid bodies (inertia 7.3-7.7,
#: rotation about an axis 7.10, tops 7.13, gyrocompass 7.14, rolling 7.11 and 7.15-7.16,
#: D'Alembert 7.17), 8 the continua (8.1-8.3 waves in a bar), 9 Lagrange's equations and
#: the calculus of variations (9.13-9.14 the brachistochrone)
CHAPTERS = {
    1: "Principles of dynamics and models",
    2: "Kinematics of a particle",
    3: "Dynamics of a particle",
    4: "Dynamics of a particle: special problems",
    5: "Vibration",
    6: "Systems of particles",
    7: "Dynamics of rigid bodies",
    8: "Dynamics of continua",
    9: "Lagrange's equations and the calculus of variations",
}


def chapter_of(section: str) -> int | None:
    """The chapter of a section such as "7.13" or "9.4-9.5" (its first number)."""
    match = re.match(r"\s*(\d+)", section or "")
    return int(match.group(1)) if match else None


@dataclass
class SystemEntry:
    """What the index knows of a system besides its JSON document."""

    title: str
    family: str  # the lab module, e.g. "top"
    chapter: int | None


def _headline(d: dict) -> dict | None:
    """A system's headline: its first graded quantity (the labs declare the main one
    first), else its first."""
    quantities = d["quantities"]
    return next((q for q in quantities if graded(q)), quantities[0] if quantities else None)


def _ratio(q: dict) -> str:
    error, tolerance = q.get("error"), q.get("tolerance")
    if not all(isinstance(v, int | float) and math.isfinite(v) for v in (error, tolerance)):
        return "\u2014"
    return f"{error / tolerance:.2g}" if tolerance else "\u2014"


def _summary_line(d: dict, entry: SystemEntry) -> str:
    name = d["system"]
    quantities = d["quantities"]
    counted = [q for q in quantities if graded(q)]
    good = sum(q["passed"] for q in counted)
    head = _headline(d)
    parts = [
        f'<a href="systems/{esc(name)}.html">{esc(name)}</a>',
        f"{esc(entry.title)} ({esc(d.get('section', ''))}):",
        verdict(d["passed"]) + ".",
    ]
    if head is not None:
        shown = resolution(head)
        unit_shown = unit_text(head["unit"])
        parts.append(
            f"{esc(head['name'])} {esc(fitted(head['simulated'], shown))}"
            f"{(' ' + esc(unit_shown)) if unit_shown else ''} against "
            f"{esc(fitted(head['predicted'], shown))}, {esc(head['error_kind'])} error "
            f"{esc(brief(head['error']))} = {esc(_ratio(head))} of its tolerance;"
        )
    informational = len(quantities) - len(counted)
    parts.append(
        f"{good} of {len(counted)} quantities pass"
        + (f" ({informational} informational)" if informational else "")
        + f"; order {esc(brief3(d['convergence']['observed_order']))} of "
        f"{esc(number(d['convergence']['expected_order']))}."
    )
    return " ".join(parts)


def _groups(
    documents: list[dict], entries: dict[str, SystemEntry]
) -> list[tuple[int | None, str, list[dict]]]:
    """(chapter, family, documents) in the book's order: each system sits in the chapter
    of its own section (the particle family's bead on the rod and Foucault pendulum in
    chapter 2, its projectile in chapter 4), the systems of one family and one chapter
    together; by chapter, then by the group's first section, then by family."""
    groups: dict[tuple[int | None, str], list[dict]] = {}
    for d in documents:
        entry = entries[d["system"]]
        groups.setdefault((entry.chapter, entry.family), []).append(d)

    def section_key(d: dict) -> list[int]:
        return [int(n) for n in re.findall(r"\d+", d.get("section", ""))[:2]] or [999]

    ordered = [(chapter, family, docs) for (chapter, family), docs in groups.items()]
    ordered.sort(key=lambda g: (g[0] or 999, min(section_key(d) for d in g[2]), g[1]))
    return ordered


def _anchor(chapter: int | None, family: str | None) -> str:
    """The id of a chapter's heading (``family`` None) or of a family's within it."""
    head = f"chapter-{chapter if chapter is not None else 'other'}"
    return head if family is None else f"{head}-" + re.sub(r"[^A-Za-z0-9_-]", "-", family)


def _quantity_table(documents: list[dict]) -> str:
    rows, classes = [], []
    for d in documents:
        link = f'<a href="systems/{esc(d["system"])}.html">{esc(d["system"])}</a>'
        for q in d["quantities"]:
            shown = resolution(q)
            rows.append(
                [
                    (link, ""),
                    text(d.get("section", "")),
                    ident(q["name"]),
                    (esc(fitted(q["predicted"], shown)), "num"),
                    (esc(fitted(q["simulated"], shown)), "num"),
                    unit(q["unit"]),
                    (esc(brief(q["error"])), "num"),
                    text(q["error_kind"]),
                    (esc(brief(q["tolerance"])), "num"),
                    (quantity_verdict(q), ""),
                ]
            )
            classes.append(quantity_class(q))
    return table(
        [
            "system",
            "section",
            "quantity",
            "predicted",
            "simulated",
            "unit",
            "error",
            "error kind",
            "tolerance",
            "result",
        ],
        rows,
        row_classes=classes,
    )


def index_page(
    documents: list[dict],
    *,
    summary: list[tuple[str, str]],
    passed: bool,
    problems: Sequence[str] = (),
    entries: dict[str, SystemEntry] | None = None,
) -> str:
    """The report's front page: the summary, the contents (chapters and families), a line
    per system (its headline quantity against its tolerance), then per family the table
    of every quantity, and the convergence studies."""
    entries = entries or {}
    for d in documents:
        entries.setdefault(
            d["system"], SystemEntry(d["system"], "systems", chapter_of(d.get("section", "")))
        )
    counted = [q for d in documents for q in d["quantities"] if graded(q)]
    total, good = len(counted), sum(q["passed"] for q in counted)
    informational = sum(len(d["quantities"]) for d in documents) - total
    orders = sum(d["convergence"]["passed"] for d in documents)
    parts = [
        "<h1>dynlab validation report</h1>",
        f"<p>Overall: {verdict(passed)}. {good} of {total} quantities pass"
        + (f" ({informational} more are informational, not counted)" if informational else "")
        + f"; {orders} of {len(documents)} convergence studies observe the expected order.</p>",
        table([], [[text(k), text(v)] for k, v in summary]),
        '<p class="note">The same numbers, in full precision, are in '
        '<a href="results.json">results.json</a> (the document of '
        "<code>dynlab validate --json</code>). Values here carry the digits their tolerance "
        "resolves; errors and tolerances two significant digits.</p>",
    ]
    if problems:
        parts.append(
            "<h2>Problems met while writing the report</h2><ul>"
            + "".join(f'<li class="fail">{esc(p)}</li>' for p in problems)
            + "</ul>"
        )
    groups = _groups(documents, entries)
    chapters: dict[int | None, list[tuple[str, list[dict]]]] = {}
    for chapter, family, docs in groups:
        chapters.setdefault(chapter, []).append((family, docs))
    parts.append('<h2>Contents</h2><ul class="contents">')
    for chapter, families in chapters.items():
        items = []
        for family, docs in families:
            fails = sum(not d["passed"] for d in docs)
            state = f", {fails} failing" if fails else ""
            items.append(
                f'<li><a href="#{_anchor(chapter, family)}">{esc(_family_title(family))}</a> '
                f"({len(docs)} system{'s' if len(docs) > 1 else ''}{state})</li>"
            )
        parts.append(
            f'<li><a href="#{_anchor(chapter, None)}">{esc(_chapter_title(chapter))}</a>'
            f"<ul>{''.join(items)}</ul></li>"
        )
    parts.append('<li><a href="#convergence">Convergence studies</a></li></ul>')
    for chapter, families in chapters.items():
        parts.append(f'<h2 id="{_anchor(chapter, None)}">{esc(_chapter_title(chapter))}</h2>')
        for family, docs in families:
            parts.append(f'<h3 id="{_anchor(chapter, family)}">{esc(_family_title(family))}</h3>')
            parts.append(
                '<ul class="summary">'
                + "".join(f"<li>{_summary_line(d, entries[d['system']])}</li>" for d in docs)
                + "</ul>"
            )
            parts.append(
                "<details open><summary>"
                + (
                    f"every quantity of these {len(docs)} {esc(_family_title(family))} systems"
                    if len(docs) > 1
                    else f"every quantity of this {esc(_family_title(family))} system"
                )
                + "</summary>"
                + _quantity_table(docs)
                + "</details>"
            )
    parts.append('<h2 id="convergence">Convergence</h2>')
    conv_rows, conv_classes = [], []
    for d in documents:
        c = d["convergence"]
        link = f'<a href="systems/{esc(d["system"])}.html">{esc(d["system"])}</a>'
        conv_rows.append(
            [
                (link, ""),
                text(c["quantity"]),
                num(c["expected_order"]),
                (
                    esc(f"{c['observed_order']:.3g}")
                    if isinstance(c["observed_order"], float) and math.isfinite(c["observed_order"])
                    else esc(number(c["observed_order"])),
                    "num",
                ),
                (verdict(c["passed"]), ""),
            ]
        )
        conv_classes.append("" if c["passed"] else "failed")
    parts.append(
        table(
            ["system", "quantity", "expected order", "observed order", "result"],
            conv_rows,
            row_classes=conv_classes,
        )
    )
    return document("dynlab validation report", "\n".join(parts))


def _chapter_title(chapter: int | None) -> str:
    """ "Chapter 4: Dynamics of a particle: special problems", or "Other systems"."""
    if chapter is None:
        return "Other systems (no book section)"
    title = CHAPTERS.get(chapter)
    return f"Chapter {chapter}: {title}" if title else f"Chapter {chapter}"


def _family_title(family: str) -> str:
    """A family (its lab module) as a heading: "accelerated frames", "torque free"."""
    return family.replace("_", " ")
