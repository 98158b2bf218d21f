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
    BOUND,
    DEFAULT_ACCURACY,
    FLOOR,
    SAFETY,
    rk4_phase_error,
    rk4_timestep,
    roundoff_over_run,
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
        run_length=True,
    )


def _polar_frequency(p: SphericalParams) -> float:
    return theory.conical_oscillation_frequency(p.length, p.g, p.cone_angle)


def _spherical_tolerance(p: SphericalParams, dt: float) -> float:
    """RK4 phase error at the fastest rate, the polar frequency (>= Omega), x SAFETY."""
    return SAFETY * rk4_phase_error(_polar_frequency(p), dt) + FLOOR


#: the bob's inertia about its centre, relative to m L^2: a point mass needs a positive
#: inertia floor (MuJoCo refuses a zero one), and the floor must be relative. The ball
#: joint's mass matrix has eigenvalues m L^2, m L^2 and the floor (the spin about the
#: rod), so its condition number is m L^2 / floor; the model's fixed 1e-12 kg m^2 made it
#: 1e16 at L = 10 m, m = 100 kg, where the round-off of the spin's acceleration, mixed
#: back into the rod's direction by the quaternion update, grew as h^3 and moved the cone
#: by 8.4e-6 rad (conical rate off by 1.0e-5, measured). The tilt's round-off grows as
#: 1/ratio: at the all-maximum corner 1.1e-10 rad at 1e-12, 1.9e-12 at 1e-10, 2.3e-13 at
#: 1e-9, 4.4e-14 at 1e-8 (measured), where it is down to the steps' own round-off. An
#: isotropic inertia leaves the cone's rate unchanged (its angular momentum I Omega is
#: vertical and constant, so the torque balance m g L = m L^2 Omega^2 cos(alpha) holds)
#: and moves the polar frequency by about half the ratio (5e-9 measured at the defaults)
BOB_INERTIA_RATIO = 1e-8


def _cone_roundoff(p: SphericalParams, dt: float) -> float:
    """The steady cone's round-off bound: ULPS_PER_STEP x EPS per step over the run
    (:func:`roundoff_over_run`), the cone being integrated exactly (see the notes)."""
    return roundoff_over_run(p, dt)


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
            _cone_roundoff,
            f"{BOUND} the steady cone is a uniform rotation, which the ball joint's "
            "quaternion update integrates exactly at any step (zero body-frame "
            "acceleration); what is left is round-off, bounded by 4 ulps a step, "
            "$4 \\varepsilon N$, over the run's N steps (it adds as $\\sqrt N$: "
            "measured 7e-15 at the defaults, 2.2e-14 at the all-maximum corner)",
        ),
        Quantity(
            "tilt_deviation",
            "rad",
            "$\\max |\\theta - \\alpha|$ on the cone",
            "absolute",
            lambda p, dt: p.cone_angle * _cone_roundoff(p, dt),
            f"{BOUND} the cone is integrated exactly (as the conical rate): the tilt "
            "holds to round-off, $4 \\varepsilon N \\alpha$ over N steps (measured "
            "4e-15 rad at the defaults, 4.4e-14 rad at the all-maximum corner)",
        ),
        Quantity(
            "oscillation_frequency",
            "rad/s",
            "polar oscillation about the cone",
            "relative",
            lambda p, dt: _spherical_tolerance(p, dt) + SAFETY * p.kick**2 + BOB_INERTIA_RATIO,
            "RK4 phase error x SAFETY, plus the kick's second-order shift, "
            "$\\mathrm{SAFETY}\\, \\mathrm{kick}^2$, plus the point mass's inertia "
            "floor $10^{-8} m L^2$, which moves it by about half that",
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
        spec.body("pendulum").inertia = [BOB_INERTIA_RATIO * p.mass * p.length**2] * 3

    #: the oscillation frequency's estimated error the default step is chosen for
    accuracy = DEFAULT_ACCURACY

    def timestep(self, p: SphericalParams) -> float:
        # from the oscillation frequency's error model, (w h)^4/120 = 1e-6 at the polar
        # frequency, the fastest rate (1/60 of its period; was 1/90, 1/100)
        return rk4_timestep(_polar_frequency(p), DEFAULT_ACCURACY)

    error_model_reason = (
        "the steady cone's tilt holds to round-off only up to about 2x the default step: "
        "measured at L = 10 m, m = 100 kg, alpha = 1.4, the tilt's error is 1/3.6 of its "
        "round-off bound at 2x, 2.3x past it at 4x and 85x at 8x (it grows as h^4 there)"
    )

    def error_model_steps(self, p: SphericalParams) -> tuple[float, float]:
        return 0.0, 2 * self.timestep(p)

    def duration(self, p: SphericalParams) -> float:
        # a quarter period past the last oscillation: the upward crossing that ends it is
        # recorded (at exactly N periods it fell on or past the last sample, and at
        # oscillations = 2 one crossing was left, no period to measure)
        return (p.oscillations + 0.25) * 2 * math.pi / _polar_frequency(p)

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
        # the tilt from atan2 of the horizontal and vertical offsets: arccos(-z/L) loses
        # digits near the vertical (an ulp of z/L is eps/sin(theta) in theta)
        theta = np.arctan2(np.hypot(pos[:, 0], pos[:, 1]), -pos[:, 2])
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
