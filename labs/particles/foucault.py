"""The Foucault pendulum: the swing plane turns at Omega sin(latitude).

Housner & Hudson 2.3. A spherical pendulum run in the Earth's frame: the Earth's rotation
enters as the Coriolis force -2 m Omega x v, added at every RK4 stage through
``mjcb_passive`` (the centrifugal force is absorbed in the local g, as on the Earth). The
Earth's rate is scaled by ``earth_rate_scale`` as the gyrocompass labs scale it, so that
the plane turns in a run of a few dozen swings instead of 32 hours; the measured rate is
mapped back to the real Earth by dividing by the scale, which holds as long as the scaled
rate stays small against the swing's (Omega/w0 = 0.023 at the defaults).

Measured: the azimuth of the bob at each turning point (the maxima of its horizontal
distance), whose least-squares slope is the plane's rate; the energy, which the Coriolis
force (at right angles to v) keeps.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import foucault as theory
from labs.engine.extrema import extrema, hermite_at
from labs.engine.overlays import Trail, Vector
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import FLOOR, SAFETY, rk4_energy_drift, rk4_phase_error
from labs.particles.common import set_gravity

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory

#: steps per swing period
STEPS_PER_SWING = 100


@dataclass(frozen=True)
class FoucaultParams:
    length: float = param(1.0, unit="m", min=0.2, max=100.0, description="length L")
    g: float = param(9.81, unit="m/s^2", min=1.0, max=30.0, description="gravity g")
    latitude: float = param(
        0.8526, unit="rad", min=0.1, max=1.5708, description="latitude (0.8526 rad: Paris)"
    )
    earth_rate_scale: float = param(
        1000.0,
        unit="1",
        min=100.0,
        max=3000.0,
        description="the model Earth turns this many times faster than the real one",
    )
    amplitude: float = param(
        0.05,
        unit="rad",
        min=0.01,
        max=0.2,
        description="release angle from the vertical, at rest relative to the Earth",
        state=True,
    )
    #: at least 20 swings: over fewer turning points the thin ellipse's wobble biases the
    #: fitted rate (1.1e-4 over 5 swings at L = 100 m, against 4e-6 over 20)
    swings: float = param(
        20.0, unit="1", min=20.0, max=100.0, description="swing periods simulated", state=True
    )


def _swing_rate(p: FoucaultParams) -> float:
    return math.sqrt(p.g / p.length)


def _model_rate(p: FoucaultParams) -> float:
    return p.earth_rate_scale * theory.EARTH_RATE


def _omega(p: FoucaultParams) -> tuple[float, float, float]:
    rate = _model_rate(p)
    return (0.0, rate * math.cos(p.latitude), rate * math.sin(p.latitude))


#: measured constants of the next terms beyond the closed form with Airy's correction:
#: c4 theta0^4 (0.073 from theta0 = 0.1 and 0.2) and c2 (Omega/w0)^2 (1.5e-3 from
#: earth_rate_scale 300, 1000, 3000 at theta0 = 0.05), each rounded up
AMPLITUDE_TERM = 0.1
RATE_TERM = 2e-3


def _rate_tolerance(p: FoucaultParams, dt: float) -> float:
    """The gap to the closed form's next terms, 0.1 theta0^4 + 2e-3 (Omega/w0)^2 (their
    measured constants, rounded up; they are physics, not the integrator), plus RK4's
    frequency error (w0 h)^4/120 x SAFETY and the measurement floor."""
    ratio = _model_rate(p) / _swing_rate(p)
    gap = AMPLITUDE_TERM * p.amplitude**4 + RATE_TERM * ratio**2
    return gap + SAFETY * rk4_phase_error(_swing_rate(p), dt) + FLOOR


def _energy_tolerance(p: FoucaultParams, dt: float) -> float:
    """RK4's energy loss N (w0 h)^6/72 over the run's N steps, x SAFETY (the Coriolis force
    is at right angles to v and adds nothing; measured 1.71e-6 at the defaults, the
    estimate's 1.7e-6)."""
    steps = round(_duration(p) / dt)
    return SAFETY * rk4_energy_drift(_swing_rate(p), dt, steps) + FLOOR


def _duration(p: FoucaultParams) -> float:
    return p.swings * 2 * math.pi / _swing_rate(p)


_RATE_REASON = (
    "the closed form $\\Omega \\sin\\lambda (1 - 3\\theta_0^2/8)$ leaves "
    "$0.1 \\theta_0^4 + 0.002 (\\Omega/\\omega_0)^2$ (measured constants, rounded up), "
    "plus RK4's $10 (\\omega_0 h)^4/120$"
)


@register
class Foucault(System):
    name = "foucault"
    title = "Foucault pendulum"
    section = "2.3"
    tags = ("particles", "rotating frame", "Coriolis", "applied force")
    model_file = "particles/foucault.xml"
    Params = FoucaultParams
    named_elements = ("pendulum", "pivot", "bob", "bob_pos", "bob_vel")
    notes = (
        "The lab runs in the Earth's frame: MuJoCo integrates the pendulum with the "
        "Coriolis force $-2 m\\, \\Omega \\times v$ of that frame added by the mjcb_passive "
        "callback "
        "(2.3's equation of relative motion); the centrifugal force is taken as absorbed "
        "in g, as on the Earth. The Earth's rate is scaled by earth_rate_scale (1000: the "
        "plane turns in 115 s instead of 31.8 h at Paris) and mapped back by dividing the "
        "measured rate by it; the scaled rate stays small against the swing "
        "($\\Omega/\\omega_0 = 0.023$), whose effect, $2 \\times 10^{-3} (\\Omega/\\omega_0)^2$, "
        "is part of the tolerance. "
        "Released at rest relative to the Earth, the bob traces a thin ellipse whose own "
        "Airy precession slows the plane by $(3/8) \\theta_0^2$ ($9.4 \\times 10^{-4}$ at "
        "0.05 rad): the "
        "prediction includes it, and the measurement resolves it."
    )
    quantities = (
        Quantity(
            "precession_rate",
            "rad/s",
            "the swing plane's clockwise rate, at the model's Earth rate",
            "relative",
            _rate_tolerance,
            _RATE_REASON,
        ),
        Quantity(
            "earth_precession_period",
            "h",
            "the time for one turn of the plane, mapped back to the real Earth",
            "relative",
            _rate_tolerance,
            _RATE_REASON + "; mapped back by dividing the rate by earth_rate_scale",
        ),
        Quantity(
            "energy_drift",
            "1",
            "$\\max |E - E_0| / (m g L (1 - \\cos\\theta_0))$: the Coriolis force does no work",
            "absolute",
            _energy_tolerance,
            "RK4's energy loss $N (\\omega_0 h)^6/72$ over N steps, x10",
        ),
    )
    convergence = Convergence("energy_drift", factors=(2.0, 1.0, 0.5, 0.25), expected_order=5.0)
    overlays = (
        Trail("bob", name="bob_path", role="bob", description="the rosette the bob traces"),
        Vector(
            "bob_velocity",
            at="bob",
            kind="sensor",
            sensor="bob_vel",
            scale=lambda p: 0.5 / math.sqrt(p.g / p.length),
            unit="m/s",
            description="the bob's velocity relative to the Earth; the Coriolis force "
            "is at right angles to it",
        ),
    )
    #: the report's sweep: the plane's rate against the latitude, the sin(latitude) curve
    report_sweep = ("latitude", 0.1, 1.5708, 10)

    def edit(self, spec: mujoco.MjSpec, p: FoucaultParams) -> None:
        set_gravity(spec, p.g)
        spec.body("pendulum").ipos = [0, 0, -p.length]
        spec.geom("rod").fromto = [0, 0, 0, 0, 0, -p.length]
        spec.geom("bob").pos = [0, 0, -p.length]
        spec.site("bob").pos = [0, 0, -p.length]
        spec.geom("ground").pos = [0, 0, -1.1 * p.length]

    def timestep(self, p: FoucaultParams) -> float:
        return 2 * math.pi / _swing_rate(p) / STEPS_PER_SWING

    def duration(self, p: FoucaultParams) -> float:
        return _duration(p)

    def initial_states(self, data: mujoco.MjData, p: FoucaultParams) -> Iterator[None]:
        # released towards the east (a turn about the north axis y), at rest
        half = p.amplitude / 2
        data.joint("pivot").qpos = [math.cos(half), 0.0, math.sin(half), 0.0]
        yield

    def passive_force(self, model: mujoco.MjModel, data: mujoco.MjData, p: FoucaultParams) -> None:
        import mujoco

        jac = np.empty((3, model.nv))
        mujoco.mj_jacSite(model, data, jac, None, 0)
        v = jac @ data.qvel
        ox, oy, oz = _omega(p)
        m = float(model.body_mass[1])
        # -2 m Omega x v
        force = (
            -2 * m * np.array([oy * v[2] - oz * v[1], oz * v[0] - ox * v[2], ox * v[1] - oy * v[0]])
        )
        data.qfrc_passive[:] += jac.T @ force

    def measure(self, trajectories: list[Trajectory], p: FoucaultParams) -> dict[str, float]:
        traj = trajectories[0]
        t = traj.time
        pos, vel = traj.sensor("bob_pos"), traj.sensor("bob_vel")
        rho2 = pos[:, 0] ** 2 + pos[:, 1] ** 2
        times, _ = extrema(t, rho2, kind="max")
        x = hermite_at(t, pos[:, 0], vel[:, 0], times)
        y = hermite_at(t, pos[:, 1], vel[:, 1], times)
        plane = np.unwrap(2 * np.arctan2(y, x)) / 2
        rate = -float(np.polyfit(times, plane, 1)[0])
        height = pos[:, 2] + p.length
        energy = p.g * height + 0.5 * np.sum(vel**2, axis=1)
        scale = p.g * p.length * (1 - math.cos(p.amplitude))
        return {
            "precession_rate": rate,
            "earth_precession_period": 2 * math.pi / (rate / p.earth_rate_scale) / 3600,
            "energy_drift": float(np.max(np.abs(energy - energy[0])) / scale),
        }

    def predict(self, p: FoucaultParams) -> dict[str, float]:
        model_rate = theory.airy_corrected_rate(_model_rate(p), p.latitude, p.amplitude)
        earth_rate = theory.airy_corrected_rate(theory.EARTH_RATE, p.latitude, p.amplitude)
        return {
            "precession_rate": model_rate,
            "earth_precession_period": 2 * math.pi / earth_rate / 3600,
            "energy_drift": 0.0,
        }
