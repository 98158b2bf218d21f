"""Exercise: the brachistochrone and the tautochrone (Housner & Hudson 9.13-9.14). Tasks,
references and the typical mistakes of the topic: the cycloid's full oscillation period
for the descent, sqrt(g/a) for sqrt(a/g), the chute as a free fall of its length or of
its height, a descent time that shrinks with a later start."""

from __future__ import annotations

import math

from analytic import brachistochrone as theory
from labs.exercises.task import Exercise, Hypothesis, SimulationCheck, Task, lab_measurement


def _late_start_measurement(point: dict) -> float:
    """The lab's tautochrone time at the task's start (the lab's ``late_start``)."""
    measure = lab_measurement("brachistochrone", "tautochrone_time")
    return measure({"a": point["a"], "g": point["g"], "late_start": point["start_fraction"]})


POINTS = tuple({"a": a, "g": g} for a, g in ((1.0, 9.81), (0.25, 9.81), (3.0, 1.62), (0.1, 24.8)))
LATE_POINTS = tuple({**p, "start_fraction": f} for p in POINTS for f in (0.0, 0.4, 0.9))

EXERCISE = Exercise(
    name="brachistochrone",
    title="Brachistochrone and tautochrone: descent along a cycloid, a chute",
    section="9.13-9.14",
    worksheet="brachistochrone.py",
    tasks=(
        Task(
            function="cycloid_time",
            arguments=("a", "g"),
            unit="s",
            description="descent from rest at the cusp to the bottom of the cycloid of "
            "rolling radius a (pi a across, 2 a down)",
            reference=theory.cycloid_time,
            points=POINTS,
            tolerance=1e-9,
            reason="a closed form: only roundoff separates right answers",
            hypotheses=(
                Hypothesis(
                    "the full period",
                    lambda a, g: 4 * math.pi * math.sqrt(a / g),
                    "4 pi sqrt(a/g) is a whole oscillation across the cycloid and back; "
                    "the descent to the bottom is a quarter of it, pi sqrt(a/g)",
                ),
                Hypothesis(
                    "inverted",
                    lambda a, g: math.pi * math.sqrt(g / a),
                    "sqrt(g/a) is a rate (1/s); the time is pi sqrt(a/g): a larger cycloid "
                    "takes longer",
                ),
                Hypothesis(
                    "free fall of the height",
                    lambda a, g: math.sqrt(4 * a / g),
                    "sqrt(2 (2a)/g) is a free fall of the height 2a; along the cycloid the "
                    "bead also travels pi a across: s'' = g (1 - s/(4a)) is simple harmonic, "
                    "a quarter period pi sqrt(a/g)",
                ),
            ),
            simulation=SimulationCheck(
                measure=lab_measurement("brachistochrone", "cycloid_time"),
                points=({"a": 1.0, "g": 9.81},),
                tolerance=5e-8,
                reason="the lab's tolerance (RK4's $(\\omega h)^4/120$ at 50 steps, x5, "
                "4.1e-8 with its floor) plus the task's",
            ),
        ),
        Task(
            function="chute_time",
            arguments=("a", "g"),
            unit="s",
            description="descent from rest along the straight chute from the cusp to the "
            "cycloid's bottom (pi a across, 2 a down)",
            reference=theory.chute_time,
            points=POINTS,
            tolerance=1e-9,
            reason="a closed form",
            hypotheses=(
                Hypothesis(
                    "free fall of the length",
                    lambda a, g: math.sqrt(2 * a * math.sqrt(math.pi**2 + 4) / g),
                    "along the chute only g sin(beta) = g 2a/l accelerates the bead: "
                    "l = (1/2) (g 2a/l) T^2",
                ),
                Hypothesis(
                    "free fall of the height",
                    lambda a, g: math.sqrt(4 * a / g),
                    "sqrt(2 (2a)/g) is a vertical drop; the chute is longer than the drop "
                    "and its slope slows the fall: T = sqrt(pi^2 + 4) sqrt(a/g)",
                ),
            ),
            simulation=SimulationCheck(
                measure=lab_measurement("brachistochrone", "chute_time"),
                points=({"a": 1.0, "g": 9.81},),
                tolerance=2e-9,
                reason="uniform acceleration: RK4 and the Hermite end crossing are exact, "
                "round-off is left (the lab's tolerance $8 \\epsilon$, x5, 9e-15), plus the task's",
            ),
        ),
        Task(
            function="tautochrone_time",
            arguments=("a", "g", "start_fraction"),
            unit="s",
            description="descent from rest to the bottom of the cycloid, started part way "
            "down (start_fraction of the arc from the cusp to the bottom)",
            reference=lambda a, g, start_fraction: theory.cycloid_time(a, g),
            points=LATE_POINTS,
            tolerance=1e-9,
            reason="a closed form",
            hypotheses=(
                Hypothesis(
                    "shorter from lower",
                    lambda a, g, start_fraction: (1 - start_fraction) * math.pi * math.sqrt(a / g),
                    "right from the cusp, {worst} at {where}: a later start is slower at "
                    "first but nearer; on the cycloid s'' = -(g/(4a)) (s - 4a) is simple "
                    "harmonic, and its quarter period does not depend on the amplitude",
                ),
                Hypothesis(
                    "square root of the distance",
                    lambda a, g, start_fraction: (
                        math.sqrt(1 - start_fraction) * math.pi * math.sqrt(a / g)
                    ),
                    "right from the cusp, {worst} at {where}: the descent time on a cycloid "
                    "is the same from every start (the tautochrone, 9.14)",
                ),
            ),
            simulation=SimulationCheck(
                measure=_late_start_measurement,
                points=(
                    {"a": 1.0, "g": 9.81, "start_fraction": 0.5},
                    {"a": 1.0, "g": 9.81, "start_fraction": 0.9},
                ),
                tolerance=5e-8,
                reason="the lab's tolerance (RK4's $(\\omega h)^4/120$ at 50 steps of the "
                "descent, x5, 4.1e-8 with its floor) plus the task's",
            ),
        ),
    ),
)
