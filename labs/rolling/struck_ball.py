"""A ball launched sliding: from sliding to rolling (Housner & Hudson 7.11): the declaration of
``struck_ball``; the family's shared helpers are in ``labs.rolling.common``.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np

from analytic import closed_form_cache
from analytic import rolling as theory
from labs.engine import marks
from labs.engine.errors import InputError
from labs.engine.overlays import Plot
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import FLOOR, SAFETY, roundoff
from labs.rolling.common import (
    DAMPRATIO,
    IMPRATIO,
    MAX_PENETRATION_RATIO,
    SOLIMP,
    STEPS_PER_TIMECONST,
    _check_step,
    _penetration,
    _set_contact,
    contact_accuracy_note,
)

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory


#: the ball must keep at least this fraction of its rest penetration while it slides
#: (the soft cone's push must not lift it): below it the contact flickers and hops
MIN_SLIDING_DEPTH = 0.2


#: v/v0 once a ball struck without spin rolls (rigid contact: the friction's impulse
#: m (v0 - v) = I w / r = (2/5) m v, so v = 5/7 v0; section 7.11)
RIGID_SPEED_RATIO = 5 / 7


#: the slide must last this many contact time constants, or the transition to rolling
#: (which takes a few tc) blurs the roll-start time
MIN_SLIDE_TIMECONSTS = 10.0


@dataclass(frozen=True)
class StruckParams:
    v0: float = param(
        0.1,
        unit="m/s",
        min=0.001,
        max=10.0,
        description="launch speed $v_0$ of the centre (no spin)",
    )
    radius: float = param(0.1, unit="m", min=0.01, max=0.5, description="ball radius r")
    mass: float = param(1.0, unit="kg", min=0.01, max=100.0, description="ball mass m")
    mu: float = param(
        0.01, unit="1", min=0.001, max=1.0, description="coefficient of friction $\\mu$"
    )
    g: float = param(9.81, unit="m/s^2", min=0.1, max=100.0, description="gravity g")
    contact_timeconst: float = param(
        0.01, unit="s", min=5e-4, max=0.05, description="contact time constant tc (solref[0])"
    )


#: the struck ball starts in its steady sliding state (depth included), so only the
#: roll start's switch of cone zone leaves a transient, relaxing at d B ~ 1/tc: the fits
#: keep 3 tc (a factor e^-5) away from it
STRUCK_SETTLE_TIMECONSTS = 3.0


#: depths a depth function keeps (slip, slip rate -> x): the soft start's integration
#: (:func:`_struck_soft`) asks the same point again once its lever arm's fixed point has
#: converged, and where the step's right-hand side and its roll-start event read the
#: same state: 2 682 calls for 1 504 points at the defaults, 2 712 for 1 941 and 2 472
#: for 1 292 at the study's tc x2 and x0.5; 256 keep all but one or two of the repeats
DEPTH_CACHE = 256


def _struck_depth_of_slip(p: StruckParams):
    """Depth x(slip, slip rate) while sliding, with the drift x' = dx/dv_s a_s that the
    falling slip gives it (first order: the drift's own correction is tc/t* smaller).

    The function keeps its last :data:`DEPTH_CACHE` depths: an exact cache of a pure
    function of two floats, so every depth is the one computed afresh, bit for bit
    (the keys compare as floats: a slip of -0.0, ``max(-0.0, 0.0)``, shares 0.0's entry,
    and gives the same depth, since the slip enters only through ``slip +- step`` and
    ``|a_s + B v_s|``)."""

    steady = theory.sliding_penetration_of(
        p.mu, p.g, p.contact_timeconst, DAMPRATIO, *SOLIMP, impratio=IMPRATIO
    )

    @lru_cache(maxsize=DEPTH_CACHE)
    def depth(slip: float, slip_rate: float) -> float:
        step = 1e-4 * max(p.v0, 1e-3)
        slope = (steady(slip + step, slip_rate) - steady(max(slip - step, 0.0), slip_rate)) / (
            slip + step - max(slip - step, 0.0)
        )
        return steady(slip, slip_rate, slope * slip_rate)

    return depth


@closed_form_cache(maxsize=64)
def _struck_depth_rate(p: StruckParams) -> float:
    """x' at launch: how fast the ball sinks back as its slip falls [m/s]."""
    return _depth_rate_at_launch(p, _struck_slip_rate(p))


def _depth_rate_at_launch(p: StruckParams, slip_rate: float) -> float:
    """x' = (dx/dv_s) a_s [m/s] at the launch slip v0, for the slip rate a_s [m/s^2]."""
    depth = _struck_depth_of_slip(p)
    step = 1e-4 * p.v0
    return (depth(p.v0 + step, slip_rate) - depth(p.v0 - step, slip_rate)) / (2 * step) * slip_rate


def _struck_slip_rate(p: StruckParams) -> float:
    """Rate of the slip v - w r_c while sliding: -mu g (1 + r_c^2/k^2) (7.11), on the soft
    contact's lever arm r_c = r - x/2 at the rest depth. With the rigid r instead, the
    slip is off by mu g t (r^2 - r_c^2)/k^2 = w x/2, which grows over the slide: the depth
    drifted 1e-5 of itself from its closed form by the roll start (tc 1.1 ms, r 13 mm)
    and the deceleration, through f_n = m (g + x''), was 1.4e-10 high instead of the
    x'' model's 4e-12 (measured)."""
    arm = theory.effective_radius(p.radius, _struck_rest_depth(p)) / p.radius
    return -p.mu * p.g * (1 + arm**2 / theory.INERTIA_RATIO["sphere"])


def _struck_rest_depth(p: StruckParams) -> float:
    return _penetration(p.g, p.contact_timeconst)


@closed_form_cache(maxsize=64)
def _struck_soft(p: StruckParams) -> tuple[float, float]:
    return theory.soft_roll_start(
        p.v0, p.mu, p.g, p.radius, theory.INERTIA_RATIO["sphere"], _struck_depth_of_slip(p)
    )


def _struck_ideal_ratio_gap(p: StruckParams) -> float:
    """Relative gap of the contact-aware rolling speed to the textbook's 5/7 v0."""
    return abs(_struck_soft(p)[1] / theory.rolling_speed(p.v0) - 1)


#: the contact-aware prediction carries the depth's drift to first order (the normal
#: row's damping of it, B x'); what it leaves out happens on the contact's own time
#: scale: the drift's start and the switch of cone zone at the roll start, each a few
#: tc long, a fraction of about tc/t* of the soft contact's whole effect on the lever
#: arm, x/(2r). Twice tc/t* times x/r bounds it
def _struck_tolerance(p: StruckParams, _dt: float) -> float:
    t_star = theory.roll_start_time(p.v0, p.mu, p.g)
    return 2 * p.contact_timeconst / t_star * _struck_rest_depth(p) / p.radius + FLOOR


def _deceleration_tolerance(p: StruckParams, _dt: float) -> float:
    """Relative: SAFETY x the depth's mean acceleration over the fit, over g.

    The normal force is m (g - x''), so the sliding deceleration is mu (g - x''); the
    least-squares slope of v(t) over the fit's window [t1, t2] (3 tc after launch to
    3 tc before the roll start) is a weighted mean of it, and with x'' slowly varying
    its mean is that of two parts:

    * along the slip's straight line v0 + a_s t the closed-form depth
      (:func:`_struck_depth_of_slip`) curves: (x'(t2) - x'(t1))/(t2 - t1), derivatives by
      central differences over 1e-3 of the slide;
    * the lever arm r_c = r - x/2 follows the depth, so the slip v - w r_c bends:
      s'' = 3/2 mu g r_c x'/k^2 (from w' = mu g r_c/k^2 and r_c' = -x'/2), which moves
      the depth by (dx/ds) s'' (at the window's middle).

    Measured at 0.99 of it at the defaults (1.55e-7 against 1.57e-7), at 0.9-1.04 at v0
    0.3, mu 5e-3, tc 20 ms, at v0 1, mu 2e-3 and at r 13 mm, tc 1.1 ms, where the second
    part is 85 % of the whole (1.41e-10)."""
    depth = _struck_depth_of_slip(p)
    rate = _struck_slip_rate(p)
    t_star = theory.roll_start_time(p.v0, p.mu, p.g)
    settle = STRUCK_SETTLE_TIMECONSTS * p.contact_timeconst
    start, end = settle, t_star - settle
    step = 1e-3 * t_star

    def depth_rate(t: float) -> float:
        ahead = depth(p.v0 + rate * (t + step), rate)
        behind = depth(p.v0 + rate * (t - step), rate)
        return (ahead - behind) / (2 * step)

    along_line = (depth_rate(end) - depth_rate(start)) / (end - start)
    middle = 0.5 * (start + end)
    slope = depth_rate(middle) / rate  # dx/ds
    arm = theory.effective_radius(p.radius, _struck_rest_depth(p))
    inertia = theory.INERTIA_RATIO["sphere"] * p.radius**2
    bend = slope * 1.5 * p.mu * p.g * arm * depth_rate(middle) / inertia
    return SAFETY * abs(along_line + bend) / p.g + FLOOR


def _early_depth(p: StruckParams, time: float) -> float:
    """The depth [m] a few tc after launch: the closed form at the slip v0 + a_s t, with the
    slip's rate on the lever arm r - x/2 of the launch depth (the rest depth's arm, right
    for the slide as a whole, made the slip off by mu g t (r_c0^2 - r_c^2)/k^2: a depth
    error growing as t, 1.8e-7 at 3 tc for v0 = 1 m/s, mu = 2e-3)."""
    rate = _launch_slip_rate(p)
    return _struck_depth_of_slip(p)(p.v0 + rate * time, rate)


def _launch_slip_rate(p: StruckParams) -> float:
    """The slip's rate -mu g (1 + r_c^2/k^2) [m/s^2] (7.11) on the lever arm r_c = r - x/2
    of the launch depth x (the one :meth:`StruckBall.initial_states` sets)."""
    launch = _struck_depth_of_slip(p)(p.v0, _struck_slip_rate(p))
    arm = theory.effective_radius(p.radius, launch) / p.radius
    return -p.mu * p.g * (1 + arm**2 / theory.INERTIA_RATIO["sphere"])


def _launch_transient(p: StruckParams, time: float) -> float:
    """Relative: what is left at ``time`` [s] of the launch state's offset from the slide's
    steady depth, |delta(t)|/x.

    The ball is launched at the steady depth and sinking rate of the slip rate on the
    rest depth's lever arm (:func:`_struck_slip_rate`, :meth:`StruckBall.initial_states`);
    the depth the prediction follows (:func:`_early_depth`) is that of the launch depth's
    arm (the cone's push lifts it, so its arm is longer), a slip rate faster by
    mu g (r_c^2 - r_c0^2)/k^2, whose steady depth and rate differ from the launch state's
    by delta_0 = x_launch - x_steady and delta'_0. The offsets relax through the normal
    row, x'' + d B x' + d^2 K x = 0
    (B = 2/(dmax tc), K = 1/(dmax tc zeta)^2): critically damped at zeta = 1, with
    omega = d/(dmax tc zeta),

        delta(t) = (delta_0 + (delta'_0 + omega delta_0) t) exp(-omega t).

    Measured against a run launched at the launch arm's own state (the difference of the
    two depths): 0.94-1.07 of it at 3 tc at the defaults, at seed 957's failing point (1.07)
    with tc x2 and mu x2 (delta_0/x 2.0e-6, 1.4e-7, 1.2e-6; delta'_0 tc/delta_0 -0.61 to
    -0.63; omega tc 0.947). At that point (v0 0.170 m/s, r 29 mm, mu 2.85e-3, tc 2.63 ms)
    it is 9.7e-9 of the depth at the read time, which the quasi-static terms (1.1e-9)
    left out: the run was 7.5e-10 below the closed form once launched consistently."""
    depth = _struck_depth_of_slip(p)
    steady_rate = _launch_slip_rate(p)
    steady = depth(p.v0, steady_rate)
    offset = depth(p.v0, _struck_slip_rate(p)) - steady
    offset_rate = _struck_depth_rate(p) - _depth_rate_at_launch(p, steady_rate)
    tau = SOLIMP[1] * p.contact_timeconst * DAMPRATIO
    omega = theory.impedance(steady, *SOLIMP) / tau
    left = (offset + (offset_rate + omega * offset) * time) * np.exp(-omega * time)
    return abs(left) / steady


def _sliding_depth_tolerance(p: StruckParams, _dt: float) -> float:
    """Relative: SAFETY x what the quasi-static depth leaves out, 5 tau^2 |x''|/(d^2 x).

    The normal row obeys x''/d + B x' + K d x = (its load and the cone's push); the
    closed form (:func:`_struck_depth_of_slip`) keeps B x' to first order: it neglects
    the row's inertia x''/d and the drift's own correction, B (B/K') x'' = (4/d) x''
    (B = 2/tau, K' = K d = d/tau^2, tau = dmax tc). Together 5 x''/d over the row's
    stiffness K': 5 tau^2 x''/d^2 (x'' of the closed-form depth along the slip's line,
    at the sample where it is read). Measured 0.53-1.2 of it over 11 points (tc 5-20 ms,
    mu 0.005-0.02, v0 0.05-0.3, r 0.05-0.1, g 3-9.81): 7.9e-6 against 9.2e-6 at the
    defaults, 1.7e-4 against 1.8e-4 at mu = 0.02, which the old literal 1e-4 failed.
    Where the slide is long against tc that term is small and two more count: the slip's
    bend as the arm follows the depth, (dx/ds) s'' t^2/2 at the read time, and the
    resolution of r - z, a difference of heights near r (4 eps r/x: the all-minimum
    corner's depth is 2.8 nm). Margins 2.3-32 over 8 points. A long slide at low
    friction adds the launch state's transient (:func:`_launch_transient`): at seed 957's
    point (mu 2.85e-3, 2 000 tc of slide) it is the whole error, 9.7e-9 against the other
    terms' 1.1e-9 (tolerance 5.65e-9 without it, 5.46e-8 with it: margin 5.6)."""
    depth = _struck_depth_of_slip(p)
    rate = _struck_slip_rate(p)
    t_star = theory.roll_start_time(p.v0, p.mu, p.g)
    read = StruckBall._depth_time(p)
    step = 0.02 * t_star

    def at(t: float) -> float:
        return depth(p.v0 + rate * t, rate)

    centre = max(read, step)
    curvature = abs(at(centre + step) - 2 * at(centre) + at(centre - step)) / step**2
    x = at(read)
    d = theory.impedance(x, *SOLIMP)
    tau = SOLIMP[1] * p.contact_timeconst
    inertia = 5 * tau**2 * curvature / (d * d * x)
    # the slip bends as the lever arm follows the depth, s'' = 3/2 mu g r_c x'/k^2
    # (see _deceleration_tolerance), (dx/ds) s'' t^2/2 by the read time
    slope = (at(centre + step) - at(centre - step)) / (2 * step) / rate  # dx/ds
    arm = theory.effective_radius(p.radius, x)
    k2 = theory.INERTIA_RATIO["sphere"] * p.radius**2
    bend = abs(slope * 1.5 * p.mu * p.g * arm * slope * rate / k2) * read**2 / 2 / x
    # the launch state's offset from the steady depth, relaxing through the normal row
    transient = _launch_transient(p, read)
    # the depth r - z is a difference of heights near r: resolved to a few eps r
    return SAFETY * (inertia + bend + transient + roundoff(1, p.radius / x)) + FLOOR


def _slip_end(t: np.ndarray, v: np.ndarray, settle: float) -> float:
    """When the ball stops sliding [s], read from its velocity alone.

    While it slides the centre decelerates at a steady rate, once it rolls it keeps its
    speed: the roll start is the first time after the start's settling that the
    acceleration dv/dt (central differences) rises past the midpoint of its median over
    the first and the last ``settle`` seconds of the run's settled part.
    """
    acceleration = np.gradient(v, t)
    settled = t >= settle
    early = acceleration[settled & (t <= 2 * settle)]
    late = acceleration[t >= t[-1] - settle]
    if early.size < 3 or late.size < 3:
        raise ValueError("the run is too short to see both the slide and the roll")
    midpoint = 0.5 * (float(np.median(early)) + float(np.median(late)))
    rising = np.flatnonzero(settled & (acceleration > midpoint))
    if rising.size == 0:
        raise ValueError("the ball never stops sliding within the run")
    return float(t[rising[0]])


@register
class StruckBall(System):
    name = "struck_ball"
    view_plot = Plot("speed", ("ball",), "speed of the ball")
    title = "A ball launched sliding: from sliding to rolling"
    section = "7.11"
    tags = ("rolling", "contact", "friction", "rigid body")
    model_file = "rolling/struck_ball.xml"
    Params = StruckParams
    integrator = "implicitfast"
    named_elements = ("ball", "floor", "ball_pos", "ball_vel", "ball_angvel")
    notes = (
        "Textbook: Coulomb friction $\\mu m g$ slows the centre ($v = v_0 - \\mu g t$) and "
        "spins the ball up until $v = \\omega r$, at $t = 2 v_0/(7 \\mu g)$, with "
        "$v = 5 v_0/7$ (angular momentum "
        "about the contact line is kept). MuJoCo: on the elliptic cone's surface the "
        "sliding force is exactly $\\mu$ times the normal force, so the deceleration is the "
        "textbook's; but the soft cone also pushes a sliding contact apart, by "
        "$\\mu |B v_s|$ ($B = 2/(d_{max} t_c)$, $v_s$ the slip speed): the ball rides higher "
        "while it slides (its depth is $1.08 \\times 10^{-4}$ m at rest, "
        "$8.6 \\times 10^{-5}$ m at the launch here) and spins up on a longer lever arm "
        "$r - x/2$. Where $\\mu v_0$ exceeds $g \\frac{1 - d}{d} d_{max} t_c/2 = 0.52 t_c$ "
        "(SI units) the ball leaves the plane and hops (2 m/s at $\\mu = 0.2$ and "
        "$t_c = 10$ ms: 76 N "
        "of normal force whenever it touches, airborne in between); the lab refuses from "
        "$0.41 t_c$ (under 20% of the rest depth left). Since the slide must also last many "
        "$t_c$, $t^* = 2 v_0/(7 \\mu g) \\gg t_c$, $\\mu$ itself must be small: the default "
        "is a ball on ice, $\\mu = 0.01$. The contact-aware prediction (the "
        "textbook's equations with the slip-dependent depth, integrated) matches the "
        "roll-start time to $4 \\times 10^{-6}$ and the rolling speed to $2 \\times 10^{-6}$; "
        "the gaps to the textbook are $+7.3 \\times 10^{-4}$ (time) and "
        "$-2.9 \\times 10^{-4}$ (speed, about $(2/7) x/r$), shrinking as $t_c^2$ "
        "(with an order-1 part from the push that the ladder keeps small). $3 t_c$ after "
        "launch the depth sits $7.9 \\times 10^{-6}$ off its quasi-static closed form: the "
        "normal row's inertia and the drift's own correction, $5 \\tau^2 x''/d^2$ "
        "($9.2 \\times 10^{-6}$), which the tolerance carries (it grows as $\\mu^4$: "
        "$1.7 \\times 10^{-4}$ at $\\mu = 0.02$)."
    ) + contact_accuracy_note(STEPS_PER_TIMECONST)
    quantities = (
        Quantity(
            "deceleration",
            "m/s^2",
            "slope of v(t) while the ball slides, against $\\mu g$",
            "relative",
            _deceleration_tolerance,
            "Coulomb's $\\mu f_n$ holds exactly on the cone's surface and "
            "$f_n = m (g - x'')$: the fitted slope is $\\mu (g - \\langle x'' \\rangle)$, "
            "$\\langle x'' \\rangle = (x'(t_2) - x'(t_1))/(t_2 - t_1) + (dx/ds)\\, s''$: the "
            "closed-form depth along the slip's line over the fit's window, and the slip's "
            "bend $s'' = \\tfrac{3}{2} \\mu g r_c x'/k^2$ as the lever arm $r - x/2$ "
            "follows the depth; x SAFETY",
        ),
        Quantity(
            "roll_start_time",
            "s",
            "when slip ends: the sliding line $v_0 - \\mu g t$ meets the rolling speed",
            "relative",
            _struck_tolerance,
            "what the contact-aware model leaves out lasts a few tc (the drift's start, "
            "the zone switch at the roll start): $2 t_c/t^*$ of $x/r$",
        ),
        Quantity(
            "rolling_speed",
            "m/s",
            "speed of the centre once rolling",
            "relative",
            lambda p, dt: (
                (1 - theory.rolling_speed(1.0))
                / theory.rolling_speed(1.0)
                * _struck_tolerance(p, dt)
            ),
            "the roll-start time's, carried through $v = v_0 - \\mu g t^*$: "
            "$\\delta v/v = (v_0/v - 1)\\, \\delta t^*/t^* = \\tfrac{2}{5}\\, \\delta t^*/t^*$",
        ),
        Quantity(
            "sliding_depth",
            "m",
            "penetration r - z 3 tc after launch, pushed up by the sliding cone",
            "relative",
            _sliding_depth_tolerance,
            "the middle-zone closed form at the slip $v_0 + a_s t$ keeps the normal row's "
            "damping of the drift, $B x'$, to first order: it leaves out the row's inertia "
            "$x''/d$ and the drift's own correction $(B^2/K') x'' = (4/d) x''$, together "
            "$5 \\tau^2 x''/(d^2 x)$ ($\\tau = d_{max} t_c$; measured 0.53 to 1.2 of it); "
            "plus the slip's bend as the arm follows the depth, $(dx/ds)\\, s'' t^2/2$, and "
            "the heights' round-off $4 \\epsilon r/x$; x SAFETY",
        ),
        Quantity(
            "speed_ratio",
            "1",
            "$v / v_0$ once rolling, against the textbook's 5/7",
            "relative",
            lambda p, dt: 1.2 * _struck_ideal_ratio_gap(p) + FLOOR,
            "informational: the gap to the ideal is the soft contact's (lever arm "
            "r - x/2; the rolling speed is graded against the contact-aware closed form); "
            "the closed form's gap, x1.2, for scale. Its convergence as $t_c^2$ is the "
            "graded check",
            graded=False,
        ),
    )
    convergence = Convergence(
        "speed_ratio", factors=(2.0, 1.0, 0.5), expected_order=2.0, parameter="contact_timeconst"
    )

    def check(self, p: StruckParams) -> None:
        rest = _struck_rest_depth(p)
        launch = theory.sliding_penetration(
            p.v0,
            _struck_slip_rate(p),
            p.mu,
            p.g,
            p.contact_timeconst,
            DAMPRATIO,
            *SOLIMP,
            impratio=IMPRATIO,
        )
        if launch < MIN_SLIDING_DEPTH * rest:
            raise InputError(
                f"mu = {p.mu:g} and v0 = {p.v0:g} m/s are too much for the soft contact "
                f"(contact_timeconst = {p.contact_timeconst:g} s): MuJoCo's cone pushes a "
                f"sliding ball up by mu (2 v_slip/(dmax tc)), which leaves "
                f"{max(launch, 0) / rest:.0%} of its rest depth (at least "
                f"{MIN_SLIDING_DEPTH:.0%} needed); the ball would hop. Lower mu or v0, or "
                "lengthen contact_timeconst"
            )
        slide = theory.roll_start_time(p.v0, p.mu, p.g)
        if slide < MIN_SLIDE_TIMECONSTS * p.contact_timeconst:
            raise InputError(
                f"the slide lasts {slide:.3g} s, less than {MIN_SLIDE_TIMECONSTS:g} contact "
                f"time constants ({p.contact_timeconst:g} s): the roll start would be "
                "blurred by the contact's own response; raise v0 or lower mu"
            )
        if rest > MAX_PENETRATION_RATIO * p.radius:
            raise InputError(
                f"contact_timeconst = {p.contact_timeconst:g} s is too soft for radius = "
                f"{p.radius:g} m: the ball would sink {rest:.3g} m; shorten the time constant"
            )

    def edit(self, spec: mujoco.MjSpec, p: StruckParams) -> None:
        spec.option.gravity = [0.0, 0.0, -p.g]
        _set_contact(spec, ("floor", "ball"), p.contact_timeconst, p.mu)
        ball = spec.geom("ball")
        ball.size = [p.radius, 0, 0]
        ball.mass = p.mass
        marks.fit_band(spec, "ball_band", p.radius)

    def timestep(self, p: StruckParams) -> float:
        return p.contact_timeconst / STEPS_PER_TIMECONST

    def default_accuracy(self, p: StruckParams) -> float:
        """The soft contact's closed-form gap to the textbook's rigid contact for the
        convergence quantity: what the contact time constant costs (the step does not
        set it)."""
        return _struck_ideal_ratio_gap(p)

    def duration(self, p: StruckParams) -> float:
        return 2.0 * theory.roll_start_time(p.v0, p.mu, p.g) + 40 * p.contact_timeconst

    def initial_states(self, data: mujoco.MjData, p: StruckParams) -> Iterator[None]:
        depth = _struck_depth_of_slip(p)(p.v0, _struck_slip_rate(p))
        joint = data.joint("ball")
        joint.qpos[:3] = [0.0, 0.0, p.radius - depth]
        # the steady slide's state: launched at v0, sinking back as the slip falls
        joint.qvel[:3] = [p.v0, 0.0, -_struck_depth_rate(p)]
        yield

    @staticmethod
    def _depth_time(p: StruckParams) -> float:
        """The sample nearest the settling time at the default step: where the depth is
        read (the run reads it at the sample nearest that time, :meth:`measure`)."""
        dt = p.contact_timeconst / STEPS_PER_TIMECONST
        return round(STRUCK_SETTLE_TIMECONSTS * p.contact_timeconst / dt) * dt

    def measure(self, trajectories: list[Trajectory], p: StruckParams) -> dict[str, float]:
        traj = trajectories[0]
        _check_step(traj.timestep, p.contact_timeconst)
        t = traj.time
        v = traj.sensor("ball_vel")[:, 0]
        settle = STRUCK_SETTLE_TIMECONSTS * p.contact_timeconst
        switch = _slip_end(t, v, settle)
        sliding = (t >= settle) & (t <= switch - settle)
        rolling = t >= switch + 2 * settle
        if np.count_nonzero(sliding) < 10 or np.count_nonzero(rolling) < 10:
            raise ValueError("too few samples in the sliding or rolling phase")
        slope, intercept = np.polyfit(t[sliding], v[sliding], 1)
        speed = float(np.mean(v[rolling]))
        # the sample nearest the settling time (the first one at or after it was off by
        # a sample where the times' round-off put the settling sample just below it:
        # x' dt, 2.6e-4 of the depth at tc 1.1 ms)
        read = int(np.argmin(np.abs(t - settle)))
        return {
            "deceleration": float(-slope),
            "roll_start_time": float((intercept - speed) / -slope),
            "rolling_speed": speed,
            "sliding_depth": float(p.radius - traj.sensor("ball_pos")[read, 2]),
            "speed_ratio": speed / p.v0,
            # when the depth was read: its closed form is evaluated there (predict_measured)
            "depth_time": float(t[read]),
        }

    def predict_measured(self, p: StruckParams, measured: Mapping[str, float]) -> dict[str, float]:
        """The sliding depth's closed form at the time the run read it (the sample
        nearest 3 tc, which a --timestep other than the default moves)."""
        return self.predict(p) | {"sliding_depth": _early_depth(p, measured["depth_time"])}

    def predict(self, p: StruckParams) -> dict[str, float]:
        t_star, speed = _struck_soft(p)
        return {
            "deceleration": p.mu * p.g,
            "roll_start_time": t_star,
            "rolling_speed": speed,
            "sliding_depth": _early_depth(p, self._depth_time(p)),
            "speed_ratio": RIGID_SPEED_RATIO,
        }

    def predict_study(self, p: StruckParams, measured: Mapping[str, float]) -> float:
        """The study's speed ratio alone: a rung's prediction (its own contact time
        constant) does not integrate the soft contact's sliding phase (_struck_soft),
        which only the run's other quantities need. The rung's tolerance does: the speed
        ratio's scale is 1.2 x the soft contact's gap to 5/7 at the rung's tc
        (:func:`_struck_ideal_ratio_gap`), about 0.1 s of CPU a rung (the three soft
        starts of a validation 0.30-0.32 s, load 16)."""
        return RIGID_SPEED_RATIO
