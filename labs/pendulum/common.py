"""What the pendulum labs share: the helpers, parameter bases and tolerances that more
than one of the family's systems (or its tests) use."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from analytic import pendulum as theory
from labs.engine.errors import InputError
from labs.engine.system import param
from labs.engine.tolerance import rk4_energy_drift, rk4_phase_error, run_scale

if TYPE_CHECKING:
    import mujoco


def _gravity(spec: mujoco.MjSpec, g: float) -> None:
    spec.option.gravity = [0.0, 0.0, -g]


def edit_simple_pendulum(spec: mujoco.MjSpec, length: float, mass: float, g: float) -> None:
    """Apply L, m and g to ``models/pendulum/simple.xml`` (or spherical.xml): the bob's
    inertial, the rod, the bob's geom and site move to L below the pivot."""
    _gravity(spec, g)
    body = spec.body("pendulum")
    body.ipos = [0, 0, -length]
    body.mass = mass
    spec.geom("rod").fromto = [0, 0, 0, 0, 0, -length]
    spec.geom("bob").pos = [0, 0, -length]
    spec.site("bob").pos = [0, 0, -length]


@dataclass(frozen=True)
class SimpleParams:
    length: float = param(1.0, unit="m", min=0.05, max=10.0, description="rod length L")
    amplitude: float = param(
        1.0,
        unit="rad",
        min=0.001,
        max=3.1,
        description="release angle $\\theta_0$ from the downward vertical",
        state=True,
    )
    mass: float = param(1.0, unit="kg", min=0.01, max=100.0, description="bob mass m")
    g: float = param(9.81, unit="m/s^2", min=0.1, max=100.0, description="gravity g")
    periods: float = param(
        4.0,
        unit="1",
        min=1.0,
        max=50.0,
        description="number of periods simulated",
        state=True,
        run_length=True,
    )


def _simple_nstep(p: SimpleParams, dt: float) -> int:
    return round(p.periods * run_scale(p) * theory.period(p.length, p.g, p.amplitude) / dt)


def _simple_period_terms(p: SimpleParams, dt: float) -> tuple[float, float]:
    """RK4's two effects on the measured period, relative, as estimates (no safety factor):

    * phase: the frequency error (w h)^4 / 120, w = sqrt(g/L);
    * decay: RK4 loses energy at a rate that goes as h^5, so the amplitude shrinks during
      the run by d(theta0) = (1 - cos theta0)/sin theta0 * dE/E and the period, which
      near pi depends steeply on the amplitude, follows: |d ln T / d theta0| d(theta0),
      with dE/E RK4's energy loss over the whole run: an upper estimate already (the
      mean amplitude loses about half of it, and the largest excursion of E is counted as
      a lasting loss). This term dominates above about 2 rad, which is why the period
      error there falls as h^5 in the convergence study.
    """
    return _simple_period_model(p)(dt)


def _simple_period_model(p: SimpleParams) -> Callable[[float], tuple[float, float]]:
    """:func:`_simple_period_terms` as a function of the step alone, for ``p``: what does
    not depend on the step (the rate, the period's slope against the amplitude, the
    period, the swing's factor) evaluated once. A search for the step evaluates the terms
    60 times (``step_meeting``), each time three closed-form periods so: about 3 ms a
    parameter point, most of what a 256-point sweep spends beside its rollout. The same
    numbers: the same operations in the same order."""
    omega = math.sqrt(p.g / p.length)
    step = 1e-6
    upper = min(p.amplitude + step, math.pi - 1e-9)
    slope = (
        math.log(theory.period(p.length, p.g, upper))
        - math.log(theory.period(p.length, p.g, p.amplitude - step))
    ) / (upper - p.amplitude + step)
    period = theory.period(p.length, p.g, p.amplitude)
    swing = (1 - math.cos(p.amplitude)) / math.sin(p.amplitude)

    def terms(dt: float) -> tuple[float, float]:
        energy_lost = rk4_energy_drift(omega, dt, round(p.periods * period / dt))
        return rk4_phase_error(omega, dt), abs(slope) * (swing * energy_lost)

    return terms


@dataclass(frozen=True)
class BarParams:
    bar_length: float = param(1.0, unit="m", min=0.1, max=5.0, description="bar length l")
    bar_width: float = param(
        0.02, unit="m", min=0.001, max=0.5, description="bar width w (square section)"
    )
    pivot_offset: float = param(
        0.5,
        unit="m",
        min=0.01,
        max=2.5,
        description="distance d from the bar's centre of mass to the "
        "pivot, along the bar (at most l/2)",
    )
    mass: float = param(1.0, unit="kg", min=0.01, max=100.0, description="bar mass m")
    g: float = param(9.81, unit="m/s^2", min=0.1, max=100.0, description="gravity g")


def _bar_inertia_pivot(p: BarParams) -> float:
    """I_O of a w x w x l box about a pivot axis perpendicular to it, d from its centre:
    m (l^2 + w^2)/12 + m d^2 (7.4 table of a rectangular prism, parallel axes 7.5)."""
    return p.mass * (p.bar_length**2 + p.bar_width**2) / 12 + p.mass * p.pivot_offset**2


def _check_bar(p: BarParams) -> None:
    if p.pivot_offset > p.bar_length / 2:
        raise InputError(
            f"pivot_offset = {p.pivot_offset:g} m must be at most bar_length/2 = "
            f"{p.bar_length / 2:g} m (the pivot lies on the bar)"
        )
    if p.bar_width >= p.bar_length:
        raise InputError(
            f"bar_width = {p.bar_width:g} m must be less than bar_length = {p.bar_length:g} m"
        )


def _edit_bar(spec: mujoco.MjSpec, p: BarParams) -> None:
    _gravity(spec, p.g)
    bar = spec.geom("bar")
    bar.size = [p.bar_width / 2, p.bar_width / 2, p.bar_length / 2]
    bar.pos = [0, 0, -p.pivot_offset]
    bar.mass = p.mass
    spec.site("cm").pos = [0, 0, -p.pivot_offset]
