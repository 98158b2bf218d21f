"""Gas pressure: the mean force of N particles on a wall, against p = N m <v^2>/(3 V).

Housner & Hudson 4.6. N spheres of mass m and radius r move in a cube of inner side L
and bounce off its walls; they do not collide with one another (an ideal gas: the
model has no collisions at all, the walls are the slides' limits, below). The book's
point particle of x-speed |v_x| gives the wall x = L an impulse 2 m |v_x| every
2 L/|v_x|, a mean force m v_x^2/L; with <v_x^2> = <v^2>/3, p = N m <v^2>/(3 V).

The soft wall. Each particle is a point mass on three slides x, y, z, and each slide's
limits [r, L - r] are the two walls across it: a MuJoCo joint limit, the same soft
constraint as a contact (solref, solimp, the constraint solver), here undamped and
frictionless by construction, a linear spring k = (pi/t_c)^2 per unit mass along the
wall's normal: a particle stays in the wall for
t_c = pi/sqrt(k) whatever its speed, and its centre travels L - 2 r between touches, so
its period between hits on one wall is T = 2 (L - 2 r)/|v_x| + 2 t_c and its mean force
2 m |v_x|/T (``analytic/gas_pressure.py``). The lab grades the run against the sum of
those exact per-particle means over L^2 and shows the gap to the book (informational:
it is the spheres' size and the time in the walls: (2 r - t_c |v_x|)/L per particle to
first order, since the draw makes <v_x^2> = <v^2>/3 exactly).

Seeded initial state. The velocity components are drawn from N(0, sigma^2) with numpy's
``default_rng(seed)`` (seed 46 by default, a parameter), redrawn while a component is
below sigma/4 (a slow particle would take too long to come back), and each draw gives
three particles: (a, b, c), (c, a, b), (b, c, a). So the sample is isotropic in the
book's sense, sum v_x^2 = sum v^2/3 exactly, whatever N: the book's <v_x^2> = <v^2>/3
holds, and the gap to p = N m <v^2>/(3 V) is the walls' and the spheres' alone (a
plain draw of 10 gave 19 %, the sample's <v_x^2> with the slow redraw's bias). The
positions are uniform in the box, clear of the walls. No statistics by luck: the
prediction is computed from the very velocities the run starts with.

Measured from the particles' states only, at the wall x = L. A particle touches it when
its centre reaches L - r: the touch-down time is the last sample in free flight carried
on by its own velocity (free flight is exact); the impulse of a bounce is m (v_before -
v_after), the velocities at the free samples either side of the contact (the wall is the
only force on x between them, so that is the impulse as the integrator delivered it).
Each particle's mean force is the sum of its impulses from its first touch-down to its
last over the time between them: whole periods, so no end effects; the pressure is the
sum of the particles' means over L^2. The mean square speed is read from the last
free-flight sample of each particle on each axis.

Numerics. The touch-downs fall inside steps (N particles, no common grid), where the
contact force has a kink; the step is t_c/40. A point mass on three slides against
orthogonal walls makes each axis its own linear oscillator in contact, so one bounce's
error depends on w h (w = pi/t_c) and the touch-down's phase in the step alone: measured
(BOUNCE_ENERGY, tests/test_gas_pressure.py), the energy changes by at most 0.035 (w h)^4
(mean -0.0155 (w h)^4: RK4 keeps its order 4 through these kinks, above the smooth
oscillation's (w h)^5 pi/72 drain) and the contact lasts t_c (1 +- (w h)^4/120). The
tolerances add those bounce by bounce over the run, a worst-case bound: at the defaults
the pressure is 6.5e-6 off at 2.8e-5, <v^2> 1.4e-5 at 2.8e-5. The error is a sum over a
few dozen bounces of terms C(phase) (w h)^4 whose sign and size depend on where each
touch-down falls inside its step, so it is not a smooth function of h: at 1.5 and sqrt 2
times the step it was 3.24e-4 and 5.64e-4, above its 1.10e-4 at twice the step. The study
keeps steps in ratios of 2 and runs at 4, 2 and 1 times the default step (the last rung
is the run itself): its order is 4.27 (errors 2.41e-3, 1.10e-4, 6.51e-6; the coarse
pair's alone 4.45, at w h = 0.31 the next term is not small, the fine pair's 4.08), and
4.14, 4.16, 4.29 and 4.20 at four seeded in-range points (3 particles each). The
touch-down phases' scatter moves the order by some 0.2 either way on any ladder (the
fine pair's slopes 3.51 to 4.20 over those points; at 4.29 the pairs read 4.61 and
3.98). It had run at 2, 1 and 1/2 the step: 4.17 at the defaults (errors 1.10e-4,
6.51e-6, 3.40e-7), but 4.12, 4.38, 4.34 and 3.92 at the same four points (two outside
0.3), and its finest rung, 107 k steps and 3.1 s of CPU, was the longest single task of
a whole validation (with 1/4 as a fourth rung, 213 k steps, 9.5 s). Its two rungs
besides the run now take 13 k and 27 k steps (the run 53 k).

Cost. The walls a particle feels are its slides' limits; the boxes drawn have no
collisions, and collisions are off (``<flag contact="disable"/>``). A slide's limit is
the depth a sphere-plane contact on the wall's inner face gives (x - (L - r)), with the
same solref and solimp, and a point mass on slides has the exact inverse mass 1/m on
either, so the two are one spring: the run through the limits matched the one through
six sphere-plane contacts to 1.1e-9 in every state over its 53 k steps (the pressure's
error 6.511382849e-6 against 6.511382813e-6), the bounce constants below are the same
to their third digit, and the step costs about 32 us instead of 46 us of CPU (12
particles, load 15-25: the 72 sphere-plane tests a stage were a third of the step;
box walls had cost 42.3 us against the planes' 27.5 us on a quieter machine).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import closed_form_cache
from analytic import gas_pressure as theory
from labs.engine.errors import InputError
from labs.engine.overlays import Plot, Trail
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import FLOOR, rk4_phase_error, run_duration

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory

#: steps per contact time t_c
STEPS_PER_CONTACT = 40
#: the walls' constant impedance (solimp = "d d width midpoint power")
SOLIMP = (0.99, 0.99, 0.001, 0.5, 2.0)
#: a particle whose |v_x| is below this fraction of sigma is drawn again
SLOWEST = 0.25
#: measured C in |dE/E| <= C (w h)^4 for one bounce off a wall, w = pi/t_c: the largest
#: over 32 touch-down phases inside a step at h = t_c/20, t_c/40, t_c/80 (0.0351, 0.0316,
#: 0.0297; their mean -0.0186, -0.0155, -0.0138: RK4 through the force's kinks at
#: touch-down and release, order 4); the contact's duration was off by (w h)^4/120 at
#: every phase (0.00826-0.00833 (w h)^4), RK4's phase error. The bounce is a linear
#: oscillator, so both are functions of w h alone (any v, t_c, m).
BOUNCE_ENERGY = 0.035
#: the wall's thickness over L
WALL = 0.05
#: the deepest overlap accepted, over r: |v| t_c/pi at most this (the centre stays out)
MAX_SINK = 0.5


@dataclass(frozen=True)
class GasPressureParams:
    particles: float = param(
        12,
        unit="1",
        min=3,
        max=39,
        integer=True,
        description="number of particles N, a multiple of 3 (each draw and its two cyclic "
        "permutations)",
    )
    mass: float = param(1.0, unit="kg", min=0.01, max=100.0, description="particle mass m")
    side: float = param(1.0, unit="m", min=0.2, max=10.0, description="the box's inner side L")
    radius: float = param(0.05, unit="m", min=0.005, max=0.5, description="the particles' radius r")
    speed_scale: float = param(
        1.0,
        unit="m/s",
        min=0.1,
        max=10.0,
        description="$\\sigma$, the spread of each velocity component",
        state=True,
    )
    contact_time: float = param(
        0.01,
        unit="s",
        min=1e-3,
        max=0.1,
        description="the wall contact's duration $t_c = \\pi/\\sqrt{k}$ (smaller: harder walls)",
    )
    seed: float = param(
        46,
        unit="1",
        min=0,
        max=100000,
        integer=True,
        description="seed of the initial draw",
        state=True,
    )


@closed_form_cache(maxsize=64)
def _draw(p: GasPressureParams) -> tuple[np.ndarray, np.ndarray]:
    """(positions, velocities), each (N, 3): the seeded initial state (module docstring)."""
    rng = np.random.default_rng(int(p.seed))
    n = int(p.particles)
    velocities = np.empty((n, 3))
    for i in range(0, n, 3):
        v = rng.normal(0.0, p.speed_scale, 3)
        while np.abs(v).min() < SLOWEST * p.speed_scale:
            v = rng.normal(0.0, p.speed_scale, 3)
        velocities[i : i + 3] = [v, np.roll(v, 1), np.roll(v, 2)]
    low, high = p.radius, p.side - p.radius
    clear = 0.1 * (high - low)
    positions = rng.uniform(low + clear, high - clear, (n, 3))
    positions.setflags(write=False)
    velocities.setflags(write=False)
    return positions, velocities


def _periods(p: GasPressureParams) -> np.ndarray:
    _, v = _draw(p)
    return theory.soft_wall_period(v[:, 0], p.side, p.radius, p.contact_time)


def _stiffness(p: GasPressureParams) -> float:
    return (math.pi / p.contact_time) ** 2


def _mean_square(p: GasPressureParams) -> float:
    _, v = _draw(p)
    return float((v**2).sum(axis=1).mean())


def _soft_pressure(p: GasPressureParams) -> float:
    _, v = _draw(p)
    return theory.soft_wall_pressure(p.mass, v[:, 0], p.side, p.radius, p.contact_time)


def _book_pressure(p: GasPressureParams) -> float:
    return theory.book_pressure(int(p.particles), p.mass, _mean_square(p), p.side**3)


def _per_bounce(p: GasPressureParams, dt: float) -> float:
    """The worst relative energy change of one bounce, BOUNCE_ENERGY (w h)^4."""
    return BOUNCE_ENERGY * (math.pi / p.contact_time * dt) ** 4


def _bounces(p: GasPressureParams) -> np.ndarray:
    """(N, 3): at most this many bounces per particle and axis over the run (its real
    length, :func:`run_duration`: a --duration's), one every (L - 2 r)/|v| + t_c."""
    _, v = _draw(p)
    gap = (p.side - 2 * p.radius) / np.abs(v) + p.contact_time
    return np.floor(run_duration(p) / gap) + 1


def _duration(p: GasPressureParams) -> float:
    """The run's length (s): two of the slowest particle's periods on the wall x = L (every
    particle touches it within its first period and again a period later)."""
    return float(2 * _periods(p).max() + 2 * p.contact_time)


def _speed_tolerance(p: GasPressureParams, dt: float) -> float:
    """Relative. Each v_j^2 changes by at most BOUNCE_ENERGY (w h)^4 a bounce, n_ij bounces:
    sum n_ij v_ij^2 over sum v_ij^2, times that."""
    _, v = _draw(p)
    weights = v**2
    return float((_bounces(p) * weights).sum() / weights.sum()) * _per_bounce(p, dt) + FLOOR


def _pressure_tolerance(p: GasPressureParams, dt: float) -> float:
    """Relative. A particle's mean force 2 m |v_x|/T scales as v_x^2, off by at most its
    x bounces' energy changes, n_x BOUNCE_ENERGY (w h)^4, and its two contacts a period
    are each t_c (w h)^4/120 long or short against T; weighted by the particles' forces."""
    _, v = _draw(p)
    forces = theory.soft_wall_forces(p.mass, v[:, 0], p.side, p.radius, p.contact_time)
    periods = _periods(p)
    each = (
        _bounces(p)[:, 0] * _per_bounce(p, dt)
        + 2 * p.contact_time * rk4_phase_error(math.pi / p.contact_time, dt) / periods
    )
    return float((forces * each).sum() / forces.sum()) + FLOOR


def _book_gap(p: GasPressureParams, dt: float) -> float:
    return 2 * abs(_soft_pressure(p) / _book_pressure(p) - 1)


#: samples :func:`_last_inside` looks at a time, from the end (a contact lasts about
#: contact_time, tens of steps)
TAIL_SAMPLES = 1024


def _last_inside(x: np.ndarray, low: float, high: float) -> int:
    """The index of the last sample with low <= x <= high, looked for from the end,
    :data:`TAIL_SAMPLES` at a time (the whole record had been read for it, 53 k samples,
    for each of the 36 coordinates: 14 ms of a run's CPU time)."""
    stop = x.size
    while stop > 0:
        start = max(0, stop - TAIL_SAMPLES)
        block = x[start:stop]
        inside = np.flatnonzero((block >= low) & (block <= high))
        if inside.size:
            return start + int(inside[-1])
        stop = start
    raise ValueError("a coordinate never left the walls")


@register
class GasPressure(System):
    name = "gas_pressure"
    title = "Gas pressure: N particles' impacts on a wall"
    section = "4.6"
    run_covers = (
        "two periods of the slowest particle between the walls, over which the pressure is averaged"
    )
    tags = ("particles", "kinetic theory", "contact")
    model_file = "particles/gas_pressure.xml"
    Params = GasPressureParams
    named_elements = ("wall_x_high",)
    notes = (
        "N spheres in a cube that do not collide with one another (an ideal gas: the "
        "walls are each slide's limits, no collisions), each bouncing between the "
        "walls. The book's point particles give $p = N m \\langle v^2 \\rangle/(3 V)$. "
        "MuJoCo's wall is a spring: "
        "frictionless and undamped here (solref $-k$ 0, $k = (\\pi/t_c)^2$ per unit mass), "
        "it holds a particle for $t_c$ at every speed, so a particle's period between hits "
        "on one wall is $2 (L - 2 r)/|v_x| + 2 t_c$: the lab grades the mean force on the "
        "wall $x = L$, over "
        "whole periods per particle, against that soft wall's exact sum, and shows the gap "
        "to the book (the spheres' size and the time in the walls, about "
        "$(2 r - t_c |v_x|)/L$ "
        "a particle) as information. The initial velocities are a seeded draw, each "
        "with its two cyclic permutations, so $\\sum v_x^2 = \\sum v^2/3$ exactly ($N$ a "
        "multiple of 3)."
    )
    quantities = (
        Quantity(
            "wall_pressure",
            "Pa",
            "mean force on the wall $x = L$ over $L^2$, whole periods per particle",
            "relative",
            _pressure_tolerance,
            "each bounce off a wall changes $v^2$ by at most $0.035 (\\omega h)^4$ "
            "($\\omega = \\pi/t_c$; RK4 through the contact's kinks, the worst of 32 "
            "touch-down phases, measured) and lasts $t_c (\\omega h)^4/120$ long or short: "
            "a particle's $2 m |v_x|/T$ is off by at most $n_x$ such bounces plus two "
            "contacts' share of $T$, weighted by the particles' forces; a bound, x1",
        ),
        Quantity(
            "mean_square_speed",
            "m^2/s^2",
            "$\\langle v^2 \\rangle$ over the particles at the end of the run (free flight)",
            "relative",
            _speed_tolerance,
            "each bounce changes $v_j^2$ by at most $0.035 (\\omega h)^4$ of it (measured, "
            "the worst touch-down phase): $\\sum n_{ij} v_{ij}^2 / \\sum v_{ij}^2$ "
            "bounces' worth over the run; a bound, x1",
        ),
        Quantity(
            "book_pressure",
            "Pa",
            "the same pressure against the book's $N m \\langle v^2 \\rangle/(3 V)$",
            "relative",
            _book_gap,
            "the soft wall's exact sum $\\sum m v_x^2/((L - 2 r) + t_c |v_x|)/L^2$ against "
            "$N m \\langle v^2 \\rangle/(3 V)$ (the draw makes $\\sum v_x^2 = \\sum v^2/3$ "
            "exactly): the spheres' size and the time in the walls, $(2 r - t_c |v_x|)/L$ a "
            "particle to first order; x2",
            graded=False,
        ),
    )
    #: RK4's bounce error is order 4 (measured 4.27 over 4, 2, 1 times the default step)
    convergence = Convergence("wall_pressure", factors=(4.0, 2.0, 1.0), expected_order=4.0)
    overlays = (Trail("particle0", name="path", role="ball", description="one particle's path"),)
    view_plot = Plot("speed", ("particle0",), "speed of one particle")

    def check(self, p: GasPressureParams) -> None:
        if int(p.particles) % 3:
            raise InputError(
                f"particles = {int(p.particles)}: N must be a multiple of 3 (each seeded "
                "draw comes with its two cyclic permutations, which makes sum v_x^2 = "
                "sum v^2/3 exactly); use 3, 6, ..., 39"
            )
        if 2 * p.radius >= 0.5 * p.side:
            raise InputError(
                f"radius = {p.radius:g} m: the particles' diameter must be under half the "
                f"box's side L = {p.side:g} m; lower radius or raise side"
            )
        _, v = _draw(p)
        sink = float(np.abs(v).max()) * p.contact_time / math.pi
        if sink > MAX_SINK * p.radius:
            raise InputError(
                f"the fastest component times contact_time / pi = {sink:.3g} m: a particle "
                f"would sink more than {MAX_SINK:g} of its radius into a wall; lower "
                "contact_time or speed_scale, or raise radius"
            )

    def edit(self, spec: mujoco.MjSpec, p: GasPressureParams) -> None:
        import mujoco

        side, k = p.side, _stiffness(p)
        thick = WALL * side
        for axis in range(3):
            for name, at in (("low", -thick / 2), ("high", side + thick / 2)):
                # the wall drawn: a thin box outside the cube, no collisions
                pos = [side / 2] * 3
                pos[axis] = at
                size = [side / 2 + thick] * 3
                size[axis] = thick / 2
                spec.worldbody.add_geom(
                    name=f"wall_{'xyz'[axis]}_{name}",
                    type=mujoco.mjtGeom.mjGEOM_BOX,
                    pos=pos,
                    size=size,
                    contype=0,
                    conaffinity=0,
                    rgba=[0.35, 0.35, 0.38, 0.12],
                )
        for i in range(int(p.particles)):
            body = spec.worldbody.add_body(name=f"particle{i}")
            body.mass = p.mass
            body.inertia = [1e-6, 1e-6, 1e-6]
            body.explicitinertial = True
            for axis in "xyz":
                # the walls felt on this axis: the slide's limits, where the sphere's
                # surface meets a wall's inner face (module docstring: the same spring as
                # a sphere-plane contact, without the collision tests)
                joint = body.add_joint(
                    name=f"{axis}{i}",
                    type=mujoco.mjtJoint.mjJNT_SLIDE,
                    axis=[float(axis == c) for c in "xyz"],
                    limited=mujoco.mjtLimited.mjLIMITED_TRUE,
                    range=[p.radius, side - p.radius],
                )
                joint.solref_limit = [-k, 0.0]
                joint.solimp_limit = list(SOLIMP)
            body.add_geom(
                name=f"particle{i}",
                type=mujoco.mjtGeom.mjGEOM_SPHERE,
                size=[p.radius, 0, 0],
                material="ball" if i == 0 else "body",
                contype=0,
                conaffinity=0,
                mass=0,
            )
            body.add_site(name=f"particle{i}")

    def timestep(self, p: GasPressureParams) -> float:
        return p.contact_time / STEPS_PER_CONTACT

    def step_grid(self, p: GasPressureParams) -> tuple[float, int]:
        # BOUNCE_ENERGY holds for a whole number of steps per contact (measured at t_c/20,
        # /40, /80); at t_c/41.7 and t_c/38.5 the pressure's error is 8-34x its bound at
        # t_c/40 (the kinks at touch-down and release no longer fall at one phase)
        return p.contact_time, 1

    error_model_reason = (
        "its bounce's energy error 0.035 (w h)^4 was measured at t_c/20 to t_c/80 of the "
        "contact time t_c"
    )

    def error_model_steps(self, p: GasPressureParams) -> tuple[float, float]:
        return 0.0, p.contact_time / 20

    def duration(self, p: GasPressureParams) -> float:
        return _duration(p)

    def initial_states(self, data: mujoco.MjData, p: GasPressureParams) -> Iterator[None]:
        positions, velocities = _draw(p)
        data.qpos[:] = positions.ravel()
        data.qvel[:] = velocities.ravel()
        yield

    def _wall_forces(self, traj: Trajectory, p: GasPressureParams) -> np.ndarray:
        """Each particle's mean force on the wall x = L over its whole periods (N)."""
        t = traj.time
        n = int(p.particles)
        touch = p.side - p.radius
        forces = np.empty(n)
        # the particles' x and x' as rows of their own (a record's row holds every
        # coordinate: a column read alone strides over all of them, sample by sample)
        xs = np.ascontiguousarray(traj.qpos[:, 0 : 3 * n : 3].T)
        vs = np.ascontiguousarray(traj.qvel[:, 0 : 3 * n : 3].T)
        for i in range(n):
            x, v = xs[i], vs[i]
            free = x <= touch
            starts = np.nonzero(free[:-1] & ~free[1:])[0]  # last free sample before a touch
            ends = np.nonzero(~free[:-1] & free[1:])[0] + 1  # first free sample after
            if starts.size and ends.size and ends[0] < starts[0]:
                ends = ends[1:]  # (cannot happen: no particle starts in a wall)
            if starts.size < 2:
                raise ValueError(f"particle {i} touched the wall x = L fewer than twice")
            downs = t[starts] + (touch - x[starts]) / v[starts]
            bounces = starts.size - 1  # the bounces from the first touch-down to the last
            impulse = p.mass * float((v[starts[:bounces]] - v[ends[:bounces]]).sum())
            forces[i] = impulse / (downs[-1] - downs[0])
        return forces

    def _mean_square_measured(self, traj: Trajectory, p: GasPressureParams) -> float:
        """<v^2> over the particles from each coordinate's velocity at its last sample
        clear of both walls (a wall's contact changes it), m^2/s^2."""
        total = 0.0
        for j in range(traj.qpos.shape[1]):
            last = _last_inside(traj.qpos[:, j], p.radius, p.side - p.radius)
            total += float(traj.qvel[last, j]) ** 2
        return total / int(p.particles)

    def measure(self, trajectories: list[Trajectory], p: GasPressureParams) -> dict[str, float]:
        traj = trajectories[0]
        pressure = float(self._wall_forces(traj, p).sum() / p.side**2)
        return {
            "wall_pressure": pressure,
            "mean_square_speed": self._mean_square_measured(traj, p),
            "book_pressure": pressure,
        }

    def predict(self, p: GasPressureParams) -> dict[str, float]:
        return {
            "wall_pressure": _soft_pressure(p),
            "mean_square_speed": _mean_square(p),
            "book_pressure": _book_pressure(p),
        }
