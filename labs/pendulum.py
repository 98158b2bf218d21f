"""The pendulums: simple (any amplitude), physical, center of percussion, spherical, double.

Housner & Hudson 7.10 and the pendulum results used throughout. Each system declares
its parameters, what it measures and the closed form it is compared with; the engine
runs it. Tolerances are derived from RK4's error on an oscillator at the step in use:
for x'' = -w^2 x the RK4 step multiplies the phase by e^{i w h} with a relative
frequency error (w h)^4 / 120 and the amplitude by 1 - (w h)^6 / 144, so after N steps
the energy has drifted by about N (w h)^6 / 72 (relative). The safety factor SAFETY = 5
(labs/engine/tolerance.py) covers the nonlinear pendulum's higher harmonics and the
measurement's own floor.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

import mujoco
import numpy as np

from analytic import pendulum as theory
from labs.engine import measure
from labs.engine.errors import InputError
from labs.engine.overlays import Ghost, Plot, Trail, Vector
from labs.engine.simulate import Trajectory
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import (
    BOUND,
    DEFAULT_ACCURACY,
    EPS,
    FLOOR,
    SAFETY,
    rk4_energy_drift,
    rk4_phase_error,
)


def _gravity(spec: mujoco.MjSpec, g: float) -> None:
    spec.option.gravity = [0.0, 0.0, -g]


def edit_simple_pendulum(spec: mujoco.MjSpec, length: float, mass: float, g: float) -> None:
    """Apply L, m and g to ``models/pendulum/simple.xml`` (or spherical.xml): the bob's
    inertial, the rod, the bob's geom and site move to L below the pivot."""
    _gravity(spec, g)
    body = spec.body("pendulum")
    body.ipos = [0, 0, -length]
    body.mass = mass
    spec.geom("rod").fromto = [0, 0, 0, 0, 0, -length]
    spec.geom("bob").pos = [0, 0, -length]
    spec.site("bob").pos = [0, 0, -length]


# ---- simple pendulum ---------------------------------------------------------------------


@dataclass(frozen=True)
class SimpleParams:
    length: float = param(1.0, unit="m", min=0.05, max=10.0, description="rod length L")
    amplitude: float = param(
        1.0,
        unit="rad",
        min=0.001,
        max=3.1,
        description="release angle $\\theta_0$ from the downward vertical",
        state=True,
    )
    mass: float = param(1.0, unit="kg", min=0.01, max=100.0, description="bob mass m")
    g: float = param(9.81, unit="m/s^2", min=0.1, max=100.0, description="gravity g")
    periods: float = param(
        4.0, unit="1", min=1.0, max=50.0, description="number of periods simulated", state=True
    )


def _simple_nstep(p: SimpleParams, dt: float) -> int:
    return round(p.periods * theory.period(p.length, p.g, p.amplitude) / dt)


def _simple_energy_tolerance(p: SimpleParams, dt: float) -> float:
    """SAFETY x N (w h)^6 / 72, w = sqrt(g/L): RK4's energy loss over the run."""
    omega = math.sqrt(p.g / p.length)
    return SAFETY * rk4_energy_drift(omega, dt, _simple_nstep(p, dt)) + FLOOR


def _simple_period_terms(p: SimpleParams, dt: float) -> tuple[float, float]:
    """RK4's two effects on the measured period, relative, as estimates (no safety factor):

    * phase: the frequency error (w h)^4 / 120, w = sqrt(g/L);
    * decay: RK4 loses energy at a rate that goes as h^5, so the amplitude shrinks during
      the run by d(theta0) = (1 - cos theta0)/sin theta0 * dE/E and the period, which
      near pi depends steeply on the amplitude, follows: |d ln T / d theta0| d(theta0),
      with dE/E RK4's energy loss over the whole run: an upper estimate already (the
      mean amplitude loses about half of it, and the largest excursion of E is counted as
      a lasting loss). This term dominates above about 2 rad, which is why the period
      error there falls as h^5 in the convergence study.
    """
    omega = math.sqrt(p.g / p.length)
    step = 1e-6
    upper = min(p.amplitude + step, math.pi - 1e-9)
    slope = (
        math.log(theory.period(p.length, p.g, upper))
        - math.log(theory.period(p.length, p.g, p.amplitude - step))
    ) / (upper - p.amplitude + step)
    energy_lost = rk4_energy_drift(omega, dt, _simple_nstep(p, dt))
    lost = (1 - math.cos(p.amplitude)) / math.sin(p.amplitude) * energy_lost
    return rk4_phase_error(omega, dt), abs(slope) * lost


def _simple_period_tolerance(p: SimpleParams, dt: float) -> float:
    """SAFETY times the phase term, plus the decay term (already an upper estimate, so no
    safety factor), plus the measurement floor: :func:`_simple_period_terms`."""
    phase, decay = _simple_period_terms(p, dt)
    return SAFETY * phase + decay + FLOOR


def simple_timestep(p: SimpleParams, accuracy: float) -> float:
    """The step at which the estimated period error, phase + decay
    (:func:`_simple_period_terms`), equals ``accuracy``: bisection in log h (the estimate
    grows monotonically with h, as h^4 or h^5), at most 1/20 of the small-angle period."""
    period = theory.small_angle_period(p.length, p.g)
    low, high = math.log(period * 1e-7), math.log(period / 20)
    if sum(_simple_period_terms(p, math.exp(high))) <= accuracy:
        return math.exp(high)
    for _ in range(60):
        middle = 0.5 * (low + high)
        if sum(_simple_period_terms(p, math.exp(middle))) > accuracy:
            high = middle
        else:
            low = middle
    return math.exp(low)


@register
class SimplePendulum(System):
    name = "simple_pendulum"
    title = "Simple pendulum at any amplitude"
    section = "7.10"
    tags = ("pendulum", "core", "conservative")
    model_file = "pendulum/simple.xml"
    Params = SimpleParams
    named_elements = ("pendulum", "pivot", "rod", "bob", "theta", "theta_rate", "bob_pos")
    notes = (
        "The exact period 4 sqrt(L/g) K(k), k = sin(theta0/2), against the small-angle "
        "2 pi sqrt(L/g): at 2.5 rad the swing takes 1.64x as long. Above about 2 rad "
        "RK4's period error falls as h^5, not h^4: its energy loss (h^5 per unit time) "
        "shrinks the amplitude, and there the period depends steeply on it; the "
        "convergence study runs at the default 1 rad, where the order is 4."
    )
    quantities = (
        Quantity(
            "period",
            "s",
            "period of the swing",
            "relative",
            lambda p, dt: _simple_period_tolerance(p, dt),
            "RK4 phase error $5 (\\omega h)^4/120$, plus the period shift of the amplitude "
            "RK4's energy loss removes, $|d\\ln T/d\\theta_0|\\, d\\theta_0$",
        ),
        Quantity(
            "period_ratio",
            "1",
            "$T / T_0$, exact over small-angle period",
            "relative",
            lambda p, dt: _simple_period_tolerance(p, dt),
            "as the period: T0 is exact, so the ratio carries the period's error",
            presented=lambda p, period: period / theory.small_angle_period(p.length, p.g),
        ),
        Quantity(
            "energy_drift",
            "1",
            "$\\max |E - E_0| / (m g L (1 - \\cos\\theta_0))$",
            "absolute",
            lambda p, dt: _simple_energy_tolerance(p, dt),
            "RK4 energy loss $N (\\omega h)^6/72$ after N steps, $\\omega = \\sqrt{g/L}$, x SAFETY "
            "(5)",
        ),
    )
    convergence = Convergence("period", factors=(1.0, 0.5, 0.25, 0.125), expected_order=4.0)
    overlays = (
        Trail("bob", name="bob_trail", role="bob", description="the path of the bob"),
        Ghost(
            "exact_ghost",
            qpos="analytic_qpos",
            role="marker",
            opacity=0.3,
            description="the exact swing, sin(theta/2) = k sn(K - w0 t, k)",
        ),
        Ghost(
            "small_angle_ghost",
            qpos="small_angle_qpos",
            role="bob_secondary",
            opacity=0.4,
            description="the small-angle swing theta0 cos(w0 t)",
        ),
        Vector(
            "gravity_torque",
            at="pendulum",
            kind="gravity_torque",
            body="pendulum",
            scale=lambda p: 0.4 / (p.mass * p.g),
            unit="N m",
            description="moment of gravity about the pivot; m g L draws 0.4 L",
        ),
    )
    #: the report's sweep: period against amplitude, from near-harmonic to near the top
    report_sweep = ("amplitude", 0.1, 3.0, 12)

    def edit(self, spec: mujoco.MjSpec, p: SimpleParams) -> None:
        edit_simple_pendulum(spec, p.length, p.mass, p.g)

    #: the period's estimated error the default step is chosen for (relative)
    accuracy = DEFAULT_ACCURACY

    def timestep(self, p: SimpleParams) -> float:
        # from the period's own error model (phase and decay, simple_timestep): the
        # amplitude matters, since near pi the decay term dominates. Was 1/50 of the
        # small-angle period whatever the amplitude: 1.1e-6 at 1 rad but 3.6e-5 at 2.9
        # rad and 2.0e-4 at 3.05 rad (measured)
        return simple_timestep(p, DEFAULT_ACCURACY)

    def timestep_for(self, p: SimpleParams, accuracy: float | None) -> float:
        return simple_timestep(p, DEFAULT_ACCURACY if accuracy is None else accuracy)

    def duration(self, p: SimpleParams) -> float:
        return p.periods * theory.period(p.length, p.g, p.amplitude)

    def initial_states(self, data: mujoco.MjData, p: SimpleParams) -> Iterator[None]:
        data.joint("pivot").qpos = p.amplitude
        yield

    def measure(self, trajectories: list[Trajectory], p: SimpleParams) -> dict[str, float]:
        traj = trajectories[0]
        theta, rate = traj.sensor("theta"), traj.sensor("theta_rate")
        # crossings of theta = 0 in both directions are half a period apart
        period = measure.period(measure.crossings(traj.time, theta, rate), per_crossing=0.5)
        height = traj.sensor("bob_pos")[:, 2] + p.length
        energy = p.mass * p.g * height + 0.5 * p.mass * p.length**2 * rate**2
        scale = p.mass * p.g * p.length * (1 - math.cos(p.amplitude))
        return {
            "period": period,
            "period_ratio": period,  # presented as T / T0 by the quantity
            "energy_drift": float(np.max(np.abs(energy - energy[0])) / scale),
        }

    def predict(self, p: SimpleParams) -> dict[str, float]:
        return {
            "period": theory.period(p.length, p.g, p.amplitude),
            "period_ratio": theory.period_ratio(p.amplitude),
            "energy_drift": 0.0,
        }

    def analytic_qpos(self, p: SimpleParams, t: np.ndarray) -> np.ndarray:
        """The exact swing (Jacobi sn) as the pivot's qpos, (n, 1)."""
        return theory.exact_angle(p.length, p.g, p.amplitude, t)[:, None]

    def small_angle_qpos(self, p: SimpleParams, t: np.ndarray) -> np.ndarray:
        """The small-angle swing theta0 cos(w0 t) as the pivot's qpos, (n, 1)."""
        return theory.small_angle_angle(p.length, p.g, p.amplitude, t)[:, None]


# ---- physical pendulum -------------------------------------------------------------------


@dataclass(frozen=True)
class BarParams:
    bar_length: float = param(1.0, unit="m", min=0.1, max=5.0, description="bar length l")
    bar_width: float = param(
        0.02, unit="m", min=0.001, max=0.5, description="bar width w (square section)"
    )
    pivot_offset: float = param(
        0.5,
        unit="m",
        min=0.01,
        max=2.5,
        description="distance d from the bar's centre of mass to the "
        "pivot, along the bar (at most l/2)",
    )
    mass: float = param(1.0, unit="kg", min=0.01, max=100.0, description="bar mass m")
    g: float = param(9.81, unit="m/s^2", min=0.1, max=100.0, description="gravity g")


def _bar_inertia_pivot(p: BarParams) -> float:
    """I_O of a w x w x l box about a pivot axis perpendicular to it, d from its centre:
    m (l^2 + w^2)/12 + m d^2 (7.4 table of a rectangular prism, parallel axes 7.5)."""
    return p.mass * (p.bar_length**2 + p.bar_width**2) / 12 + p.mass * p.pivot_offset**2


def _check_bar(p: BarParams) -> None:
    if p.pivot_offset > p.bar_length / 2:
        raise InputError(
            f"pivot_offset = {p.pivot_offset:g} m must be at most bar_length/2 = "
            f"{p.bar_length / 2:g} m (the pivot lies on the bar)"
        )
    if p.bar_width >= p.bar_length:
        raise InputError(
            f"bar_width = {p.bar_width:g} m must be less than bar_length = {p.bar_length:g} m"
        )


def _edit_bar(spec: mujoco.MjSpec, p: BarParams) -> None:
    _gravity(spec, p.g)
    bar = spec.geom("bar")
    bar.size = [p.bar_width / 2, p.bar_width / 2, p.bar_length / 2]
    bar.pos = [0, 0, -p.pivot_offset]
    bar.mass = p.mass
    spec.site("cm").pos = [0, 0, -p.pivot_offset]


@dataclass(frozen=True)
class PhysicalParams(BarParams):
    amplitude: float = param(
        0.5, unit="rad", min=0.001, max=3.0, description="release angle $\\theta_0$", state=True
    )
    periods: float = param(
        4.0, unit="1", min=1.0, max=50.0, description="number of periods simulated", state=True
    )


def _physical_omega(p: PhysicalParams) -> float:
    length = theory.equivalent_length(_bar_inertia_pivot(p), p.mass, p.pivot_offset)
    return math.sqrt(p.g / length) * max(1.0, 2 * math.sin(p.amplitude / 2))


def _physical_period_tolerance(p: PhysicalParams, dt: float) -> float:
    """SAFETY x RK4's phase error at the swing's fastest rate, plus the decay term of the
    equivalent simple pendulum (the same equation, theta'' = -(g/L_eq) sin theta):
    the period shift of the amplitude RK4's energy loss removes, which dominates near pi
    (at 3 rad it was 3.75e-5 against a phase-only tolerance of 1.03e-5)."""
    length = theory.equivalent_length(_bar_inertia_pivot(p), p.mass, p.pivot_offset)
    equivalent = SimpleParams(length=length, amplitude=p.amplitude, g=p.g, periods=p.periods)
    _, decay = _simple_period_terms(equivalent, dt)
    return SAFETY * rk4_phase_error(_physical_omega(p), dt) + decay + FLOOR


@register
class PhysicalPendulum(System):
    name = "physical_pendulum"
    title = "Physical (compound) pendulum"
    section = "7.10"
    tags = ("pendulum", "core", "conservative", "rigid body")
    model_file = "pendulum/physical.xml"
    Params = PhysicalParams
    named_elements = ("bar", "pivot", "theta", "theta_rate", "cm")
    notes = (
        "A bar swings as a simple pendulum of length L_eq = I_O/(m d); "
        "MuJoCo's compiler computes I from the box geom, the prediction from the formula."
    )
    quantities = (
        Quantity(
            "period",
            "s",
            "period of the swing",
            "relative",
            _physical_period_tolerance,
            "RK4 frequency error $(\\omega h)^4/120$ at the equivalent pendulum's rate, x SAFETY "
            "(5), "
            "plus the period shift of the amplitude RK4's energy loss removes, "
            "$|d\\ln T/d\\theta_0|\\, d\\theta_0$, as for the simple pendulum",
        ),
        Quantity(
            "equivalent_length",
            "m",
            "$L_{eq} = g (T / 4K(k))^2$ from the measured period",
            "relative",
            lambda p, dt: 2 * _physical_period_tolerance(p, dt),
            "$L_{eq}$ goes as $T^2$: twice the period's relative tolerance",
        ),
        Quantity(
            "inertia_about_pivot",
            "kg m^2",
            "MuJoCo's compiled $I_{cm} + m d^2$",
            "relative",
            8 * EPS,
            f"{BOUND} compiler arithmetic on a box, a few float64 operations: "
            "$8 \\epsilon$ (measured exact)",
        ),
    )
    convergence = Convergence("period", factors=(4.0, 2.0, 1.0, 0.5), expected_order=4.0)
    overlays = (
        Trail(
            "cm",
            name="cm_trail",
            role="body_secondary",
            description="the path of the centre of mass",
        ),
        Ghost(
            "exact_ghost",
            qpos="analytic_qpos",
            role="marker",
            opacity=0.3,
            description="the exact swing of the equivalent simple pendulum",
        ),
        Vector(
            "angular_velocity",
            at="pivot",
            kind="angular_velocity",
            body="bar",
            scale=lambda p: (
                0.3
                * p.bar_length
                * math.sqrt(p.mass * p.pivot_offset / (p.g * _bar_inertia_pivot(p)))
            ),
            unit="rad/s",
            description="the bar's angular velocity; sqrt(g/L_eq) draws 0.3 l",
        ),
    )

    def check(self, p: PhysicalParams) -> None:
        _check_bar(p)

    def edit(self, spec: mujoco.MjSpec, p: PhysicalParams) -> None:
        _edit_bar(spec, p)

    def timestep(self, p: PhysicalParams) -> float:
        return theory.physical_period(_bar_inertia_pivot(p), p.mass, p.pivot_offset, p.g) / 100

    def duration(self, p: PhysicalParams) -> float:
        return p.periods * theory.physical_period(
            _bar_inertia_pivot(p), p.mass, p.pivot_offset, p.g, p.amplitude
        )

    def initial_states(self, data: mujoco.MjData, p: PhysicalParams) -> Iterator[None]:
        data.joint("pivot").qpos = p.amplitude
        yield

    def measure(self, trajectories: list[Trajectory], p: PhysicalParams) -> dict[str, float]:
        traj = trajectories[0]
        model = traj.model
        theta, rate = traj.sensor("theta"), traj.sensor("theta_rate")
        period = measure.period(measure.crossings(traj.time, theta, rate), per_crossing=0.5)
        k = math.sin(p.amplitude / 2)
        from scipy import special

        body = model.body("bar")
        inertia = float(body.inertia[1]) + float(body.mass[0]) * p.pivot_offset**2
        return {
            "period": period,
            "equivalent_length": p.g * (period / (4 * special.ellipk(k * k))) ** 2,
            "inertia_about_pivot": inertia,
        }

    def predict(self, p: PhysicalParams) -> dict[str, float]:
        inertia = _bar_inertia_pivot(p)
        return {
            "period": theory.physical_period(inertia, p.mass, p.pivot_offset, p.g, p.amplitude),
            "equivalent_length": theory.equivalent_length(inertia, p.mass, p.pivot_offset),
            "inertia_about_pivot": inertia,
        }

    def analytic_qpos(self, p: PhysicalParams, t: np.ndarray) -> np.ndarray:
        """The exact swing of the equivalent simple pendulum L_eq = I_O/(m d), (n, 1)."""
        length = theory.equivalent_length(_bar_inertia_pivot(p), p.mass, p.pivot_offset)
        return theory.exact_angle(length, p.g, p.amplitude, t)[:, None]


# ---- center of percussion ----------------------------------------------------------------


@dataclass(frozen=True)
class StrikeParams(BarParams):
    strike_distance: float = param(
        0.5,
        unit="m",
        min=0.05,
        max=5.0,
        description="distance b from the pivot to the blow, along the bar",
    )
    blow_impulse: float = param(
        0.01,
        unit="N s",
        min=1e-4,
        max=1.0,
        description="impulse P of the blow (perpendicular to the bar)",
    )
    blow_duration: float = param(
        0.002,
        unit="s",
        min=1e-4,
        max=0.05,
        description="duration $\\tau$ of the half-sine force pulse",
    )


#: steps per blow: the half-sine pulse is sampled at each step's midpoint
STEPS_PER_BLOW = 40


def _gravity_impulse_bound(p: StrikeParams) -> float:
    """Bound on the pivot impulse (over P) that gravity adds during a blow of length tau.

    In the bar's frame, F_pivot,x = F (m d b / I - 1) + m g sin(theta) (1 - m d^2 / I):
    the first term is the textbook's; the second integrates to at most
    m g |1 - m d^2/I| theta_max tau with theta_max <= w_max tau = P b tau / I.
    """
    inertia = _bar_inertia_pivot(p)
    factor = abs(1 - p.mass * p.pivot_offset**2 / inertia)
    return p.mass * p.g * factor * p.strike_distance * p.blow_duration**2 / inertia


@register
class CenterOfPercussion(System):
    name = "center_of_percussion"
    title = "Center of percussion of a hanging bar"
    section = "7.10"
    tags = ("pendulum", "core", "impulse", "rigid body")
    model_file = "pendulum/physical.xml"
    Params = StrikeParams
    named_elements = ("bar", "pivot", "strike", "pivot_force", "theta")
    notes = (
        "A blow P at distance b from the pivot: the pivot's impulse is "
        "P (1 - m d b / I_O), zero at the center of percussion b = I_O/(m d). The "
        "textbook's blow is instantaneous; here it is a half-sine pulse of length tau, "
        "and gravity adds O(tau^2) to the pivot impulse (the convergence study shrinks "
        "tau and shows the order 2)."
    )
    quantities = (
        Quantity(
            "pivot_impulse_ratio",
            "1",
            "pivot impulse / blow impulse, perpendicular to the bar",
            "absolute",
            lambda p, dt: 2 * _gravity_impulse_bound(p) + FLOOR,
            "gravity's impulse during the blow, $m g |1 - m d^2/I|\\, b \\tau^2/I$, x2",
        ),
        Quantity(
            "center_of_percussion",
            "m",
            "b / (1 + R/P) from the measured pivot impulse",
            "relative",
            lambda p, dt: (
                (2 * _gravity_impulse_bound(p) + FLOOR)
                * theory.center_of_percussion(_bar_inertia_pivot(p), p.mass, p.pivot_offset)
                / p.strike_distance
            ),
            "the ratio's tolerance carried through $q = b/(1 + R/P)$",
        ),
    )
    convergence = Convergence(
        "pivot_impulse_ratio",
        factors=(4.0, 2.0, 1.0, 0.5),
        expected_order=2.0,
        parameter="blow_duration",
    )
    overlays = (
        Vector(
            "angular_velocity",
            at="pivot",
            kind="angular_velocity",
            body="bar",
            scale=lambda p: (
                0.3 * p.bar_length * _bar_inertia_pivot(p) / (p.blow_impulse * p.strike_distance)
            ),
            unit="rad/s",
            description="the spin the blow gives, P b / I_O draws 0.3 l",
        ),
    )

    def check(self, p: StrikeParams) -> None:
        _check_bar(p)
        reach = p.pivot_offset + p.bar_length / 2
        if p.strike_distance > reach:
            raise InputError(
                f"strike_distance = {p.strike_distance:g} m is beyond the bar's "
                f"end ({reach:g} m from the pivot)"
            )

    def edit(self, spec: mujoco.MjSpec, p: StrikeParams) -> None:
        _edit_bar(spec, p)
        spec.site("strike").pos = [0, 0, -p.strike_distance]

    def timestep(self, p: StrikeParams) -> float:
        return p.blow_duration / STEPS_PER_BLOW

    def duration(self, p: StrikeParams) -> float:
        return p.blow_duration

    control_spec = int(mujoco.mjtState.mjSTATE_XFRC_APPLIED)

    def controls(self, model: mujoco.MjModel, p: StrikeParams, nstep: int) -> np.ndarray:
        """xfrc_applied per step: the blow F(t) along x at the strike point, as a force and
        its moment about the bar's centre of mass (where MuJoCo applies xfrc_applied).

        The bar turns by at most P b tau / I (about 1e-5 rad) during the blow, so the
        blow's direction and arm, fixed at the rest pose, err only at second order."""
        dt = model.opt.timestep
        midpoints = (np.arange(nstep) + 0.5) * dt
        force = np.where(
            midpoints < p.blow_duration,
            np.pi
            * p.blow_impulse
            / (2 * p.blow_duration)
            * np.sin(np.pi * midpoints / p.blow_duration),
            0.0,
        )
        arm = np.array([0.0, 0.0, -(p.strike_distance - p.pivot_offset)])  # strike - cm
        body = model.body("bar").id
        wrench = np.zeros((nstep, model.nbody, 6))
        wrench[:, body, 0] = force
        wrench[:, body, 3:] = np.cross(arm, np.array([1.0, 0.0, 0.0])) * force[:, None]
        return wrench.reshape(1, nstep, model.nbody * 6)

    def measure(self, trajectories: list[Trajectory], p: StrikeParams) -> dict[str, float]:
        traj = trajectories[0]
        dt = traj.timestep
        # the force sensor reads the pivot's force on the bar (static check: +m g up) in the
        # pivot site's frame, the bar's: x is perpendicular to the bar, the blow's direction
        steps = slice(0, traj.time.size - 1)
        body = traj.model.body("bar").id
        blow = float(np.sum(traj.ctrl[steps, 6 * body]) * dt)
        pivot = float(np.sum(traj.sensor("pivot_force")[steps, 0]) * dt)
        ratio = pivot / blow
        return {
            "pivot_impulse_ratio": ratio,
            "center_of_percussion": p.strike_distance / (1 + ratio),
        }

    def predict(self, p: StrikeParams) -> dict[str, float]:
        inertia = _bar_inertia_pivot(p)
        return {
            "pivot_impulse_ratio": theory.pivot_impulse_ratio(
                inertia, p.mass, p.pivot_offset, p.strike_distance
            ),
            "center_of_percussion": theory.center_of_percussion(inertia, p.mass, p.pivot_offset),
        }


# ---- spherical pendulum ------------------------------------------------------------------


@dataclass(frozen=True)
class SphericalParams:
    length: float = param(1.0, unit="m", min=0.05, max=10.0, description="rod length L")
    cone_angle: float = param(
        0.5,
        unit="rad",
        min=0.05,
        max=1.4,
        description="cone half-angle $\\alpha$ from the downward vertical",
    )
    kick: float = param(
        1e-5,
        unit="rad",
        min=1e-6,
        max=1e-2,
        description="amplitude of the small polar oscillation excited about the cone (second case)",
        state=True,
    )
    mass: float = param(1.0, unit="kg", min=0.01, max=100.0, description="bob mass m")
    g: float = param(9.81, unit="m/s^2", min=0.1, max=100.0, description="gravity g")
    oscillations: float = param(
        6.0,
        unit="1",
        min=2.0,
        max=50.0,
        description="polar oscillation periods simulated",
        state=True,
    )


def _polar_frequency(p: SphericalParams) -> float:
    return theory.conical_oscillation_frequency(p.length, p.g, p.cone_angle)


def _spherical_tolerance(p: SphericalParams, dt: float) -> float:
    """RK4 phase error at the fastest rate, the polar frequency (>= Omega), x SAFETY."""
    return SAFETY * rk4_phase_error(_polar_frequency(p), dt) + FLOOR


@register
class SphericalPendulum(System):
    name = "spherical_pendulum"
    #: the cone's base circle (and the kicked case's precessing ellipse), traced by the bob
    overlays = (Trail("bob", name="bob_path", role="bob", description="the path of the bob"),)
    title = "Spherical pendulum in conical motion"
    section = "7.10"
    tags = ("pendulum", "core", "conservative")
    model_file = "pendulum/spherical.xml"
    Params = SphericalParams
    named_elements = ("pendulum", "pivot", "rod", "bob", "bob_pos", "bob_vel")
    notes = (
        "Started on the cone (theta = alpha, azimuth rate Omega = sqrt(g/(L cos alpha))) "
        "the bob keeps its tilt; kicked radially by a small theta rate, the tilt "
        "oscillates about alpha at Omega sqrt(1 + 3 cos^2 alpha) (2 sqrt(g/L) as alpha "
        "-> 0: the ellipse of a 2-D oscillator). The kick's amplitude enters the "
        "frequency at second order, kick^2. The steady cone itself is integrated "
        "exactly (to roundoff): it is a uniform rotation, which the ball joint's "
        "quaternion update reproduces at any step."
    )
    quantities = (
        Quantity(
            "conical_rate",
            "rad/s",
            "azimuth rate on the cone (fit)",
            "relative",
            _spherical_tolerance,
            "RK4 phase error at the polar frequency, x SAFETY (at the defaults the cone "
            "is reproduced to round-off, 8e-15, but not everywhere: 1.1e-7 at $L$ = 6.8 m, "
            "$\\alpha$ = 0.9 rad)",
        ),
        Quantity(
            "tilt_deviation",
            "rad",
            "$\\max |\\theta - \\alpha|$ on the cone",
            "absolute",
            lambda p, dt: SAFETY * p.cone_angle * rk4_phase_error(_polar_frequency(p), dt) + FLOOR,
            "the cone is an equilibrium in the rotating frame: RK4's local errors "
            "excite a polar oscillation of relative size $(\\omega h)^4/120$, x SAFETY",
        ),
        Quantity(
            "oscillation_frequency",
            "rad/s",
            "polar oscillation about the cone",
            "relative",
            lambda p, dt: _spherical_tolerance(p, dt) + SAFETY * p.kick**2,
            "RK4 phase error x SAFETY, plus the kick's second-order shift, "
            "$\\mathrm{SAFETY}\\, \\mathrm{kick}^2$",
        ),
    )
    # Not the conical rate: steady conical motion is a uniform rotation about the vertical,
    # which MuJoCo's ball joint (quaternion exponential map, zero qacc in the body frame)
    # integrates exactly; its error sits at roundoff (1e-14) at every step.
    convergence = Convergence(
        "oscillation_frequency", factors=(4.0, 2.0, 1.0, 0.5), expected_order=4.0
    )

    def edit(self, spec: mujoco.MjSpec, p: SphericalParams) -> None:
        edit_simple_pendulum(spec, p.length, p.mass, p.g)

    def timestep(self, p: SphericalParams) -> float:
        # 1/100 of the polar period: the fastest rate in the motion
        return 2 * math.pi / _polar_frequency(p) / 100

    def duration(self, p: SphericalParams) -> float:
        return p.oscillations * 2 * math.pi / _polar_frequency(p)

    def initial_states(self, data: mujoco.MjData, p: SphericalParams) -> Iterator[None]:
        """Bob at azimuth +y tilted by alpha (a rotation about x); angular velocity Omega
        about the vertical, plus (second case) a polar rate kick * w about x. A ball joint's
        qvel is the angular velocity in the body's own frame: rotate the world vector."""
        rate = theory.conical_rate(p.length, p.g, p.cone_angle)
        quat = np.array([math.cos(p.cone_angle / 2), math.sin(p.cone_angle / 2), 0, 0])
        rotation = np.empty(9)
        mujoco.mju_quat2Mat(rotation, quat)
        rotation = rotation.reshape(3, 3)
        for polar_rate in (0.0, p.kick * _polar_frequency(p)):
            data.joint("pivot").qpos = quat
            data.joint("pivot").qvel = rotation.T @ np.array([polar_rate, 0.0, rate])
            yield

    def _angles(self, traj: Trajectory, p: SphericalParams):
        pos, vel = traj.sensor("bob_pos"), traj.sensor("bob_vel")
        theta = np.arccos(np.clip(-pos[:, 2] / p.length, -1, 1))
        theta_rate = vel[:, 2] / (p.length * np.sin(theta))
        return theta, theta_rate, np.arctan2(pos[:, 1], pos[:, 0])

    def measure(self, trajectories: list[Trajectory], p: SphericalParams) -> dict[str, float]:
        cone, kicked = trajectories
        theta, _, azimuth = self._angles(cone, p)
        theta_k, theta_rate_k, _ = self._angles(kicked, p)
        upward = measure.crossings(
            kicked.time, theta_k, theta_rate_k, level=p.cone_angle, direction=+1
        )
        return {
            "conical_rate": measure.rate(cone.time, azimuth),
            "tilt_deviation": float(np.max(np.abs(theta - p.cone_angle))),
            "oscillation_frequency": 2 * math.pi / measure.period(upward),
        }

    def predict(self, p: SphericalParams) -> dict[str, float]:
        return {
            "conical_rate": theory.conical_rate(p.length, p.g, p.cone_angle),
            "tilt_deviation": 0.0,
            "oscillation_frequency": _polar_frequency(p),
        }


# ---- double pendulum ---------------------------------------------------------------------


@dataclass(frozen=True)
class DoubleParams:
    upper_length: float = param(1.0, unit="m", min=0.05, max=10.0, description="l1")
    lower_length: float = param(1.0, unit="m", min=0.05, max=10.0, description="l2")
    upper_mass: float = param(1.0, unit="kg", min=0.01, max=100.0, description="m1")
    lower_mass: float = param(1.0, unit="kg", min=0.01, max=100.0, description="m2")
    g: float = param(9.81, unit="m/s^2", min=0.1, max=100.0, description="gravity g")
    amplitude: float = param(
        1e-4,
        unit="rad",
        min=1e-5,
        max=1e-2,
        description="small release angle of the upper rod (modes case)",
        state=True,
    )
    large_amplitude: float = param(
        2.0, unit="rad", min=0.1, max=3.0, description="release angle of both rods (energy case)"
    )
    mode_amplitude: float = param(
        0.1,
        unit="rad",
        min=1e-3,
        max=0.3,
        description="upper rod's angle in the mode-shape releases (cases 3, 4: each mode alone)",
        state=True,
    )
    slow_periods: float = param(
        20.0, unit="1", min=5.0, max=200.0, description="slow-mode periods simulated", state=True
    )


def _modes(p: DoubleParams) -> tuple[np.ndarray, np.ndarray]:
    return theory.double_normal_modes(
        p.upper_mass, p.lower_mass, p.upper_length, p.lower_length, p.g
    )


def _double_fast_rate(p: DoubleParams) -> float:
    """A bound on the fastest rate of either case, rad/s.

    The modes case: the fast mode. The large-amplitude case is chaotic and a light bob can
    be whipped far faster than any mode (with m2 = 20 m1 the upper rod reaches 33 rad/s
    against a fast mode of 20). Energy bounds it: no bob's kinetic energy exceeds the
    energy above rest, E = (m1 + m2) g l1 (1 - cos a) + m2 g l2 (1 - cos a), so
    v_i <= sqrt(2 E / m_i), the upper rod turns at most v1/l1 and the elbow at most
    (v1 + v2)/l2 + v1/l1.
    """
    fast = float(_modes(p)[0][1])
    drop = 1 - math.cos(p.large_amplitude)
    energy = (
        ((p.upper_mass + p.lower_mass) * p.upper_length + p.lower_mass * p.lower_length)
        * p.g
        * drop
    )
    v1, v2 = (math.sqrt(2 * energy / m) for m in (p.upper_mass, p.lower_mass))
    elbow = (v1 + v2) / p.lower_length + v1 / p.upper_length
    return max(fast, elbow)


def _double_frequency_tolerance(p: DoubleParams, dt: float) -> float:
    """SAFETY x (RK4 phase error at the fast mode + the amplitude's second-order shift).

    A pendulum's period grows by A^2/16 at amplitude A (7.10); here A is the largest rod
    angle of the small motion, theta0 max(1, |theta2/theta1| of either mode) (the lower
    rod swings up to 1.41 theta0 at the defaults), so the shift is at most A^2/16."""
    omegas, shapes = _modes(p)
    largest = p.amplitude * max(1.0, float(np.max(np.abs(shapes))))
    return SAFETY * (rk4_phase_error(float(omegas[1]), dt) + largest**2 / 16) + FLOOR


@register
class DoublePendulum(System):
    name = "double_pendulum"
    #: the view shows the large-amplitude release (case 2): the modes case moves 1e-4 rad
    view_case = 1
    #: the page offers every case; cases 3 and 4 release each normal mode alone at a
    #: visible small amplitude (0.1 rad: the period shifts by $A^2/16$ = 6e-4), so the
    #: mode shapes can be watched: rods in step (slow), in opposition (fast)
    #: both joints: in step (slow mode) or in opposition (fast mode), the elbow's angle
    #: being the lower rod's relative to the upper
    view_plot = Plot("joint", ("shoulder", "elbow"), "shoulder and elbow angles")
    view_cases = (
        "small release of the upper rod: both modes (1e-4 rad, measured)",
        "large release of both rods: chaotic (energy measured)",
        "slow mode alone: the rods swing in step",
        "fast mode alone: the rods swing in opposition",
    )
    overlays = (
        Trail("upper_bob", name="upper_path", role="bob", description="the upper bob's path"),
        Trail(
            "lower_bob", name="lower_path", role="bob_secondary", description="the lower bob's path"
        ),
    )
    title = "Double pendulum: normal modes and energy"
    section = "9.4"
    tags = ("pendulum", "core", "conservative", "modes")
    model_file = "pendulum/double.xml"
    Params = DoubleParams
    named_elements = (
        "upper",
        "lower",
        "shoulder",
        "elbow",
        "upper_bob",
        "lower_bob",
        "upper_pos",
        "upper_vel",
        "lower_pos",
        "lower_vel",
    )
    notes = (
        "Released from a small angle of the upper rod alone, the motion is a sum of "
        "the two normal modes; a two-frequency fit gives their frequencies and, from "
        "each component's amplitudes, the mode shapes theta2/theta1. Released from a "
        "large angle the motion is chaotic; only the energy is predicted (constant)."
    )
    quantities = (
        Quantity(
            "slow_mode_frequency",
            "rad/s",
            "first normal mode",
            "relative",
            _double_frequency_tolerance,
            "SAFETY x (RK4 phase error $(\\omega_2 h)^4/120$ at the fast mode, plus the "
            "amplitude's period shift $A^2/16$, A the largest rod angle)",
        ),
        Quantity(
            "fast_mode_frequency",
            "rad/s",
            "second normal mode",
            "relative",
            _double_frequency_tolerance,
            "SAFETY x (RK4 phase error $(\\omega_2 h)^4/120$ at the fast mode, plus the "
            "amplitude's period shift $A^2/16$, A the largest rod angle)",
        ),
        Quantity(
            "slow_mode_shape",
            "1",
            "$\\theta_2/\\theta_1$ in the first mode",
            "relative",
            lambda p, dt: 2 * _double_frequency_tolerance(p, dt),
            "shapes come from the same fit: twice the frequencies' tolerance",
        ),
        Quantity(
            "fast_mode_shape",
            "1",
            "$\\theta_2/\\theta_1$ in the second mode",
            "relative",
            lambda p, dt: 2 * _double_frequency_tolerance(p, dt),
            "shapes come from the same fit: twice the frequencies' tolerance",
        ),
        Quantity(
            "energy_drift",
            "1",
            "max |E - E0| / |E0 - E_rest| at large amplitude",
            "absolute",
            lambda p, dt: (
                round(DoublePendulum().duration(p) / dt) * (_double_fast_rate(p) * dt) ** 5 / 120
                + FLOOR
            ),
            f"{BOUND} RK4's local error $(W h)^5/120$ per step at W, an energy bound on "
            "the fastest rate (27 rad/s at the defaults against a fast mode of 5.8 rad/s, "
            "so $(W/\\omega_2)^5$ = 2400x a typical step's), added without cancellation "
            "over the N steps (a chaotic motion has no oscillator's $h^6$); measured "
            "1.3e-7 against 1.9e-4 at the defaults, and it falls as $h^{4.5}$. Not a bound "
            "everywhere: with a light upper bob (m1 = 0.01 kg) the drift is 20x over it",
        ),
    )
    # The fast mode: the energy drift of a chaotic motion has no clean power law, and the
    # slow mode's error sits near the fit's floor sooner.
    convergence = Convergence(
        "fast_mode_frequency", factors=(8.0, 4.0, 2.0, 1.0), expected_order=4.0
    )

    def edit(self, spec: mujoco.MjSpec, p: DoubleParams) -> None:
        _gravity(spec, p.g)
        l1, l2 = p.upper_length, p.lower_length
        for body, length, mass in (("upper", l1, p.upper_mass), ("lower", l2, p.lower_mass)):
            spec.body(body).ipos = [0, 0, -length]
            spec.body(body).mass = mass
            spec.geom(f"{body}_rod").fromto = [0, 0, 0, 0, 0, -length]
            spec.geom(f"{body}_bob").pos = [0, 0, -length]
            spec.site(f"{body}_bob").pos = [0, 0, -length]
        spec.body("lower").pos = [0, 0, -l1]

    def timestep(self, p: DoubleParams) -> float:
        # 1/100 of the fastest rate's period
        return 2 * math.pi / _double_fast_rate(p) / 100

    def duration(self, p: DoubleParams) -> float:
        return p.slow_periods * 2 * math.pi / float(_modes(p)[0][0])

    def initial_states(self, data: mujoco.MjData, p: DoubleParams) -> Iterator[None]:
        data.joint("shoulder").qpos = p.amplitude
        yield
        # both rods at the same absolute angle: the elbow's relative angle is zero
        data.joint("shoulder").qpos = p.large_amplitude
        yield
        # each mode alone, for the view: theta1 = A, theta2 = shape A (absolute angles), so
        # the elbow's relative angle is (shape - 1) A
        _, shapes = _modes(p)
        for mode in (0, 1):
            data.joint("shoulder").qpos = p.mode_amplitude
            data.joint("elbow").qpos = (float(shapes[1, mode]) - 1.0) * p.mode_amplitude
            yield

    def measure(self, trajectories: list[Trajectory], p: DoubleParams) -> dict[str, float]:
        small, large = trajectories[:2]  # cases 3 and 4 (the modes alone) are the view's
        theta1 = small.named.qpos["shoulder"]
        theta2 = theta1 + small.named.qpos["elbow"]
        omegas, amplitudes = measure.frequencies(small.time, np.stack([theta1, theta2], 1), 2)
        energy = self._energy(large, p)
        rest = -(p.upper_mass + p.lower_mass) * p.g * p.upper_length - p.lower_mass * p.g * (
            p.upper_length + p.lower_length
        )
        return {
            "slow_mode_frequency": float(omegas[0]),
            "fast_mode_frequency": float(omegas[1]),
            "slow_mode_shape": float(amplitudes[0, 1] / amplitudes[0, 0]),
            "fast_mode_shape": float(amplitudes[1, 1] / amplitudes[1, 0]),
            "energy_drift": float(np.max(np.abs(energy - energy[0])) / abs(energy[0] - rest)),
        }

    @staticmethod
    def _energy(traj: Trajectory, p: DoubleParams) -> np.ndarray:
        """Kinetic plus potential energy of the two bobs from their site sensors."""
        energy = np.zeros(traj.time.size)
        for body, mass in (("upper", p.upper_mass), ("lower", p.lower_mass)):
            pos, vel = traj.sensor(f"{body}_pos"), traj.sensor(f"{body}_vel")
            energy += 0.5 * mass * np.sum(vel**2, axis=1) + mass * p.g * pos[:, 2]
        return energy

    def predict(self, p: DoubleParams) -> dict[str, float]:
        omegas, shapes = _modes(p)
        return {
            "slow_mode_frequency": float(omegas[0]),
            "fast_mode_frequency": float(omegas[1]),
            "slow_mode_shape": float(shapes[1, 0]),
            "fast_mode_shape": float(shapes[1, 1]),
            "energy_drift": 0.0,
        }
