"""Exercise: impacts (Housner & Hudson 4.4), with MuJoCo's soft contact beside the book."""

from __future__ import annotations

from analytic import impact as theory
from labs.exercises.task import Exercise, Hypothesis, SimulationCheck, Task, lab_measurement


def _final(
    mass1: float, mass2: float, velocity1: float, velocity2: float, restitution: float
) -> tuple[float, float]:
    return theory.central_impact(mass1, mass2, velocity1, velocity2, restitution)


def _elastic(
    mass1: float, mass2: float, velocity1: float, velocity2: float, restitution: float
) -> tuple[float, float]:
    return theory.central_impact(mass1, mass2, velocity1, velocity2, 1.0)


def _plastic(
    mass1: float, mass2: float, velocity1: float, velocity2: float, restitution: float
) -> tuple[float, float]:
    return theory.central_impact(mass1, mass2, velocity1, velocity2, 0.0)


def _swapped(**point: float) -> tuple[float, float]:
    first, second = _final(**point)
    return second, first


IMPACT_POINTS = tuple(
    {"mass1": m1, "mass2": m2, "velocity1": v1, "velocity2": v2, "restitution": e}
    for m1, m2, v1, v2 in ((1.0, 3.0, 2.0, -0.5), (2.0, 0.5, 1.0, 0.0), (1.0, 1.0, 3.0, 1.0))
    for e in (0.3, 0.7, 0.95)
)

EXERCISE = Exercise(
    name="impacts",
    title="Impacts: restitution of a soft contact, central impact, bounce heights",
    section="4.4",
    worksheet="impacts.py",
    tasks=(
        Task(
            function="mujoco_restitution",
            arguments=("zeta",),
            unit="1",
            description="coefficient of restitution of MuJoCo's contact at damping ratio zeta",
            reference=theory.restitution_of_damping,
            points=tuple({"zeta": z} for z in (0.05, 0.1, 0.3, 0.5, 0.8, 0.99, 1.5, 3.0)),
            tolerance=1e-8,
            reason="a closed form (or a careful integration of the contact)",
            hypotheses=(
                Hypothesis(
                    "textbook spring-dashpot",
                    lambda zeta: (
                        theory.textbook_spring_dashpot_restitution(zeta) if zeta < 1 else 0.0
                    ),
                    "exp(-zeta pi / sqrt(1 - zeta^2)) assumes the contact lasts until "
                    "the spring is back at zero length, which needs it to pull at the "
                    "end; MuJoCo's contact cannot pull: it ends when the force is zero",
                ),
            ),
        ),
        Task(
            function="final_velocities",
            arguments=("mass1", "mass2", "velocity1", "velocity2", "restitution"),
            unit="m/s",
            outputs=2,
            description="velocities after a direct central impact (1 moving toward 2)",
            reference=_final,
            points=IMPACT_POINTS,
            tolerance=1e-9,
            reason="a closed form",
            hypotheses=(
                Hypothesis(
                    "perfectly elastic",
                    _elastic,
                    "this is the elastic answer: the separating speed is e times the "
                    "approaching speed, not equal to it",
                ),
                Hypothesis(
                    "perfectly plastic", _plastic, "both bodies move off together: that is e = 0"
                ),
                Hypothesis("order", _swapped, "return (velocity1 after, velocity2 after)"),
            ),
            simulation=SimulationCheck(
                measure=lab_measurement("two_spheres", "velocity1_final"),
                points=(
                    {
                        "mass1": 1.0,
                        "mass2": 3.0,
                        "velocity1": 2.0,
                        "velocity2": -0.5,
                        "restitution": 0.7,
                    },
                ),
                tolerance=1e-5,
                reason="the lab asks MuJoCo's contact for e through its closed form and meets "
                "it to about 1e-7",
            ),
        ),
        Task(
            function="bounce_height",
            arguments=("drop_height", "restitution", "bounce"),
            unit="m",
            description="apex height after the n-th bounce of a ball dropped from h0",
            reference=lambda drop_height, restitution, bounce: (
                drop_height * restitution ** (2 * bounce)
            ),
            points=tuple(
                {"drop_height": h, "restitution": e, "bounce": n}
                for h, e, n in ((1.0, 0.7, 1), (1.0, 0.7, 3), (0.2, 0.9, 5), (2.0, 0.5, 2))
            ),
            tolerance=1e-12,
            reason="a closed form",
            hypotheses=(
                Hypothesis(
                    "e to the n",
                    lambda drop_height, restitution, bounce: drop_height * restitution**bounce,
                    "e scales the speed; the height goes as the speed squared: h_n = e^(2n) h0",
                ),
            ),
        ),
    ),
)
