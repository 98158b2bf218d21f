"""HTML of the report: the index and one page per system, every string escaped.

The pages are plain HTML with an inline style sheet: no script, no font or style from a
network, so they open from a file system or any static host. Figures are separate SVG
files shown with ``<img>``; the 3-D view is the self-contained meshcat page in an
``<iframe>``.
"""

from __future__ import annotations

import html
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

STYLE = """
body { font-family: system-ui, sans-serif; margin: 1.5rem auto; max-width: 75rem;
       color: #222; line-height: 1.4; padding: 0 1rem; }
table { border-collapse: collapse; margin: 0.5rem 0 1.2rem; font-size: 0.9rem; }
th, td { border: 1px solid #ccc; padding: 0.25rem 0.5rem; text-align: left;
         vertical-align: top; }
th { background: #f0f2f5; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
.pass { color: #146c2e; font-weight: 600; }
.fail { color: #b00020; font-weight: 700; }
tr.failed td { background: #fdecee; }
.info { color: #555; font-style: italic; }
tr.informational td { color: #555; background: #f3f3f3; }
.note { color: #555; font-size: 0.9rem; }
figure { margin: 0.5rem 0 1.5rem; }
figure img { max-width: 100%; height: auto; border: 1px solid #eee; }
iframe.view { width: 100%; height: 34rem; border: 1px solid #ccc; }
code { background: #f4f4f4; padding: 0 0.2rem; }
div.wide { overflow-x: auto; }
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


def verdict(passed: bool) -> str:
    return '<span class="pass">pass</span>' if passed else '<span class="fail">FAIL</span>'


def quantity_verdict(q: dict) -> str:
    """A quantity's result cell: pass, FAIL, or info for an informational quantity."""
    if not q.get("graded", True):
        return '<span class="info">info</span>'
    return verdict(q["passed"])


def quantity_class(q: dict) -> str:
    """A quantity row's class: "informational" (never counted), "failed" or none."""
    if not q.get("graded", True):
        return "informational"
    return "" if q["passed"] else "failed"


def table(
    headers: Sequence[str],
    rows: Iterable[Sequence[tuple[str, str]]],
    *,
    row_classes: Sequence[str] | None = None,
) -> str:
    """A table; each cell is (html, css class) with the html already escaped; no header
    row when ``headers`` is empty."""
    out = ["<table>"]
    if headers:
        out.append("<tr>" + "".join(f"<th>{esc(h)}</th>" for h in headers) + "</tr>")
    for i, row in enumerate(rows):
        klass = row_classes[i] if row_classes else ""
        attr = f' class="{esc(klass)}"' if klass else ""
        cells = "".join(f'<td class="{esc(c)}">{h}</td>' if c else f"<td>{h}</td>" for h, c in row)
        out.append(f"<tr{attr}>{cells}</tr>")
    out.append("</table>")
    return "\n".join(out)


def text(value: Any) -> tuple[str, str]:
    return esc(value), ""


def num(value: Any) -> tuple[str, str]:
    return esc(number(value)), "num"


def document(title: str, body: str) -> str:
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        f"<title>{esc(title)}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n"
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
    sweep_table: tuple[list[str], list[list[Any]]] | None = None
    sweep_note: str = ""
    view_file: str | None = None
    view_note: str = ""
    wall_time: float = 0.0


def _quantity_rows(quantities: list[dict]) -> tuple[list, list[str]]:
    rows, classes = [], []
    for q in quantities:
        rows.append(
            [
                text(q["name"]),
                text(q.get("description", "")),
                num(q["predicted"]),
                num(q["simulated"]),
                text(q["unit"]),
                num(q["error"]),
                text(q["error_kind"]),
                num(q["tolerance"]),
                (quantity_verdict(q), ""),
                text(q.get("reason", "")),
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
        parts.append(f'<p class="note">{esc(page.notes)}</p>')

    parts.append("<h2>Parameters</h2>")
    parts.append(
        table(
            ["parameter", "value", "unit", "default", "min", "max", "meaning"],
            [
                [
                    text(p["name"]),
                    num(p["value"]),
                    text(p["unit"]),
                    num(p["default"]),
                    num(p["min"]),
                    num(p["max"]),
                    text(p["description"]),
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
                [[text(c) for c in row] for row in page.contact_rows],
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
                [[text(c) for c in row] for row in page.joint_rows],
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
        f"<p>{esc(conv['quantity'])}: observed order {esc(number(conv['observed_order']))}"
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
            headers, sweep_rows = page.sweep_table
            parts.append(
                '<div class="wide">'
                + table(
                    headers,
                    [
                        [num(c) if not isinstance(c, str) else (c, "") for c in row]
                        for row in sweep_rows
                    ],
                )
                + "</div>"
            )

    parts.append("<h2>3-D view</h2>")
    if page.view_file:
        parts.append(
            f'<iframe class="view" src="{esc(folder)}/{esc(page.view_file)}" '
            f'title="{esc(page.title)}: 3-D view"></iframe>'
        )
    if page.view_note:
        parts.append(f'<p class="note">{esc(page.view_note)}</p>')
    return document(f"{page.title}: dynlab validation", "\n".join(parts))


def index_page(
    documents: list[dict],
    *,
    summary: list[tuple[str, str]],
    passed: bool,
    problems: Sequence[str] = (),
) -> str:
    """The report's front page: the summary and one row per system and quantity."""
    graded = [q for d in documents for q in d["quantities"] if q.get("graded", True)]
    total = len(graded)
    good = sum(q["passed"] for q in graded)
    info = sum(len(d["quantities"]) for d in documents) - total
    orders = sum(d["convergence"]["passed"] for d in documents)
    parts = [
        "<h1>dynlab validation report</h1>",
        f"<p>Overall: {verdict(passed)}. {good} of {total} quantities pass "
        f"({info} informational, shown as info, not counted); "
        f"{orders} of {len(documents)} convergence studies observe the expected order.</p>",
        table([], [[text(k), text(v)] for k, v in summary]),
        '<p class="note">The same numbers are in <a href="results.json">results.json</a> '
        "(the document of <code>dynlab validate --json</code>).</p>",
    ]
    if problems:
        parts.append(
            "<h2>Problems met while writing the report</h2><ul>"
            + "".join(f'<li class="fail">{esc(p)}</li>' for p in problems)
            + "</ul>"
        )
    parts.append("<h2>Quantities</h2>")
    rows, classes = [], []
    for d in documents:
        link = f'<a href="systems/{esc(d["system"])}.html">{esc(d["system"])}</a>'
        for q in d["quantities"]:
            rows.append(
                [
                    (link, ""),
                    text(d.get("section", "")),
                    text(q["name"]),
                    num(q["predicted"]),
                    num(q["simulated"]),
                    text(q["unit"]),
                    num(q["error"]),
                    text(q["error_kind"]),
                    num(q["tolerance"]),
                    (quantity_verdict(q), ""),
                ]
            )
            classes.append(quantity_class(q))
    parts.append(
        table(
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
    )
    parts.append("<h2>Convergence</h2>")
    conv_rows, conv_classes = [], []
    for d in documents:
        c = d["convergence"]
        link = f'<a href="systems/{esc(d["system"])}.html">{esc(d["system"])}</a>'
        conv_rows.append(
            [
                (link, ""),
                text(c["quantity"]),
                num(c["expected_order"]),
                num(c["observed_order"]),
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
