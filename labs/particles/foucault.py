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
from labs.engine.errors import InputError
from labs.engine.extrema import extrema, hermite_at
from labs.engine.overlays import Trail, Vector
from labs.engine.system import COARSE_LADDER, Convergence, Quantity, System, param, register
from labs.engine.tolerance import (
    DEFAULT_ACCURACY,
    FLOOR,
    SAFETY,
    rk4_energy_drift,
    run_duration,
    step_meeting,
)
from labs.particles.common import set_gravity

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory

#: the fewest steps per swing period the default step takes (foucault_timestep)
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
        20.0,
        unit="1",
        min=20.0,
        max=100.0,
        description="swing periods simulated",
        state=True,
        run_length=True,
    )


def _swing_rate(p: FoucaultParams) -> float:
    return math.sqrt(p.g / p.length)


def _model_rate(p: FoucaultParams) -> float:
    return p.earth_rate_scale * theory.EARTH_RATE


def _omega(p: FoucaultParams) -> tuple[float, float, float]:
    rate = _model_rate(p)
    return (0.0, rate * math.cos(p.latitude), rate * math.sin(p.latitude))


#: the vertical Earth rate's terms beyond the closed form are derived
#: (:func:`analytic.foucault.coriolis_pendulum_rate`, exact for the Coriolis force of
#: Omega sin(latitude) alone: to first order -(W/w0)^2 theta0^2/8, W = Omega sin(latitude),
#: and about 0.075 to 0.09 theta0^4 at theta0 = 0.05 to 0.2, where 0.1 theta0^4 was
#: measured); runs with the horizontal part switched off match it to 1.1e-9 at h/2 (the
#: defaults, earth_rate_scale 2000, latitude 0.4, theta0 0.02 and 0.1). What is left is the
#: horizontal Earth rate's, which those runs isolate: -1.1e-6 at the defaults, -4.9e-7 at
#: theta0 = 0.02, -2.9e-6 at 0.1 (about linear in theta0, not theta0^4 as
#: HORIZONTAL_TERM assumes), -4.2e-7 at latitude 0.4 and +1.7e-8 at earth_rate_scale
#: 2000 (it depends on the plane's turn in the run): not derived. RATE_TERM
#: (Omega/w0)^2, measured, covers it (1.07e-6 at the defaults) and is kept for it
RATE_TERM = 2e-3
#: the horizontal part of the Earth's rate, Omega cos(latitude), which the closed form
#: leaves out: the bob, off the vertical by (x, y), sees the rate Omega . n along its rod
#: n, Omega (sin(lat) (1 - rho^2/2L^2) - cos(lat) y/L), a vertical rate modulated by
#: theta0 cot(lat) of itself over each swing. Its share of the measured rate, found by
#: switching that part off in the model, goes as theta0^4 cot^2(lat) times h(Phi), a
#: function of the angle Phi = Omega sin(lat) T the plane turns in the run (not of
#: Omega/w0 at a fixed turn). Measured over latitudes 0.1 to 0.8 rad, amplitudes 0.05 to
#: 0.2 rad, Omega/w0 0.007 to 0.07 and turns of 0.29 to 8.7 rad: h = 6.2e-3 to 8.7e-3
#: Phi^2 up to Phi = 1.2 rad, at most 2.2e-2 beyond; bounded here by
#: min(0.01 Phi^2, 0.03) (checked at seeded random points, tests/test_ranges.py)
HORIZONTAL_TURN_TERM = 0.01
HORIZONTAL_TERM = 0.03
#: the largest Omega/w0 the lab accepts: the measured constants above and RATE_TERM were
#: found up to 0.07; at 0.3 to 0.4 (inside the declared ranges) the rate errs by 5.5e-4
#: to 6.3e-4, beyond the 2e-3 (Omega/w0)^2 once allowed: the model Earth then turns too
#: fast against the swing for the rate to map back to the real Earth's
MAX_RATE_RATIO = 0.1


def horizontal_rate_gap(p: FoucaultParams) -> float:
    """The bound on the horizontal Earth rate's share of the measured rate, relative:
    min(0.01 Phi^2, 0.03) theta0^4 cot^2(latitude), Phi = Omega sin(latitude) T."""
    turn = _model_rate(p) * math.sin(p.latitude) * _duration(p)
    shape = min(HORIZONTAL_TURN_TERM * turn**2, HORIZONTAL_TERM)
    return shape * p.amplitude**4 / math.tan(p.latitude) ** 2


def precession_rk4_error(omega: float, timestep: float) -> float:
    """RK4's relative error on the plane's rate, (w0 h)^4/24: five times its error on the
    swing's own frequency.

    In the horizontal plane z = x + i y obeys z'' + 2 i W z' + w0^2 z = 0 (W the vertical
    Earth rate), whose two circular modes turn at -W + w' and -W - w' (w'^2 = w0^2 + W^2).
    RK4 lowers each mode's rate s by s (s h)^4/120; the plane turns at the mean of the
    two, so it is off by [(w' + W)^5 - (w' - W)^5] h^4/240 = W (w0 h)^4/24 to leading
    order: relative to W, (w0 h)^4/24 (measured: -6.09e-7 between h and h/2 at 100 steps a
    swing, against 15/16 of it, -6.088e-7, at Omega/w0 from 0.002 to 0.03)."""
    return (omega * timestep) ** 4 / 24


def vertical_rate_gap(p: FoucaultParams) -> float:
    """The closed form's gap to the exact rate under the vertical Earth rate (relative):
    |coriolis_pendulum_rate / airy_corrected_rate - 1|, derived (analytic.foucault)."""
    exact = theory.coriolis_pendulum_rate(_model_rate(p), p.latitude, p.amplitude, _swing_rate(p))
    closed = theory.airy_corrected_rate(_model_rate(p), p.latitude, p.amplitude)
    return abs(exact / closed - 1)


def _rate_tolerance(p: FoucaultParams, dt: float) -> float:
    """The gap to the closed form: the vertical Earth rate's, derived
    (:func:`vertical_rate_gap`), and the horizontal rate's, measured: 2e-3 (Omega/w0)^2
    (RATE_TERM) and min(0.01 Phi^2, 0.03) theta0^4 cot^2(latitude); plus RK4's error on
    the plane's rate (w0 h)^4/24 x SAFETY (:func:`precession_rk4_error`) and the floor."""
    ratio = _model_rate(p) / _swing_rate(p)
    gap = vertical_rate_gap(p) + RATE_TERM * ratio**2 + horizontal_rate_gap(p)
    return gap + SAFETY * precession_rk4_error(_swing_rate(p), dt) + FLOOR


def _energy_tolerance(p: FoucaultParams, dt: float) -> float:
    """RK4's energy loss N (w0 h)^6/72 over the run's N steps, x SAFETY (the Coriolis force
    is at right angles to v and adds nothing; measured 1.71e-6 at the defaults, the
    estimate's 1.7e-6)."""
    steps = round(run_duration(p) / dt)
    return SAFETY * rk4_energy_drift(_swing_rate(p), dt, steps) + FLOOR


def foucault_timestep(p: FoucaultParams, accuracy: float) -> float:
    """The step (s) at which RK4's estimated energy loss over the run, N (w0 h)^6/72 (no
    safety factor; it grows as h^5), equals ``accuracy``: bisection in log h, at most
    1/STEPS_PER_SWING of the swing's period (the step the lab had before)."""
    period = 2 * math.pi / _swing_rate(p)

    def estimate(h: float) -> float:
        return rk4_energy_drift(_swing_rate(p), h, math.ceil(_duration(p) / h - 1e-9))

    return step_meeting(estimate, accuracy, period * 1e-6, period / STEPS_PER_SWING)


def _duration(p: FoucaultParams) -> float:
    return p.swings * 2 * math.pi / _swing_rate(p)


_RATE_REASON = (
    "the closed form $\\Omega \\sin\\lambda (1 - 3\\theta_0^2/8)$ leaves, of the "
    "vertical rate $W$, its gap to the exact rate (derived: the spherical pendulum's "
    "apsidal precession in axes turning at $W$, by quadrature; "
    "$-(W/\\omega_0)^2 \\theta_0^2/8$ and about $0.08 \\theta_0^4$), and of the horizontal "
    "rate $0.002 (\\Omega/\\omega_0)^2$ and "
    "$\\min(0.01 \\Phi^2, 0.03) \\theta_0^4 \\cot^2\\lambda$, $\\Phi$ the plane's turn in "
    "the run (measured, not derived), "
    "plus RK4's error on the plane's rate, the mean of its two circular modes' rates: "
    "$(\\omega_0 h)^4/24$, x5"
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
        "($\\Omega/\\omega_0 = 0.023$). Under the vertical rate $W = \\Omega \\sin\\lambda$ "
        "alone the pendulum's rate is derived exactly (in axes turning at $W$ the "
        "Coriolis force becomes a potential $m W^2 \\rho^2/2$, and the plane's rate is $W$ "
        "less the apsidal precession, by quadrature): the closed form misses "
        "$-(W/\\omega_0)^2 \\theta_0^2/8$ and about $0.08\\, \\theta_0^4$ ($4.7 \\times "
        "10^{-7}$ at the defaults), and runs with the horizontal part switched off match "
        "the exact rate to $10^{-9}$. "
        "The closed form has the vertical part of the Earth's rate only: the horizontal "
        "part, $\\Omega \\cos\\lambda$ ($\\lambda$ the latitude), which the model keeps, "
        "changes the measured rate by $-1.1 \\times 10^{-6}$ at the defaults (about linear "
        "in $\\theta_0$) and by up to $0.03\\, \\theta_0^4 \\cot^2 \\lambda$ at low latitude "
        "($2.8 \\times 10^{-4}$ at 0.1 rad of latitude and 0.15 rad of amplitude over 87 "
        "swings): measured, not derived, and in the tolerance as "
        "$2 \\times 10^{-3} (\\Omega/\\omega_0)^2$ and that term. A scaled "
        f"Earth rate above {MAX_RATE_RATIO:g} of the swing's is refused. "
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
            "RK4's energy loss $N (\\omega_0 h)^6/72$ over N steps, x5",
        ),
    )
    convergence = Convergence("energy_drift", factors=COARSE_LADDER, expected_order=5.0)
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

    def check(self, p: FoucaultParams) -> None:
        ratio = _model_rate(p) / _swing_rate(p)
        if ratio > MAX_RATE_RATIO:
            most = MAX_RATE_RATIO / (theory.EARTH_RATE / _swing_rate(p))
            raise InputError(
                f"the model Earth turns too fast against the swing: earth_rate_scale = "
                f"{p.earth_rate_scale:g} makes Omega/w0 = {ratio:.3g} (w0 = sqrt(g/L) = "
                f"{_swing_rate(p):.4g} rad/s), above {MAX_RATE_RATIO:g}, where the rate no "
                f"longer maps back to the real Earth's; give earth_rate_scale <= {most:.4g}, "
                "a shorter length or a larger g"
            )

    def edit(self, spec: mujoco.MjSpec, p: FoucaultParams) -> None:
        set_gravity(spec, p.g)
        spec.body("pendulum").ipos = [0, 0, -p.length]
        spec.geom("rod").fromto = [0, 0, 0, 0, 0, -p.length]
        spec.geom("bob").pos = [0, 0, -p.length]
        spec.site("bob").pos = [0, 0, -p.length]
        spec.geom("ground").pos = [0, 0, -1.1 * p.length]

    #: the energy drift's estimated error the default step is chosen for (relative)
    accuracy = DEFAULT_ACCURACY

    def timestep(self, p: FoucaultParams) -> float:
        # from the convergence quantity's own error model, RK4's energy loss over the run
        # (foucault_timestep): was STEPS_PER_SWING (100) a swing whatever the run's length,
        # 1.7e-6 estimated (1.71e-6 measured) at the defaults' 20 swings, 8.5e-6 at 100
        return foucault_timestep(p, DEFAULT_ACCURACY)

    def timestep_for(self, p: FoucaultParams, accuracy: float | None) -> float:
        return foucault_timestep(p, DEFAULT_ACCURACY if accuracy is None else accuracy)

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
