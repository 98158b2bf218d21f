"""Exercise: vibration of one degree of freedom (Housner & Hudson 5.4-5.9). Tasks, references
and the typical mistakes of the topic: omega against f, the 2 pi, the damping ratio against
the damping constant, the small-damping decrement, r^2 against r in the transmissibility."""

from __future__ import annotations

import math
from collections.abc import Callable

from analytic import vibration as theory
from labs.exercises.task import (
    TASK_SHARE,
    Exercise,
    Hypothesis,
    LabMeasurement,
    Point,
    SimulationCheck,
    Task,
)

TWO_PI = 2 * math.pi
#: the lab's default spring: natural period 1 s at 1 kg
K_LAB = 4 * math.pi**2


def _damped(stiffness: float, mass: float, damping_constant: float) -> float:
    zeta = damping_constant / theory.damping_coefficient(1.0, stiffness, mass)
    return theory.damped_frequency(theory.natural_frequency(stiffness, mass), zeta)


def _measure(system: str, quantity: str, convert: Callable[[Point], dict]) -> LabMeasurement:
    """A simulation measure of ``quantity`` of the lab ``system`` at the lab parameters
    ``convert(point)`` (the task's arguments in the lab's own terms), with the lab's own
    tolerance there: the checks below add the task's share, :data:`TASK_SHARE`, to it."""
    return LabMeasurement(system, quantity, convert)


def _as_ratio(point: Point) -> dict:
    """A damping constant c as the lab's damping ratio zeta = c / (2 sqrt(k m)) (5.5)."""
    c_critical = 2 * math.sqrt(point["stiffness"] * point["mass"])
    return {
        "stiffness": point["stiffness"],
        "mass": point["mass"],
        "damping_ratio": point["damping_constant"] / c_critical,
    }


FREQUENCY_POINTS = tuple(
    {"stiffness": k, "mass": m} for k, m in ((K_LAB, 1.0), (200.0, 0.5), (3.0, 12.0), (5e3, 2.0))
)
# the damping constants span light to heavy damping: zeta from 0.005 to 0.6
DAMPED_POINTS = tuple(
    {"stiffness": k, "mass": m, "damping_constant": c}
    for k, m, c in (
        (K_LAB, 1.0, 0.2 * math.pi),
        (200.0, 0.5, 0.1),
        (200.0, 0.5, 8.0),
        (3.0, 12.0, 4.0),
        (5e3, 2.0, 120.0),
    )
)
DECREMENT_POINTS = tuple({"damping_ratio": z} for z in (0.005, 0.02, 0.05, 0.1, 0.3, 0.6, 0.9))
RESPONSE_POINTS = tuple(
    {"frequency_ratio": r, "damping_ratio": z}
    for r in (0.3, 0.9, 1.0, 1.2, 1.5, 2.0, 3.5)
    for z in (0.02, 0.1, 0.4)
)

EXERCISE = Exercise(
    name="vibration",
    title="Vibration: natural and damped frequency, log decrement, resonance, isolation",
    section="5.4-5.9",
    worksheet="vibration.py",
    tasks=(
        Task(
            function="natural_frequency",
            arguments=("stiffness", "mass"),
            unit="rad/s",
            description="undamped natural angular frequency of a mass on a spring",
            reference=theory.natural_frequency,
            points=FREQUENCY_POINTS,
            tolerance=1e-9,
            reason="a closed form: only roundoff separates right answers",
            hypotheses=(
                Hypothesis(
                    "in hertz",
                    lambda stiffness, mass: math.sqrt(stiffness / mass) / TWO_PI,
                    "that is the frequency f in Hz (cycles per second); the task asks for "
                    "the angular frequency omega_n = 2 pi f = sqrt(k/m) in rad/s",
                ),
                Hypothesis(
                    "the period",
                    lambda stiffness, mass: TWO_PI * math.sqrt(mass / stiffness),
                    "that is the period T = 2 pi sqrt(m/k); the frequency is omega_n = "
                    "sqrt(k/m) = 2 pi / T",
                ),
                Hypothesis(
                    "inverted",
                    lambda stiffness, mass: math.sqrt(mass / stiffness),
                    "omega_n = sqrt(k/m): a stiffer spring vibrates faster, a heavier mass slower",
                ),
                Hypothesis(
                    "no square root",
                    lambda stiffness, mass: stiffness / mass,
                    "k/m is omega_n squared: m x'' + k x = 0 gives omega_n^2 = k/m",
                ),
            ),
            simulation=SimulationCheck(
                measure=_measure(
                    "free_vibration",
                    "natural_frequency",
                    lambda p: {**p, "damping_ratio": 0.05},
                ),
                points=({"stiffness": K_LAB, "mass": 1.0},),
                tolerance=TASK_SHARE,
                lab_tolerance=True,
                reason="the lab's own tolerance on $\\omega_n$ at the point, at the step it takes "
                "there (RK4's $(\\omega h)^4/120$ per period and the crossing interpolation), "
                "plus the task's",
            ),
        ),
        Task(
            function="damped_frequency",
            arguments=("stiffness", "mass", "damping_constant"),
            unit="rad/s",
            description="damped natural angular frequency with a dashpot of constant c",
            reference=_damped,
            points=DAMPED_POINTS,
            tolerance=1e-9,
            reason="a closed form",
            hypotheses=(
                Hypothesis(
                    "constant for ratio",
                    lambda stiffness, mass, damping_constant: (
                        math.sqrt(stiffness / mass) * math.sqrt(1 - damping_constant**2)
                        if damping_constant < 1
                        else math.nan
                    ),
                    "c is the damping constant in N s/m, not the damping ratio: zeta = "
                    "c / c_c with c_c = 2 sqrt(k m)",
                ),
                Hypothesis(
                    "critical damping without the 2",
                    lambda stiffness, mass, damping_constant: (
                        math.sqrt(stiffness / mass)
                        * math.sqrt(max(0.0, 1 - damping_constant**2 / (stiffness * mass)))
                    ),
                    "the critical damping is c_c = 2 sqrt(k m), so zeta = c / (2 sqrt(k m))",
                ),
                Hypothesis(
                    "undamped",
                    lambda stiffness, mass, damping_constant: math.sqrt(stiffness / mass),
                    "that is omega_n; damping slows the vibration: omega_d = omega_n "
                    "sqrt(1 - zeta^2)",
                ),
                Hypothesis(
                    "no square on zeta",
                    lambda stiffness, mass, damping_constant: (
                        math.sqrt(stiffness / mass)
                        * math.sqrt(1 - damping_constant / (2 * math.sqrt(stiffness * mass)))
                    ),
                    "omega_d = omega_n sqrt(1 - zeta^2): the damping ratio is squared",
                ),
            ),
            failure_hint="a square root of a negative number? c is the damping constant in "
            "N s/m, not the damping ratio: zeta = c / c_c, c_c = 2 sqrt(k m), and every "
            "dashpot here is under-critical (zeta < 1)",
            simulation=SimulationCheck(
                measure=_measure("free_vibration", "damped_frequency", _as_ratio),
                points=({"stiffness": K_LAB, "mass": 1.0, "damping_constant": 0.2 * math.pi},),
                tolerance=TASK_SHARE,
                lab_tolerance=True,
                reason="the lab's own tolerance on $\\omega_d$ at $\\zeta = 0.05$, at the step "
                "it takes there (RK4's effective $\\omega_d$ and the crossing interpolation), "
                "plus the task's",
            ),
        ),
        Task(
            function="log_decrement",
            arguments=("damping_ratio",),
            unit="1",
            description="logarithmic decrement ln(x_n / x_n+1) of successive maxima",
            reference=theory.log_decrement,
            points=DECREMENT_POINTS,
            tolerance=1e-9,
            reason="a closed form",
            hypotheses=(
                Hypothesis(
                    "small damping",
                    lambda damping_ratio: TWO_PI * damping_ratio,
                    "right at light damping, {worst} at {where}: 2 pi zeta is the "
                    "light-damping form of delta = 2 pi zeta / sqrt(1 - zeta^2)",
                ),
                Hypothesis(
                    "ratio of maxima",
                    lambda damping_ratio: math.exp(theory.log_decrement(damping_ratio)),
                    "that is the ratio of successive maxima x_n / x_n+1; the decrement is "
                    "its natural logarithm",
                ),
                Hypothesis(
                    "half a period",
                    lambda damping_ratio: theory.log_decrement(damping_ratio) / 2,
                    "successive maxima on the same side are a whole damped period T_d "
                    "apart: delta = zeta omega_n T_d",
                ),
            ),
            simulation=SimulationCheck(
                measure=_measure(
                    "free_vibration",
                    "log_decrement",
                    lambda p: {"damping_ratio": p["damping_ratio"]},
                ),
                points=({"damping_ratio": 0.05},),
                tolerance=TASK_SHARE,
                lab_tolerance=True,
                reason="the lab's own absolute tolerance on $\\delta$ at the point, over "
                "$\\delta$ (RK4's effective damping ratio), plus the task's",
            ),
        ),
        Task(
            function="amplitude_ratio",
            arguments=("frequency_ratio", "damping_ratio"),
            unit="1",
            description="steady amplitude X k / F0 under a force F0 sin(Omega t)",
            reference=theory.amplitude_ratio,
            points=RESPONSE_POINTS,
            tolerance=1e-9,
            reason="a closed form",
            hypotheses=(
                Hypothesis(
                    "undamped",
                    lambda frequency_ratio, damping_ratio: (
                        1 / abs(1 - frequency_ratio**2) if frequency_ratio != 1 else math.inf
                    ),
                    "the undamped ratio 1/|1 - r^2| is infinite at resonance: the damping "
                    "term (2 zeta r)^2 limits it to 1/(2 zeta) at r = 1",
                ),
                Hypothesis(
                    "zeta r without the 2",
                    lambda frequency_ratio, damping_ratio: (
                        1
                        / math.sqrt(
                            (1 - frequency_ratio**2) ** 2 + (damping_ratio * frequency_ratio) ** 2
                        )
                    ),
                    "the damping term is (2 zeta r)^2: c Omega / k = 2 zeta r",
                ),
                Hypothesis(
                    "r for r squared",
                    lambda frequency_ratio, damping_ratio: (
                        1
                        / math.sqrt(
                            (1 - frequency_ratio) ** 2 + (2 * damping_ratio * frequency_ratio) ** 2
                        )
                    ),
                    "the stiffness and inertia terms are k - m Omega^2, i.e. (1 - r^2), "
                    "not (1 - r)",
                ),
            ),
            failure_hint="a division by zero at r = 1? Without damping the amplitude is "
            "infinite at resonance; the damping term (2 zeta r)^2 keeps it at 1/(2 zeta)",
            simulation=SimulationCheck(
                measure=_measure(
                    "forced_vibration",
                    "amplitude_ratio",
                    lambda p: {
                        "frequency_ratio": p["frequency_ratio"],
                        "damping_ratio": p["damping_ratio"],
                    },
                ),
                points=(
                    {"frequency_ratio": 1.0, "damping_ratio": 0.1},
                    {"frequency_ratio": 2.0, "damping_ratio": 0.1},
                ),
                tolerance=TASK_SHARE,
                lab_tolerance=True,
                reason="the lab's own tolerance at the point, at the step it takes there: it "
                "holds the force over each step at its midpoint value, so the ratio is low by "
                "$(\\Omega h)^2/24$, plus the task's",
            ),
        ),
        Task(
            function="transmissibility",
            arguments=("frequency_ratio", "damping_ratio"),
            unit="1",
            description="motion of the mass over that of the base shaking it, X / Y",
            reference=theory.transmissibility,
            points=RESPONSE_POINTS,
            tolerance=1e-9,
            reason="a closed form",
            hypotheses=(
                Hypothesis(
                    "the force's ratio",
                    lambda frequency_ratio, damping_ratio: theory.amplitude_ratio(
                        frequency_ratio, damping_ratio
                    ),
                    "that is the amplification of an applied force; a moving base acts "
                    "through the dashpot as well as the spring: T = sqrt(1 + (2 zeta r)^2) "
                    "X k / F0",
                ),
                Hypothesis(
                    "r for r squared",
                    lambda frequency_ratio, damping_ratio: (
                        math.sqrt(1 + (2 * damping_ratio * frequency_ratio) ** 2)
                        / math.sqrt(
                            (1 - frequency_ratio) ** 2 + (2 * damping_ratio * frequency_ratio) ** 2
                        )
                    ),
                    "the denominator is (1 - r^2)^2 + (2 zeta r)^2: r squared inside the "
                    "first bracket (T = 1 at r = sqrt 2 for every zeta)",
                ),
                Hypothesis(
                    "squared damping term",
                    lambda frequency_ratio, damping_ratio: (
                        math.sqrt(1 + 2 * damping_ratio * frequency_ratio**2)
                        * theory.amplitude_ratio(frequency_ratio, damping_ratio)
                    ),
                    "the numerator is sqrt(1 + (2 zeta r)^2): the whole 2 zeta r is squared, "
                    "not r alone",
                ),
            ),
            simulation=SimulationCheck(
                measure=_measure(
                    "vibration_isolation",
                    "transmissibility",
                    lambda p: {
                        "frequency_ratio": p["frequency_ratio"],
                        "damping_ratio": p["damping_ratio"],
                    },
                ),
                points=({"frequency_ratio": 2.0, "damping_ratio": 0.1},),
                tolerance=TASK_SHARE,
                lab_tolerance=True,
                reason="the lab's own tolerance at $r = 2$, at the step it takes there (X and Y "
                "are fitted from the same run, so the hold's factor cancels), plus the task's",
            ),
        ),
    ),
)
