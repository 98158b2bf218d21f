"""Plots of sweeps: each quantity, simulated and predicted, against the varied parameter.

Presentation only: reads the ``dynlab sweep --json`` document. matplotlib is imported
here, never at the tool's start.
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

from labs.atomic import write_bytes_atomically, write_text_atomically

PLOT_SUFFIXES = (".png", ".svg")


def _figure_bytes(figure: Any, suffix: str) -> bytes:
    buffer = io.BytesIO()
    metadata = {"Date": None} if suffix == ".svg" else {"Software": None}
    figure.savefig(buffer, format=suffix[1:], metadata=metadata, bbox_inches="tight")
    return buffer.getvalue()


def save_figure(figure: Any, path: str | Path) -> None:
    """Save a matplotlib figure as PNG or SVG by the suffix, atomically and reproducibly."""
    import matplotlib.pyplot as plt

    target = Path(path)
    suffix = target.suffix.lower()
    if suffix not in PLOT_SUFFIXES:
        raise ValueError(f"plot file must end in .png or .svg, got {target.name!r}")
    if suffix == ".svg":
        import matplotlib

        matplotlib.rcParams["svg.hashsalt"] = "dynlab"
    data = _figure_bytes(figure, suffix)
    plt.close(figure)
    write_bytes_atomically(target, data)


def sweep_figure(document: dict[str, Any], path: str | Path) -> None:
    """One panel per quantity: simulated (points) and predicted (line) against the varied
    parameter; a conserved quantity's drift (predicted 0) on a log axis."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    values = document["values"]
    runs = document["runs"]
    names = [q["name"] for q in runs[0]["quantities"]]
    figure, axes = plt.subplots(
        len(names), 1, figsize=(6.4, 2.4 * len(names)), sharex=True, squeeze=False
    )
    for axis, name in zip(axes[:, 0], names, strict=True):
        quantity = [next(q for q in r["quantities"] if q["name"] == name) for r in runs]
        simulated = [q["simulated"] for q in quantity]
        predicted = [q["predicted"] for q in quantity]
        unit = quantity[0]["unit"]
        if all(p == 0 for p in predicted):
            axis.semilogy(
                values,
                [abs(s) if s else float("nan") for s in simulated],
                "o",
                ms=3,
                label="simulated |value| (predicted 0)",
            )
            axis.semilogy(values, [q["tolerance"] for q in quantity], "--", lw=1, label="tolerance")
        else:
            axis.plot(values, predicted, "-", lw=1.5, label="predicted")
            axis.plot(values, simulated, "o", ms=3, label="simulated")
        axis.set_ylabel(f"{name} [{unit}]")
        axis.legend(fontsize=8)
        axis.grid(alpha=0.3)
    axes[-1, 0].set_xlabel(document["vary"])
    figure.suptitle(f"{document['system']}: sweep over {document['vary']}")
    save_figure(figure, path)


__all__ = ["PLOT_SUFFIXES", "save_figure", "sweep_figure", "write_text_atomically"]
