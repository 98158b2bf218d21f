"""The gyrocompass on a turning Earth (Housner & Hudson 7.14; scaled models, 1.8).

How the Earth turns in the model. The Earth is a body on a hinge ("earth_spin") with a
moment of inertia of 1e12 kg m^2, started at the Earth rate Omega: a mocap Earth would
carry no velocity into the dynamics and the gyro would never seek north (FIDELITY.md).
Gravity turns with the Earth: the compass's station sits R = g cos(lambda)/Omega^2 from the
Earth's axis, so that the centrifugal field there is exactly the horizontal part of the
local vertical, and the model's (fixed) gravity, (0, 0, -g sin(lambda)) along the axis, is
its axial part. Everything is then native MuJoCo physics evaluated at every RK4 stage.
The reduced equations in ``analytic/gyrocompass.py`` show that the compass's motion does
not depend on R: the centrifugal field's uniform part is the gravity, its gradient enters
with the Omega^2 terms already in the rigid-body kinetic energy.

Tolerances. For an oscillation of angular frequency w, RK4's relative frequency error is
(w h)^4 / 120 and its energy loss per step (w h)^6 / 72; SAFETY = 10 covers the higher
harmonics of a large swing and the couplings, as in labs/pendulum.py. FLOOR is what the
measurement itself resolves (Hermite crossings, float64 sums).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from analytic import gyrocompass as theory
from labs.engine import measure
from labs.engine.errors import InputError
from labs.engine.system import Convergence, Quantity, System, param, register

SAFETY = 10.0
FLOOR = 1e-10
#: the Earth's moment of inertia in the model (kg m^2), as in the model files
EARTH_INERTIA = 1e12
#: latitude range (rad): +-85 deg; at the poles there is no north to seek
LATITUDE_LIMIT = math.radians(85.0)
#: steps per period of the slow motion at the default timestep
STEPS_PER_PERIOD = 60


def rk4_phase_error(omega: float, timestep: float) -> float:
    """RK4's relative frequency error on an oscillation of angular frequency omega."""
    return (omega * timestep) ** 4 / 120


def rk4_energy_drift(omega: float, timestep: float, nstep: int) -> float:
    """RK4's relative energy loss after nstep steps on an oscillation of frequency omega."""
    return nstep * (omega * timestep) ** 6 / 72


def _earth_rate(p) -> float:  # noqa: ANN001
    return p.earth_rate_scale * theory.EARTH_RATE


def _place_station(spec, latitude: float, earth_rate: float, g: float) -> None:  # noqa: ANN001
    """The station R = g cos(lambda)/Omega^2 from the Earth's axis, axes east-north-up.

    With the station at (-R, 0, 0) in the Earth's frame, up is (cos l, 0, sin l): the
    centrifugal field Omega^2 R along -x plus gravity -g sin(l) along z make -g up.
    """
    c, s = math.cos(latitude), math.sin(latitude)
    radius = g * c / earth_rate**2
    spec.option.gravity = [0.0, 0.0, -g * s]
    station = spec.body("station")
    station.pos = [-radius, 0.0, 0.0]
    # x = east (0, 1, 0), y = north (-s, 0, c) in the Earth's frame; up = (c, 0, s)
    station.alt.xyaxes = [0.0, 1.0, 0.0, -s, 0.0, c]
    # the Earth's centre of mass at the station: MuJoCo computes a tree's composite
    # inertias about its root's subtree centre of mass, and an offset of R there would cost
    # the gyro's dynamics log10(m R^2 / I) digits (1e-3 relative at R = 1.3e5 m)
    spec.body("earth").ipos = [-radius, 0.0, 0.0]
    spec.light("key").pos = [-radius, -3.0, 3.0]


def _check_common(p) -> None:  # noqa: ANN001
    if p.rotor_transverse_inertia * 2 < p.rotor_axial_inertia - 1e-15:
        raise InputError(
            f"rotor_axial_inertia = {p.rotor_axial_inertia:g} kg m^2 exceeds twice "
            f"rotor_transverse_inertia = {p.rotor_transverse_inertia:g} kg m^2: no rigid "
            "body has such moments (triangle inequality C <= 2 B for a symmetric rotor)")


# ---- the gyro held horizontal, free in azimuth --------------------------------------------

@dataclass(frozen=True)
class HorizontalParams:
    spin: float = param(50.0, unit="rad/s", min=1.0, max=5000.0,
                        description="absolute spin w3 of the rotor about its axis at the start "
                                    "(relative spin plus the Earth rate's component on the "
                                    "axis); H = C w3 stays constant")
    rotor_axial_inertia: float = param(0.01, unit="kg m^2", min=1e-4, max=10.0,
                                       description="rotor's moment C about its spin axis")
    rotor_transverse_inertia: float = param(0.005, unit="kg m^2", min=5e-5, max=10.0,
                                            description="rotor's moment B about a diameter")
    gimbal_inertia: float = param(0.01, unit="kg m^2", min=1e-5, max=10.0,
                                  description="the azimuth gimbal's moment about any axis "
                                              "through the pivot (isotropic)")
    latitude: float = param(math.radians(45.0), unit="rad", min=-LATITUDE_LIMIT,
                            max=LATITUDE_LIMIT,
                            description="latitude lambda of the station (+-85 deg; none at "
                                        "the poles)")
    earth_rate_scale: float = param(7000.0, unit="1", min=100.0, max=20000.0,
                                    description="Omega / 7.2921e-5 rad/s: how much faster the "
                                                "model Earth turns than the real one")
    amplitude: float = param(0.5, unit="rad", min=0.001, max=2.5,
                             description="initial azimuth phi0 of the spin axis from north, "
                                         "released at rest relative to the Earth")
    g: float = param(9.81, unit="m/s^2", min=0.1, max=100.0, description="gravity g")
    periods: float = param(4.0, unit="1", min=1.0, max=50.0,
                           description="number of periods simulated")


def _horizontal_terms(p: HorizontalParams) -> tuple[float, float, float]:
    spin_momentum = p.rotor_axial_inertia * p.spin
    return theory.horizontal_stiffnesses(
        spin_momentum, p.rotor_transverse_inertia, (p.gimbal_inertia,) * 3, _earth_rate(p),
        p.latitude)


def _horizontal_period(p: HorizontalParams) -> float:
    return theory.horizontal_period(
        p.rotor_axial_inertia * p.spin, p.rotor_transverse_inertia, (p.gimbal_inertia,) * 3,
        _earth_rate(p), p.latitude, p.amplitude)


def _horizontal_omega(p: HorizontalParams) -> float:
    """The rate at which the swing's phase advances at its fastest (the bottom of the
    swing): the linear frequency sqrt((K0 - kappa)/I_z) times max(1, 2 sin(phi0/2)), as for
    a pendulum, whose angular speed at the bottom is 2 sin(phi0/2) sqrt(g/L)."""
    inertia, k0, kappa = _horizontal_terms(p)
    return math.sqrt((k0 - kappa) / inertia) * max(1.0, 2 * math.sin(p.amplitude / 2))


def _horizontal_nstep(p: HorizontalParams, dt: float) -> int:
    return int(math.ceil(p.periods * _horizontal_period(p) / dt - 1e-9))


def _horizontal_energy_tolerance(p: HorizontalParams, dt: float) -> float:
    """SAFETY N (w h)^6 / 72: RK4's energy loss over the run (w from _horizontal_omega)."""
    return SAFETY * rk4_energy_drift(_horizontal_omega(p), dt, _horizontal_nstep(p, dt))


def _horizontal_period_tolerance(p: HorizontalParams, dt: float) -> float:
    """RK4's two effects on the measured period, relative (as for the simple pendulum):

    * phase: SAFETY (w h)^4 / 120 at the swing's fastest phase rate;
    * decay: the energy RK4 removes shrinks the amplitude by
      d(phi0) = (1 - cos phi0)/sin phi0 dE/E, and the period follows, |d ln T/d phi0|
      d(phi0): with dE/E the whole run's bound, already an upper estimate. It matters only
      near phi0 = pi, where the period depends steeply on the amplitude.
    """
    phase = SAFETY * rk4_phase_error(_horizontal_omega(p), dt)
    step = 1e-6
    amplitudes = (p.amplitude - step, min(p.amplitude + step, math.pi - 1e-6))
    periods = [theory.horizontal_period(p.rotor_axial_inertia * p.spin,
                                        p.rotor_transverse_inertia, (p.gimbal_inertia,) * 3,
                                        _earth_rate(p), p.latitude, a) for a in amplitudes]
    slope = (math.log(periods[1]) - math.log(periods[0])) / (amplitudes[1] - amplitudes[0])
    lost = (1 - math.cos(p.amplitude)) / math.sin(p.amplitude) \
        * _horizontal_energy_tolerance(p, dt) / SAFETY
    return phase + abs(slope) * lost + FLOOR


def _earth_rate_change(p, spin_momentum: float) -> float:  # noqa: ANN001
    """Bound on the Earth's relative rate change from the gyro's reaction: the gyro's
    angular momentum about the Earth's axis changes by at most 2 (H + I_gyro Omega)."""
    return 2 * spin_momentum / (EARTH_INERTIA * _earth_rate(p))


@register
class HorizontalGyrocompass(System):
    name = "gyrocompass"
    title = "Gyrocompass: spin axis held horizontal, free in azimuth"
    section = "7.14"
    tags = ("gyroscope", "core", "conservative", "rigid body", "rotating frame")
    model_file = "gyrocompass/horizontal.xml"
    Params = HorizontalParams
    named_elements = ("earth", "earth_spin", "station", "gimbal", "azimuth", "rotor", "spin",
                      "azimuth_rate", "earth_rate", "rotor_rate", "key")
    notes = (
        "A rotor spinning about a horizontal axis that is free to turn about the vertical, on "
        "an Earth turning at Omega: the axis swings about the meridian as a pendulum swings "
        "about the vertical, I_z phi'' = -H Omega cos(lambda) sin(phi), "
        "T = 2 pi sqrt(I_z/(H Omega cos(lambda))) (7.14). H is the ABSOLUTE spin momentum "
        "C (sigma' + Omega cos(lambda) cos(phi)), which the frictionless spin bearing keeps; "
        "the spin relative to the Earth changes as the axis swings. The Earth's rate also "
        "turns the rotor and gimbal with it and adds -kappa sin(phi) cos(phi), "
        "kappa = (Omega cos(lambda))^2 (A_t + B - A_s): with Omega exaggerated that is an "
        "order Omega B/H correction to the period (here about 3e-3), included in the "
        "prediction with the exact large-amplitude integral. Only the horizontal component "
        "of the Earth's rate directs the axis: at the poles there is none and the gyro has "
        "no preferred azimuth (its period grows as 1/sqrt(cos(lambda))); latitudes beyond "
        "+-85 deg are refused. The Earth is a hinge with 1e12 kg m^2 started at Omega; the "
        "gyro's reaction changes Omega by less than 1e-10. Convergence: the period error "
        "falls as h^4 (RK4).")
    quantities = (
        Quantity("period", "s", "period of the azimuth swing about the meridian", "relative",
                 lambda p, dt: _horizontal_period_tolerance(p, dt),
                 "RK4 frequency error 10 (w h)^4/120 at the swing's fastest phase rate, plus the "
                 "period shift of the amplitude RK4's energy loss removes"),
        Quantity("period_over_book", "1",
                 "T / (2 pi sqrt(I_z/(H Omega cos lambda))): amplitude and Omega^2 effects",
                 "relative", lambda p, dt: _horizontal_period_tolerance(p, dt),
                 "as the period: the book's period is a closed form"),
        Quantity("jacobi_drift", "1",
                 "max |E_J - E_J0| / (H Omega cos(lambda) (1 - cos phi0)), "
                 "E_J = I_z phi'^2/2 - K0 cos(phi) - kappa sin^2(phi)/2", "absolute",
                 lambda p, dt: _horizontal_energy_tolerance(p, dt)
                 + _earth_rate_change(p, p.rotor_axial_inertia * p.spin) + FLOOR,
                 "RK4 energy loss N (w h)^6/72 x10, plus the Earth's rate change "
                 "2 H/(I_E Omega)"),
        Quantity("spin_momentum_drift", "1", "max |H - H0| / H0, H = C w3 from the rotor's "
                 "gyro sensor", "absolute",
                 lambda p, dt: SAFETY * p.rotor_axial_inertia * _earth_rate(p)
                 * math.cos(p.latitude) * p.amplitude / (p.rotor_axial_inertia * p.spin)
                 * rk4_phase_error(_horizontal_omega(p), dt) * 2 * math.pi * p.periods
                 + FLOOR,
                 "H = C (sigma' + Omega c cos phi) is exact for the ODE; RK4's phase error "
                 "in phi, phi0 2 pi n (w h)^4/120, enters through C Omega c sin(phi) dphi, x10"),
    )
    convergence = Convergence("period", factors=(1.0, 0.5, 0.25, 0.125), expected_order=4.0)

    def check(self, p: HorizontalParams) -> None:
        _check_common(p)
        inertia, k0, kappa = _horizontal_terms(p)
        if kappa >= k0 * (1 - math.sin(p.amplitude / 2) ** 2) or kappa >= k0:
            raise InputError(
                f"spin = {p.spin:g} rad/s is too low for earth_rate_scale = "
                f"{p.earth_rate_scale:g}: the Earth rate's couple on the turning rotor "
                f"(kappa = {kappa:.3g} N m) exceeds the gyroscopic one (H Omega cos(lambda) = "
                f"{k0:.3g} N m) and the axis does not seek north")

    def edit(self, spec, p: HorizontalParams) -> None:  # noqa: ANN001
        _place_station(spec, p.latitude, _earth_rate(p), p.g)
        rotor = spec.body("rotor")
        rotor.inertia = [p.rotor_transverse_inertia, p.rotor_axial_inertia,
                         p.rotor_transverse_inertia]
        spec.body("gimbal").inertia = [p.gimbal_inertia] * 3
        spec.body("earth").inertia = [EARTH_INERTIA] * 3

    def timestep(self, p: HorizontalParams) -> float:
        # 60 steps per radian-cycle of the fastest phase rate: 10 (2 pi/60)^4/120 = 1e-5
        return 2 * math.pi / _horizontal_omega(p) / STEPS_PER_PERIOD

    def duration(self, p: HorizontalParams) -> float:
        return p.periods * _horizontal_period(p)

    def initial_states(self, data, p: HorizontalParams):  # noqa: ANN001, ANN201
        omega = _earth_rate(p)
        data.joint("earth_spin").qvel = omega
        data.joint("azimuth").qpos = p.amplitude
        # absolute spin w3 = relative spin + the Earth rate's component on the axis
        data.joint("spin").qvel = p.spin - omega * math.cos(p.latitude) * math.cos(p.amplitude)
        yield

    def measure(self, trajectories, p: HorizontalParams) -> dict[str, float]:  # noqa: ANN001
        traj = trajectories[0]
        phi, rate = traj.sensor("azimuth"), traj.sensor("azimuth_rate")
        period = measure.period(measure.crossings(traj.time, phi, rate), per_crossing=0.5)
        inertia, k0, kappa = _horizontal_terms(p)
        jacobi = theory.horizontal_jacobi(inertia, k0, kappa, phi, rate)
        spin_momentum = p.rotor_axial_inertia * traj.sensor("rotor_rate")[:, 1]
        book = theory.horizontal_period_gyroscopic(p.rotor_axial_inertia * p.spin, inertia,
                                                   _earth_rate(p), p.latitude)
        return {
            "period": period,
            "period_over_book": period / book,
            "jacobi_drift": float(np.max(np.abs(jacobi - jacobi[0]))
                                  / (k0 * (1 - math.cos(p.amplitude)))),
            "spin_momentum_drift": measure.relative_drift(spin_momentum),
        }

    def predict(self, p: HorizontalParams) -> dict[str, float]:
        inertia, _, _ = _horizontal_terms(p)
        period = _horizontal_period(p)
        book = theory.horizontal_period_gyroscopic(p.rotor_axial_inertia * p.spin, inertia,
                                                   _earth_rate(p), p.latitude)
        return {"period": period, "period_over_book": period / book, "jacobi_drift": 0.0,
                "spin_momentum_drift": 0.0}
