"""Exercise: tops and gyroscopes (Housner & Hudson 7.13). Tasks, references, mistakes."""

from __future__ import annotations

import math

from analytic import top as theory
from labs.exercises.task import Exercise, Hypothesis, SimulationCheck, Task, lab_measurement

G = 9.81


def _rates(
    inertia_transverse_cm: float,
    inertia_axial: float,
    mass: float,
    g: float,
    arm: float,
    tilt: float,
    spin: float,
) -> tuple[float, float]:
    inertia_pivot = theory.pivot_inertia(inertia_transverse_cm, mass, arm)
    return theory.steady_precession_rates(inertia_pivot, inertia_axial, mass, g, arm, tilt, spin)


def _rates_about_cm(
    inertia_transverse_cm: float,
    inertia_axial: float,
    mass: float,
    g: float,
    arm: float,
    tilt: float,
    spin: float,
) -> tuple[float, float]:
    return theory.steady_precession_rates(
        inertia_transverse_cm, inertia_axial, mass, g, arm, tilt, spin
    )


def _gyroscopic_pair(
    inertia_transverse_cm: float,
    inertia_axial: float,
    mass: float,
    g: float,
    arm: float,
    tilt: float,
    spin: float,
) -> tuple[float, float]:
    inertia_pivot = theory.pivot_inertia(inertia_transverse_cm, mass, arm)
    return (
        mass * g * arm / (inertia_axial * spin),
        inertia_axial * spin / (inertia_pivot * math.cos(tilt)),
    )


def _swapped(**point: float) -> tuple[float, float]:
    slow, fast = _rates(**point)
    return fast, slow


def _threshold(
    inertia_transverse_cm: float, inertia_axial: float, mass: float, g: float, arm: float
) -> float:
    inertia_pivot = theory.pivot_inertia(inertia_transverse_cm, mass, arm)
    return theory.sleeping_threshold_spin(inertia_pivot, inertia_axial, mass, g, arm)


TOP_POINTS = tuple(
    {
        "inertia_transverse_cm": i1,
        "inertia_axial": i3,
        "mass": m,
        "g": G,
        "arm": arm,
        "tilt": tilt,
        "spin": spin,
    }
    for i1, i3, m, arm in ((0.0025, 0.005, 1.0, 0.1), (0.001, 0.0015, 0.5, 0.05))
    for tilt, spin in ((0.5235987755982988, 100.0), (1.0, 60.0), (0.2, 70.0))
)

EXERCISE = Exercise(
    name="tops",
    title="Tops and gyroscopes: steady precession, the sleeping top, the gyroscope",
    section="7.13",
    worksheet="tops.py",
    tasks=(
        Task(
            function="steady_precession_rates",
            arguments=(
                "inertia_transverse_cm",
                "inertia_axial",
                "mass",
                "g",
                "arm",
                "tilt",
                "spin",
            ),
            unit="rad/s",
            outputs=2,
            description="both steady-precession rates (slow, fast) of a heavy top",
            reference=_rates,
            points=TOP_POINTS,
            tolerance=1e-8,
            reason="the roots of a quadratic: 1e-8 admits the cancelling form of the slow root",
            angles=("tilt",),
            hypotheses=(
                Hypothesis(
                    "inertia about the centre of mass",
                    _rates_about_cm,
                    "the top turns about its point: I1 about the pivot is "
                    "I1_cm + m l^2 (parallel axes)",
                ),
                Hypothesis(
                    "gyroscopic approximation",
                    _gyroscopic_pair,
                    "the gyroscopic approximation m g l/(I3 w3) (and I3 w3/(I1 cos)) "
                    "is the fast-top limit; solve the quadratic "
                    "I1 cos(theta) W^2 - I3 w3 W + m g l = 0 itself",
                ),
                Hypothesis("order", _swapped, "return (slow, fast): the slow root first"),
            ),
            simulation=SimulationCheck(
                measure=lab_measurement("heavy_top_steady", "precession_rate", root=0.0),
                points=(TOP_POINTS[0],),
                tolerance=1e-4,
                reason="the lab's slow precession agrees with the root to its tolerance "
                "(about 2e-5 at the defaults)",
            ),
        ),
        Task(
            function="sleeping_threshold_spin",
            arguments=("inertia_transverse_cm", "inertia_axial", "mass", "g", "arm"),
            unit="rad/s",
            description="least spin at which the upright (sleeping) top is stable",
            reference=_threshold,
            points=tuple(
                {k: p[k] for k in ("inertia_transverse_cm", "inertia_axial", "mass", "g", "arm")}
                for p in TOP_POINTS[::3]
            ),
            tolerance=1e-9,
            reason="a closed form",
            hypotheses=(
                Hypothesis(
                    "inertia about the centre of mass",
                    lambda inertia_transverse_cm, inertia_axial, mass, g, arm: (
                        theory.sleeping_threshold_spin(
                            inertia_transverse_cm, inertia_axial, mass, g, arm
                        )
                    ),
                    "(I3 w3)^2 > 4 I1 m g l with I1 about the pivot: I1_cm + m l^2",
                ),
            ),
            simulation=SimulationCheck(
                measure=lab_measurement("sleeping_top", "threshold_spin"),
                points=(
                    {
                        "inertia_transverse_cm": 0.0025,
                        "inertia_axial": 0.005,
                        "mass": 1.0,
                        "g": G,
                        "arm": 0.1,
                    },
                ),
                tolerance=1e-2,
                reason="the lab finds the threshold from a batched sweep over spin; its "
                "resolution is about 0.5 %",
            ),
        ),
        Task(
            function="gyroscopic_precession",
            arguments=("inertia_axial", "mass", "g", "arm", "spin"),
            unit="rad/s",
            description="precession rate of a fast gyroscope, torque over spin momentum",
            reference=theory.gyroscopic_precession,
            points=tuple(
                {"inertia_axial": i3, "mass": m, "g": G, "arm": arm, "spin": spin}
                for i3, m, arm, spin in (
                    (0.005, 1.0, 0.1, 100.0),
                    (0.000625, 0.5, 0.1, 200.0),
                    (0.02, 3.0, 0.25, 35.0),
                )
            ),
            tolerance=1e-9,
            reason="a closed form",
            hypotheses=(
                Hypothesis(
                    "inverted",
                    lambda inertia_axial, mass, g, arm, spin: (
                        inertia_axial * spin / (mass * g * arm)
                    ),
                    "W = torque / H = m g l / (I3 w3): it looks upside down",
                ),
            ),
        ),
    ),
)
