"""The report's parameter sweeps: each system's declared ``report_sweep`` grid, or every
k-th point of it where the curve reads the same with fewer (declared here, one line per
sweep, and stated on the page). ``dynlab sweep`` takes its own grid from ``--vary``.

Why thinned: a sweep point is a whole run, and the sweeps were the report's largest
cost (33 of its 86 CPU seconds; forced_vibration's 30 runs alone 5.5 s). A stride keeps
the declared grid's ends and every k-th point between them, and a few named points of
the grid besides (a resonance and its flanks), so no point is off the declared grid.

Some sweeps also run at a coarser step than the lab's own (:data:`COARSER`): the step
whose estimated error of the lab's convergence quantity meets :data:`SWEEP_ACCURACY`
(the lab's own error model, ``System.timestep_for``), where the lab's own target is
finer. A sweep's panel is about 235 px tall: a point off its line by 1e-3 of the panel's
range is 0.2 px off, under the marker's 3 px radius, so a curve read to 1e-3 of its range
does not need a step that meets 1e-6 (or 1e-9). Each point is still graded against its
tolerance at the step it ran (the tolerance comes from the same error model), and the
page says which accuracy the sweep ran at.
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


#: the accuracy target (relative error of the convergence quantity) of a sweep in
#: :data:`COARSER`: 1e-4 of a value is at most 1e-3 of its panel's range wherever the
#: sweep moves the value by a tenth of itself or more
SWEEP_ACCURACY = 1e-4

#: system -> why its sweep runs at :data:`SWEEP_ACCURACY` (measured at 1e-4 against the
#: lab's own step: every point passes, error/tolerance at most the figure given, and its
#: varying curves move by at most the fraction of their panel's range given; CPU before
#: and after, 2 cores shared, load about 10). A lab whose error model does not hold at
#: the coarser step, or whose measurement needs its own step, is not listed: at 1e-4
#: fall, kepler, rutherford and escape fail points (error/tolerance 1.6-6.5) and
#: bead_on_rod, projectile, rocket and rectangular_pulse cannot be measured.
COARSER: dict[str, str] = {
    "gyroscope": "at 1e-4 error/tolerance <= 0.2, its low-spin curve moves 2e-4 of its "
    "range; 3.3 s of CPU to 1.1 s",
    "foucault": "at 1e-4 error/tolerance <= 0.2, its precession curves move 2e-5 of their "
    "range; 2.6 s to 1.0 s",
    "vibration_isolation": "at 1e-4 error/tolerance <= 0.4, its transmissibility and phase "
    "move 1.5e-4 and 4e-4 of their range; 1.6 s to 0.7 s",
    "heavy_top_steady": "at 1e-4 error/tolerance <= 0.34, its precession-rate curve moves "
    "7e-4 of its range; 0.74 s to 0.26 s",
    "seismometer": "at 1e-4 error/tolerance <= 0.22, its amplitude and phase errors move "
    "2e-4 and 4e-4 of their range; 0.78 s to 0.42 s",
    "heavy_top_nutation": "at 1e-4 error/tolerance <= 0.07, its nutation curves move 1e-5 "
    "of their range; 0.50 s to 0.35 s",
    "simple_pendulum": "at 1e-4 error/tolerance <= 0.2, its period curve moves 5e-5 of its "
    "range; 0.14 s to 0.09 s",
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
    #: the accuracy target its runs' step is chosen for (None: the lab's own step)
    accuracy: float | None = None

    @property
    def points(self) -> int:
        return len(self.values)

    def description(self) -> str:
        """The grid in words, for the page: "11 of the declared 30 points (every 3rd: ...)"."""
        if self.points == self.declared:
            return f"{self.points} points"
        return f"{self.points} of the declared {self.declared} points ({self.reason})"

    def step_description(self) -> str:
        """The runs' step in words, for the page ("" at the lab's own step)."""
        if self.accuracy is None:
            return ""
        return (
            f"at the step for accuracy {self.accuracy:g} (the lab's own error model): a "
            "panel is read to 1e-3 of its range, which needs no finer step"
        )


def sweep_accuracy(system: System) -> float | None:
    """The accuracy target of ``system``'s report sweep: :data:`SWEEP_ACCURACY` for a
    system in :data:`COARSER` whose own target is finer, else None (its own step)."""
    if system.name not in COARSER or system.convergence.parameter is not None:
        return None
    own = system.default_accuracy(system.params({}))
    return SWEEP_ACCURACY if own < SWEEP_ACCURACY else None


def report_sweep(system: System) -> ReportSweep | None:
    """``system``'s sweep in the report, or None if it declares none."""
    if system.report_sweep is None:
        return None
    parameter, start, stop, count = system.report_sweep
    grid = [float(v) for v in np.linspace(start, stop, int(count))]
    stride, kept, reason = STRIDES.get(system.name, (1, (), ""))
    chosen = set(range(0, len(grid), stride)) | {len(grid) - 1}
    chosen |= {min(range(len(grid)), key=lambda k: abs(grid[k] - v)) for v in kept}
    return ReportSweep(
        parameter,
        tuple(grid[k] for k in sorted(chosen)),
        len(grid),
        reason,
        sweep_accuracy(system),
    )
