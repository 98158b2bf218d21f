"""Math in the labs' text: TeX between ``$...$`` in descriptions, notes and reasons.

The report typesets each span as MathML (labs/report/pages.py); a terminal shows each span
as plain Unicode text (:func:`plain`): Greek letters and operators as their characters
(``\\omega`` as ω, ``\\times`` as ×), small exponents and digit subscripts raised or lowered
(``10^{-4}`` as 10⁻⁴, ``I_1`` as I₁), fractions and roots written out (``\\frac{a}{b + c}``
as a/(b + c), ``\\sqrt{g/L}`` as √(g/L)), dots over a letter as combining dots (θ̈). One
pattern finds the spans for both, so the two never disagree about where a formula starts
and ends.
"""

from __future__ import annotations

import re
from typing import Any

#: one ``$...$`` span (no nesting; a lone dollar is left as it is)
MATH = re.compile(r"\$([^$]+)\$")

_GREEK = (
    "alpha α beta β gamma γ delta δ epsilon ε varepsilon ε zeta ζ eta η theta θ vartheta ϑ "
    "iota ι kappa κ lambda λ mu μ nu ν xi ξ pi π varpi ϖ rho ρ sigma σ tau τ upsilon υ "
    "phi φ varphi φ chi χ psi ψ omega ω Gamma Γ Delta Δ Theta Θ Lambda Λ Xi Ξ Pi Π "
    "Sigma Σ Upsilon Υ Phi Φ Psi Ψ Omega Ω"
)
_OPERATORS = (
    "times × cdot · pm ± mp ∓ le ≤ leq ≤ ge ≥ geq ≥ ne ≠ neq ≠ approx ≈ sim ~ simeq ≃ "
    "propto ∝ ll ≪ gg ≫ infty ∞ partial ∂ nabla ∇ to → rightarrow → Rightarrow ⇒ "
    "leftarrow ← circ ° degree ° ldots … cdots ⋯ dots … langle ⟨ rangle ⟩ int ∫ sum Σ "
    "prod Π in ∈ ell ℓ hbar ħ perp ⊥ parallel ∥ equiv ≡ | ‖ lVert ‖ rVert ‖ lvert | rvert | "
    "% % { { } } $ $ _ _ # #"
)
_FUNCTIONS = (
    "sin cos tan cot sec csc arcsin arccos arctan sinh cosh tanh coth ln log exp max min "
    "det lim arg sgn sign mod"
)
#: a command and the character it stands for
SYMBOLS = dict(zip(*[iter((_GREEK + " " + _OPERATORS).split())] * 2, strict=True))
FUNCTIONS = frozenset(_FUNCTIONS.split())
#: commands that only space or size: a space, or nothing
SPACES = {",": " ", ";": " ", ":": " ", "!": "", "quad": " ", "qquad": " ", " ": " "}
SILENT = frozenset("left right big Big bigl bigr Bigl Bigr displaystyle limits".split())
#: commands whose braced argument is shown as it is
PLAIN_ARGUMENT = frozenset("mathrm text textrm mathbf mathit operatorname boldsymbol".split())
#: accents, as combining characters after the letter
ACCENTS = {
    "dot": "\u0307",
    "ddot": "\u0308",
    "hat": "\u0302",
    "bar": "\u0304",
    "overline": "\u0305",
    "vec": "\u20d7",
    "tilde": "\u0303",
}
#: every command :func:`tex_to_text` knows (any other is shown by its bare name)
COMMANDS = (
    set(SYMBOLS)
    | FUNCTIONS
    | set(SPACES)
    | SILENT
    | PLAIN_ARGUMENT
    | set(ACCENTS)
    | {"frac", "tfrac", "dfrac", "sqrt", "begin", "end"}
)
SUPERSCRIPTS = dict(zip("0123456789+-=()ni", "⁰¹²³⁴⁵⁶⁷⁸⁹⁺⁻⁼⁽⁾ⁿⁱ", strict=True))
SUBSCRIPTS = dict(zip("0123456789+-=()", "₀₁₂₃₄₅₆₇₈₉₊₋₌₍₎", strict=True))


def plain(value: Any) -> str:
    """``value`` as text for a terminal: each ``$...$`` span as plain Unicode text."""
    return MATH.sub(lambda m: tex_to_text(m.group(1)), str(value))


def tex_to_text(tex: str) -> str:
    """One span's TeX as plain text (see the module's docstring); a command it does not
    know is shown by its name, without the backslash."""
    return re.sub(" {2,}", " ", _Reader(tex).text()).strip()


def _is_simple(text: str) -> bool:
    """One token (a number or a name) that needs no brackets in a/b or √x."""
    return len(text) == 1 or bool(re.fullmatch(r"[\w.′″]+", text))


def _grouped(text: str) -> str:
    return text if _is_simple(text) else f"({text})"


class _Reader:
    """A recursive reader of one span: groups ``{...}``, commands, ``^`` and ``_``."""

    def __init__(self, tex: str) -> None:
        self.tex = tex
        self.at = 0

    def text(self, stop: str = "") -> str:
        parts: list[str] = []
        while self.at < len(self.tex) and self.tex[self.at] != stop:
            parts.append(self.item())
        if stop and self.at < len(self.tex):
            self.at += 1  # the closing brace
        return "".join(parts)

    def argument(self) -> str:
        """The next argument: a braced group or a single item."""
        while self.at < len(self.tex) and self.tex[self.at] == " ":
            self.at += 1
        if self.at < len(self.tex) and self.tex[self.at] == "{":
            self.at += 1
            return self.text("}")
        return self.item() if self.at < len(self.tex) else ""

    def item(self) -> str:
        char = self.tex[self.at]
        self.at += 1
        if char == "{":
            return self.text("}")
        if char == "\\":
            return self.command()
        if char in "^_":
            return self.script(char)
        if char == "~":
            return " "
        return char

    def command(self) -> str:
        match = re.match(r"[A-Za-z]+|.", self.tex[self.at :])
        if match is None:
            return ""
        name = match.group(0)
        self.at += len(name)
        if name in SPACES:
            return SPACES[name]
        if name in SILENT:
            return ""
        if name == "begin":
            return self.matrix(self.argument())
        if name in ("frac", "tfrac", "dfrac"):
            top, bottom = self.argument(), self.argument()
            return f"{_grouped(top)}/{_grouped(bottom)}"
        if name == "sqrt":
            return "√" + _grouped(self.argument())
        if name in ACCENTS:
            return self.argument() + ACCENTS[name]
        if name in PLAIN_ARGUMENT:
            return self.argument()
        if name in FUNCTIONS:
            follows = self.tex[self.at : self.at + 1]
            return name + (" " if follows.isalpha() or follows == "\\" else "")
        return SYMBOLS.get(name, name)

    def matrix(self, environment: str) -> str:
        """A ``pmatrix`` (or any array) as rows in brackets: [a, b; c, d]."""
        end = self.tex.find("\\end{" + environment + "}", self.at)
        end = len(self.tex) if end < 0 else end
        body, self.at = self.tex[self.at : end], end + len("\\end{" + environment + "}")
        rows = [row for row in body.split("\\\\") if row.strip()]
        cells = [[tex_to_text(cell) for cell in row.split("&")] for row in rows]
        return "[" + "; ".join(", ".join(row) for row in cells) + "]"

    def script(self, mark: str) -> str:
        body = self.argument()
        table = SUPERSCRIPTS if mark == "^" else SUBSCRIPTS
        if body and all(c in table for c in body):
            return "".join(table[c] for c in body)
        return mark + _grouped(body)
