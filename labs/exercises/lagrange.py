"""Exercise: Lagrange's equations (Housner & Hudson 9.1-9.5). The bead on a spinning hoop (its
equilibrium and small oscillations on either side of the critical rate) and the coupled
pendulums (normal modes and the beat), with the typical mistakes of the topic."""

from __future__ import annotations

import math

from analytic import lagrange as theory
from labs.exercises.task import (
    TASK_SHARE,
    Exercise,
    Hypothesis,
    LabMeasurement,
    Point,
    SimulationCheck,
    Task,
)

G = 9.81


def _hoop_equilibrium(radius: float, g: float, spin: float) -> float:
    """The stable equilibrium: the bottom below w_c = sqrt(g/R), cos theta0 = g/(w^2 R)
    above it (9.3)  [rad]."""
    if spin**2 * radius <= g:
        return 0.0
    return theory.hoop_off_axis_angle(radius, g, spin)


def _hoop_frequency(radius: float, g: float, spin: float) -> float:
    """Small oscillations about the stable equilibrium: sqrt(g/R - w^2) below w_c,
    w sin(theta0) above (9.3)  [rad/s]."""
    if spin**2 * radius < g:
        return theory.hoop_bottom_frequency(radius, g, spin)
    return theory.hoop_off_axis_frequency(radius, g, spin)


def _modes(
    length: float, mass: float, g: float, spring_stiffness: float, spring_height: float
) -> tuple[float, float]:
    return theory.coupled_mode_frequencies(mass, length, g, spring_stiffness, spring_height)


def _beat(
    length: float, mass: float, g: float, spring_stiffness: float, spring_height: float
) -> float:
    return theory.beat_period(*_modes(length, mass, g, spring_stiffness, spring_height))


def _hoop_lab(point: Point) -> dict:
    """The task's spin (rad/s) as the lab's spin ratio w / sqrt(g/R), the fast case above
    the critical rate or the slow case below it."""
    ratio = point["spin"] / math.sqrt(point["g"] / point["radius"])
    case = {"spin_ratio": ratio} if ratio > 1 else {"slow_spin_ratio": ratio}
    return {"radius": point["radius"], "g": point["g"], **case}


def _hoop_measure(above: str, below: str) -> LabMeasurement:
    """The spinning hoop's quantity ``above`` the critical rate or ``below`` it (by the
    task's spin), with the lab's own tolerance there."""

    def quantity(point: Point) -> str:
        return above if "spin_ratio" in _hoop_lab(point) else below

    return LabMeasurement("spinning_hoop", quantity, _hoop_lab)


HOOP_POINTS = tuple(
    {"radius": radius, "g": G, "spin": ratio * math.sqrt(G / radius)}
    for radius in (0.2, 1.5)
    for ratio in (0.3, 0.8, 1.2, 1.5, 3.0)
)
COUPLED_POINTS = tuple(
    {"length": length, "mass": mass, "g": G, "spring_stiffness": k, "spring_height": a}
    for length, mass, k, a in (
        (1.0, 1.0, 2.0, 0.5),
        (1.0, 1.0, 2.0, 1.0),
        (0.5, 0.2, 0.4, 0.25),
        (2.0, 3.0, 50.0, 1.5),
    )
)

EXERCISE = Exercise(
    name="lagrange",
    title="Lagrange's equations: the spinning hoop, coupled pendulums and their beats",
    section="9.1-9.5",
    worksheet="lagrange.py",
    tasks=(
        Task(
            function="hoop_equilibrium",
            arguments=("radius", "g", "spin"),
            unit="rad",
            description="angle from the bottom of the bead's stable equilibrium",
            reference=_hoop_equilibrium,
            points=HOOP_POINTS,
            tolerance=1e-9,
            reason="a closed form",
            hypotheses=(
                Hypothesis(
                    "sine for cosine",
                    lambda radius, g, spin: (
                        math.asin(g / (spin**2 * radius)) if spin**2 * radius > g else 0.0
                    ),
                    "the equilibrium balances g sin(theta) against w^2 R sin(theta) "
                    "cos(theta): cos(theta0) = g/(w^2 R), not sin",
                ),
                Hypothesis(
                    "inverted ratio",
                    lambda radius, g, spin: (
                        math.acos(spin**2 * radius / g) if spin**2 * radius < g else 0.0
                    ),
                    "cos(theta0) = g/(w^2 R): a faster spin carries the bead further up",
                ),
            ),
            failure_hint="cos(theta0) = g/(w^2 R) has a solution only above the critical "
            "rate w_c = sqrt(g/R); below it (g/(w^2 R) > 1) the bead rests at the bottom, "
            "theta = 0",
            simulation=SimulationCheck(
                measure=_hoop_measure("equilibrium_angle", "equilibrium_angle"),
                points=({"radius": 0.2, "g": G, "spin": 1.5 * math.sqrt(G / 0.2)},),
                tolerance=TASK_SHARE,
                lab_tolerance=True,
                reason="the lab's own tolerance on $\\theta_0$ at the point (absolute, over "
                "the angle: the root of MuJoCo's $\\ddot\\theta(\\theta)$ and round-off), "
                "plus the task's; measured 2e-16 at 1e-9 (the lab's share is far under the task's)",
            ),
        ),
        Task(
            function="hoop_frequency",
            arguments=("radius", "g", "spin"),
            unit="rad/s",
            description="angular frequency of small oscillations about the stable equilibrium",
            reference=_hoop_frequency,
            points=HOOP_POINTS,
            tolerance=1e-9,
            reason="a closed form",
            hypotheses=(
                Hypothesis(
                    "no spin",
                    lambda radius, g, spin: math.sqrt(g / radius),
                    "that is the hoop at rest: the spin's centrifugal term softens the "
                    "bottom, Omega^2 = g/R - w^2",
                ),
                Hypothesis(
                    "centrifugal sign",
                    lambda radius, g, spin: (
                        math.sqrt(g / radius + spin**2)
                        if spin**2 * radius < g
                        else spin * math.sin(math.acos(g / (spin**2 * radius)))
                    ),
                    "the centrifugal term pushes the bead away from the axis: it lowers "
                    "the bottom's frequency, Omega^2 = g/R - w^2",
                ),
                Hypothesis(
                    "the bottom's formula above critical",
                    lambda radius, g, spin: math.sqrt(abs(g / radius - spin**2)),
                    "above the critical rate the bottom is unstable (that is its growth rate "
                    "sqrt(w^2 - g/R)); the bead oscillates about theta0 with Omega = w sin(theta0)",
                ),
            ),
            failure_hint="a square root of a negative number? Above the critical rate the "
            "bottom is unstable: linearize about cos(theta0) = g/(w^2 R) instead, Omega = "
            "w sin(theta0)",
            simulation=SimulationCheck(
                measure=_hoop_measure("off_axis_frequency", "bottom_frequency"),
                points=(
                    {"radius": 0.2, "g": G, "spin": 1.5 * math.sqrt(G / 0.2)},
                    {"radius": 0.2, "g": G, "spin": 0.5 * math.sqrt(G / 0.2)},
                ),
                tolerance=TASK_SHARE,
                lab_tolerance=True,
                reason="the lab's own tolerance on the frequency at each point, at the step "
                "it takes there (RK4's $(\\Omega h)^4/120$ per period, x5, and the crossing "
                "interpolation), plus the task's; measured 1.0e-6 at 5.0e-6 off axis, 1.7e-7 at "
                "8.6e-7 at the bottom",
            ),
        ),
        Task(
            function="mode_frequencies",
            arguments=("length", "mass", "g", "spring_stiffness", "spring_height"),
            unit="rad/s",
            description="the two principal (normal-mode) frequencies, (in phase, in opposition)",
            reference=_modes,
            points=COUPLED_POINTS,
            tolerance=1e-9,
            reason="a closed form",
            outputs=2,
            hypotheses=(
                Hypothesis(
                    "spring at the bob",
                    lambda length, mass, g, spring_stiffness, spring_height: (
                        math.sqrt(g / length),
                        math.sqrt(g / length + 2 * spring_stiffness / mass),
                    ),
                    "the spring is a distance a below the pivot, not at the bob: its "
                    "stretch is a theta and its moment k a^2 theta, so w2^2 = g/L + "
                    "2 k a^2/(m L^2)",
                ),
                Hypothesis(
                    "one spring end",
                    lambda length, mass, g, spring_stiffness, spring_height: (
                        math.sqrt(g / length),
                        math.sqrt(
                            g / length + spring_stiffness * spring_height**2 / (mass * length**2)
                        ),
                    ),
                    "in opposition both ends of the spring move: it stretches by "
                    "2 a theta, so w2^2 = g/L + 2 k a^2/(m L^2)",
                ),
                Hypothesis(
                    "in hertz",
                    lambda length, mass, g, spring_stiffness, spring_height: tuple(
                        w / (2 * math.pi)
                        for w in _modes(length, mass, g, spring_stiffness, spring_height)
                    ),
                    "those are frequencies in Hz; the task asks for angular frequencies in "
                    "rad/s (omega = 2 pi f)",
                ),
            ),
        ),
        Task(
            function="beat_period",
            arguments=("length", "mass", "g", "spring_stiffness", "spring_height"),
            unit="s",
            description="time for the energy to pass to the other pendulum and back",
            reference=_beat,
            points=COUPLED_POINTS,
            tolerance=1e-9,
            reason="a closed form",
            hypotheses=(
                Hypothesis(
                    "to the other pendulum only",
                    lambda length, mass, g, spring_stiffness, spring_height: (
                        _beat(length, mass, g, spring_stiffness, spring_height) / 2
                    ),
                    "that is the time for the energy to reach the other pendulum; the beat "
                    "period brings it back: T_b = 2 pi/(w2 - w1)",
                ),
                Hypothesis(
                    "sum of frequencies",
                    lambda length, mass, g, spring_stiffness, spring_height: (
                        2 * math.pi / sum(_modes(length, mass, g, spring_stiffness, spring_height))
                    ),
                    "the beat comes from the difference of the mode frequencies, "
                    "T_b = 2 pi/(w2 - w1); their mean sets the fast swing",
                ),
                Hypothesis(
                    "without the 2",
                    lambda length, mass, g, spring_stiffness, spring_height: (
                        2
                        * math.pi
                        / (
                            math.sqrt(
                                g / length
                                + spring_stiffness * spring_height**2 / (mass * length**2)
                            )
                            - math.sqrt(g / length)
                        )
                    ),
                    "check w2: in opposition the spring stretches by 2 a theta, "
                    "w2^2 = g/L + 2 k a^2/(m L^2)",
                ),
            ),
            simulation=SimulationCheck(
                measure=LabMeasurement("coupled_pendulums", "beat_period", dict),
                points=(dict(COUPLED_POINTS[0]),),
                tolerance=TASK_SHARE,
                lab_tolerance=True,
                reason="the lab's own tolerance on the beat period at the point, at the step "
                "it takes there (RK4 on the two mode frequencies, x5, amplified by "
                "$\\omega/(\\omega_2 - \\omega_1)$ in their difference), plus the task's; "
                "measured 4.6e-6 at 2.5e-5",
            ),
        ),
    ),
)
