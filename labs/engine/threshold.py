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


@dataclass(frozen=True)
class _Seed:
    """What a run between two needs of a simulated run: its model, its first state and
    its length (copies: a view of a run's first row keeps its whole record alive, and a
    batch's runs share one record)."""

    model: object
    time: float
    qpos: np.ndarray
    qvel: np.ndarray
    act: np.ndarray
    samples: int


def _seed(run: Trajectory | _Seed) -> _Seed:
    if isinstance(run, _Seed):
        return run
    return _Seed(
        run.model,
        float(run.time[0]),
        run.qpos[0].copy(),
        run.qvel[0].copy(),
        run.act[0].copy(),
        int(run.time.size),
    )


def runs_between(
    low: tuple[float, Trajectory | _Seed],
    high: tuple[float, Trajectory | _Seed],
    values: Sequence[float],
    *,
    stream: bool = False,
) -> list[Trajectory]:
    """Runs at ``values`` between two simulated runs, in one rollout, as long as they.

    Each starts from the two runs' first states interpolated linearly in the parameter;
    their poses must agree (only velocities may depend on the parameter). ``stream``: their
    records go to a temporary file (labs.engine.simulate.simulate), for a ``growth`` that
    reads them a block at a time.
    """
    import mujoco

    from labs.engine.simulate import simulate, state_of

    (x0, a), (x1, b) = (low[0], _seed(low[1])), (high[0], _seed(high[1]))
    if not np.array_equal(a.qpos, b.qpos):
        raise ValueError("the bracketing runs start from different poses: cannot interpolate")
    model = a.model
    data = mujoco.MjData(model)
    rows = []
    for x in values:
        f = (x - x0) / (x1 - x0)
        data.time = a.time
        data.qpos[:] = a.qpos
        data.qvel[:] = (1 - f) * a.qvel + f * b.qvel
        data.act[:] = a.act
        rows.append(state_of(model, data))
    return simulate(model, np.array(rows), a.samples - 1, stream=stream)


def refine_threshold(
    values: Sequence[float],
    runs: Sequence[Trajectory],
    growth: Callable[[Trajectory], float],
    *,
    rounds: int,
    points: int,
    name: str = "the parameter",
    stream: bool = False,
) -> Threshold:
    """Where ``growth`` (positive below the threshold, negative above) changes sign.

    ``values`` ascending, one run each. Raises ValueError (the engine reports it as a
    measurement failure) unless the grid shows exactly one change from growing to bounded.
    ``stream``: the refinement's runs are streamed (:func:`runs_between`), for a
    ``growth`` that reads its run a block at a time.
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
    # the bracket keeps the runs' seeds (first states and lengths), not the runs: a
    # round's new runs are let go of once measured, so the refinement holds one round's
    # runs beside the grid's (the sleeping top at 10x its run: 35.7 MiB of Python's
    # allocations over its 39.9 MiB of records while measuring, where it had held the
    # earlier rounds' records too)
    low, high = (x[k], _seed(runs[k]), g[k]), (x[k + 1], _seed(runs[k + 1]), g[k + 1])
    for _ in range(rounds):
        inner = np.linspace(low[0], high[0], points + 2)[1:-1].tolist()
        new = runs_between(low[:2], high[:2], inner, stream=stream)
        rates = [growth(r) for r in new]
        seeds = [_seed(r) for r in new]
        del new
        measured += list(zip(inner, rates, strict=True))
        ladder = [low, *zip(inner, seeds, rates, strict=True), high]
        j = next(i for i in range(len(ladder) - 1) if ladder[i][2] > 0 >= ladder[i + 1][2])
        low, high = ladder[j], ladder[j + 1]
    secant = low[0] - low[2] * (high[0] - low[0]) / (high[2] - low[2])
    return Threshold(float(secant), (low[0], high[0]), tuple(measured))
