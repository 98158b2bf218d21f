"""What the top labs share: the helpers, parameter bases and tolerances that more
than one of the family's systems (or its tests) use."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from analytic import top as theory
from labs.engine import measure
from labs.engine.blocks import Slope, Stitcher, Unwrapping, record_blocks
from labs.engine.errors import InputError
from labs.engine.extrema import (
    WIDE_HALF,
    extrema,
    hermite_at,
    wide_hermite_at,
    wide_hermite_crossing,
)
from labs.engine.overlays import Ghost, Trail, Vector
from labs.engine.system import Quantity, param
from labs.engine.tolerance import (
    BOUND,
    EPS,
    FLOOR,
    SAFETY,
    ball_axial_walk,
    default_steps,
    quaternion_reading,
    rk4_energy_drift,
    rk4_phase_error,
    roundoff_over_run,
    run_duration,
    step_meeting,
)

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory


def state_param(default: float, **kwargs: object) -> object:
    """A parameter that never reaches the model (an initial condition, a run length):
    :func:`param` with ``state=True``, so points differing only in it share a model."""
    return param(default, state=True, **kwargs)  # type: ignore[arg-type]


#: W h at the default timestep: RK4 rate error 5 (0.1)^4/120 = 4.2e-6 (the gyroscope's
#: and the sleeping top's older steps; the tops now take theirs from DEFAULT_ACCURACY)
DEFAULT_WH = 0.1


def step_for_accuracy(estimate: Callable[[float], float], accuracy: float, upper: float) -> float:
    """The step h <= ``upper`` [s] at which ``estimate(h)`` (a lab's estimated relative
    error of its convergence quantity, no safety factor) equals ``accuracy``: the engine's
    bisection in log h (:func:`labs.engine.tolerance.step_meeting`) over 1e-6 upper ..
    upper (the estimates grow monotonically with h, as h^4)."""
    return step_meeting(estimate, accuracy, upper * 1e-6, upper)


def rk4_rate_tolerance(fastest: float, dt: float, inertia_ratio: float = 1.0) -> float:
    """SAFETY max(1, I1/I3) (W h)^4 / 120 + FLOOR: RK4's relative rate error on a top.

    (W h)^4/120 is RK4's frequency error at rate W, step h. On a spinning top the error
    also grows with I1/I3 (I1 about the tip): measured on steady precession over
    I1/I3 = 2.5 .. 25, tilts 30 and 70 deg, spins 100 and 300 rad/s, the precession-rate
    error was (0.7 .. 1.4) (I1/I3) (W h)^4/120 and the tilt's wander up to 1.5 times that;
    a slender top (small I3) reacts to a given error of the spin's phase with a larger
    error of its slow transverse motion.
    """
    return SAFETY * max(1.0, inertia_ratio) * rk4_phase_error(fastest, dt) + FLOOR


def _tilt_quaternion(tilt: float) -> list[float]:
    """(w, x, y, z) of a rotation by ``tilt`` about world x: the axis goes to
    (0, -sin theta, cos theta)."""
    return [math.cos(tilt / 2), math.sin(tilt / 2), 0.0, 0.0]


def _start(
    data: mujoco.MjData,
    joint: str,
    tilt: float,
    tilt_rate: float,
    precession_rate: float,
    spin: float,
) -> None:
    """Write the state of a top at tilt theta with theta', phi' and spin w3.

    In the tilted body the vertical is (0, sin theta, cos theta), so the precession adds
    phi' (0, sin theta, cos theta) to the body-frame w; the spin w3 is the whole axial
    component, psi' + phi' cos theta; the tilt rate turns about the line of nodes, x.
    """
    data.joint(joint).qpos = _tilt_quaternion(tilt)
    data.joint(joint).qvel = [tilt_rate, precession_rate * math.sin(tilt), spin]


@dataclass
class TopSignals:
    """theta, phi and their rates, and the three integrals, over a trajectory."""

    time: np.ndarray
    tilt: np.ndarray
    tilt_rate: np.ndarray
    azimuth: np.ndarray  # unwrapped, rad
    azimuth_rate: np.ndarray
    energy: np.ndarray
    vertical_momentum: np.ndarray
    axial_momentum: np.ndarray


def model_top(traj: Trajectory, body: str = "top") -> tuple[float, float, float, float, float]:
    """(I1 about the pivot, I3, m, g, l) as the compiled model carries them: the body's
    principal moments about its centre of mass, its mass and centre on the axis (body
    z), moved to the pivot by the parallel-axis sum I_cm + m l^2 on the model's numbers."""
    b = traj.model.body(body)
    mass, arm = float(b.mass[0]), float(b.ipos[2])
    pivot = float(b.inertia[0]) + mass * arm**2
    return pivot, float(b.inertia[2]), mass, -float(traj.model.opt.gravity[2]), arm


def initial_momentum(traj: Trajectory, inertia_pivot: float, inertia_axial: float) -> float:
    """|H| at the run's first sample [kg m^2/s], from the body-frame w (the gyro sensor)
    and the moments about the pivot: the scale of the momentum drifts, read from the run."""
    w = traj.sensor("omega_body")[0]
    return float(
        math.sqrt(
            (inertia_pivot * w[0]) ** 2 + (inertia_pivot * w[1]) ** 2 + (inertia_axial * w[2]) ** 2
        )
    )


def top_signals(
    traj: Trajectory,
    inertia_pivot: float,
    inertia_axial: float,
    mass: float,
    g: float,
    arm: float,
    unwrap: Callable[[np.ndarray], np.ndarray] = np.unwrap,
) -> TopSignals:
    """The angles and integrals of a top from its sensors.

    theta = atan2(|e3_xy|, e3_z), phi = atan2(e3_y, e3_x); e3' = w x e3 gives
    theta' = -e3_z' / sin theta and phi' = (e3_x e3_y' - e3_y e3_x') / |e3_xy|^2.
    E = (I1 (w1^2 + w2^2) + I3 w3^2)/2 + m g l e3_z (body-frame w, moments about the tip);
    H_z = I1 (w1 e1_z + w2 e2_z) + I3 w3 e3_z; H_3 = I3 w3. ``unwrap`` unwraps the
    azimuth (an :class:`labs.engine.blocks.Unwrapping` continues it across blocks).
    """
    e3 = traj.sensor("axis3")
    w_world = traj.sensor("omega_world")
    w = traj.sensor("omega_body")
    e3_rate = np.cross(w_world, e3)
    horizontal = np.hypot(e3[:, 0], e3[:, 1])
    tilt = np.arctan2(horizontal, e3[:, 2])
    azimuth = unwrap(np.arctan2(e3[:, 1], e3[:, 0]))
    azimuth_rate = (e3[:, 0] * e3_rate[:, 1] - e3[:, 1] * e3_rate[:, 0]) / horizontal**2
    e1z, e2z = traj.sensor("axis1")[:, 2], traj.sensor("axis2")[:, 2]
    energy = (
        0.5 * (inertia_pivot * (w[:, 0] ** 2 + w[:, 1] ** 2) + inertia_axial * w[:, 2] ** 2)
        + mass * g * arm * e3[:, 2]
    )
    vertical = inertia_pivot * (w[:, 0] * e1z + w[:, 1] * e2z) + inertia_axial * w[:, 2] * e3[:, 2]
    return TopSignals(
        traj.time,
        tilt,
        -e3_rate[:, 2] / np.sin(tilt),
        azimuth,
        azimuth_rate,
        energy,
        vertical,
        inertia_axial * w[:, 2],
    )


@dataclass
class TopScan:
    """What one pass over a top's record, a block at a time (:func:`scan_top`), finds."""

    first_tilt: float  # theta at the first sample, rad
    tilt_deviation: float  # max |theta - the reference tilt| over the run, rad
    drifts: dict[str, float]  # :func:`invariant_drifts`
    highs: np.ndarray  # the peak-refined local maxima of theta, rad (turning_points)
    lows: np.ndarray  # ... and minima
    precession_rate: float  # the least-squares slope of phi(t), rad/s (rate)


#: samples the peak refinement of :func:`labs.engine.extrema.extrema` looks at either
#: side of a sample extremum (its default 5 points)
_PEAK_HALF = 2


def scan_top(
    traj: Trajectory,
    body: tuple[float, float, float, float, float],
    scale_energy: float,
    scale_momentum: float,
    *,
    tilt: float | None = None,
    turning_points: bool = False,
    rate: bool = False,
) -> TopScan:
    """A top's extremes, read a block of the record at a time
    (:func:`labs.engine.blocks.record_blocks`): the same numbers as from
    :func:`top_signals` over the whole run, in memory bounded by a block where the whole
    run's signals took 14 float64 values a sample (112 B; 8.4 MB for the steady top's 75 k
    steps at 20 periods).

    * always :func:`invariant_drifts` (a maximum of blocks' maxima is the maximum; each
      sample's signals are the same arithmetic on the same values);
    * ``tilt``: max |theta - tilt|;
    * ``turning_points``: the values of theta's local maxima and minima, each refined on
      the 5 samples around it (:func:`labs.engine.extrema.extrema`): each block is read
      with the 4 samples before it in front (:class:`labs.engine.blocks.Stitcher`), so
      every sample extremum and its window lie in exactly one block;
    * ``rate``: the least-squares slope of the azimuth (unwrapped across blocks, bit for
      bit the whole run's) against time, its sums accumulated block by block
      (:class:`labs.engine.blocks.Slope`): not ``np.polyfit``'s rounding, 0 to 4.4e-16
      relative from it (measured; tests/test_memory.py).
    """
    deviation = 0.0
    first: tuple[float, float, float] | None = None
    first_tilt = math.nan
    largest = [0.0, 0.0, 0.0]
    highs: list[np.ndarray] = []
    lows: list[np.ndarray] = []
    # the previous block's last 4 samples in front: every 5-sample window in one block
    times, tilts = Stitcher(2 * _PEAK_HALF), Stitcher(2 * _PEAK_HALF)
    unwrap, slope = Unwrapping(), Slope()
    for block in record_blocks(traj):
        s = top_signals(block, *body, unwrap=unwrap)
        if first is None:
            first = (s.energy[0], s.vertical_momentum[0], s.axial_momentum[0])
            first_tilt = float(s.tilt[0])
        if tilt is not None:
            deviation = max(deviation, float(np.max(np.abs(s.tilt - tilt))))
        for k, values in enumerate((s.energy, s.vertical_momentum, s.axial_momentum)):
            largest[k] = max(largest[k], np.max(np.abs(values - first[k])))
        if turning_points:
            time, theta = times(s.time), tilts(s.tilt)
            highs.append(extrema(time, theta, kind="max")[1])
            lows.append(extrema(time, theta, kind="min")[1])
            del time, theta
        if rate:
            slope.add(s.time, s.azimuth)
        # let go of this block's signals before the next block's are made (else two
        # blocks' are held at once: measured 2.1x one block's peak)
        del s, values
    drifts = {
        "energy_drift": float(largest[0] / abs(scale_energy)),
        "vertical_momentum_drift": float(largest[1] / abs(scale_momentum)),
        "axial_momentum_drift": float(largest[2] / abs(scale_momentum)),
    }
    return TopScan(
        first_tilt=first_tilt,
        tilt_deviation=deviation,
        drifts=drifts,
        highs=np.concatenate(highs) if highs else np.array([]),
        lows=np.concatenate(lows) if lows else np.array([]),
        precession_rate=slope.slope if rate else math.nan,
    )


def chunked_extremes(
    traj: Trajectory,
    body: tuple[float, float, float, float, float],
    tilt: float,
    scale_energy: float,
    scale_momentum: float,
) -> tuple[float, dict[str, float]]:
    """(max |theta - tilt|, :func:`invariant_drifts`) read a block of the record at a
    time (:func:`scan_top`)."""
    scan = scan_top(traj, body, scale_energy, scale_momentum, tilt=tilt)
    return scan.tilt_deviation, scan.drifts


def tilt_crossings(
    traj: Trajectory, body: tuple[float, float, float, float, float], level: float
) -> tuple[np.ndarray, np.ndarray]:
    """(the upward crossings of theta = ``level``, phi at the first and the last), read a
    block of the record at a time: the crossings on the cubic Hermite interpolant of
    theta and theta' (:func:`labs.engine.measure.crossings`), phi there on that of phi
    and phi' (:func:`labs.engine.extrema.hermite_at`), phi unwrapped across blocks. Each
    block is read with the sample before it in front, so every sample pair lies in
    exactly one block: the same numbers as from the whole run's signals."""
    ups: list[np.ndarray] = []
    ends: list[float] = []
    names = ("time", "tilt", "tilt_rate", "azimuth", "azimuth_rate")
    stitchers = [Stitcher(1) for _ in names]
    unwrap = Unwrapping()
    for block in record_blocks(traj):
        s = top_signals(block, *body, unwrap=unwrap)
        t, theta, theta_rate, phi, phi_rate = (
            stitch(getattr(s, n)) for stitch, n in zip(stitchers, names, strict=True)
        )
        found = measure.crossings(t, theta, theta_rate, level=level, direction=+1)
        if found.size:
            at = found[[-1]] if ends else found[[0, -1]]
            values = hermite_at(t, phi, phi_rate, at)
            ends = [ends[0], float(values[0])] if ends else [float(v) for v in values]
            ups.append(found)
        del s, t, theta, theta_rate, phi, phi_rate  # one block's signals held at a time
    return (np.concatenate(ups) if ups else np.array([])), np.array(ends)


def refined_ends(
    traj: Trajectory,
    body: tuple[float, float, float, float, float],
    level: float,
    ups: np.ndarray,
    phi: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """(the first and last upward crossings of theta = ``level``, phi there) refined on
    the degree-7 Hermite interpolants of theta, theta' and phi, phi' over the four samples
    around each (:func:`labs.engine.extrema.wide_hermite_crossing`, ``wide_hermite_at``),
    from :func:`tilt_crossings`' cubic readings ``ups[[0, -1]]`` and ``phi``.

    The cubic reading errs by up to (W h)^4/384 of phi's swing, W the rate it loops at
    (phi^(4) = W^4 times the swing where phi peaks, which for loops about a tilted H is at
    theta's mid-level): where the mean precession is a small remainder of the loops this
    is far above RK4's error. At the lead's hunt point (seed 920: loops of 0.0165 rad at
    2186 rad/s, W h = 0.048, a mean of 2.6e-7 rad/s) it read phi 2.3e-10 rad off, the mean
    rate 0.31 off where RK4's error is 1.6e-4; read here, within 8e-6 of a degree-11
    reading. Each end's window is read from the record alone (its four rows' signals, phi
    unwrapped across them): phi = the cubic reading + (the window's degree-7 value at the
    refined time - its cubic value at the old one), so the unwrapping's turns carry over."""
    ends = np.asarray(ups, dtype=float)[[0, -1]]
    if traj.time.size < 2 * WIDE_HALF:
        return ends, np.asarray(phi, dtype=float)
    times, values = [], []
    for when, reading in zip(ends, phi, strict=True):
        k = int(np.clip(np.searchsorted(traj.time, when, side="right") - 1, 0, traj.time.size - 2))
        low = min(max(k - WIDE_HALF + 1, 0), traj.time.size - 2 * WIDE_HALF)
        window = traj.rows(slice(low, low + 2 * WIDE_HALF))
        s = top_signals(window, *body)
        refined = wide_hermite_crossing(s.time, s.tilt, s.tilt_rate, [when], level)
        cubic = hermite_at(s.time, s.azimuth, s.azimuth_rate, [when])
        wide = wide_hermite_at(s.time, s.azimuth, s.azimuth_rate, refined)
        times.append(float(refined[0]))
        values.append(float(reading + (wide[0] - cubic[0])))
    return np.array(times), np.array(values)


def invariant_drifts(
    signals: TopSignals, scale_energy: float, scale_momentum: float
) -> dict[str, float]:
    """Largest changes of E, H_z and H_3 over the run, relative to the given scales (the
    kinetic energy of the spin and |H|: H_z itself may be near zero)."""
    return {
        "energy_drift": measure.relative_drift(signals.energy, scale_energy),
        "vertical_momentum_drift": measure.relative_drift(
            signals.vertical_momentum, scale_momentum
        ),
        "axial_momentum_drift": measure.relative_drift(signals.axial_momentum, scale_momentum),
    }


#: the energy drift's reason, shared by the four tops
ENERGY_REASON = (
    "RK4 on the transverse motion: the body-frame transverse $\\omega_\\perp$ turns in "
    "the body at $\\psi' = \\omega_3 - \\varphi' \\cos\\theta$ like a 2-D oscillator, "
    "whose energy RK4 loses at $(\\psi' h)^6/72$ a step (the spin about the axis is "
    "integrated exactly by the rotation's exponential map); over $N$ steps "
    "$5\\, (T_\\perp / (I_3 \\omega_3^2/2))\\, N (\\psi' h)^6/72$, plus round-off "
    "$4 \\epsilon N$ (transverse_energy_drift: measured 0.3 to 1.0 of the estimate on 15 "
    "steady tops, 0.15 to 0.9 on released ones)"
)

#: the vertical momentum drift's reason (the released top; the sleeping top adds the
#: reversible phase term of a top that tilts, labs/top/sleeping_top.py)
VERTICAL_REASON = (
    "the energy error moves the tilt: $\\delta(\\cos\\theta) = \\delta E/(m g l)$, so "
    "$H_z \\approx I_3 \\omega_3 \\cos\\theta$ moves by $I_3 \\omega_3 \\delta E/(m g l)$: "
    "the energy estimate times $(I_3 \\omega_3^2/2)\\, I_3 \\omega_3 / (m g l |H|)$, x SAFETY"
)


def transverse_energy_drift(
    transverse_energy: float, spin_energy: float, body_rate: float, dt: float, nstep: int
) -> float:
    """RK4's relative energy error on a top, estimated (no safety factor) [1, of I3 w3^2/2].

    The spin about the symmetry axis is integrated exactly (a rotation at a constant rate
    is the exponential map MuJoCo's ball joint steps by), so what RK4 integrates with
    error is the transverse w in the body frame, which turns there at the rate
    ``body_rate`` = psi' = w3 - phi' cos(theta) like a 2-D oscillator: its energy, the
    transverse kinetic energy T_perp = I1 (theta'^2 + phi'^2 sin^2 theta)/2, decays by
    (psi' h)^6/72 a step (:func:`labs.engine.tolerance.rk4_energy_drift`), linearly over
    the run: T_perp / (I3 w3^2/2) N (psi' h)^6/72 relative to the spin's energy.
    Measured at the defaults and 14 seeded steady tops (either root, tilts 0.05 to 3.0,
    I1/I3 from 2 to 1e4): 0.32 to 1.0 of it (the total falls as h^5, the estimate's
    order); on released tops 0.15 to 0.9 with the mean T_perp over the nutation.
    """
    if spin_energy <= 0.0:
        return 0.0
    return transverse_energy / spin_energy * rk4_energy_drift(body_rate, dt, nstep)


def gravity_exchange_drift(exchanged: float, speed: float, dt: float, spin_energy: float) -> float:
    """RK4's within-cycle energy error where gravity drives the transverse motion,
    estimated (no safety factor) [1, of I3 w3^2/2]: the energy ``exchanged`` [J] between
    m g l cos(theta) and the kinetic energy over the motion, m g l (cos theta_a - cos
    theta_b), times RK4's phase error (|w| h)^4/120 at the body's largest angular speed
    ``speed`` = |w| [rad/s] (:func:`labs.engine.tolerance.rk4_phase_error`). Bounded, not
    secular: the error of E follows the state along the swing and falls as h^4 (the
    2-D oscillator's of :func:`transverse_energy_drift` falls as h^5)."""
    return exchanged * rk4_phase_error(speed, dt) / spin_energy


def energy_roundoff(p: Any, dt: float) -> float:
    """Round-off on E over the default run: 4 eps N (E is summed from terms of its own
    size, the spin's energy the largest)."""
    return roundoff_over_run(p, dt)


def _drift_quantities(
    energy_tolerance: Callable[[Any, float], float],
    vertical_tolerance: Callable[[Any, float], float],
    vertical_reason: str = VERTICAL_REASON,
    energy_reason: str = ENERGY_REASON,
    *,
    largest_rate: Callable[[Any], float],
    reading_share: Callable[[Any], float] = lambda p: 1.0,
    axial_bias: bool = False,
) -> tuple[Quantity, ...]:
    """The three drifts' quantities; ``largest_rate(p)`` bounds |w| over the run (rad/s)
    for the axial momentum's walk and ``reading_share(p)`` the share of |H| its reading
    errs on (:func:`axial_tolerance`; at most 1); ``axial_bias`` adds the axial torque's
    rounding bias over the run's simulated time (:func:`axial_rounding_bias`; measured on
    the released top)."""

    def axial(p: Any, dt: float) -> float:
        rate = largest_rate(p)
        bias = axial_rounding_bias(rate, run_duration(p)) if axial_bias else 0.0
        return axial_tolerance(p, dt, rate, reading_share(p)) + bias

    axial_reason = AXIAL_REASON + (AXIAL_BIAS_REASON if axial_bias else "")
    return (
        Quantity(
            "energy_drift",
            "1",
            "$\\max |E - E_0| / (I_3 \\omega_3^2/2)$",
            "absolute",
            energy_tolerance,
            energy_reason,
        ),
        Quantity(
            "vertical_momentum_drift",
            "1",
            "$\\max |H_z - H_{z0}| / |H|$, momentum about the vertical",
            "absolute",
            vertical_tolerance,
            vertical_reason,
        ),
        Quantity(
            "axial_momentum_drift",
            "1",
            "$\\max |H_3 - H_{30}| / |H|$, momentum about the symmetry axis",
            "absolute",
            axial,
            axial_reason,
        ),
    )


#: the axial momentum drift's reason (the four tops)
AXIAL_REASON = (
    f"{BOUND} every RK4 stage's axial acceleration is exactly zero ($I_1 = I_2$, the "
    "gravity moment is perpendicular to the axis), so only round-off is left, "
    "x SAFETY: the gyro reads $\\omega_3$ off a frame $|q|^2$ times a rotation, "
    "$|q| - 1$ anywhere within MuJoCo's $10^{-15}$ (mju_normalize4 leaves it), "
    "so $H_3$ reads up to $4 (10^{-15} + \\epsilon)$ of $I_3 \\omega_3 \\le |H|$ "
    "off (measured 3.7e-15 to 5.0e-15 wherever $\\omega_3$ does not move); plus "
    "$\\omega_3$'s own walk, $0.45 (\\sqrt{10}/6) \\epsilon |\\omega| h \\sqrt{N}$ "
    "(each stage rounds the axial torque at $0.45\\, \\epsilon |\\omega| |H|$ "
    "rms): zero on a fast top, whose steps round it away; a bound where $I_3 "
    "\\omega_3 \\ll |H|$ (a slender top tumbling: measured 0.02 to 0.55 "
    "$\\epsilon$)"
)


def transverse_momentum_drift(
    transverse_momentum_z: float, scale: float, body_rate: float, dt: float, nstep: int
) -> float:
    """RK4's drift of H_z on a top, estimated (no safety factor) [1, of |H|].

    The transverse w in the body, turning there at ``body_rate`` like a 2-D oscillator, has
    its amplitude multiplied by |R| = 1 - (nu h)^6/144 a step (half the energy's
    (nu h)^6/72, :func:`labs.engine.tolerance.rk4_energy_drift`): the transverse momentum
    I1 w_perp shrinks by N (nu h)^6/144 over the run, and H_z by that fraction of its
    vertical part ``transverse_momentum_z`` = (I1 w_perp)_z [kg m^2/s] (I1 Omega
    sin^2(theta) in steady precession, where w_perp = Omega sin(theta) points along the
    vertical's projection). Measured on steady tops (the defaults, either root, I1/I3 from
    2.5 to 50, tilts 0.1 to 0.5): 0.7 to 1.03 of it."""
    return abs(transverse_momentum_z) / scale * rk4_energy_drift(body_rate, dt, nstep) / 2


def vertical_from_energy(
    energy_estimate: float, spin_energy: float, axial_momentum: float, mgl: float, scale: float
) -> float:
    """The vertical momentum's drift [1, of |H|] that an energy error moves in: the energy
    error dE = estimate x I3 w3^2/2 shifts cos(theta) by dE/(m g l) (it is absorbed by the
    potential), and H_z ~ I3 w3 cos(theta) by I3 w3 dE/(m g l)."""
    return energy_estimate * spin_energy * abs(axial_momentum) / (mgl * scale)


#: rms of one evaluation's axial bias torque of a top on its pivot, over eps |w| |H| (|H|
#: about the tip), where w3 walks (the torque-free body's BALL_AXIAL_ROUNDING, 0.28, in
#: labs/engine/tolerance.py): measured, as w3's change a step over RK4_STAGE_WEIGHT eps
#: |w| |H| h/I3 at the 16 seeded points whose w3 moves (13 released tops, 3 steady ones;
#: I3 w3/|H| 1e-6 to 0.26): 0.02 to 0.44; 0.45 covers the largest. It varies more than the
#: free body's: the spatial inertia about the subtree's centre carries m l^2 against I3,
#: and the gravity moment's own rounding adds along the axis
TOP_AXIAL_ROUNDING = 0.45


def axial_tolerance(p: Any, dt: float, rate: float, share: float = 1.0) -> float:
    """SAFETY x (share quaternion_reading() + ball_axial_walk(|w|, h, N)) [1, of |H|]: the
    axial momentum H3 = I3 w3 is conserved exactly, so its drift is round-off of two kinds.

    The reading: the gyro's w3 is read off the body's frame, which MuJoCo builds from a
    quaternion whose norm it leaves anywhere within mjMINVAL = 1e-15 of 1, so it reads
    |q|^4 w3, 4 (1e-15 + eps) of I3 w3 <= |H| at most (labs/engine/tolerance.py
    quaternion_reading), with the reading's other roundings (1 to 3.5 eps rms). Where w3
    does not move this is all of it: 16.5 to 22.5 eps (3.7e-15 to 5.0e-15, 0.76 to 1.02 of
    quaternion_reading) at 30 seeded points of the four tops, flat from 622 to 772 k
    steps, and I3 w3/|H| times that where the spin holds less of H (10.9 eps at 0.54);
    margins 5.1 to 6.5 there. The old bound 4 eps N stood 161x to 2.4e4x above it.
    ``share`` = min(1, I3 |w|/|H|), |w| the rate's bound, where a lab knows |H| (the steady
    and the released top): the reading errs on I3 w3 (the norm) and on I3 |w| eps (the
    frame's other roundings), both within it; 1 elsewhere.

    The walk: each RK4 stage rounds the axial torque at TOP_AXIAL_ROUNDING eps |w| |H|
    (rms), so w3 walks by ball_axial_walk(|w|, h, N, TOP_AXIAL_ROUNDING) of |H| (``rate``
    bounds |w|). On a fast top a step's rounding is under half an ulp of w3
    (|w| h |H|/(I3 w3) = 0.03 to 0.11 at those points) and w3 never moves; on a slender
    top tumbling (|w| h |H|/(I3 w3) 0.9 to 2000, 13 seeded released tops) it moves 12 to
    42 k ulps, 0.07 to 0.28 of eps |w| h sqrt(N) at most, where I3 w3/|H| = 1e-6 to 0.26
    keeps the reading's part small: 0.02 to 0.8 eps in all. With the share and the walk
    (at the walk's largest, 2.8 of its rms estimate with 0.28, one point of the 16),
    margins 3.0 to 62 there, where the bound 4 eps N stood 148x to 1.3e4x."""
    walk = ball_axial_walk(rate, dt, default_steps(p, dt), TOP_AXIAL_ROUNDING)
    return SAFETY * (share * quaternion_reading() + walk)


#: the mean, over a run, of a top's axial torque rounding (TOP_AXIAL_ROUNDING's), over
#: eps |w| |H|: the rounding is a function of the state, and its average over the orbit the
#: top traces is not zero, so w3 drifts at a steady rate besides its walk. Measured, as the
#: least-squares slope of H3 over the whole run (the walk left about it: 0.1 to 0.9 of
#: ball_axial_walk), at 17 seeded released tops (random_points seed 951's 0 and 2,
#: accepted_points seeds 3, 4, 7, 8): 1.8e-6 to 3.9e-3 (1e-3 and more at 7 of them, all
#: slender, I3 w3/|H| 6e-7 to 2e-3); 0.004 covers the largest, seed 951's point 2 (a
#: needle hanging at tilt 2.5, I3 w3/|H| = 2.2e-6, 2.2e5 steps), where the drift, 3.2e-16
#: of |H|, is flat in the step (3.17, 3.22, 3.26, 3.21e-16 at 2h, h, h/2, h/4), the same
#: at I3 x 10 and x 100 (3.28e-16, 3.50e-16: |w| |H| sets it, not I3 w3), and grows as the
#: run's time (x 4.02 over 4x the run): a rate, not the walk's sqrt(N), which it exceeded
#: 8.2x. Spread 2000x: where the slope is small this bound stands far above it
TOP_AXIAL_BIAS = 0.004


def axial_rounding_bias(rate: float, duration: float) -> float:
    """SAFETY x TOP_AXIAL_BIAS eps |w| T [1, of |H|]: the axial momentum's steady drift
    over a run of ``duration`` T (s), the axial torque's rounding averaging to
    TOP_AXIAL_BIAS eps |w| |H| over the top's orbit (``rate`` bounds |w|, rad/s). Flat in
    the step, linear in T."""
    return SAFETY * TOP_AXIAL_BIAS * EPS * rate * duration


#: the axial drift's reason's addition where the bias is carried (the released top)
AXIAL_BIAS_REASON = (
    "; plus the torque rounding's mean over the orbit, a steady drift $0.004\\, \\epsilon "
    "|\\omega| T$ over the run's time $T$, x SAFETY (its rate measured at 1.8e-6 to "
    "3.9e-3 $\\epsilon |\\omega| |H|$, flat in $h$, linear in $T$)"
)


def _momentum_scale(
    inertia_pivot: float,
    inertia_axial: float,
    spin: float,
    tilt: float,
    precession_rate: float,
    tilt_rate: float,
) -> float:
    """|H| at the start, from the body-frame w (moments about the tip)."""
    return math.sqrt(
        (inertia_pivot * tilt_rate) ** 2
        + (inertia_pivot * precession_rate * math.sin(tilt)) ** 2
        + (inertia_axial * spin) ** 2
    )


@dataclass(frozen=True)
class TopBody:
    mass: float = param(1.0, unit="kg", min=0.01, max=100.0, description="mass m")
    arm: float = param(
        0.1, unit="m", min=0.005, max=2.0, description="l, tip to centre of mass along the axis"
    )
    inertia_transverse_cm: float = param(
        0.0025,
        unit="kg m^2",
        min=1e-6,
        max=10.0,
        description="$I_{1,\\mathrm{cm}}$ about a transverse axis through "
        "the centre of mass ($I_1 = I_{1,\\mathrm{cm}} + m l^2$ "
        "about the tip)",
    )
    inertia_axial: float = param(
        0.005,
        unit="kg m^2",
        min=1e-6,
        max=20.0,
        description="$I_3$ about the symmetry axis (at most $2 I_{1,\\mathrm{cm}}$)",
    )
    g: float = param(9.81, unit="m/s^2", min=0.1, max=100.0, description="gravity g")


def _i1(p: TopBody) -> float:
    return theory.pivot_inertia(p.inertia_transverse_cm, p.mass, p.arm)


def _check_body(p: TopBody) -> None:
    if p.inertia_axial > 2 * p.inertia_transverse_cm:
        raise InputError(
            f"inertia_axial = {p.inertia_axial:g} exceeds 2 inertia_transverse_cm "
            f"= {2 * p.inertia_transverse_cm:g} kg m^2: no body has I3 > I1 + I2 "
            "about its centre of mass"
        )


def _edit_top(spec: mujoco.MjSpec, p: TopBody) -> None:
    spec.option.gravity = [0.0, 0.0, -p.g]
    body = spec.body("top")
    body.mass = p.mass
    body.ipos = [0.0, 0.0, p.arm]
    body.inertia = [p.inertia_transverse_cm, p.inertia_transverse_cm, p.inertia_axial]
    spec.site("cm").pos = [0.0, 0.0, p.arm]
    spec.geom("disk").pos = [0.0, 0.0, p.arm]
    spec.geom("stem").fromto = [0.0, 0.0, 0.0, 0.0, 0.0, 1.5 * p.arm]
    spec.site("apex").pos = [0.0, 0.0, 1.5 * p.arm]


_TOP_ELEMENTS = (
    "top",
    "tip",
    "stem",
    "disk",
    "spin_marker",
    "cm",
    "apex",
    "omega_body",
    "omega_world",
    "axis1",
    "axis2",
    "axis3",
)


def _reference_spin(p: TopBody) -> float:
    """The spin that scales the momentum arrow: the run's, or the sleeping threshold."""
    spin = getattr(p, "spin", None)
    return (
        float(spin)
        if spin is not None
        else theory.sleeping_threshold_spin(_i1(p), p.inertia_axial, p.mass, p.g, p.arm)
    )


def _top_overlays(ghost: bool) -> tuple:
    """The apex's trail (precession, nutation loops), H and the gravity moment about the
    tip, and for steady motions the closed-form ghost."""
    overlays = (
        Trail(
            "apex",
            name="apex_trail",
            role="marker",
            description="the path of the axis's end: a circle in steady precession, "
            "loops or cusps in nutation",
        ),
        Vector(
            "angular_momentum",
            at="tip",
            kind="angular_momentum",
            body="top",
            scale=lambda p: 0.15 / (p.inertia_axial * _reference_spin(p)),
            unit="kg m^2/s",
            description="H about the tip; I3 w3 draws 0.15 m (the "
            "sleeping top: at the threshold spin)",
        ),
        Vector(
            "gravity_torque",
            at="tip",
            kind="gravity_torque",
            body="top",
            scale=lambda p: 0.1 / (p.mass * p.g * p.arm),
            unit="N m",
            description="the moment of gravity about the tip, which turns H; m g l draws 0.1 m",
        ),
    )
    if ghost:
        overlays += (
            Ghost(
                "exact_ghost",
                qpos="analytic_qpos",
                role="marker",
                opacity=0.3,
                description="the exact steady precession: Rz(Omega t) Rx(theta) Rz(psi' t)",
            ),
        )
    return overlays
