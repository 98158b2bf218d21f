"""Hamilton's equations: the pendulum's phase portrait and Liouville's area (Housner & Hudson
9.16): the declaration of ``phase_portrait``; the family's shared helpers are in
``labs.lagrange.common``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import lagrange as theory
from analytic import pendulum as pendulum_theory
from labs.engine import measure
from labs.engine.errors import InputError
from labs.engine.overlays import Ghost, Trail
from labs.engine.system import COARSE_LADDER, Convergence, Quantity, System, param, register
from labs.engine.tolerance import (
    DEFAULT_ACCURACY,
    FLOOR,
    SAFETY,
    rk4_energy_drift,
    rk4_phase_error,
    run_duration,
    step_meeting,
)
from labs.lagrange.common import _cases, _leading
from labs.pendulum.common import edit_simple_pendulum

if TYPE_CHECKING:
    import mujoco

#: the portrait's energy levels, in units of the separatrix energy 2 m g L
PORTRAIT_LEVELS = (0.25, 0.5, 0.9, 1.0, 1.5, 2.0)


LIBRATION_LEVEL = 0.5


ROTATION_LEVEL = 1.5


#: the separatrix orbit is timed from the bottom to this angle (rad)
SEPARATRIX_ANGLE = 3.0


PATCH_POINTS = 64


#: the most the libration period's shortening by RK4's energy loss may be of its phase
#: error (both as estimated): they have opposite signs (the numerical swing is slower;
#: the energy it loses shortens the period) and the first grows with the run, so at
#: some step they cancel and the period's error says nothing of its tolerance. At 1/100
#: of the small-angle period they did at about 7 periods (measured: 974x, 196x, 200x,
#: 191x margins at 7.7, 6.5, 6.3, 6.3 periods; 21x-27x at 3), where the estimates put
#: the shortening at 1.3x the phase error (so the real shortening is about 0.8 of its
#: estimate); at half of it the error stays about 0.6 of the phase error
LIBRATION_DECAY_SHARE = 0.5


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
        description=(
            "radius of the circular patch in $(q, p/(m L^2 \\omega_0))$, $\\omega_0 = \\sqrt{g/L}$"
        ),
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
    return round(run_duration(p) / dt)


def _portrait_energy_tolerance(p: PortraitParams, dt: float, level: float) -> float:
    """In units of 2 m g L: RK4's small-oscillation energy loss N (w0 h)^6/72 of the
    orbit's own energy (level x 2 m g L), x10. The nonlinear orbits lose up to twice the
    small-oscillation rate (measured: 1x on librations, 2x on the fastest rotation): the
    safety factor covers that."""
    return SAFETY * level * rk4_energy_drift(_omega0(p), dt, _portrait_nstep(p, dt)) + FLOOR


def _period_and_log_slope(p: PortraitParams, energy: float) -> tuple[float, float]:
    """The orbit's period T at ``energy`` (s) and d ln T / dE (1/J), a central difference
    over 1e-6 of the energy."""
    period = theory.orbit_period(energy, p.mass, p.length, p.g)
    step = 1e-6 * energy
    slope = (
        math.log(theory.orbit_period(energy + step, p.mass, p.length, p.g))
        - math.log(theory.orbit_period(energy - step, p.mass, p.length, p.g))
    ) / (2 * step)
    return period, slope


def _portrait_period_tolerance(p: PortraitParams, dt: float, level: float) -> float:
    """RK4 phase error 5 (w h)^4/120 with w = 2 pi / T of the orbit, and the period's
    change with the energy RK4 loses over the run, |dlnT/dE| dE (a numerical slope)."""
    energy = _level_energy(p, level)
    period, slope = _period_and_log_slope(p, energy)
    lost = _portrait_energy_tolerance(p, dt, level) * theory.separatrix_energy(
        p.mass, p.length, p.g
    )
    return SAFETY * rk4_phase_error(2 * math.pi / period, dt) + abs(slope) * lost + FLOOR


def _libration_terms(p: PortraitParams, dt: float) -> tuple[float, float]:
    """The libration period's two estimated errors, relative, without safety factor:
    RK4's phase error (w h)^4/120 at w = 2 pi/T, and |dlnT/dE| times the energy RK4 loses
    by mid-run, level x N (w0 h)^6/144 of 2 m g L (the crossings' slope weighs the run
    evenly, so the mean loss, half the final)."""
    energy = _level_energy(p, LIBRATION_LEVEL)
    period, slope = _period_and_log_slope(p, energy)
    lost = energy * rk4_energy_drift(_omega0(p), dt, _portrait_nstep(p, dt)) / 2
    return rk4_phase_error(2 * math.pi / period, dt), abs(slope) * lost


def portrait_timestep(p: PortraitParams, accuracy: float) -> float:
    """The shorter of the step at which the patch area's estimated error, RK4's loss
    N (w0 h)^6/72 (the convergence quantity's), meets ``accuracy`` (bisection in log h,
    at most 1/20 of the small-angle period) and the step at which the libration's
    energy-loss shortening is LIBRATION_DECAY_SHARE of its phase error (their ratio
    grows as h: N h^6 over h^4). At the defaults the second binds, 1/103 of the
    small-angle period (1/100 before; the area alone would allow 1/79), at 10 periods
    1/344; at 2 periods the first, 1/73."""
    small = pendulum_theory.small_angle_period(p.length, p.g)
    area = step_meeting(
        lambda h: rk4_energy_drift(_omega0(p), h, _portrait_nstep(p, h)),
        accuracy,
        small * 1e-7,
        small / 20,
    )
    reference = small / 100
    phase, decay = _libration_terms(p, reference)
    return min(area, reference * LIBRATION_DECAY_SHARE * phase / decay)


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


#: the largest drift apart (rad of orbit phase) of neighbouring boundary points by the
#: run's end that the spectral area follows. The orbits' frequencies differ across the
#: patch and the patch shears into a spiral arm; near the separatrix (the period grows
#: without bound) its far edge sharpens faster than the 64 points resolve. Measured (area
#: error against its RK4 tolerance, 1.5e-6 to 5e-6): 0.08 rad (the defaults) to 0.29 rad
#: at 2e-7 to 6e-7, within it; 0.32 rad at 9.6e-6 (patch_energy 0.8, patch_radius 0.15,
#: 4 periods), 0.40 rad at 9.1e-6 and 0.45-0.53 rad at 9e-5 to 1.6e-3 outside it, 1.49 rad
#: (the all-maximum corner) at 4.2 (0.41 rad passed at patch_energy 0.5, far from the
#: separatrix). The shear is a closed form of the initial patch, so it is checked before
#: the run
PATCH_MAX_DRIFT = 0.25


def _patch_drift(p: PortraitParams) -> float:
    """max_k |w(E_k+1) - w(E_k)| x the run's length: how far apart (rad of orbit phase)
    neighbouring boundary points of the patch drift, w(E) = 2 pi / T(E) their orbits'
    frequencies (:func:`analytic.lagrange.orbit_period`)."""
    q, momentum = PortraitPendulum()._patch(p)
    inertia = p.mass * p.length**2
    energies = momentum**2 / (2 * inertia) + p.mass * p.g * p.length * (1 - np.cos(q))
    rates = np.array(
        [2 * math.pi / theory.orbit_period(e, p.mass, p.length, p.g) for e in energies]
    )
    return float(np.max(np.abs(np.diff(np.append(rates, rates[0])))) * _portrait_duration(p))


@register
class PortraitPendulum(System):
    name = "phase_portrait"
    title = "Hamilton's equations: the pendulum's phase portrait and Liouville's area"
    section = "9.16"
    tags = ("lagrange", "hamilton", "phase space", "conservative", "pendulum")
    #: check() refuses a patch sheared too far by the end of ``periods`` periods, and the
    #: area is resolved along the boundary only up to that shear: --duration is refused
    #: (at 10x the default the area ratio read 1.8e-3 off against 2.3e-10)
    length_parameter = "periods"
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
        "The pendulum in Hamilton's variables $q = \\theta$, $p = m L^2 \\dot\\theta$: "
        "$H = p^2/(2 m L^2) + m g L (1 - \\cos q)$, $\\dot q = \\partial H/\\partial p$, "
        "$\\dot p = -\\partial H/\\partial q$. Orbits are the contours $H = E$: librations "
        "below the separatrix $E = 2 m g L$, rotations above, and the separatrix "
        "$p = 2 m L^2 \\omega_0 \\cos(q/2)$ itself, on which the pendulum takes forever to "
        "reach the top ($\\sin(q/2) = \\tanh(\\omega_0 t)$). One rollout carries "
        f"the portrait's orbits ({', '.join(f'{v:g}' for v in PORTRAIT_LEVELS)} "
        f"x 2 m g L, each started at the bottom) and a circular patch of "
        f"{PATCH_POINTS} states around an orbit of the libration region; Liouville's "
        "theorem keeps the patch's area while the flow shears it (the period grows "
        "with the energy). The area is taken spectrally along the patch's boundary. "
        "RK4 is not symplectic: it shrinks areas as it loses energy, by about "
        "$N (\\omega h)^6/72$ over N steps, far below the tolerances at 100 steps a period. "
        "Reuses models/pendulum/simple.xml and analytic.pendulum.period."
    )
    quantities = (
        Quantity(
            "contour_deviation",
            "1",
            "$\\max |H(q, p) - H_0| / (2 m g L)$ over the portrait's orbits",
            "absolute",
            lambda p, dt: _portrait_energy_tolerance(p, dt, max(PORTRAIT_LEVELS)),
            "RK4 energy loss $N (\\omega_0 h)^6/72$ of the top orbit's energy, x SAFETY",
            presented=lambda p, joules: joules / theory.separatrix_energy(p.mass, p.length, p.g),
        ),
        Quantity(
            "libration_period",
            "s",
            "period at E = m g L (amplitude $\\pi/2$), $4 K(k^2)/\\omega_0$",
            "relative",
            lambda p, dt: _portrait_period_tolerance(p, dt, LIBRATION_LEVEL),
            "RK4 phase error $5 (\\omega h)^4/120$, plus $|d\\ln T/dE|$ times the energy lost",
        ),
        Quantity(
            "rotation_period",
            "s",
            "time for $q$ to advance $2 \\pi$ at $E = 3 m g L$, $2 K(1/k^2)/(k \\omega_0)$",
            "relative",
            lambda p, dt: _portrait_period_tolerance(p, dt, ROTATION_LEVEL),
            "RK4 phase error $5 (\\omega h)^4/120$, plus $|d\\ln T/dE|$ times the energy lost",
        ),
        Quantity(
            "separatrix_time",
            "s",
            "time from the bottom to q = 3 rad on the separatrix, "
            "$\\operatorname{atanh}(\\sin(q/2))/\\omega_0$",
            "relative",
            lambda p, dt: _separatrix_tolerance(p, dt),
            "RK4 phase error at $2 \\omega_0$, x SAFETY, plus $dt/dE$ times the energy lost",
        ),
        Quantity(
            "patch_area_ratio",
            "1",
            "phase-space area of the patch at the end over its area at the start (Liouville: 1)",
            "relative",
            lambda p, dt: _portrait_energy_tolerance(p, dt, 1.0),
            "RK4 shrinks a patch by $|R(i \\omega_0 h)|^2$ = $1 - (\\omega_0 h)^6/72$ a step, N "
            "steps, x SAFETY",
        ),
    )
    #: RK4 loses (w h)^6/72 of the area a step, T/h steps: order 5 in h. (The
    #: libration period at pi/2 mixes RK4's h^4 phase error with the h^5 period shift of
    #: its energy loss, which have opposite signs there: its ladder is not monotonic.)
    convergence = Convergence("patch_area_ratio", factors=COARSE_LADDER, expected_order=5.0)

    def check(self, p: PortraitParams) -> None:
        drift = _patch_drift(p)
        if drift > PATCH_MAX_DRIFT:
            raise InputError(
                f"the patch near the separatrix shears too fast for its {PATCH_POINTS} "
                f"boundary points: neighbours drift {drift:.3g} rad apart along their orbits "
                f"by the end (at most {PATCH_MAX_DRIFT} keeps its area measurable); lower "
                "patch_energy, patch_radius or periods"
            )

    def edit(self, spec: mujoco.MjSpec, p: PortraitParams) -> None:
        edit_simple_pendulum(spec, p.length, p.mass, p.g)

    #: the patch area's estimated error the default step meets (at most)
    accuracy = DEFAULT_ACCURACY

    def timestep(self, p: PortraitParams) -> float:
        return portrait_timestep(p, DEFAULT_ACCURACY)

    def timestep_for(self, p: PortraitParams, accuracy: float | None) -> float:
        return portrait_timestep(p, DEFAULT_ACCURACY if accuracy is None else accuracy)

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
