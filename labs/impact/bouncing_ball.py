"""Bouncing ball: MuJoCo's coefficient of restitution (Housner & Hudson 4.4): the declaration
of ``bouncing_ball``; the family's shared helpers are in ``labs.impact.common``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import impact as theory
from labs.engine import extrema, measure
from labs.engine.errors import InputError
from labs.engine.overlays import Ghost, Trail, Vector
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import BOUND, FLOOR, SAFETY, rk4_phase_error, roundoff
from labs.impact.common import (
    IMPEDANCE,
    START_OVERLAP,
    ContactParams,
    _aligned,
    _release_on_grid,
    aligned_timestep,
    check_contact,
    check_depth,
    kink_error,
    set_contact,
    stiffness_damping,
)

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory


@dataclass(frozen=True)
class BallParams(ContactParams):
    impact_speed: float = param(
        2.0,
        unit="m/s",
        min=0.2,
        max=10.0,
        description="speed $v_0$ at the first touch-down (a drop from $h_0 = v_0^2/(2 g)$)",
    )
    bounces: float = param(
        4.0, unit="1", min=2.0, max=8.0, description="number of bounces followed", integer=True
    )
    g: float = param(9.81, unit="m/s^2", min=1.0, max=30.0, description="gravity g")
    #: twice the family's 96: every touch-down after the first falls inside a step, an
    #: O(h) error on each exit speed ((b + d g/v) h/6 RMS, :func:`_rk4_bounces`): at 96 the
    #: last apex's tolerance (SAFETY x that error model) was 3.2 %, at 192 it is 1.5 %
    steps_per_contact: float = param(
        192.0,
        unit="1",
        min=1.0,
        max=2000.0,
        description="timesteps per t_c (at least 30: a shorter contact is not resolved)",
    )


BALL_RADIUS = 0.05


#: the second case's impact speed, as a fraction of the first's
SLOW = 0.5


#: the largest g / (sqrt(k) v) of a bounce the lab follows: beyond it gravity during the
#: contact dominates and the ball soon stops bouncing (it rests in the soft floor)
MAX_LOAD_RATIO = 0.25


def _ball_sequence(p: BallParams, speed: float) -> theory.BounceSequence:
    """The case's bounces as simulated: the first impact starts START_OVERLAP deep at
    t = 0 (:meth:`BouncingBall.initial_states`), and the prediction starts there too: the
    ball skips START_OVERLAP / v of the contact and leaves faster by about
    (b - (1 - d) g/v) START_OVERLAP / v, relative (1.43e-9 at e 0.669, t_c 1.19 ms,
    v 0.514 m/s, g 1.13: left out, the bounce interval erred 1.33e-9 against 3.92e-10)."""
    k, b = stiffness_damping(p)
    return theory.bounce_sequence(
        speed, int(p.bounces), k, b, impedance=IMPEDANCE, g=p.g, start_depth=-START_OVERLAP
    )


def _ball_response(p: BallParams, speed: float) -> theory.ContactResponse:
    k, b = stiffness_damping(p)
    return theory.contact_response(
        speed, k, b, impedance=IMPEDANCE, load=p.g, start_depth=-START_OVERLAP
    )


def _ball_first_tolerance(p: BallParams, dt: float, speed: float, release: bool = True) -> float:
    """RK4 over the contact, SAFETY (w h)^4/120 of the impact speed (over e v), and
    round-off over the contact's N steps, 4 eps N (the exit speed is a sample of the
    velocity N steps after the touch-down's, each step rounding it by up to 4 eps; at
    1077 steps a contact RK4 is below 1e-15, the error was 1.8e-13 against FLOOR's 1e-10),
    plus (``release``) the kink term when the release is not on the grid: left out of what
    is read before the release (the deepest overlap) or at it (the lift-off time)."""
    response = _ball_response(p, speed)
    k, _ = stiffness_damping(p)
    steps = math.ceil(response.contact_time / dt)
    tolerance = (SAFETY * rk4_phase_error(math.sqrt(k), dt) + roundoff(steps)) / (
        response.restitution
    )
    if release and not _release_on_grid(response, dt):
        if response.force_at_release == 0:
            tolerance += _release_kink(p, dt, response)
        elif _aligned(response.force_time, dt):
            # a jump on a step boundary: RK4's last stage may see it on or off
            tolerance += kink_error(p, dt, speed, p.g)
        else:
            tolerance += _release_jump(p, dt, response)
    return tolerance


def release_kink_weight(theta: float) -> float:
    """RK4's excess impulse from a force that ramps to zero at theta h inside its step
    (0 <= theta < 1), over |df/dt| h^2 (1): the force |r| (theta h - t) before, 0 after,
    has the exact impulse |r| h^2 theta^2/2; RK4's stages at 0, h/2, h/2, h (weights
    (1, 2, 2, 1)/6) give |r| h^2 theta/6 before the mid stages, |r| h^2 (5 theta/6 - 1/3)
    after: theta/6 - theta^2/2 or 5 theta/6 - 1/3 - theta^2/2, between -1/24 (theta 1/2)
    and 1/72, zero on the grid and at theta 1/3 and 2/3. The exit is slower by it (the
    force pushes the ball out): matched to MuJoCo's slow-case exit within 1.4 % at three
    points (theta 0.356, 0.678, 0.370; errors 1.1e-6 to 2.5e-5)."""
    if theta < 0.5:
        return theta / 6 - theta**2 / 2
    return 5 * theta / 6 - 1 / 3 - theta**2 / 2


def _release_kink(p: BallParams, dt: float, response: theory.ContactResponse) -> float:
    """Relative, on the exit speed of an impact that starts on the step grid (each case's
    first) and whose force ends with a kink inside a step: SAFETY x (|release_kink_weight|
    at the release's own theta, known from the start, + w h/24, the next order the
    stages' own positions add, 0.4-1.4 % of the weight measured) x |df/dt| h^2 / v_out.
    Later releases' thetas follow the flights: they keep the bound, kink_error."""
    k, _ = stiffness_damping(p)
    theta = math.fmod(response.force_time / dt, 1.0)
    weight = abs(release_kink_weight(theta)) + math.sqrt(k) * dt / 24
    return SAFETY * weight * abs(response.force_rate_at_release) * dt**2 / response.exit_speed


def release_jump_weight(theta: float) -> float:
    """RK4's excess impulse from a force that drops to zero at theta h inside its step
    (0 < theta < 1), over F h: the stages at 0, h/2, h/2, h see it (1, 2, 2, 1)/6 until
    theta, 1/6 + 4/6 [theta > 1/2] for the exact theta: 1/6 - theta, or 5/6 - theta after
    the mid stages; within +-1/3 (common.JUMP_FRACTION), zero at 1/6 and 5/6."""
    return 1 / 6 - theta if theta < 0.5 else 5 / 6 - theta


def _release_jump(p: BallParams, dt: float, response: theory.ContactResponse) -> float:
    """Relative, on the exit speed of an impact that starts on the step grid and whose
    overlap ends inside a step while the force f still pushes (a light damper under a
    load: the slow case at e 0.90, t_c 37 ms, g 6.1 erred 3.62e-4 against the model's
    3.42e-4 at theta 0.486): SAFETY x ((|release_jump_weight| + w h/3) f h, the jump at
    its own theta with the step's position share, + (|release_kink_weight| + w h/24)
    |df/dt| h^2, the slope that ends with it, df/dt = -b (f - g) - k v) / v_out."""
    k, b = stiffness_damping(p)
    wh = math.sqrt(k) * dt
    theta = math.fmod(response.force_time / dt, 1.0)
    jump = response.force_at_release
    slope = -b * (jump - p.g) - k * response.release_speed
    impulse = (abs(release_jump_weight(theta)) + wh / 3) * jump * dt + (
        abs(release_kink_weight(theta)) + wh / 24
    ) * abs(slope) * dt**2
    return SAFETY * impulse / response.exit_speed


def _duration_tolerance(p: BallParams, dt: float) -> float:
    """Relative, on the first contact's duration (touch-down to the Hermite lift-off): the
    exit state's RK4 error, twice the first impact's tolerance without its release term
    (the release on the grid costs nothing; a jump of the force f as the overlap ends, a
    light damper under a load, moves the lift-off only through the position of the
    step's end sample, h^2 (a_1 + a_2 + a_3)/6: exact when the jump is on a step boundary,
    as the default step puts it, and off by at most f h^2/2 inside a step, which over the
    exit speed and the duration is added then)."""
    response = _ball_response(p, p.impact_speed)
    tolerance = 2 * _ball_first_tolerance(p, dt, p.impact_speed, release=False)
    if response.force_at_release > 0 and not _aligned(response.force_time, dt):
        tolerance += (
            response.force_at_release * dt**2 / 2 / response.exit_speed / response.contact_time
        )
    return tolerance


#: the quartic through five samples at s = -2 .. 2 (in steps) misses a function between
#: the middle ones by at most max|prod (s - s_i)| / 5! = 1.40625/120 of h^5 |x^(5)|
QUARTIC_REMAINDER = 1.40625 / 120


def _depth_tolerance(p: BallParams, dt: float) -> float:
    """Relative, on the first impact's deepest overlap, read on the quartic through the
    five samples about the deepest one: RK4's error over the contact (the first impact's
    tolerance) plus SAFETY x the quartic's remainder, QUARTIC_REMAINDER (r h)^5 of the
    depth, r = max(sqrt(k), b) the contact's fastest rate (the oscillator's |lambda| =
    sqrt(k) under-damped; its fast root, below b, over-damped). The release comes after
    the deepest point: its kink or jump is not in this."""
    k, b = stiffness_damping(p)
    rate = max(math.sqrt(k), b)
    first = _ball_first_tolerance(p, dt, p.impact_speed, release=False)
    return first + SAFETY * QUARTIC_REMAINDER * (rate * dt) ** 5


def touchdown_weight(theta: float) -> float:
    """RK4's excess of a force switched on at theta h inside its step (0 <= theta < 1),
    over F h (1): its stages at 0, h/2, h/2, h, weights (1, 2, 2, 1)/6, see the force at
    the stages after the touch-down, (4/6 if theta < 1/2) + 1/6, against the exact
    1 - theta: theta - 1/6 before the mid stages, theta - 5/6 after; between -1/3 and
    +1/3."""
    return theta - 1 / 6 if theta < 0.5 else theta - 5 / 6


def touchdown_crossing(theta: float) -> float:
    """The Hermite crossing's error at a touch-down at theta h inside its step, over
    F h^2 (1), F the force per unit mass that switches on there (:func:`touchdown_weight`).

    The step starts on the free parabola and ends with RK4's update: the force's share of
    the position h^2 (a_1 + a_2 + a_3)/6 = F h^2/3 and of the velocity F h 5/6 before the
    mid stages (theta < 1/2), 0 and F h/6 after. The cubic Hermite through the step's ends
    (weights h01 = 3 theta^2 - 2 theta^3 on the end value, h h11 = h (theta^3 - theta^2)
    on its slope) is off the parabola at theta h by h01 x the first plus h11 x the second:
    the crossing moves by that over the impact speed."""
    position, velocity = (1 / 3, 5 / 6) if theta < 0.5 else (0.0, 1 / 6)
    return (3 * theta**2 - 2 * theta**3) * position + (theta**3 - theta**2) * velocity


#: the largest |touchdown_crossing| over the step: 1/16, just before theta = 1/2
CROSSING_MAX = max(abs(touchdown_crossing(i / 4096)) for i in range(4096))


@dataclass(frozen=True)
class Rk4Bounces:
    """RK4's error on the bounces after the first (:func:`_rk4_bounces`)."""

    height: float  #: on the last apex height, relative (1)
    interval: float  #: on the last touch-down time (s)


def _rk4_bounces(p: BallParams, dt: float) -> Rk4Bounces:
    """RK4's error on the bounces after the first, from the touch-downs inside a step.

    Every touch-down after the first (which is on the grid) falls inside a step, where
    the contact force per unit mass switches on at F = b v + d g: RK4's stages take
    F h w(theta) more impulse than the exact (:func:`touchdown_weight`, the touch-down at
    theta h in its step), so the ball leaves (b + d g/v) h w(theta) slower, relative
    (with the simulation's own theta this matched MuJoCo's per-bounce exit speed to
    0.3-7 % at h, h/2, h/4 of the defaults, errors 2e-4 to 1.8e-3). The thetas cannot be
    predicted: each follows the flights before it, and a 3e-5 error in one exit speed
    (1.5 % of its shift) moves the next touch-down by 0.05 h, across theta = 0 where w
    jumps by 1/3 (the defaults' third touch-down). Taken as independent and uniform over
    the step, w has mean 0 and RMS 1/6 (uniform over [-1/6, 1/3] and [-1/3, 1/6]), so
    each bounce's shift s_j has RMS sigma_j = (b + d g/v_j) h/6, and the shifts add (a
    relative shift of one exit carries into every later one): the last exit's RMS is
    sqrt(sum sigma_j^2), the last apex's twice it. A shift at bounce j moves every later
    flight 2 v/g up to the last touch-down by its share: sigma_j times their sum L_j.
    SAFETY x the root sum of squares covers even every theta at its worst (|w| = 1/3 =
    2 sigma_j's share each: 2 m sigma against SAFETY sqrt(m) sigma) for up to
    SAFETY^2/4 = 6.25 equal bounces; the shifts shrink less than the speeds (b h is the
    larger part), and the lab follows at most 7.

    Left out, per bounce, relative to v: the force's ramp k v (t - t_d) after the
    touch-down, a kink RK4 misses by at most (w h)^2/24 (the quadrature of a unit slope
    ending in a step: -1/24 at worst), and the step's position error, w h of the
    velocity's share (x k/w), w h (F h/3)/v: added in full."""
    k, b = stiffness_damping(p)
    wh = math.sqrt(k) * dt
    n = int(p.bounces)
    seq = _ball_sequence(p, p.impact_speed)
    speeds = seq.impact_speeds  # the impact at j is the exit of j - 1
    flights = [2 * float(v) / p.g for v in speeds[1:]]  # after impacts 0 .. n - 2
    variance = left = time_variance = time_left = 0.0
    for j in range(1, n):
        jump = (b + IMPEDANCE * p.g / float(speeds[j])) * dt
        sigma, residual = jump / 6, wh * jump / 3 + wh**2 / 24
        variance += sigma**2
        left += residual
        later = sum(flights[j : n - 1])  # the flights after bounce j, to the last touch-down
        time_variance += (sigma * later) ** 2
        time_left += residual * later
    return Rk4Bounces(
        height=2 * (math.sqrt(variance) + left),
        interval=math.sqrt(time_variance) + time_left,
    )


def _ball_sequence_tolerance(p: BallParams, dt: float) -> float:
    """Relative, on the last apex height: SAFETY x (RK4's signed shift of it from the
    touch-downs inside a step, :func:`_rk4_bounces`, + what that model leaves out), plus
    twice the first impact's tolerance (height ~ v^2) and each later release's kink."""
    rk4 = _rk4_bounces(p, dt)
    seq = _ball_sequence(p, p.impact_speed)
    kinks = sum(kink_error(p, dt, v, p.g) for v in seq.impact_speeds[1:])
    first = _ball_first_tolerance(p, dt, p.impact_speed)
    return SAFETY * rk4.height + 2 * (first + kinks)


def _interval_tolerance(p: BallParams, dt: float) -> float:
    """Relative, on the first-to-last touch-down time: SAFETY x (RK4's shift of the last
    touch-down from the touch-downs inside a step, :func:`_rk4_bounces`, + what that
    model leaves out), plus each exit's own tolerance (the first impact's, each later
    release's kink) carried by every later flight 2 v/g, and the last touch-down's
    Hermite crossing across the step it falls in, (b + d g/v) h^2 max|C|
    (:data:`CROSSING_MAX`, a bound; at 2 bounces, where it is the whole error: 3.9e-9 s,
    1.39e-8 of the interval, against the bound's 1.5e-8 s), over the interval; plus the floor."""
    seq = _ball_sequence(p, p.impact_speed)
    flights = [2 * float(v) / p.g for v in seq.impact_speeds[1:]]  # after impacts 0 .. n - 2
    shares = _ball_first_tolerance(p, dt, p.impact_speed) * sum(flights)
    for j, v in enumerate(seq.impact_speeds[1:-1], start=1):
        shares += kink_error(p, dt, float(v), p.g) * sum(flights[j:])
    # the last touch-down is read by a Hermite crossing across the step it falls in
    _, b = stiffness_damping(p)
    last = float(seq.impact_speeds[-1])
    crossing = (b + IMPEDANCE * p.g / last) * dt**2 * CROSSING_MAX
    interval = float(seq.touchdown_times[-1])
    return (SAFETY * _rk4_bounces(p, dt).interval + shares + crossing) / interval + FLOOR


@register
class BouncingBall(System):
    name = "bouncing_ball"
    title = "Bouncing ball: MuJoCo's coefficient of restitution"
    section = "4.4"
    tags = ("impact", "core", "contact")
    model_file = "impact/ball.xml"
    Params = BallParams
    integrator = "RK4"
    named_elements = ("ball", "floor", "ball_pos", "ball_vel")
    overlays = (
        Trail("ball", name="ball_path", role="ball", description="the ball's centre"),
        Ghost(
            "ideal_ghost",
            qpos="analytic_qpos",
            role="marker",
            opacity=0.35,
            description="the textbook's ball: instantaneous impacts with the asked e",
        ),
        Vector(
            "velocity",
            at="ball",
            kind="sensor",
            sensor="ball_vel",
            scale=0.05,
            unit="m/s",
            description="the ball's velocity; 1 m/s draws 5 cm",
        ),
    )
    notes = (
        "Textbook: an instantaneous impact with $e = v_{out} / v_{in}$, bounce heights "
        "$h_n = e^{2n} h_0$, touch-downs $2 e^n v_0 / g$ apart. MuJoCo: a spring-dashpot "
        "contact that cannot pull; its $e$ depends on the damping ratio alone, "
        "$e = \\exp(-(\\zeta/\\sqrt{1 - \\zeta^2}) (\\pi - 2 \\arcsin\\zeta))$ ($\\zeta < 1$), "
        "so the lab asks for $e$ and solves for $\\zeta$ ($e = 0.7$: $\\zeta = 0.1222$; the "
        "textbook spring-dashpot formula $\\exp(-\\zeta \\pi/\\sqrt{1 - \\zeta^2})$ would "
        "give 0.679). Where the soft contact parts from "
        "the ideal: (1) gravity acts during the contact and the contact ends when the "
        "force reaches zero, so $e$ is lower for slow impacts (0.6963 at 2 m/s and 0.6930 "
        "at 1 m/s for $e = 0.7$, $t_c = 10$ ms) and the heights fall a little faster than "
        "$e^{2n}$; "
        "(2) the contact lasts about $t_c$ (10.07 ms at 2 m/s), added to every flight; (3) "
        "the ball sinks into the floor (5.3 mm at 2 m/s) and rests $1 - d$ = 1 % of $g / k$ "
        "deep; the heights are measured from the touching position, where the contact "
        "starts, so the sinking does not bias them. Bounces after the first touch down "
        "between steps, which costs RK4 an $O(h)$ error bounded in the tolerances."
    )
    quantities = (
        Quantity(
            "restitution",
            "1",
            "e of the first impact at $v_0$ (exit / impact speed)",
            "relative",
            lambda p, dt: _ball_first_tolerance(p, dt, p.impact_speed),
            "RK4 on the contact oscillator, $5 (\\omega h)^4/120$; release on a step boundary "
            "(else + $|df/dt|\\, h^2/8v$)",
        ),
        Quantity(
            "restitution_slow",
            "1",
            "e of the first impact at $v_0/2$",
            "relative",
            lambda p, dt: _ball_first_tolerance(p, dt, SLOW * p.impact_speed),
            "RK4 on the contact, plus 5 x the release kink inside a step at its own "
            "$\\vartheta$ (known: the case starts on the grid), "
            "$(|K(\\vartheta)| + \\omega h/24) |df/dt|\\, h^2/v$, $|K| \\le 1/24$",
        ),
        Quantity(
            "gravity_shift",
            "1",
            "e at $v_0$ minus the e asked (gravity during the contact; 0 for the ideal impact)",
            "absolute",
            lambda p, dt: p.restitution * _ball_first_tolerance(p, dt, p.impact_speed),
            "the restitution's tolerance, in absolute terms",
        ),
        Quantity(
            "max_penetration",
            "m",
            "deepest overlap of the first impact",
            "relative",
            _depth_tolerance,
            "RK4's error over the contact (the restitution's tolerance), plus 5 x the "
            "remainder of the quartic through the five samples about the deepest, "
            "$(1.41/120) (r h)^5$, $r = \\max(\\sqrt{k}, b)$",
        ),
        Quantity(
            "contact_duration",
            "s",
            "first contact, touch-down to lift-off",
            "relative",
            _duration_tolerance,
            "lift-off from the Hermite crossing ($O(h^4)$); the exit state's RK4 error, x2 "
            "(a force jump at the lift-off moves it by at most $f h^2/2$ of position)",
        ),
        Quantity(
            "height_ratio",
            "1",
            "apex after the last bounce over $h_0 = v_0^2/(2g)$",
            "relative",
            lambda p, dt: _ball_sequence_tolerance(p, dt),
            "RK4 at each touch-down inside a step (the force jumps on by $F = b v + d g$: "
            "its stages take $F h\\, w(\\vartheta)$ more impulse, $w$ between $-1/3$ and "
            "$1/3$, RMS $1/6$ over the step's $\\vartheta$): the exits' shifts added in "
            "quadrature, x2 on the apex, plus the kink RK4 misses on the force's ramp "
            "$(\\omega h)^2/24$ and the step's position error $\\omega h$ of the shift; "
            "x5, plus 2 x (the first impact's tolerance and each release's kink "
            "$|df/dt|\\, h^2/8$). "
            f"{BOUND} where each later touch-down falls in its step follows the flights "
            "before it and cannot be predicted: x5 the RMS covers every phase at its worst "
            "(up to 6 bounces), so a run whose touch-downs fall near $w = 0$ errs 100x or "
            "more below it (313x at one of 34 seeded points, 2.3-25x at the others)",
        ),
        Quantity(
            "textbook_gap",
            "1",
            "height ratio / $e^{2n}$ - 1: the distance to the ideal $h_n = e^{2n} h_0$",
            "absolute",
            lambda p, dt: (
                _ball_sequence_tolerance(p, dt)
                * _ball_sequence(p, p.impact_speed).apex_heights[-1]
                / theory.ideal_bounce_heights(1.0, p.restitution, int(p.bounces))[-1]
                * p.g
                * 2
                / p.impact_speed**2
            ),
            "the soft contact's gap to the rigid ideal (the height ratio's own "
            "measurement over $e^{2n}$): the height ratio's tolerance over $e^{2n}$",
            graded=False,
        ),
        Quantity(
            "bounce_interval",
            "s",
            "first to last touch-down",
            "relative",
            _interval_tolerance,
            "each exit's shift from RK4's touch-down inside a step (RMS $(b + d g/v) h/6$) "
            "moves every later flight $2 v/g$ to the last touch-down: added in quadrature, "
            "plus the terms it leaves out in full, x5; plus the exits' own tolerances carried "
            "by the later flights and the last touch-down's Hermite crossing across its "
            "step, $(b + d g/v) h^2/16$; over the interval, plus the floor. "
            f"{BOUND} the touch-downs' phases in their steps are not predicted: the RMS x5 "
            "and the crossing's largest $|C| = 1/16$ cover every phase at its worst, so a "
            "run whose touch-downs fall near $w = 0$, $C = 0$ errs 100x or more below it "
            "(112x, 208x, 964x at three of 34 seeded points, 2.6-36x at the others)",
        ),
    )
    #: 4, 2, 1 times the default step (the last rung is the run): order 3.95 at 192 steps
    #: per t_c (at 96: 3.902, local slopes 3.87, 3.94, errors 3.1e-6, 2.2e-7, 1.4e-8; a
    #: rung at 8 x the old step left the asymptotic range, slope 3.67 there)
    convergence = Convergence("restitution", factors=(4.0, 2.0, 1.0), expected_order=4.0)

    def check(self, p: BallParams) -> None:
        check_contact(p)
        for speed in (p.impact_speed, SLOW * p.impact_speed):
            try:
                _ball_sequence(p, speed)
            except ValueError:
                raise InputError(
                    f"impact_speed = {p.impact_speed:g} m/s: the ball stops bouncing within "
                    f"{int(p.bounces)} bounces (g (1 - d) / k and the release overlap are "
                    "comparable to its flight); raise impact_speed or restitution"
                ) from None
        check_depth(
            _ball_response(p, p.impact_speed).max_penetration, BALL_RADIUS / 2, "ball and floor"
        )
        k, _ = stiffness_damping(p)
        last = _ball_sequence(p, SLOW * p.impact_speed).impact_speeds[-1]
        load = p.g / (math.sqrt(k) * last)
        if load > MAX_LOAD_RATIO:
            raise InputError(
                f"impact_speed / bounces: the last bounce lands at {last:.3g} m/s, where "
                f"gravity during the contact, g / (sqrt(k) v) = {load:.2f}, exceeds "
                f"{MAX_LOAD_RATIO:g}: the ball is nearly resting, not bouncing; fewer "
                "bounces, a faster drop or a stiffer contact"
            )

    def edit(self, spec: mujoco.MjSpec, p: BallParams) -> None:
        spec.option.gravity = [0.0, 0.0, -p.g]
        set_contact(spec, p, ("ball", "floor"))
        floor = spec.geom("floor")
        floor.condim = 1
        floor.friction = [0.0, 0.0, 0.0]

    def timestep(self, p: BallParams) -> float:
        return aligned_timestep(p, _ball_response(p, p.impact_speed).force_time)

    def step_grid(self, p: BallParams) -> tuple[float, int]:
        # an --accuracy step keeps the reference impact's release on a step boundary, in
        # a multiple of 8 steps, as the default's does (aligned_timestep)
        return _ball_response(p, p.impact_speed).force_time, 8

    def duration(self, p: BallParams) -> float:
        # up to the apex after the last bounce, for both cases
        ends = []
        for speed in (p.impact_speed, SLOW * p.impact_speed):
            seq = _ball_sequence(p, speed)
            last = theory.contact_response(
                seq.impact_speeds[-1], *stiffness_damping(p), impedance=IMPEDANCE, load=p.g
            )
            ends.append(seq.touchdown_times[-1] + last.contact_time + 1.5 * last.exit_speed / p.g)
        return max(ends)

    def initial_states(self, data: mujoco.MjData, p: BallParams) -> Iterator[None]:
        for speed in (p.impact_speed, SLOW * p.impact_speed):
            data.joint("ball").qpos[2] = BALL_RADIUS - START_OVERLAP
            data.joint("ball").qvel[2] = -speed
            yield

    def analytic_qpos(self, p: BallParams, t: np.ndarray) -> np.ndarray:
        """The ideal ball of the first case (lands at t = 0 with v0, bounces with the asked
        e, no contact time) as the free joint's qpos, (n, 7)."""
        t = np.asarray(t, dtype=float)
        qpos = np.zeros((t.size, 7))
        qpos[:, 2] = BALL_RADIUS + theory.ideal_ball_height(t, p.impact_speed, p.restitution, p.g)
        qpos[:, 3] = 1.0
        return qpos

    def _bounces(self, traj: Trajectory, p: BallParams) -> dict[str, np.ndarray]:
        """Per bounce: impact and exit speeds from the flight invariant v^2 + 2 g z (exact
        for RK4 on a parabola), touch-down and lift-off times (Hermite crossings)."""
        z = traj.sensor("ball_pos")[:, 2] - BALL_RADIUS
        vz = traj.sensor("ball_vel")[:, 2]
        downs = np.concatenate([[0.0], measure.crossings(traj.time, z, vz, direction=-1)])
        ups = measure.crossings(traj.time, z, vz, direction=+1)
        n = int(p.bounces)
        if ups.size < n or downs.size < n:
            raise ValueError(f"saw {ups.size} lift-offs, {downs.size} touch-downs, want {n}")
        # the samples in flight, by index; the clock increases, so the last sample in
        # flight before a time and the first after one are found by bisection (where
        # a mask of every sample had been made twice a bounce: 27 k samples a case)
        flight = np.flatnonzero(z > 0)
        impact, exit_ = [], []
        for j in range(n):
            if j == 0:
                impact.append(-vz[0])
            else:
                # the last flight sample with t < downs[j]
                before = np.searchsorted(flight, np.searchsorted(traj.time, downs[j])) - 1
                if before < 0:
                    raise IndexError(f"no sample in flight before touch-down {j}")
                k = flight[before]
                impact.append(math.sqrt(vz[k] ** 2 + 2 * p.g * z[k]))
            # the first flight sample with t > ups[j]
            k = flight[np.searchsorted(flight, np.searchsorted(traj.time, ups[j], side="right"))]
            exit_.append(math.sqrt(vz[k] ** 2 + 2 * p.g * z[k]))
        # the deepest overlap on the quartic through the five samples about the deepest
        # one (the deepest sample alone misses it by up to (w h)^2/8: 2.4e-5 of it at
        # the defaults, 1.6e-5 measured, 7e-9 where the minimum fell on a sample)
        first = slice(0, int(np.searchsorted(traj.time, ups[0], side="right")))  # t <= ups[0]
        _, lowest = extrema.extrema(traj.time[first], z[first], kind="min")
        if lowest.size == 0:
            raise ValueError("the first contact has no interior deepest point")
        return {
            "impact": np.array(impact),
            "exit": np.array(exit_),
            "downs": downs[:n],
            "ups": ups[:n],
            "depth": float(-np.min(lowest)),
        }

    def measure(self, trajectories: list[Trajectory], p: BallParams) -> dict[str, float]:
        fast = self._bounces(trajectories[0], p)
        slow = self._bounces(trajectories[1], p)
        e_fast = fast["exit"][0] / fast["impact"][0]
        height_ratio = float(fast["exit"][-1] ** 2 / fast["impact"][0] ** 2)
        ideal = p.restitution ** (2 * int(p.bounces))
        return {
            "restitution": e_fast,
            "restitution_slow": slow["exit"][0] / slow["impact"][0],
            "gravity_shift": e_fast - p.restitution,
            "max_penetration": fast["depth"],
            "contact_duration": float(fast["ups"][0]),
            "height_ratio": height_ratio,
            "textbook_gap": height_ratio / ideal - 1,
            "bounce_interval": float(fast["downs"][-1] - fast["downs"][0]),
        }

    def predict(self, p: BallParams) -> dict[str, float]:
        first = _ball_response(p, p.impact_speed)
        slow = _ball_response(p, SLOW * p.impact_speed)
        seq = _ball_sequence(p, p.impact_speed)
        height_ratio = float(seq.apex_heights[-1] * 2 * p.g / p.impact_speed**2)
        return {
            "restitution": first.restitution,
            "restitution_slow": slow.restitution,
            "gravity_shift": first.restitution - p.restitution,
            "max_penetration": first.max_penetration,
            "contact_duration": first.contact_time,
            "height_ratio": height_ratio,
            "textbook_gap": height_ratio / p.restitution ** (2 * int(p.bounces)) - 1,
            "bounce_interval": float(seq.touchdown_times[-1]),
        }
