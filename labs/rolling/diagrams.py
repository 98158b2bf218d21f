"""The rolling family's drawings (matplotlib), imported only when a diagram is drawn:
``dynlab diagram rolling_disk_stability`` calls :func:`stability_diagram` through the
system's ``diagram`` method."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from labs.engine.errors import InputError
from labs.rolling.rolling_disk_stability import (
    FALLEN_TILT,
    RollingDiskStability,
    _critical_spin,
    _sweep_spins,
    _wobble,
)


def stability_diagram(
    system: RollingDiskStability,
    path: str,
    *,
    progress: Callable[[str], None] | None = None,
) -> dict:
    """The stability diagram: the sweep's maximum tilt against spin, one batched run
    through the engine at the defaults, written as PNG or SVG by ``path``'s suffix.

    Returns the spins [rad/s], the maximum tilts [rad], the analytic and simulated
    thresholds [rad/s] and the linear theory's tilt theta'0/lambda above critical.
    """
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import pyplot as plt

    from labs.engine import compare

    suffix = str(path).rsplit(".", 1)[-1].lower()
    if suffix not in ("png", "svg"):
        raise InputError(f"diagram file {path!r} must end in .png or .svg")
    if progress:
        progress(f"{system.name}: sweep")
    result = compare.run(system)
    p = system.params({k: v for k, v in result.parameters.items()})
    spins = _sweep_spins(p)
    if progress:
        progress(f"{system.name}: the diagram's sweep at the kick")
    tilts = system._tilts(system._kicked_sweep(p, result.trajectories[0]))
    max_tilts = np.array([np.max(np.abs(t)) for t in tilts])
    critical = _critical_spin(p)
    simulated = next(q.simulated for q in result.quantities if q.name == "critical_spin")
    dense = np.linspace(spins[0], spins[-1], 400)
    linear = np.array([p.kick / _wobble(p, w) if _wobble(p, w) > 0 else np.nan for w in dense])
    figure, axes = plt.subplots(figsize=(7, 4.5))
    axes.semilogy(spins, max_tilts, "o", label="simulated: maximum tilt")
    axes.semilogy(dense, linear, "-", lw=1, label="linear theory: theta'0 / lambda")
    axes.axvline(
        critical,
        color="k",
        ls="--",
        label=f"analytic threshold sqrt(g/3a) = {critical:.3f} rad/s",
    )
    axes.axvline(simulated, color="C3", ls=":", label=f"simulated threshold {simulated:.3f} rad/s")
    axes.axhline(FALLEN_TILT, color="0.6", lw=0.8)
    axes.set_xlabel("spin w (rad/s)")
    axes.set_ylabel("maximum tilt (rad)")
    axes.set_title("Upright rolling disk (Housner & Hudson 7.16)")
    axes.legend(fontsize=8)
    figure.tight_layout()
    figure.savefig(path)
    plt.close(figure)
    return {
        "system": system.name,
        "spins": spins.tolist(),
        "max_tilts": max_tilts.tolist(),
        "fallen_tilt": FALLEN_TILT,
        "analytic_threshold": critical,
        "simulated_threshold": simulated,
        "linear_max_tilt": [
            None if math.isnan(v) else float(v)
            for v in (p.kick / _wobble(p, w) if _wobble(p, w) > 0 else math.nan for w in spins)
        ],
        "path": str(path),
    }
