"""A thrown pair of masses joined by a spring: the centre of mass flies the parabola.

Housner & Hudson 6.1-6.4. Two point masses on a spring are thrown: the centre of mass
leaves at speed v0 and angle alpha while the pair turns about it at the rate w0, stretched
by s0 beyond the spring's natural length. The spring's forces are internal: they cancel
in pairs, so the centre of mass flies the projectile's parabola while the pair vibrates
and spins (6.1-6.2). The kinetic energy splits as KE_cm + KE_rel (6.3): what the two
masses' kinetic energy holds beyond the energy of their motion relative to the centre of
mass is (m1 + m2) |v_cm|^2/2 of the parabola's speed. The relative motion feels no
gravity: its energy and its moment of momentum about the centre of mass (6.4) are kept.

The centre of mass is MuJoCo's own (``subtreecom`` of the world, from its mass
distribution); each mass is a particle on three slide joints; the spring is a spatial
tendon. What the scheme keeps: the centre of mass obeys a closed linear equation,
r_cm'' = g, whose solution is a quadratic in t, which RK4 integrates exactly; only
round-off is left. The relative motion is nonlinear (a spinning spring), and RK4 loses
its energy and its moment of momentum step by step: their tolerances sum RK4's local
changes of each along the exact orbit (a wide swing passes the centrifugal barrier in a
few steps, where an oscillator's error model does not hold).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import closed_form_cache
from analytic import thrown_pair as theory
from labs.engine.errors import InputError
from labs.engine.overlays import Ghost, Plot, Trail
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import (
    BOUND,
    DEFAULT_ACCURACY,
    EPS,
    FLOOR,
    SAFETY,
    ULPS_PER_STEP,
    default_steps,
    rk4_timestep,
    roundoff,
)

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory

#: the height of the launch (m): the centre of mass starts 1 m above the ground
LAUNCH_HEIGHT = 1.0


@dataclass(frozen=True)
class ThrownPairParams:
    mass1: float = param(1.0, unit="kg", min=0.1, max=10.0, description="first mass $m_1$")
    mass2: float = param(2.0, unit="kg", min=0.1, max=10.0, description="second mass $m_2$")
    stiffness: float = param(
        200.0, unit="N/m", min=10.0, max=2000.0, description="spring stiffness k"
    )
    natural_length: float = param(
        0.5, unit="m", min=0.1, max=2.0, description="spring's natural length $l_0$"
    )
    speed: float = param(
        8.0, unit="m/s", min=1.0, max=30.0, description="centre of mass's launch speed $v_0$"
    )
    angle: float = param(
        1.0471975511965976,
        unit="rad",
        min=0.1,
        max=1.5,
        description="launch angle $\\alpha$ above the horizontal ($\\pi/3$ = 60 degrees)",
        state=True,
    )
    spin: float = param(
        6.0,
        unit="rad/s",
        min=0.0,
        max=20.0,
        description="the pair's initial rate of turning $\\omega_0$ about the centre of mass "
        "(about y: it tumbles in the plane of the throw)",
        state=True,
    )
    stretch: float = param(
        0.05,
        unit="m",
        min=0.0,
        max=0.3,
        description="initial stretch $s_0$ beyond the natural length (the vibration)",
        state=True,
    )
    g: float = param(9.81, unit="m/s^2", min=1.0, max=30.0, description="gravity g")


def _total_mass(p: ThrownPairParams) -> float:
    return p.mass1 + p.mass2


def _separation(p: ThrownPairParams) -> float:
    return p.natural_length + p.stretch


class RelativeMotion:
    """The relative motion's scales from the throw (closed forms, for the default step): the
    moment of momentum H, the steady turning radius r_e, the radial vibration's rate w_r
    about it and its amplitude a = |d0 - r_e|."""

    def __init__(self, p: ThrownPairParams) -> None:
        d0 = _separation(p)
        self.momentum = theory.spin_momentum(p.mass1, p.mass2, d0, p.spin)
        self.radius = theory.turning_radius(
            p.mass1, p.mass2, p.stiffness, p.natural_length, self.momentum
        )
        self.radial_rate = theory.radial_frequency(
            p.mass1, p.mass2, p.stiffness, self.radius, self.momentum
        )
        self.amplitude = abs(d0 - self.radius)


def _fastest_rate(p: ThrownPairParams) -> float:
    """The fastest rate in the relative motion (rad/s): the radial vibration's about r_e,
    w_r, or the turning's at the closest approach r_c, H/(mu r_c^2) (energy and H kept:
    analytic closest_approach), whichever is faster. A swing wider than r_e passes the
    centrifugal barrier fast: at the seeded point (903, 1) r_c = 0.021 m and the turning
    there 266 rad/s, against w_r = 38.9 rad/s."""
    motion = RelativeMotion(p)
    if motion.momentum == 0:
        return motion.radial_rate
    closest = theory.closest_approach(
        p.mass1, p.mass2, p.stiffness, p.natural_length, _separation(p), p.spin
    )
    turning = motion.momentum / (theory.reduced_mass(p.mass1, p.mass2) * closest**2)
    return max(motion.radial_rate, turning)


def _nstep(p: ThrownPairParams, dt: float) -> int:
    return default_steps(p, dt)


def _reach(p: ThrownPairParams) -> float:
    """The largest distance from the origin over the flight (m): range, apex, the pair."""
    t = theory.flight_time(p.speed, p.angle, p.g)
    apex = (p.speed * math.sin(p.angle)) ** 2 / (2 * p.g)
    return p.speed * math.cos(p.angle) * t + LAUNCH_HEIGHT + apex + 2 * _separation(p)


def _path_tolerance(p: ThrownPairParams, dt: float) -> float:
    """Round-off on the centre of mass's position: ULPS_PER_STEP ulps a step of the largest
    distance over the flight (RK4 is exact on the quadratic in t)."""
    return roundoff(_nstep(p, dt), _reach(p))


def _energy_scale(p: ThrownPairParams) -> float:
    return 0.5 * _total_mass(p) * p.speed**2


def _split_tolerance(p: ThrownPairParams, dt: float) -> float:
    """Round-off on the centre of mass's kinetic energy, relative to KE_cm at launch: the
    velocity's ulps, twice (a square), over the steps."""
    return 2 * roundoff(_nstep(p, dt), 1.0) + FLOOR


def _rk4_step(p: ThrownPairParams, y: np.ndarray, h: float) -> np.ndarray:
    """One classical RK4 step of h (s) of the relative motion from each column of y, (4, n)
    (the scheme MuJoCo's RK4 applies to the two masses: RK4 commutes with the linear map
    to the centre of mass and the separation, and gravity moves only the former)."""

    def f(state: np.ndarray) -> np.ndarray:
        return theory.relative_acceleration(p.mass1, p.mass2, p.stiffness, p.natural_length, state)

    k1 = f(y)
    k2 = f(y + 0.5 * h * k1)
    k3 = f(y + 0.5 * h * k2)
    k4 = f(y + h * k3)
    return y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def _invariants(p: ThrownPairParams, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """E_rel = mu |d'|^2/2 + k (|d| - l0)^2/2 (J) and H = mu (x z' - z x') (kg m^2/s) of
    each column of the relative state y (6.3-6.4)."""
    mu = theory.reduced_mass(p.mass1, p.mass2)
    x, z, vx, vz = y
    energy = (
        0.5 * mu * (vx * vx + vz * vz)
        + 0.5 * p.stiffness * (np.hypot(x, z) - p.natural_length) ** 2
    )
    return energy, mu * (x * vz - z * vx)


#: the steps whose RK4 changes are evaluated at once (the drift estimates' memory: about
#: 40 floats a step, 20 MB a chunk)
CHUNK = 1 << 16


@closed_form_cache(maxsize=16)
def _drift_estimates(p: ThrownPairParams, dt: float, nstep: int) -> tuple[float, float]:
    r"""RK4's drift of E_rel and of H over the run, relative to their values at the release:
    the largest |sum of the steps' local changes| (no SAFETY).

    E and H are invariants of the exact flow $\varphi_h$, so after n steps of RK4's map
    $\Psi_h$ the drift telescopes exactly into the steps' own changes,
    $E(y_n) - E(y_0) = \sum_{m<n} [E(\Psi_h(y_m)) - E(y_m)]$, each the local error
    $\Psi_h - \varphi_h$ seen by E (order $h^5$, peaking where the motion's fifth
    derivative does: the closest approach). Each is taken here from the exact orbit's
    state at $t_m = m h$ (analytic relative_orbit) instead of the simulated one, which
    leaves out the global error times the local error's gradient (second order), and with
    RK4's whole step, every order in h: at a step chosen on the radial vibration alone a
    brief pass at the centrifugal barrier takes one to five steps ($\omega h$ = 0.71 at
    266 rad/s), where the local errors' $h^5$ term alone (each step's change at h/32 and
    at h/64, scaled by $32^5$ and $64^5$: both 8.0e-5) reads 0.41 of the drift. On the
    linear vibration the sum is the textbook's: $-(\omega h)^6/72$ of the energy a step,
    a phase error that E does not see to order 5.
    """
    start = theory.relative_orbit(
        p.mass1,
        p.mass2,
        p.stiffness,
        p.natural_length,
        _separation(p),
        p.spin,
        dt * np.arange(nstep),
    )
    # the steps' changes in chunks (RK4's stages hold ten copies of the states), their
    # running sums carried over
    energy_sum = momentum_sum = energy_drift = momentum_drift = 0.0
    for first in range(0, nstep, CHUNK):
        y = start[:, first : first + CHUNK]
        energy, momentum = _invariants(p, y)
        energy_after, momentum_after = _invariants(p, _rk4_step(p, y, dt))
        energy_run = energy_sum + np.cumsum(energy_after - energy)
        momentum_run = momentum_sum + np.cumsum(momentum_after - momentum)
        energy_sum, momentum_sum = float(energy_run[-1]), float(momentum_run[-1])
        energy_drift = max(energy_drift, float(np.max(np.abs(energy_run))))
        momentum_drift = max(momentum_drift, float(np.max(np.abs(momentum_run))))
    e0, h0 = _invariants(p, start[:, :1])
    energy_drift /= float(e0[0])
    momentum_drift = momentum_drift / abs(float(h0[0])) if h0[0] else 0.0
    return energy_drift, momentum_drift


def _energy_tolerance(p: ThrownPairParams, dt: float) -> float:
    r"""RK4's drift of the relative energy over the run (:func:`_drift_estimates`: the
    steps' local energy errors along the exact orbit, summed), x SAFETY, plus the floor.

    Measured (the simulated drift against the estimate): 5.39e-8 against 5.39e-8 at the
    defaults; at the close pass (the seeded point whose swing of 1.12 r_e passes the
    centrifugal barrier at 0.021 m, turning at 266 rad/s) 2.44e-8 against 2.44e-8 at its
    default step and 1.97e-4 against 1.97e-4 at the step of the radial vibration alone
    (0.00269 s, where the linear vibration's estimate was 7.5x under); 2.71e-5 against
    2.71e-5 with m1 = 0.1 kg, m2 = 10 kg, k = 2000 N/m. Plus the round-off the flight's
    own coordinates carry into it (:func:`_coordinate_walk`, :func:`_energy_leverage`).
    """
    n = _nstep(p, dt)
    walk = _coordinate_walk(n) * _energy_leverage(p)
    return SAFETY * (_drift_estimates(p, dt, n)[0] + walk) + FLOOR


#: the share of eps sqrt(N) times the flight coordinates' leverage that E_rel's and H's
#: round-off reached (:func:`_coordinate_walk`): measured at 12 runs (the defaults and
#: g = 1 at accuracy 1e-13, h and h/3; seed 777's point 4 of 12 at g = 30, 10, 3, 1e-13;
#: g = 1, v0 = 30 m/s, alpha 0.785, spin 0.05 rad/s at 1e-13 and at 1e-14, h and h/4,
#: spin 6 rad/s at 1e-14, h and h/3; N from 6.8e3 to 1.1e6, reach 10 to 1130 m), where
#: RK4's part is under a third of it: E 0.034 to 0.21, H 0.052 to 0.20; 0.25 covers them
COORDINATE_WALK_SHARE = 0.25


def _coordinate_walk(nstep: int) -> float:
    """COORDINATE_WALK_SHARE eps sqrt(N) over the flight's N steps: the round-off of E_rel
    and H per unit of their leverage (:func:`_energy_leverage`, :func:`_momentum_leverage`).

    The relative motion is read from the masses' world coordinates, which the flight
    carries up to its reach R (range, apex) and speeds up to V = v0 + v_max: each step's
    final add rounds a position by up to half an ulp of R and a velocity of V, which the
    separation d = r2 - r1 and the relative velocity inherit in full, however small they
    are. A random walk, not a bias: the pair's two masses are rounded independently (their
    increments differ by h times the relative velocity, thousands of ulps a step), and a
    kick to the oscillator's state changes E by k s delta d, s oscillating in sign. At a
    fixed flight the measured error grew as N^0.1 to N^0.75 between h and h/4 (0.034 to
    0.2 of eps sqrt(N) times the leverage) and fell as a share of eps N (5e-5 to 3.4e-3):
    sqrt(N) bounds it. Before, the energy's tolerance had no round-off and H's counted the
    relative motion's own size only: at g = 1, v0 = 30 m/s, alpha 0.785, spin 0.05 rad/s
    (reach 1130 m) H failed at accuracy 1e-12 to 1e-14 (5.1e-10 to 2.0e-9 against 1.5e-10
    to 2.6e-10) and E at 1e-13 and 1e-14 (2.5e-10 to 7.1e-10 against 1.0e-10 to 1.6e-10)."""
    return COORDINATE_WALK_SHARE * EPS * math.sqrt(nstep)


def _energy_leverage(p: ThrownPairParams) -> float:
    """How much larger E_rel's round-off can be than E_rel, per unit of eps (6.3-6.4):
    R/s_max + V/v_max, R the flight's reach (:func:`_reach`), V = v0 + v_max the fastest a
    mass moves, s_max = sqrt(2 E/k) and v_max = sqrt(2 E/mu) the stretch and relative speed
    E can hold: a position's error delta d moves E by k s delta d <= 2 E delta d/s_max, a
    velocity's delta v by mu v delta v <= 2 E delta v/v_max (the factor 2 is in
    COORDINATE_WALK_SHARE's measure)."""
    mu = theory.reduced_mass(p.mass1, p.mass2)
    energy = _relative_energy(p)
    stretch, speed = math.sqrt(2 * energy / p.stiffness), math.sqrt(2 * energy / mu)
    return _reach(p) / stretch + (p.speed + speed) / speed


def _relative_energy(p: ThrownPairParams) -> float:
    """E_rel at the release (J), kept by the relative motion (6.4)."""
    return theory.relative_energy(
        p.mass1, p.mass2, p.stiffness, p.natural_length, _separation(p), p.spin
    )


def _momentum_tolerance(p: ThrownPairParams, dt: float) -> float:
    r"""RK4's drift of H over the run (:func:`_drift_estimates`: the steps' local changes
    of H along the exact orbit, summed, and H's round-off, :func:`_momentum_leverage`),
    x SAFETY, plus the floor.

    On a turning at the rate $\nu$ RK4 shrinks the radius by $(\nu h)^6/144$ a step, so H
    by $(\nu h)^6/72$; the pair's motion is three such circles (the turning and the
    vibration's two sidebands) until the swing is wide, where the pass at the barrier
    takes over. Measured: 3.31e-9 against 3.31e-9 at the defaults; 5.0e-9 against 5.0e-9
    at the close pass (6.90e-5 against 6.91e-5 at the radial vibration's step); 1.22e-7
    against 1.22e-7 with m1 = 0.1 kg, m2 = 10 kg, k = 2000 N/m.
    """
    if p.spin == 0:
        return FLOOR
    n = _nstep(p, dt)
    # H's round-off: ULPS_PER_STEP ulps a step of its largest terms, a random walk, and
    # the flight's coordinates' (:func:`_coordinate_walk`)
    walk = ULPS_PER_STEP * EPS * math.sqrt(n) * _momentum_leverage(p)
    walk += _coordinate_walk(n) * _flight_momentum_leverage(p)
    return SAFETY * (_drift_estimates(p, dt, n)[1] + walk) + FLOOR


def _flight_momentum_leverage(p: ThrownPairParams) -> float:
    """How much larger H's round-off from the flight's coordinates can be than H, per unit
    of eps: mu (R v_max + d_max V)/|H|, the separation's error (up to an ulp of the reach
    R) times the relative speed v_max, and the relative velocity's (an ulp of V = v0 +
    v_max) times the largest separation d_max (:func:`_momentum_leverage`)."""
    mu = theory.reduced_mass(p.mass1, p.mass2)
    energy = _relative_energy(p)
    speed = math.sqrt(2 * energy / mu)
    reach = p.natural_length + math.sqrt(2 * energy / p.stiffness)
    momentum = theory.spin_momentum(p.mass1, p.mass2, _separation(p), p.spin)
    return mu * (_reach(p) * speed + reach * (p.speed + speed)) / abs(momentum)


def _momentum_leverage(p: ThrownPairParams) -> float:
    """How much larger H's terms x z' and z x' can be than H: mu d_max v_max/|H|, with
    d_max = l0 + sqrt(2 E/k) (the spring holds at most E) and v_max = sqrt(2 E/mu) (the
    motion holds at most E) (6.3-6.4). A slow spin (H small against the swing's own
    momentum) reads H's round-off with it, which adds up as a random walk, ulps x sqrt(N):
    8.9e-9 of H over 2.0 M steps at spin 0.001 rad/s, stretch 0.3 m, l0 = 0.1 m (leverage
    1.3e4), against 1.6e-8 of the walk; 3.1e-11 at spin 0.05 rad/s (leverage 260, 4.1e4
    steps) against 2.3e-10 of it and 3.1e-11 of RK4's. Not always a walk: 3.45e-12 at a
    seeded point (seed 777, index 4 of 12) over 99 k steps at accuracy 1e-13, 5.7x the
    walk (0.018 of the worst case, ulps x N), which FLOOR holds."""
    mu = theory.reduced_mass(p.mass1, p.mass2)
    energy = _relative_energy(p)
    reach = p.natural_length + math.sqrt(2 * energy / p.stiffness)
    momentum = theory.spin_momentum(p.mass1, p.mass2, _separation(p), p.spin)
    return mu * reach * math.sqrt(2 * energy / mu) / momentum


def _path_gap(p: ThrownPairParams, curve: tuple[np.ndarray, np.ndarray]) -> float:
    """The largest distance (m) of the measured centre of mass from the parabola."""
    t, measured = curve
    start = np.array([0.0, 0.0, LAUNCH_HEIGHT])
    exact = theory.centre_of_mass(start, p.speed, p.angle, p.g, t)
    return float(np.max(np.linalg.norm(measured - exact, axis=1)))


def _split_gap(p: ThrownPairParams, curve: tuple[np.ndarray, np.ndarray]) -> float:
    """The largest |KE - KE_rel - KE_cm(parabola)| over KE_cm at launch."""
    t, remainder = curve
    exact = theory.centre_of_mass_energy(p.mass1, p.mass2, p.speed, p.angle, p.g, t)
    return float(np.max(np.abs(remainder - exact)) / _energy_scale(p))


@register
class ThrownPair(System):
    name = "thrown_pair"
    title = "A thrown pair on a spring: the centre of mass flies the parabola"
    section = "6.1-6.4"
    tags = ("system of particles", "centre of mass", "course", "conservative")
    #: the run is the flight, whose reach bounds the round-off of the path's tolerance (at
    #: 10x the flight the centre of mass path read 6.4e-11 against 3.7e-11)
    duration_fixed_by = (
        "the flight, from the launch to the return to the launch height (its tolerances "
        "bound the round-off by the flight's reach)"
    )
    model_file = "particle_systems/thrown_pair.xml"
    Params = ThrownPairParams
    named_elements = (
        "first",
        "second",
        "spring",
        "first_pos",
        "second_pos",
        "first_vel",
        "second_vel",
        "centre_of_mass",
        "centre_velocity",
        "separation",
    )
    notes = (
        "Two point masses on a spring are thrown: the centre of mass leaves at $v_0$, "
        "$\\alpha$ while the pair turns at $\\omega_0$ about it, stretched by $s_0$. The "
        "spring's forces cancel in pairs, so the centre of mass (MuJoCo's own, from its "
        "mass distribution) flies the parabola while the pair vibrates and spins; the "
        "kinetic energy beyond that of the motion relative to the centre of mass is "
        "$\\frac{1}{2}(m_1 + m_2) v_{cm}^2$ of the parabola (6.3); the relative motion "
        "feels no gravity and keeps its energy and its moment of momentum about the centre "
        "of mass (6.4). RK4 integrates the centre of mass's quadratic exactly: only "
        "round-off is left there. The run ends when the centre of mass is back at its "
        "launch height; nothing touches the ground."
    )
    quantities = (
        Quantity(
            "centre_of_mass_path",
            "m",
            "largest distance of the centre of mass from the parabola $r_0 + v_0 t - g t^2/2$",
            "absolute",
            _path_tolerance,
            f"{BOUND} round-off only: RK4 is exact on $r_{{cm}}'' = g$ (a quadratic in t); "
            "4 ulps a step of the largest distance over the flight",
            presented=_path_gap,
        ),
        Quantity(
            "kinetic_energy_split",
            "1",
            "largest $|KE - KE_{rel} - \\frac{1}{2} M |v_0 - g t|^2|$ over the launch "
            "$KE_{cm}$: König's split with the parabola's speed",
            "absolute",
            _split_tolerance,
            f"{BOUND} round-off only: the centre of mass's velocity is linear in t, exact "
            "under RK4; 4 ulps a step, twice (a square)",
            presented=_split_gap,
        ),
        Quantity(
            "relative_energy_drift",
            "1",
            "largest $|E_{rel}(t) - E_{rel}(0)|/E_{rel}(0)$, "
            "$E_{rel} = KE_{rel} + k (d - l_0)^2/2$: kept, gravity does not reach it",
            "absolute",
            _energy_tolerance,
            "RK4's local energy errors, summed over the run's steps along the exact orbit "
            "(E is kept by the flow, so the drift is the sum of the steps' own changes; "
            "each step is RK4's whole step, every order in h: a pass at the centrifugal "
            "barrier lasts a few steps), x5",
        ),
        Quantity(
            "spin_momentum_drift",
            "1",
            "largest $|H(t) - H(0)|/H(0)$ of the moment of momentum about the centre of mass",
            "absolute",
            _momentum_tolerance,
            "RK4's local changes of H, summed over the run's steps along the exact orbit "
            "(H is kept by the central force; on a turning of rate $\\nu$ RK4 shrinks the "
            "radius by $(\\nu h)^6/144$ a step, and a wide swing's pass at the barrier "
            "adds its own), plus H's round-off (ulps of its largest terms, a random walk "
            "over the steps), x5",
        ),
    )
    convergence = Convergence(
        "spin_momentum_drift", factors=(4.0, 2.0, 1.0, 0.5), expected_order=5.0
    )
    overlays = (
        Trail("first", name="first_path", role="bob", description="the first mass's path"),
        Trail(
            "second",
            name="second_path",
            role="bob_secondary",
            description="the second mass's path",
        ),
        Ghost(
            "parabola",
            role="marker",
            opacity=0.3,
            description="the centre of mass on the parabola r₀ + v₀ t − g t²/2 "
            "(both masses drawn there)",
        ),
    )
    view_plot = Plot("height", ("first", "second"), "the two masses' heights")

    def check(self, p: ThrownPairParams) -> None:
        vibration = theory.vibration_frequency(p.mass1, p.mass2, p.stiffness)
        if p.spin > 0.5 * vibration:
            raise InputError(
                f"spin = {p.spin:g} rad/s is above half the vibration's rate sqrt(k/mu) = "
                f"{vibration:.4g} rad/s: the spring would stretch far (by 1/3 of its length "
                f"at half); give spin <= {0.5 * vibration:.4g} rad/s or a stiffer spring"
            )
        if p.spin == 0 and p.stretch >= p.natural_length:
            raise InputError(
                f"spin = 0 and stretch = {p.stretch:g} m >= natural_length = "
                f"{p.natural_length:g} m: the spring's swing would reach zero length, where "
                "the two masses meet and its pull has no direction; give a stretch below "
                "the natural length or a spin above 0"
            )
        if p.spin == 0 and p.stretch == 0:
            raise InputError(
                "spin = 0 and stretch = 0: the pair has no motion relative to its centre "
                "of mass to measure; give a spin (rad/s) or a stretch (m) above 0"
            )

    def edit(self, spec: mujoco.MjSpec, p: ThrownPairParams) -> None:
        spec.option.gravity = [0.0, 0.0, -p.g]
        spec.body("first").mass = p.mass1
        spec.body("second").mass = p.mass2
        heaviest = max(p.mass1, p.mass2)
        for name, mass in (("first", p.mass1), ("second", p.mass2)):
            spec.geom(name).size = [0.1 * (mass / heaviest) ** (1 / 3), 0.0, 0.0]
        spring = spec.tendon("spring")
        spring.stiffness = [p.stiffness, 0.0, 0.0]  # linear term only
        spring.springlength = [p.natural_length, p.natural_length]

    #: the default step's target: RK4's relative frequency error (w h)^4/120 on the fastest
    #: rate (:func:`_fastest_rate`; H, the convergence quantity, drifts 3.3e-3 of it at the
    #: defaults)
    accuracy = DEFAULT_ACCURACY

    def timestep(self, p: ThrownPairParams) -> float:
        return rk4_timestep(_fastest_rate(p), DEFAULT_ACCURACY)

    def duration(self, p: ThrownPairParams) -> float:
        return theory.flight_time(p.speed, p.angle, p.g)

    def initial_states(self, data: mujoco.MjData, p: ThrownPairParams) -> Iterator[None]:
        total = _total_mass(p)
        d = _separation(p)
        # along x: the first mass ahead of the centre of mass by m2 d/M, the second behind
        data.joint("first_x").qpos = p.mass2 / total * d
        data.joint("second_x").qpos = -p.mass1 / total * d
        v_cm = theory.launch_velocity(p.speed, p.angle)
        # turning at w0 about y: w y x (d x) = -w d z for the first relative to the second
        v_rel = np.array([0.0, 0.0, -p.spin * d])
        for name, share in (("first", p.mass2 / total), ("second", -p.mass1 / total)):
            v = v_cm + share * v_rel
            for axis, value in zip("xyz", v, strict=True):
                data.joint(f"{name}_{axis}").qvel = value
        yield

    def _relative(self, traj: Trajectory, p: ThrownPairParams):
        r1, r2 = traj.sensor("first_pos"), traj.sensor("second_pos")
        v1, v2 = traj.sensor("first_vel"), traj.sensor("second_vel")
        v_cm = traj.sensor("centre_velocity")
        ke = 0.5 * p.mass1 * np.sum(v1 * v1, axis=1) + 0.5 * p.mass2 * np.sum(v2 * v2, axis=1)
        u1, u2 = v1 - v_cm, v2 - v_cm
        ke_rel = 0.5 * p.mass1 * np.sum(u1 * u1, axis=1) + 0.5 * p.mass2 * np.sum(u2 * u2, axis=1)
        r_cm = traj.sensor("centre_of_mass")
        h = p.mass1 * np.cross(r1 - r_cm, u1) + p.mass2 * np.cross(r2 - r_cm, u2)
        return ke, ke_rel, h

    def measure(self, trajectories: list[Trajectory], p: ThrownPairParams) -> dict[str, object]:
        traj = trajectories[0]
        ke, ke_rel, h = self._relative(traj, p)
        spring = 0.5 * p.stiffness * (traj.sensor("separation") - p.natural_length) ** 2
        e_rel = ke_rel + spring
        h_size = np.linalg.norm(h, axis=1)
        drift_h = float(np.max(np.linalg.norm(h - h[0], axis=1)) / h_size[0]) if h_size[0] else 0.0
        return {
            "centre_of_mass_path": (traj.time, traj.sensor("centre_of_mass")),
            "kinetic_energy_split": (traj.time, ke - ke_rel),
            "relative_energy_drift": float(np.max(np.abs(e_rel - e_rel[0])) / e_rel[0]),
            "spin_momentum_drift": drift_h,
        }

    def predict(self, p: ThrownPairParams) -> dict[str, float]:
        return {
            "centre_of_mass_path": 0.0,
            "kinetic_energy_split": 0.0,
            "relative_energy_drift": 0.0,
            "spin_momentum_drift": 0.0,
        }

    def analytic_qpos(self, p: ThrownPairParams, t: np.ndarray) -> np.ndarray:
        """Both masses on the centre of mass's parabola (their slides from the bodies'
        start at the launch height): (n, 6)."""
        start = np.array([0.0, 0.0, LAUNCH_HEIGHT])
        offset = theory.centre_of_mass(start, p.speed, p.angle, p.g, t) - start
        return np.hstack([offset, offset])
