"""Math in the systems' own text is TeX between $...$ (the report typesets it as MathML,
the CLI prints it without the dollars): every span converts, and no tolerance reason
writes a formula in plain text beside it."""

from __future__ import annotations

import re

import pytest

from labs.catalog import registry as load_registry
from labs.math_text import MATH, plain
from labs.report.pages import _mathml

#: what marks a formula written as plain text: a power (``h^4``, ``(w h)^4``), a square
#: root or pi written out, or a Greek letter's name as a word (``omega``, ``theta0``)
_GREEK = "alpha beta gamma delta epsilon zeta eta theta lambda mu nu rho sigma tau phi psi omega"
PLAIN_FORMULA = re.compile(
    r"[\w)]\^|\bsqrt\b|\bpi\b|\b(?:" + "|".join(_GREEK.split()) + r")(?:_?\d+)?\b"
)


def _texts(registry) -> list[tuple[str, str, str]]:
    """(system, where, text) of every string the report shows through ``rich``."""
    out = []
    for system in registry:
        out.append((system.name, "notes", system.notes or ""))
        for q in system.quantities:
            out.append((system.name, f"{q.name} reason", q.reason))
            out.append((system.name, f"{q.name} description", q.description))
        for p in system.parameters():
            out.append((system.name, f"parameter {p.name}", p.description))
    return out


def test_every_tex_span_converts_to_mathml(registry):
    spans, bad = 0, []
    for name, where, text in _texts(registry):
        for match in MATH.finditer(text):
            spans += 1
            if _mathml(match.group(1)) is None:
                bad.append(f"{name} {where}: ${match.group(1)}$")
        # an odd dollar would swallow the text up to the next span's
        assert text.count("$") % 2 == 0, f"{name} {where}: unpaired $ in {text!r}"
    assert not bad, "TeX that latex2mathml refuses:\n" + "\n".join(bad)
    assert spans > 300  # the reasons are TeX, not a handful


def test_no_reason_writes_a_formula_in_plain_text(registry):
    plain_ones = []
    for name, where, text in _texts(registry):
        if not where.endswith("reason"):
            continue
        outside = MATH.sub(" ", text)
        found = PLAIN_FORMULA.search(outside)
        if found:
            plain_ones.append(f"{name} {where}: {found.group(0)!r} in {text!r}")
    assert not plain_ones, "plain formulas in reasons (write them as $TeX$):\n" + "\n".join(
        plain_ones
    )


#: a subscripted name written plainly: one or two letters and a number (``l1``, ``m2``,
#: ``H_30``, ``I3``), not ``RK4`` (the integrator's name) nor ``x5`` after a space (this
#: project's prose for "times 5"; ``|x1|`` is a name); and a primed name (``phi'``,
#: ``r'``, ``x''``), not a plural's possessive (``the bodies' ``: a longer word)
SUBSCRIPTED = re.compile(r"(?<![\w.$\\'])(?:(?!RK\d)(?!x\d)[A-Za-z]{1,2}_?\d+|(?<=[|/])x\d+)\b")
PRIMED = re.compile(
    r"(?<![\w'])(?:[A-Za-z]|" + "|".join(_GREEK.split()) + r")(?:_?\d+)?'+(?![A-Za-z])"
)

#: systems allowed plain names, with their counts: none left (the list may only shrink;
#: a system here with fewer fails, so it is taken off)
KNOWN_PLAIN: dict[str, int] = {}


def test_no_text_writes_a_subscripted_or_primed_name_in_plain_text(registry):
    """Reasons, descriptions, notes and parameters write ``$l_1$``, ``$m_2$``,
    ``$H = C \\omega_3$``, ``$\\dot\\phi$`` as TeX: ``l1`` or ``phi'`` in prose print as
    plain text beside typeset formulas."""
    found: dict[str, list[str]] = {}
    for name, where, text in _texts(registry):
        outside = MATH.sub(" ", text)
        for pattern in (SUBSCRIPTED, PRIMED):
            for match in pattern.finditer(outside):
                found.setdefault(name, []).append(f"{where}: {match.group(0)!r}")
    new = {n: v for n, v in found.items() if len(v) > KNOWN_PLAIN.get(n, 0)}
    assert not new, "plain subscripted or primed names (write them as $TeX$):\n" + "\n".join(
        f"{n}: {v}" for n, v in new.items()
    )
    fixed = sorted(n for n in KNOWN_PLAIN if len(found.get(n, [])) < KNOWN_PLAIN[n])
    assert not fixed, f"fewer plain names left: lower or remove KNOWN_PLAIN's entries {fixed}"


@pytest.mark.parametrize(
    "text", ["length l1", "mass m2", "H = C w3", "H_30", "mean phi' over", "r' along", "|x1|"]
)
def test_the_subscript_check_catches_plain_names(text):
    assert SUBSCRIPTED.search(text) or PRIMED.search(text)


@pytest.mark.parametrize(
    "text",
    ["RK4's phase", "x SAFETY, x5, plus", "a bound, x1.2 for scale", "the bodies' axes", "1e-9"],
)
def test_the_subscript_check_passes_prose(text):
    assert not (SUBSCRIPTED.search(text) or PRIMED.search(text))


#: a capital Greek letter's name as a word (``Omega t``): prose never writes these
CAPITAL_GREEK = re.compile(r"\b(?:Gamma|Delta|Theta|Lambda|Xi|Pi|Sigma|Phi|Psi|Omega)(?:_?\d+)?\b")


def test_no_description_writes_a_formula_in_plain_text(registry):
    """The parameters' and quantities' descriptions (the report's tables, ``dynlab
    describe``) write their formulas as TeX too: ``sqrt(g/L)``, ``zeta``, ``4 pi^2``,
    ``sin(Omega t)`` in prose would print as plain text beside typeset reasons."""
    plain_ones = []
    for name, where, text in _texts(registry):
        if not (where.endswith("description") or where.startswith("parameter ")):
            continue
        outside = MATH.sub(" ", text)
        found = PLAIN_FORMULA.search(outside) or CAPITAL_GREEK.search(outside)
        if found:
            plain_ones.append(f"{name} {where}: {found.group(0)!r} in {text!r}")
    assert not plain_ones, "plain formulas in descriptions (write them as $TeX$):\n" + (
        "\n".join(plain_ones)
    )


@pytest.mark.parametrize(
    "text",
    ["RK4 phase error 5 (w h)^4/120", "w = sqrt(g/L)", "drift over 2 pi n turns", "theta0"],
)
def test_the_plain_formula_check_catches_plain_math(text):
    assert PLAIN_FORMULA.search(text)


@pytest.mark.parametrize(
    "text", ["RK4 phase error $5 (\\omega h)^4/120$", "x SAFETY (5), 1e-9 m/s", "the thetas"]
)
def test_the_plain_formula_check_passes_tex_and_prose(text):
    assert not PLAIN_FORMULA.search(MATH.sub(" ", text))


def test_the_cli_shows_every_span_as_plain_text(registry):
    """The CLI's text (``labs.math_text.plain``) shows every span of every reason, note
    and description without TeX's markup: no dollar, backslash or brace left, so each
    command the converter does not know fails here (it would print as its bare name)."""
    import labs.cli
    from labs.math_text import COMMANDS

    assert labs.cli.plain is plain
    for name, where, text in _texts(registry):
        shown = plain(text)
        for span in MATH.findall(text):
            commands = set(re.findall(r"\\([A-Za-z]+)", span))
            assert commands <= COMMANDS, (name, where, commands - COMMANDS)
        assert "$" not in shown and "\\" not in shown, (name, where, shown)


@pytest.mark.parametrize(
    ("tex", "text"),
    [
        ("error $5 (\\omega h)^4/120$ x", "error 5 (ω h)⁴/120 x"),
        ("$1.7 \\times 10^{-4}$", "1.7 × 10⁻⁴"),
        ("$H/\\sqrt{J_2 M_\\phi}$", "H/√(J₂ M_φ)"),
        ("$g \\frac{1 - d}{d} d_{max}$", "g (1 - d)/d d_max"),
        ("$\\ddot\\theta = -\\lambda^2 \\theta$", "θ\u0308 = -λ² θ"),
        ("$\\Omega^2 \\cos\\theta\\, [R]$", "Ω² cos θ [R]"),
        ("$e^{-T/\\tau}$ and $\\frac{1}{2}$", "e^(-T/τ) and 1/2"),
        ("$\\mathrm{arm}^2 \\ge 0$", "arm² ≥ 0"),
        ("$K = \\begin{pmatrix} a & -b \\\\ -b & a \\end{pmatrix}$", "K = [a, -b; -b, a]"),
        ("$\\lVert x \\rVert \\, \\tfrac{1}{2}$", "‖ x ‖ 1/2"),
    ],
)
def test_a_span_as_plain_text(tex, text):
    assert plain(tex) == text


def test_legends_are_plain_text(registry):
    """A 3-D view's legend shows an overlay's description as written (no typesetting in the
    page): math there is Unicode (θ₀, √, ω), never ``$...$`` TeX shown with its dollars."""
    from labs.view.presentation import legend_text

    shown = []
    for system in registry:
        for overlay in system.overlays:
            _, text = legend_text(overlay, scale=1.0)
            if "$" in text:
                shown.append(f"{system.name}.{overlay.name}: {text!r}")
    assert not shown, "TeX in legends:\n" + "\n".join(shown)


def test_notes_write_their_formulas_as_tex(registry):
    """The report typesets a note's $TeX$ as MathML; a formula in plain text stays
    plain (``sqrt(g/L)``, ``theta0``, ``h^4``)."""
    plain_ones = []
    for system in registry:
        found = PLAIN_FORMULA.search(MATH.sub(" ", system.notes or ""))
        if found:
            plain_ones.append(f"{system.name}: {found.group(0)!r} in {system.notes!r}")
    assert not plain_ones, "plain formulas in notes (write them as $TeX$):\n" + "\n".join(
        plain_ones
    )


def _shown_texts(system) -> list[tuple[str, str]]:
    """(where, text) of every string of a system's declaration that ``show``, ``run``,
    the report or a 3-D page shows a user: title, notes, each quantity's description and
    reason, each parameter's description (the pages' sliders), the refusals' phrases
    (``run_covers``, ``duration_fixed_by``, ``error_model_reason``), the cases' labels,
    the overlays' legends and the plot's label."""
    out = [
        ("title", system.title),
        ("notes", system.notes or ""),
        ("run_covers", system.run_covers),
        ("duration_fixed_by", system.duration_fixed_by),
        ("error_model_reason", system.error_model_reason),
    ]
    out += [(f"case {label!r}", label) for label in system.view_cases]
    for q in system.quantities:
        out += [(f"{q.name} description", q.description), (f"{q.name} reason", q.reason)]
    out += [(f"parameter {p.name}", p.description) for p in system.parameters()]
    out += [(f"overlay {o.name}", o.description or "") for o in system.overlays]
    if system.view_plot is not None:
        out.append(("view_plot", system.view_plot.label))
    return out


#: labs whose text another branch owns, with a backtick still in their notes: the fix is
#: listed for the lead (a strict xfail: once fixed, the name must leave this set)
BACKTICKS_PENDING: frozenset[str] = frozenset()


def _raw(text: str) -> bool:
    """Whether ``text`` holds markup no renderer of ours shows: a backtick, an odd $."""
    return "`" in text or text.count("$") % 2 == 1


@pytest.mark.parametrize(
    "name",
    [
        pytest.param(
            n,
            marks=pytest.mark.xfail(strict=True, reason="owned elsewhere: fix listed")
            if n in BACKTICKS_PENDING
            else (),
        )
        for n in load_registry().names()
    ],
)
def test_no_shown_text_carries_a_backtick_or_an_unpaired_dollar(registry, name):
    """The report typesets $TeX$ and shows the rest as words: a Markdown backtick
    (`show`, `kick`) would print as itself in the terminal, the report and the pages,
    and an odd dollar would swallow the text up to the next span's."""
    bad = [f"{where}: {text!r}" for where, text in _shown_texts(registry.get(name)) if _raw(text)]
    assert not bad, "backticks or unpaired $ in shown text:\n" + "\n".join(bad)


@pytest.mark.parametrize(
    ("text", "raw"),
    [
        ("see `show`", True),
        ("one $x$ and $y", True),
        ("`dynlab diagram` draws it", True),
        ("dynlab show states $t_c^2$ and $\\omega$", False),
        ("plain words, 5 % of it", False),
    ],
)
def test_the_shown_text_check(text, raw):
    assert _raw(text) is raw
