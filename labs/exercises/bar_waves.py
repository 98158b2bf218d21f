"""Exercise: longitudinal waves in an elastic bar (Housner & Hudson 8.1-8.3). Tasks,
references and the typical mistakes of the topic: E/rho without the square root, the
clamped-free bar's odd quarter waves taken for a fixed-fixed bar's half waves, hertz for
rad/s, the contact time of one transit (L/c) for the round trip."""

from __future__ import annotations

import math

from analytic import bar_waves as theory
from labs.exercises.task import Exercise, Hypothesis, Point, SimulationCheck, Task


def _clamped_free(youngs_modulus: float, density: float, length: float, mode: float) -> float:
    speed = theory.wave_speed(youngs_modulus, density)
    return float(theory.clamped_free_continuum_frequencies(speed, length, int(mode))[-1])


def _contact_time(youngs_modulus: float, density: float, length: float) -> float:
    return theory.continuum_contact_time(length, theory.wave_speed(youngs_modulus, density))


def _measure(system: str, quantity, convert) -> callable:  # noqa: ANN001
    """The lab ``system``'s simulated ``quantity`` (a name, or a function of the point
    giving it) at the lab parameters ``convert(point)``."""

    def measure(point: Point) -> float:
        from labs.catalog import registry
        from labs.engine import compare

        name = quantity(point) if callable(quantity) else quantity
        result = compare.run(registry().get(system), convert(point))
        return next(q.simulated for q in result.quantities if q.name == name)

    return measure


MATERIALS = ((2.0e11, 7800.0), (7.0e10, 2700.0), (1.2e10, 600.0), (3.0e6, 1100.0))
SPEED_POINTS = tuple({"youngs_modulus": e, "density": r} for e, r in MATERIALS)
FREQUENCY_POINTS = tuple(
    {"youngs_modulus": e, "density": r, "length": length, "mode": n}
    for (e, r), length in zip(MATERIALS, (1.0, 2.5, 0.3, 4.0), strict=True)
    for n in (1.0, 2.0, 3.0)
)
CONTACT_POINTS = tuple(
    {"youngs_modulus": e, "density": r, "length": length}
    for (e, r), length in zip(MATERIALS, (1.0, 2.5, 0.3, 4.0), strict=True)
)
STEEL = {"youngs_modulus": 2.0e11, "density": 7800.0}

EXERCISE = Exercise(
    name="bar_waves",
    title="Waves in an elastic bar: wave speed, natural frequencies, contact time",
    section="8.1-8.3",
    worksheet="bar_waves.py",
    tasks=(
        Task(
            function="wave_speed",
            arguments=("youngs_modulus", "density"),
            unit="m/s",
            description="speed of longitudinal waves in a bar",
            reference=theory.wave_speed,
            points=SPEED_POINTS,
            tolerance=1e-9,
            reason="a closed form: only roundoff separates right answers",
            hypotheses=(
                Hypothesis(
                    "no square root",
                    lambda youngs_modulus, density: youngs_modulus / density,
                    "E/rho is c squared (m^2/s^2): the wave equation is u_tt = (E/rho) u_xx",
                ),
                Hypothesis(
                    "inverted",
                    lambda youngs_modulus, density: math.sqrt(density / youngs_modulus),
                    "that is 1/c (s/m): a stiffer bar carries waves faster, c = sqrt(E/rho)",
                ),
            ),
            simulation=SimulationCheck(
                measure=_measure("bar_waves", "wave_speed", lambda p: dict(p)),
                points=(STEEL,),
                tolerance=1.1e-2,
                reason="the lumped bar's pulse runs slow by $\\Delta x^2/(8\\sigma^2)$ "
                "(5e-3 at 100 lumps, $\\sigma = 0.05 L$; the lab's tolerance twice that), "
                "plus the task's; measured 5.1e-3",
            ),
        ),
        Task(
            function="natural_frequency",
            arguments=("youngs_modulus", "density", "length", "mode"),
            unit="rad/s",
            description="angular frequency of mode n (1, 2, 3, ...) of a bar clamped at one "
            "end and free at the other",
            reference=_clamped_free,
            points=FREQUENCY_POINTS,
            tolerance=1e-9,
            reason="a closed form",
            hypotheses=(
                Hypothesis(
                    "fixed-fixed",
                    lambda youngs_modulus, density, length, mode: (
                        mode * math.pi * math.sqrt(youngs_modulus / density) / length
                    ),
                    "n pi c/L are the half waves of a bar with both ends alike (fixed-fixed or "
                    "free-free); clamped at one end and free at the other the bar holds odd "
                    "quarter waves: (2n - 1) pi c/(2L)",
                ),
                Hypothesis(
                    "every quarter wave",
                    lambda youngs_modulus, density, length, mode: (
                        mode * math.pi * math.sqrt(youngs_modulus / density) / (2 * length)
                    ),
                    "right for the fundamental, wrong above it: a clamped-free bar has only "
                    "odd quarter waves, 1, 3, 5 ... times pi c/(2L)",
                ),
                Hypothesis(
                    "in hertz",
                    lambda youngs_modulus, density, length, mode: (
                        (2 * mode - 1) * math.sqrt(youngs_modulus / density) / (4 * length)
                    ),
                    "that is the frequency f in Hz; the task asks for omega = 2 pi f in rad/s",
                ),
            ),
            simulation=SimulationCheck(
                measure=_measure(
                    "bar_waves",
                    lambda p: "omega_1_continuum" if p["mode"] == 1 else "omega_3_continuum",
                    lambda p: {k: v for k, v in p.items() if k != "mode"},
                ),
                points=(
                    {**STEEL, "length": 1.0, "mode": 1.0},
                    {**STEEL, "length": 1.0, "mode": 3.0},
                ),
                tolerance=3e-4,
                reason="the lumped bar's frequencies sit below the continuum's by "
                "$1 - \\sin\\phi/\\phi < \\phi^2/6$, $\\phi = (2n - 1)\\pi/(4N)$: 1.0e-5 "
                "(n = 1) and 2.6e-4 (n = 3) at N = 100, plus the task's",
            ),
        ),
        Task(
            function="contact_time",
            arguments=("youngs_modulus", "density", "length"),
            unit="s",
            description="contact time of a free bar striking a rigid wall end-on",
            reference=_contact_time,
            points=CONTACT_POINTS,
            tolerance=1e-9,
            reason="a closed form",
            hypotheses=(
                Hypothesis(
                    "one transit",
                    lambda youngs_modulus, density, length: (
                        length / math.sqrt(youngs_modulus / density)
                    ),
                    "L/c is when the compression wave reaches the free end; the bar still "
                    "presses on the wall until the relief wave has come back: 2L/c",
                ),
                Hypothesis(
                    "speed for slowness",
                    lambda youngs_modulus, density, length: (
                        2 * length * math.sqrt(youngs_modulus / density)
                    ),
                    "2 L c is not a time (m^2/s): the contact lasts 2L/c",
                ),
            ),
            simulation=SimulationCheck(
                measure=_measure("bar_impact", "contact_time", lambda p: {**p, "lumps": 100}),
                points=({**STEEL, "length": 1.0},),
                tolerance=1.5e-2,
                reason="the lumped bar on its wall spring ($\\kappa = 1$) stays 1.34 % longer "
                "than 2L/c at 100 lumps (the wall's compliance and the dispersed front: the "
                "lab's exact modal solution), plus the task's",
            ),
        ),
    ),
)
