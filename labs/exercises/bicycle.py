"""Exercise: the Whipple bicycle (Meijaard et al. 2007; beside Housner & Hudson 7.16)."""

from __future__ import annotations

import math

import numpy as np
from scipy import optimize

from analytic import bicycle as theory
from labs.exercises.task import Exercise, Hypothesis, SimulationCheck, Task, lab_measurement

G = 9.81
M, C1, K0, K2 = theory.matrices()


def _steer_acceleration(lean: float, g: float) -> float:
    """delta'' (rad/s^2) released at lean phi, upright steer, at rest: M q'' = -g K0 q."""
    return float(np.linalg.solve(M, -g * K0 @ np.array([lean, 0.0]))[1])


def _growth(
    speed: float,
    g: float = G,
    *,
    k2_power: int = 2,
    c1: float = 1.0,
    trail: float = theory.BENCHMARK.c,
) -> float:
    """Largest real part of det(M s^2 + c1 v C1 s + g K0 + v^k K2) = 0 (1/s), the
    matrices of the benchmark bicycle with trail ``trail`` (m)."""
    m, c, k0, k2 = theory.matrices(theory.Benchmark(c=trail))
    stiffness = np.linalg.solve(m, g * k0 + speed**k2_power * k2)
    damping = np.linalg.solve(m, c1 * speed * c)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-stiffness, -damping]])
    return float(np.linalg.eigvals(A).real.max())


def _crossings(g: float, **kwargs: float) -> tuple[float, float]:
    """The first speed where the largest real part falls through zero, and the next where
    it rises through zero (m/s; nan if none): a scan of 0.25 sqrt(g/9.81) m/s steps up to
    40 sqrt(g/9.81) m/s, refined by brentq. Speeds scale as sqrt(g): time as 1/sqrt(g)."""
    scale = math.sqrt(g / G)
    speeds = scale * np.arange(0.25, 40.0, 0.25)
    rates = [_growth(v, g, **kwargs) for v in speeds]
    found = [math.nan, math.nan]
    for i in range(len(speeds) - 1):
        falling = rates[i] > 0 >= rates[i + 1]
        rising = rates[i] < 0 <= rates[i + 1]
        slot = 0 if falling and math.isnan(found[0]) else 1 if rising else None
        if slot is None or not math.isnan(found[slot]) or (slot == 1 and math.isnan(found[0])):
            continue
        found[slot] = float(
            optimize.brentq(lambda v: _growth(v, g, **kwargs), speeds[i], speeds[i + 1], xtol=1e-12)
        )
    return found[0], found[1]


def _weave_speed(g: float, **kwargs: float) -> float:
    return _crossings(g, **kwargs)[0]


def _capsize_speed(g: float, **kwargs: float) -> float:
    return _crossings(g, **kwargs)[1]


def _weave_speed_for_trail(trail: float) -> float:
    return _crossings(G, trail=trail)[0]


GRAVITIES = ({"g": G}, {"g": 1.62}, {"g": 3.71}, {"g": 24.79})

EXERCISE = Exercise(
    name="bicycle",
    title="The Whipple bicycle: why it steers into its fall, and its stable speed range",
    section="7.16",
    worksheet="bicycle.py",
    tasks=(
        Task(
            function="steer_acceleration",
            arguments=("lean", "g"),
            unit="rad/s^2",
            description="steer's angular acceleration when released at a lean, at rest",
            reference=_steer_acceleration,
            points=tuple({"lean": a, "g": g} for a in (0.01, -0.02, 0.05) for g in (G, 1.62)),
            tolerance=1e-9,
            reason="a 2x2 linear solve",
            hypotheses=(
                Hypothesis(
                    "sign",
                    lambda lean, g: -_steer_acceleration(lean, g),
                    "check the signs: lean and steer are both positive to the right, and "
                    "a bicycle leaning right steers right (into its fall), as q'' = "
                    "-M^-1 g K0 q gives",
                ),
                Hypothesis(
                    "no mass coupling",
                    lambda lean, g: -g * K0[1, 0] * lean / M[1, 1],
                    "M is not diagonal: the lean and steer accelerations are coupled "
                    "through M[0, 1]; solve M q'' = -g K0 q for both at once",
                ),
            ),
        ),
        Task(
            function="growth_rate",
            arguments=("speed",),
            unit="1/s",
            description="largest real part of the four eigenvalues at speed v",
            reference=lambda speed: _growth(speed),
            points=tuple({"speed": v} for v in (0.5, 2.0, 3.7, 4.8, 5.0, 5.5, 6.5, 8.0, 9.5)),
            tolerance=1e-9,
            reason="eigenvalues of a 4x4 matrix",
            hypotheses=(
                Hypothesis(
                    "v in K2",
                    lambda speed: _growth(speed, k2_power=1),
                    "K2 multiplies v^2, not v: the equations are "
                    "M q'' + v C1 q' + (g K0 + v^2 K2) q = 0",
                ),
                Hypothesis(
                    "no C1",
                    lambda speed: _growth(speed, c1=0.0),
                    "the velocity term v C1 q' is missing (gyroscopic and trail "
                    "damping): without it there is no self-stable range",
                ),
                Hypothesis(
                    "mirrored",
                    lambda speed: -min(np.linalg.eigvals(theory.state_matrix(speed)).real),
                    "that is the smallest real part with its sign flipped: check the "
                    "sign of the first-order system x' = A x, "
                    "A = [[0, I], [-M^-1 (g K0 + v^2 K2), -v M^-1 C1]]",
                ),
            ),
            simulation=SimulationCheck(
                measure=lab_measurement("bicycle_spectrum", "real_4"),
                points=({"speed": 5.0},),
                tolerance=5e-3,
                reason="the lab's soft contact (tc = 2 ms) shifts the capsize root at 5 m/s "
                "by 0.16 %; its tolerance there is 0.66 %",
            ),
        ),
        Task(
            function="weave_speed",
            arguments=("g",),
            unit="m/s",
            description="v_w: the lowest speed of self-stability, for gravity g",
            reference=_weave_speed,
            points=GRAVITIES,
            tolerance=1e-8,
            reason="a root found to 1e-12 m/s",
            hypotheses=(
                Hypothesis(
                    "fixed",
                    lambda g: theory.PUBLISHED["weave_speed"],
                    "the benchmark's 4.29 m/s holds for g = 9.81 only: with gravity g "
                    "every time scales as 1/sqrt(g), so v_w scales as sqrt(g)",
                ),
                Hypothesis(
                    "v in K2",
                    lambda g: _weave_speed(g, k2_power=1),
                    "K2 multiplies v^2, not v (with v K2 the weave settles only near 9.4 m/s)",
                ),
            ),
            simulation=SimulationCheck(
                measure=lab_measurement("bicycle_stable_range", "weave_speed"),
                points=({"g": G},),
                tolerance=4e-3,
                reason="the lab's soft contact (tc = 2 ms) raises v_w by 0.17 %",
            ),
        ),
        Task(
            function="capsize_speed",
            arguments=("g",),
            unit="m/s",
            description="v_c: the highest speed of self-stability, for gravity g",
            reference=_capsize_speed,
            points=GRAVITIES,
            tolerance=1e-8,
            reason="a root found to 1e-12 m/s",
            hypotheses=(
                Hypothesis(
                    "fixed",
                    lambda g: theory.PUBLISHED["capsize_speed"],
                    "the benchmark's 6.02 m/s holds for g = 9.81 only: v_c scales as sqrt(g)",
                ),
                Hypothesis(
                    "no C1",
                    lambda g: _capsize_speed(g, c1=0.0),
                    "the velocity term v C1 q' is missing",
                ),
            ),
            simulation=SimulationCheck(
                measure=lab_measurement("bicycle_stable_range", "capsize_speed"),
                points=({"g": G},),
                tolerance=1e-3,
                reason="the lab's v_c is 2e-5 below the benchmark's",
            ),
        ),
        Task(
            function="weave_speed_for_trail",
            arguments=("trail",),
            unit="m/s",
            description="v_w of the benchmark bicycle with another trail c (m)",
            reference=_weave_speed_for_trail,
            points=tuple({"trail": c} for c in (0.08, 0.05, 0.1, 0.12)),
            tolerance=1e-8,
            reason="a root found to 1e-12 m/s",
            hypotheses=(
                Hypothesis(
                    "trail forgotten",
                    lambda trail: theory.PUBLISHED["weave_speed"],
                    "the trail is missing: it enters M, C1, K0 and K2 through "
                    "mu = (c/w) cos(lambda) and u_A; rebuild the matrices with "
                    "matrices(Benchmark(c=trail)) for each trail",
                ),
                Hypothesis(
                    "v in K2",
                    lambda trail: _crossings(G, trail=trail, k2_power=1)[0],
                    "K2 multiplies v^2, not v",
                ),
            ),
        ),
    ),
)
