"""Exercise: the Kepler orbit (Housner & Hudson 4.3). Tasks, references and the typical
mistakes of the topic: the launch radius for the semi-major axis, G M written again as G mu,
the 2 pi of the third law, a (1 + e) swapped with a (1 - e)."""

from __future__ import annotations

import math

from analytic import kepler as theory
from labs.exercises.task import Exercise, Hypothesis, SimulationCheck, Task, lab_measurement

#: the gravitational constant, m^3/(kg s^2): the mistake of multiplying mu = G M by it again
G = 6.674e-11
TWO_PI = 2 * math.pi
#: the lab's defaults: mu = 1 m^3/s^2, a = 1 m, e = 0.5, released at the perihelion
LAB_ORBIT = {"semi_major_axis": 1.0, "eccentricity": 0.5}
LAB_LAUNCH = {"mu": 1.0, "radius": 0.5, "speed": theory.perihelion_speed(1.0, 1.0, 0.5)}

PERIOD_POINTS = (
    {"mu": 1.0, "semi_major_axis": 1.0},
    {"mu": 4.0, "semi_major_axis": 2.5},
    {"mu": 0.3, "semi_major_axis": 7.0},
    {"mu": 3.986e14, "semi_major_axis": 6.778e6},  # a low Earth orbit, 92 minutes
    {"mu": 1.327e20, "semi_major_axis": 1.496e11},  # the Earth about the Sun, 365.2 days
)
# launched perpendicular to the radius: at the perihelion, at the aphelion, on a circle
LAUNCH_POINTS = (
    LAB_LAUNCH,
    {"mu": 1.0, "radius": 1.0, "speed": 1.0},
    {"mu": 1.0, "radius": 2.0, "speed": 0.5},
    {"mu": 4.0, "radius": 1.5, "speed": 2.0},
    {"mu": 3.986e14, "radius": 6.778e6, "speed": 8200.0},
    {"mu": 1.327e20, "radius": 1.471e11, "speed": 30290.0},
)
APSIS_POINTS = tuple(
    {"semi_major_axis": a, "eccentricity": e}
    for a, e in ((1.0, 0.5), (1.0, 0.0), (2.5, 0.2), (0.4, 0.9), (1.496e11, 0.0167))
)


def _semi_major_axis(mu: float, radius: float, speed: float) -> float:
    """a from the energy v^2/2 - mu/r = -mu/(2 a) (analytic.kepler.energy, 4.3)."""
    return mu / (2 * mu / radius - speed**2)


def _launch_period(mu: float, radius: float, speed: float) -> float:
    return theory.period(mu, _semi_major_axis(mu, radius, speed))


EXERCISE = Exercise(
    name="kepler",
    title="Kepler orbits: the period from the semi-major axis, perihelion and aphelion",
    section="4.3",
    worksheet="kepler.py",
    tasks=(
        Task(
            function="period",
            arguments=("mu", "semi_major_axis"),
            unit="s",
            description="orbital period about a centre of attraction mu = G M",
            reference=lambda mu, semi_major_axis: theory.period(mu, semi_major_axis),
            points=PERIOD_POINTS,
            tolerance=1e-9,
            reason="a closed form: only roundoff separates right answers",
            hypotheses=(
                Hypothesis(
                    "2 pi missing",
                    lambda mu, semi_major_axis: math.sqrt(semi_major_axis**3 / mu),
                    "sqrt(a^3/mu) is the time for one radian of a circular orbit (1/n, n the "
                    "mean motion); a whole orbit is 2 pi of them: T = 2 pi sqrt(a^3/mu)",
                ),
                Hypothesis(
                    "G mu",
                    lambda mu, semi_major_axis: TWO_PI * math.sqrt(semi_major_axis**3 / (G * mu)),
                    "mu is already G M (m^3/s^2): multiplying it by G again counts the "
                    "gravitational constant twice",
                ),
                Hypothesis(
                    "a squared",
                    lambda mu, semi_major_axis: TWO_PI * math.sqrt(semi_major_axis**2 / mu),
                    "Kepler's third law: T^2 = 4 pi^2 a^3/mu, the cube of the semi-major axis "
                    "(check the units: sqrt(m^3/(m^3/s^2)) = s)",
                ),
            ),
            simulation=SimulationCheck(
                measure=lab_measurement("kepler", "period", eccentricity=0.5),
                points=({"mu": 1.0, "semi_major_axis": 1.0},),
                tolerance=1.5e-6,
                reason="the lab's tolerance on the period at e = 0.5 over 3 orbits (1.46e-6: "
                "RK4's measured $C(e) \\, N (h/\\tau_p)^4$, x3) plus the task's; measured "
                "3.4e-7",
            ),
        ),
        Task(
            function="orbit_period",
            arguments=("mu", "radius", "speed"),
            unit="s",
            description="period of an orbit launched at distance r with speed v "
            "perpendicular to the radius",
            reference=_launch_period,
            points=LAUNCH_POINTS,
            tolerance=1e-9,
            reason="a closed form (energy, then the third law); every launch is bound",
            hypotheses=(
                Hypothesis(
                    "the launch radius",
                    lambda mu, radius, speed: TWO_PI * math.sqrt(radius**3 / mu),
                    "right on a circle only: the third law needs the semi-major axis, not the "
                    "radius at the start; the energy gives it: v^2/2 - mu/r = -mu/(2 a)",
                ),
                Hypothesis(
                    "2 pi missing",
                    lambda mu, radius, speed: _launch_period(mu, radius, speed) / TWO_PI,
                    "a whole orbit is 2 pi radians: T = 2 pi sqrt(a^3/mu)",
                ),
                Hypothesis(
                    "G mu",
                    lambda mu, radius, speed: (
                        _launch_period(mu, radius, speed) / math.sqrt(G)
                        if 2 * mu / radius > speed**2
                        else math.nan
                    ),
                    "mu is already G M (m^3/s^2): multiplying it by G again counts the "
                    "gravitational constant twice",
                ),
            ),
            failure_hint="a square root of a negative number? The energy per unit mass is "
            "E = v^2/2 - mu/r (negative on a bound orbit) and a = -mu/(2 E) is positive",
            simulation=SimulationCheck(
                measure=lab_measurement("kepler", "period", **LAB_ORBIT),
                points=(LAB_LAUNCH,),
                tolerance=1.5e-6,
                reason="the lab launches at its perihelion 0.5 m with the vis-viva speed "
                "$\\sqrt 3$ m/s; its tolerance on the period (1.46e-6: RK4's measured "
                "$C(e) \\, N (h/\\tau_p)^4$, x3) plus the task's; measured 3.4e-7",
            ),
        ),
        Task(
            function="perihelion",
            arguments=("semi_major_axis", "eccentricity"),
            unit="m",
            description="nearest distance from the centre of attraction",
            reference=lambda semi_major_axis, eccentricity: theory.perihelion(
                semi_major_axis, eccentricity
            ),
            points=APSIS_POINTS,
            tolerance=1e-9,
            reason="a closed form",
            hypotheses=(
                Hypothesis(
                    "swapped",
                    lambda semi_major_axis, eccentricity: semi_major_axis * (1 + eccentricity),
                    "that is the aphelion, the farthest point: the perihelion is the nearer, "
                    "a (1 - e)",
                ),
                Hypothesis(
                    "semi-minor axis",
                    lambda semi_major_axis, eccentricity: (
                        semi_major_axis * math.sqrt(1 - eccentricity**2)
                    ),
                    "that is the semi-minor axis b = a sqrt(1 - e^2); the centre of "
                    "attraction is at a focus, a e from the centre: r_p = a - a e",
                ),
            ),
            simulation=SimulationCheck(
                measure=lab_measurement("kepler", "perihelion", mu=1.0),
                points=(LAB_ORBIT,),
                tolerance=4.8e-8,
                reason="the lab's tolerance on the perihelion at e = 0.5 (4.7e-8: RK4's "
                "measured $C(e) \\, N (h/\\tau_p)^4$, x3) plus the task's; measured 2.6e-9",
            ),
        ),
        Task(
            function="aphelion",
            arguments=("semi_major_axis", "eccentricity"),
            unit="m",
            description="farthest distance from the centre of attraction",
            reference=lambda semi_major_axis, eccentricity: theory.aphelion(
                semi_major_axis, eccentricity
            ),
            points=APSIS_POINTS,
            tolerance=1e-9,
            reason="a closed form",
            hypotheses=(
                Hypothesis(
                    "swapped",
                    lambda semi_major_axis, eccentricity: semi_major_axis * (1 - eccentricity),
                    "that is the perihelion, the nearest point: the aphelion is the farther, "
                    "a (1 + e)",
                ),
                Hypothesis(
                    "the major axis",
                    lambda semi_major_axis, eccentricity: 2 * semi_major_axis,
                    "2 a is the sum r_p + r_a of the two distances; the aphelion alone is "
                    "a (1 + e)",
                ),
            ),
            simulation=SimulationCheck(
                measure=lab_measurement("kepler", "aphelion", mu=1.0),
                points=(LAB_ORBIT,),
                tolerance=7.4e-7,
                reason="the lab's tolerance on the aphelion at e = 0.5 (7.3e-7: RK4's "
                "measured $C(e) (h/\\tau_p)^4$, x3) plus the task's; measured 2.0e-7",
            ),
        ),
    ),
)
