"""Two beads pulled inward on a freely spinning rod: the rod spins up, H is kept.

Housner & Hudson 6.4 (the moment of momentum of a system of particles), with 7.10's
rotation about a fixed axis. A rod turns freely on a vertical hinge; two beads, released
at rest on it at r0 while it turns at w0, are pulled inward by springs. The springs and
the rod's push on the beads are internal forces with no moment about the axis: the
moment of momentum H = (I_rod + 2 m r^2) w stays constant, so as the beads move in the
rod spins up, w = H/(I_rod + 2 m r^2), and spins down again as they swing back out.

Measured: MuJoCo's own moment of momentum (``subtreeangmom`` of the rod), the book's
I w from the measured radius and spin, the fastest spin and the innermost radius (each
read on the 5-point polynomial at the extrema, ``labs.engine.extrema``), and the period
of the beads' in-and-out motion (the crossings of the middle radius).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import closed_form_cache
from analytic import masses_on_spinning_rod as theory
from labs.engine import measure
from labs.engine.errors import InputError
from labs.engine.extrema import extrema
from labs.engine.overlays import Plot, Trail, Vector
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import (
    DEFAULT_ACCURACY,
    FLOOR,
    SAFETY,
    default_steps,
    rk4_timestep,
    run_duration,
    step_meeting,
)

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory

#: the rod's half length (m): the beads must stay on it
ROD_HALF_LENGTH = 0.6


@dataclass(frozen=True)
class RodParams:
    rod_inertia: float = param(
        0.02, unit="kg m^2", min=0.001, max=1.0, description="the rod's I_rod about its axis"
    )
    bead_mass: float = param(0.5, unit="kg", min=0.01, max=10.0, description="each bead's m")
    stiffness: float = param(
        20.0, unit="N/m", min=0.1, max=1000.0, description="each bead's spring k"
    )
    rest_radius: float = param(
        0.05, unit="m", min=0.0, max=0.5, description="the radius r_s the springs pull toward"
    )
    start_radius: float = param(
        0.5,
        unit="m",
        min=0.05,
        max=ROD_HALF_LENGTH,
        description="the beads' release radius $r_0$, at rest on the rod",
        state=True,
    )
    spin: float = param(
        2.0,
        unit="rad/s",
        min=0.1,
        max=20.0,
        description="the rod's spin $\\omega_0$ at release",
        state=True,
    )
    cycles: float = param(
        3,
        unit="1",
        min=2,
        max=30,
        description="in-and-out cycles of the beads simulated",
        state=True,
        integer=True,
        run_length=True,
    )


def _outward_limit(p: RodParams) -> float:
    """The spin (rad/s) above which the centrifugal pull beats the springs at release."""
    return math.sqrt(
        p.stiffness * (p.start_radius - p.rest_radius) / (p.bead_mass * p.start_radius)
    )


def _args(p: RodParams) -> tuple[float, ...]:
    return (p.rod_inertia, p.bead_mass, p.stiffness, p.rest_radius, p.start_radius, p.spin)


#: the two closed forms the step, the duration, the tolerances and the prediction all
#: read (13 evaluations of the innermost radius a run, each a root search), kept per
#: parameter point: a run of 838 steps spent 9x its rollout's time in them
@closed_form_cache(maxsize=64)
def _innermost(p: RodParams) -> float:
    return theory.innermost_radius(*_args(p))


def _fastest_spin(p: RodParams) -> float:
    return theory.spin_rate(p.rod_inertia, p.bead_mass, p.start_radius, p.spin, _innermost(p))


@closed_form_cache(maxsize=64)
def _radial_period(p: RodParams) -> float:
    return theory.radial_period(*_args(p))


#: the in-and-out period errs by up to 4.1 times the spin's estimate (measured at the
#: points tried: rest_radius 0.2 m, spin 3 rad/s, where the spin-up is only 2.3 and the
#: radial motion, at sqrt(k/m + 3 w^2), is faster than the spin): carried beside SAFETY
PERIOD_FACTOR = 2.0


def _rk4_error(p: RodParams, dt: float) -> float:
    """RK4's error on this motion, relative, as an estimate: its frequency error
    $(\\omega h)^4/120$ at the largest spin $\\omega_{max}$, where the beads pass the
    innermost point, or at the springs' own rate sqrt(k/m) where the beads' radial
    oscillation is the faster motion (a stiff spring and a slow spin: the spin's estimate
    alone then misses it, by 1e3 at seeded points): (h^2 (k/m + w_max^2))^2/120. This
    part is bounded (it returns each cycle: at the defaults the same over 30 cycles as
    over 3); the order-5 part that stays at each innermost pass is
    :func:`_rk4_pass_drift`."""
    rate2 = p.stiffness / p.bead_mass + _fastest_spin(p) ** 2
    return (rate2 * dt**2) ** 2 / 120


def _passes(p: RodParams) -> float:
    """The beads' passes of the innermost point in the run: its length over the in-and-out
    period (3.25 at the defaults)."""
    return run_duration(p) / _radial_period(p)


def _rk4_pass_drift(p: RodParams, dt: float) -> float:
    r"""RK4's secular loss at the innermost passes, relative, as an estimate: its energy
    loss on an oscillation at rate w is $(w h)^6/72$ a step; the beads turn at the
    innermost point in about $1/w$ at the fast rate $w^2 = k/m + \omega_{max}^2$, so each
    pass leaves $(w h)^5/72$ (order 5: H and the spin peaks gain it pass after pass while
    the $h^4$ part returns each cycle), times the passes: $n (w h)^5/72$. Measured
    (the rise of H(t) at the outermost points, pass after pass, an $h^5$ term at h and
    h/2): 1.12 of it at seed 901 of the hunt (29 cycles, the beads within 0.023 r0 of the
    axis, 1.96e-7 a pass), 0.80 at seed 902 (21 cycles), 0.44-0.65 at three of the
    lab's test points and 0.012-0.08 at the defaults and two others, where the bounded
    part is the larger."""
    rate = math.sqrt(p.stiffness / p.bead_mass + _fastest_spin(p) ** 2)
    return _passes(p) * (rate * dt) ** 5 / 72


def _estimate(p: RodParams, dt: float) -> float:
    """The H and spin estimate: the bounded part (:func:`_rk4_error`) and the passes'
    drift (:func:`_rk4_pass_drift`); the default step meets the target on it."""
    return _rk4_error(p, dt) + _rk4_pass_drift(p, dt)


def _tolerance(p: RodParams, dt: float) -> float:
    return SAFETY * _estimate(p, dt) + FLOOR


def _mean_estimate(p: RodParams, dt: float) -> float:
    r"""The estimate of the mean of the spin's peaks: the k-th peak (k = 0 .. n-1, the
    first half a cycle in) errs by b + d (k + 1/2), b the bounded part
    (:func:`_rk4_error`) and d the drift a pass leaves ((w h)^5/72, :func:`_rk4_pass_drift`
    over the passes), so their mean by b + d n/2: the drift at the run's middle, half the
    run's (n/2 of the n passes). Measured (a line fitted through the peaks at h and h/2,
    ten points: the defaults, the lab's test points, seeds 901 and 902 of the hunt, 30
    cycles at three of them): b = -0.33 to -1.33 of its estimate, always below the
    prediction; d = -1.58 to +0.62 of its estimate, of either sign. Where d > 0 (H gains
    at each pass and outweighs the turning point's move) the two parts cancel in the mean
    at some step: at seed 901 (29 peaks) b = -2.25e-7, d n/2 = +2.32e-7 at the default
    step, the mean 7.0e-9 (the tolerance 437x it), at h/2 -1.48e-8 and +0.75e-8 (17x).
    The tolerance takes both parts' sizes: d's sign is the orbit's, not modelled."""
    return _rk4_error(p, dt) + 0.5 * _rk4_pass_drift(p, dt)


def _mean_tolerance(p: RodParams, dt: float) -> float:
    return SAFETY * _mean_estimate(p, dt) + FLOOR


def _energy_leverage(p: RodParams) -> float:
    """How far an error in the energy moves the innermost radius, relative:
    $E/(r_{min} |F_r|)$, from $E = H^2/(2 I(r)) + k (r - r_s)^2$ solved at $r_{min}$,
    $F_r = dE/dr = -2 m r H^2/I^2 + 2 k (r - r_s)$ there (a relative error e in E moves
    $r_{min}$ by $e E/F_r$). 1.45 at the defaults; 11.1 where the beads come within
    0.023 r0 of the axis (seed 901 of the hunt), where the barrier's slope $F_r$ is small
    against E. H's own leverage, $(H^2/I)/(r |F_r|)$, is left out: RK4's errors in E
    and H are tied (a phase error of the bead's orbit moves both), and measured they
    cancel in part: at seed 901 H's error alone (2.25 x the estimate) would move
    $r_{min}$ 3x as far as measured."""
    r = _innermost(p)
    inertia = theory.moment_of_inertia(p.rod_inertia, p.bead_mass, r)
    h = theory.angular_momentum(p.rod_inertia, p.bead_mass, p.start_radius, p.spin)
    slope = -2 * p.bead_mass * r * h**2 / inertia**2 + 2 * p.stiffness * (r - p.rest_radius)
    return theory.energy(*_args(p)) / (r * abs(slope))


def _rk4_spring_drift(p: RodParams, dt: float) -> float:
    """RK4's loss of the springs' oscillation energy over the run, relative: RK4's
    amplification on an oscillation at rate w is $1 - (w h)^6/144$ a step, so the energy
    falls $(w h)^6/72$ a step; at the springs' rate $w^2 = k/m$ (the radial motion the
    whole cycle, where the spin is slow) over the run's N steps: $N (k h^2/m)^3/72$. It
    grows with the run: at seed 902 of the hunt (k/m 1.73, spin 0.1 rad/s, 21 cycles,
    2357 steps) the innermost radius was off 0.74 of it at h and h/2 and at 5 cycles
    (an h^5 drift, 4.2x over 4.2x the cycles); at the defaults 1/200 of the bounded
    error."""
    return default_steps(p, dt) * (p.stiffness / p.bead_mass * dt**2) ** 3 / 72


def _innermost_tolerance(p: RodParams, dt: float) -> float:
    return (
        SAFETY * (max(1.0, _energy_leverage(p)) * _rk4_error(p, dt) + _rk4_spring_drift(p, dt))
        + FLOOR
    )


def _period_tolerance(p: RodParams, dt: float) -> float:
    return PERIOD_FACTOR * SAFETY * _rk4_error(p, dt) + FLOOR


@register
class MassesOnSpinningRod(System):
    name = "masses_on_spinning_rod"
    title = "Beads pulled inward on a spinning rod: the spin-up that keeps H"
    section = "6.4, 7.10"
    tags = ("system of particles", "moment of momentum", "course", "conservative")
    model_file = "particle_systems/masses_on_spinning_rod.xml"
    Params = RodParams
    named_elements = (
        "rod",
        "spin",
        "bead1",
        "bead2",
        "slide1",
        "slide2",
        "axis",
        "spin_rate",
        "radius1",
        "radius2",
        "radial_speed1",
        "angular_momentum",
    )
    notes = (
        "A rod turns freely on a vertical hinge; two beads, released at rest on it at "
        "$r_0$ while it turns at $\\omega_0$, are pulled inward by springs toward $r_s$. "
        "Springs and rod push the beads along the rod: internal forces with no moment "
        "about the axis, so $H = (I_{rod} + 2 m r^2)\\omega$ is kept (6.4) and the rod "
        "spins up as the beads move in (at the defaults from 2 to 16.7 rad/s at 0.111 m), "
        "down as they swing back out. The innermost radius is where energy and H leave "
        "the beads no radial speed: $E = H^2/(2 I(r)) + k (r - r_s)^2$."
    )
    quantities = (
        Quantity(
            "momentum_drift",
            "1",
            "largest $|H(t) - H(0)|/H(0)$ of MuJoCo's moment of momentum about the axis",
            "absolute",
            _tolerance,
            "RK4's frequency error $h^4 (k/m + \\omega_{max}^2)^2/120$ at the largest spin "
            "and the springs' rate, where the beads pass innermost (bounded: it returns "
            "each cycle), plus RK4's energy loss $(w h)^5/72$ left at each of the n passes "
            "of the innermost point ($w^2 = k/m + \\omega_{max}^2$: a drift, 1.96e-7 a pass "
            "near the axis), x5",
        ),
        Quantity(
            "moment_times_spin",
            "1",
            "largest $|I(t)\\omega(t) - I(0)\\omega(0)|/(I(0)\\omega(0))$, "
            "$I = I_{rod} + 2 m r^2$ from the measured radius: the book's $I\\omega$ = const",
            "absolute",
            _tolerance,
            "as the momentum: the same H, written with the book's moment of inertia",
        ),
        Quantity(
            "fastest_spin",
            "rad/s",
            "the rod's largest spin: $H/(I_{rod} + 2 m r_{min}^2)$, the mean of its peaks",
            "relative",
            _mean_tolerance,
            "RK4's frequency error $h^4 (k/m + \\omega_{max}^2)^2/120$ at the largest spin "
            "and the springs' rate, plus the passes' drift at the run's middle, "
            "$(n/2)(w h)^5/72$ (the mean of n peaks $b + d(k + 1/2)$ is $b + d n/2$), x5 "
            "(the 5-point read of the peak adds $0.012 (\\omega h)^5$, far less). The two "
            "parts cancel where the drift's sign is the prediction's side: at seed 901 of "
            "the hunt (29 peaks) $-2.25 \\times 10^{-7}$ and $+2.32 \\times 10^{-7}$ leave "
            "$7 \\times 10^{-9}$ at the default step, 437x under it, 17x at h/2",
        ),
        Quantity(
            "spin_up",
            "1",
            "largest spin over the release spin: $I(r_0)/I(r_{min})$",
            "relative",
            _mean_tolerance,
            "as the fastest spin ($\\omega_0$ is written exactly)",
            presented=lambda p, fastest: fastest / p.spin,
        ),
        Quantity(
            "innermost_radius",
            "m",
            "the beads' smallest radius, where $E = H^2/(2 I(r)) + k (r - r_s)^2$",
            "relative",
            _innermost_tolerance,
            "as the fastest spin, $h^4 (k/m + \\omega_{max}^2)^2/120$, times the energy's "
            "leverage on the turning point $E/(r_{min} |F_r|)$ (at least 1; 1.45 at the "
            "defaults, 11 near the axis), plus RK4's loss of the springs' energy "
            "$N (k h^2/m)^3/72$ over the N steps (it grows with the run: a slow spin, a "
            "soft spring, many cycles), x5",
        ),
        Quantity(
            "radial_period",
            "s",
            "the beads' in-and-out period, $2\\int dr/\\dot r$ from $r_{min}$ to $r_0$",
            "relative",
            _period_tolerance,
            "$h^4 (k/m + \\omega_{max}^2)^2/120$ x5, x2: measured up to 4.1 times the "
            "estimate where the radial motion outruns the spin",
        ),
    )
    convergence = Convergence("fastest_spin", factors=(4.0, 2.0, 1.0, 0.5), expected_order=4.0)
    overlays = (
        Trail("bead1", name="bead1_path", role="bob", description="the first bead's path"),
        Trail(
            "bead2",
            name="bead2_path",
            role="bob_secondary",
            description="the second bead's path",
        ),
        Vector(
            "spin_vector",
            at="axis",
            kind="angular_velocity",
            body="rod",
            scale=lambda p: 0.3 / max(_fastest_spin(p), 1e-9),
            unit="rad/s",
            description="the rod's angular velocity: it grows as the beads move in; the "
            "largest drawn 0.3 m",
        ),
        Vector(
            "momentum_vector",
            at="axis",
            kind="angular_momentum",
            body="rod",
            scale=lambda p: (
                0.3 / theory.angular_momentum(p.rod_inertia, p.bead_mass, p.start_radius, p.spin)
            ),
            unit="kg m^2/s",
            description="the moment of momentum about the axis: constant, drawn 0.3 m",
        ),
    )
    view_plot = Plot("joint", ("slide1",), "the beads' radius (m)")
    #: the report's sweep: the spin-up against the release spin, from the slowest that
    #: stops the beads before the axis (2 rad/s at the defaults) to near the fastest the
    #: springs still pull inward against (6 rad/s)
    report_sweep = ("spin", 2.0, 5.5, 8)

    def check(self, p: RodParams) -> None:
        if p.rest_radius >= p.start_radius:
            raise InputError(
                f"rest_radius = {p.rest_radius:g} m must be inside start_radius = "
                f"{p.start_radius:g} m: the springs pull the beads inward"
            )
        if theory.radial_force(*_args(p)) >= 0:
            raise InputError(
                f"at spin = {p.spin:g} rad/s the centrifugal pull m w^2 r0 beats the springs' "
                f"k (r0 - r_s): the beads would slide outward; give a stiffer spring or a "
                f"slower spin (below {_outward_limit(p):.4g} rad/s)"
            )
        try:
            _innermost(p)
        except ValueError:
            raise InputError(
                "the beads would reach the axis: the spin-up is too weak to stop them before "
                "it; give a faster spin, a lighter rod_inertia or a larger rest_radius"
            ) from None

    def edit(self, spec: mujoco.MjSpec, p: RodParams) -> None:
        spec.body("rod").inertia = [p.rod_inertia] * 3
        for k in (1, 2):
            spec.body(f"bead{k}").mass = p.bead_mass
            slide = spec.joint(f"slide{k}")
            slide.stiffness = [p.stiffness, 0.0, 0.0]  # linear term only
            slide.springref = p.rest_radius

    #: the default step's target: RK4's frequency error at the fastest rate
    accuracy = DEFAULT_ACCURACY

    def convergence_at(self, p: RodParams) -> Convergence:
        """The declared ladder, not moved by the error model's slope: the model is of mixed
        order (H's bounded h^4 part and the h^5 drift left at each innermost pass), so its
        slope over the rungs sits between 4 and 5 wherever the drift counts, and the
        engine's rule would halve the ladder until the estimate fell under the floor and
        refuse the study. The fastest spin, an extreme of the swing, errs as h^5 (orders
        4.9-5.4 at every spin tried): it passes by the rule for an order above the expected
        with every rung within its tolerance (tests/test_study_orders.py)."""
        return self.convergence

    def timestep(self, p: RodParams) -> float:
        # the lab's own estimate (_estimate: RK4's frequency error at its rate
        # sqrt(k/m + w_max^2) and the passes' drift) meets the target; the frequency
        # error's step alone is the longest (the drift only shortens it)
        rate = math.sqrt(p.stiffness / p.bead_mass + _fastest_spin(p) ** 2)
        longest = rk4_timestep(rate, DEFAULT_ACCURACY)
        return step_meeting(lambda h: _estimate(p, h), DEFAULT_ACCURACY, longest * 1e-3, longest)

    def duration(self, p: RodParams) -> float:
        # a quarter cycle more, so that the last innermost point is bracketed
        return (p.cycles + 0.25) * _radial_period(p)

    def initial_states(self, data: mujoco.MjData, p: RodParams) -> Iterator[None]:
        data.joint("slide1").qpos = p.start_radius
        data.joint("slide2").qpos = p.start_radius
        data.joint("spin").qvel = p.spin
        yield

    def measure(self, trajectories: list[Trajectory], p: RodParams) -> dict[str, float]:
        traj = trajectories[0]
        spin = traj.sensor("spin_rate")
        radius = traj.sensor("radius1")
        h = traj.sensor("angular_momentum")[:, 2]
        inertia = p.rod_inertia + 2 * p.bead_mass * radius**2
        book = inertia * spin
        _, fastest = extrema(traj.time, spin, kind="max")
        _, innermost = extrema(traj.time, radius, kind="min")
        if fastest.size == 0 or innermost.size == 0:
            raise ValueError("no innermost point inside the run")
        fastest_mean, innermost_mean = float(np.mean(fastest)), float(np.mean(innermost))
        middle = 0.5 * (float(np.max(radius)) + innermost_mean)
        inward = measure.crossings(
            traj.time, radius, traj.sensor("radial_speed1"), level=middle, direction=-1
        )
        return {
            "momentum_drift": float(np.max(np.abs(h - h[0])) / abs(h[0])),
            "moment_times_spin": float(np.max(np.abs(book - book[0])) / abs(book[0])),
            "fastest_spin": fastest_mean,
            "spin_up": fastest_mean,
            "innermost_radius": innermost_mean,
            "radial_period": measure.period(inward),
        }

    def predict(self, p: RodParams) -> dict[str, float]:
        return {
            "momentum_drift": 0.0,
            "moment_times_spin": 0.0,
            "fastest_spin": _fastest_spin(p),
            "spin_up": _fastest_spin(p) / p.spin,
            "innermost_radius": _innermost(p),
            "radial_period": _radial_period(p),
        }
