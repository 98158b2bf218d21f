"""Exercise: pendulums (Housner & Hudson 7.10). Tasks, references and typical mistakes."""

from __future__ import annotations

import math

from scipy import special

from analytic import pendulum as theory
from labs.exercises.task import Exercise, Hypothesis, SimulationCheck, Task, lab_measurement

G = 9.81


def _small_angle(length: float, g: float, amplitude: float) -> float:
    return theory.small_angle_period(length, g)


def _thin_bar_inertia(bar_length: float, pivot_offset: float) -> float:
    """I_O / m of a thin bar about a pivot d from its centre: l^2/12 + d^2 (7.5)."""
    return bar_length**2 / 12 + pivot_offset**2


def _bar_period(bar_length: float, mass: float, pivot_offset: float, g: float) -> float:
    return theory.physical_period(
        mass * _thin_bar_inertia(bar_length, pivot_offset), mass, pivot_offset, g
    )


def _bar_center_of_percussion(bar_length: float, pivot_offset: float) -> float:
    return _thin_bar_inertia(bar_length, pivot_offset) / pivot_offset


PERIOD_POINTS = tuple(
    {"length": length, "g": g, "amplitude": amplitude}
    for length, g in ((1.0, G), (0.25, G), (3.0, 1.62))
    for amplitude in (0.01, 0.5, 1.2, 2.0, 2.6, 3.0)
)
BAR_POINTS = tuple(
    {"bar_length": length, "mass": mass, "pivot_offset": offset, "g": G}
    for length, mass, offset in ((1.0, 1.0, 0.5), (1.0, 2.0, 0.1), (0.6, 0.3, 0.2), (2.0, 5.0, 0.9))
)

EXERCISE = Exercise(
    name="pendulum",
    title="Pendulums: the large swing, the physical pendulum, the center of percussion",
    section="7.10",
    worksheet="pendulum.py",
    tasks=(
        Task(
            function="small_angle_period",
            arguments=("length", "g"),
            unit="s",
            description="period of small swings of a simple pendulum",
            reference=theory.small_angle_period,
            points=tuple({"length": p["length"], "g": p["g"]} for p in PERIOD_POINTS[::6]),
            tolerance=1e-9,
            reason="a closed form: only roundoff separates right answers",
            hypotheses=(
                Hypothesis(
                    "inverted",
                    lambda length, g: 2 * math.pi * math.sqrt(g / length),
                    "T = 2 pi sqrt(L/g): the square root looks upside down",
                ),
            ),
        ),
        Task(
            function="period",
            arguments=("length", "g", "amplitude"),
            unit="s",
            description="exact period at any amplitude: 4 sqrt(L/g) K(sin^2(theta0/2))",
            reference=theory.period,
            points=PERIOD_POINTS,
            tolerance=1e-7,
            reason="scipy's ellipk is exact to roundoff; 1e-7 admits a series to many terms "
            "or a careful quadrature",
            angles=("amplitude",),
            hypotheses=(
                Hypothesis(
                    "small-angle formula",
                    _small_angle,
                    "right at small amplitude, {worst} at {where}: is it the small-angle formula?",
                ),
                Hypothesis(
                    "modulus for parameter",
                    lambda length, g, amplitude: (
                        4 * math.sqrt(length / g) * special.ellipk(math.sin(amplitude / 2))
                    ),
                    "scipy's ellipk(m) takes the parameter m = k^2, not the modulus "
                    "k = sin(theta0/2)",
                ),
                Hypothesis(
                    "whole amplitude",
                    lambda length, g, amplitude: (
                        4 * math.sqrt(length / g) * special.ellipk(math.sin(amplitude) ** 2)
                    ),
                    "k = sin(theta0/2): half the amplitude, not the whole",
                ),
                Hypothesis(
                    "first correction only",
                    lambda length, g, amplitude: (
                        theory.small_angle_period(length, g) * (1 + amplitude**2 / 16)
                    ),
                    "right at small and moderate amplitude, {worst} at {where}: the "
                    "series 1 + theta0^2/16 needs its higher terms (or K itself)",
                ),
            ),
            simulation=SimulationCheck(
                measure=lab_measurement("simple_pendulum", "period"),
                points=(
                    {"length": 1.0, "g": G, "amplitude": 1.0},
                    {"length": 1.0, "g": G, "amplitude": 2.6},
                ),
                tolerance=2e-4,
                reason="the lab's period tolerance at 2.6 rad (about 1e-4) plus the task's",
            ),
        ),
        Task(
            function="bar_period",
            arguments=("bar_length", "mass", "pivot_offset", "g"),
            unit="s",
            description="small-swing period of a thin uniform bar pivoted d from its centre",
            reference=_bar_period,
            points=BAR_POINTS,
            tolerance=1e-9,
            reason="a closed form",
            hypotheses=(
                Hypothesis(
                    "inertia about the centre",
                    lambda bar_length, mass, pivot_offset, g: (
                        2 * math.pi * math.sqrt(bar_length**2 / 12 / (g * pivot_offset))
                    ),
                    "is the moment of inertia about the pivot? I_O = I_cm + m d^2 "
                    "(parallel axes, 7.5)",
                ),
                Hypothesis(
                    "end formula",
                    lambda bar_length, mass, pivot_offset, g: (
                        2 * math.pi * math.sqrt(bar_length**2 / 3 / (g * pivot_offset))
                    ),
                    "m l^2/3 is the inertia about the end only; here the pivot is d "
                    "from the centre: I_O = m l^2/12 + m d^2",
                ),
                Hypothesis(
                    "simple pendulum of length d",
                    lambda bar_length, mass, pivot_offset, g: (
                        2 * math.pi * math.sqrt(pivot_offset / g)
                    ),
                    "a bar is not a point mass at its centre: the equivalent length is "
                    "I_O/(m d), not d",
                ),
            ),
            simulation=SimulationCheck(
                measure=lab_measurement(
                    "physical_pendulum", "period", bar_width=0.001, amplitude=0.001
                ),
                points=({"bar_length": 1.0, "mass": 1.0, "pivot_offset": 0.5, "g": G},),
                tolerance=1e-5,
                reason="the lab's bar is 1 mm wide: its w^2/l^2 = 1e-6, the release at 1 mrad "
                "adds theta0^2/16 = 6e-8, RK4 about 1e-6",
            ),
        ),
        Task(
            function="center_of_percussion",
            arguments=("bar_length", "pivot_offset"),
            unit="m",
            description="distance from the pivot to the center of percussion",
            reference=_bar_center_of_percussion,
            points=tuple(
                {"bar_length": p["bar_length"], "pivot_offset": p["pivot_offset"]}
                for p in BAR_POINTS
            ),
            tolerance=1e-9,
            reason="a closed form",
            hypotheses=(
                Hypothesis(
                    "two thirds",
                    lambda bar_length, pivot_offset: 2 * bar_length / 3,
                    "2l/3 holds for a bar pivoted at its end; in general q = I_O/(m d)",
                ),
                Hypothesis(
                    "inertia about the centre",
                    lambda bar_length, pivot_offset: bar_length**2 / 12 / pivot_offset,
                    "q = I_O/(m d) with I_O about the pivot: I_cm + m d^2 (parallel axes)",
                ),
            ),
            simulation=SimulationCheck(
                measure=lab_measurement(
                    "center_of_percussion",
                    "center_of_percussion",
                    bar_width=0.001,
                    strike_distance=0.6,
                ),
                points=({"bar_length": 1.0, "pivot_offset": 0.5},),
                tolerance=1e-4,
                reason="the lab's blow lasts 2 ms, gravity adds about 4e-5 (its tolerance); "
                "a 1 mm bar adds 1e-6",
            ),
        ),
    ),
)
