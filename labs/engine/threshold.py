"""A stability threshold measured from simulations alone: bracket, then refine.

A lab sweeps a parameter (a spin) over a grid built from its parameters, measures at
each run a criterion from the trajectory (a fitted growth rate squared: positive where
the motion grows, negative where it stays bounded) and hands the runs here.
:func:`refine_threshold` brackets the criterion's one sign change on the grid, then in
each of ``rounds`` rounds simulates ``points`` values evenly inside the bracket in one
batched rollout and keeps the sub-bracket of the sign change (the bracket shrinks
``points + 1``-fold a round); the threshold is the secant's zero across the last
bracket. A new run starts from the bracketing runs' first states interpolated in the
parameter, which is exact when the initial velocities are linear in it at a fixed pose
(a spin), so no closed form enters the measurement.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from labs.engine.simulate import Trajectory


@dataclass(frozen=True)
class Threshold:
    """The refined threshold and what was measured on the way."""

    value: float
    #: the last bracket (low, high): the criterion's sign change lies inside it
    bracket: tuple[float, float]
    #: every (parameter value, criterion) measured, grid and refinement
    measured: tuple[tuple[float, float], ...]


def runs_between(
    low: tuple[float, Trajectory], high: tuple[float, Trajectory], values: Sequence[float]
) -> list[Trajectory]:
    """Runs at ``values`` between two simulated runs, in one rollout, as long as they.

    Each starts from the two runs' first states interpolated linearly in the parameter;
    their poses must agree (only velocities may depend on the parameter).
    """
    import mujoco

    from labs.engine.simulate import simulate, state_of

    (x0, a), (x1, b) = low, high
    if not np.array_equal(a.qpos[0], b.qpos[0]):
        raise ValueError("the bracketing runs start from different poses: cannot interpolate")
    model = a.model
    data = mujoco.MjData(model)
    rows = []
    for x in values:
        f = (x - x0) / (x1 - x0)
        data.time = a.time[0]
        data.qpos[:] = a.qpos[0]
        data.qvel[:] = (1 - f) * a.qvel[0] + f * b.qvel[0]
        data.act[:] = a.act[0]
        rows.append(state_of(model, data))
    return simulate(model, np.array(rows), a.time.size - 1)


def refine_threshold(
    values: Sequence[float],
    runs: Sequence[Trajectory],
    growth: Callable[[Trajectory], float],
    *,
    rounds: int,
    points: int,
    name: str = "the parameter",
) -> Threshold:
    """Where ``growth`` (positive below the threshold, negative above) changes sign.

    ``values`` ascending, one run each. Raises ValueError (the engine reports it as a
    measurement failure) unless the grid shows exactly one change from growing to bounded.
    """
    x = [float(v) for v in values]
    g = [growth(r) for r in runs]
    measured = list(zip(x, g, strict=True))
    grows = np.array(g) > 0
    changes = np.flatnonzero(grows[:-1] & ~grows[1:])
    if not grows[0] or grows[-1] or changes.size != 1:
        raise ValueError(
            f"the sweep of {name} from {x[0]:.4g} to {x[-1]:.4g} does not bracket one change "
            f"from growing to bounded motion (growing: {grows.astype(int).tolist()}); "
            "widen the sweep"
        )
    k = int(changes[0])
    low, high = (x[k], runs[k], g[k]), (x[k + 1], runs[k + 1], g[k + 1])
    for _ in range(rounds):
        inner = np.linspace(low[0], high[0], points + 2)[1:-1].tolist()
        new = runs_between(low[:2], high[:2], inner)
        rates = [growth(r) for r in new]
        measured += list(zip(inner, rates, strict=True))
        ladder = [low, *zip(inner, new, rates, strict=True), high]
        j = next(i for i in range(len(ladder) - 1) if ladder[i][2] > 0 >= ladder[i + 1][2])
        low, high = ladder[j], ladder[j + 1]
    secant = low[0] - low[2] * (high[0] - low[0]) / (high[2] - low[2])
    return Threshold(float(secant), (low[0], high[0]), tuple(measured))
