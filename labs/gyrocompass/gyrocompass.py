"""Gyrocompass: spin axis held horizontal, free in azimuth (Housner & Hudson 7.14): the
declaration of ``gyrocompass``; the family's shared helpers are in
``labs.gyrocompass.common``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from analytic import gyrocompass as theory
from labs.engine import measure
from labs.engine.errors import InputError
from labs.engine.overlays import Plot, Vector
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import (
    DEFAULT_ACCURACY,
    FLOOR,
    SAFETY,
    default_steps,
    rk4_energy_drift,
    rk4_phase_error,
    roundoff,
    step_meeting,
)
from labs.gyrocompass.common import (
    EARTH_INERTIA,
    LATITUDE_LIMIT,
    NORTH,
    _check_common,
    _earth_rate,
    _place_station,
    _rotor_transverse_split,
)

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory


@dataclass(frozen=True)
class HorizontalParams:
    spin: float = param(
        50.0,
        unit="rad/s",
        min=1.0,
        max=5000.0,
        description="absolute spin $\\omega_3$ of the rotor about its axis at the start "
        "(relative spin plus the Earth rate's component on the "
        "axis); $H = C \\omega_3$ stays constant",
    )
    rotor_axial_inertia: float = param(
        0.01, unit="kg m^2", min=1e-4, max=10.0, description="rotor's moment C about its spin axis"
    )
    rotor_transverse_inertia: float = param(
        0.005, unit="kg m^2", min=5e-5, max=10.0, description="rotor's moment B about a diameter"
    )
    gimbal_inertia: float = param(
        0.01,
        unit="kg m^2",
        min=1e-5,
        max=10.0,
        description="the azimuth gimbal's moment about any axis through the pivot (isotropic)",
    )
    latitude: float = param(
        math.radians(45.0),
        unit="rad",
        min=-LATITUDE_LIMIT,
        max=LATITUDE_LIMIT,
        description="latitude $\\lambda$ of the station (+-85 deg; none at the poles)",
    )
    earth_rate_scale: float = param(
        7000.0,
        unit="1",
        min=100.0,
        max=20000.0,
        description="$\\Omega$ / 7.2921e-5 rad/s: how much faster the "
        "model Earth turns than the real one",
    )
    amplitude: float = param(
        0.5,
        unit="rad",
        min=0.001,
        max=2.5,
        description="initial azimuth $\\varphi_0$ of the spin axis from north, "
        "released at rest relative to the Earth",
    )
    g: float = param(9.81, unit="m/s^2", min=0.1, max=100.0, description="gravity g")
    periods: float = param(
        4.0,
        unit="1",
        min=1.0,
        max=50.0,
        description="number of periods simulated",
        run_length=True,
    )


def _horizontal_terms(p: HorizontalParams) -> tuple[float, float, float]:
    spin_momentum = p.rotor_axial_inertia * p.spin
    return theory.horizontal_stiffnesses(
        spin_momentum,
        p.rotor_transverse_inertia,
        (p.gimbal_inertia,) * 3,
        _earth_rate(p),
        p.latitude,
    )


def _jacobi_drift(p: HorizontalParams, phi: np.ndarray, rate: np.ndarray) -> float:
    """max |E_J - E_J0| / (K0 (1 - cos phi0)) of the simulated swing (phi, phi'): the Jacobi
    integral E_J = I_z phi'^2/2 - K0 cos(phi) - kappa sin^2(phi)/2 with the closed-form
    terms, so it is evaluated at the comparison, outside the measurement."""
    inertia, k0, kappa = _horizontal_terms(p)
    jacobi = theory.horizontal_jacobi(inertia, k0, kappa, phi, rate)
    return float(np.max(np.abs(jacobi - jacobi[0])) / (k0 * (1 - math.cos(p.amplitude))))


def _horizontal_book_period(p: HorizontalParams) -> float:
    """The book's gyroscopic period 2 pi sqrt(I_z/(H Omega cos lambda)) [s]."""
    inertia, _, _ = _horizontal_terms(p)
    return theory.horizontal_period_gyroscopic(
        p.rotor_axial_inertia * p.spin, inertia, _earth_rate(p), p.latitude
    )


def _horizontal_period(p: HorizontalParams) -> float:
    return theory.horizontal_period(
        p.rotor_axial_inertia * p.spin,
        p.rotor_transverse_inertia,
        (p.gimbal_inertia,) * 3,
        _earth_rate(p),
        p.latitude,
        p.amplitude,
    )


def _horizontal_omega(p: HorizontalParams) -> float:
    """The rate at which the swing's phase advances at its fastest (the bottom of the
    swing): the linear frequency sqrt((K0 - kappa)/I_z) times max(1, 2 sin(phi0/2)), as for
    a pendulum, whose angular speed at the bottom is 2 sin(phi0/2) sqrt(g/L)."""
    inertia, k0, kappa = _horizontal_terms(p)
    return math.sqrt((k0 - kappa) / inertia) * max(1.0, 2 * math.sin(p.amplitude / 2))


def _horizontal_nstep(p: HorizontalParams, dt: float) -> int:
    return default_steps(p, dt)


def _horizontal_energy_tolerance(p: HorizontalParams, dt: float) -> float:
    """SAFETY N (w h)^6 / 72: RK4's energy loss over the run (w from _horizontal_omega)."""
    return SAFETY * rk4_energy_drift(_horizontal_omega(p), dt, _horizontal_nstep(p, dt))


def _horizontal_period_terms(p: HorizontalParams, dt: float) -> tuple[float, float]:
    """RK4's two effects on the measured period, relative (as for the simple pendulum):

    * phase: (w h)^4 / 120 at the swing's fastest phase rate;
    * decay: the energy RK4 removes shrinks the amplitude by
      d(phi0) = (1 - cos phi0)/sin phi0 dE/E, and the period follows, |d ln T/d phi0|
      d(phi0): with dE/E the whole run's bound, already an upper estimate. It matters only
      near phi0 = pi, where the period depends steeply on the amplitude.
    """
    phase = rk4_phase_error(_horizontal_omega(p), dt)
    step = 1e-6
    amplitudes = (p.amplitude - step, min(p.amplitude + step, math.pi - 1e-6))
    periods = [
        theory.horizontal_period(
            p.rotor_axial_inertia * p.spin,
            p.rotor_transverse_inertia,
            (p.gimbal_inertia,) * 3,
            _earth_rate(p),
            p.latitude,
            a,
        )
        for a in amplitudes
    ]
    slope = (math.log(periods[1]) - math.log(periods[0])) / (amplitudes[1] - amplitudes[0])
    lost = (
        (1 - math.cos(p.amplitude))
        / math.sin(p.amplitude)
        * _horizontal_energy_tolerance(p, dt)
        / SAFETY
    )
    return phase, abs(slope) * lost


def _horizontal_period_tolerance(p: HorizontalParams, dt: float) -> float:
    """SAFETY times the phase term, plus the decay term (already an upper estimate, so no
    safety factor), plus the measurement floor: :func:`_horizontal_period_terms`."""
    phase, decay = _horizontal_period_terms(p, dt)
    return SAFETY * phase + decay + FLOOR


def horizontal_timestep(p: HorizontalParams, accuracy: float) -> float:
    """The step at which the estimated period error, phase + decay
    (:func:`_horizontal_period_terms`), equals ``accuracy``: bisection in log h (the
    estimate grows monotonically with h), at most 1/20 of a radian-cycle of the swing's
    fastest phase rate."""
    cycle = 2 * math.pi / _horizontal_omega(p)
    return step_meeting(
        lambda h: sum(_horizontal_period_terms(p, h)), accuracy, cycle * 1e-7, cycle / 20
    )


def _earth_rate_change(p: Any, spin_momentum: float) -> float:
    """Bound on the Earth's relative rate change from the gyro's reaction: the gyro's
    angular momentum about the Earth's axis changes by at most 2 (H + I_gyro Omega)."""
    return 2 * spin_momentum / (EARTH_INERTIA * _earth_rate(p))


def _spin_momentum_tolerance(p: HorizontalParams, dt: float) -> float:
    """Bound on max |H - H0| / H0 under RK4 (H = C (sigma' + Omega c cos(phi)) is exact for
    the ODE), from two effects of the scheme on the swing, at its linear rate w:

    * RK4 conserves a nearby invariant H + O((w h)^4) x the swing's part of H, so H swings
      with the axis (largest at the bottom, phi = 0): peak to peak 2 (w h)^4/120 of that
      part, C Omega cos(lambda) (1 - cos phi0) / H;
    * RK4 drains the swing's energy, N (w h)^6/72 of it after N steps (:func:`rk4_energy_drift`),
      and an energy dE exchanged with the rotor changes its momentum by dE / w3: relative
      C dE / H^2, with the swing's energy K0 (1 - cos phi0) = H Omega c (1 - cos phi0) the
      same part of H again.

    Measured at the defaults: 1.9e-9 against 8.8e-10 and 3.9e-9 for the two terms (the
    bottom's peak is 2.1x the first; the drift 0.44x the second, the energy bound's
    upper estimate); the first falls as h^4 (dt x 2 to x 1/4: 29, 15.5, 15.8 per halving), the
    drift as h^5 per period; checked at phi0 = 0.05 and 2.0 rad and over 16 periods.
    At large amplitude the swing's linear rate, not its fastest phase rate, is the one
    that fits (2.1e-9 at phi0 = 2 rad, where the fastest rate would give 8x that)."""
    inertia, k0, kappa = _horizontal_terms(p)
    linear_rate = math.sqrt((k0 - kappa) / inertia)
    spin_momentum = p.rotor_axial_inertia * p.spin
    swing_part = (
        p.rotor_axial_inertia
        * _earth_rate(p)
        * math.cos(p.latitude)
        * (1 - math.cos(p.amplitude))
        / spin_momentum
    )
    invariant = 2 * rk4_phase_error(linear_rate, dt)
    drained = rk4_energy_drift(linear_rate, dt, _horizontal_nstep(p, dt))
    return SAFETY * swing_part * (invariant + drained) + roundoff(_horizontal_nstep(p, dt))


@register
class HorizontalGyrocompass(System):
    name = "gyrocompass"
    view_plot = Plot("joint", ("azimuth",), "azimuth of the gimbal")
    overlays = (
        Vector(
            "spin_axis",
            at="rotor",
            kind="angular_momentum",
            body="rotor",
            scale=lambda p: 0.35 / (p.rotor_axial_inertia * p.spin),
            unit="kg m^2/s",
            description="the rotor's angular momentum H, along its spin axis; I3 w draws 0.35 m",
        ),
        NORTH,
    )
    title = "Gyrocompass: spin axis held horizontal, free in azimuth"
    section = "7.14"
    tags = ("gyroscope", "core", "conservative", "rigid body", "rotating frame")
    model_file = "gyrocompass/horizontal.xml"
    Params = HorizontalParams
    named_elements = (
        "earth",
        "earth_spin",
        "station",
        "gimbal",
        "azimuth",
        "rotor",
        "spin",
        "azimuth_rate",
        "earth_rate",
        "rotor_rate",
        "key",
    )
    #: the 3-D view holds the station (east-north-up, turning with the Earth 27 m from its
    #: axis) fixed: the compass swings about the local meridian instead of orbiting
    view_frame = "station"
    notes = (
        "A rotor spinning about a horizontal axis that is free to turn about the vertical, on "
        "an Earth turning at $\\Omega$: the axis swings about the meridian as a pendulum "
        "swings about the vertical, $I_z \\ddot\\phi = -H \\Omega \\cos\\lambda \\sin\\phi$, "
        "$T = 2 \\pi \\sqrt{I_z/(H \\Omega \\cos\\lambda)}$ (7.14). $H$ is the ABSOLUTE spin "
        "momentum $C (\\dot\\sigma + \\Omega \\cos\\lambda \\cos\\phi)$, which the "
        "frictionless spin bearing keeps; the spin relative to the Earth changes as the "
        "axis swings. The Earth's rate also turns the rotor and gimbal with it and adds "
        "$-\\kappa \\sin\\phi \\cos\\phi$, $\\kappa = (\\Omega \\cos\\lambda)^2 (A_t + B - A_s)$: "
        "with $\\Omega$ exaggerated that is an order $\\Omega B/H$ correction to the period "
        "(here about $3 \\times 10^{-3}$), included in the "
        "prediction with the exact large-amplitude integral. Only the horizontal component "
        "of the Earth's rate directs the axis: at the poles there is none and the gyro has "
        "no preferred azimuth (its period grows as $1/\\sqrt{\\cos\\lambda}$); latitudes "
        "beyond ±85 deg are refused. The Earth is a hinge with $10^{16}$ kg m² started at "
        "$\\Omega$; the gyro's reaction changes $\\Omega$ by less than $10^{-13}$. "
        "Convergence: the period error falls as $h^4$ (RK4)."
    )
    quantities = (
        Quantity(
            "period",
            "s",
            "period of the azimuth swing about the meridian",
            "relative",
            lambda p, dt: _horizontal_period_tolerance(p, dt),
            "RK4 frequency error $5 (\\omega h)^4/120$ at the swing's fastest phase rate, plus the "
            "period shift of the amplitude RK4's energy loss removes",
        ),
        Quantity(
            "period_over_book",
            "1",
            "$T / (2 \\pi \\sqrt{I_z/(H \\Omega \\cos\\lambda)})$: amplitude and "
            "$\\Omega^2$ effects",
            "relative",
            lambda p, dt: _horizontal_period_tolerance(p, dt),
            "as the period: the book's period is a closed form",
            presented=lambda p, period: period / _horizontal_book_period(p),
        ),
        Quantity(
            "jacobi_drift",
            "1",
            "$\\max |E_J - E_{J0}| / (H \\Omega \\cos\\lambda (1 - \\cos\\phi_0))$, "
            "$E_J = I_z \\dot{\\phi}^2/2 - K_0 \\cos\\phi - \\kappa \\sin^2\\phi/2$",
            "absolute",
            lambda p, dt: (
                _horizontal_energy_tolerance(p, dt)
                + _earth_rate_change(p, p.rotor_axial_inertia * p.spin)
                + FLOOR
            ),
            "RK4 energy loss $N (\\omega h)^6/72$ x SAFETY, plus the Earth's rate change "
            "$2 H/(I_E \\Omega)$",
            presented=lambda p, swing: _jacobi_drift(p, *swing),
        ),
        Quantity(
            "spin_momentum_drift",
            "1",
            "$\\max |H - H_0| / H_0$, $H = C \\omega_3$ from the rotor's gyro sensor",
            "absolute",
            lambda p, dt: _spin_momentum_tolerance(p, dt),
            "$H = C (\\sigma' + \\Omega c \\cos\\varphi)$ is exact for the ODE; RK4 keeps a "
            "nearby $H$ that swings with the axis, peak to peak $2 (\\omega h)^4/120$ of "
            "$C \\Omega c (1 - \\cos\\varphi_0)/H$, and the swing energy it drains, "
            "$N (\\omega h)^6/72$, moves $H$ by $\\delta E/\\omega_3$; x SAFETY, plus "
            "round-off $4 \\epsilon N$",
        ),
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
                f"{k0:.3g} N m) and the axis does not seek north"
            )

    def edit(self, spec: mujoco.MjSpec, p: HorizontalParams) -> None:
        _place_station(spec, p.latitude, _earth_rate(p), p.g)
        # the rotor's transverse moment on the gimbal, but for the C/2 a rigid body needs
        # (the gimbal holds the spin axis along its y): the same equations of motion
        own, carried = _rotor_transverse_split(p)
        spec.body("rotor").inertia = [own, p.rotor_axial_inertia, own]
        spec.body("gimbal").inertia = [
            p.gimbal_inertia + carried,
            p.gimbal_inertia,
            p.gimbal_inertia + carried,
        ]
        spec.body("earth").inertia = [EARTH_INERTIA] * 3

    #: the period's estimated error the default step is chosen for (relative)
    accuracy = DEFAULT_ACCURACY

    def timestep(self, p: HorizontalParams) -> float:
        # from the period's own error model (phase and decay, horizontal_timestep): was 60
        # steps per radian-cycle of the fastest phase rate, (2 pi/60)^4/120 = 1.0e-6 of
        # phase error whatever the amplitude; near phi0 = pi the decay term dominates
        return horizontal_timestep(p, DEFAULT_ACCURACY)

    def timestep_for(self, p: HorizontalParams, accuracy: float | None) -> float:
        return horizontal_timestep(p, DEFAULT_ACCURACY if accuracy is None else accuracy)

    def duration(self, p: HorizontalParams) -> float:
        return p.periods * _horizontal_period(p)

    def initial_states(self, data: mujoco.MjData, p: HorizontalParams) -> Iterator[None]:
        omega = _earth_rate(p)
        data.joint("earth_spin").qvel = omega
        data.joint("azimuth").qpos = p.amplitude
        # absolute spin w3 = relative spin + the Earth rate's component on the axis
        data.joint("spin").qvel = p.spin - omega * math.cos(p.latitude) * math.cos(p.amplitude)
        yield

    def measure(self, trajectories: list[Trajectory], p: HorizontalParams) -> dict[str, float]:
        traj = trajectories[0]
        phi, rate = traj.sensor("azimuth"), traj.sensor("azimuth_rate")
        period = measure.period(measure.crossings(traj.time, phi, rate), per_crossing=0.5)
        spin_momentum = p.rotor_axial_inertia * traj.sensor("rotor_rate")[:, 1]
        return {
            "period": period,
            "period_over_book": period,  # presented as T / the book's period
            "jacobi_drift": (phi, rate),  # presented as E_J's drift (its terms are closed forms)
            "spin_momentum_drift": measure.relative_drift(spin_momentum),
        }

    def predict(self, p: HorizontalParams) -> dict[str, float]:
        inertia, _, _ = _horizontal_terms(p)
        period = _horizontal_period(p)
        book = theory.horizontal_period_gyroscopic(
            p.rotor_axial_inertia * p.spin, inertia, _earth_rate(p), p.latitude
        )
        return {
            "period": period,
            "period_over_book": period / book,
            "jacobi_drift": 0.0,
            "spin_momentum_drift": 0.0,
        }
