"""Spherical pendulum in conical motion (Housner & Hudson 7.10): the declaration of
``spherical_pendulum``; the family's shared helpers are in ``labs.pendulum.common``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import pendulum as theory
from labs.engine import measure
from labs.engine.overlays import Trail
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import (
    FLOOR,
    SAFETY,
    rk4_phase_error,
)
from labs.pendulum.common import edit_simple_pendulum

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory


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
        "Started on the cone ($\\theta = \\alpha$, azimuth rate "
        "$\\Omega = \\sqrt{g/(L \\cos\\alpha)}$) the bob keeps its tilt; kicked radially by "
        "a small $\\theta$ rate, the tilt oscillates about $\\alpha$ at "
        "$\\Omega \\sqrt{1 + 3 \\cos^2\\alpha}$ ($2 \\sqrt{g/L}$ as $\\alpha \\to 0$: the "
        "ellipse of a 2-D oscillator). The kick's amplitude enters the frequency at "
        "second order, $\\mathrm{kick}^2$. The steady cone itself is integrated "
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
        import mujoco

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
