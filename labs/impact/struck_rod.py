"""A hanging rod struck by a ball: the center of percussion (Housner & Hudson 7.10): the
declaration of ``struck_rod``; the family's shared helpers are in ``labs.impact.common``.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import closed_form_cache
from analytic import impact as theory
from analytic import pendulum as pendulum_theory
from labs.engine.errors import InputError
from labs.engine.overlays import Plot, Trail, Vector
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import FLOOR, SAFETY
from labs.impact.common import (
    IMPEDANCE,
    MUJOCO_SOLVER_TOLERANCE,
    SOLVER_TOLERANCE,
    START_OVERLAP,
    ContactParams,
    aligned_timestep,
    check_contact,
    check_depth,
    rk4_contact_error,
    set_contact,
    stiffness_damping,
)

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory


@dataclass(frozen=True)
class RodParams(ContactParams):
    strike_distance: float = param(
        0.5,
        unit="m",
        min=0.05,
        max=0.97,
        description="distance b from the pivot to the strike point "
        "of the reported case, along the rod",
    )
    ball_mass: float = param(0.02, unit="kg", min=0.001, max=10.0, description="ball mass")
    ball_speed: float = param(
        1.0,
        unit="m/s",
        min=0.05,
        max=10.0,
        description="ball's speed along x as it touches the rod",
    )


ROD_LENGTH, ROD_WIDTH, ROD_MASS = 1.0, 0.002, 1.0


ROD_CM = ROD_LENGTH / 2  # pivot to centre of mass


STRIKE_BALL_RADIUS = 0.01


#: the largest turn of the rod during the blow the lab accepts (rad): the arm and the
#: directions move at first order in it
MAX_ROD_TURN = 0.02


#: strike points of the sweep across the rod (fractions of its length), beside the
#: reported case and the center of percussion
SWEEP = (0.3, 0.5, 0.85, 0.95)


def _rod_inertia() -> float:
    """I_O of the 2 cm square, 1 m box about the pivot: the thin rod's m l^2/12 + m d^2
    (analytic.pendulum) plus the square section's m w^2/12."""
    return (
        pendulum_theory.rod_inertia_about_point(ROD_MASS, ROD_LENGTH, ROD_CM)
        + ROD_MASS * ROD_WIDTH**2 / 12
    )


def _rod_percussion() -> float:
    return pendulum_theory.center_of_percussion(_rod_inertia(), ROD_MASS, ROD_CM)


def _rod_strikes(p: RodParams) -> tuple[float, ...]:
    """The reported strike point, the center of percussion, then the sweep."""
    return (p.strike_distance, _rod_percussion(), *(f * ROD_LENGTH for f in SWEEP))


def _rod_scale(p: RodParams, strike: float) -> float:
    """The factor on k and b of the ball-rod contact (:func:`theory.soft_contact_scale`):
    exact inverse mass 1/m_ball + b^2/I_O, MuJoCo's approximation 1/m_ball + d^2/(3 I_O)
    (the rod's centre moves along one of three directions; measured 0.99086 for 0.99 at
    the defaults, which moves e by 1e-4)."""
    inertia = _rod_inertia()
    exact = 1 / p.ball_mass + strike**2 / inertia
    approximate = 1 / p.ball_mass + ROD_CM**2 / (3 * inertia)
    return theory.soft_contact_scale(IMPEDANCE, exact, approximate)


def _strike_response(p: RodParams, strike: float) -> theory.ContactResponse:
    """The contact along its normal at strike distance ``strike``: k and b scaled by
    MuJoCo's regularizer there (:func:`_rod_scale`)."""
    k, b = stiffness_damping(p)
    s = _rod_scale(p, strike)
    return theory.contact_response(
        p.ball_speed, s * k, s * b, impedance=IMPEDANCE, start_depth=-START_OVERLAP
    )


def _rod_response(p: RodParams) -> theory.ContactResponse:
    """The contact along its normal at the reported strike point."""
    return _strike_response(p, p.strike_distance)


def _rod_effective_mass(b: float) -> float:
    """The rod's mass as the blow at distance b sees it: I_O / b^2 (7.10)."""
    return _rod_inertia() / b**2


def _rod_ratio_tolerance(p: RodParams, dt: float, strike: float, turn: bool = True) -> float:
    """Error bound on R/P at strike distance b.

    R(t) = (m d b / I_O - 1) F(t) at every instant (the rod at rest, frictionless blow),
    and R is the trapezoid sum of the pivot sensor: its error is h^2/12 |F'(t_f) - F'(0)|
    (smooth between the jump at touch-down and the release on a step boundary); per
    unit impulse P = m_red (1 + e) v that is h^2/12 |k - b^2/(1 + e)|. P is the ball's
    momentum change (RK4's error). The rod turns by theta ~ w t_f during the blow, which
    moves R/P by :func:`_turn_shift`. ``turn``: the prediction holds that shift, and the
    tolerance its terms' sizes (the model's share of them measured 0.88 to 1.47 on the
    slope, 0.72 to 0.96 on the crossing: :func:`_slope_tolerance`,
    :func:`_percussion_tolerance`); else the shift is left in the error, bounded by the
    blow's arm moving by :func:`_rod_arm_shift`, x m d / I_O (the percussion point's R/P,
    predicted 0: there the model read 0.75 of the measured shift at the defaults, 0.995
    at a seeded point, a residual it does not explain)."""
    k, b = stiffness_damping(p)
    c = abs(ROD_MASS * ROD_CM * strike / _rod_inertia() - 1)
    quadrature = c * dt**2 / 12 * abs(k - b * b / (1 + p.restitution))
    if turn:
        first, second = _turn_terms(p, strike)
        shift = abs(first) + abs(second)
    else:
        shift = ROD_MASS * ROD_CM / _rod_inertia() * _rod_arm_shift(p, strike)
    return 2 * quadrature + (1 + c) * rk4_contact_error(p, dt) + shift + FLOOR


def _turn_terms(p: RodParams, strike: float) -> tuple[float, float]:
    """The two parts of R/P's shift as the rod turns during the blow at ``strike`` = b:
    the arm's first-order shortening, -(m d / I_O)(r + w/2) <phi>, and the turn's second
    order, +(m d / I_O) b <phi^2> (:func:`_turn_moments`; :func:`_model_line` sums them
    the same way across the strike points)."""
    slope = ROD_MASS * ROD_CM / _rod_inertia()
    phi, phi2 = _turn_moments(p, strike)
    return -slope * (STRIKE_BALL_RADIUS + ROD_WIDTH / 2) * phi, slope * strike * phi2


def _turn_shift(p: RodParams, strike: float) -> float:
    """R/P's shift by the rod's turn during the blow (1): the sum of :func:`_turn_terms`.
    Measured at a seeded point (a 2.56 kg ball at b = 0.164 m, the rod turning 0.012 rad):
    the study's errors against the textbook's R/P sat on a floor of -5.2e-6 (order 1.10 of
    2 over 4h .. h/2), this shift -5.34e-6; against R/P plus it the errors fall as h^2."""
    return sum(_turn_terms(p, strike))


def _rod_turn(p: RodParams, strike: float) -> float:
    """Bound on the rod's turn during the blow, w_after x contact time [rad]."""
    m_eff = _rod_effective_mass(strike)
    impulse = p.ball_mass * m_eff / (p.ball_mass + m_eff) * (1 + p.restitution) * p.ball_speed
    return impulse * strike / _rod_inertia() * _rod_response(p).contact_time


def _rod_arm_shift(p: RodParams, strike: float) -> float:
    """Bound on the change of the blow's arm about the pivot while the rod turns [m]: the
    blow's line passes through the ball's centre, (ball radius + w/2) off the rod's
    axis, so the arm moves by that offset x theta, plus the second-order b theta^2 / 2."""
    theta = _rod_turn(p, strike)
    return (STRIKE_BALL_RADIUS + ROD_WIDTH / 2) * theta + strike * theta**2 / 2


@closed_form_cache(maxsize=64)  # the slope's and the crossing's tolerances ask at every strike
def _turn_moments(p: RodParams, strike: float) -> tuple[float, float]:
    """The rod's turn during the blow averaged over the blow's force, (<phi>, <phi^2>) with
    <g> = int F g dt / int F dt [rad, rad^2]: with u(t) = J(t)/P the share of the impulse
    delivered by t and phi(t) = w_f int_0^t u, w_f = b P / I_O the rod's rate after the
    blow, integrating by parts gives <phi> = w_f int_0^t_f u (1 - u) dt (at most
    w_f t_f / 4, as u (1 - u) <= 1/4; w_f t_f / 8 for a half-sine blow) and <phi^2> =
    2 w_f int_0^t_f u (1 - u) phi dt. u from the contact's exact response
    (:func:`theory.free_oscillator` with MuJoCo's scaled k and b)."""
    k, b = stiffness_damping(p)
    s = _rod_scale(p, strike)
    response = _strike_response(p, strike)
    t = np.linspace(0.0, response.force_time, 2001)
    _, rate = theory.free_oscillator(-START_OVERLAP, -p.ball_speed, s * k, s * b, t)
    change = response.release_speed + p.ball_speed
    u = (rate + p.ball_speed) / change
    reduced = 1 / (1 / p.ball_mass + strike**2 / _rod_inertia())
    spin = strike * reduced * change / _rod_inertia()
    phi = spin * np.concatenate(([0.0], np.cumsum((u[1:] + u[:-1]) / 2 * np.diff(t))))
    weight = u * (1 - u)
    return (
        spin * float(np.trapezoid(weight, t)),
        2 * spin * float(np.trapezoid(weight * phi, t)),
    )


def _force_weighted_turn(p: RodParams, strike: float) -> float:
    """<phi> of :func:`_turn_moments` [rad]."""
    return _turn_moments(p, strike)[0]


def _trapezoid_error(p: RodParams, dt: float, strike: float) -> float:
    """Relative error of the trapezoid sum of the blow's force, (sum - int F)/P.

    Euler-Maclaurin over the smooth force, h^2/12 (F'(t_f) - F'(0)), plus the step in
    which the force ends at a kink, a fraction phi into it (F linear to zero there):
    the sum over that step is |F'| phi h^2 / 2 for |F'| (phi h)^2 / 2, so it adds
    |F'| h^2 phi (1 - phi) / 2. The step is aligned so that the reported strike's force
    ends on the grid (phi = 0); the other strikes' contacts are stiffer or softer by
    MuJoCo's regularizer (:func:`_rod_scale`) and end a fraction phi into a step: an
    error linear in h (phi ~ dt_f / h) which differs between strike points."""
    k, b = stiffness_damping(p)
    s = _rod_scale(p, strike)
    response = _strike_response(p, strike)
    v = p.ball_speed
    rate_start = v * (s * k - (s * b) ** 2)  # F' at touch-down: x' = -v, x'' = s b v
    rate_end = response.force_rate_at_release
    steps = response.force_time / dt
    phi = steps - np.floor(steps)
    if abs(phi - round(phi)) < 1e-6 * steps:
        phi = 0.0
    error = dt**2 / 12 * (rate_end - rate_start) + abs(rate_end) * dt**2 * phi * (1 - phi) / 2
    return error / (response.release_speed + v)


def _model_line(
    p: RodParams, dt: float, quadrature: bool = True, arm: bool = True, second: bool = False
) -> tuple[float, float]:
    """(slope [1/m], intercept) of the line fitted through the R/P values the error model
    predicts at the strike points, as :meth:`StruckRod.measure` fits the measured ones: each
    R/P is c (1 + eps) - (m d / I_O)(r + w/2) <phi> (c = m d b / I_O - 1; eps the
    trapezoid's error, :func:`_trapezoid_error`; the arm shortened by (r + w/2) phi as the
    rod turns, :func:`_force_weighted_turn`). ``second``: the turn's second-order terms
    alone, each R/P moved by (m d / I_O) b <phi^2> (:func:`_turn_moments`), the size of
    their sum: the arm's -b phi^2/2 as the blow's line turns with the face, +b phi^2 as
    the ball advances b phi with it, and the x parts of the force (cos phi) in R and P."""
    slope = ROD_MASS * ROD_CM / _rod_inertia()
    strikes = np.array(_rod_strikes(p))
    ratios = []
    for b in strikes:
        if second:
            ratios.append(slope * b * _turn_moments(p, b)[1])
            continue
        c = slope * b - 1
        r = c
        if quadrature:
            r += c * _trapezoid_error(p, dt, b)
        if arm:
            r -= slope * (STRIKE_BALL_RADIUS + ROD_WIDTH / 2) * _force_weighted_turn(p, b)
        ratios.append(r)
    fit_slope, intercept = np.polyfit(strikes, np.array(ratios), 1)
    return float(fit_slope), float(intercept)


def _crossing_shift(p: RodParams, dt: float, quadrature: bool = True, arm: bool = True) -> float:
    """The fitted line's zero crossing minus I_O/(m d) as the error model predicts it [m]:
    the crossing of :func:`_model_line`."""
    fit_slope, intercept = _model_line(p, dt, quadrature, arm)
    return float(-intercept / fit_slope - _rod_inertia() / (ROD_MASS * ROD_CM))


def _slope_shift(
    p: RodParams, dt: float, quadrature: bool = True, arm: bool = True, second: bool = False
) -> float:
    """The fitted line's slope minus m d / I_O as the error model predicts it [1/m]: the
    slope of :func:`_model_line`. The trapezoid's error enters both through its part
    common to every R/P (which scales the slope and leaves the crossing) and through its
    differences between strike points; the arm's through <phi> changing with b."""
    fit_slope, _ = _model_line(p, dt, quadrature, arm, second)
    if second:
        return fit_slope
    return fit_slope - ROD_MASS * ROD_CM / _rod_inertia()


def _slope_tolerance(p: RodParams, dt: float) -> float:
    """Relative tolerance on the fitted slope of R/P against b: SAFETY x the slope's shift
    by the trapezoid sums (:func:`_trapezoid_error`: their part common to every R/P scales
    the slope, their differences tilt it), by the arm's first-order shortening
    (r + w/2) <phi>, and by the turn's second-order terms b <phi^2>, each taken alone (a
    sum of sizes, so no cancellation sets it), over m d / I_O. RK4's error of the
    trajectory is common to R and P (both integrate the same simulated force) and leaves
    the ratio: without it the model's signed sum gave 1.00 of the measured slope error
    at the defaults at 2h, h and h/2, and 0.88 to 1.47 at 8 seeded points (5.7 kg to 6 g
    balls) at those steps (0.50 where the parts cancel: a 2.26 kg ball at h/2, the
    trapezoid's -2.4e-6 and the arm's -6.6e-7 against the second order's +4.3e-6).
    Margins (tolerance / error) 3.4 to 7.4 there, 15 and 56 at that heavy ball's h and
    h/2 (the old bound, the ratios' largest tolerance over the strike spread, was 2.4
    at the defaults and 167 to 1250 at the heavy balls)."""
    parts = (
        _slope_shift(p, dt, arm=False),
        _slope_shift(p, dt, quadrature=False),
        _slope_shift(p, dt, second=True),
    )
    return SAFETY * sum(abs(x) for x in parts) / (ROD_MASS * ROD_CM / _rod_inertia()) + FLOOR


def _percussion_tolerance(p: RodParams, dt: float) -> float:
    """Relative tolerance on the center of percussion: SAFETY x the crossing's shift by
    the arm (:func:`_force_weighted_turn`) plus that by the trapezoid sums
    (:func:`_trapezoid_error`), each taken alone (they have opposite signs at the
    defaults: +8.8e-7 m and -2.8e-7 m; summing their sizes keeps a cancellation from
    setting the tolerance), over I_O/(m d). Measured: the crossing's error was 0.55 to
    1.2 of the model's signed shift at the defaults and 7 seeded points, each at h/2, h
    and 2h (margins 5 to 27, 12.6 at the defaults); where the arm's part dominates (a
    heavy ball) the error ran 0.72 to 0.96 of it: the model over-predicts it by up to
    40 %, which the second-order terms (b <phi^2>/2, about 1 % of it) do not explain."""
    arm = abs(_crossing_shift(p, dt, quadrature=False))
    quadrature = abs(_crossing_shift(p, dt, arm=False))
    return SAFETY * (arm + quadrature) / _rod_percussion() + FLOOR


def _mass_ratio_factor(p: RodParams) -> float:
    """m M / (m + M)^2 (at most 1/4), M = I_O / b^2 the rod's effective mass at the
    reported strike: the ball's rebound v' = (m - e M)/(m + M) v moves by
    (1 + e) m v dM / (m + M)^2 when M does, and dM/M = -2 d(arm)/b. (The bound without it,
    2 (1 + e) d(arm)/b v, was 437x the error at the defaults, where the 20 g ball meets
    M = 1.33 kg: m M/(m + M)^2 = 0.0146.)"""
    m_eff = _rod_effective_mass(p.strike_distance)
    return p.ball_mass * m_eff / (p.ball_mass + m_eff) ** 2


def _rebound_tolerance(p: RodParams, dt: float) -> float:
    """Tolerance on the ball's rebound [m/s]: RK4 over the contact, and the rod's effective
    mass changing as the blow's arm moves (:func:`_mass_ratio_factor`), x v."""
    return (
        rk4_contact_error(p, dt)
        + 2
        * (1 + p.restitution)
        * _mass_ratio_factor(p)
        * _rod_arm_shift(p, p.strike_distance)
        / p.strike_distance
    ) * p.ball_speed


#: the model's degrees of freedom: the pivot's hinge and the ball's free joint
MODEL_DOFS = 7


def _mean_inertia(p: RodParams) -> float:
    """MuJoCo's meaninertia of the model, the mean of the mass matrix's diagonal at qpos0
    over its MODEL_DOFS dofs: I_O, the ball's mass (x3) and its 2/5 m r^2 (x3)."""
    ball = 3 * p.ball_mass * (1 + 0.4 * STRIKE_BALL_RADIUS**2)
    return (_rod_inertia() + ball) / MODEL_DOFS


def _solver_stop_share(p: RodParams) -> float:
    """Bound on the share of the blow's impulse P the Newton solver's stop at MuJoCo's
    default tolerance may leave unbalanced: its absolute stop leaves a generalized force of
    up to tol meaninertia nv (common.SOLVER_TOLERANCE's comment), over the force's time t_f, over P
    = m_red (v + v_release), the largest over the strike points. Measured at the lead's
    hunted point (a 1.15 g ball at 0.077 m/s, t_c 12.2 ms): the solver took the RK4
    warm start without an iteration at every step of the blow (1 Newton iteration in
    1460 steps), its gradient up to 1.6e-9 N of the 3.4e-9 it allows; R/P at the center
    of percussion moved by 5.3e-8 (0.20 of this bound, 2.65e-7; 0.08 of the effect's,
    :func:`_solver_stop_effects`), the crossing by -3.2e-8 m, the rebound by 5.7e-12 m/s."""
    force_left = MUJOCO_SOLVER_TOLERANCE * _mean_inertia(p) * MODEL_DOFS
    shares = []
    for strike in _rod_strikes(p):
        response = _strike_response(p, strike)
        reduced = 1 / (1 / p.ball_mass + strike**2 / _rod_inertia())
        impulse = reduced * (response.release_speed + p.ball_speed)
        shares.append(force_left * response.force_time / impulse)
    return max(shares)


def _solver_stop_effects(p: RodParams) -> dict[str, float]:
    """Bounds on what the default stop's residual (:func:`_solver_stop_share`, S) moves in
    each quantity, in its units: the pivot's reading carries the rod's residual, (m d / I_O)
    S per unit blow, and the blow P the ball's, which moves R/P by |R/P| S <= S, so R/P
    and the crossing (its line's slope x
    crossing, m d / I_O x I_O/(m d), is 1) move by (1 + m d / I_O) S; the least-squares
    slope of offsets each within that, by it x sum |b_i - b_mean| / sum (b_i - b_mean)^2
    over m d / I_O (relative); the rebound by S P / m <= S (1 + e) v."""
    share = _solver_stop_share(p)
    slope = ROD_MASS * ROD_CM / _rod_inertia()
    ratio = (1 + slope) * share
    offsets = np.array(_rod_strikes(p)) - np.mean(_rod_strikes(p))
    return {
        "pivot_impulse_ratio": ratio,
        "percussion_pivot_impulse": ratio,
        "center_of_percussion": ratio,
        "ratio_slope": ratio * float(np.sum(np.abs(offsets)) / np.sum(offsets**2)) / slope,
        "ball_rebound": share * (1 + p.restitution) * p.ball_speed,
    }


@register
class StruckRod(System):
    name = "struck_rod"
    view_plot = Plot("joint", ("pivot",), "the rod's angle")
    title = "A hanging rod struck by a ball: the center of percussion"
    section = "7.10"
    tags = ("impact", "core", "contact", "rigid body", "pendulum")
    model_file = "impact/rod.xml"
    Params = RodParams
    integrator = "RK4"
    named_elements = (
        "rod",
        "rod_face",
        "pivot",
        "rod_end",
        "ball",
        "pivot_force",
        "rod_rate",
        "ball_vel",
    )
    overlays = (
        Trail("ball", name="ball_path", role="ball", description="the ball's centre"),
        Trail("rod_end", name="rod_end_path", role="marker", description="the rod's end"),
        Vector(
            "ball_velocity",
            at="ball",
            kind="sensor",
            sensor="ball_vel",
            scale=0.05,
            unit="m/s",
            description="1 m/s draws 5 cm",
        ),
    )
    notes = (
        "Textbook (7.10): a blow $P$ at distance $b$ from the pivot of a body at rest gives "
        "the pivot an impulse $R = P (m d b / I_O - 1)$, zero at the center of percussion "
        "$q = I_O / (m d)$ (2/3 of a rod hung from its end); the blow is instantaneous. "
        "Here the blow is an impact of a ball through MuJoCo's soft contact, lasting about "
        "$t_c$ (10 ms) instead of an instant; the rod turns by about $5 \\times 10^{-4}$ rad "
        "meanwhile. The pivot's force is $R(t) = (m d b / I_O - 1) F(t)$ at every instant "
        "while the rod is nearly at rest, so the ratio $R/P$ is the textbook's for any "
        "blow's shape and "
        "length: the soft contact changes the impulse P, not the ratio (gravity, which "
        "would add $O(t_c^2)$, is off: the pendulum lab's center_of_percussion studies "
        "that). P itself is not the ideal one either: the ball and the rod's effective "
        "mass $I_O / b^2$ exchange it with the contact's e, as two spheres would. The "
        "pivot impulse is the trapezoid sum of the pivot's force sensor, whose $h^2$ "
        "error the convergence study follows (order 2)."
    )
    quantities = (
        Quantity(
            "pivot_impulse_ratio",
            "1",
            "R/P at the reported strike point (predicted: the textbook's $m d b/I_O - 1$ "
            "shifted by the rod's turn during the blow)",
            "absolute",
            lambda p, dt: _rod_ratio_tolerance(p, dt, p.strike_distance),
            "trapezoid $h^2/12\\, |F'(t_f) - F'(0)|$ x $|m d b/I - 1|$ (x2), RK4, and the "
            "sizes of the rod's turn terms the prediction holds (the arm's "
            "$-(m d/I)(r + w/2)\\langle\\phi\\rangle$, the second order "
            "$(m d/I)\\, b \\langle\\phi^2\\rangle$)",
        ),
        Quantity(
            "percussion_pivot_impulse",
            "1",
            "R/P when struck at the center of percussion",
            "absolute",
            lambda p, dt: _rod_ratio_tolerance(p, dt, _rod_percussion(), turn=False),
            "the quadrature term vanishes with $m d b/I - 1$; RK4, and the arm's shift "
            "$(r + w/2)\\,\\theta$ as the rod turns, x $m d/I$ (the turn's shift is left in "
            "the error here)",
        ),
        Quantity(
            "center_of_percussion",
            "m",
            "strike distance where the fitted R/P(b) line crosses zero, from all the strike points",
            "relative",
            lambda p, dt: _percussion_tolerance(p, dt),
            "the fitted line's crossing moved by the blow's arm shortening by "
            "$(r + w/2) \\langle\\phi\\rangle$ as the rod turns "
            "($\\langle\\phi\\rangle = \\omega_f \\int u (1 - u)\\, dt$) and by the "
            "trapezoid sum's error, which differs between strike points where the force "
            "ends $\\varphi$ into a step ($|F'| h^2 \\varphi (1 - \\varphi)/2$): "
            "each part's shift, x SAFETY",
        ),
        Quantity(
            "ratio_slope",
            "1/m",
            "slope of R/P against b across the strike points (textbook $m d / I_O$)",
            "relative",
            lambda p, dt: _slope_tolerance(p, dt),
            "the fitted line's slope moved by the trapezoid sums' errors (their common "
            "part $h^2/12\\, (F'(t_f) - F'(0))/P$ scales it; where the force ends "
            "$\\varphi$ into a step, $|F'| h^2 \\varphi (1 - \\varphi)/2$, they differ "
            "between strike points), by the arm's shortening "
            "$(r + w/2) \\langle\\phi\\rangle$ and by the turn's second order "
            "$b \\langle\\phi^2\\rangle$: each part's shift, x SAFETY",
        ),
        Quantity(
            "ball_rebound",
            "m/s",
            "ball's velocity after the blow at the reported point",
            "absolute",
            lambda p, dt: _rebound_tolerance(p, dt),
            "RK4 over the contact, and the rod's effective mass $M = I_O/\\mathrm{arm}^2$ "
            "changing as the arm moves by $(r + w/2)\\,\\theta$: "
            "$dv = 2 (1 + e)\\, m M/(m + M)^2\\, d\\mathrm{arm}/b\\; v$",
        ),
    )
    convergence = Convergence(
        "pivot_impulse_ratio", factors=(4.0, 2.0, 1.0, 0.5), expected_order=2.0
    )

    def check(self, p: RodParams) -> None:
        check_contact(p)
        check_depth(
            _rod_response(p).max_penetration,
            (STRIKE_BALL_RADIUS + ROD_WIDTH / 2) / 2,
            "ball and rod",
        )
        turn = max(_rod_turn(p, b) for b in _rod_strikes(p))
        if turn > MAX_ROD_TURN:
            raise InputError(
                f"ball_mass / ball_speed / contact_time: the rod would turn {turn:.3g} rad "
                f"while the ball presses it (more than {MAX_ROD_TURN:g}); the textbook's "
                "impulse analysis needs a blow that ends before the rod moves: a lighter or "
                "slower ball, or a shorter contact_time"
            )

    def edit(self, spec: mujoco.MjSpec, p: RodParams) -> None:
        set_contact(spec, p, ("rod_face", "ball"))
        spec.geom("ball").mass = p.ball_mass
        spec.option.tolerance = self.solver_tolerance(p)

    def solver_tolerance(self, p: RodParams) -> float:
        """MuJoCo's default (1e-8) where what its stop may leave in every quantity
        (:func:`_solver_stop_effects`) is under 1/SAFETY of the quantity's tolerance at the
        lab's step, else SOLVER_TOLERANCE (run to convergence). A light, slow ball's blow
        is a small force, and the stop's residual a fixed one: at the lead's hunted point
        (1.15 g at 0.077 m/s) it moved the crossing 1.04x its tolerance and the rebound
        0.70x, and its worst quantity 1.17x to 1.72x its tolerance at neighbours (the
        ball's mass x0.9, its speed x0.7, contact_time x0.5); at the defaults the stop's
        bound is 1/316 of the smallest tolerance (the rebound's), and the run is the
        default's, bit for bit."""
        dt = self.timestep(p)
        effects = _solver_stop_effects(p)
        if all(SAFETY * effects[q.name] <= q.tolerance_at(p, dt) for q in self.quantities):
            return MUJOCO_SOLVER_TOLERANCE
        return SOLVER_TOLERANCE

    def timestep(self, p: RodParams) -> float:
        return aligned_timestep(p, _rod_response(p).force_time)

    def step_grid(self, p: RodParams) -> tuple[float, int]:
        # an --accuracy step keeps the reference impact's release on a step boundary, in
        # a multiple of 8 steps, as the default's does (aligned_timestep)
        return _rod_response(p).force_time, 8

    def duration(self, p: RodParams) -> float:
        return 1.5 * _rod_response(p).contact_time

    def initial_states(self, data: mujoco.MjData, p: RodParams) -> Iterator[None]:
        ball = data.joint("ball")
        for strike in _rod_strikes(p):
            # the free joint's qpos is the world position: the body's pos is not added
            ball.qpos[:3] = [-(ROD_WIDTH / 2 + STRIKE_BALL_RADIUS) + START_OVERLAP, 0.0, -strike]
            ball.qvel[0] = p.ball_speed
            yield

    def measure(self, trajectories: list[Trajectory], p: RodParams) -> dict[str, float]:
        ratios, finals = [], []
        for traj in trajectories:
            ball = traj.sensor("ball_vel")[:, 0]
            blow = p.ball_mass * (ball[0] - ball[-1])
            pivot = float(np.trapezoid(traj.sensor("pivot_force")[:, 0], traj.time))
            ratios.append(pivot / blow)
            finals.append(float(ball[-1]))
        # the strike points as each run started (the ball's height: z = -b)
        strikes = np.array(
            [-tr.qpos[0, tr.model.joint("ball").qposadr[0] + 2] for tr in trajectories]
        )
        slope, intercept = np.polyfit(strikes, np.array(ratios), 1)
        return {
            "pivot_impulse_ratio": ratios[0],
            "percussion_pivot_impulse": ratios[1],
            "center_of_percussion": float(-intercept / slope),
            "ratio_slope": float(slope),
            "ball_rebound": finals[0],
        }

    def predict(self, p: RodParams) -> dict[str, float]:
        inertia = _rod_inertia()
        m_eff = _rod_effective_mass(p.strike_distance)
        # the contact's own e at this strike point (k and b scaled by MuJoCo's regularizer)
        # (with what the 1e-12 m the run starts inside adds: w x overlap / v, 6e-9 at
        # 0.05 m/s, which a 2000-steps-a-contact run resolves)
        restitution = _rod_response(p).exit_speed / p.ball_speed
        rebound, _ = theory.central_impact(p.ball_mass, m_eff, p.ball_speed, 0.0, restitution)
        # R/P: the textbook's, shifted by the rod's turn during the blow (_turn_shift)
        return {
            "pivot_impulse_ratio": pendulum_theory.pivot_impulse_ratio(
                inertia, ROD_MASS, ROD_CM, p.strike_distance
            )
            + _turn_shift(p, p.strike_distance),
            "percussion_pivot_impulse": 0.0,
            "center_of_percussion": _rod_percussion(),
            "ratio_slope": ROD_MASS * ROD_CM / inertia,
            "ball_rebound": rebound,
        }
