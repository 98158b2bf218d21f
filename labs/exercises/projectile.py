"""Exercise: the projectile, drag-free and with linear drag (Housner & Hudson 4.2, the
resisting medium of 4.1). Tasks, references and the typical mistakes of the topic: degrees for
radians, sin(alpha) for sin(2 alpha), drag acting along -z alone instead of along -v, and
m/c for c/m in the drag's rate."""

from __future__ import annotations

import math

from analytic import projectile as theory
from labs.exercises.task import Exercise, Hypothesis, SimulationCheck, Task, lab_measurement

#: the lab's defaults: v0 = 20 m/s at 45 degrees, c = 0.5 N s/m on 1 kg, g = 9.81 m/s^2
LAB = {"speed": 20.0, "angle": math.pi / 4, "g": 9.81}
LAB_DRAG = {"drag": 0.5, "mass": 1.0}
#: the lab's default time of flight with drag (2.41 s), at which its range is x
LAB_FLIGHT = theory.flight_time(LAB["speed"], LAB["angle"], LAB["g"], **LAB_DRAG)

FREE_POINTS = tuple(
    {"speed": v, "angle": a, "g": g}
    for v, a, g in (
        (20.0, math.pi / 4, 9.81),
        (20.0, 0.3, 9.81),
        (7.5, 1.2, 9.81),
        (55.0, 0.9, 1.62),
        (3.0, 0.05, 24.8),
        (90.0, 1.5, 9.81),
    )
)
# drag rates k = c/m from 0.02 to 4 1/s, k v_z0/g from 0.01 to 16 (light drag to a drop)
DRAG_POINTS = tuple(
    {"speed": v, "angle": a, "g": g, "drag": c, "mass": m}
    for v, a, g, c, m in (
        (20.0, math.pi / 4, 9.81, 0.5, 1.0),
        (20.0, 0.3, 9.81, 0.2, 10.0),
        (40.0, 1.2, 9.81, 2.0, 0.5),
        (12.0, 0.9, 1.62, 0.05, 0.3),
        (60.0, 0.6, 9.81, 5.0, 4.0),
    )
)
DISTANCE_POINTS = tuple(
    {"speed": v, "angle": a, "drag": c, "mass": m, "time": t}
    for v, a, c, m, t in (
        (20.0, math.pi / 4, 0.5, 1.0, LAB_FLIGHT),
        (20.0, 0.3, 0.2, 10.0, 1.0),
        (40.0, 1.2, 2.0, 0.5, 3.0),
        (12.0, 0.9, 0.05, 0.3, 8.0),
        (60.0, 0.6, 5.0, 4.0, 0.4),
    )
)


def _distance(speed: float, angle: float, drag: float, mass: float, time: float) -> float:
    """x(t) = (v0 cos(alpha) m/c)(1 - e^(-c t/m)) from the analytic module's position."""
    x, _ = theory.position(speed, angle, 9.81, drag, mass, [time])  # x does not depend on g
    return float(x[0])


def _free_apex_with_rate(rate_of: str):  # noqa: ANN202 - a hypothesis factory
    def apex(speed: float, angle: float, g: float, drag: float, mass: float) -> float:
        rate = mass / drag if rate_of == "m/c" else drag / mass
        vz = speed * math.sin(angle)
        return vz / rate - g / rate**2 * math.log1p(rate * vz / g)

    return apex


_FREE_SIMULATION_REASON = (
    "without drag RK4 is exact on the parabola (a quadratic in t): the lab's tolerance is its "
    "roundoff floor 1e-10, plus the task's 1e-9; measured 2.2e-16"
)

EXERCISE = Exercise(
    name="projectile",
    title="The projectile: range, height and flight time, without and with linear drag",
    section="4.2",
    worksheet="projectile.py",
    tasks=(
        Task(
            function="range_free",
            arguments=("speed", "angle", "g"),
            unit="m",
            description="drag-free range on level ground",
            reference=theory.range_free,
            points=FREE_POINTS,
            tolerance=1e-9,
            reason="a closed form: only roundoff separates right answers",
            angles=("angle",),
            hypotheses=(
                Hypothesis(
                    "sin of the angle",
                    lambda speed, angle, g: speed**2 * math.sin(angle) / g,
                    "R = v0 cos(alpha) T with T = 2 v0 sin(alpha)/g: 2 sin(alpha) cos(alpha) "
                    "= sin(2 alpha), so R = v0^2 sin(2 alpha)/g (largest at 45 degrees)",
                ),
                Hypothesis(
                    "half the flight",
                    lambda speed, angle, g: speed**2 * math.sin(angle) * math.cos(angle) / g,
                    "that is the distance to the apex: the flight lasts T = 2 v0 sin(alpha)/g, "
                    "twice the time to the top",
                ),
            ),
            simulation=SimulationCheck(
                measure=lab_measurement("projectile", "range", drag=0.0),
                points=(LAB,),
                tolerance=1.1e-9,
                reason=_FREE_SIMULATION_REASON,
            ),
        ),
        Task(
            function="flight_time_free",
            arguments=("speed", "angle", "g"),
            unit="s",
            description="drag-free time from the launch to the landing on level ground",
            reference=theory.flight_time_free,
            points=FREE_POINTS,
            tolerance=1e-9,
            reason="a closed form",
            angles=("angle",),
            hypotheses=(
                Hypothesis(
                    "to the apex",
                    lambda speed, angle, g: speed * math.sin(angle) / g,
                    "that is the time to the apex, where v_z = 0; the fall back down takes as "
                    "long: T = 2 v0 sin(alpha)/g",
                ),
                Hypothesis(
                    "cos for sin",
                    lambda speed, angle, g: 2 * speed * math.cos(angle) / g,
                    "gravity acts on the vertical velocity v0 sin(alpha) (alpha above the "
                    "horizontal), not on v0 cos(alpha)",
                ),
            ),
            simulation=SimulationCheck(
                measure=lab_measurement("projectile", "time_of_flight", drag=0.0),
                points=(LAB,),
                tolerance=1.1e-9,
                reason=_FREE_SIMULATION_REASON,
            ),
        ),
        Task(
            function="apex_free",
            arguments=("speed", "angle", "g"),
            unit="m",
            description="drag-free greatest height",
            reference=theory.apex_free,
            points=FREE_POINTS,
            tolerance=1e-9,
            reason="a closed form",
            angles=("angle",),
            hypotheses=(
                Hypothesis(
                    "sine not squared",
                    lambda speed, angle, g: speed**2 * math.sin(angle) / (2 * g),
                    "H = v_z0^2/(2 g) with v_z0 = v0 sin(alpha): the sine is squared",
                ),
                Hypothesis(
                    "the whole speed",
                    lambda speed, angle, g: speed**2 / (2 * g),
                    "only the vertical velocity v0 sin(alpha) is spent climbing; the "
                    "horizontal v0 cos(alpha) is kept: H = (v0 sin(alpha))^2/(2 g)",
                ),
            ),
            simulation=SimulationCheck(
                measure=lab_measurement("projectile", "apex_height", drag=0.0),
                points=(LAB,),
                tolerance=1.1e-9,
                reason=_FREE_SIMULATION_REASON,
            ),
        ),
        Task(
            function="apex_drag",
            arguments=("speed", "angle", "g", "drag", "mass"),
            unit="m",
            description="greatest height with a linear drag -c v on the mass m",
            reference=theory.apex,
            points=DRAG_POINTS,
            tolerance=1e-9,
            reason="a closed form; every point has k v_z0/g >= 0.01, where the direct form "
            "v_z0/k - (g/k^2) ln(1 + k v_z0/g) keeps 1e-11",
            angles=("angle",),
            hypotheses=(
                Hypothesis(
                    "m/c for c/m",
                    _free_apex_with_rate("m/c"),
                    "the drag's rate is k = c/m (1/s: c in N s/m over m in kg), its time "
                    "constant m/c; m dv/dt = -c v gives v = v0 e^(-c t/m)",
                ),
                Hypothesis(
                    "drag-free",
                    lambda speed, angle, g, drag, mass: theory.apex_free(speed, angle, g),
                    "that is the drag-free height v_z0^2/(2 g); with drag the climb ends "
                    "lower: H = v_z0/k - (g/k^2) ln(1 + k v_z0/g), k = c/m",
                ),
            ),
            simulation=SimulationCheck(
                measure=lab_measurement("projectile", "apex_height", **LAB_DRAG),
                points=({**LAB, **LAB_DRAG},),
                tolerance=5.1e-8,
                reason="the lab's tolerance on the height at its defaults (5.0e-8: RK4's "
                "$e^{-kh}$ too large by $(kh)^5/120$ a step, k = c/m, x10) plus the task's; "
                "measured 9.7e-9",
            ),
        ),
        Task(
            function="horizontal_distance",
            arguments=("speed", "angle", "drag", "mass", "time"),
            unit="m",
            description="horizontal distance x(t) at the time t with a linear drag -c v "
            "(c > 0); at the landing time it is the range",
            reference=_distance,
            points=DISTANCE_POINTS,
            tolerance=1e-9,
            reason="a closed form",
            angles=("angle",),
            hypotheses=(
                Hypothesis(
                    "drag on the vertical only",
                    lambda speed, angle, drag, mass, time: speed * math.cos(angle) * time,
                    "that is x = v_x0 t, as if the drag acted along -z only; it acts along -v, "
                    "so it slows the horizontal motion too: x = (v_x0/k)(1 - e^(-kt)), k = c/m",
                ),
                Hypothesis(
                    "m/c for c/m",
                    lambda speed, angle, drag, mass, time: (
                        speed * math.cos(angle) * drag / mass * -math.expm1(-mass / drag * time)
                    ),
                    "the drag's rate is k = c/m (1/s), its time constant m/c: "
                    "v_x = v_x0 e^(-c t/m), x = v_x0 (m/c)(1 - e^(-c t/m))",
                ),
            ),
            simulation=SimulationCheck(
                measure=lab_measurement("projectile", "range"),
                points=(
                    {
                        "speed": LAB["speed"],
                        "angle": LAB["angle"],
                        **LAB_DRAG,
                        "time": LAB_FLIGHT,
                    },
                ),
                tolerance=1.9e-8,
                reason="the lab's tolerance on the range at its defaults (1.7e-8: RK4's "
                "$e^{-kh}$ too large by $(kh)^5/120$ a step, k = c/m, x10) plus the task's; "
                "measured 3.1e-9 (the time given is the closed form's landing time)",
            ),
        ),
    ),
)
