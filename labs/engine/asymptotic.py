"""Where a convergence study's ladder starts: in its integrator's asymptotic range.

A study's rungs h_k = h f_k must sit where the error is its leading term C h^p, or the
fitted log-log slope is not the order p. The lab's own error model says where that is:
its estimate of the convergence quantity's error, e(h) = (tol(p, h) - FLOOR) / SAFETY (the
tolerance without its safety factor and floor, as the accuracy-driven step reads it). The
default
:meth:`System.convergence_at` moves a timestep ladder finer by halving all its factors
(the rungs stay 2x apart) until

1. its coarsest rung is at most the coarsest step the lab declares asymptotic, where it
   declares one (bead_on_rod: the reading many steps in), and
2. the error model's own log-log slope over the rungs is the expected order within
   :data:`MODEL_SLACK`: at a seeded free_vibration point (zeta 0.359, w h = 0.32 on the
   coarsest rung) RK4's exact damped frequency ln T4(h lambda)/h read slope 3.06 over
   (2, 1, 1/2, 1/4) x h, its h^4 and h^6 terms competing, 3.77 one halving finer;

at most :data:`HALVINGS` times, and only while a halving brings the slope closer. A ladder
so moved whose finest rung's estimate falls under :data:`MIN_ESTIMATE` is refused (the
study cannot show its order there; the run is not refused). The timestep, the duration
and the initial states are the lab's own on every rung: only the factors move.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import Any

from labs.engine.errors import InputError
from labs.engine.tolerance import FLOOR, SAFETY, run_length

#: the most halvings of a ladder's factors (16x finer): each costs 2x the study's steps
HALVINGS = 4

#: how far the error model's slope over the ladder may sit from the expected order: the
#: study's own ORDER_SLACK (labs/engine/compare.py). At the defaults the models' slopes
#: sit within 0.2 of their orders (heavy_top_nutation's 4.20, struck_rod's 1.75 of 2)
MODEL_SLACK = 0.3

#: the smallest estimated error a moved ladder's finest rung may have: the tolerances'
#: floor FLOOR, itself 10x what Hermite crossings and fits resolve (1e-12 to 1e-11)
MIN_ESTIMATE = FLOOR


def estimates(system: Any, p: Any, quantity: str, steps: Sequence[float]) -> list[float]:
    """The lab's estimate of ``quantity``'s error at each step: (tol - FLOOR) / SAFETY over
    the lab's own run (:func:`labs.engine.tolerance.run_length` None)."""
    q = system.quantity(quantity)
    with run_length(None):
        return [(q.tolerance_at(p, h) - FLOOR) / SAFETY for h in steps]


def slope(steps: Sequence[float], errors: Sequence[float]) -> float:
    """Least-squares slope of log(error) against log(step); nan if an error is not
    positive and finite (a model with no estimate there)."""
    if any(not (e > 0 and math.isfinite(e)) for e in errors):
        return math.nan
    x = [math.log(h) for h in steps]
    y = [math.log(e) for e in errors]
    mx, my = sum(x) / len(x), sum(y) / len(y)
    sxx = sum((a - mx) ** 2 for a in x)
    return sum((a - mx) * (b - my) for a, b in zip(x, y, strict=True)) / sxx


def asymptotic_study(system: Any, p: Any, study: Any, longest: float | None = None) -> Any:
    """``study`` (a :class:`labs.engine.system.Convergence` over the timestep) with its
    factors halved until its ladder is in the asymptotic range of the lab's error model
    at ``p`` (module docstring); ``longest``: the coarsest step (s) at which the lab's
    error model is asymptotic, which a lab's own :meth:`System.convergence_at` passes
    (default: any step)."""
    if study.parameter is not None or len(study.factors) < 2:
        return study
    step = system.timestep(p)
    if longest is None:
        longest = math.inf
    factors = tuple(study.factors)
    halvings = 0
    while step * max(factors) > longest * (1 + 1e-9) and halvings < HALVINGS:
        factors, halvings = tuple(f / 2 for f in factors), halvings + 1

    def miss(fs: tuple[float, ...]) -> float:
        steps = [step * f for f in fs]
        order = slope(steps, estimates(system, p, study.quantity, steps))
        return abs(order - study.expected_order) if math.isfinite(order) else math.inf

    off = miss(factors)
    while MODEL_SLACK < off < math.inf and halvings < HALVINGS:
        finer = tuple(f / 2 for f in factors)
        finer_off = miss(finer)
        if not finer_off < off:
            break
        factors, off, halvings = finer, finer_off, halvings + 1
    if halvings == 0:
        return study
    finest = estimates(system, p, study.quantity, [step * min(factors)])[0]
    if not finest >= MIN_ESTIMATE:
        raise InputError(
            f"{system.name}: the convergence study cannot show its order at these "
            f"parameters: its error model is asymptotic only at a timestep of "
            f"{step * max(factors):.3g} s and finer, where the finest rung's estimated "
            f"error {finest:.2g} is under the measurement floor {MIN_ESTIMATE:.0e}"
        )
    return dataclasses.replace(study, factors=factors)
