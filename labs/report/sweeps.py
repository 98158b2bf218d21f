"""The report's parameter sweeps: each system's declared ``report_sweep`` grid, or every
k-th point of it where the curve reads the same with fewer (declared here, one line per
sweep, and stated on the page). ``dynlab sweep`` takes its own grid from ``--vary``.

Why thinned: a sweep point is a whole run, and the sweeps were the report's largest
cost (33 of its 86 CPU seconds; forced_vibration's 30 runs alone 5.5 s). A stride keeps
the declared grid's ends and every k-th point between them, and a few named points of
the grid besides (a resonance and its flanks), so no point is off the declared grid.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from labs.engine.system import System

#: system -> (stride, points of the declared grid kept besides, why that many points
#: draw the same curve)
STRIDES: dict[str, tuple[int, tuple[float, ...], str]] = {
    "forced_vibration": (
        3,
        (0.9, 1.1),
        "every 3rd of its 0.1-step grid, and 0.9 and 1.1: the resonance r = 1 and its "
        "flanks stay points; at the default damping ratio 0.05 the peak is 0.1 wide in r",
    ),
    "vibration_isolation": (
        2,
        (0.8, 1.2),
        "every 2nd of its 0.2-step grid, and 0.8 and 1.2: the resonance r = 1 and its "
        "flanks stay points; at the default damping ratio 0.1 the peak is 0.2 wide",
    ),
    "seismometer": (
        2,
        (),
        "every 2nd of its 0.5-step grid: at the damping ratio 0.6 the response has no peak to miss",
    ),
    "accelerometer": (
        2,
        (),
        "every 2nd of its 0.05-step grid: below r = 1 at the damping ratio 0.7 the "
        "response is a smooth rise",
    ),
}


@dataclass(frozen=True)
class ReportSweep:
    """The grid of one system's sweep in the report."""

    parameter: str
    values: tuple[float, ...]
    #: points of the system's declared grid
    declared: int
    #: why fewer than declared ("" when all)
    reason: str = ""

    @property
    def points(self) -> int:
        return len(self.values)

    def description(self) -> str:
        """The grid in words, for the page: "11 of the declared 30 points (every 3rd: ...)"."""
        if self.points == self.declared:
            return f"{self.points} points"
        return f"{self.points} of the declared {self.declared} points ({self.reason})"


def report_sweep(system: System) -> ReportSweep | None:
    """``system``'s sweep in the report, or None if it declares none."""
    if system.report_sweep is None:
        return None
    parameter, start, stop, count = system.report_sweep
    grid = [float(v) for v in np.linspace(start, stop, int(count))]
    stride, kept, reason = STRIDES.get(system.name, (1, (), ""))
    chosen = set(range(0, len(grid), stride)) | {len(grid) - 1}
    chosen |= {min(range(len(grid)), key=lambda k: abs(grid[k] - v)) for v in kept}
    return ReportSweep(parameter, tuple(grid[k] for k in sorted(chosen)), len(grid), reason)
