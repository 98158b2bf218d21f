"""Exercise: rolling (Housner & Hudson 7.11, 7.15, 7.16)."""

from __future__ import annotations

import math

from analytic import rolling as theory
from labs.exercises.task import Exercise, Hypothesis, SimulationCheck, Task, lab_measurement

G = 9.81

EXERCISE = Exercise(
    name="rolling_disk",
    title="Rolling: the incline, the struck ball, the upright rolling disk",
    section="7.11, 7.16",
    worksheet="rolling_disk.py",
    tasks=(
        Task(
            function="incline_acceleration",
            arguments=("g", "alpha", "inertia_ratio"),
            unit="m/s^2",
            description="acceleration rolling without slip; k^2/r^2 given",
            reference=theory.incline_acceleration,
            points=tuple(
                {"g": G, "alpha": a, "inertia_ratio": k}
                for a in (0.1, 0.3, 0.8)
                for k in (0.4, 0.5, 1.0)
            ),
            tolerance=1e-12,
            reason="a closed form",
            angles=("alpha",),
            hypotheses=(
                Hypothesis(
                    "sliding",
                    lambda g, alpha, inertia_ratio: g * math.sin(alpha),
                    "that is a block sliding without friction: a rolling body also "
                    "spins up, a = g sin(alpha) / (1 + k^2/r^2)",
                ),
                Hypothesis(
                    "cosine",
                    lambda g, alpha, inertia_ratio: g * math.cos(alpha) / (1 + inertia_ratio),
                    "the component of gravity along the incline is g sin(alpha)",
                ),
            ),
            simulation=SimulationCheck(
                measure=lab_measurement("rolling_incline", "sphere_acceleration"),
                points=({"g": G, "alpha": 0.3, "inertia_ratio": 0.4},),
                tolerance=1.5e-3,
                reason="MuJoCo's soft contact rolls the sphere on r - x/2 (x its penetration) "
                "and lets it creep: 5e-4 below the rigid-contact value here",
            ),
        ),
        Task(
            function="roll_start_time",
            arguments=("v0", "mu", "g"),
            unit="s",
            description="when a solid ball launched sliding with no spin starts rolling",
            reference=lambda v0, mu, g: theory.roll_start_time(v0, mu, g),
            points=tuple({"v0": v, "mu": mu, "g": G} for v in (0.1, 2.0) for mu in (0.01, 0.3)),
            tolerance=1e-12,
            reason="a closed form",
            hypotheses=(
                Hypothesis(
                    "no spin-up",
                    lambda v0, mu, g: v0 / (mu * g),
                    "that is when it would stop if it never spun: friction also spins "
                    "the ball up, and rolling starts when v = w r",
                ),
            ),
            simulation=SimulationCheck(
                measure=lab_measurement("struck_ball", "roll_start_time"),
                points=({"v0": 0.1, "mu": 0.01, "g": G},),
                tolerance=2e-3,
                reason="the soft contact shifts the time by 7e-4 (the lab's textbook gap)",
            ),
        ),
        Task(
            function="rolling_speed",
            arguments=("v0",),
            unit="m/s",
            description="speed of that ball once it rolls",
            reference=lambda v0: theory.rolling_speed(v0),
            points=tuple({"v0": v} for v in (0.1, 1.0, 3.0)),
            tolerance=1e-12,
            reason="a closed form",
            hypotheses=(
                Hypothesis(
                    "energy kept",
                    lambda v0: v0 * math.sqrt(5 / 7),
                    "energy is not kept while it slides (friction does work); the "
                    "angular momentum about the contact line is: v = 5/7 v0",
                ),
            ),
            simulation=SimulationCheck(
                measure=lab_measurement("struck_ball", "rolling_speed"),
                points=({"v0": 0.1},),
                tolerance=1e-3,
                reason="the soft contact's rolling radius shifts it by 3e-4",
            ),
        ),
        Task(
            function="critical_spin",
            arguments=("radius", "g"),
            unit="rad/s",
            description="least spin at which a thin uniform disk rolls upright stably",
            reference=lambda radius, g: math.sqrt(g / (3 * radius)),
            points=tuple({"radius": a, "g": G} for a in (0.05, 0.1, 0.3)),
            tolerance=1e-12,
            reason="a closed form",
            hypotheses=(
                Hypothesis(
                    "no factor 3",
                    lambda radius, g: math.sqrt(g / radius),
                    "w^2 > m g a A / (C (C + m a^2)); for a thin disk A = m a^2/4, "
                    "C = m a^2/2, which gives g/(3a)",
                ),
            ),
            simulation=SimulationCheck(
                measure=lab_measurement("rolling_disk_stability", "critical_spin"),
                points=({"radius": 0.1, "g": G},),
                tolerance=2e-3,
                reason="the lab measures the threshold where the fitted lambda^2 of the "
                "simulated wobble changes sign, refined to a bracket of 8.6e-3 rad/s: it "
                "reads 5.71939 rad/s, 1.75e-4 above sqrt(g/3a) (the rounded rim and the "
                "soft contact); its tolerance is 2.0e-3",
            ),
        ),
    ),
)
