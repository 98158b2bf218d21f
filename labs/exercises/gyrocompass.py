"""Exercise: the gyrocompass (Housner & Hudson 7.14, scaled models 1.8)."""

from __future__ import annotations

import math

from analytic import gyrocompass as theory
from labs.exercises.task import Exercise, Hypothesis, Task

POINTS = tuple(
    {"spin_momentum": h, "azimuth_inertia": inertia, "earth_rate": rate, "latitude": lat}
    for h, inertia, rate in ((0.5, 0.01, 0.2), (3.0, 0.02, 7.2921159e-5))
    for lat in (0.0, 0.7853981633974483, 1.2)
)
PENDULOUS_POINTS = tuple(
    {"spin_momentum": h, "pendulous_moment": ml, "g": 9.81, "earth_rate": rate, "latitude": lat}
    for h, ml, rate in ((0.6, 0.1, 0.2), (50.0, 2.0, 7.2921159e-5))
    for lat in (0.0, 0.7853981633974483, 1.3962634015954636)
)

EXERCISE = Exercise(
    name="gyrocompass",
    title="The gyrocompass: north-seeking period, the pendulous compass, latitude",
    section="7.14",
    worksheet="gyrocompass.py",
    notes="Graded against the closed forms only: the lab's simulated periods carry the "
    "order Omega/s corrections that the book's formulas leave out (the lab shows them).",
    tasks=(
        Task(
            function="horizontal_period",
            arguments=("spin_momentum", "azimuth_inertia", "earth_rate", "latitude"),
            unit="s",
            description="period of the north-seeking swing of a gyro held horizontal",
            reference=theory.horizontal_period_gyroscopic,
            points=POINTS,
            tolerance=1e-9,
            reason="a closed form",
            angles=("latitude",),
            hypotheses=(
                Hypothesis(
                    "sine of latitude",
                    lambda spin_momentum, azimuth_inertia, earth_rate, latitude: (
                        2
                        * math.pi
                        * math.sqrt(
                            azimuth_inertia / (spin_momentum * earth_rate * math.sin(latitude))
                        )
                        if latitude
                        else math.inf
                    ),
                    "the compass feels the Earth's rate about the local north, the "
                    "horizontal component Omega cos(latitude), not Omega sin(latitude)",
                ),
                Hypothesis(
                    "no latitude",
                    lambda spin_momentum, azimuth_inertia, earth_rate, latitude: (
                        2 * math.pi * math.sqrt(azimuth_inertia / (spin_momentum * earth_rate))
                    ),
                    "right on the equator only: the Earth's rate about the local "
                    "north is Omega cos(latitude)",
                ),
            ),
        ),
        Task(
            function="pendulous_period",
            arguments=("spin_momentum", "pendulous_moment", "g", "earth_rate", "latitude"),
            unit="s",
            description="period of the pendulous (gravity-controlled) gyrocompass",
            reference=theory.pendulous_period_gyroscopic,
            points=PENDULOUS_POINTS,
            tolerance=1e-9,
            reason="a closed form",
            angles=("latitude",),
            hypotheses=(
                Hypothesis(
                    "inverted",
                    lambda spin_momentum, pendulous_moment, g, earth_rate, latitude: (
                        2
                        * math.pi
                        * math.sqrt(
                            pendulous_moment * g * earth_rate * math.cos(latitude) / spin_momentum
                        )
                    ),
                    "T = 2 pi sqrt(H / (m g l Omega cos(latitude))): a larger spin "
                    "momentum makes the compass slower, not faster",
                ),
                Hypothesis(
                    "sine of latitude",
                    lambda spin_momentum, pendulous_moment, g, earth_rate, latitude: (
                        2
                        * math.pi
                        * math.sqrt(
                            spin_momentum / (pendulous_moment * g * earth_rate * math.sin(latitude))
                        )
                        if latitude
                        else math.inf
                    ),
                    "the horizontal component of the Earth's rate is Omega cos(latitude)",
                ),
            ),
        ),
    ),
)
