"""What a student hands in, as the cells of code the checker runs.

A worksheet comes back as a Python file (the jupytext percent script, cells split at
``# %%``; a file without markers is one cell) or as a notebook (``.ipynb``: its code cells,
read as plain JSON, so grading needs no Jupyter). IPython magics (``%time``, ``%%capture``)
and shell lines (``!pip install``) mean nothing outside IPython: a line magic or shell line
is dropped, a cell magic drops its cell. Each cell keeps a label ("cell 4") so an error can
say where it happened.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

from labs.engine.errors import InputError

#: what the checker reads; anything else is refused before grading
SUFFIXES = (".py", ".ipynb")
#: a submission larger than this is not a worksheet (and would fill the child's pipe)
MAX_BYTES = 2_000_000


@dataclass(frozen=True)
class Cell:
    label: str  # "cell 3" (or "" for a plain file of one cell)
    source: str
    first_line: int  # line of the cell's first source line in the file (1-based; notebooks: 1)


def read(path: str | os.PathLike) -> list[Cell]:
    """The code cells of the submission at ``path`` (.py or .ipynb)."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"no such file: {str(path)!r}")
    if path.suffix not in SUFFIXES:
        raise InputError(
            f"cannot grade {str(path)!r}: a submission is a {' or '.join(SUFFIXES)} file"
        )
    size = path.stat().st_size
    if size > MAX_BYTES:
        raise InputError(
            f"{str(path)!r} is {size / 1e6:.1f} MB; a worksheet is under {MAX_BYTES / 1e6:g} MB"
        )
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(f"cannot read {str(path)!r}: {error}") from None
    if path.suffix == ".ipynb":
        return notebook_cells(text, str(path))
    return script_cells(text)


def script_cells(text: str) -> list[Cell]:
    """A Python file as cells split at ``# %%`` markers (markdown cells dropped)."""
    lines = text.splitlines()
    starts = [i for i, line in enumerate(lines) if line.startswith("# %%")]
    if not starts:
        return [Cell("", text, 1)]
    cells = []
    if any(line.strip() for line in lines[: starts[0]]):
        cells.append(Cell("the header", "\n".join(lines[: starts[0]]), 1))
    for number, (start, end) in enumerate(
        zip(starts, [*starts[1:], len(lines)], strict=True), start=1
    ):
        if "[markdown]" in lines[start]:
            continue
        source = _without_magics("\n".join(lines[start + 1 : end]))
        if source is not None:
            cells.append(Cell(f"cell {number}", source, start + 2))
    return cells


def notebook_cells(text: str, name: str = "the notebook") -> list[Cell]:
    """A notebook's code cells (nbformat 4 as plain JSON; sources as strings or lists)."""
    try:
        document = json.loads(text)
        raw_cells = document["cells"]
        if not isinstance(raw_cells, list):
            raise TypeError("cells is not a list")
    except (ValueError, KeyError, TypeError) as error:
        raise InputError(f"{name!r} is not a Jupyter notebook ({error})") from None
    cells = []
    for number, cell in enumerate(raw_cells, start=1):
        if not isinstance(cell, dict) or cell.get("cell_type") != "code":
            continue
        source = cell.get("source", "")
        if isinstance(source, list):
            source = "".join(str(s) for s in source)
        source = _without_magics(str(source))
        if source is not None:
            cells.append(Cell(f"cell {number}", source, 1))
    return cells


def _without_magics(source: str) -> str | None:
    """The cell with IPython line magics and shell lines blanked (line numbers kept), or
    None for a cell magic (``%%bash``...: the whole cell is not Python)."""
    if source.lstrip().startswith("%%"):
        return None
    return "\n".join(
        "" if line.lstrip().startswith(("%", "!")) else line for line in source.splitlines()
    )
