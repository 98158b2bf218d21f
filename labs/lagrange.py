"""Chapter 9 as labs: Lagrange's equations, principal modes, small oscillations, Hamilton.

Housner & Hudson 9.1-9.16: the bead on a spinning hoop (equilibria and their bifurcation,
small oscillations), coupled pendulums (two principal modes and their beats), a chain of
three masses and springs (K phi = w^2 M phi against the simulated spectrum, orthogonality,
MuJoCo's own mass matrix), the undamped vibration absorber, and the pendulum's phase
portrait in Hamilton's variables with Liouville's conserved area.

Every model here is integrated with RK4. Tolerances follow labs/pendulum.py: for an
oscillator of angular frequency w the RK4 step has the relative frequency error
(w h)^4 / 120 and loses (w h)^6 / 72 of the energy a step; the safety factor SAFETY = 5
(labs/engine/tolerance.py) covers the measurement and the higher harmonics. Two facts of
RK4 on a *linear* system
x' = A x make some tolerances tighter than that: its step is the polynomial R(hA), so it
keeps every eigenvector of A (the simulated mode shapes of the chain are exact, only the
frequencies move), and a start on an invariant subspace (the absorber's steady motion)
stays on it.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np
from scipy import linalg as scipy_linalg

from analytic import lagrange as theory
from analytic import pendulum as pendulum_theory
from labs.engine import measure
from labs.engine.errors import InputError
from labs.engine.overlays import Ghost, Trail
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import BOUND, EPS, FLOOR, SAFETY, rk4_energy_drift, rk4_phase_error
from labs.pendulum.common import edit_simple_pendulum


def _cases(trajectories: list, count: int) -> list:
    if len(trajectories) != count:
        raise ValueError(f"expected {count} cases, got {len(trajectories)}")
    return trajectories


#: samples handed to measure.frequencies: its least-squares fit costs in proportion to
#: them, and a noise-free sum of sinusoids fixes its frequencies as well from a couple of
#: thousand samples as from all, provided each period keeps SAMPLES_PER_PERIOD of them
FIT_SAMPLES = 2000
SAMPLES_PER_PERIOD = 20


def _chain_shape_gap(p: Any, simulated: np.ndarray) -> float:
    """max |phi_sim - phi| over the modes (either sign of each unit shape): the simulated
    shapes (columns) against the closed-form ones."""
    _, predicted = _chain_modes(p)
    return float(
        max(
            min(
                np.max(np.abs(simulated[:, j] - predicted[:, j])),
                np.max(np.abs(simulated[:, j] + predicted[:, j])),
            )
            for j in range(simulated.shape[1])
        )
    )


def _chain_mass_gap(p: Any, mass: np.ndarray) -> float:
    """max |M_mujoco - M| / max |M|: MuJoCo's mass matrix against the closed form."""
    analytic, _ = _chain_matrices(p)
    return float(np.max(np.abs(mass - analytic)) / np.max(np.abs(analytic)))


def _fit_frequencies(
    t: np.ndarray, signals: np.ndarray, count: int, fastest: float
) -> tuple[np.ndarray, np.ndarray]:
    """measure.frequencies on every k-th sample: k = n / FIT_SAMPLES, but no more than
    keeps SAMPLES_PER_PERIOD samples in a period of the fastest frequency (rad/s)."""
    per_period = 2 * math.pi / (fastest * (t[1] - t[0]))
    stride = max(1, min(math.ceil(t.size / FIT_SAMPLES), int(per_period / SAMPLES_PER_PERIOD)))
    return measure.frequencies(t[::stride], signals[::stride], count)


def _leading(inside: np.ndarray) -> slice:
    """The samples before ``inside`` first turns False (the first stretch only)."""
    outside = np.flatnonzero(~inside)
    return slice(0, int(outside[0]) if outside.size else inside.size)


def _frequency_from_crossings(
    t: np.ndarray, x: np.ndarray, rate: np.ndarray, level: float = 0.0
) -> float:
    """2 pi / period from upward crossings of ``level`` (Hermite, O(dt^4))."""
    return 2 * math.pi / measure.period(measure.crossings(t, x, rate, level=level, direction=1))


# ==== bead on a spinning hoop (9.1-9.3) ===================================================

#: the spin joint's armature over m R^2: the bead's reaction changes the spin by at most
#: the inverse (the hoop is "driven" at constant rate, FIDELITY "Rotating bases")
HOOP_ARMATURE_RATIO = 1e9
#: the bead's own inertia over m R^2 (a point mass; MuJoCo wants a positive inertia, at
#: least mjMINVAL = 1e-15 kg m^2): it scales theta'' by 1 - (this), see _hoop_inertia_floor
HOOP_INERTIA_FLOOR = 1e-12
HOOP_MIN_INERTIA = 2e-15
HOOP_STEPS_PER_PERIOD = 100
HOOP_SEGMENTS = 36


@dataclass(frozen=True)
class HoopParams:
    radius: float = param(0.2, unit="m", min=0.02, max=5.0, description="hoop radius R")
    mass: float = param(0.01, unit="kg", min=1e-4, max=10.0, description="bead mass m")
    g: float = param(9.81, unit="m/s^2", min=0.1, max=100.0, description="gravity g")
    spin_ratio: float = param(
        1.5,
        unit="1",
        min=1.05,
        max=5.0,
        description="fast spin w / sqrt(g/R), above the bifurcation: "
        "the bead oscillates about the off-axis equilibrium",
    )
    slow_spin_ratio: float = param(
        0.5,
        unit="1",
        min=0.0,
        max=0.95,
        description="slow spin w / sqrt(g/R), below the "
        "bifurcation: the bead oscillates about the "
        "bottom",
    )
    amplitude: float = param(
        1e-6,
        unit="rad",
        min=1e-7,
        max=0.2,
        state=True,
        description="release offset from each equilibrium",
    )
    periods: float = param(
        6.0,
        unit="1",
        min=2.0,
        max=50.0,
        state=True,
        description="periods of the slower oscillation simulated",
    )


def _hoop_bead_inertia(p: HoopParams) -> float:
    return max(HOOP_INERTIA_FLOOR * p.mass * p.radius**2, HOOP_MIN_INERTIA)


def _hoop_inertia_floor(p: HoopParams) -> float:
    """The bead's inertia over m R^2: the relative change it makes to theta''."""
    return _hoop_bead_inertia(p) / (p.mass * p.radius**2)


def _hoop_spins(p: HoopParams) -> tuple[float, float]:
    critical = theory.hoop_critical_spin(p.radius, p.g)
    return p.spin_ratio * critical, p.slow_spin_ratio * critical


def _hoop_frequencies(p: HoopParams) -> tuple[float, float]:
    fast, slow = _hoop_spins(p)
    return (
        theory.hoop_off_axis_frequency(p.radius, p.g, fast),
        theory.hoop_bottom_frequency(p.radius, p.g, slow),
    )


def _hoop_frequency_tolerance(p: HoopParams, dt: float, case: int) -> float:
    """RK4 phase error x SAFETY + twice the Lindstedt shift at the release amplitude and
    its a^4 terms (the book's frequency is the amplitude -> 0 limit) + the bead's inertia
    floor."""
    fast, slow = _hoop_spins(p)
    omega = _hoop_frequencies(p)[case]
    spin = (fast, slow)[case]
    theta0 = theory.hoop_off_axis_angle(p.radius, p.g, fast) if case == 0 else 0.0
    shift = (
        abs(theory.hoop_amplitude_shift(p.radius, p.g, spin, theta0, p.amplitude))
        + theory.hoop_fourth_order_bound(p.radius, p.g, spin, theta0, p.amplitude)
    ) / omega
    return SAFETY * rk4_phase_error(omega, dt) + 2 * shift + _hoop_inertia_floor(p) + FLOOR


#: degree of the polynomial fitted to theta''(theta): its remainder goes as amplitude^8
HOOP_FIT_DEGREE = 7


def _hoop_fit_remainder(p: HoopParams, case: int) -> float:
    """Bound on the fit's error in the root (rad) or the slope (relative): f's derivatives
    are O(w^2), so the degree-7 remainder is about w^2 a^8 / 8!, and a root moves by that
    over the slope Omega^2."""
    spin = _hoop_spins(p)[case]
    omega = _hoop_frequencies(p)[case]
    return (max(spin, omega) / omega) ** 2 * p.amplitude**8 / math.factorial(8)


def _equilibrium_from_accelerations(
    theta: np.ndarray, theta_acc: np.ndarray
) -> tuple[float, float]:
    """The root of theta''(theta) and the slope there, from the simulated points.

    With the spin steady, theta'' is a function of theta alone, so the points
    (theta_k, theta''_k) of the run trace it: a Chebyshev series of degree 7 fitted
    through them (on the swing's range) has its root at the equilibrium whatever the
    integrator does, and its slope there is -Omega^2, MuJoCo's own linearization.
    """
    fit = np.polynomial.Chebyshev.fit(theta, theta_acc, HOOP_FIT_DEGREE)
    roots = fit.roots()
    real = roots[np.abs(roots.imag) < 1e-9].real
    centre = float(np.mean(theta))
    root = float(real[np.argmin(np.abs(real - centre))])
    return root, float(fit.deriv()(root))


#: the unstable bottom is read while |theta| is below this (rad), or 10 release offsets,
#: before it runs away
GROWTH_WINDOW = 1e-3
#: degree of the series in theta^2 fitted to theta''/theta there
GROWTH_FIT_DEGREE = 6


def _growth_window(p: HoopParams) -> float:
    return max(GROWTH_WINDOW, 10 * p.amplitude)


def _growth_fit_remainder(p: HoopParams) -> float:
    """Relative bound on the fitted slope: theta''/theta's series in theta^2 has
    coefficients ~ w^2 / (2n + 1)!, so the degree-6 remainder over the window is about
    w^2 window^14 / 15!, over lambda^2."""
    fast, _ = _hoop_spins(p)
    growth = theory.hoop_bottom_growth_rate(p.radius, p.g, fast)
    return (fast / growth) ** 2 * _growth_window(p) ** 14 / math.factorial(15)


def _growth_stiffness(theta: np.ndarray, theta_acc: np.ndarray, window: float) -> float:
    """d theta''/d theta at the bottom (1/s^2), from the run's points while |theta| is
    below ``window``: theta'' is odd in theta, so theta''/theta is a series in theta^2
    whose value at 0 is the slope (a Chebyshev fit of degree 6 in theta^2)."""
    early = _leading(np.abs(theta) <= window)
    theta, theta_acc = theta[early], theta_acc[early]
    fit = np.polynomial.Chebyshev.fit(
        theta**2, theta_acc / theta, GROWTH_FIT_DEGREE, domain=[0.0, window**2]
    )
    return float(fit(0.0))


@register
class SpinningHoop(System):
    name = "spinning_hoop"
    title = "Bead on a spinning hoop: equilibria, bifurcation, small oscillations"
    section = "9.1-9.3"
    tags = ("lagrange", "small oscillations", "bifurcation", "conservative")
    model_file = "lagrange/hoop.xml"
    Params = HoopParams
    named_elements = (
        "hoop",
        "spin",
        "bead_arm",
        "bead",
        "axle",
        "theta",
        "theta_rate",
        "spin_rate",
        "bead_angacc",
        "hoop_yaxis",
        "bead_pos",
    )
    overlays = (
        Trail(
            site="bead",
            name="bead_path",
            role="bob",
            description="the bead's path in space: a curve on the spinning hoop",
        ),
        Ghost(
            "linear_ghost",
            role="marker",
            opacity=0.3,
            description="steady spin and the linearized oscillation about theta0",
        ),
    )
    notes = (
        "A bead slides without friction on a hoop of radius R turning at a constant "
        "rate w about its vertical diameter. Lagrange's equation "
        "theta'' = sin(theta) (w^2 cos(theta) - g/R) has the equilibria theta = 0 and pi, "
        "and cos(theta0) = g/(w^2 R) once w^2 > g/R: at w_c = sqrt(g/R) the bottom "
        "loses its stability to the off-axis pair (a pitchfork bifurcation). Small "
        "oscillations: Omega^2 = g/R - w^2 about the bottom, Omega = w sin(theta0) about "
        "theta0; above w_c the bottom is unstable, theta ~ cosh(lambda t), "
        "lambda^2 = w^2 - g/R. Three cases run in one rollout: a fast spin (spin_ratio) "
        "with the bead released near theta0 (the case the 3-D view shows), a slow spin "
        "(slow_spin_ratio) with it released near the bottom, and the fast spin with it "
        "released near the bottom, from which it runs away to theta0. The hoop's "
        "constant rate is a spin hinge with an armature of "
        "1e9 m R^2 (the reaction changes w by < 1e-9), not a mocap body, which would "
        "carry no velocity into the dynamics. The equilibrium is measured as the root of "
        "MuJoCo's theta''(theta) along the run, which does not depend on the amplitude; "
        "the frequencies from the period, at an amplitude (1e-6 rad) small enough that "
        "the nonlinear shift (Lindstedt, ~amplitude^2) is below 1e-10. Near the "
        "bifurcation Omega -> 0: the run, counted in periods, grows as 1/Omega."
    )
    quantities = (
        Quantity(
            "bottom_growth_rate",
            "1/s",
            "lambda = sqrt(w^2 - g/R): the bottom above "
            "the bifurcation, theta ~ cosh(lambda t), from MuJoCo's linearization",
            "relative",
            lambda p, dt: (
                SAFETY
                * (_hoop_inertia_floor(p) + 1 / HOOP_ARMATURE_RATIO + _growth_fit_remainder(p))
                + 1e-9
            ),
            f"{BOUND} independent of the integrator (theta'' at each state); the inertia "
            "floor and the fit's remainder x SAFETY, and 1e-9 for the round-off of a slope "
            "fitted over 1e-6 to 1e-3 rad, a few $\\epsilon/10^{-6}$ at worst (the fit "
            "averages it: measured 3e-12 at the defaults)",
        ),
        Quantity(
            "equilibrium_angle",
            "rad",
            "off-axis equilibrium theta0, root of theta''",
            "absolute",
            lambda p, dt: (
                SAFETY
                * (_hoop_inertia_floor(p) + 2 / HOOP_ARMATURE_RATIO + _hoop_fit_remainder(p, 0))
                + FLOOR
            ),
            "independent of the integrator (theta'' is evaluated at each state); the "
            "spin's change by the reaction, 2 cot(theta0) dw/w with dw/w < 1e-9, and "
            "the degree-7 fit's remainder w^2 a^8/(8! Omega^2), x SAFETY",
        ),
        Quantity(
            "off_axis_frequency",
            "rad/s",
            "Omega = w sin(theta0), from the period",
            "relative",
            lambda p, dt: _hoop_frequency_tolerance(p, dt, 0),
            "RK4 phase error 5 (Omega h)^4/120, plus twice the Lindstedt shift at the "
            "release amplitude",
        ),
        Quantity(
            "bottom_frequency",
            "rad/s",
            "Omega = sqrt(g/R - w^2) at the slow spin",
            "relative",
            lambda p, dt: _hoop_frequency_tolerance(p, dt, 1),
            "RK4 phase error 5 (Omega h)^4/120, plus twice the Lindstedt shift",
        ),
        Quantity(
            "critical_spin",
            "rad/s",
            "w_c = sqrt(-dtheta''/dtheta at the bottom + "
            "w_slow^2), from MuJoCo's linearization at the slow spin",
            "relative",
            lambda p, dt: (
                SAFETY
                * (_hoop_inertia_floor(p) + 1 / HOOP_ARMATURE_RATIO + _hoop_fit_remainder(p, 1))
                + 1e-9
            ),
            f"{BOUND} independent of the integrator; the inertia floor and the fit's "
            "remainder, x SAFETY, and 1e-9 for the round-off of a slope fitted over +-1e-6 "
            "rad, a few $\\epsilon/10^{-6}$ at worst (the fit averages it: measured "
            "2e-12 at the defaults)",
        ),
    )
    convergence = Convergence(
        "off_axis_frequency", factors=(2.0, 1.0, 0.5, 0.25), expected_order=4.0
    )

    def edit(self, spec: mujoco.MjSpec, p: HoopParams) -> None:
        spec.option.gravity = [0.0, 0.0, -p.g]
        arm = spec.body("bead_arm")
        arm.mass = p.mass
        arm.ipos = [0, 0, -p.radius]
        arm.inertia = [_hoop_bead_inertia(p)] * 3
        spec.geom("bead").pos = [0, 0, -p.radius]
        spec.geom("bead").size = [0.06 * p.radius, 0, 0]
        spec.site("bead").pos = [0, 0, -p.radius]
        spec.joint("spin").armature = HOOP_ARMATURE_RATIO * p.mass * p.radius**2
        spec.geom("axle").fromto = [0, 0, -1.5 * p.radius, 0, 0, 1.5 * p.radius]
        hoop = spec.body("hoop")
        angles = np.linspace(0, 2 * np.pi, HOOP_SEGMENTS + 1)
        for i in range(HOOP_SEGMENTS):
            a, b = angles[i], angles[i + 1]
            hoop.add_geom(
                name=f"hoop_ring_{i:02d}",
                type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                fromto=[
                    p.radius * math.sin(a),
                    0,
                    -p.radius * math.cos(a),
                    p.radius * math.sin(b),
                    0,
                    -p.radius * math.cos(b),
                ],
                size=[0.015 * p.radius, 0, 0],
                contype=0,
                conaffinity=0,
                mass=0,
                material="rod",
            )

    def timestep(self, p: HoopParams) -> float:
        # the faster of the two oscillations sets the step: RK4 phase error
        # (2 pi/100)^4/120 = 1.3e-7
        return 2 * math.pi / max(_hoop_frequencies(p)) / HOOP_STEPS_PER_PERIOD

    def duration(self, p: HoopParams) -> float:
        return p.periods * 2 * math.pi / min(_hoop_frequencies(p))

    def initial_states(self, data: mujoco.MjData, p: HoopParams) -> Iterator[None]:
        fast, slow = _hoop_spins(p)
        data.joint("spin").qvel = fast
        data.joint("bead").qpos = theory.hoop_off_axis_angle(p.radius, p.g, fast) + p.amplitude
        yield
        data.joint("spin").qvel = slow
        data.joint("bead").qpos = p.amplitude
        yield
        data.joint("spin").qvel = fast  # the bottom above the bifurcation: unstable
        data.joint("bead").qpos = p.amplitude
        yield

    def analytic_qpos(self, p: HoopParams, t: np.ndarray) -> np.ndarray:
        """Case 0: phi = w t, theta = theta0 + offset cos(Omega t) (linearized)."""
        fast, _ = _hoop_spins(p)
        theta0 = theory.hoop_off_axis_angle(p.radius, p.g, fast)
        omega = _hoop_frequencies(p)[0]
        return np.stack([fast * t, theta0 + p.amplitude * np.cos(omega * t)], axis=1)

    def time_history(self, trajectories: list, p: HoopParams) -> dict:
        steady, _, unstable = trajectories[:3]
        fast, _ = _hoop_spins(p)
        early = _leading(np.abs(unstable.sensor("theta")) < _growth_window(p))
        growth = theory.hoop_bottom_growth_rate(p.radius, p.g, fast)
        return {
            "theta_off_axis": {
                "time": steady.time,
                "simulated": steady.sensor("theta"),
                "predicted": self.analytic_qpos(p, steady.time)[:, 1],
                "unit": "rad",
            },
            "theta_unstable_bottom": {
                "time": unstable.time[early],
                "simulated": unstable.sensor("theta")[early],
                "predicted": p.amplitude * np.cosh(growth * unstable.time[early]),
                "unit": "rad",
            },
        }

    def measure(self, trajectories: list, p: HoopParams) -> dict[str, float]:
        results = []
        trajectories = _cases(trajectories, 3)
        for traj in trajectories[:2]:
            theta, rate = traj.sensor("theta"), traj.sensor("theta_rate")
            theta_acc = np.sum(traj.sensor("bead_angacc") * traj.sensor("hoop_yaxis"), axis=1)
            equilibrium, slope = _equilibrium_from_accelerations(theta, theta_acc)
            frequency = _frequency_from_crossings(traj.time, theta, rate, level=equilibrium)
            results.append((equilibrium, slope, frequency))
        # the slow case's spin as the run kept it (the hoop's joint rate, nearly constant
        # under its armature)
        slow = float(np.mean(trajectories[1].sensor("spin_rate")))
        unstable = trajectories[2]
        return {
            "bottom_growth_rate": math.sqrt(
                _growth_stiffness(
                    unstable.sensor("theta"),
                    np.sum(unstable.sensor("bead_angacc") * unstable.sensor("hoop_yaxis"), axis=1),
                    _growth_window(p),
                )
            ),
            "equilibrium_angle": results[0][0],
            "off_axis_frequency": results[0][2],
            "bottom_frequency": results[1][2],
            "critical_spin": math.sqrt(-results[1][1] + slow**2),
        }

    def predict(self, p: HoopParams) -> dict[str, float]:
        fast, _ = _hoop_spins(p)
        off_axis, bottom = _hoop_frequencies(p)
        return {
            "bottom_growth_rate": theory.hoop_bottom_growth_rate(p.radius, p.g, fast),
            "equilibrium_angle": theory.hoop_off_axis_angle(p.radius, p.g, fast),
            "off_axis_frequency": off_axis,
            "bottom_frequency": bottom,
            "critical_spin": theory.hoop_critical_spin(p.radius, p.g),
        }


# ==== coupled pendulums (9.4-9.5) =========================================================

COUPLED_STEPS_PER_PERIOD = 100
#: the weakest coupling k a^2 / (m g L) accepted: the beat then lasts about 1000 swings
MIN_COUPLING = 1e-3


@dataclass(frozen=True)
class CoupledParams:
    length: float = param(1.0, unit="m", min=0.1, max=10.0, description="rod length L")
    mass: float = param(1.0, unit="kg", min=0.01, max=100.0, description="each bob's mass m")
    g: float = param(9.81, unit="m/s^2", min=0.1, max=100.0, description="gravity g")
    spring_stiffness: float = param(
        2.0, unit="N/m", min=1e-3, max=1e4, description="coupling spring k"
    )
    spring_height: float = param(
        0.5,
        unit="m",
        min=0.01,
        max=10.0,
        description="distance a from the pivots down to the spring (at most L)",
    )
    separation: float = param(
        0.5,
        unit="m",
        min=0.05,
        max=5.0,
        description="distance d between the pivots (the spring's rest length)",
    )
    amplitude: float = param(
        1e-5,
        unit="rad",
        min=1e-7,
        max=0.3,
        state=True,
        description="release angle A of the first pendulum",
    )
    beats: float = param(
        2.0, unit="1", min=1.5, max=20.0, state=True, description="beat periods simulated"
    )
    view_amplitude: float = param(
        0.15,
        unit="rad",
        min=0.0,
        max=0.5,
        state=True,
        description="release angle of the first case, a beat drawn "
        "at a visible amplitude for the 3-D view (not "
        "measured)",
    )


def _coupling(p: CoupledParams) -> float:
    return p.spring_stiffness * p.spring_height**2 / (p.mass * p.g * p.length)


def _coupled_omegas(p: CoupledParams) -> tuple[float, float]:
    return theory.coupled_mode_frequencies(
        p.mass, p.length, p.g, p.spring_stiffness, p.spring_height
    )


def _coupled_shifts(p: CoupledParams) -> tuple[float, float]:
    return theory.coupled_amplitude_shifts(
        p.mass, p.length, p.g, p.spring_stiffness, p.spring_height, p.amplitude
    )


def _mode_tolerance(p: CoupledParams, dt: float, mode: int) -> float:
    omega = _coupled_omegas(p)[mode]
    return SAFETY * rk4_phase_error(omega, dt) + 2 * abs(_coupled_shifts(p)[mode]) / omega + FLOOR


def _beat_tolerance(p: CoupledParams, dt: float) -> float:
    """Relative error of 2 pi / (w2 - w1). RK4 moves each w by w (w h)^4/120, so the
    difference by about 5 (w2 h)^4/120 (w2 - w1): not amplified by the weak coupling.
    The amplitude shifts are: their difference over w2 - w1, bounded by the sum, x2.

    In the beat both modes run at once, and the spring couples them at fourth order: with
    u, v the in-phase and opposed angles, its energy 2 k a^2 v^2 (1 - u^2) softens each
    mode by the other's amplitude (A/2 each): w1^2 - c A^2/4 and w2^2 - c A^2/4,
    c = k a^2/(m L^2), so w2 - w1 moves by c A^2/8 (1/w1 - 1/w2) and the beat period by
    c A^2/(8 w1 w2) of itself. That is the coupling k a^2/(m g L) times A^2 w1/(8 w2):
    measured 4.7e-6, 4.9e-5 and 5.2e-4 where this gives 4.9e-6, 4.9e-5 and 4.9e-4 (strong
    coupling, w2/w1 = 256, k a^2/(m g L) A^2 = 0.01, 0.1, 1). Twice it, as the shifts."""
    w1, w2 = _coupled_omegas(p)
    s1, s2 = _coupled_shifts(p)
    c = p.spring_stiffness * p.spring_height**2 / (p.mass * p.length**2)
    cross = c * p.amplitude**2 / (8 * w1 * w2)
    return (
        SAFETY * 5 * rk4_phase_error(w2, dt)
        + 2 * (abs(s1) + abs(s2)) / (w2 - w1)
        + 2 * cross
        + FLOOR * w2 / (w2 - w1)
    )


@register
class CoupledPendulums(System):
    name = "coupled_pendulums"
    title = "Coupled pendulums: principal modes and beats"
    section = "9.4-9.5"
    tags = ("lagrange", "modes", "beats", "conservative")
    model_file = "lagrange/coupled_pendulums.xml"
    Params = CoupledParams
    named_elements = (
        "left",
        "right",
        "left_pivot",
        "right_pivot",
        "left_spring",
        "right_spring",
        "left_bob",
        "right_bob",
        "left_rod",
        "right_rod",
        "spring",
        "support",
        "theta_left",
        "rate_left",
        "theta_right",
        "rate_right",
        "spring_length",
    )
    overlays = (
        Trail(site="left_bob", name="left_path", role="bob"),
        Trail(site="right_bob", name="right_path", role="bob_secondary"),
        Ghost(
            "linear_ghost",
            role="marker",
            opacity=0.3,
            description="the linear beat (A/2)(cos w1 t +- cos w2 t)",
        ),
    )
    notes = (
        "Two equal pendulums joined by a spring k at a distance a below the pivots. "
        "Linearized, M = m L^2 I and K = [[m g L + k a^2, -k a^2], [-k a^2, "
        "m g L + k a^2]]: the principal modes are in phase, w1 = sqrt(g/L) (the spring "
        "idle), and in opposition, w2 = sqrt(g/L + 2 k a^2/(m L^2)). Released with one "
        "pendulum displaced, each mode carries half the motion and the energy passes "
        "to the other pendulum and back with the beat period 2 pi/(w2 - w1). Four "
        "cases run in one rollout: a beat at a visible amplitude (view_amplitude, "
        "0.15 rad) that the 3-D view shows and nothing measures (there the amplitude "
        "changes the beat period by about A^2/13, 2e-3 at 0.15 rad, measured, which would "
        "hide RK4's error), then each mode and "
        "the beat at the small measuring amplitude. The beat is measured from "
        "the zero crossings of W1 - W2, W_i = theta_i'^2 + w1 w2 theta_i^2 with the "
        "measured w1 and w2: for the linear system W1 - W2 = A^2 w1 w2 cos((w2-w1) t) "
        "exactly (a pendulum's own energy would carry a ripple at 2 w). The spring "
        "is a MuJoCo spatial tendon with its rest length at qpos0; its geometry and "
        "sin(theta) make the frequencies depend on amplitude as A^2/16 (Duffing), "
        "hence the small default amplitude. Weak coupling (the hard case: nearly equal "
        "frequencies) lengthens the beat as 1/coupling; coupling k a^2/(m g L) below "
        "1e-3 is refused."
    )
    quantities = (
        Quantity(
            "in_phase_frequency",
            "rad/s",
            "w1 = sqrt(g/L), theta1 = theta2",
            "relative",
            lambda p, dt: _mode_tolerance(p, dt, 0),
            "RK4 phase error 5 (w1 h)^4/120 plus twice the Duffing shift A^2/16",
        ),
        Quantity(
            "anti_phase_frequency",
            "rad/s",
            "w2 = sqrt(g/L + 2 k a^2/(m L^2)), theta1 = -theta2",
            "relative",
            lambda p, dt: _mode_tolerance(p, dt, 1),
            "RK4 phase error 5 (w2 h)^4/120 plus twice the Duffing shift",
        ),
        Quantity(
            "beat_period",
            "s",
            "2 pi/(w2 - w1), from the energy exchange",
            "relative",
            lambda p, dt: _beat_tolerance(p, dt),
            "RK4 moves w2 - w1 by 5 (w h)^4/120 of itself, x SAFETY; the amplitude shifts "
            "over w2 - w1, x2; the modes' cross-coupling through the spring in the beat, "
            "$c A^2/(8 \\omega_1 \\omega_2)$ with $c = k a^2/(m L^2)$, x2",
        ),
    )
    convergence = Convergence(
        "anti_phase_frequency", factors=(2.0, 1.0, 0.5, 0.25), expected_order=4.0
    )

    def check(self, p: CoupledParams) -> None:
        swing = max(p.amplitude, p.view_amplitude)
        if 2 * p.spring_height * math.sin(swing) >= p.separation:
            raise InputError(
                f"amplitude {swing:g} rad is too large for separation = {p.separation:g} m: "
                f"the spring's ends would move together by up to 2 a sin(A) = "
                f"{2 * p.spring_height * math.sin(swing):.3g} m and cross; the spring "
                "between the rods needs 2 a sin(A) < d (lower amplitude or view_amplitude, "
                "or raise separation)"
            )
        softening = _coupling(p) * p.amplitude**2 / 4
        if softening >= 1:
            raise InputError(
                f"amplitude = {p.amplitude:g} rad is too large for the coupling "
                f"k a^2/(m g L) = {_coupling(p):.3g}: in the beat the spring softens the "
                f"in-phase mode by c A^2/4 = {softening:.3g} w1^2 (c = k a^2/(m L^2)), which "
                "leaves it no stiffness (the beat grew from 0.017 to 2 rad at 2.3 w1^2); "
                f"use amplitude < {2 / math.sqrt(_coupling(p)):.3g} rad"
            )
        if p.spring_height > p.length:
            raise InputError(
                f"spring_height = {p.spring_height:g} m must be at most length = "
                f"{p.length:g} m (the spring is fixed to the rods)"
            )
        if _coupling(p) < MIN_COUPLING:
            raise InputError(
                f"spring_stiffness = {p.spring_stiffness:g} N/m gives a coupling "
                f"k a^2/(m g L) = {_coupling(p):.3g} below {MIN_COUPLING:g}: the beat would "
                f"last more than about {1 / MIN_COUPLING:.0f} swings; raise spring_stiffness "
                "or spring_height"
            )

    def edit(self, spec: mujoco.MjSpec, p: CoupledParams) -> None:
        spec.option.gravity = [0.0, 0.0, -p.g]
        for side, sign in (("left", -1.0), ("right", 1.0)):
            body = spec.body(side)
            body.pos = [sign * p.separation / 2, 0, 0]
            body.mass = p.mass
            body.ipos = [0, 0, -p.length]
            spec.geom(f"{side}_rod").fromto = [0, 0, 0, 0, 0, -p.length]
            spec.geom(f"{side}_bob").pos = [0, 0, -p.length]
            spec.site(f"{side}_bob").pos = [0, 0, -p.length]
            spec.site(f"{side}_spring").pos = [0, 0, -p.spring_height]
        spec.geom("support").size = [0.5 * p.separation + 0.15, 0.03, 0.02]
        spec.tendon("spring").stiffness = [p.spring_stiffness, 0, 0]

    def timestep(self, p: CoupledParams) -> float:
        return 2 * math.pi / _coupled_omegas(p)[1] / COUPLED_STEPS_PER_PERIOD

    def duration(self, p: CoupledParams) -> float:
        # strong coupling makes the beat shorter than a swing: keep 4 swings at least, so
        # that each mode's period has crossings to be measured from
        omega1, omega2 = _coupled_omegas(p)
        return max(p.beats * theory.beat_period(omega1, omega2), 4 * 2 * math.pi / omega1)

    def initial_states(self, data: mujoco.MjData, p: CoupledParams) -> Iterator[None]:
        # case 0, for the 3-D view (which shows the first case): a visible beat
        data.joint("left_pivot").qpos = p.view_amplitude
        yield
        for right in (p.amplitude, -p.amplitude, 0.0):  # in phase, opposed, beat
            data.joint("left_pivot").qpos = p.amplitude
            data.joint("right_pivot").qpos = right
            yield

    def analytic_qpos(self, p: CoupledParams, t: np.ndarray) -> np.ndarray:
        """Case 0 (the view's beat) as the linear theory draws it."""
        return np.stack(
            theory.coupled_beat_response(*_coupled_omegas(p), p.view_amplitude, t), axis=1
        )

    def time_history(self, trajectories: list, p: CoupledParams) -> dict:
        beat = trajectories[3]
        left, right = theory.coupled_beat_response(*_coupled_omegas(p), p.amplitude, beat.time)
        return {
            side: {
                "time": beat.time,
                "simulated": beat.sensor(f"theta_{side}"),
                "predicted": exact,
                "unit": "rad",
            }
            for side, exact in (("left", left), ("right", right))
        }

    def measure(self, trajectories: list, p: CoupledParams) -> dict[str, float]:
        _, in_phase, opposed, beat = _cases(trajectories, 4)
        omega1 = _frequency_from_crossings(
            in_phase.time, in_phase.sensor("theta_left"), in_phase.sensor("rate_left")
        )
        omega2 = _frequency_from_crossings(
            opposed.time, opposed.sensor("theta_left"), opposed.sensor("rate_left")
        )
        kappa = omega1 * omega2

        def exchange(side: str) -> np.ndarray:
            return beat.sensor(f"rate_{side}") ** 2 + kappa * beat.sensor(f"theta_{side}") ** 2

        difference = exchange("left") - exchange("right")
        # the difference varies on the beat's scale, thousands of steps: linear
        # interpolation of its zeros errs by O((dw h)^2), far below the tolerance
        times = measure.crossings(beat.time, difference)
        return {
            "in_phase_frequency": omega1,
            "anti_phase_frequency": omega2,
            "beat_period": measure.period(times, per_crossing=0.5),
        }

    def predict(self, p: CoupledParams) -> dict[str, float]:
        omega1, omega2 = _coupled_omegas(p)
        return {
            "in_phase_frequency": omega1,
            "anti_phase_frequency": omega2,
            "beat_period": theory.beat_period(omega1, omega2),
        }


# ==== three-mass chain (9.6-9.11) =========================================================

CHAIN_STEPS_PER_PERIOD = 100
CHAIN_MAX_STEPS = 200_000


@dataclass(frozen=True)
class ChainParams:
    m1: float = param(1.0, unit="kg", min=0.01, max=100.0, description="mass 1 (by the wall)")
    m2: float = param(1.0, unit="kg", min=0.01, max=100.0, description="mass 2")
    m3: float = param(1.0, unit="kg", min=0.01, max=100.0, description="mass 3 (the end)")
    k1: float = param(
        100.0, unit="N/m", min=0.1, max=1e5, description="spring from the wall to mass 1"
    )
    k2: float = param(100.0, unit="N/m", min=0.1, max=1e5, description="spring mass 1-2")
    k3: float = param(100.0, unit="N/m", min=0.1, max=1e5, description="spring mass 2-3")
    k4: float = param(
        0.0,
        unit="N/m",
        min=0.0,
        max=1e5,
        description="spring from mass 3 to a second wall (0: free end)",
    )
    amplitude: float = param(
        0.1,
        unit="m",
        min=1e-5,
        max=0.2,
        state=True,
        description="largest initial displacement (the three modes "
        "started with equal amplitude); the system is "
        "linear, so it only sets the picture's scale",
    )
    periods: float = param(
        8.0,
        unit="1",
        min=4.0,
        max=200.0,
        state=True,
        description="periods of the slowest mode simulated",
    )


def _chain_matrices(p: ChainParams) -> tuple[np.ndarray, np.ndarray]:
    return (
        theory.chain_mass_matrix(np.array([p.m1, p.m2, p.m3])),
        theory.chain_stiffness_matrix(np.array([p.k1, p.k2, p.k3]), p.k4),
    )


def _chain_modes(p: ChainParams) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies and the mode shapes in absolute displacements, unit length."""
    omegas, shapes = theory.principal_modes(*_chain_matrices(p))
    absolute = theory.relative_to_absolute(3) @ shapes
    return omegas, absolute / np.linalg.norm(absolute, axis=0)


def _chain_duration(p: ChainParams) -> float:
    """periods x the slowest period, and at least 8 pi over the closest pair's gap, so
    that the spectrum separates every peak before the fit refines them."""
    omegas, _ = _chain_modes(p)
    return max(p.periods * 2 * math.pi / omegas[0], 8 * math.pi / np.min(np.diff(omegas)))


def _chain_shape_tolerance(p: ChainParams, dt: float) -> float:
    """RK4 keeps the eigenvectors, so a shape error comes from the fit alone: each mode
    decays by N (w h)^6/144 over the run (RK4's amplitude loss) while the fit holds its
    amplitude constant, and the misfit leaks into the other modes through the overlap of
    their sinusoids over the run, at most 2 / (gap T). Times SAFETY, plus the floor."""
    omegas, _ = _chain_modes(p)
    length = _chain_duration(p)
    decay = rk4_energy_drift(omegas[-1], dt, round(length / dt)) / 2
    return SAFETY * decay * 2 / (np.min(np.diff(omegas)) * length) + FLOOR


def _orthogonality_factor(p: ChainParams, matrix: np.ndarray) -> float:
    """First-order bound on how much a shape error (the infinity norm of unit shapes in
    absolute displacements, sqrt(3) of it in the 2-norm) can raise the normalized
    off-diagonal |phi_i^T A phi_j| / sqrt(phi_i^T A phi_i phi_j^T A phi_j): in relative
    coordinates the error is at most ||T^-1|| of it, and phi_i^T A d_j is at most
    |A phi_i| |d_j| (Cauchy-Schwarz), so the factor is
    sqrt(3) ||T^-1|| (|A phi_i| + |A phi_j|) / sqrt(phi_i^T A phi_i phi_j^T A phi_j),
    the worst pair, with the predicted shapes."""
    _, shapes = _chain_modes(p)
    inverse = np.linalg.inv(theory.relative_to_absolute(3))
    relative = inverse @ shapes
    images = np.linalg.norm(matrix @ relative, axis=0)
    energies = np.einsum("ij,ik,kj->j", relative, matrix, relative)
    worst = max(
        (images[i] + images[j]) / math.sqrt(energies[i] * energies[j])
        for i in range(3)
        for j in range(3)
        if i != j
    )
    return math.sqrt(3) * np.linalg.norm(inverse, 2) * worst


def _normalized_off_diagonal(shapes: np.ndarray, matrix: np.ndarray) -> float:
    """max over i != j of |phi_i^T A phi_j| / sqrt(phi_i^T A phi_i phi_j^T A phi_j)."""
    gram = shapes.T @ matrix @ shapes
    scale = np.sqrt(np.outer(np.diag(gram), np.diag(gram)))
    off = np.abs(gram / scale)
    np.fill_diagonal(off, 0.0)
    return float(off.max())


@register
class SpringChain(System):
    name = "spring_chain"
    title = "Three masses and springs: principal modes and orthogonality"
    section = "9.6-9.11"
    tags = ("lagrange", "modes", "eigenproblem", "conservative")
    model_file = "lagrange/chain.xml"
    Params = ChainParams
    named_elements = (
        "mass1",
        "mass2",
        "mass3",
        "q1",
        "q2",
        "q3",
        "end_spring",
        "wall",
        "far_wall",
        "x1",
        "x2",
        "x3",
        "spring1_visual",
        "spring2_visual",
        "spring3_visual",
    )
    overlays = (
        Trail(site="mass3", name="end_path", role="marker"),
        Ghost(
            "modal_ghost",
            role="marker",
            opacity=0.3,
            description="the sum of the three principal modes (9.9)",
        ),
    )
    notes = (
        "Wall - k1 - m1 - k2 - m2 - k3 - m3 (- k4 - wall). MuJoCo's generalized "
        "coordinates are the relative displacements q_i = x_i - x_(i-1) (each slide joint "
        "sits in the previous mass's body), in which each spring is the joint's own "
        "stiffness and the mass matrix is full, M_ij = sum of m_k for k >= max(i, j); "
        "MuJoCo's mj_fullM is checked against it. The eigenproblem K phi = w^2 M phi "
        "gives the three frequencies and shapes; the run starts from rest with the "
        "three predicted shapes added at equal amplitude (any start excites the "
        "model's own modes; equal amplitudes keep each above the fit's floor) and a "
        "three-sinusoid least-squares fit of x1, x2, x3 gives the simulated spectrum "
        "and shapes. RK4's step is the polynomial R(hA) of the linear system's matrix, "
        "so it keeps the eigenvectors: the simulated shapes match to the fit's "
        "precision while the frequencies carry RK4's (w h)^4/120. Orthogonality "
        "phi_i^T M phi_j = phi_i^T K phi_j = 0 is checked on the simulated shapes with "
        "MuJoCo's M and K. Nearly equal frequencies need a run of 8 pi/gap; more than "
        "200000 steps is refused."
    )
    quantities = (
        Quantity(
            "omega_1",
            "rad/s",
            "lowest principal frequency",
            "relative",
            lambda p, dt: SAFETY * rk4_phase_error(_chain_modes(p)[0][0], dt) + FLOOR,
            "RK4 phase error (w1 h)^4/120, x SAFETY",
        ),
        Quantity(
            "omega_2",
            "rad/s",
            "second principal frequency",
            "relative",
            lambda p, dt: SAFETY * rk4_phase_error(_chain_modes(p)[0][1], dt) + FLOOR,
            "RK4 phase error (w2 h)^4/120, x SAFETY",
        ),
        Quantity(
            "omega_3",
            "rad/s",
            "highest principal frequency",
            "relative",
            lambda p, dt: SAFETY * rk4_phase_error(_chain_modes(p)[0][2], dt) + FLOOR,
            "RK4 phase error (w3 h)^4/120, x SAFETY",
        ),
        Quantity(
            "mode_shape_error",
            "1",
            "max |phi_sim - phi| over modes, unit shapes in absolute displacements",
            "absolute",
            lambda p, dt: _chain_shape_tolerance(p, dt),
            "RK4 keeps the eigenvectors; the fit's own error: RK4's decay N (w3 h)^6/144 "
            "leaking between modes through their overlap 2/(gap T), x SAFETY",
            presented=lambda p, shapes: _chain_shape_gap(p, shapes),
        ),
        Quantity(
            "orthogonality_mass",
            "1",
            "max |phi_i^T M phi_j| / norms, simulated shapes, MuJoCo's M",
            "absolute",
            lambda p, dt: (
                _chain_shape_tolerance(p, dt) * _orthogonality_factor(p, _chain_matrices(p)[0])
            ),
            "the shapes' tolerance carried through the normalized product to first "
            "order (sqrt(3) ||T^-1|| (|M phi_i| + |M phi_j|) / norms)",
        ),
        Quantity(
            "orthogonality_stiffness",
            "1",
            "max |phi_i^T K phi_j| / norms, simulated shapes, MuJoCo's joint and tendon stiffness",
            "absolute",
            lambda p, dt: (
                _chain_shape_tolerance(p, dt) * _orthogonality_factor(p, _chain_matrices(p)[1])
            ),
            "as orthogonality_mass, with K",
        ),
        Quantity(
            "mass_matrix_error",
            "1",
            "max |M_mujoco - M| / max |M| (mj_fullM at rest)",
            "absolute",
            8 * EPS,
            f"{BOUND} float64 sums of three masses: $8 \\epsilon$ (measured exact)",
            presented=lambda p, mass: _chain_mass_gap(p, mass),
        ),
    )
    convergence = Convergence("omega_3", factors=(2.0, 1.0, 0.5, 0.25), expected_order=4.0)

    def check(self, p: ChainParams) -> None:
        steps = _chain_duration(p) / self.timestep(p)
        if steps > CHAIN_MAX_STEPS:
            omegas, _ = _chain_modes(p)
            raise InputError(
                f"frequencies {', '.join(f'{w:.4g}' for w in omegas)} rad/s are too close "
                f"(or too spread) to separate in {CHAIN_MAX_STEPS} steps ({steps:.0f} needed);"
                " change the masses m1..m3 or the springs k1..k4"
            )

    def edit(self, spec: mujoco.MjSpec, p: ChainParams) -> None:
        for i, (mass, spring) in enumerate(((p.m1, p.k1), (p.m2, p.k2), (p.m3, p.k3)), 1):
            spec.body(f"mass{i}").mass = mass
            spec.joint(f"q{i}").stiffness = [spring, 0, 0]
        spec.tendon("end_spring").stiffness = [p.k4, 0, 0]
        if p.k4 == 0:  # a free end: no spring to draw to the far wall
            spec.delete(spec.tendon("spring4_visual"))

    def timestep(self, p: ChainParams) -> float:
        return 2 * math.pi / _chain_modes(p)[0][-1] / CHAIN_STEPS_PER_PERIOD

    def duration(self, p: ChainParams) -> float:
        return _chain_duration(p)

    def initial_displacement(self, p: ChainParams) -> np.ndarray:
        """x(0): the three predicted shapes added with equal amplitude, scaled so that the
        largest displacement is ``amplitude``. Every mode then stands well above the
        fit's floor (a pluck of one mass can leave a mode a thousandth of the others).
        The measurement does not rest on it: the run's modes are the model's own, and a
        wrong prediction would only make the three amplitudes unequal."""
        _, shapes = _chain_modes(p)
        signed = shapes / np.max(np.abs(shapes), axis=0) * np.sign(shapes[-1])
        total = signed.sum(axis=1)
        return p.amplitude * total / np.max(np.abs(total))

    def initial_states(self, data: mujoco.MjData, p: ChainParams) -> Iterator[None]:
        relative = np.diff(self.initial_displacement(p), prepend=0.0)  # q_i = x_i - x_(i-1)
        for i in range(3):
            data.joint(f"q{i + 1}").qpos = relative[i]
        yield

    def analytic_qpos(self, p: ChainParams, t: np.ndarray) -> np.ndarray:
        """Relative coordinates q(t) from the pluck, by principal modes."""
        relative = np.diff(self.initial_displacement(p), prepend=0.0)
        return theory.linear_free_response(*_chain_matrices(p), relative, t)

    def time_history(self, trajectories: list, p: ChainParams) -> dict:
        traj = trajectories[0]
        absolute = np.cumsum(self.analytic_qpos(p, traj.time), axis=1)
        simulated = np.cumsum(traj.qpos, axis=1)
        return {
            f"x{i + 1}": {
                "time": traj.time,
                "simulated": simulated[:, i],
                "predicted": absolute[:, i],
                "unit": "m",
            }
            for i in range(3)
        }

    def measure(self, trajectories: list, p: ChainParams) -> dict[str, float]:
        (traj,) = _cases(trajectories, 1)
        model = traj.model
        # rest positions: the sensors of the compiled model at its rest pose (qpos0)
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        rest = np.array([data.sensor(f"x{i}").data[0] for i in (1, 2, 3)])
        positions = np.stack([traj.sensor(f"x{i}")[:, 0] for i in (1, 2, 3)], axis=1) - rest
        mass_mujoco = np.zeros((model.nv, model.nv))
        mujoco.mj_fullM(model, data, mass_mujoco)
        stiffness_mujoco = np.diag(model.jnt_stiffness) + float(
            model.tendon_stiffness[model.tendon("end_spring").id]
        ) * np.ones((3, 3))
        # the fit's stride from the model's own fastest mode (its M and K, no closed form)
        fastest = math.sqrt(float(np.max(scipy_linalg.eigvalsh(stiffness_mujoco, mass_mujoco))))
        omegas, amplitudes = _fit_frequencies(traj.time, positions, 3, fastest)
        simulated = amplitudes.T / np.linalg.norm(amplitudes, axis=1)  # columns: shapes
        # absolute displacements x = T q from the relative (joint) ones: T lower-triangular ones
        relative = np.linalg.solve(np.tril(np.ones((3, 3))), simulated)
        return {
            "omega_1": omegas[0],
            "omega_2": omegas[1],
            "omega_3": omegas[2],
            "mode_shape_error": simulated,  # presented against the closed-form shapes
            "orthogonality_mass": _normalized_off_diagonal(relative, mass_mujoco),
            "orthogonality_stiffness": _normalized_off_diagonal(relative, stiffness_mujoco),
            "mass_matrix_error": mass_mujoco,  # presented against the closed-form M
        }

    def predict(self, p: ChainParams) -> dict[str, float]:
        omegas, _ = _chain_modes(p)
        return {
            "omega_1": omegas[0],
            "omega_2": omegas[1],
            "omega_3": omegas[2],
            "mode_shape_error": 0.0,
            "orthogonality_mass": 0.0,
            "orthogonality_stiffness": 0.0,
            "mass_matrix_error": 0.0,
        }


# ==== undamped vibration absorber (9.12) ==================================================

#: the shaker's armature over m1 + m2: the springs' reaction moves it by ~ the inverse
SHAKER_ARMATURE_RATIO = 1e12
ABSORBER_STEPS_PER_PERIOD = 100
#: the forcing may come no closer to a resonance than this (relative): the steady state
#: is unbounded there
RESONANCE_MARGIN = 0.02


@dataclass(frozen=True)
class AbsorberParams:
    main_mass: float = param(1.0, unit="kg", min=0.01, max=100.0, description="main mass m1")
    main_stiffness: float = param(
        100.0, unit="N/m", min=1.0, max=1e5, description="main spring k1 (to the ground)"
    )
    mass_ratio: float = param(
        0.2, unit="1", min=0.01, max=2.0, description="absorber mass over main mass, m2/m1"
    )
    tuning: float = param(
        1.0,
        unit="1",
        min=0.2,
        max=5.0,
        description="absorber frequency sqrt(k2/m2) over sqrt(k1/m1)",
    )
    forcing_ratio: float = param(
        1.0,
        unit="1",
        min=0.05,
        max=5.0,
        description="forcing frequency W over sqrt(k2/m2) "
        "(1: the absorber is tuned to the forcing)",
    )
    shaker_amplitude: float = param(
        0.02,
        unit="m",
        min=1e-5,
        max=0.05,
        state=True,
        description="shaker stroke Y; the force is F0 = k1 Y (a "
        "linear system: it sets the picture's scale)",
    )
    periods: float = param(
        20.0,
        unit="1",
        min=5.0,
        max=200.0,
        state=True,
        description="periods of the slowest motion simulated",
    )


def _absorber_system(p: AbsorberParams) -> tuple[float, float, float, float, float]:
    """m1, k1, m2, k2 and the forcing frequency W."""
    m2 = p.mass_ratio * p.main_mass
    absorber_omega = p.tuning * math.sqrt(p.main_stiffness / p.main_mass)
    return (
        p.main_mass,
        p.main_stiffness,
        m2,
        m2 * absorber_omega**2,
        p.forcing_ratio * absorber_omega,
    )


def _absorber_resonances(p: AbsorberParams) -> tuple[float, float]:
    m1, k1, m2, k2, _ = _absorber_system(p)
    return theory.absorber_natural_frequencies(m1, k1, m2, k2)


def _absorber_steady(p: AbsorberParams) -> tuple[float, float]:
    """Steady amplitudes X1, X2 in units of the static deflection F0/k1 = Y."""
    m1, k1, m2, k2, omega = _absorber_system(p)
    x1, x2 = theory.absorber_steady_state(m1, k1, m2, k2, k1 * p.shaker_amplitude, omega)
    return x1 / p.shaker_amplitude, x2 / p.shaker_amplitude


def _absorber_duration(p: AbsorberParams) -> float:
    low, high = _absorber_resonances(p)
    omega = _absorber_system(p)[4]
    return max(p.periods * 2 * math.pi / min(low, omega), 8 * math.pi / (high - low))


def _absorber_decay(p: AbsorberParams, dt: float) -> float:
    """RK4's amplitude loss of the forced motion over the run, N (W h)^6 / 144."""
    omega = _absorber_system(p)[4]
    return rk4_energy_drift(omega, dt, round(_absorber_duration(p) / dt)) / 2


def _absorber_amplitude_tolerance(p: AbsorberParams, dt: float, which: int) -> float:
    """In units of Y, for X1 (which = 0) or X2 (1). The steady motion is an invariant
    subspace of the linear system and RK4's step R(hA) keeps it: a start on it stays on
    it, scaled by RK4's amplitude loss, so the error is that loss times the amplitude
    itself (x SAFETY), plus the shaker's share of the springs' reaction, 1/armature ratio of
    the largest amplitude (x SAFETY)."""
    amplitudes = _absorber_steady(p)
    largest = max(abs(amplitudes[0]), abs(amplitudes[1]), 1.0)
    return (
        SAFETY * (abs(amplitudes[which]) * _absorber_decay(p, dt) + largest / SHAKER_ARMATURE_RATIO)
        + FLOOR
    )


@register
class VibrationAbsorber(System):
    name = "vibration_absorber"
    title = "Undamped vibration absorber"
    section = "9.12"
    tags = ("lagrange", "forced vibration", "absorber", "modes")
    model_file = "lagrange/absorber.xml"
    Params = AbsorberParams
    named_elements = (
        "shaker",
        "main",
        "absorber",
        "base_x",
        "main_pos",
        "absorber_pos",
        "main_vel",
        "main_spring_visual",
        "absorber_spring_visual",
    )
    overlays = (
        Trail(site="main", name="main_path", role="body"),
        Trail(site="absorber", name="absorber_path", role="body_secondary"),
        Ghost(
            "steady_ghost",
            role="marker",
            opacity=0.3,
            description="the steady state X1 sin(W t), X2 sin(W t)",
        ),
    )
    notes = (
        "A main mass m1 on a spring k1, driven by F0 sin(W t), carries an absorber m2 on "
        "k2. In steady state X1 = F0 (k2 - m2 W^2)/D, X2 = F0 k2/D, "
        "D = (k1 + k2 - m1 W^2)(k2 - m2 W^2) - k2^2: tuned, k2/m2 = W^2, the main mass "
        "stands still and the absorber's spring pushes on it with -F0 sin(W t) "
        "(X2 = -F0/k2). The absorber splits the main resonance into two, the roots of "
        "D = 0, on either side of the tuning. The force comes through k1 from a shaker "
        "moving as Y sin(W t) (k1 (y - x1) = k1 Y sin(W t) - k1 x1, the textbook's force "
        "with F0 = k1 Y): a heavy oscillator (armature 1e12 (m1 + m2)) in its own "
        "motion, so the model stays linear, autonomous and smooth; a force held per "
        "step would cut RK4 to first order. Two cases: the steady state started "
        "exactly (from the closed form; any error in it would show as free vibration "
        "that never dies out, undamped) and a free vibration with the shaker at rest, "
        "whose two-sinusoid fit gives the resonances. Undamped: from rest the "
        "transient never decays, so the steady state is started, not waited for. "
        "Forcing within 2 % of a resonance is refused (the steady state is unbounded)."
    )
    quantities = (
        Quantity(
            "main_amplitude",
            "1",
            "X1 / (F0/k1): the main mass's steady amplitude (signed, least squares at W)",
            "absolute",
            lambda p, dt: _absorber_amplitude_tolerance(p, dt, 0),
            "RK4 keeps the steady motion's subspace: its amplitude loss N (W h)^6/144 "
            "times |X1|, and the shaker's reaction share 1e-12, x SAFETY",
        ),
        Quantity(
            "main_peak",
            "1",
            "max |x1| / (F0/k1) over the run",
            "absolute",
            lambda p, dt: (
                _absorber_amplitude_tolerance(p, dt, 0)
                + abs(_absorber_steady(p)[0]) * (1 - math.cos(_absorber_system(p)[4] * dt / 2))
            ),
            "as main_amplitude, plus the sampled peak's shortfall 1 - cos(W h/2)",
        ),
        Quantity(
            "absorber_amplitude",
            "1",
            "X2 / (F0/k1) (signed, least squares at W)",
            "relative",
            lambda p, dt: _absorber_amplitude_tolerance(p, dt, 1) / abs(_absorber_steady(p)[1]),
            "as main_amplitude, relative to X2",
        ),
        Quantity(
            "resonance_low",
            "rad/s",
            "lower natural frequency, free vibration",
            "relative",
            lambda p, dt: SAFETY * rk4_phase_error(_absorber_resonances(p)[0], dt) + FLOOR,
            "RK4 phase error (w h)^4/120, x SAFETY",
        ),
        Quantity(
            "resonance_high",
            "rad/s",
            "upper natural frequency, free vibration",
            "relative",
            lambda p, dt: SAFETY * rk4_phase_error(_absorber_resonances(p)[1], dt) + FLOOR,
            "RK4 phase error (w h)^4/120, x SAFETY",
        ),
    )
    convergence = Convergence("resonance_high", factors=(2.0, 1.0, 0.5, 0.25), expected_order=4.0)

    def check(self, p: AbsorberParams) -> None:
        omega = _absorber_system(p)[4]
        for name, resonance in zip(("lower", "upper"), _absorber_resonances(p), strict=True):
            if abs(omega / resonance - 1) < RESONANCE_MARGIN:
                raise InputError(
                    f"forcing_ratio = {p.forcing_ratio:g} puts the forcing {omega:.4g} rad/s "
                    f"within {RESONANCE_MARGIN:.0%} of the {name} resonance {resonance:.4g} "
                    "rad/s, where the undamped steady state is unbounded"
                )

    def edit(self, spec: mujoco.MjSpec, p: AbsorberParams) -> None:
        m1, k1, m2, k2, omega = _absorber_system(p)
        spec.body("main").mass = m1
        spec.body("absorber").mass = m2
        spec.joint("main").stiffness = [k1, 0, 0]
        spec.joint("absorber").stiffness = [k2, 0, 0]
        shaker = spec.body("shaker")
        shaker.mass = m1
        armature = SHAKER_ARMATURE_RATIO * (m1 + m2)
        spec.joint("shaker").armature = armature
        # the shaker alone, (armature + its mass) y'' = -k y, oscillates at W
        spec.joint("shaker").stiffness = [(armature + m1) * omega**2, 0, 0]

    def timestep(self, p: AbsorberParams) -> float:
        fastest = max(_absorber_system(p)[4], _absorber_resonances(p)[1])
        return 2 * math.pi / fastest / ABSORBER_STEPS_PER_PERIOD

    def duration(self, p: AbsorberParams) -> float:
        return _absorber_duration(p)

    def initial_states(self, data: mujoco.MjData, p: AbsorberParams) -> Iterator[None]:
        omega = _absorber_system(p)[4]
        x1, x2 = _absorber_steady(p)
        y = p.shaker_amplitude
        # steady state at t = 0: every displacement zero, velocities X W (relative joints)
        data.joint("shaker").qvel = y * omega
        data.joint("main").qvel = (x1 - 1.0) * y * omega
        data.joint("absorber").qvel = (x2 - x1) * y * omega
        yield
        # free vibration, shaker at rest: main mass displaced by Y, absorber in place
        data.joint("main").qpos = y
        data.joint("absorber").qpos = -y
        yield

    def _steady_motion(self, p: AbsorberParams, t: np.ndarray) -> tuple[np.ndarray, ...]:
        m1, k1, m2, k2, omega = _absorber_system(p)
        return theory.absorber_steady_motion(m1, k1, m2, k2, p.shaker_amplitude, omega, t)

    def analytic_qpos(self, p: AbsorberParams, t: np.ndarray) -> np.ndarray:
        """Case 0 in the joints' relative coordinates: y, x1 - y, x2 - x1."""
        y, x1, x2 = self._steady_motion(p, t)
        return np.stack([y, x1 - y, x2 - x1], axis=1)

    def time_history(self, trajectories: list, p: AbsorberParams) -> dict:
        forced = trajectories[0]
        _, x1, x2 = self._steady_motion(p, forced.time)
        simulated = {
            name: forced.sensor(f"{name}_pos")[:, 0] - forced.sensor(f"{name}_pos")[0, 0]
            for name in ("main", "absorber")
        }
        return {
            "x_main": {
                "time": forced.time,
                "simulated": simulated["main"],
                "predicted": x1,
                "unit": "m",
            },
            "x_absorber": {
                "time": forced.time,
                "simulated": simulated["absorber"],
                "predicted": x2,
                "unit": "m",
            },
        }

    def measure(self, trajectories: list, p: AbsorberParams) -> dict[str, float]:
        forced, free = _cases(trajectories, 2)
        y = p.shaker_amplitude
        rest_main = forced.sensor("main_pos")[0, 0]
        rest_absorber = forced.sensor("absorber_pos")[0, 0]
        x1 = forced.sensor("main_pos")[:, 0] - rest_main
        x2 = forced.sensor("absorber_pos")[:, 0] - rest_absorber
        # the forcing frequency as the shaker really ran it (its reaction and RK4's phase)
        omega = _frequency_from_crossings(
            forced.time,
            forced.sensor("base_x"),
            forced.qvel[:, forced.model.joint("shaker").dofadr[0]],
        )
        basis = np.stack(
            [np.sin(omega * forced.time), np.cos(omega * forced.time), np.ones_like(forced.time)],
            axis=1,
        )
        (a1, _, _), *_ = np.linalg.lstsq(basis, x1, rcond=None)
        (a2, _, _), *_ = np.linalg.lstsq(basis, x2, rcond=None)
        free_x = np.stack(
            [
                free.sensor("main_pos")[:, 0] - rest_main,
                free.sensor("absorber_pos")[:, 0] - rest_absorber,
            ],
            axis=1,
        )
        resonances, _ = _fit_frequencies(free.time, free_x, 2, _absorber_resonances(p)[1])
        return {
            "main_amplitude": a1 / y,
            "main_peak": float(np.max(np.abs(x1))) / y,
            "absorber_amplitude": a2 / y,
            "resonance_low": resonances[0],
            "resonance_high": resonances[1],
        }

    def predict(self, p: AbsorberParams) -> dict[str, float]:
        x1, x2 = _absorber_steady(p)
        low, high = _absorber_resonances(p)
        return {
            "main_amplitude": x1,
            "main_peak": abs(x1),
            "absorber_amplitude": x2,
            "resonance_low": low,
            "resonance_high": high,
        }


# ==== Hamilton's equations: the pendulum's phase portrait (9.16) ==========================

#: the portrait's energy levels, in units of the separatrix energy 2 m g L
PORTRAIT_LEVELS = (0.25, 0.5, 0.9, 1.0, 1.5, 2.0)
LIBRATION_LEVEL = 0.5
ROTATION_LEVEL = 1.5
#: the separatrix orbit is timed from the bottom to this angle (rad)
SEPARATRIX_ANGLE = 3.0
PATCH_POINTS = 64
PORTRAIT_STEPS_PER_PERIOD = 100


@dataclass(frozen=True)
class PortraitParams:
    length: float = param(1.0, unit="m", min=0.05, max=10.0, description="rod length L")
    mass: float = param(1.0, unit="kg", min=0.01, max=100.0, description="bob mass m")
    g: float = param(9.81, unit="m/s^2", min=0.1, max=100.0, description="gravity g")
    patch_energy: float = param(
        0.6,
        unit="1",
        min=0.1,
        max=0.8,
        state=True,
        description="energy at the patch's centre over 2 m g L "
        "(the patch starts at q = 0 on that orbit)",
    )
    patch_radius: float = param(
        0.1,
        unit="1",
        min=0.01,
        max=0.2,
        state=True,
        description="radius of the circular patch in (q, p/(m L^2 w0)), w0 = sqrt(g/L)",
    )
    periods: float = param(
        3.0,
        unit="1",
        min=2.0,
        max=10.0,
        state=True,
        description="libration periods (at half the separatrix energy) "
        "simulated (two at least: the period is measured "
        "between upward crossings)",
    )


def _omega0(p: PortraitParams) -> float:
    return math.sqrt(p.g / p.length)


def _level_energy(p: PortraitParams, level: float) -> float:
    return level * theory.separatrix_energy(p.mass, p.length, p.g)


def _portrait_duration(p: PortraitParams) -> float:
    """periods x the libration period at half the separatrix energy."""
    return p.periods * theory.orbit_period(_level_energy(p, LIBRATION_LEVEL), p.mass, p.length, p.g)


def _portrait_nstep(p: PortraitParams, dt: float) -> int:
    return round(_portrait_duration(p) / dt)


def _portrait_energy_tolerance(p: PortraitParams, dt: float, level: float) -> float:
    """In units of 2 m g L: RK4's small-oscillation energy loss N (w0 h)^6/72 of the
    orbit's own energy (level x 2 m g L), x10. The nonlinear orbits lose up to twice the
    small-oscillation rate (measured: 1x on librations, 2x on the fastest rotation): the
    safety factor covers that."""
    return SAFETY * level * rk4_energy_drift(_omega0(p), dt, _portrait_nstep(p, dt)) + FLOOR


def _portrait_period_tolerance(p: PortraitParams, dt: float, level: float) -> float:
    """RK4 phase error 5 (w h)^4/120 with w = 2 pi / T of the orbit, and the period's
    change with the energy RK4 loses over the run, |dlnT/dE| dE (a numerical slope)."""
    energy = _level_energy(p, level)
    period = theory.orbit_period(energy, p.mass, p.length, p.g)
    step = 1e-6 * energy
    slope = (
        math.log(theory.orbit_period(energy + step, p.mass, p.length, p.g))
        - math.log(theory.orbit_period(energy - step, p.mass, p.length, p.g))
    ) / (2 * step)
    lost = _portrait_energy_tolerance(p, dt, level) * theory.separatrix_energy(
        p.mass, p.length, p.g
    )
    return SAFETY * rk4_phase_error(2 * math.pi / period, dt) + abs(slope) * lost + FLOOR


def _separatrix_tolerance(p: PortraitParams, dt: float) -> float:
    """Relative, on t(q = 3 rad) = atanh(sin(q/2))/w0: RK4 phase error at the orbit's top
    rate 2 w0, x SAFETY, and the time's change with the energy lost,
    dt/dE = -(1/(m L^2)) int_0^q dtheta / v^3, v the separatrix speed (quadrature)."""
    from scipy import integrate

    omega0 = _omega0(p)
    inertia = p.mass * p.length**2

    def inverse_cube(theta: float) -> float:
        return 1.0 / (2 * omega0 * math.cos(theta / 2)) ** 3

    sensitivity = integrate.quad(inverse_cube, 0.0, SEPARATRIX_ANGLE)[0] / inertia
    time = theory.separatrix_time(SEPARATRIX_ANGLE, p.length, p.g)
    lost = _portrait_energy_tolerance(p, dt, 1.0) * theory.separatrix_energy(p.mass, p.length, p.g)
    return SAFETY * rk4_phase_error(2 * omega0, dt) + sensitivity * lost / time + FLOOR


def _enclosed_area(q: np.ndarray, p: np.ndarray) -> float:
    """Area inside a closed curve sampled at equal steps of its parameter, |oint q dp|,
    with dp/ds from the FFT: spectrally accurate for a smooth periodic curve (a polygon's
    shoelace area errs by O(1/N^2) and would change as the patch shears)."""
    n = q.size
    wavenumbers = np.fft.fftfreq(n, d=1.0 / n)
    if n % 2 == 0:
        wavenumbers[n // 2] = 0.0
    dp_ds = np.real(np.fft.ifft(1j * wavenumbers * np.fft.fft(p)))
    return float(abs(np.sum(q * dp_ds) * 2 * np.pi / n))


@register
class PortraitPendulum(System):
    name = "phase_portrait"
    title = "Hamilton's equations: the pendulum's phase portrait and Liouville's area"
    section = "9.16"
    tags = ("lagrange", "hamilton", "phase space", "conservative", "pendulum")
    model_file = "pendulum/simple.xml"
    Params = PortraitParams
    named_elements = ("pendulum", "pivot", "rod", "bob", "theta", "theta_rate", "bob_pos")
    overlays = (
        Trail(site="bob", name="bob_path", role="bob"),
        Ghost(
            "exact_ghost",
            role="marker",
            opacity=0.3,
            description="the exact libration (Jacobi sn) of the first orbit",
        ),
    )
    notes = (
        "The pendulum in Hamilton's variables q = theta, p = m L^2 theta': "
        "H = p^2/(2 m L^2) + m g L (1 - cos q), q' = dH/dp, p' = -dH/dq. Orbits are the "
        "contours H = E: librations below the separatrix E = 2 m g L, rotations above, "
        "and the separatrix p = 2 m L^2 w0 cos(q/2) itself, on which the pendulum "
        "takes forever to reach the top (sin(q/2) = tanh(w0 t)). One rollout carries "
        f"the portrait's orbits ({', '.join(f'{v:g}' for v in PORTRAIT_LEVELS)} "
        f"x 2 m g L, each started at the bottom) and a circular patch of "
        f"{PATCH_POINTS} states around an orbit of the libration region; Liouville's "
        "theorem keeps the patch's area while the flow shears it (the period grows "
        "with the energy). The area is taken spectrally along the patch's boundary. "
        "RK4 is not symplectic: it shrinks areas as it loses energy, by about "
        "N (w h)^6/72 over N steps, far below the tolerances at 100 steps a period. "
        "Reuses models/pendulum/simple.xml and analytic.pendulum.period."
    )
    quantities = (
        Quantity(
            "contour_deviation",
            "1",
            "max |H(q, p) - H0| / (2 m g L) over the portrait's orbits",
            "absolute",
            lambda p, dt: _portrait_energy_tolerance(p, dt, max(PORTRAIT_LEVELS)),
            "RK4 energy loss N (w0 h)^6/72 of the top orbit's energy, x SAFETY",
            presented=lambda p, joules: joules / theory.separatrix_energy(p.mass, p.length, p.g),
        ),
        Quantity(
            "libration_period",
            "s",
            "period at E = m g L (amplitude pi/2), 4 K(k^2)/w0",
            "relative",
            lambda p, dt: _portrait_period_tolerance(p, dt, LIBRATION_LEVEL),
            "RK4 phase error 5 (w h)^4/120, plus |dlnT/dE| times the energy lost",
        ),
        Quantity(
            "rotation_period",
            "s",
            "time for q to advance 2 pi at E = 3 m g L, 2 K(1/k^2)/(k w0)",
            "relative",
            lambda p, dt: _portrait_period_tolerance(p, dt, ROTATION_LEVEL),
            "RK4 phase error 5 (w h)^4/120, plus |dlnT/dE| times the energy lost",
        ),
        Quantity(
            "separatrix_time",
            "s",
            "time from the bottom to q = 3 rad on the separatrix, atanh(sin(q/2))/w0",
            "relative",
            lambda p, dt: _separatrix_tolerance(p, dt),
            "RK4 phase error at 2 w0, x SAFETY, plus dt/dE times the energy lost",
        ),
        Quantity(
            "patch_area_ratio",
            "1",
            "phase-space area of the patch at the end over its area at the start (Liouville: 1)",
            "relative",
            lambda p, dt: _portrait_energy_tolerance(p, dt, 1.0),
            "RK4 shrinks a patch by |R(i w0 h)|^2 = 1 - (w0 h)^6/72 a step, N steps, x SAFETY",
        ),
    )
    #: RK4 loses (w h)^6/72 of the area a step, T/h steps: order 5 in h. (The
    #: libration period at pi/2 mixes RK4's h^4 phase error with the h^5 period shift of
    #: its energy loss, which have opposite signs there: its ladder is not monotonic.)
    convergence = Convergence("patch_area_ratio", factors=(2.0, 1.0, 0.5, 0.25), expected_order=5.0)

    def edit(self, spec: mujoco.MjSpec, p: PortraitParams) -> None:
        edit_simple_pendulum(spec, p.length, p.mass, p.g)

    def timestep(self, p: PortraitParams) -> float:
        return pendulum_theory.small_angle_period(p.length, p.g) / PORTRAIT_STEPS_PER_PERIOD

    def duration(self, p: PortraitParams) -> float:
        return _portrait_duration(p)

    def analytic_qpos(self, p: PortraitParams, t: np.ndarray) -> np.ndarray:
        """Case 0, the lowest orbit, started at the bottom moving up: the swing released at
        rest from its amplitude, three quarters of a period later."""
        energy = _level_energy(p, PORTRAIT_LEVELS[0])
        amplitude = math.acos(1 - energy / (p.mass * p.g * p.length))
        period = theory.orbit_period(energy, p.mass, p.length, p.g)
        return pendulum_theory.exact_angle(p.length, p.g, amplitude, t + 0.75 * period)[:, None]

    def time_history(self, trajectories: list, p: PortraitParams) -> dict:
        lowest, separatrix = trajectories[0], trajectories[PORTRAIT_LEVELS.index(1.0)]
        inertia = p.mass * p.length**2
        climbing = _leading(separatrix.sensor("theta") < SEPARATRIX_ANGLE)
        q = separatrix.sensor("theta")[climbing]
        return {
            "theta_lowest_orbit": {
                "time": lowest.time,
                "simulated": lowest.sensor("theta"),
                "predicted": self.analytic_qpos(p, lowest.time)[:, 0],
                "unit": "rad",
            },
            "p_on_separatrix": {
                "time": separatrix.time[climbing],
                "simulated": inertia * separatrix.sensor("theta_rate")[climbing],
                "predicted": theory.separatrix_momentum(q, p.mass, p.length, p.g),
                "unit": "kg m^2/s",
            },
        }

    def _patch(self, p: PortraitParams) -> tuple[np.ndarray, np.ndarray]:
        """The patch's initial (q, p): a circle of radius patch_radius in (q, p/(m L^2 w0))
        around q = 0 on the orbit of energy patch_energy x 2 m g L."""
        scale = p.mass * p.length**2 * _omega0(p)
        centre = math.sqrt(2 * p.mass * p.length**2 * _level_energy(p, p.patch_energy))
        s = 2 * np.pi * np.arange(PATCH_POINTS) / PATCH_POINTS
        return p.patch_radius * np.cos(s), centre + p.patch_radius * scale * np.sin(s)

    def initial_states(self, data: mujoco.MjData, p: PortraitParams) -> Iterator[None]:
        inertia = p.mass * p.length**2
        for level in PORTRAIT_LEVELS:
            data.joint("pivot").qvel = math.sqrt(2 * _level_energy(p, level) / inertia)
            yield
        for q, momentum in zip(*self._patch(p), strict=True):
            data.joint("pivot").qpos = q
            data.joint("pivot").qvel = momentum / inertia
            yield

    def measure(self, trajectories: list, p: PortraitParams) -> dict[str, float]:
        _cases(trajectories, len(PORTRAIT_LEVELS) + PATCH_POINTS)
        inertia = p.mass * p.length**2
        orbits = dict(zip(PORTRAIT_LEVELS, trajectories, strict=False))
        deviation = 0.0
        for traj in orbits.values():
            q, momentum = traj.sensor("theta"), inertia * traj.sensor("theta_rate")
            # the state's energy, H = p^2/(2 m L^2) + m g L (1 - cos q)
            energy = momentum**2 / (2 * inertia) + p.mass * p.g * p.length * (1 - np.cos(q))
            deviation = max(deviation, float(np.max(np.abs(energy - energy[0]))))
        libration = orbits[LIBRATION_LEVEL]
        libration_period = measure.period(
            measure.crossings(
                libration.time,
                libration.sensor("theta"),
                libration.sensor("theta_rate"),
                direction=1,
            )
        )
        rotation = orbits[ROTATION_LEVEL]
        angle, rate = rotation.sensor("theta"), rotation.sensor("theta_rate")
        passes = [
            measure.crossings(rotation.time, angle, rate, level=math.pi * (2 * n + 1), direction=1)
            for n in range(int(angle[-1] / (2 * math.pi)) + 1)
        ]
        rotation_period = measure.period(np.concatenate(passes))
        separatrix = orbits[1.0]
        reach = measure.crossings(
            separatrix.time,
            separatrix.sensor("theta"),
            separatrix.sensor("theta_rate"),
            level=SEPARATRIX_ANGLE,
            direction=1,
        )
        patch = trajectories[len(PORTRAIT_LEVELS) :]
        start = _enclosed_area(
            np.array([tr.sensor("theta")[0] for tr in patch]),
            inertia * np.array([tr.sensor("theta_rate")[0] for tr in patch]),
        )
        end = _enclosed_area(
            np.array([tr.sensor("theta")[-1] for tr in patch]),
            inertia * np.array([tr.sensor("theta_rate")[-1] for tr in patch]),
        )
        return {
            "contour_deviation": deviation,  # [J], presented over 2 m g L
            "libration_period": libration_period,
            "rotation_period": rotation_period,
            "separatrix_time": float(reach[0]) - float(separatrix.time[0]),
            "patch_area_ratio": end / start,
        }

    def predict(self, p: PortraitParams) -> dict[str, float]:
        return {
            "contour_deviation": 0.0,
            "libration_period": theory.orbit_period(
                _level_energy(p, LIBRATION_LEVEL), p.mass, p.length, p.g
            ),
            "rotation_period": theory.orbit_period(
                _level_energy(p, ROTATION_LEVEL), p.mass, p.length, p.g
            ),
            "separatrix_time": theory.separatrix_time(SEPARATRIX_ANGLE, p.length, p.g),
            "patch_area_ratio": 1.0,
        }
