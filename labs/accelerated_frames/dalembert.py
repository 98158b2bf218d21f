"""D'Alembert's principle: a pendulum in a car of constant acceleration.

Housner & Hudson 7.17. The car accelerates at a along x; in its frame the bob feels its
weight and the inertial force -m a, a uniform effective gravity sqrt(g^2 + a^2) tilted
back by atan(a/g). The pendulum hangs at that angle and swings about it with the simple
pendulum's period in the effective gravity.

How the car is driven: a body of 1e12 kg on a slide joint, pushed by the constant force
(M + m) a added through ``mjcb_passive`` at every RK4 stage. The car then really
accelerates in the world, and the lab measures its acceleration; the bob's reaction moves
it by m/M = 1e-12 of the bob's own acceleration. Putting -a into the gravity vector of a
fixed car would give the same pendulum, but it would assume D'Alembert's step instead of
showing it. The cost: one simulation thread (a Python callback), a car that runs off as
a t^2/2 (the view holds the car's frame), and a 1e12 : 1 mass ratio in the mass matrix
(its factorization keeps the pendulum's acceleration to round-off: MuJoCo eliminates the
car's slide with its own pivot, a Schur complement m L^2 (1 - m cos^2/(M + m))).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import dalembert as theory
from labs.engine import measure
from labs.engine.extrema import extrema
from labs.engine.overlays import Ghost, Trail, Vector
from labs.engine.system import COARSE_LADDER, Convergence, Quantity, System, param, register
from labs.engine.tolerance import BOUND, FLOOR, SAFETY, rk4_phase_error, run_duration

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory

#: double precision's unit round-off
EPS = float(np.finfo(float).eps)

#: steps per small-oscillation period: RK4's phase error (2 pi/100)^4/120 = 1.3e-7
STEPS_PER_PERIOD = 100
#: the 5-point polynomial an extremum is read from (labs.engine.extrema) misses a sample
#: of amplitude A by at most 0.012 A (w h)^5 (its error term at half a step from a node:
#: 2.5 x 1.5 x 0.5 x 0.5 x 1.5 / 5! = 0.0117)
EXTREMUM_CONSTANT = 0.0117


@dataclass(frozen=True)
class DalembertParams:
    acceleration: float = param(
        3.0, unit="m/s^2", min=0.0, max=30.0, description="the car's acceleration a along x"
    )
    length: float = param(1.0, unit="m", min=0.1, max=10.0, description="pendulum length L")
    g: float = param(9.81, unit="m/s^2", min=1.0, max=30.0, description="gravity g")
    amplitude: float = param(
        0.1,
        unit="rad",
        min=0.01,
        max=1.0,
        description="release angle beyond the rest angle atan(a/g), at rest in the car",
        state=True,
    )
    periods: float = param(
        10,
        unit="1",
        min=2,
        max=50,
        description="swings simulated",
        state=True,
        integer=True,
        run_length=True,
    )


def _omega(p: DalembertParams) -> float:
    return math.sqrt(theory.effective_gravity(p.g, p.acceleration) / p.length)


def _period(p: DalembertParams) -> float:
    return theory.period(p.length, p.g, p.acceleration, p.amplitude)


def _centre_tolerance(p: DalembertParams, dt: float) -> float:
    return SAFETY * EXTREMUM_CONSTANT * p.amplitude * (_omega(p) * dt) ** 5 + FLOOR


def _period_tolerance(p: DalembertParams, dt: float) -> float:
    return SAFETY * rk4_phase_error(_omega(p), dt) + FLOOR


#: the bob's mass over the car's, m/M (models/accelerated_frames/dalembert.xml: 1 kg, 1e12 kg)
MASS_RATIO = 1e-12


def _car_tolerance(p: DalembertParams, dt: float) -> float:
    """The least-squares slope of the car's speed v = a t against a, a worst-case bound.

    Each step adds the increment h a to the speed and rounds the sum, by at most half an
    ulp, eps |v|/2 = eps a t/2: with every rounding of one sign (they are: a constant
    increment added to a speed in one binade drops the same low bits every step) the
    speed is off by eps a t^2/(4 h), whose fitted slope over [0, T] is eps a T/(4 h) =
    eps a N/4. Measured on the run's clock t0 + k h: 0.006 eps a N at the defaults
    (4.0e-15 m/s^2), 0.126 at a = 30 over 64x the default run (5.5e-11 m/s^2, N = 65 641,
    where the sqrt(N) walk this stood at, 10 sqrt(N) eps g_eff, gave 1.8e-11 and failed),
    0.016-0.048 at a = 0.7, 11 and 30 over 64x and 256x. The increments' own roundings
    (h a, the solve) are relative to a and flat in N: 4 eps a. The bob's reaction: the
    centre of mass accelerates at a exactly (the push is (M + m) a), so the car's speed is
    a t - dX/dt, X = (m/M) L sin theta, and the fitted slope of dX/dt over
    [0, T] is 12 ((T/2)(X(T) + X(0)) - int X dt)/T^3, at most 12 R/T^2 with R the range of
    X: R <= 2 (m/M) L sin A (theta spans 2 A), so 24 (m/M) L sin(A)/T^2 (measured at a = 0,
    L = 10 m, A = 1 rad: 9.7e-15 m/s^2 against 4.2e-14; 5.1e-18 against 1.0e-17 over 64x
    the run)."""
    nstep = run_duration(p) / dt
    duration = run_duration(p)
    rounding = EPS * p.acceleration * (nstep / 4 + 4)
    return rounding + 24 * MASS_RATIO * p.length * math.sin(p.amplitude) / duration**2


@register
class Dalembert(System):
    name = "dalembert"
    title = "D'Alembert: a pendulum in an accelerating car"
    section = "7.17"
    tags = ("accelerated frame", "pendulum", "applied force")
    model_file = "accelerated_frames/dalembert.xml"
    Params = DalembertParams
    named_elements = (
        "car",
        "pendulum",
        "swing",
        "bob",
        "pivot",
        "theta",
        "theta_rate",
        "car_speed",
        "specific_force",
    )
    notes = (
        "The car ($10^{12}$ kg on a slide) is pushed by the constant force $(M + m) a$ "
        "through mjcb_passive: it really accelerates, and the bob's reaction changes that "
        "by $m/M = 10^{-12}$. The pendulum is released at rest in the car, beyond the rest "
        "angle by "
        "the amplitude; the rest angle is measured as the centre of the swing, "
        "(max + min)/2, "
        "which in the uniform effective gravity is the rest angle at any amplitude. The "
        "book's small-oscillation period $2 \\pi \\sqrt{L/\\sqrt{g^2 + a^2}}$ is shown as a "
        "gap ($A^2/16$ at amplitude $A$); the graded period is the exact one in the "
        "effective gravity."
    )
    quantities = (
        Quantity(
            "equilibrium_angle",
            "rad",
            "centre of the swing, (max + min)/2 of the angle from the car's vertical: atan(a/g)",
            "absolute",
            _centre_tolerance,
            "the extrema read on a 5-point polynomial: $0.012 A (\\omega h)^5$, "
            f"$\\omega = \\sqrt{{g_{{eff}}/L}}$, x{SAFETY:g}; RK4's phase and energy errors are "
            "the same on both sides and leave the centre",
        ),
        Quantity(
            "period",
            "s",
            "swing period: $4 \\sqrt{L/g_{eff}}\\, K(\\sin^2(A/2))$, $g_{eff} = \\sqrt{g^2 + a^2}$",
            "relative",
            _period_tolerance,
            "RK4's frequency error $(\\omega h)^4/120$ at $\\omega = \\sqrt{g_{eff}/L}$, "
            f"x{SAFETY:g} (its energy loss moves the period by under $A^2/16$ of "
            "$N (\\omega h)^6/72$)",
        ),
        Quantity(
            "small_oscillation_period",
            "s",
            "the same swing against the book's $2 \\pi \\sqrt{L/\\sqrt{g^2 + a^2}}$",
            "relative",
            lambda p, dt: p.amplitude**2 / 16 + 11 * p.amplitude**4 / 3072,
            "a finite swing is longer by $A^2/16 + 11 A^4/3072$ (the elliptic integral's series)",
            graded=False,
        ),
        Quantity(
            "car_acceleration",
            "m/s^2",
            "slope of the car's speed over the run",
            "absolute",
            _car_tolerance,
            "the speed's rounding, at most half an ulp a step and of one sign under the "
            "constant increment $h a$ (a speed in one binade drops the same low bits): "
            f"{BOUND} $\\epsilon a N/4$ on the fitted slope, plus $4 \\epsilon a$ for "
            "the increments' own rounding and the bob's reaction ($m/M = 10^{-12}$ of its "
            "acceleration), at most $24 (m/M) L \\sin A/T^2$ on the slope; measured 0.006 "
            "(the defaults) to 0.13 $\\epsilon a N$ over the range",
        ),
    )
    convergence = Convergence("period", factors=COARSE_LADDER, expected_order=4.0)
    overlays = (
        Trail("bob", name="swing", role="bob", description="the bob's path in the car"),
        Ghost(
            "rest",
            role="marker",
            opacity=0.3,
            description="the pendulum at rest at atan(a/g) in the car",
        ),
        Vector(
            "specific_force",
            at="pivot",
            kind="sensor",
            sensor="specific_force",
            scale=lambda p: 0.5 * p.length / math.hypot(p.g, p.acceleration),
            unit="m/s^2",
            description="a - g at the pivot: the string lines up with it at rest (the bob "
            "feels g - a); drawn half the pendulum's length",
        ),
    )
    view_frame = "car"
    #: the report's sweep: the rest angle against the car's acceleration (atan(a/g))
    report_sweep = ("acceleration", 0.0, 30.0, 11)

    def edit(self, spec: mujoco.MjSpec, p: DalembertParams) -> None:
        spec.option.gravity = [0.0, 0.0, -p.g]
        body = spec.body("pendulum")
        body.ipos = [0.0, 0.0, -p.length]
        spec.geom("string").fromto = [0.0, 0.0, 0.0, 0.0, 0.0, -p.length]
        spec.geom("bob").pos = [0.0, 0.0, -p.length]
        spec.site("bob").pos = [0.0, 0.0, -p.length]

    def timestep(self, p: DalembertParams) -> float:
        return 2 * math.pi / _omega(p) / STEPS_PER_PERIOD

    def duration(self, p: DalembertParams) -> float:
        # a quarter period more, so that the last upward crossing is bracketed
        return (p.periods + 0.25) * _period(p)

    def initial_states(self, data: mujoco.MjData, p: DalembertParams) -> Iterator[None]:
        data.joint("swing").qpos = theory.equilibrium_angle(p.g, p.acceleration) + p.amplitude
        yield

    def passive_force(self, model: mujoco.MjModel, data: mujoco.MjData, p: DalembertParams) -> None:
        # the whole train's mass times a on the car's slide (dof 0)
        data.qfrc_passive[0] += (model.body_mass[1] + model.body_mass[2]) * p.acceleration

    def measure(self, trajectories: list[Trajectory], p: DalembertParams) -> dict[str, float]:
        traj = trajectories[0]
        theta, rate = traj.sensor("theta"), traj.sensor("theta_rate")
        _, highs = extrema(traj.time, theta, kind="max")
        _, lows = extrema(traj.time, theta, kind="min")
        if highs.size == 0 or lows.size == 0:
            raise ValueError("no complete swing inside the run")
        centre = 0.5 * (float(np.mean(highs)) + float(np.mean(lows)))
        upward = measure.crossings(traj.time, theta, rate, level=centre, direction=1)
        period = measure.period(upward)
        car_acceleration = float(measure.polyfit(traj.time, traj.sensor("car_speed"), 1)[0])
        return {
            "equilibrium_angle": centre,
            "period": period,
            "small_oscillation_period": period,
            "car_acceleration": car_acceleration,
        }

    def predict(self, p: DalembertParams) -> dict[str, float]:
        return {
            "equilibrium_angle": theory.equilibrium_angle(p.g, p.acceleration),
            "period": _period(p),
            "small_oscillation_period": theory.small_oscillation_period(
                p.length, p.g, p.acceleration
            ),
            "car_acceleration": p.acceleration,
        }

    def analytic_qpos(self, p: DalembertParams, t: np.ndarray) -> np.ndarray:
        """The car at a t^2/2 with the pendulum at rest at atan(a/g): (n, 2)."""
        t = np.asarray(t, dtype=float)
        rest = np.full(t.shape, theory.equilibrium_angle(p.g, p.acceleration))
        return np.column_stack([0.5 * p.acceleration * t**2, rest])
