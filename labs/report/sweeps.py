"""The report's parameter sweeps: each system's declared ``report_sweep`` grid, or every
k-th point of it where the curve reads the same with fewer (declared here, one line per
sweep, and stated on the page). ``dynlab sweep`` takes its own grid from ``--vary``.

Why thinned: a sweep point is a whole run, and the sweeps were the report's largest
cost (38 of its 80 CPU seconds; forced_vibration's 30 runs alone 5.5 s). A stride keeps
the declared grid's ends and every k-th point between them, so a resonance that the
declared grid hits (r = 1 on 0.1, 0.2, ... 3.0) stays a point.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from labs.engine.system import System

#: system -> (stride, why that many points draw the same curve)
STRIDES: dict[str, tuple[int, str]] = {
    "forced_vibration": (
        3,
        "every 3rd of the declared 0.1-step grid keeps the resonance r = 1 a point; the "
        "response is smooth between (a damping ratio of 0.1 makes the peak 0.5 wide in r)",
    ),
    "vibration_isolation": (
        2,
        "every 2nd of the declared 0.2-step grid keeps r = 1 a point; the transmissibility "
        "is smooth between",
    ),
    "accelerometer": (
        2,
        "below r = 1 the response is a smooth rise: 0.1 apart draws it as 0.05 apart did",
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
    stride, reason = STRIDES.get(system.name, (1, ""))
    values = grid[::stride]
    if values[-1] != grid[-1]:
        values.append(grid[-1])
    return ReportSweep(parameter, tuple(values), len(grid), reason)
