"""What the gyrocompass labs share: the helpers, parameter bases and tolerances that more
than one of the family's systems (or its tests) use."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from analytic import closed_form_cache
from analytic import gyrocompass as theory
from labs.engine import measure
from labs.engine.errors import InputError
from labs.engine.overlays import Plot, Vector
from labs.engine.system import Quantity, System, param
from labs.engine.tolerance import (
    BOUND,
    DEFAULT_ACCURACY,
    EPS,
    FLOOR,
    RK4_STAGE_WEIGHT,
    SAFETY,
    default_steps,
    rk4_phase_error,
    roundoff_over_run,
    run_duration,
)

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory

#: the Earth's moment of inertia in the model (kg m^2), as in the model files. The compass
#: sits R from the Earth's axis, so a pendulum swinging east-west trades momentum with the
#: Earth through the mass-matrix term m R l: its accelerations change by about
#: (m R l)^2 / (I_E J). At 1e12 kg m^2 that was 1.7e-8 at R = 200 m, phi = 1.2 rad (a test
#: caught it) and would reach 1e-4 on the nutation at the smallest Earth-rate scale; at
#: 1e16 it is below 1e-8 everywhere in the parameter ranges.
EARTH_INERTIA = 1e16


#: latitude range (rad): +-85 deg; at the poles there is no north to seek
LATITUDE_LIMIT = math.radians(85.0)


#: steps per period of the slow motion at the default timestep
STEPS_PER_PERIOD = 60


def _earth_rate(p: Any) -> float:
    return p.earth_rate_scale * theory.EARTH_RATE


def _place_station(
    spec: mujoco.MjSpec,
    latitude: float,
    earth_rate: float,
    g: float,
    prefix: str = "",
) -> None:
    """Gravity (0, 0, -g sin(lambda)) and the station R = g cos(lambda)/Omega^2 from the
    Earth's axis, axes east-north-up (see :func:`_place_station_only`)."""
    spec.option.gravity = [0.0, 0.0, -g * math.sin(latitude)]
    radius = _place_station_only(spec, latitude, earth_rate, g, prefix)
    spec.light("key").pos = [-radius, -3.0, 3.0]


def _place_station_only(
    spec: mujoco.MjSpec,
    latitude: float,
    earth_rate: float,
    g: float,
    prefix: str = "",
) -> float:
    """The station of the compass ``prefix`` R = g cos(lambda)/Omega^2 from its Earth's
    axis, axes east-north-up; returns R (m).

    With the station at (-R, 0, 0) in the Earth's frame, up is (cos l, 0, sin l): the
    centrifugal field Omega^2 R along -x plus gravity -g sin(l) along z make -g up.
    """
    c, s = math.cos(latitude), math.sin(latitude)
    radius = g * c / earth_rate**2
    station = spec.body(prefix + "station")
    station.pos = [-radius, 0.0, 0.0]
    # x = east (0, 1, 0), y = north (-s, 0, c) in the Earth's frame; up = (c, 0, s)
    station.alt.xyaxes = [0.0, 1.0, 0.0, -s, 0.0, c]
    # the Earth's centre of mass at the station: MuJoCo computes a tree's composite
    # inertias about its root's subtree centre of mass, and an offset of R there would cost
    # the gyro's dynamics log10(m R^2 / I) digits (1e-3 relative at R = 1.3e5 m)
    spec.body(prefix + "earth").ipos = [-radius, 0.0, 0.0]
    spec.body(prefix + "earth").inertia = [EARTH_INERTIA] * 3
    return radius


def _station_radius(p: Any) -> float:
    """R = g cos(lambda)/Omega^2 (m): where a station must sit from the Earth's axis for the
    centrifugal field there to be the horizontal part of the local vertical."""
    return p.g * math.cos(p.latitude) / _earth_rate(p) ** 2


def _place_on_axis(spec: mujoco.MjSpec, latitude: float, g: float) -> None:
    """The station at the Earth's centre, on its axis, axes east-north-up; gravity
    (0, 0, -g sin(lambda)), the local vertical's part along the axis. Its horizontal part,
    g cos(lambda) away from the axis, which :func:`_place_station_only` gets from a station
    R = g cos(lambda)/Omega^2 out, is a force in the station's frame
    (:func:`_local_vertical_force`).

    The same dynamics: in a frame turning uniformly at Omega about an axis through A the
    centrifugal force on a mass at the station plus d is m Omega^2 (R + d_perp), the
    uniform m Omega^2 R (fixed in the Earth's frame) plus the field of a turning about an
    axis through the station; the Coriolis force does not depend on A. But MuJoCo's
    positions then sit near the origin, not R out: their round-off eps R (R = 36 m to
    1.2e5 m in the ranges) against the pendulum's l phi0 was the slow period's error
    (at R = 36 m, l = 0.0103 m: 0.6e-9 to 2.2e-8 at phi0 = 1e-3 to 1e-4 rad, steps 2h to
    h/4, 0.3 to 3 times eps R/(l phi0), in sign and size at random with the step; on the
    axis 0.8e-12 to 4.4e-12)."""
    c, s = math.cos(latitude), math.sin(latitude)
    spec.option.gravity = [0.0, 0.0, -g * s]
    station = spec.body("station")
    station.pos = [0.0, 0.0, 0.0]
    # x = east (0, 1, 0), y = north (-s, 0, c) in the Earth's frame; up = (c, 0, s)
    station.alt.xyaxes = [0.0, 1.0, 0.0, -s, 0.0, c]
    spec.body("earth").ipos = [0.0, 0.0, 0.0]
    spec.body("earth").inertia = [EARTH_INERTIA] * 3
    spec.light("key").pos = [0.0, -3.0, 3.0]


def _local_vertical_force(spec: mujoco.MjSpec, p: Any) -> None:
    """The horizontal part of the local vertical on the case, m g cos(lambda) away from the
    Earth's axis: a constant force at its centre of mass in the station's frame (a site
    actuator with the station as its reference site, its gear the force, a constant bias,
    evaluated at every RK4 stage), (0, m g c s, -m g c^2) in the station's east-north-up
    axes, so that with the model's gravity -g s along the axis, (0, -g s c, -g s^2) there,
    the case weighs -m g along up. The gimbal's and the rotor's centres of mass sit on the
    pivot, on every hinge's axis: a force there moves nothing."""
    import mujoco

    c, s = math.cos(p.latitude), math.sin(p.latitude)
    depth = p.pendulous_moment / p.case_mass
    spec.body("case").add_site(name="case_centre", pos=[0.0, 0.0, -depth])
    force = p.case_mass * p.g * c
    actuator = spec.add_actuator(name="local_vertical", target="case_centre", refsite="station")
    actuator.trntype = mujoco.mjtTrn.mjTRN_SITE
    actuator.gaintype = mujoco.mjtGain.mjGAIN_FIXED
    actuator.gainprm[0] = 0.0
    actuator.biastype = mujoco.mjtBias.mjBIAS_AFFINE
    actuator.biasprm[:3] = [1.0, 0.0, 0.0]
    actuator.gear = [0.0, force * s, -force * c, 0.0, 0.0, 0.0]


def _positions_radius(p: Any) -> float:
    """The largest distance (m) of the pendulous labs' masses from the model's origin, the
    pivot on the Earth's axis (:func:`_place_on_axis`): the case's centre of mass, l down.
    MuJoCo's positions carry eps of it in round-off."""
    return p.pendulous_moment / p.case_mass


def _check_common(p: Any) -> None:
    if p.rotor_transverse_inertia * 2 < p.rotor_axial_inertia - 1e-15:
        raise InputError(
            f"rotor_axial_inertia = {p.rotor_axial_inertia:g} kg m^2 exceeds twice "
            f"rotor_transverse_inertia = {p.rotor_transverse_inertia:g} kg m^2: no rigid "
            "body has such moments (triangle inequality C <= 2 B for a symmetric rotor)"
        )


@dataclass(frozen=True)
class PendulousParams:
    spin: float = param(
        60.0,
        unit="rad/s",
        min=1.0,
        max=1000.0,
        description="absolute spin $\\omega_3$ of the rotor at the start; $H = C \\omega_3$",
    )
    rotor_axial_inertia: float = param(
        0.01, unit="kg m^2", min=1e-4, max=10.0, description="rotor's moment C about its spin axis"
    )
    rotor_transverse_inertia: float = param(
        0.005, unit="kg m^2", min=5e-5, max=10.0, description="rotor's moment B about a diameter"
    )
    case_mass: float = param(
        1.0,
        unit="kg",
        min=0.01,
        max=100.0,
        description="mass m of the case (rotor's mass is on the pivot)",
    )
    pendulous_moment: float = param(
        0.1,
        unit="kg m",
        min=1e-4,
        max=10.0,
        description="m l: case mass times the depth of its centre of mass below the pivot",
    )
    case_inertia: float = param(
        0.005,
        unit="kg m^2",
        min=1e-5,
        max=10.0,
        description="the case's moment about any axis through its own centre of mass (isotropic)",
    )
    gimbal_inertia: float = param(
        0.002,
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
        description="latitude $\\lambda$ of the station (+-85 deg)",
    )
    earth_rate_scale: float = param(
        2750.0, unit="1", min=100.0, max=20000.0, description="$\\Omega$ / 7.2921e-5 rad/s"
    )
    amplitude: float = param(
        0.01,
        unit="rad",
        min=1e-4,
        max=0.1,
        description="initial azimuth of the spin axis from its rest, "
        "started on the slow (north-seeking) mode alone: undamped, on its periodic orbit",
    )
    tilt_damping: float = param(
        0.0,
        unit="N m s/rad",
        min=0.0,
        max=100.0,
        description="viscous damping c of the tilt bearing, torque $-c \\theta'$",
    )
    g: float = param(9.81, unit="m/s^2", min=0.1, max=100.0, description="gravity g")
    periods: float = param(
        1.5,
        unit="1",
        min=1.0,
        max=20.0,
        description="number of slow periods simulated",
        run_length=True,
    )


#: the largest rest tilt of the axis (rad) the pendulous labs accept: beyond it the compass
#: is no longer a compass with a near-horizontal axis (the rest tends to the Earth's axis)
MAX_REST_TILT = math.radians(30.0)


#: tilt amplitude (rad) of the second case, started on the fast (nutation) mode alone.
#: Against the positions' round-off eps R/l (R the station's distance from the Earth's
#: axis when the labs put it R out, l the pendulum's depth; 5e-9 to 8e-9 rad at seeded
#: points with R = 2e4 to 1.2e5 m; eps with the pivot on the axis, as now),
#: which the fit reads as a phase error (:func:`_nutation_noise`): at 2e-6 rad it cost the
#: period 5e-6 to 9e-6 there (over its 5e-6 tolerance); at 2e-5 rad at most 4e-8. Its own
#: nonlinear shift, kappa_n A^2, is then below 3e-10 (kappa_n measured 0.05 to 0.70 per
#: rad^2 at six points, from the shift at 2e-4 and 2e-3 rad at a quarter of the step)
NUTATION_AMPLITUDE = 2e-5


#: the nutation's nonlinear frequency shift over A^2 (1/rad^2) the tolerance allows: the
#: largest of the six measured (0.70, the defaults), rounded up
NUTATION_NONLINEAR = 1.0


#: nutation periods the second case's fit uses
NUTATION_WINDOW = 20


#: ... or until it has decayed by exp(-NUTATION_DECAYS)
NUTATION_DECAYS = 6.0


def _compass(p: PendulousParams) -> theory.PendulousCompass:
    b = p.rotor_transverse_inertia
    depth = p.pendulous_moment / p.case_mass
    swing = p.case_inertia + p.case_mass * depth**2
    return theory.PendulousCompass(
        spin_momentum=p.rotor_axial_inertia * p.spin,
        case_inertias=(swing, swing + b, p.case_inertia + b),
        gimbal_inertias=(p.gimbal_inertia,) * 3,
        pendulous_moment=p.pendulous_moment,
        g=p.g,
        earth_rate=_earth_rate(p),
        latitude=p.latitude,
        tilt_damping=p.tilt_damping,
    )


#: the largest damping ratio of the nutation the labs accept: the nutation case measures
#: its period over a few cycles, which a more strongly damped nutation does not last
MAX_NUTATION_DAMPING = 0.4


#: the least ratio of the nutation's frequency to the slow swing's the labs accept: the
#: nutation case finds its rate from at least two oscillations in the first quarter of
#: the run (at least one slow period), 2.5 at this ratio; and the book's compass is one
#: whose two modes are well apart (at case_inertia = 10 kg m^2 the ratio was 3.8, and
#: the measurement failed)
MIN_MODE_RATIO = 10.0


@closed_form_cache(maxsize=256)
def _modes(p: PendulousParams) -> tuple[np.ndarray, np.ndarray]:
    """The compass's linear modes (:meth:`analytic.gyrocompass.PendulousCompass.modes`:
    eigenvalues and state eigenvectors), kept per parameter point: a run asked for them
    21 times (its step, length, initial states, tolerances and prediction), each an
    equilibrium by root-finding and an eigenproblem, 3 ms of a damped run's CPU time.
    Read only (never written into)."""
    return _compass(p).modes()


@closed_form_cache(maxsize=256)
def _equilibrium(p: PendulousParams) -> tuple[float, float]:
    """(phi_e, theta_e), the compass at rest on the meridian
    (:meth:`analytic.gyrocompass.PendulousCompass.equilibrium`), kept per parameter point
    as :func:`_modes`."""
    return _compass(p).equilibrium()


@closed_form_cache(maxsize=256)
def _pendulous_modes(p: PendulousParams) -> tuple[complex, complex]:
    """(slow, fast): the slow north-seeking mode's and the nutation's complex rates, or the
    refusal of parameters whose modes the labs cannot measure (not kept: raised again)."""
    values, _ = _modes(p)
    if values.size < 2:
        raise InputError(
            f"tilt_damping = {p.tilt_damping:g} N m s/rad overdamps the nutation: lower it"
        )
    fast = complex(values[1])
    if -fast.real / abs(fast) > MAX_NUTATION_DAMPING:
        raise InputError(
            f"tilt_damping = {p.tilt_damping:g} N m s/rad damps the nutation with a ratio of "
            f"{-fast.real / abs(fast):.2f} (at most {MAX_NUTATION_DAMPING}): it dies out "
            "before its period can be measured; lower it"
        )
    slow = complex(values[0])
    if abs(fast) < MIN_MODE_RATIO * abs(slow):
        raise InputError(
            f"spin = {p.spin:g} rad/s is too low for these inertias (case_inertia = "
            f"{p.case_inertia:g}, gimbal_inertia = {p.gimbal_inertia:g} kg m^2): the nutation "
            f"({abs(fast):.3g} rad/s) is only {abs(fast) / abs(slow):.1f} times faster than "
            f"the north-seeking swing ({abs(slow):.3g} rad/s), at least {MIN_MODE_RATIO:g} "
            "needed to tell them apart; raise spin or lower the inertias or pendulous_moment"
        )
    return slow, fast


def _book_period(p: PendulousParams) -> float:
    return theory.pendulous_period_gyroscopic(
        p.rotor_axial_inertia * p.spin, p.pendulous_moment, p.g, _earth_rate(p), p.latitude
    )


def _slow_amplitude_shift(p: PendulousParams) -> float:
    """The slow period at amplitude phi0 over the linear one. Undamped: the exact reduced
    equations' periodic orbit at that amplitude, by harmonic balance
    (:meth:`analytic.gyrocompass.PendulousCompass.slow_period_at`); in the gyroscopic limit
    the pendulum's 1 + phi0^2/16 + 11 phi0^4/3072 (7.10), but away from it the phi0^2
    coefficient moves by far more than the corrections' size eps_a + eps_p: 1.63/16 at
    spin 200 rad/s, m l = 1 kg m (eps's 0.03: the pendulum's law read 3.93e-6 off at
    phi0 = 0.01, 3.9e-4 at 0.1), 0.95/16 at the defaults, 0.79/16 at spin 200.
    Applied to an undamped swing only: a damped one's amplitude decays during the run."""
    if p.tilt_damping > 0:
        return 1.0
    return _undamped_amplitude_shift(p)


@closed_form_cache(maxsize=256)
def _solved_orbit(p: PendulousParams) -> tuple[theory.PendulousCompass, float, np.ndarray]:
    """(the compass, T(phi0) [s], the orbit's state at t = 0) of ``p``'s undamped periodic
    orbit (:meth:`analytic.gyrocompass.PendulousCompass.slow_orbit`), solved once per point
    of undamped parameters: :func:`_undamped_orbit`, :func:`_omitted_harmonics` and
    :func:`_write_orbit` read it (the compass keeps the orbit's series), and a damped
    point shares its undamped twin's (each had solved its own: gyrocompass_scaled's five
    checks solved ten orbits for five points)."""
    compass = _compass(p)
    period, orbit_start = compass.slow_orbit(p.amplitude)
    return compass, period, orbit_start


def _undamped_solution(p: PendulousParams) -> tuple[theory.PendulousCompass, float, np.ndarray]:
    """:func:`_solved_orbit` of the same compass without tilt damping."""
    return _solved_orbit(dataclasses.replace(p, tilt_damping=0.0))


@closed_form_cache(maxsize=256)
def _undamped_orbit(p: PendulousParams) -> tuple[float, float]:
    """(T(phi0)/T_lin - 1, alpha/phi0) of the same compass without tilt damping: the
    periodic orbit's amplitude shift and how far the run's start (the linear slow mode,
    :func:`_write_mode`) lies off that orbit along the slow mode's amplitude. The start's
    difference from the orbit's state at t = 0 is split over the four real mode vectors
    (slow and nutation, real and imaginary parts); alpha is its part along the slow mode's
    real part (azimuth 1), the swing's amplitude change (the imaginary part only shifts its
    phase, the nutation's part the fit carries). Cached, the orbit solved once
    (:func:`_solved_orbit`)."""
    compass, period, orbit_start = _undamped_solution(p)
    _, vectors = compass.modes()
    slow, fast = vectors[:, 0] / vectors[0, 0], vectors[:, 1] / vectors[1, 1]
    basis = np.stack([slow.real, slow.imag, fast.real, fast.imag], axis=1)
    parts = np.linalg.solve(basis, compass.slow_mode_state(p.amplitude) - orbit_start)
    return period / compass.slow_period() - 1, float(parts[0]) / p.amplitude


def _undamped_amplitude_shift(p: PendulousParams) -> float:
    """T(phi0)/T_lin of the same compass without tilt damping."""
    return 1 + _undamped_orbit(p)[0]


def _amplitude_term(p: PendulousParams, dt: float, on_orbit: bool = True) -> float:
    """The error left by the amplitude correction, relative. Undamped: the periodic orbit's
    period is exact to phi0^(2K+2) (K = theory.SLOW_HARMONICS harmonics). The pendulous
    lab starts on that orbit (``on_orbit``, :func:`_write_orbit`); a run started on the
    linear mode (the scaled models', ``on_orbit`` False) is off the orbit: its swing's
    amplitude is phi0 (1 + alpha/phi0) (:func:`_undamped_orbit`), so its period is off by
    d ln T/d ln phi0 = 2 dT/T times alpha/phi0, x SAFETY (and the nutation the start excites
    moves the swing's rate by its square, which this leaves out: see :func:`_write_orbit`).
    That estimate against the error measured (MuJoCo, RK4, the fit), the linear start:
    8.73e-9 / 8.63e-9 at phi0 = 0.1 (defaults), 2.14e-7 / 2.38e-7 at phi0 = 0.1, spin
    200 rad/s, m l = 1 kg m, 2.14e-11 / 2.9e-11 there at phi0 = 0.01, 2.36e-9 / 2.46e-9 at
    spin 200, phi0 = 0.1 (alpha grows as phi0^3, the error as phi0^4).
    Damped (no shift applied): what the fit reads of the decaying swing's nonlinear
    frequency shift (:func:`_fit_bias`), x SAFETY; it was taken as twice the undamped
    orbit's shift, but the tilt damping moves the cubic coefficient far more than the
    eigenvalue (at tilt_damping = 31.7 N m s/rad, zeta 0.04, -Im(kappa) phi0^2/w was 22
    times the undamped shift, and the period failed at 2.6x that tolerance)."""
    if p.tilt_damping > 0:
        slow, _ = _pendulous_modes(p)
        return SAFETY * abs(_fit_bias(p, dt, on_orbit)[1]) / slow.imag
    # undamped, the fit's leakage as damped (at spin 649 rad/s, earth_rate_scale 10839,
    # m l = 0.027 kg m, phi0 = 0.02 rad: -2.26e-9 read against the error, 2.27e-9, which
    # FLOOR alone failed at 21x)
    shift, offset = _undamped_orbit(p)
    slow, _ = _pendulous_modes(p)
    return (
        (0.0 if on_orbit else SAFETY * 2 * abs(shift * offset))
        + p.amplitude ** (2 * theory.SLOW_HARMONICS + 2)
        + SAFETY * abs(_fit_bias(p, dt, on_orbit)[1]) / slow.imag
    )


@closed_form_cache(maxsize=256)
def _slow_cubic(p: PendulousParams) -> tuple[complex, complex, np.ndarray, np.ndarray]:
    """(s, kappa, kappa_seen, h11) of the slow mode
    (:meth:`analytic.gyrocompass.PendulousCompass.slow_cubic_coefficient`): its complex
    rate s, how it moves with the amplitude squared, and the swing's second-order mean.
    Cached (about 100 evaluations of the reduced equations), with the compass it was
    solved on (:func:`_normal_form`)."""
    return _normal_form(p)[1]


@closed_form_cache(maxsize=256)
def _normal_form(p: PendulousParams) -> tuple[theory.PendulousCompass, tuple]:
    """(the compass, its :meth:`~analytic.gyrocompass.PendulousCompass.slow_cubic_coefficient`):
    the compass keeps the normal form, which :func:`_start_nutation` extends (each had made
    a compass of its own and solved it again: some 400 evaluations of the reduced
    equations a point)."""
    compass = _compass(p)
    return compass, compass.slow_cubic_coefficient()


#: harmonics of the slow swing in the lab's fit (:func:`_damped_sinusoid_fit`,
#: :func:`_fit_design`)
FIT_HARMONICS = 3


@closed_form_cache(maxsize=256)
def _omitted_harmonics(p: PendulousParams) -> np.ndarray:
    """(a_n, b_n) of the azimuth and the tilt for n = 4 .. K (rad, shape (2, K - 3, 2)):
    the harmonics of the same compass's undamped periodic orbit
    (:meth:`analytic.gyrocompass.PendulousCompass.slow_orbit_series`, K =
    theory.SLOW_HARMONICS) that the fit leaves out (it carries harmonics 1 to 3); on a
    damped swing the n-th decays as exp(-n sigma t). The 4th alone had been modelled: at
    seed 3, index 3, phi0 = 0.1 rad (gimbal_inertia 7.1 kg m^2) the azimuth is nearly odd,
    its 4th harmonic 1.7e-13 rad and its 5th 1.17e-9, which moved the fit's period by
    -6.97e-11 and its centre by -1.271e-11 rad (an exact solve of the reduced equations
    from the orbit, fitted as the run is: -7.33e-11, -1.271e-11). The orbit
    :func:`_undamped_orbit` solved (:func:`_solved_orbit`)."""
    compass, _, _ = _undamped_solution(p)
    _, series = compass.slow_orbit_series(p.amplitude)
    k = theory.SLOW_HARMONICS
    orders = range(FIT_HARMONICS + 1, k + 1)
    return np.stack([np.stack([series[:, n], series[:, k + n]], axis=1) for n in orders], axis=1)


@closed_form_cache(maxsize=256)
def _start_nutation(p: PendulousParams) -> tuple[complex, complex, np.ndarray]:
    """(s_n, kappa_n, y): the nutation the slow case's start excites and how the swing moves
    its rate (:meth:`analytic.gyrocompass.PendulousCompass.start_nutation`; y 1.38e-8 rad
    of azimuth at the defaults, its rate shifted by -2.46e-6 relative, measured -2.54e-6
    by a fit with the nutation's rate free, -2.28e-5 / -2.21e-5 at phi0 = 0.03 rad). On the
    compass :func:`_slow_cubic` solved (its normal form kept)."""
    return _normal_form(p)[0].start_nutation(p.amplitude)


def _fit_design(
    t0: np.ndarray, sigma: float, omega: float, decays: bool, nutation: complex
) -> np.ndarray:
    """The columns of :func:`_damped_sinusoid_fit`'s linear part (FIT_HARMONICS harmonics)."""
    columns = [np.ones_like(t0)] + ([np.exp(-2 * sigma * t0)] if decays else [])
    for n in range(1, FIT_HARMONICS + 1):
        envelope = np.exp(-n * sigma * t0)
        columns += [envelope * np.cos(n * omega * t0), envelope * np.sin(n * omega * t0)]
    return np.stack(columns + _nutation_columns(t0, nutation, sigma, omega, not decays), axis=1)


def _fit_bias(
    p: PendulousParams, dt: float, on_orbit: bool = True
) -> tuple[float, float, float, float]:
    """:func:`_fit_bias_over` the run being judged (its steps: the default run's, or the
    length ``--duration`` asked for)."""
    return _fit_bias_over(p, dt, default_steps(p, dt), on_orbit)


@closed_form_cache(maxsize=256)
def _fit_bias_over(
    p: PendulousParams, dt: float, nstep: int, on_orbit: bool = True
) -> tuple[float, float, float, float]:
    """(d sigma [1/s], d omega [rad/s], d c_azimuth, d c_tilt [rad]): what the lab's fit
    reads beside the swing's linear values (the eigenvalue s = -sigma + i omega and the
    rest) from the terms its model leaves out, to first order in them: the least-squares
    response (J^T J)^-1 J^T r of its design J (the fit's columns on the run's thinned
    samples, and the fundamental's derivatives in sigma and omega) to the omitted signal r:

    * the orbit's harmonics 4 to K (:func:`_omitted_harmonics`), the n-th x exp(-n sigma t)
      (at tilt_damping 31.7 N m s/rad, phi0 = 0.03 rad, the 4th 4/5 of the azimuth
      centre's error);
    * damped: the swing's amplitude moving its own complex rate (:func:`_slow_cubic`):
      Re(phi0 u_i e^(s t) kappa_seen_i phi0^2 G(t)), G = (e^(2 Re(s) t) - 1)/(2 Re(s)),
      u the mode's shape (undamped this is the constant frequency shift, which the
      prediction carries);
    * the second-order mean h11 phi0^2 e^(-2 sigma t) less the constant c, where the fit
      has no d term (sigma t < 0.05);
    * the nutation the start excites at second order (:func:`_start_nutation`), whose rate
      the swing moves by kappa_n |z|^2: Re(y_i e^(s_n t) kappa_n phi0^2 G(t)), G = t
      undamped; the fit's nutation columns run at the second case's rate, the nutation's
      alone. None where the undamped swing starts on its orbit (``on_orbit``,
      :func:`_write_orbit`).

    The tilt's centre is fitted with the azimuth's (sigma, omega), so their biases move its
    fundamental's columns: its residual adds -(d sigma d/d sigma + d omega d/d omega) of
    the tilt's fundamental."""
    slow, fast = _pendulous_modes(p)
    sigma, omega = -slow.real, slow.imag
    t = np.arange(nstep + 1) * dt
    t0 = t[:: max(1, t.size // FIT_SAMPLES)]
    decays = sigma * t0[-1] > 0.05
    _, vectors = _modes(p)
    shape = vectors[:2, 0] / vectors[0, 0]
    a = p.amplitude
    harmonics = _omitted_harmonics(p)
    orders = np.arange(FIT_HARMONICS + 1, FIT_HARMONICS + 1 + harmonics.shape[1])
    _, _, seen, h11 = _slow_cubic(p)
    growth = (
        (np.expm1(2 * slow.real * t0) / (2 * slow.real))
        if p.tilt_damping > 0
        else np.zeros_like(t0)
    )
    spread = growth if p.tilt_damping > 0 else t0
    fast_rate, cross, nutation = _start_nutation(p)
    if on_orbit and p.tilt_damping == 0:
        nutation = np.zeros_like(nutation)  # the orbit's start excites none
    omitted = []
    for i in (0, 1):
        phases = np.outer(t0, orders) * omega
        higher = (
            np.exp(-np.outer(t0, orders) * sigma)
            * (harmonics[i, :, 0] * np.cos(phases) + harmonics[i, :, 1] * np.sin(phases))
        ).sum(axis=1)
        chirp = np.real(a * shape[i] * np.exp(slow * t0) * seen[i] * a**2 * growth)
        mean = 0.0 if decays else np.real(h11[i]) * a**2 * np.expm1(-2 * sigma * t0)
        # the nutation the start excites runs at s_n + kappa_n |z|^2 beside the swing, the
        # fit's columns at the second case's s_n alone
        drift = np.real(nutation[i] * np.exp(fast_rate * t0) * np.expm1(cross * a**2 * spread))
        omitted.append(higher + chirp + mean + drift)
    design = _fit_design(t0, sigma, omega, decays, fast)
    fundamental = [a * shape[i] * np.exp(slow * t0) for i in (0, 1)]
    slopes = [np.real(-t0 * fundamental[0]), np.real(1j * t0 * fundamental[0])]
    full = np.column_stack([design, *slopes])
    response, *_ = np.linalg.lstsq(full, omitted[0], rcond=None)
    d_sigma, d_omega, d_centre = response[-2], response[-1], response[0]
    moved = d_sigma * np.real(-t0 * fundamental[1]) + d_omega * np.real(1j * t0 * fundamental[1])
    tilt, *_ = np.linalg.lstsq(design, omitted[1] - moved, rcond=None)
    return float(d_sigma), float(d_omega), float(d_centre), float(tilt[0])


def _settled_shift(p: PendulousParams) -> tuple[float, float]:
    """What the fit's centre reads beside the rest (rad): the undamped swing's mean sits
    off the rest by the second-order shift (analytic: PendulousCompass.mean_shift; the
    tilt's 1.385e-7 rad at the defaults, phi0 = 0.01 rad). A damped swing's shift decays
    with its amplitude squared, Re(h11) phi0^2 exp(-2 sigma t) (h11 of
    :func:`_slow_cubic`), which the fit's d term carries where it has one, so its centre
    is the rest itself; where it has none (:func:`_fit_has_mean_term`: sigma T < 0.05,
    the decay too slow over the run for d to part from c) the centre reads the shift at
    the start, Re(h11) phi0^2, and the fit's bias (:func:`_fit_bias`) its decay over the
    run. At random_points(pendulous_gyrocompass, 2, seed=914)[0] (tilt_damping 16 N m s/rad,
    sigma T = 9.7e-4) the tilt's -1.1221e-11 rad: MuJoCo's centre read -1.1210e-11 off
    the rest at h, h/2, h/4, an exact solve of the reduced equations (DOP853, rtol 1e-13)
    fitted as the run is -1.1210e-11, while the rest itself is the exact root of the
    MJCF's bodies' equations (and MuJoCo's qacc = 0) to 2e-16 rad."""
    if p.tilt_damping > 0:
        slow, _ = _pendulous_modes(p)
        if _fit_has_mean_term(-slow.real, run_duration(p)):
            return 0.0, 0.0
        _, _, _, h11 = _slow_cubic(p)
        shift = np.real(h11) * p.amplitude**2
    else:
        shift = _compass(p).mean_shift(p.amplitude)
    return float(shift[0]), float(shift[1])


def _fit_has_mean_term(sigma: float, length: float) -> bool:
    """Whether the swing's fit carries the d exp(-2 sigma t) term beside its constant c:
    only where the swing decays by more than 5 % over the fitted length (s), sigma in 1/s;
    below that the two columns are all but one (:func:`_damped_sinusoid_fit`)."""
    return abs(sigma) * length > 0.05


def _position_roundoff(p: PendulousParams) -> float:
    """Relative: MuJoCo's positions carry eps R of roundoff at their distance R from the
    model's origin (:func:`_positions_radius`, l: the pivot is on the Earth's axis), against
    a swing that moves the pendulum by l phi0: eps/phi0. With the station R = g cos(lambda)/
    Omega^2 out (the scaled models) it was eps R/(l phi0), measured 4e-7 at R = 8e5 m,
    l phi0 = 1.2e-4 m (bound 7e-7)."""
    radius = _positions_radius(p)
    depth = p.pendulous_moment / p.case_mass
    return float(np.finfo(float).eps) * radius / (depth * p.amplitude)


def _spin_roundoff_magnitude(p: PendulousParams, dt: float) -> float:
    """The size of one step's roundoff in H / H, in units of eps: max(1, R C Omega/(l H),
    w3 h). The compass's positions sit R = g cos(lambda)/Omega^2 from the Earth's axis and
    carry eps R of roundoff, an angle error eps R / l of the case (l its depth); an angle
    error moves H = C w3 by C Omega per radian (the Earth rate's component on the axis
    turns). Measured drift over eps sqrt(N): 0.53, 13, 91, 893 at R = 172 m, 1.3 km,
    14.5 km, 130 km (the damped compass, Earth-rate scales 2750 to 100): in proportion to
    R. And the rotor's gyroscopic couple w x (I w), the cross product of two vectors along
    the spin axis of sizes w3 and C w3 whose exact value has no axial part: its terms of
    size C w3^2 cancel, leaving eps C w3^2 of round-off along the axis, which moves H by
    eps w3 h a step. Measured at spin 667 rad/s (w3 h = 24.7, 12.3, 6.2 rad at h, h/2,
    h/4): 19, 2.8 and 1.1 ulps a step. R is the positions' distance from the model's
    origin (:func:`_positions_radius`: l, the pivot on the Earth's axis), so the first ratio
    is C Omega/H, under 1."""
    radius = _positions_radius(p)
    depth = p.pendulous_moment / p.case_mass
    ratio = (
        radius * p.rotor_axial_inertia * _earth_rate(p) / (depth * p.rotor_axial_inertia * p.spin)
    )
    return max(1.0, ratio, p.spin * dt)


#: the gimbal's and the rotor's masses (kg), 1 each in models/gyrocompass/pendulous.xml
#: (the rotor's sits on the pivot): they weigh on the pivot beside the case's m
PIVOT_MASSES = 2.0

#: the Earth's and the station's masses (kg), 1 each in models/gyrocompass/pendulous.xml:
#: both centres of mass sit at the pivot (the Earth's is placed at the station,
#: :func:`_place_station_only`; on the Earth's axis all three are at the origin,
#: :func:`_place_on_axis`)
STATION_MASSES = 2.0

#: the rotor's mass (kg), 1 in models/gyrocompass/pendulous.xml (one of PIVOT_MASSES)
ROTOR_MASS = 1.0


def _tree_centre_offset(p: Any) -> float:
    """d (m): how far the rotor's centre of mass, on the pivot, lies from the centre of
    mass of its kinematic tree (Earth, station, gimbal, case, rotor), d = m l/(m +
    PIVOT_MASSES + STATION_MASSES): the case's centre of mass hangs l below the pivot, the
    other four bodies' sit on it. d is perpendicular to the spin axis (the case's centre of
    mass is on its own vertical axis)."""
    return p.pendulous_moment / (p.case_mass + PIVOT_MASSES + STATION_MASSES)


def _rotor_couple_moment(p: Any) -> float:
    """J = C + ROTOR_MASS d^2 (kg m^2): the moment whose eps J w3^2 the round-off of
    MuJoCo's rotor couple is (d :func:`_tree_centre_offset`).

    MuJoCo's recursive Newton-Euler takes every body's spatial inertia and velocity about
    its tree's centre of mass (cinert, cvel), not about the body's own: the rotor's inertia
    there holds the parallel-axis part m_r (d^2 1 - d d^T) beside its C, its velocity the
    linear part w3 x d, and the gyroscopic product cvel x* (cinert cvel) has terms of size
    m_r d^2 w3^2 beside C w3^2. They cancel exactly (the rotor's centre of mass is on its
    axis), leaving eps (C + m_r d^2) w3^2 of round-off on the hinges. Measured (the
    hinges' bias, mujoco.mj_forward at the start over 200 Earth angles, its part in w3^2
    from w3 x 1/4, 1/2, 1 at the start): at accepted_points(gyrocompass_scaled, 2,
    seed=946)[0] (C = 8.2e-4 kg m^2, m l = 8.7 kg m, m = 4.3 kg: d = 1.06 m, m_r d^2 =
    1360 C) a scatter on the azimuth's hinge of 0.33 to 0.37 eps J w3^2 (the three
    models), 0.29 at m/4 (d = 1.72 m), 0.36 at m x 4 and at m l/4 (d = 0.42, 0.26 m); with
    the Earth's mass 1e6 kg at the pivot (d = 9e-6 m) it fell 50x, and the models' period
    errors 20x to 50x (3.6e-7 to 1.6e-8 at most, the positions' walk's size). At the
    labs' defaults m_r d^2 is 1.4 % (scaled) and 4 % (pendulous) of C."""
    return p.rotor_axial_inertia + ROTOR_MASS * _tree_centre_offset(p) ** 2


def _swing_roundoff_walk(
    p: PendulousParams, steps: int, radius: float | None = None, weight: float | None = None
) -> float:
    """The scale of the slow swing's period error from round-off (relative): a random walk.

    The compass's bodies sit R = g cos(lambda)/Omega^2 from its Earth's axis (172 m at
    the pendulous compass's defaults, 2e5 to 8e5 m for the scaled models), so their
    positions, and the lever arms MuJoCo takes between them, carry eps R of round-off,
    changing from step to step (the station moves Omega R h each step): a torque error
    eps R W on the gimbal and case at each step, W = (m + PIVOT_MASSES) g the weight they
    hang by. Each step it turns the axis by eps R W h/H, a random walk of sqrt(N) such
    steps over the run's N, which the fit reads as a phase error over the run's length
    N h: the period is off by eps R W / (H w phi0 sqrt(N)) (w the slow rate). Separated
    by experiment on the scaled models: the reduced equations integrated by solve_ivp
    (rtol 1e-12) and fitted as the run is give the prediction to 1e-11; MuJoCo's
    trajectory walks away from them as sqrt(t) (1.6e-6 phi0 after 4268 steps at the
    scaled defaults); its period errors change sign and size at random when the step is
    halved (not RK4's h^4), grow as 1/phi0 (5e-9, 5e-8, 3e-7 at phi0 = 0.05, 0.01, 0.002,
    not the nonlinear phi0^2) and as 1/H.
    Measured |error|/this on the scaled models over 18 points (the defaults, each
    parameter low and high) at the default step, h/2 and h/4, 159 copies: 0.00 to 1.16,
    median 0.30, 90 % below 0.81, and one at 4.0 (pendulous_moment = 1 kg m at the
    default step, a run of 235 steps: the sqrt(N) walk is a statistic of many steps); at
    a seeded point far from the book's rotor (B = 8.1 kg m^2 against C = 8e-4,
    H = 0.17 kg m^2/s) 0.01 to 0.05: the estimate over-covers there, not derived why.
    On the pendulous compass (R = 41 m to 14.5 km), at 12 points where the walk
    dominates (amplitudes 1e-4 to 3e-3 rad, Earth-rate scales 300 and 700, spin 30,
    m l = 0.03, case mass 10 kg, g = 30, 5 periods) at h and h/2: 0.00 to 0.41, median
    0.07. ``radius`` and ``weight`` (default R and (m + PIVOT_MASSES) g, a station R out):
    the pendulous labs' positions sit within l of the origin, on the Earth's axis
    (:func:`_positions_radius`), where the pivot's masses are on every hinge's axis and
    only the case's m g has a lever."""
    radius = _station_radius(p) if radius is None else radius
    weight = (p.case_mass + PIVOT_MASSES) * p.g if weight is None else weight
    rate = 2 * math.pi / (_compass(p).slow_period() * _slow_amplitude_shift(p))
    spin_momentum = p.rotor_axial_inertia * p.spin
    return EPS * radius * weight / (spin_momentum * rate * p.amplitude * math.sqrt(steps))


def _pendulous_walk(p: PendulousParams, dt: float) -> float:
    """:func:`_swing_roundoff_walk` of the pendulous labs' model, over the run's steps: its
    positions within l of the origin (:func:`_positions_radius`), the case's weight m g."""
    return _swing_roundoff_walk(
        p, default_steps(p, dt), radius=_positions_radius(p), weight=p.case_mass * p.g
    )


#: the first harmonic, over the Earth's angle, of the round-off MuJoCo's rotor couple
#: w x (I w) leaves on each hinge, in units of eps C w3^2 (:func:`_rotor_couple_shift`):
#: measured (mujoco.mj_forward over 512 to 1024 Earth angles) at the rest and at phi_e +
#: 0.3 and 1 phi0, 0.007 to 0.56 on either hinge at 22 of accepted_points(
#: pendulous_gyrocompass, 24, seed=9) (at the other two m g l is 1400 and 7400 C w3^2 and
#: the harmonic the weight couple's, 0.005 to 0.05 eps m g l), 0.03 to 0.49 at the
#: defaults, accepted_points(pendulous, 6, seed=7 and 8), (300, seed=8)[156] and damped
#: points (accepted_points(damped_gyrocompass, 4, seed=7 and 8), random_points(damped, 4,
#: seed=1016)[0]), 0.53 at the rest at latitude 1.48 rad, phi0 = 1e-3 (0.29 to 0.32 off
#: it). Smooth in phi (at [156] 0.45 at the rest, 0.26 at the swing's ends; at damped seed
#: 7, index 0, 0.05 at the rest, 0.24 to 0.27 off it), in proportion to w3 at a fixed H
#: (0.46, 0.49 at w3 and w3/2 at [156]), the same with the rotor's spin angle drawn at
#: random (0.463 against 0.463). The largest, 0.56, rounded up; its origin in MuJoCo's
#: arithmetic not derived (a fixed vector in space: at [156] on the azimuth in phase with
#: cos(theta_E), on the tilt with sin(theta_E))
ROTOR_COUPLE_HARMONIC = 0.6


def _exponential_moment(order: int, rate: complex) -> complex:
    """int_0^1 tau^order e^(rate tau) d tau: its Taylor series where |rate| <= 4, else
    integration by parts upward from order 0 (each step multiplies an error by
    order/|rate| < 1 at the orders used, up to 3)."""
    if abs(rate) <= 4:
        term, total = 1.0 + 0j, 0j
        for k in range(60):
            total += term / (order + k + 1)
            term *= rate / (k + 1)
        return total
    grown = np.exp(rate)
    moment = (grown - 1) / rate
    for n in range(1, order + 1):
        moment = (grown - n * moment) / rate
    return complex(moment)


def _fitted_rate_of_forcing(kappa: complex, decay: float) -> complex:
    """R, the fitted complex rate of a swing driven at its relative rate kappa/T over a
    run of length T, per unit of the rate a steady drive gives (1 at kappa = 0), the swing
    decaying by e^-decay over the run (decay = sigma T).

    A drive g e^{i Omega t} on the slow mode's amplitude z (z' = s z + g e^{i Omega t})
    changes log z by (g/z0) T v(t/T), v(tau) = (e^{kappa tau} - 1)/kappa, kappa =
    (i Omega - s) T. The fit of the swing reads a line c0 + c1 t in log z, weighted by the
    swing's square, e^{-2 decay tau} (its columns t e^{s t}, the oscillation's cross terms
    averaged out): c1 = (g/z0) R, R the weighted least-squares slope of v over [0, 1]
    (:func:`_exponential_moment`). Undamped, R = (12/kappa^2) ((e^kappa + 1)/2 -
    (e^kappa - 1)/kappa) = 1 + kappa/2 + O(kappa^2): near resonance the whole drive moves
    the fitted rate, off it by |R| ~ 12/|kappa|^2."""
    weight = -2.0 * decay
    mass, first, second = (_exponential_moment(n, weight).real for n in range(3))
    mean = first / mass
    spread = second / mass - mean * mean
    if abs(kappa) < 1e-6:  # v = tau + kappa tau^2/2
        moments = [_exponential_moment(n + 1, weight) for n in range(3)]
        drift = [moments[n] + kappa / 2 * moments[n + 1] for n in range(2)]
    else:
        drift = [
            (_exponential_moment(n, kappa + weight) - _exponential_moment(n, weight)) / kappa
            for n in range(2)
        ]
    return complex((drift[1] / mass - mean * drift[0] / mass) / spread)


def _earth_rate_detuning(p: PendulousParams, dt: float) -> float:
    """|R((i Omega - s) T)| + |R((-i Omega - s) T)| (:func:`_fitted_rate_of_forcing`): the
    share of a couple at the Earth's rate Omega (a fixed vector in space, seen from the
    turning Earth) that moves the slow swing's fitted rate s over the run's length T."""
    slow, _ = _pendulous_modes(p)
    length = default_steps(p, dt) * dt
    omega = _earth_rate(p)
    decay = -slow.real * length
    return sum(
        abs(_fitted_rate_of_forcing((sign * 1j * omega - slow) * length, decay)) for sign in (1, -1)
    )


def _rotor_couple_shift(p: PendulousParams, dt: float) -> float:
    """Absolute (1/s): the most the rotor couple's round-off moves the slow swing's fitted
    complex rate s, |ds| = E (S_phi + S_theta)/2 eps C w3^2 D/phi0 + sqrt(6/5) W/phi0 w
    (E = ROTOR_COUPLE_HARMONIC, D :func:`_earth_rate_detuning`, W :func:`_rotor_couple_walk`).

    That couple is the cross product of two vectors nearly along the spin axis, of sizes w3
    and C w3 (the rotor's own moments C/2, C, C/2: :func:`_edit_compass`), whose terms of
    size C w3^2 cancel: eps C w3^2 of round-off is left on the hinges. A couple f on the
    hinges moves the slow mode's amplitude z (the swing's azimuth 2 Re z, |z0| = phi0/2) at
    the rate l . M^-1 f, |l_i| = S_i/2 (S_i the swing's response to a couple impulse on
    hinge i, :func:`_slow_responses`). Two parts of the round-off move it:

    (1) A first harmonic over the Earth's angle, a fixed vector in space seen from the
    turning Earth, of at most E eps C w3^2 on each hinge: with its phase worst, a drive at
    the Earth rate, whose share that moves the fitted rate over the run is D (1.0 where
    the swing's rate is within 1/T of Omega, where the Earth rate's stiffness holds it;
    0.47 at the defaults' detuning (w - Omega) T = 5.6; 8e-5 at (w - Omega) T = -330; up
    to 4 for a swing that decays over the run: the drive outlasts it). Not the whole
    couple steady and in phase, as the former form took: it is the only part of the
    round-off that stays in phase with the swing over the run (the error did not move
    with the step or the rotor's angle, and moved with the Earth's start: the harmonic's
    phase). An estimate of the fit's reading (its columns against the swing's square, the
    oscillation's cross terms averaged out): a couple Re(F e^{i theta_E}) 1000 times the
    measured harmonic F, injected on the hinges, moved the period by 0.91, 0.93, 1.86,
    1.74 times what this formula gives with F at accepted_points(pendulous_gyrocompass,
    300, seed=8)[156] (2.25e-8 per unit against 2.46e-8), seed 7, index 3, the defaults
    (1.5 slow periods) and seed 8, index 3, and 2.2 times at
    accepted_points(damped_gyrocompass, 4, seed=7)[0] (sigma T = 6.4): SAFETY covers
    that. At [156] the run's own period error, +1.22e-8 (+8.0e-9, -1.07e-8 with the
    Earth started 0.3, 1.7 rad on; the same within 10 % with the rotor started 1.0,
    2.5 rad on or at h/2), is 0.5 of the formula with F at the rest (the harmonic falls
    to 0.26 eps C w3^2 at the swing's ends); at the damped point, -7.68e-9
    (-3.81e-9 at w3/2 with H held, -7.73e-9 at h/2), 3.1 times the former form, which
    the tolerance had covered by 1.66 (0.69 of this; the harmonic there 0.05 at the rest,
    0.25 over the swing).

    (2) The rest scatters from one RK4 stage to the next (0.2 to 0.8 eps C w3^2, no
    correlation between neighbouring Earth angles): a random walk of the swing's complex
    amplitude (:func:`_rotor_couple_walk`, the fit's centre's reading of it, S eps C w3^2
    sqrt(10)/6/(w sqrt N)), whose phase the fit's least-squares rate reads as a rate error
    of sqrt(6/5) of that, over phi0, times w (kicks of rms k at N uniform times move a
    fitted line's slope by k sqrt(6 N/5)/T). An estimate, not a bound: at
    accepted_points(300, seed=8)[4] (D = 8e-5, N = 100 921) the rotor's share of the
    period, 2.65e-12 (1.03e-12 at w3/2 with H held), is 0.38 of it.

    It was (S_phi/2) eps C w3^2/phi0 for the period (the rotor's share of the error 0.0014
    to 0.50 of it undamped, 3.1 at the damped point above) and S eps C w3^2/phi0 for the
    damped decay rate (S the larger response; 0.20 of it at random_points(damped, 4,
    seed=1016)[0], -6.88e-11 1/s), the whole couple steady and in phase with the swing
    (and before that eps C w3^2/(m g l cos(lambda) phi0) of |s|, which assumes the
    pendulum holds the swing). Before the case carried the rotor's transverse moment B
    the same cancellation left eps B w3^2 (the periods 20x-25x over their tolerance at
    B/C = 330 and 1e4)."""
    slow, _ = _pendulous_modes(p)
    responses = sum(_slow_responses(p))
    couple = EPS * p.rotor_axial_inertia * p.spin**2
    harmonic = ROTOR_COUPLE_HARMONIC * responses / 2 * couple * _earth_rate_detuning(p, dt)
    walk = math.sqrt(6 / 5) * _rotor_couple_walk(p, dt) * slow.imag
    return (harmonic + walk) / p.amplitude


def _rotor_couple_roundoff(p: PendulousParams, dt: float) -> float:
    """Relative: the slow period's error from MuJoCo's round-off of the rotor's couple
    w x (I w), |ds|/|s| (:func:`_rotor_couple_shift`).

    Measured (an exact solve of the reduced equations fitted as the run is reads 2e-14 to
    2e-13), in proportion to w3 at a fixed H: at accepted_points(pendulous_gyrocompass,
    300, seed=8)[156] (B/C = 28 500, w3 = 567 rad/s, m g l = 0.10 N m against the azimuth's
    stiffness 6.9e-4 N m/rad: the Earth rate's stiffness holds the swing) the period read
    1.22e-8, 1.33e-8, 1.22e-8 at h, h/2, h/4 and 5.13e-9 at w3/2 with H held; at
    accepted_points(300, seed=7)[5] and accepted_points(300, seed=8)[2] and [5] (m g l =
    3e-4 to 7e-4 N m) 5.71e-11, 3.43e-11, 2.97e-11 (1.13e-10, 1.23e-11, 1.48e-11 at
    w3 x 2, 1/2, 1/2 with H held); at seed 8, index 4 (m g l = 8.6 N m) 2.65e-12
    (1.03e-12 at w3/2); at latitude 1.48 rad, phi0 = 1e-3, H = 0.6 kg m^2/s held, w3 = 15,
    60, 240 rad/s: -1.27e-11, -5.30e-11, -2.14e-10 at h (-1.30e-11, -5.46e-11, -2.09e-10
    at h/2); 1.3e-13 at the defaults. x SAFETY in the tolerance."""
    slow, _ = _pendulous_modes(p)
    return _rotor_couple_shift(p, dt) / abs(slow)


def _pendulous_tolerance_slow(p: PendulousParams, dt: float) -> float:
    """RK4's phase error at the slow frequency (x SAFETY), plus :func:`_amplitude_term`
    (the start off the periodic orbit and the fit's modelled leakage), and the two
    round-off terms, x SAFETY: the positions' eps R/(l phi0) (:func:`_position_roundoff`;
    R = l, the pivot on the Earth's axis: eps/phi0) and the rotor's couple
    (:func:`_rotor_couple_roundoff`); damped, plus FLOOR, what the fit of a decaying swing
    resolves. The positions' term is an estimate, not a bound: with the station R out the
    error read 0.3 to 3.1 of it at random with the step; on the axis 1.65 of it at seed 20,
    index 1, phi0 = 4e-4 rad (9.2e-13).

    Undamped, without FLOOR, the station R out: the error was round-off at the defaults
    (1.3e-13, changing with the step: 4.2e-13 at h/2), where the positions' bound (3.8e-11)
    and the fit's modelled leakage x SAFETY (1e-11) made the tolerance (about 5.8e-11).
    Near the poles the rotor's couple is the error (latitude 1.48 rad, phi0 = 1e-3: -6.2e-11
    against 5 x 2.4e-10, margin 19; 21 and 20 at w3 = 15 and 240 rad/s with H held, where
    the swing's rate is within 1/T of the Earth's: :func:`_rotor_couple_shift`); with
    FLOOR and the positions' bound alone it failed at w3 = 240 rad/s there (-2.14e-10
    against 1.49e-10). Replacing the positions' bound by their round-off
    walk (:func:`_swing_roundoff_walk`, x SAFETY) was tried (it reads 0.00 to 0.41, median
    0.07, of the error where it dominates), but its 1/sqrt(N) is a statistic of many
    steps (4.0 at a 235-step run). It is added to them (:func:`_pendulous_walk`, the case's
    weight m g at its depth l, x SAFETY): where m g l dwarfs the swing's own couple
    H w phi0 the walk is the error (seed 1009, index 0, phi0 = 1e-4 rad, H w phi0 =
    3.7e-8 N m against m g l = 1.5 N m: +6.6e-11, +5.2e-11, -4.2e-11 at h, h/2, 2h, 0.2 to
    1.1 of the walk at B/C 44 to 4400, against a tolerance of 4.3e-11 without it); it adds
    4e-15 at the defaults. Elsewhere it over-covers, as on the scaled models (at
    random_points(2, seed=910)[1], 192 580 steps, the error 5.4e-14 is 0.01 of it; why the
    couple's round-off is smaller there is not derived)."""
    slow, _ = _pendulous_modes(p)
    return (
        SAFETY * rk4_phase_error(abs(slow), dt)
        + _amplitude_term(p, dt)
        + SAFETY * _position_roundoff(p)
        + SAFETY * _rotor_couple_roundoff(p, dt)
        + SAFETY * _pendulous_walk(p, dt)
        + (FLOOR if p.tilt_damping > 0 else 0.0)
    )


def _pendulous_tolerance_fast(p: PendulousParams, dt: float) -> float:
    """RK4's phase error at the nutation frequency (x SAFETY), the positions' round-off
    read as a phase error over the fit's span (:func:`_nutation_noise`, x SAFETY), the
    nutation's own nonlinear shift NUTATION_NONLINEAR A^2 (A = NUTATION_AMPLITUDE) and
    FLOOR."""
    _, fast = _pendulous_modes(p)
    return (
        SAFETY * rk4_phase_error(abs(fast), dt)
        + SAFETY * _nutation_noise(p, dt)
        + NUTATION_NONLINEAR * NUTATION_AMPLITUDE**2
        + FLOOR
    )


def _nutation_lasts(decay: float, length: float) -> bool:
    """Whether a nutation decaying at ``decay`` (1/s) lasts a run of ``length`` (s): it
    decays by less than 5 % over it (undamped), and its fit may use the whole run."""
    return abs(decay) * length < 0.05


def _nutation_span(p: PendulousParams, dt: float) -> float:
    """The span (s) the nutation's period is fitted over: the whole run where the nutation
    lasts it (:func:`_nutation_lasts`), else NUTATION_WINDOW periods or NUTATION_DECAYS
    decay times, whichever is shorter, and at least 3 periods (as measure() sizes it)."""
    _, fast = _pendulous_modes(p)
    length = default_steps(p, dt) * dt
    if _nutation_lasts(-fast.real, length):
        return length
    period = 2 * math.pi / fast.imag
    decays = NUTATION_DECAYS / max(-fast.real, 1e-300)
    return max(min(NUTATION_WINDOW * period, decays), 3 * period)


def _nutation_noise(p: PendulousParams, dt: float) -> float:
    """Relative: the positions' round-off eps R/l (:func:`_position_roundoff`'s, R their
    distance from the model's origin: l, the pivot on the Earth's axis) against the
    nutation's amplitude A, read by the fit as a phase error of that size over its span
    T: (eps R/(l A))/(w_n T). Measured with the station R out (A = 2e-6 rad, where it
    dominated, seeded points at R = 2e4 and 1.2e5 m) at
    0.16 to 0.93 of this over the whole run (100 and 220 nutation periods), 0.2 to 0.4
    over 20 periods; at A = 2e-5 rad 0.05 and below."""
    _, fast = _pendulous_modes(p)
    radius = _positions_radius(p)
    depth = p.pendulous_moment / p.case_mass
    ratio = EPS * radius / (depth * NUTATION_AMPLITUDE)
    return ratio / (fast.imag * _nutation_span(p, dt))


def _nutation_fit(t: np.ndarray, x: np.ndarray, guess: complex, swing: complex) -> complex:
    """The complex rate s = -sigma + i w of the nutation in x(t) (the second case's tilt),
    by nonlinear least squares in (sigma, w) from ``guess`` (Prony's,
    :func:`_prony_mode`), the rest linear: x = c + e^(-sigma t) (a cos(w t) + b sin(w t))
    + Re(z e^(s_s t)), ``swing`` s_s the slow mode's rate (measured on the first case).
    The start on the linear nutation mode excites the slow swing at second order (A^2):
    left out, it biased Prony's period by about 3e-3 A (relative, at the defaults), and
    Prony's linear prediction takes the positions' round-off into its rate as a bias
    (at A = 2e-4 rad, the defaults: -6e-7 against 2.4e-8 here, the nutation's own
    nonlinear shift)."""
    from scipy import optimize

    t0 = t - t[0]
    slow = [
        np.exp(swing.real * t0) * np.cos(swing.imag * t0),
        np.exp(swing.real * t0) * np.sin(swing.imag * t0),
    ]

    def basis(params: np.ndarray) -> np.ndarray:
        sigma, omega = params
        envelope = np.exp(-sigma * t0)
        columns = [np.ones_like(t0), envelope * np.cos(omega * t0), envelope * np.sin(omega * t0)]
        return np.stack(columns + slow, axis=1)

    def residual(params: np.ndarray) -> np.ndarray:
        design = basis(params)
        coefficients, _ = measure.lstsq(design, x, None)
        return design @ coefficients - x

    fit = optimize.least_squares(
        residual,
        np.array([-guess.real, guess.imag]),
        x_scale="jac",
        xtol=1e-15,
        ftol=1e-15,
        gtol=1e-15,
    )
    return complex(-fit.x[0], fit.x[1])


#: at most this many samples enter a fit (every k-th sample): the fit's model is exact to
#: second order, so thinning the samples costs nothing but speed
FIT_SAMPLES = 1200


def _damped_sinusoid_fit(
    t: np.ndarray,
    x: np.ndarray,
    rate: np.ndarray,
    *,
    harmonics: int = 3,
    trend: int = 0,
    nutation: complex | None = None,
) -> dict[str, float]:
    """Fit x(t) = c + d exp(-2 sigma t) + sum_{n=1..3} exp(-n sigma t)(a_n cos(n w t)
    + b_n sin(n w t)) to the samples, by nonlinear least squares in (sigma, w), the rest
    solved linearly.

    The terms beyond n = 1 are those of a weakly nonlinear swing: the quadratic couplings
    (the tilt's cos(phi) terms) give the second harmonic and a non-oscillating term, both
    decaying as exp(-2 sigma t), the cubic ones the third harmonic. Without the harmonics
    the fitted sigma of an undamped swing was biased by 8.5e-4 phi0 per second; without
    the d term a damped swing's period by 1.6 phi0^2/16.
    ``harmonics`` = 1 keeps the fundamental alone (and no d term), for a swing too small
    to have any (the 1e-5 rad nutation). ``trend`` > 0 adds the powers t, ..., t^trend:
    a slower motion riding under the fitted one over a short window (the slow mode under
    the nutation). ``nutation``, a complex rate s = -sigma_n + i w_n measured from the run
    (the second case), adds exp(-sigma_n t) (cos(w_n t), sin(w_n t)): the swing's quadratic
    terms excite the nutation at second order (1.4e-8 rad at phi0 = 0.01 rad, the
    defaults), and that fast ripple, left out, biased the undamped swing's fitted sigma by
    5.6e-10 1/s and the mean tilt by as much as the shift the fit measures.
    Starting values from the data only: w from the spacing of the turning points (x' = 0),
    sigma from the decay of the swings between them.
    """
    from scipy import optimize

    # the turning points (x' = 0, linear interpolation: a guess only) are half a period
    # apart whatever the centre; successive swings between them shrink as exp(-sigma T/2).
    # Where the nutation's ripple on the rate (w_n/w times its share of the azimuth)
    # outgrows the swing's rate near a turning point, the rate crosses zero there three
    # times (spin 719 rad/s, w_n/w = 1.4e4: the guess read half the period and the fit
    # locked on twice the rate): the rate averaged over one period of the measured
    # nutation is read instead, when it crosses fewer times than the raw rate less the two
    # crossings at the run's ends the average cuts off (one period's run starts and ends
    # at a turning point)
    turns = measure.crossings(t, rate)
    smooth = measure.crossings(*_averaged(t, rate, nutation))
    if smooth.size >= 2 and turns.size > smooth.size + 2:
        turns = smooth
    turns = _ripple_merged(turns, np.interp(turns, t, x))
    omega = math.pi / measure.period(turns, per_crossing=1.0)
    swings = np.abs(np.diff(np.interp(turns, t, x)))
    middles = 0.5 * (turns[1:] + turns[:-1])
    sigma = -float(measure.polyfit(middles, np.log(swings), 1)[0]) if swings.size > 1 else 0.0
    thin = max(1, t.size // FIT_SAMPLES)
    t0, x = t[::thin] - t[0], x[::thin]

    # the d term only for a swing that decays noticeably in the run: undamped, it would
    # duplicate the constant c
    decays = abs(sigma) * t0[-1] > 0.05 and harmonics > 1

    def basis(params: np.ndarray) -> np.ndarray:
        s, w = params
        columns = [np.ones_like(t0)] + ([np.exp(-2 * s * t0)] if decays else [])
        columns += [(t0 / t0[-1]) ** k for k in range(1, trend + 1)]
        for n in range(1, harmonics + 1):
            envelope = np.exp(-n * s * t0)
            columns += [envelope * np.cos(n * w * t0), envelope * np.sin(n * w * t0)]
        return np.stack(columns + _nutation_columns(t0, nutation, s, w, not decays), axis=1)

    last: dict[str, Any] = {}
    # each (decays, params) evaluated, to its coefficients: the fit's final linear solve at
    # its optimum is one of the evaluations it made (the same basis and lstsq, the same
    # bits), 0.5-0.8 ms of a run's measurement at the defaults (load 14)
    solved: dict[tuple[bool, bytes], np.ndarray] = {}

    def residual(params: np.ndarray) -> np.ndarray:
        design = basis(params)
        coefficients, _ = measure.lstsq(design, x, None)
        r = design @ coefficients - x
        last.update(params=params.copy(), design=design, coefficients=coefficients, r=r)
        solved[(decays, params.tobytes())] = coefficients
        return r

    def jacobian(params: np.ndarray) -> np.ndarray:
        if "params" not in last or not np.array_equal(last["params"], params):
            residual(params)
        return _projected_jacobian(
            t0, last["design"], last["coefficients"], last["r"], *_column_rates(decays)
        )

    def _column_rates(decays: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        # each column's envelope exp(-a sigma t) and frequency b w (basis's order)
        a, b = [0.0] + ([2.0] if decays else []) + [0.0] * trend, [0.0] * (1 + decays + trend)
        for n in range(1, harmonics + 1):
            a, b = a + [n, n], b + [n, n]
        if nutation is not None:
            pairs = [(0, 0), (1, 1), (1, -1)] + ([(2, 2), (2, -2)] if not decays else [])
            for m, k in pairs:
                a, b = a + [m, m], b + [k, k]
        return _rate_derivatives(np.array(a, dtype=float), np.array(b, dtype=float), len(a))

    fit = optimize.least_squares(
        residual,
        np.array([sigma, omega]),
        jac=jacobian,
        x_scale="jac",
        xtol=1e-15,
        ftol=1e-15,
        gtol=1e-15,
    )
    if not decays and harmonics > 1 and abs(fit.x[0]) * t0[-1] > 0.05:
        # a run of about one period has fewer than two swings to guess sigma from (the
        # guess is 0), so the d term was left out of a swing that does decay: its second-
        # order mean, d exp(-2 sigma t), then leaked into the fit (an error of order phi0 on
        # the period: 6.6e-8 at tilt_damping 96 N m s/rad, phi0 = 0.004 rad, one period;
        # 9.8e-9 with the term, the swing's phi0^2 shift). Fit again with it
        decays = True
        last.clear()
        fit = optimize.least_squares(
            residual, fit.x, jac=jacobian, x_scale="jac", xtol=1e-15, ftol=1e-15, gtol=1e-15
        )
    coefficients = solved.get((decays, np.asarray(fit.x, dtype=float).tobytes()))
    if coefficients is None:
        coefficients, _ = measure.lstsq(basis(fit.x), x, None)
    return {"sigma": float(fit.x[0]), "omega": float(fit.x[1]), "centre": float(coefficients[0])}


def _rate_derivatives(
    a: np.ndarray, b: np.ndarray, count: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(-a, w factor, partner) of :func:`_projected_jacobian` for columns whose envelope is
    exp(-a sigma t) and whose oscillation is at b w, in (cos, sin) pairs wherever b != 0
    (a column without oscillation at even index stands alone): d/dw of e cos(b w t) is
    -b t e sin(b w t), of e sin(b w t) b t e cos(b w t)."""
    partner = np.arange(count)
    factor = np.zeros(count)
    j = 0
    while j < count:
        if b[j] != 0:
            partner[j], partner[j + 1] = j + 1, j
            factor[j], factor[j + 1] = -b[j], b[j]
            j += 2
        else:
            j += 1
    return -a, factor, partner


def _projected_jacobian(
    t0: np.ndarray,
    design: np.ndarray,
    coefficients: np.ndarray,
    r: np.ndarray,
    sigma_factor: np.ndarray,
    omega_factor: np.ndarray,
    partner: np.ndarray,
) -> np.ndarray:
    """The exact Jacobian of the variable-projection residual r(sigma, w) = A c - x,
    c = A+ x (Golub and Pereyra 1973): dr/dp = P dA c - (A+)^T dA^T r, P = I - A A+ the
    projection off A's columns, for the columns' derivatives dA/dsigma = -a t A and
    dA/dw = t (+-b) A[:, partner] (:func:`_rate_derivatives`). A+ from A's thin SVD with
    lstsq's cut-off (eps max(M, N) s_max), as the residual's own lstsq."""
    u, s, vt = np.linalg.svd(design, full_matrices=False)
    keep = s > np.finfo(float).eps * max(design.shape) * s[0]
    u, s, vt = u[:, keep], s[keep], vt[keep]
    tr = t0 * r
    columns = []
    for dc, dtr in (
        (t0 * (design @ (sigma_factor * coefficients)), sigma_factor * (design.T @ tr)),
        (
            t0 * (design[:, partner] @ (omega_factor * coefficients)),
            omega_factor * (design[:, partner].T @ tr),
        ),
    ):
        projected = dc - u @ (u.T @ dc)
        columns.append(projected - u @ ((vt @ dtr) / s))
    return np.stack(columns, axis=1)


def _ripple_merged(turns: np.ndarray, levels: np.ndarray) -> np.ndarray:
    """The swing's turning points from the rate's zero crossings ``turns`` (x = ``levels``
    there): each run of successive crossings between which x moves by less than the largest
    swing over MIN_MODE_RATIO is one turning point (the run's mean time), its other
    crossings the nutation's ripple on the rate where the swing's rate passes through zero.

    A ripple of amplitude A_n in x crosses the rate's zero beside a turning point where its
    rate A_n w_n outgrows the swing's there; it cannot outgrow the swing's peak rate a w_s
    (or no turning point could be read at all), so its excursion 2 A_n < 2 a w_s/w_n <=
    2 a/MIN_MODE_RATIO, the largest swing 2 a: a real swing that small would have decayed
    by MIN_MODE_RATIO within the run. Without the nutation's rate (the scaled models run no
    nutation case) the averaging of :func:`_averaged` cannot remove the ripple:
    accepted_points(gyrocompass_scaled, 2, seed=958)[1] (the slowest model's w_n/w_s =
    1.9e4, the swing's rate omega_s^2 phi0 t = 5.0e-7 t rad/s under a 3e-8 rad/s ripple
    of the start's second-order nutation, which RK4 damps within ~10 steps) read crossings
    at 0, 0.026, 0.035, 0.051, 274 and 548 s, the guess a 204 s period for 548 s, and the
    fit locked on 223 s (sigma -0.032 1/s): the corrected spread read 0.74; merged, the
    guess is 548 s and the period errs by 1.9e-9. Crossings a swing apart are returned
    unchanged (the same array: the other labs' runs bit-identical)."""
    if turns.size < 3:
        return turns
    threshold = float(np.max(np.abs(np.diff(levels)))) / MIN_MODE_RATIO
    starts = np.flatnonzero(np.abs(np.diff(levels)) >= threshold) + 1
    if starts.size == turns.size - 1:
        return turns
    groups = np.split(turns, starts)
    return np.array(
        [float(group[0]) if group.size == 1 else float(np.mean(group)) for group in groups]
    )


def _averaged(
    t: np.ndarray, x: np.ndarray, nutation: complex | None
) -> tuple[np.ndarray, np.ndarray]:
    """(t, x) averaged over one period of ``nutation`` (a running mean of that many
    samples, at their middle times), which removes a ripple at that rate; unchanged for
    None or a period under two samples."""
    if nutation is None or t.size < 2:
        return t, x
    width = int(round(2 * math.pi / abs(nutation.imag) / float(t[1] - t[0])))
    if width < 2 or width >= t.size:
        return t, x
    sums = np.concatenate([[0.0], np.cumsum(x)])
    mean = (sums[width:] - sums[:-width]) / width
    return 0.5 * (t[: t.size - width + 1] + t[width - 1 :]), mean


#: how many of the first upward crossings set the first estimate of the nutation's rate
EARLY_CROSSINGS = 6


def _crossing_rate(t: np.ndarray, rate: np.ndarray) -> float:
    """A first estimate of an oscillation's rate [rad/s] from the run alone: 2 pi over the
    median spacing of the first EARLY_CROSSINGS upward zero crossings, over the first
    quarter of the run, of the oscillating coordinate's ``rate`` x' (x's minima, a period
    apart whatever x's centre; the rate weighs the nutation w_n/w_s >= MIN_MODE_RATIO
    times more than the slow swing riding under it).

    Not the crossings of x's mean: a nutation dying within the quarter has a net area
    A sigma/(sigma^2 + w^2), which sets the mean off its centre by that over the quarter's
    length, as much as what is left of the nutation after two periods at a damping ratio
    of 0.3 (accepted_points(damped_gyrocompass, 2, seed=952)[1], tilt_damping 96.9
    N m s/rad, zeta 0.32: the mean 2.8e-7 rad off, the tilt crossed it upward once and
    the run was not measured; at accepted_points(damped_gyrocompass, 4, seed=952)[0] twice,
    67 steps apart for the nutation's 65). Only the first crossings: a heavily damped
    nutation is gone long before the quarter ends, and the later crossings are the slow
    swing's and round-off's (at tilt_damping 52.9 N m s/rad, a seeded point of
    tests/test_convergence_points.py, 87 crossings spaced 0.0595 s at first and seconds
    apart later: the mean read 5.9 rad/s for a 105.6 rad/s nutation, and Prony's stride,
    set from it, aliased the rate at one step of the study's ladder, whose nutation period
    then read 3x its own)."""
    quarter = t <= t[0] + (t[-1] - t[0]) / 4
    early = rate[quarter]
    ups = np.flatnonzero((early[:-1] < 0) & (early[1:] >= 0))[:EARLY_CROSSINGS]
    if ups.size < 2:
        raise ValueError("the nutation shows fewer than two oscillations in the run")
    return 2 * math.pi / float(np.median(np.diff(t[quarter][ups])))


def _prony_mode(t: np.ndarray, x: np.ndarray, omega_guess: float) -> complex:
    """The complex rate s = -sigma + i w of a signal that is one damped sinusoid about a
    constant, by Prony's method: such samples obey x_{k+2m} = a1 x_{k+m} + a2 x_k + b
    exactly, a linear least-squares problem; the roots z of z^2 - a1 z - a2 are
    exp(s m h). The stride m (about 0.8 rad of the oscillation) keeps the roots apart, so
    that noise in the samples does not blow up in s (at m = 1, 30 samples a cycle, it is
    amplified by 1/(2 (w h)^2) = 10). No starting values, no local minima."""
    h = float(t[1] - t[0])
    stride = max(1, int(round(0.8 / (omega_guess * h))))
    rows = x.size - 2 * stride
    design = np.stack([x[stride : stride + rows], x[:rows], np.ones(rows)], axis=1)
    (a1, a2, _), _ = measure.lstsq(design, x[2 * stride :], None)
    roots = np.roots([1.0, -a1, -a2])
    root = roots[np.argmax(roots.imag)]
    return complex(np.log(root) / (stride * h))


def _nutation_columns(
    t0: np.ndarray, nutation: complex | None, sigma: float, omega: float, fourth: bool = True
) -> list[np.ndarray]:
    """The fit's columns of a nutation of complex rate ``nutation`` (none for None) and
    of its sidebands beside the swing (sigma, omega): the third-order products at
    s_n +- s and, with ``fourth`` (a swing that does not decay in the run, the fit's d
    term absent), the fourth-order ones at s_n +- 2 s (the nutation times the swing's
    second harmonic). Without the latter the undamped swing's fitted sigma and centre at
    earth_rate_scale 20000 read -9.35e-10 1/s and -4.24e-12 rad on an exact solution of
    the reduced equations (solve_ivp, rtol 1e-13; MuJoCo's -9.32e-10, -4.22e-12); with
    them -1.8e-10 and -8.2e-13. On a decaying swing they are left out: there they decay
    as exp(-2 sigma t), nearly collinear with the d term and the harmonics (at
    tilt_damping 31.7 N m s/rad, tests/test_gyrocompass.py's second former failure, they
    moved the fit's modelled leakage of the azimuth's centre from 6.7e-10 to 2.2e-11 rad,
    under its error, 1.25e-10)."""
    if nutation is None:
        return []
    columns = []
    swing, mirror = complex(-sigma, omega), complex(-sigma, -omega)
    rates = [nutation, nutation + swing, nutation + mirror]
    rates += [nutation + 2 * swing, nutation + 2 * mirror] if fourth else []
    for rate in rates:
        envelope = np.exp(rate.real * t0)
        columns += [envelope * np.cos(rate.imag * t0), envelope * np.sin(rate.imag * t0)]
    return columns


def _fit_centre(
    t: np.ndarray, x: np.ndarray, sigma: float, omega: float, nutation: complex | None = None
) -> float:
    """The centre c of x(t) for a known sigma and w (same model as the fit, linear)."""
    thin = max(1, t.size // FIT_SAMPLES)
    t0, x = t[::thin] - t[0], x[::thin]
    decays = abs(sigma) * t0[-1] > 0.05  # as in _damped_sinusoid_fit
    columns = [np.ones_like(t0)] + ([np.exp(-2 * sigma * t0)] if decays else [])
    for n in (1, 2, 3):
        envelope = np.exp(-n * sigma * t0)
        columns += [envelope * np.cos(n * omega * t0), envelope * np.sin(n * omega * t0)]
    columns += _nutation_columns(t0, nutation, sigma, omega, not decays)
    return float(measure.lstsq(np.stack(columns, axis=1), x, None)[0][0])


def _rotor_transverse_split(p: Any) -> tuple[float, float]:
    """(own, carried) (kg m^2): the rotor's transverse moment B split between the rotor,
    which keeps the C/2 a rigid body needs beside its axial C (a lamina, C/2, C, C/2), and
    the body that holds its axis, which carries the rest, B - C/2 (nothing where B = C/2:
    the rotor keeps its B). A symmetric rotor turning about its axis keeps its inertia
    tensor, so its transverse moment adds to the holder's about the same axes whichever
    body carries it: the same equations of motion, and on the spinning rotor it costs
    digits (:func:`_edit_compass`)."""
    carried = max(0.0, p.rotor_transverse_inertia - p.rotor_axial_inertia / 2)
    own = p.rotor_axial_inertia / 2 if carried else p.rotor_transverse_inertia
    return own, carried


def _edit_compass(
    spec: mujoco.MjSpec,
    p: PendulousParams,
    prefix: str = "",
    gravity_fraction: float = 1.0,
) -> None:
    """Masses, moments and damping of the compass ``prefix`` through the spec.

    The rotor's transverse moment B is carried by the case, but for the C/2 a rigid body
    needs beside its axial C (the rotor becomes a lamina, C/2, C, C/2): a symmetric rotor
    turning about its axis keeps its inertia tensor, so its transverse moment adds to the
    case's about the same axes whichever body carries it (the same equations of motion).
    On the spinning rotor it costs digits: MuJoCo's couple w x (I w) on the rotor is the
    cross product of two vectors nearly along the spin axis, whose terms of size B w3^2
    cancel, leaving eps B w3^2 of round-off on the slow motion, with a mean. At spin
    667 rad/s, B = 0.088 against C = 2.7e-4 kg m^2, it moved the slow period by 7.0e-9
    (0.0088, 0.88 kg m^2: 5.8e-10, 2.0e-7; an exact solve of the reduced equations fitted
    as the run is read 2e-12), 3.8e-11 carried by the case; 3.0e-7 against 3.3e-9 at
    spin 216 rad/s, B = 1.5, C = 1.5e-4 kg m^2. At the defaults (B = C/2) nothing moves.

    ``gravity_fraction`` < 1 scales the gravity its moving bodies feel (MuJoCo's gravcomp,
    a passive force at each body's centre of mass, evaluated at every RK4 stage), for
    compasses that share one model's gravity but not its g (the scaled models)."""
    own, carried = _rotor_transverse_split(p)
    spec.body(prefix + "rotor").inertia = [own, p.rotor_axial_inertia, own]
    case = spec.body(prefix + "case")
    case.mass = p.case_mass
    case.ipos = [0.0, 0.0, -p.pendulous_moment / p.case_mass]
    case.inertia = [p.case_inertia + carried, p.case_inertia, p.case_inertia + carried]
    spec.geom(prefix + "pendulum").pos = [0.0, 0.0, -p.pendulous_moment / p.case_mass]
    spec.body(prefix + "gimbal").inertia = [p.gimbal_inertia] * 3
    spec.joint(prefix + "tilt").damping = [p.tilt_damping, 0.0, 0.0]  # linear term only
    for name in ("gimbal", "case", "rotor"):
        spec.body(prefix + name).gravcomp = 1.0 - gravity_fraction


def _write_mode(
    data: mujoco.MjData,
    p: PendulousParams,
    mode: int,
    amplitude: float,
    prefix: str = "",
) -> None:
    """Start the compass ``prefix`` on its linear mode ``mode`` alone (0 slow, 1 nutation):
    the rest plus the real part of the mode, scaled so that its azimuth (slow) or its tilt
    (nutation) is ``amplitude``; the rotor's absolute spin is p.spin."""
    _, vectors = _modes(p)
    phi_e, theta_e = _equilibrium(p)
    shape = np.real(vectors[:, mode] / vectors[mode, mode] * amplitude)
    _write_state(data, p, np.array([phi_e, theta_e, 0.0, 0.0]) + shape, prefix)


def _write_orbit(data: mujoco.MjData, p: PendulousParams, prefix: str = "") -> None:
    """Start the undamped compass ``prefix`` on its slow periodic orbit of azimuth amplitude
    p.amplitude, at the azimuth's turning point (the slow mode alone at finite amplitude:
    :meth:`analytic.gyrocompass.PendulousCompass.slow_orbit`, :func:`_solved_orbit`).

    On the linear mode instead (:func:`_write_mode`) the start lacks the orbit's
    second-order terms, the tilt's mean shift and second harmonic, (Re h20 + h11) phi0^2:
    2.04e-4 rad of tilt at seed 3, index 3, phi0 = 0.1 rad (tests/test_ranges.py), the
    tilt's own swing there 4.2e-5 rad. That lack is a nutation of its size, and a nutation
    beside the swing moves the swing's rate by a cross coefficient times its amplitude
    squared (the reciprocal of the swing moving the nutation's, :func:`_start_nutation`),
    phi0^4 in all: the period read 2.87e-9 over the orbit's (2.29e-11, 1.79e-10 at 0.03,
    0.05 rad), an exact solve of the reduced equations (DOP853, rtol 1e-13) fitted as the
    run is 2.871e-9 from the linear start and 2.866e-9 from the orbit plus that nutation,
    -7.3e-11 from the orbit alone (the 5th harmonic's leakage, :func:`_omitted_harmonics`)."""
    _write_state(data, p, _undamped_solution(p)[2], prefix)


def _write_state(
    data: mujoco.MjData, p: PendulousParams, state: np.ndarray, prefix: str = ""
) -> None:
    """Write (phi, theta, phi', theta') of the compass ``prefix``; the Earth turning at its
    rate, the rotor's absolute spin p.spin."""
    phi, theta, phi_rate, theta_rate = state
    omega = _earth_rate(p)
    c, s = math.cos(p.latitude), math.sin(p.latitude)
    data.joint(prefix + "earth_spin").qvel = omega
    data.joint(prefix + "azimuth").qpos = phi
    data.joint(prefix + "azimuth").qvel = phi_rate
    data.joint(prefix + "tilt").qpos = theta
    data.joint(prefix + "tilt").qvel = theta_rate
    # absolute spin = relative spin + the case's absolute rate about the spin axis
    along_axis = omega * c * math.cos(phi) * math.cos(theta) + (omega * s + phi_rate) * math.sin(
        theta
    )
    data.joint(prefix + "spin").qvel = p.spin - along_axis


def _north(prefix: str = "") -> Vector:
    """The view's meridian: an arrow along the station's north axis (a frameyaxis sensor,
    a unit vector, drawn 0.6 m long) on the ground, the line the spin axis settles on."""
    return Vector(
        "north",
        at=f"{prefix}meridian",
        kind="sensor",
        sensor=f"{prefix}north",
        scale=0.6,
        description="the local meridian on the ground, fixed to the Earth: the spin axis "
        "swings about it and settles on it",
    )


NORTH = _north()


class _PendulousBase(System):
    view_plot = Plot("joint", ("azimuth", "tilt"), "azimuth and tilt of the case")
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
    """The pendulous compass: the slow north-seeking mode and the fast nutation, measured
    in two cases of one batched rollout, each started on its own mode alone."""

    section = "7.14"
    model_file = "gyrocompass/pendulous.xml"
    #: the page offers both modes, each started alone
    view_cases = ("the slow north-seeking swing alone", "the fast nutation alone")
    named_elements = (
        "earth",
        "earth_spin",
        "station",
        "gimbal",
        "azimuth",
        "case",
        "tilt",
        "rotor",
        "spin",
        "azimuth_rate",
        "tilt_rate",
        "earth_rate",
        "rotor_rate",
        "key",
    )
    #: the view holds the station fixed (on the Earth's axis, it turns with the Earth)
    view_frame = "station"

    def check(self, p: PendulousParams) -> None:
        _check_common(p)
        depth = p.pendulous_moment / p.case_mass
        if depth > 1.0:
            raise InputError(
                f"pendulous_moment / case_mass = {depth:g} m: the case's centre "
                "would hang more than 1 m below the pivot"
            )
        compass = _compass(p)
        try:
            _, tilt = compass.equilibrium()
        except ValueError:  # no sign change of dU0/dtheta: no rest near the meridian
            raise InputError(
                f"earth_rate_scale = {p.earth_rate_scale:g} turns the Earth too fast for this "
                f"compass (spin = {p.spin:g} rad/s, pendulous_moment = "
                f"{p.pendulous_moment:g} kg m): dU0/dtheta has no zero near the meridian, "
                "where the centrifugal couple (J1 - J3) Omega^2 rivals the pendulum's m g l "
                "and the gyro's H Omega, so there is no rest to settle on; lower "
                "earth_rate_scale or raise spin or pendulous_moment"
            ) from None
        if abs(tilt) > MAX_REST_TILT:
            raise InputError(
                f"spin = {p.spin:g} rad/s is too high for pendulous_moment = "
                f"{p.pendulous_moment:g} kg m at this Earth rate: the pendulum holds the axis "
                f"at a tilt of {math.degrees(tilt):.0f} deg (at most "
                f"{math.degrees(MAX_REST_TILT):.0f}), H Omega sin(lambda)/(m g l) is not "
                "small: raise pendulous_moment or lower spin or earth_rate_scale"
            )
        mass, gyro, stiffness = compass.linearized()
        if np.any(np.linalg.eigvalsh(stiffness) <= 0):
            raise InputError(
                f"spin = {p.spin:g} rad/s is too low for earth_rate_scale = "
                f"{p.earth_rate_scale:g} and pendulous_moment = {p.pendulous_moment:g} kg m: "
                "the compass has no stable rest on the meridian"
            )
        _pendulous_modes(p)

    def edit(self, spec: mujoco.MjSpec, p: PendulousParams) -> None:
        _place_on_axis(spec, p.latitude, p.g)
        _edit_compass(spec, p)
        _local_vertical_force(spec, p)

    #: the nutation period's estimated error the default step is chosen for (relative)
    accuracy = DEFAULT_ACCURACY

    def timestep(self, p: PendulousParams) -> float:
        # the nutation period's RK4 phase error (w h)^4/120 = DEFAULT_ACCURACY: 60 steps a
        # nutation period (was 30: 1.6e-5 estimated, 1.58e-5 measured at the defaults),
        # and no coarser than STEPS_PER_PERIOD a slow period (which the nutation's step
        # always is at these ranges)
        slow, fast = _pendulous_modes(p)
        nutation_step = (120 * DEFAULT_ACCURACY) ** 0.25 / abs(fast)
        return min(nutation_step, 2 * math.pi / abs(slow) / STEPS_PER_PERIOD)

    def duration(self, p: PendulousParams) -> float:
        slow, _ = _pendulous_modes(p)
        return p.periods * 2 * math.pi / slow.imag

    def initial_states(self, data: mujoco.MjData, p: PendulousParams) -> Iterator[None]:
        if p.tilt_damping == 0:
            _write_orbit(data, p)
        else:
            _write_mode(data, p, 0, p.amplitude)
        yield
        _write_mode(data, p, 1, NUTATION_AMPLITUDE)
        yield

    def measure(self, trajectories: list[Trajectory], p: PendulousParams) -> dict[str, float]:
        slow, fast = trajectories
        # the nutation (tilt, second case) over its first NUTATION_WINDOW periods, or until
        # it has decayed by exp(-NUTATION_DECAYS) (the tilt damping kills it fast); the
        # window and Prony's stride are sized from the run itself: a first estimate of the
        # rate from the crossings of the tilt's rate (its turning points), a first Prony fit
        # over three of those periods, then the fit over the window
        tilt = fast.sensor("tilt")
        fast_time = fast.time
        first = _crossing_rate(fast_time, fast.sensor("tilt_rate"))
        early = fast_time <= fast_time[0] + 3 * 2 * math.pi / first
        fast_mode = _prony_mode(fast_time[early], tilt[early], first)
        nutation_period = 2 * math.pi / fast_mode.imag
        span = max(
            min(NUTATION_WINDOW * nutation_period, NUTATION_DECAYS / max(-fast_mode.real, 1e-300)),
            3 * nutation_period,
        )
        window = fast_time <= fast_time[0] + span
        nutation = _prony_mode(fast_time[window], tilt[window], fast_mode.imag)
        # the slow swing, with the nutation it excites at second order (its rate measured
        # in the second case) in the fit's model
        t = slow.time
        azimuth = _damped_sinusoid_fit(
            t, slow.sensor("azimuth"), slow.sensor("azimuth_rate"), nutation=nutation
        )
        # the nutation's period by least squares, with the slow swing its start excites at
        # second order (at the rate just measured) in the model, over the whole run where
        # the nutation lasts it (:func:`_nutation_span`)
        whole = _nutation_lasts(-nutation.real, fast_time[-1] - fast_time[0])
        window = slice(None) if whole else window
        swing = complex(-azimuth["sigma"], azimuth["omega"])
        nutation_rate = _nutation_fit(fast_time[window], tilt[window], nutation, swing)
        tilt_centre = _fit_centre(
            t, slow.sensor("tilt"), azimuth["sigma"], azimuth["omega"], nutation
        )
        spin_momentum = p.rotor_axial_inertia * slow.sensor("rotor_rate")[:, 1]
        period = 2 * math.pi / azimuth["omega"]
        return {
            "period": period,
            "period_over_book": period,  # presented as T / the book's period
            "nutation_period": 2 * math.pi / nutation_rate.imag,
            "decay_rate": azimuth["sigma"],
            "settled_azimuth": azimuth["centre"],
            "settled_tilt": tilt_centre,
            "spin_momentum_drift": measure.relative_drift(spin_momentum),
        }

    def predict(self, p: PendulousParams) -> dict[str, float]:
        slow, fast = _pendulous_modes(p)
        phi_e, theta_e = _equilibrium(p)
        shift_phi, shift_theta = _settled_shift(p)
        period = 2 * math.pi / slow.imag * _slow_amplitude_shift(p)
        return {
            "period": period,
            "period_over_book": period / _book_period(p),
            "nutation_period": 2 * math.pi / fast.imag,
            "decay_rate": -slow.real,
            "settled_azimuth": phi_e + shift_phi,
            "settled_tilt": theta_e + shift_theta,
            "spin_momentum_drift": 0.0,
        }


def _fit_noise(p: PendulousParams) -> float:
    """The fit's resolution of the swing against its samples' roundoff, relative to the
    swing: the positions' eps R / (l phi0) (:func:`_position_roundoff`, R the station's
    distance from the Earth's axis). Not averaged down over the samples: that roundoff
    follows the slow motion, correlated from sample to sample. Measured (undamped swing at
    1e-3 to 1e-4 rad, where it dominates) at 1/300 (the defaults) to 1/7 (g = 30,
    case_inertia = 0.05, whose azimuth reads 1.6e-13 rad whatever the amplitude, and
    changes erratically with the Earth's inertia: roundoff) of this bound, with the station
    R out. With the pivot on the Earth's axis (R = l, eps/phi0) it is an estimate, not a
    bound: the fitted centres read 3.0 to 5.1 eps rad (seed 2, index 3, phi0 = 1e-4, at h
    and h/2; the tilt's at its rest 0.436 rad), against eps of this; x SAFETY."""
    return SAFETY * _position_roundoff(p)


def _fourth_order(p: PendulousParams) -> float:
    """|d theta| phi0^2 (rad): the size of the undamped swing's fourth-order terms, the
    second-order mean shift d theta (:func:`_settled_shift`, prop. to phi0^2) times phi0^2,
    the series' next term (measured 0.17 to 0.39 of it on the mean tilt at six points:
    amplitudes 0.003 to 0.1 rad, latitudes -69 and 45 deg, Earth-rate scales 500 and 2750,
    spin 60 and 200 rad/s, g 9.81 and 30)."""
    return abs(_compass(p).mean_shift(p.amplitude)[1]) * p.amplitude**2


def _decay_tolerance(p: PendulousParams, dt: float) -> float:
    """Absolute (1/s). RK4 and the swing's amplitude perturb the slow eigenvalue s as a
    whole, |ds| <= |s| x the period's relative tolerance, and its real part -sigma by as
    much; plus RK4's own amplitude loss, (|s| h)^6/144 per step, i.e. that over h per
    second (x SAFETY).

    Undamped, sigma is 0 for the ODE at any amplitude; what the fit reads beside it is
    split by an exact solve of the reduced equations (solve_ivp, rtol 1e-13) fitted as
    the run is. (1) The fit's leakage of the ODE's own motion: :func:`_fit_bias`, x SAFETY
    (at earth_rate_scale 20000 the exact solve reads -9.35e-10 1/s, MuJoCo -9.32e-10:
    the nutation's sidebands at s_n +- 2 s, now in the fit's model). (2) MuJoCo's alone,
    step-independent: at latitude 84.8 deg, phi0 = 1e-3 rad the exact solve reads
    -7e-16, MuJoCo 1.26e-11 (at earth_rate_scale 700, -2.8e-15 against 4.15e-12): the
    same term as the period's, the rotor couple's round-off (:func:`_rotor_couple_roundoff`;
    at accepted_points(pendulous_gyrocompass, 300, seed=8)[156] -7.77e-11 1/s, 1.73e-9
    with it, 6.66e-11 with the former m g l form), which
    moves sigma by 1.0 to 1.7 times what it moves omega: the term bounds the complex
    shift |ds| (:func:`_rotor_couple_shift`), so |s| x the period's tolerance covers it as
    the period's covers it (margins 16 near the poles, 22 at [156]).

    The positions' round-off walk (:func:`_swing_roundoff_walk`) of |s|, x SAFETY, comes
    with the period's tolerance (:func:`_pendulous_tolerance_slow`):
    over a long run far from the Earth's axis (8.7 slow periods, R = 40 km, phi0 =
    0.037 rad, spin 11.8 rad/s) sigma erred by 2.1e-10 1/s, 1.2 x |s| x the walk and
    2.5 x |s| eps R/(l phi0). Plus the fit's own resolution, the positions' roundoff over
    the swing (:func:`_fit_noise`) of |s|: at the all-minimum corner (g = 0.1, spin 1 rad/s,
    phi0 = 1e-4 rad, one period) eps R/(l phi0) is 3.6e-8, and the fitted sigma erred by
    5.7e-10 1/s against the eigenvalue's 2.85e-10."""
    slow, _ = _pendulous_modes(p)
    magnitude = abs(slow)
    if p.tilt_damping > 0:
        return _damped_decay_tolerance(p, dt)
    return (
        SAFETY * (magnitude * dt) ** 6 / 144 / dt
        + magnitude * _pendulous_tolerance_slow(p, dt)
        + SAFETY * abs(_fit_bias(p, dt)[0])
        + magnitude * _fit_noise(p)
    )


def _damped_decay_tolerance(p: PendulousParams, dt: float) -> float:
    """Absolute (1/s), a damped swing: RK4 moves the eigenvalue s by |s| (|s| h)^4/120 and
    drains (|s| h)^6/144 per step, x SAFETY; what the fit reads of the swing's nonlinear
    decay and of the terms it leaves out (:func:`_fit_bias`), x SAFETY; plus the fit's
    resolution against the positions' roundoff (:func:`_fit_noise`) and FLOOR, of |s|.

    And MuJoCo's own round-off, x SAFETY: the period's round-off walk, of |s|, as undamped
    (:func:`_decay_tolerance`; :func:`_pendulous_walk`), and the rotor's couple's shift of
    the complex rate (:func:`_rotor_couple_shift`). The walk's random couples
    displace the swing's complex amplitude, its size as much as its phase: over a run of
    length T a relative displacement of about the walk x w T in each, which the fit reads
    as d sigma = (d a/a)/T, the walk x w. At random_points(pendulous_gyrocompass, 4,
    seed=1240)[0] (B/C = 7200, m g l = 155 N m against H w phi0 = 4.8e-7 N m, sigma T =
    3.7e-8, 120 402 steps) the run's azimuth walked off an exact solve of the reduced
    equations (DOP853, rtol 1e-13) by 2.5e-9 of the swing in amplitude and 4.5e-9 in
    phase, the fitted sigma erred by -8.86e-13 and +1.41e-12 1/s at h and h/2 (1.1 and 1.7
    of |s| x the walk; the exact solve fitted as the run is: 2.2e-16), and without these
    terms the tolerance was |s| FLOOR, 3.96e-13. The walk is a worst case where the swing
    hardly feels the couples it assumes: at seed 1110, index 2 (H = 0.019 kg m^2/s, the
    period 229 times the book's) sigma erred by 1.4e-14 to 6.1e-14 1/s over h to h/4,
    1/1250 of 5 |s| x the walk (mujoco.mj_forward's azimuth couple there scatters by
    0.02 eps m g l over the Earth's angle, 2.2 eps m g l at seed 1240); the tolerance there
    is 2250 times the error, 71 times it at seed 1240 (the rotor's term 13 times the error
    without the 5, with its former form), 16 times at damped_gyrocompass's seed 1016 (28
    with the former form).
    At random_points(damped_gyrocompass, 4, seed=1016)[0] (w3 = 487 rad/s, C = 2.0 kg m^2,
    sigma T = 0.14) sigma erred by -6.88e-11 and -6.92e-11 1/s at h and h/2 against a
    tolerance of 5.67e-11 without the rotor's couple; the exact solve fitted as the run is
    reads 9.44e-12, the fit's modelled bias (:func:`_fit_bias`) 9.436e-12, and MuJoCo's
    -2.97e-11, -6.88e-11, -1.47e-10 at w3 x 0.5, 1, 2 with H held: in proportion to w3,
    the rotor's couple, 0.34 of :func:`_rotor_couple_shift` (2.03e-10; 0.20 of the
    former S eps C w3^2/phi0, 3.5e-10; the period's form before that,
    eps C w3^2/(m g l cos(lambda) phi0) of |s|, over-covers by 1e3 to 1e7 at other
    seeded points)."""
    slow, _ = _pendulous_modes(p)
    magnitude = abs(slow)
    return (
        SAFETY * (magnitude * dt) ** 6 / 144 / dt
        + SAFETY * magnitude * rk4_phase_error(magnitude, dt)
        + SAFETY * abs(_fit_bias(p, dt)[0])
        + magnitude * (_fit_noise(p) + FLOOR)
        + SAFETY * magnitude * _pendulous_walk(p, dt)
        + SAFETY * _rotor_couple_shift(p, dt)
    )


@closed_form_cache(maxsize=256)
def _slow_drive(p: PendulousParams) -> np.ndarray:
    """l (1/(kg m^2)), complex, per hinge (azimuth, tilt): the rate of change of the slow
    mode's complex amplitude a per unit couple on each hinge, a' = s a + l . f. The state
    x = (phi, theta, phi', theta') is sum_k (a_k v_k + c.c.) over the state matrix's
    eigenvectors v_k (azimuth 1 for the slow mode: the azimuth swings as 2 Re a), a = V^-1 x:
    a couple f drives the rates by M^-1 f, the slow amplitude by (V^-1)_slow . M^-1 f."""
    mass, gyro, stiffness = _compass(p).linearized()
    inverse = np.linalg.inv(mass)
    state = np.block([[np.zeros((2, 2)), np.eye(2)], [-inverse @ stiffness, -inverse @ gyro]])
    values, vectors = np.linalg.eig(state)
    slow, _ = _pendulous_modes(p)
    k = int(np.argmin(np.abs(values - slow)))
    row = np.linalg.inv(vectors)[k] * vectors[0, k]
    return np.array([row[2:] @ inverse[:, i] for i in (0, 1)])


def _slow_responses(p: PendulousParams) -> tuple[float, float]:
    """(S_phi, S_theta) (1/(N m s)): the change of the slow swing's complex amplitude,
    relative to phi0 = 1 rad, per unit couple-impulse on the azimuth's and on the tilt's
    hinge, 2 |l_i| (:func:`_slow_drive`; the amplitude is 2 |a|)."""
    azimuth, tilt = (float(2 * abs(drive)) for drive in _slow_drive(p))
    return azimuth, tilt


def _slow_sensitivity(p: PendulousParams) -> float:
    """S (1/(N m s)): the largest change of the slow swing's complex amplitude, relative to
    phi0 = 1 rad, per unit couple-impulse on either hinge (:func:`_slow_responses`). In the
    book's limit about 1/H on either hinge (1.6 and 5.8 at the defaults, 1/H = 1.7),
    1/(M_phi w) on the azimuth where the Earth rate's own stiffness holds the swing."""
    return max(_slow_responses(p))


#: MuJoCo's rest sits off the reduced equations' by RESTING_ULPS eps m g l/(H Omega cos
#: lambda) in azimuth (:func:`_rest_roundoff`): the constant measured where that offset
#: dominates
RESTING_ULPS = 8.0


def _rest_roundoff(p: PendulousParams) -> float:
    """Absolute (rad): how far MuJoCo's rest lies off the meridian the reduced equations
    give, RESTING_ULPS eps m g l/(H Omega cos(lambda)): a couple of a few ulps of the
    pendulum's m g l, against the directive couple H Omega cos(lambda) phi that holds the
    axis on the meridian (the horizontal Earth rate's). It was eps m g l/(H Omega), which
    at seed 22, index 3 (latitude -69.6 deg, m g l/(H Omega) = 10.7, the pivot on the
    Earth's axis) the centre's 1.67e-13 and 9.8e-14 rad at h and h/2 exceeded (5 x 1.9e-14);
    they are 3.1 and 1.8 of RESTING_ULPS eps m g l/(H Omega cos(lambda)).
    MuJoCo's alone: an exact solve of the reduced equations (solve_ivp, rtol 1e-13)
    fitted as the run is reads 5e-18 to 6e-16 rad where MuJoCo's run (the station R out)
    read 1e-14 to 6e-14 (latitude 84.8 deg at phi0 = 0.01 and 0.001 rad, earth_rate_scale
    700). The offset over eps m g l/(H Omega), the station R out, measured 1.1 to 12.5
    over nine points (latitudes 45 to 85 deg, Earth-rate scales 700 and 2750, m l 0.1 to
    1 kg m, spin 1 to 200 rad/s), median 7; the same with the Earth's inertia at 1e20
    kg m^2 (1.2e-14 against 1.0e-14 rad at 84.8 deg): not the Earth's recoil. Not derived
    further."""
    spin_momentum = p.rotor_axial_inertia * p.spin
    directive = spin_momentum * _earth_rate(p) * math.cos(p.latitude)
    return RESTING_ULPS * EPS * p.pendulous_moment * p.g / directive


def _azimuth_rest_roundoff(p: PendulousParams) -> float:
    """Absolute (rad): a bound on how far the rotor's couple moves MuJoCo's rest azimuth,
    eps C w3^2/(H Omega cos(lambda)) = eps w3/(Omega cos(lambda)): the eps C w3^2 of
    round-off that w x (I w) leaves on the case (:func:`_rotor_couple_roundoff`), held
    steady about the vertical, against the directive stiffness H Omega cos(lambda) that
    holds the axis on the meridian (the tilt's twin: :func:`_tilt_rest_roundoff`).
    Measured, a fixed offset (the same at h/2): at seed 1012, index 1, phi0 = 1e-3 rad
    (B/C = 137, w3 = 577 rad/s, the settled azimuth -1.19e-12 rad against a tolerance of
    3.96e-13 before this term) -1.19e-12, -5.95e-13, -2.82e-13 rad at w3, w3/2, w3/4 with
    H held, in proportion to w3: 0.087 of this. Not derived further (its share of the
    couple's round-off that stays steady)."""
    return EPS * p.spin / (_earth_rate(p) * math.cos(p.latitude))


def _tilt_rest_roundoff(p: PendulousParams) -> float:
    """Absolute (rad): a bound on how far MuJoCo's rest tilt lies off the reduced
    equations', eps C w3^2/(m g l): the rotor's couple w x (I w) leaves eps C w3^2 of
    round-off on the case (:func:`_rotor_couple_roundoff`), which held steady along the
    tilt's axis moves the rest by that over the pendulum's stiffness m g l. Measured with
    the pivot on the Earth's axis, a fixed offset (the same at phi0 = 1e-4, 3e-4, 1e-3 rad
    and at h/2, 2h): at the defaults, H = 0.6 kg m^2/s held, w3 = 30, 60, 120, 240 rad/s:
    0.14, 0.22, 0.22, 0.22 of this (5.7e-16 to 7.1e-15 rad, over the fit's 5 eps floor at
    60 rad/s and above); 0.017 at latitude 11.5 deg, 2e-4 at seed 2, index 3. Not
    derived further (its share of the couple's round-off that stays steady)."""
    spin_momentum = p.rotor_axial_inertia * p.spin
    return EPS * spin_momentum * p.spin / (p.pendulous_moment * p.g)


def _rotor_couple_walk(p: PendulousParams, dt: float) -> float:
    """Absolute (rad of azimuth): what the fit's centre reads of the random walk that the
    rotor couple's round-off drives in the slow swing, S eps J w3^2 sqrt(10)/(6 w sqrt(N))
    (J :func:`_rotor_couple_moment`, C + m_r d^2, C where the rotor is at the tree's centre).

    MuJoCo's w x (I w) on the rotor leaves eps C w3^2 of round-off on the hinges
    (:func:`_rotor_couple_roundoff`), and the Earth turns by Omega h/2 between RK4's stages
    (0.06 rad at the point below), which draws its bits anew: mujoco.mj_forward at the
    rest over 2000 Earth angles scatters by 0.31 to 0.46 eps C w3^2 on each hinge (azimuth
    and tilt; means within 1.5 eps N m) at random_points(pendulous_gyrocompass, 4,
    seed=2052)[1] with w3 x 0.5 to x 4 at a fixed H, at the defaults and at seed 1012,
    index 1 (C w3^2 = 12 to 740 N m). A step adds h times RK4's weighted sum of four such
    couples, at most eps C w3^2 h RK4_STAGE_WEIGHT, which moves the swing's complex
    amplitude by S times it (S :func:`_slow_sensitivity`, per unit impulse): over the
    run's N steps a walk of S eps C w3^2 h RK4_STAGE_WEIGHT sqrt(N), which the fit's
    constant reads over the run's length N h as that over w N h, as it reads the
    positions' walk (:func:`_centre_tolerance`). An estimate, not a bound: a statistic of
    many steps.

    Where the Earth rate's own stiffness holds the swing, S is about 1/(M_phi w), far over
    the book's 1/H: at seed 2052, index 1 (B/C = 22, m g l = 1.2e-4 N m against H Omega =
    3.7 N m, the azimuth's stiffness 6.9e-6 N m/rad, S = 129 against 1/H = 0.375, 552 216
    steps) this is 1.05e-12 rad, and the settled azimuth read +8.13e-13, +1.10e-12,
    +1.68e-13, +2.05e-13, +1.60e-13, -2.36e-13, +1.22e-12 rad at h with the start's tilt 0,
    1, 2, 3, 5, -1, -2 ulps off, +1.72e-13 at 2h, -2.45e-13 at h/2 (0.15 to 1.16 of this;
    the period's errors, -5.5e-9 to +1.09e-8, flip sign with the start as they do): random
    with the start and the step, not RK4's h^4, against a tolerance of 7.26e-15 without
    this term. At accepted_points(pendulous_gyrocompass, 300, seed=7)[80] and [74] (B/C =
    79 and 1630, m g l = 8e-4 and 9e-5 N m) 0.69 and 0.58 of this (5.07e-14 against
    3.61e-14, 4.73e-13 against 4.57e-13 without it); 0.28 to 1.4 at nine more accepted
    points there with large B/C and small m g l where it is not the tolerance.

    C is J there (:func:`_rotor_couple_moment`, the rotor's moment about its tree's centre
    of mass): the scatter is eps J w3^2's. At accepted_points(damped_gyrocompass, 4,
    seed=7)[2] (m l = 9.9 kg m on m = 19.9 kg, C = 1.08e-3 kg m^2: J = 159 C) the azimuth's
    couple over 512 Earth angles scatters by 1.46e-14, 5.84e-14, 2.02e-13 N m at w3/2, w3,
    2 w3 with H held (x4 a doubling: J w3^2, J there m_r d^2; C w3^2 doubles), 0.26, 0.26,
    0.23 eps J w3^2 (41 eps C w3^2 at w3); at seed 9, index 0 (J = 156 C) 0.054, 0.060
    eps J w3^2 at w3, 2 w3 (x4.4); at 19 more of the pendulous and damped labs'
    accepted_points(4, seed=7, 8, 9) (J/C 1 to 1.34) 0.22 to 0.62 eps J w3^2 (at three
    where m g l is 7 to 600 C w3^2, up to 18 on the tilt: the weight's round-off, the
    positions' walk's). With J the damped tolerances at the two points rise 1.4x to 2.4x
    (the period's margin 13 -> 23 at seed 7, index 2); at the defaults (J = 1.04 C) the
    walk is a small term: the pendulous lab's period and decay tolerances +0.09 %."""
    slow, _ = _pendulous_modes(p)
    couple = EPS * _rotor_couple_moment(p) * p.spin**2
    walk = _slow_sensitivity(p) * couple * RK4_STAGE_WEIGHT
    return walk / (slow.imag * math.sqrt(default_steps(p, dt)))


def _rotor_couple_on_centre(p: PendulousParams, dt: float, component: int) -> float:
    """Absolute (rad): the rotor couple's round-off on the fit's centre (0 azimuth, 1 tilt).
    Its steady part moves the rest (:func:`_azimuth_rest_roundoff`,
    :func:`_tilt_rest_roundoff`: bounds that take all of it steady), its fluctuation walks
    the swing (:func:`_rotor_couple_walk`, x SAFETY, of the component's share |u| of the
    swing, u the slow mode's shape): one round-off of at most eps C w3^2 that splits
    between the two, so the larger of the two (the walk is under the rest's bound at the
    four labs' defaults: 2.9e-15 against 9.4e-14 rad in azimuth)."""
    _, vectors = _modes(p)
    shape = abs(vectors[component, 0] / vectors[0, 0])
    steady = _azimuth_rest_roundoff(p) if component == 0 else _tilt_rest_roundoff(p)
    return max(steady, SAFETY * shape * _rotor_couple_walk(p, dt))


#: the share of one rounding of the weight's couple, eps m g l, that MuJoCo's rest tilt
#: keeps steady (:func:`_tilt_weight_roundoff`): the largest measured, 0.21, rounded up
TILT_RESTING_ULPS = 0.25


@closed_form_cache(maxsize=256)
def _tilt_stiffness(p: PendulousParams) -> float:
    """K_tt (N m/rad), the tilt's own stiffness at the rest: -d^2 U0/d theta^2 of the
    exact linearization (:meth:`analytic.gyrocompass.PendulousCompass.linearized`), about
    m g l cos(theta_e) plus the Earth rate's terms."""
    _, _, stiffness = _compass(p).linearized()
    return float(stiffness[1, 1])


def _tilt_weight_roundoff(p: PendulousParams) -> float:
    """Absolute (rad): how far the round-off of the weight's couple moves MuJoCo's rest
    tilt, TILT_RESTING_ULPS eps m g l/K_tt (K_tt :func:`_tilt_stiffness`). The case's
    centre sits l below the pivot, on the Earth's axis at the model's origin, and its
    weight m g is the sum of the model's gravity along that axis and the local vertical's
    horizontal part (:func:`_local_vertical_force`), both turned with the Earth: their
    components of size m g, at lever arms of size l, cancel to the couple m g l
    sin(theta) that holds the tilt, leaving about eps m g l of round-off along the tilt's
    axis, different at each angle of the Earth, whose steady part the stiffness K_tt turns
    into a rest offset: eps rad where K_tt is m g l, whatever the rest tilt, the
    amplitude or the step.
    Measured (the compass started at its exact rest, the mean tilt over 20 000 steps, where
    the rotor couple's :func:`_tilt_rest_roundoff` is far under eps): -0.11, -0.21, -0.14,
    -0.14, +0.07, -0.20, -0.21 eps at random_points(pendulous_gyrocompass, 4,
    seed=1110)[2] and with its l x10, m l x4, g x4, latitude 0.5 and -1.0 rad, spin x10
    (rest tilts 1.4e-5 to 5.4e-4 rad), -0.19, -0.09, -0.06 eps at random_points of 4 at
    seeds 2074 (damped_gyrocompass, index 0), 2007 (index 2) and 2015 (index 3);
    mujoco.mj_forward's own offset at that rest over the Earth's angle: mean -0.11 eps,
    spread 0.42 eps. The lab's run at seed 1110 (the swing's 1.1e-4 rad of
    azimuth stirring the roundings) read -0.033 eps (-7.22e-18, -7.55e-18, -6.50e-18 rad
    at h, h/2, h/4; -6.6e-18 to -7.8e-18 with the Earth started turned by 0.1 to 2 rad or
    the tilt 1 to 3 ulps off), where an exact solve of the reduced equations (DOP853, rtol
    1e-13, in the state about the rest) fitted as the run is reads 9.6e-21: MuJoCo's
    round-off, not a term of the prediction or the fit."""
    return TILT_RESTING_ULPS * EPS * p.pendulous_moment * p.g / _tilt_stiffness(p)


def _centre_tolerance(p: PendulousParams, dt: float, component: int) -> float:
    """Absolute (rad), the centre of the swing's fit (0 azimuth, 1 tilt): the rest is a
    fixed point of the ODE and of every RK4 step, so what is left is the fit's bias from
    the terms its model leaves out (:func:`_fit_bias`), x SAFETY, its resolution against
    the positions' roundoff, phi0 |u| eps R/(l phi0) (:func:`_fit_noise`, u the mode's
    shape), and for the azimuth MuJoCo's own rest offset (:func:`_rest_roundoff`),
    x SAFETY, and the rotor couple's (:func:`_rotor_couple_on_centre`: its rest offset,
    :func:`_azimuth_rest_roundoff`, a bound, or where larger the walk it drives in the
    swing, :func:`_rotor_couple_walk`, x SAFETY); for the tilt the rotor couple's (the
    same, :func:`_tilt_rest_roundoff` its rest's bound) and the weight couple's
    (:func:`_tilt_weight_roundoff`), x SAFETY: the fit's noise term scales with the
    tilt's share of the swing, |u| (2.7e-6 at seed 1110, index 2), the rest's round-off
    does not (7.2e-18 rad against 2.07e-18 there before this term). Plus the
    positions' round-off walk (:func:`_swing_roundoff_walk`, relative w, x SAFETY): it
    turns the axis by A = w phi0 omega T over the run of length T, a drift of the swing's
    complex amplitude, which leaks into the fit's constant as into
    its phase, A/(omega T) = phi0 w (|u| phi0 w for the tilt): over 8.7 slow periods at
    R = 40 km (spin 11.8 rad/s, phi0 = 0.037 rad) MuJoCo's trajectory walked 4.8e-9 rad
    off an exact solve of the reduced equations and the centre erred by 8.46e-11 rad,
    phi0 w = 8.5e-11 (the exact solve's centre 1.2e-14). Undamped as damped: the mean
    azimuth of the undamped swing is the rest's (the mirror with time reversal), so the
    fit's bias is the only model term."""
    _, vectors = _modes(p)
    shape = abs(vectors[component, 0] / vectors[0, 0])
    bias = _fit_bias(p, dt)[2 + component]
    rest = (
        SAFETY * _rest_roundoff(p) + _rotor_couple_on_centre(p, dt, 0)
        if component == 0
        else _rotor_couple_on_centre(p, dt, 1) + SAFETY * _tilt_weight_roundoff(p)
    )
    walk = SAFETY * p.amplitude * shape * _pendulous_walk(p, dt)
    # damped without the fit's d term the prediction carries the second-order mean shift
    # (:func:`_settled_shift`); its series' next term, the shift x phi0^2, x SAFETY
    beyond = abs(_settled_shift(p)[component]) * p.amplitude**2 if p.tilt_damping > 0 else 0.0
    return SAFETY * (abs(bias) + beyond) + p.amplitude * shape * _fit_noise(p) + rest + walk


def _settled_tolerance(p: PendulousParams, dt: float) -> float:
    return _centre_tolerance(p, dt, 0)


def _settled_tilt_tolerance(p: PendulousParams, dt: float) -> float:
    """Absolute (rad). Undamped: the prediction carries the swing's second-order mean shift;
    what is left is the series' next term, :func:`_fourth_order`, x SAFETY, the fit's
    roundoff floor over the swing and the rotor couple's round-off (:func:`_rotor_couple_on_centre`:
    the rest's offset, :func:`_tilt_rest_roundoff`, a bound, or where larger the walk it
    drives in the swing). Damped: :func:`_centre_tolerance`."""
    if p.tilt_damping > 0:
        return _centre_tolerance(p, dt, 1)
    return (
        SAFETY * _fourth_order(p) + p.amplitude * _fit_noise(p) + _rotor_couple_on_centre(p, dt, 1)
    )


PENDULOUS_QUANTITIES = (
    Quantity(
        "period",
        "s",
        "period of the slow north-seeking swing (damped, if damped)",
        "relative",
        lambda p, dt: _pendulous_tolerance_slow(p, dt),
        f"{BOUND} undamped, the error is round-off, held by two estimates x 5: the "
        "positions' $\\epsilon/\\varphi_0$ (the pivot on the Earth's axis; 1.65 of it "
        "measured) and the rotor's couple "
        "$\\omega \\times I \\omega$, whose terms of size $C \\omega_3^2$ cancel, leaving "
        "$\\epsilon C \\omega_3^2$, whose share in phase with the swing over the run is "
        "its first harmonic over the Earth's angle (a fixed vector in space, at most "
        "$0.6\\, \\epsilon C \\omega_3^2$ a hinge measured), a drive at the Earth rate "
        "$\\Omega$ that shifts the slow rate $s$ by "
        "$0.6 (S_\\varphi + S_\\theta)/2\\, \\epsilon C \\omega_3^2 D/\\varphi_0$ "
        "($S_i$ the swing's response to a couple on hinge $i$; D the share of a drive at "
        "$\\Omega$ that the fit reads over the run's length T, 1 within 1/T of the swing's "
        "rate, about $12/((\\omega - \\Omega) T)^2$ off it), and whose scatter from "
        "stage to stage walks it: 5 x the two over $|s|$ (the error near the poles and "
        "where the Earth rate holds the swing, 0.06 to 0.3 of it there); plus 5 x "
        "the positions' random walk "
        "$\\epsilon\\, m g l/(H \\omega \\varphi_0 \\sqrt{N})$ over the run's N steps (the "
        "error where the weight's couple dwarfs the swing's); plus RK4 phase error "
        "$5 (\\omega h)^4/120$ at the slow frequency; the prediction is the "
        "exact periodic orbit's period (harmonic balance), and the undamped run starts on "
        "that orbit (on the linear mode, the orbit's second-order tilt is a nutation whose "
        "square moves the swing's rate: 2.87e-9 at $\\varphi_0 = 0.1$ at a seeded point); "
        "5 x the fit's least-squares response to what its model leaves out (the orbit's "
        "4th to 6th harmonics; damped, the start's nutation at a rate the swing shifts and "
        "the swing's "
        "nonlinear drift of its complex rate, $\\kappa \\varphi_0^2$, normal form); damped, "
        "plus FLOOR",
    ),
    Quantity(
        "period_over_book",
        "1",
        "$T / 2 \\pi \\sqrt{H/(m g l \\Omega \\cos\\lambda)}$",
        "relative",
        lambda p, dt: _pendulous_tolerance_slow(p, dt),
        "informational: the measured period over the book's gyroscopic-limit period (7.14), "
        "whose gap from 1 is the Earth-rate and slow-inertia corrections the book leaves out "
        "($-\\epsilon_a/2 + \\epsilon_p/2$); its error against the exact ratio is the "
        "period's relative error itself (one measured period over one closed form), which "
        "the period grades; the tolerance shown is the period's",
        graded=False,
        presented=lambda p, period: period / _book_period(p),
    ),
    Quantity(
        "nutation_period",
        "s",
        "period of the fast (nutation) mode, second case",
        "relative",
        lambda p, dt: _pendulous_tolerance_fast(p, dt),
        "RK4 phase error $5 (\\omega h)^4/120$ at the nutation frequency",
    ),
    Quantity(
        "decay_rate",
        "1/s",
        "$\\sigma$ of the slow mode, amplitude $\\sim e^{-\\sigma t}$",
        "absolute",
        lambda p, dt: _decay_tolerance(p, dt),
        f"{BOUND} damped, the round-off terms are worst cases, the positions' walk (the "
        "period's, of |s|) and the rotor couple's shift of the complex rate (the period's "
        "term, of |s|, its drive at the Earth rate read over a decaying swing: up to 4 "
        "times a steady one's; 0.69 of it at a seeded point where the former "
        "$(S_\\varphi/2)\\, \\epsilon C \\omega_3^2/\\varphi_0$ was 3.1 times under the "
        "error): x 5 they are 2250 times the error at a seeded point whose swing barely "
        "feels them, 71 and 16 times it at two others: "
        "|s| times the period's relative tolerance (the eigenvalue $s = -\\sigma + i \\omega$ "
        "moves as a whole, and the rotor couple's round-off near the poles moves $\\sigma$ as "
        "it moves $\\omega$), plus RK4's amplitude loss $(\\omega h)^6/144$ per step x SAFETY; "
        "undamped, $\\sigma = 0$ for the ODE: 5 x the fit's least-squares response to what "
        "its model leaves out (the orbit's 4th to 6th harmonics); damped: 5 x the fit's "
        "response to the swing's nonlinear drift "
        "($\\kappa \\varphi_0^2$), the start's nutation and the harmonics, RK4's "
        "$(\\omega h)^4/120$ of |s|, and 5 x those two round-off terms (the walk moves the "
        "swing's size as much as its phase)",
    ),
    Quantity(
        "settled_azimuth",
        "rad",
        "azimuth the axis settles on (the fit's centre)",
        "absolute",
        lambda p, dt: _settled_tolerance(p, dt),
        f"{BOUND} the rotor couple's rest offset below is a worst case, its share that stays "
        "steady not derived; "
        "fixed point exact under RK4 (undamped, the swing's mean azimuth is the rest's): "
        "5 x the fit's least-squares response to what its model leaves out (the orbit's 4th "
        "to 6th harmonics; damped, the start's nutation at a rate the swing shifts and the "
        "$\\kappa \\varphi_0^2$ drift), plus $5 \\epsilon$ rad of the positions (the pivot "
        "on the Earth's axis; "
        "3 to 5 $\\epsilon$ measured), plus MuJoCo's own rest offset "
        "$5 \\cdot 8 \\epsilon\\, m g l/(H \\Omega \\cos\\lambda)$ against the "
        "directive couple (measured up to 3.1 of "
        "$8 \\epsilon\\, m g l/(H \\Omega \\cos\\lambda)$), plus the rotor's couple's "
        "round-off $\\epsilon C \\omega_3^2$ held about the vertical against it, at most "
        "$\\epsilon \\omega_3/(\\Omega \\cos\\lambda)$ (0.087 of it measured at a seeded "
        "point, in proportion to $\\omega_3$), or where larger 5 x the random walk that "
        "round-off drives in the swing, as the fit's centre reads it, "
        "$S \\epsilon C \\omega_3^2 \\sqrt{10}/(6 \\omega \\sqrt{N})$ over the run's "
        "N steps (S the swing's response to a couple impulse, about $1/H$ in the book's "
        "limit, $1/(M_\\varphi \\omega)$ where the Earth rate's stiffness holds it; 0.15 to "
        "1.16 of it measured at a seeded point where it is the error)",
    ),
    Quantity(
        "settled_tilt",
        "rad",
        "tilt the axis settles on (the fit's centre); undamped, the swing's mean: the rest "
        "plus its second-order shift",
        "absolute",
        lambda p, dt: _settled_tilt_tolerance(p, dt),
        f"{BOUND} undamped: the prediction adds the mean's second-order shift "
        "$\\delta\\theta$; the "
        "next term $|\\delta\\theta| \\varphi_0^2$ x SAFETY, the fit's roundoff floor "
        "$5 \\epsilon$ rad and the rest's offset by the rotor's couple, at most "
        "$\\epsilon C \\omega_3^2/(m g l)$ (a worst case: measured 0.22 of it at the "
        "defaults, 2e-4 of it at a seeded point with $\\omega_3 = 649$ rad/s); damped: as the "
        "settled azimuth, with the tilt's share",
    ),
    Quantity(
        "spin_momentum_drift",
        "1",
        "$\\max |H - H_0| / H_0$ from the rotor's gyro sensor",
        "absolute",
        lambda p, dt: roundoff_over_run(p, dt, _spin_roundoff_magnitude(p, dt)),
        f"{BOUND} H is exact for the ODE, and RK4's nearby invariant swings with the slow "
        "axis by $(\\omega h)^4$ x its part of H (below 1e-18 at these steps, as measured on "
        "the horizontal gyrocompass): round-off, $4 \\epsilon N$ over the $N$ steps, each "
        "an angle error $\\epsilon R/l$ of the positions R from the origin (l: the pivot on "
        "the Earth's axis) moving H by $C \\Omega/H$ of it (measured 7e-15 to 3e-11 with "
        "the station R out, whatever the step, in proportion to R), "
        "or the rotor's couple $\\omega \\times I \\omega$ cancelling terms of size "
        "$C \\omega_3^2$, $\\epsilon\\, \\omega_3 h$ of H a step (19 ulps a step measured at "
        "$\\omega_3 h = 24.7$ rad)",
    ),
)
