"""Double pendulum: normal modes and energy (Housner & Hudson 9.4): the declaration of
``double_pendulum``; the family's shared helpers are in ``labs.pendulum.common``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import pendulum as theory
from labs.engine import measure
from labs.engine.overlays import Plot, Trail
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import (
    BOUND,
    FLOOR,
    SAFETY,
    rk4_phase_error,
)
from labs.pendulum.common import _gravity

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory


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
        "each component's amplitudes, the mode shapes $\\theta_2/\\theta_1$. Released from a "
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
