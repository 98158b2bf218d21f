"""Exercise: a charged particle in a uniform magnetic field, alone and crossed with an
electric field (Housner & Hudson 4.9-4.11). Tasks, references and the typical mistakes of the
topic: q B/m inverted, the 2 pi of the period, the whole speed for its component across B,
E B for E/B."""

from __future__ import annotations

import math

from analytic import charged_particle as theory
from labs.exercises.task import (
    TASK_SHARE,
    Exercise,
    Hypothesis,
    LabMeasurement,
    SimulationCheck,
    Task,
    lab_measurement,
)

TWO_PI = 2 * math.pi
#: the lab's defaults: q = 1 C, m = 1 kg, B = 1 T, v0 = 1 m/s along x, E = 0.4 V/m along y
LAB = {"charge": 1.0, "mass": 1.0, "field": 1.0}

# charges and masses from a scaled unit particle to a proton (1.6e-19 C, 1.67e-27 kg) and an
# electron (9.1e-31 kg); fields from 0.01 T to 3 T; the velocity at angles to B from 0.2 rad
# to square (pi/2: the lab's launch)
RADIUS_POINTS = tuple(
    {"charge": q, "mass": m, "field": b, "speed": v, "angle_to_field": a}
    for q, m, b, v, a in (
        (1.0, 1.0, 1.0, 1.0, math.pi / 2),
        (2.0, 0.5, 0.3, 4.0, 1.0),
        (0.05, 3.0, 2.0, 0.7, 0.2),
        (1.602e-19, 1.673e-27, 1.5, 1e6, 1.2),
        (1.602e-19, 9.109e-31, 0.01, 3e6, 2.5),
    )
)
PERIOD_POINTS = tuple(
    {"charge": q, "mass": m, "field": b}
    for q, m, b in (
        (1.0, 1.0, 1.0),
        (2.0, 0.5, 0.3),
        (0.05, 3.0, 2.0),
        (1.602e-19, 1.673e-27, 1.5),
        (1.602e-19, 9.109e-31, 0.01),
    )
)
DRIFT_POINTS = tuple(
    {"electric": e, "field": b} for e, b in ((0.4, 1.0), (3.0, 0.5), (1e4, 0.2), (0.02, 2.5))
)


def _radius(charge: float, mass: float, field: float, speed: float, angle_to_field: float) -> float:
    """m v sin(angle)/(q B): the gyration radius of analytic.charged_particle at the velocity
    component across B (the component along B is not turned, 4.10)."""
    return theory.gyration_radius(charge, mass, field, speed * math.sin(angle_to_field))


EXERCISE = Exercise(
    name="charged_particle",
    title="Charged particles: the cyclotron radius and period, the E x B drift",
    section="4.9-4.11",
    worksheet="charged_particle.py",
    tasks=(
        Task(
            function="cyclotron_radius",
            arguments=("charge", "mass", "field", "speed", "angle_to_field"),
            unit="m",
            description="radius of the circle (the helix's, seen along B) of a particle "
            "whose velocity makes an angle with the magnetic field",
            reference=_radius,
            points=RADIUS_POINTS,
            tolerance=1e-9,
            reason="a closed form: only roundoff separates right answers",
            angles=("angle_to_field",),
            hypotheses=(
                Hypothesis(
                    "the whole speed",
                    lambda charge, mass, field, speed, angle_to_field: (
                        mass * speed / (charge * field)
                    ),
                    "right for a velocity square to B only: v x B turns just the component "
                    "across the field, v sin(angle); the component along B carries the "
                    "particle along the helix's axis untouched",
                ),
                Hypothesis(
                    "the component along B",
                    lambda charge, mass, field, speed, angle_to_field: (
                        mass * speed * math.cos(angle_to_field) / (charge * field)
                    ),
                    "v cos(angle) is the component along B, which the field does not turn; "
                    "the circle is made by the component across it, v sin(angle)",
                ),
                Hypothesis(
                    "q B/m inverted",
                    lambda charge, mass, field, speed, angle_to_field: (
                        speed * math.sin(angle_to_field) * charge * field / mass
                    ),
                    "r = v/omega with omega = q B/m: the radius is m v/(q B), larger for a "
                    "heavier or faster particle, smaller in a stronger field",
                ),
            ),
            simulation=SimulationCheck(
                measure=LabMeasurement(
                    "charged_particle",
                    "radius",
                    lambda p: {
                        "charge": p["charge"],
                        "mass": p["mass"],
                        "field": p["field"],
                        "speed": p["speed"],
                        "electric": 0.0,
                    },
                ),
                points=({**LAB, "speed": 1.0, "angle_to_field": math.pi / 2},),
                tolerance=TASK_SHARE,
                lab_tolerance=True,
                reason="the lab launches square to B; its own tolerance on the radius at the "
                "point, at the step it takes there (RK4's $(\\omega h)^6/144$ shrinkage "
                "over half a turn's steps, x5), plus the task's; measured 1.4e-7 at 6.9e-7",
            ),
        ),
        Task(
            function="cyclotron_period",
            arguments=("charge", "mass", "field"),
            unit="s",
            description="time of one turn about the magnetic field",
            reference=theory.cyclotron_period,
            points=PERIOD_POINTS,
            tolerance=1e-9,
            reason="a closed form",
            hypotheses=(
                Hypothesis(
                    "2 pi missing",
                    lambda charge, mass, field: mass / (charge * field),
                    "m/(q B) is 1/omega, the time to turn one radian; a whole turn is 2 pi "
                    "radians: T = 2 pi m/(q B)",
                ),
                Hypothesis(
                    "q B/m inverted",
                    lambda charge, mass, field: TWO_PI * charge * field / mass,
                    "the cyclotron rate is omega = q B/m and the period 2 pi/omega = "
                    "2 pi m/(q B): a heavier particle turns more slowly",
                ),
                Hypothesis(
                    "the rate",
                    lambda charge, mass, field: charge * field / mass,
                    "that is the cyclotron rate omega = q B/m in rad/s; the period is "
                    "T = 2 pi/omega",
                ),
            ),
            simulation=SimulationCheck(
                measure=LabMeasurement("charged_particle", "period", dict),
                points=(LAB,),
                tolerance=TASK_SHARE,
                lab_tolerance=True,
                reason="the lab's own tolerance on the period at the point, at the step it "
                "takes there (RK4's rate off by $(\\omega h)^4/120$, x5), plus the task's; "
                "measured 1.0e-6 at 5.0e-6",
            ),
        ),
        Task(
            function="drift_speed",
            arguments=("electric", "field"),
            unit="m/s",
            description="speed of the guiding centre's drift in crossed E and B",
            reference=theory.drift_speed,
            points=DRIFT_POINTS,
            tolerance=1e-9,
            reason="a closed form",
            hypotheses=(
                Hypothesis(
                    "E B",
                    lambda electric, field: electric * field,
                    "the drift is where the two forces balance, q E = q u B: u = E/B "
                    "(V/m over T is m/s; E B is not a speed)",
                ),
                Hypothesis(
                    "B/E",
                    lambda electric, field: field / electric,
                    "q E = q u B gives u = E/B: a stronger electric field drifts faster",
                ),
            ),
            simulation=SimulationCheck(
                measure=lab_measurement("charged_particle", "drift_speed", **LAB),
                points=({"electric": 0.4, "field": 1.0},),
                tolerance=1.0e-9,
                reason="the drift is a fixed point of RK4: the lab's absolute tolerance "
                "1.4e-14 m/s (roundoff, $\\epsilon \\sqrt{N} \\max(v_0, E/B)$ x10) is 3.4e-14 "
                "of 0.4 m/s, plus the task's 1e-9; measured 3.2e-15",
            ),
        ),
    ),
)
