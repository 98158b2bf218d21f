"""Rolling disk in steady circular motion (Housner & Hudson 7.15): the declaration of
``rolling_disk_circle``; the family's shared helpers are in ``labs.rolling.common``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from analytic import closed_form_cache
from analytic import rolling as theory
from labs.engine import measure
from labs.engine.errors import InputError
from labs.engine.overlays import Plot, Trail
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import (
    EPS,
    FLOOR,
    SAFETY,
    ULPS_PER_STEP,
    default_steps,
    rk4_phase_error,
    roundoff,
    run_scale,
)
from labs.rolling.common import (
    DAMPRATIO,
    DISK_STEPS_PER_TIMECONST,
    IMPRATIO,
    MAX_PENETRATION_RATIO,
    RIM_HALF_THICKNESS,
    SOLIMP,
    _check_step,
    _disk_pose,
    _edit_disk,
    _quat,
    contact_accuracy_note,
)

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory


NOTES_CIRCLE = (
    "Textbook (7.15): a thin disk (sharp rim, rigid contact) rolling steadily at tilt "
    "$\\theta$ with its centre at speed $V$ runs on a circle of radius $R$ with precession "
    "rate $\\Omega = V/R$, "
    "$\\Omega^2 \\cos\\theta\\, [R (C/a + m a) + A \\sin\\theta] = m g a \\sin\\theta$. "
    "The model's rim is an ellipsoid ($a$, $a$, 2 mm), whose contact point sits $b^2/a$ "
    "off the sharp rim's: $\\Omega$ is $4.2 \\times 10^{-4}$ lower at the defaults (rigid "
    "contact). MuJoCo's rows constrain $J \\ddot q$, the contact material point's "
    "acceleration without the velocity-product term, and in steady rolling that is not "
    "zero (the axis turns: $\\dot\\omega = s \\Omega \\cos\\theta\\, y$): the normal row "
    "sinks to $1.66 \\times 10^{-4}$ m instead of the static $1.08 \\times 10^{-4}$ m, and "
    "the radial friction row creeps outward at $4.2 \\times 10^{-4}$ m/s, dissipating "
    "$8.4 \\times 10^{-4}$ W, so the disk slowly loses speed ($5.5 \\times 10^{-4}$ /s at "
    "$t_c = 10$ ms, proportional to $t_c$) and "
    "spirals in. The lab therefore applies the steady relation to the run's mean tilt "
    "and speed; the contact-aware closed form (depth, creep, power) matches the "
    "simulation, and the soft contact's own gap to the rigid one "
    "($+2.9 \\times 10^{-4}$ on $\\Omega$) shrinks as $t_c^2$. The friction rows' slip "
    "turns with the heading, so the tangential row slips as well, at "
    "$(\\Omega/B) v_c = 4.0 \\times 10^{-6} V$ at the defaults, which the closed form's "
    "rolling condition leaves out: the spin is off by it ($3.9 \\times 10^{-6}$ here), "
    "the rate and the path radius by less; the tolerances carry it. The depth is "
    "compared at the run's mean state too, with the normal row's damping $B x'$ while "
    "the disk sinks at $x'$ (the depth follows the slowing state): "
    "$3.2 \\times 10^{-6}$ off without it at the defaults, "
    "$5.7 \\times 10^{-7}$ with it. The energy's slope is the rows' power: the radial "
    "creep's $f_x v_c$ plus the normal row's work as the disk sinks, $-m g x'$ "
    "($3.6 \\times 10^{-4}$ of the power at the defaults); the creep's closed form has "
    "steady rows, while their slip velocity turns with the heading, which lowers the "
    "power by $(\\Omega/B)^2$ ($7.7 \\times 10^{-5}$ at the defaults, as $t_c^2$). "
    "Stability (7.16 for the circle): linearized about the steady circle, the thin disk's "
    "tilt obeys $\\ddot{\\delta\\theta} = -\\lambda^2 \\delta\\theta$, and "
    "$\\lambda^2$ has the sign of $P(x) = 3 s x^2 + (5 s^2/2 - 3 c^2/2) x + s (3 s^2/4 + "
    "c^2)$, $x = R/a$: slow, nearly upright circles are unstable (at tilt 0.1 below "
    "0.561 m/s; $\\sqrt{g a/3}$ upright) and are refused, as are circles just above the "
    "bound, soft in tilt, whose tilt's period $2\\pi/\\lambda$ outlasts the run or whose "
    "creep drifts the tilt (as $1/\\lambda^2$) to the bound within it. MuJoCo's soft disk "
    "keeps the rigid "
    "bound to $10^{-3}$ (it fell at 0.999 and held at 1.001 of it over ten turns at tilt "
    "0.1). The creep drifts the tilt at $m a \\Omega^2 \\cos\\theta\\, v_c/((A + m a^2) "
    "\\lambda^2)$ (0.92 to 1.01 of the run's rate at five points); the run starts with "
    "it, which cuts the start's nutation 85 to 275x."
)


@dataclass(frozen=True)
class DiskCircleParams:
    tilt: float = param(
        0.3,
        unit="rad",
        min=0.05,
        max=1.0,
        description="tilt $\\theta$ of the disk's plane from the vertical",
    )
    speed: float = param(
        1.0, unit="m/s", min=0.2, max=5.0, description="speed V of the disk's centre"
    )
    radius: float = param(0.1, unit="m", min=0.02, max=0.5, description="disk radius a")
    mass: float = param(1.0, unit="kg", min=0.01, max=100.0, description="disk mass m")
    mu: float = param(1.0, unit="1", min=0.1, max=2.0, description="coefficient of friction")
    g: float = param(9.81, unit="m/s^2", min=0.1, max=100.0, description="gravity g")
    contact_timeconst: float = param(
        0.01, unit="s", min=5e-4, max=0.05, description="contact time constant tc (solref[0])"
    )
    turns: float = param(
        1.0,
        unit="1",
        min=0.25,
        max=10.0,
        description="precession turns simulated",
        state=True,
        run_length=True,
    )


def _circle_state(
    p: DiskCircleParams,
    tilt: float,
    speed: float,
    *,
    soft: bool = True,
    rim: bool = True,
    sink_rate: float = 0.0,
) -> dict[str, float]:
    """Steady circle at this tilt and speed: soft contact on the ellipsoid rim (the
    model), rigid contact on that rim, or (rim=False) the textbook's thin sharp disk;
    ``sink_rate`` [m/s], the rate the depth drifts at (the normal row's damping)."""
    axial, diametral = theory.thin_disk_inertia(p.mass, p.radius)
    if not rim:
        path_radius, omega = theory.disk_steady_circle(
            p.radius, p.mass, axial, diametral, p.g, tilt, speed
        )
        return {"path_radius": path_radius, "precession_rate": omega, "spin": -speed / p.radius}
    return theory.disk_soft_steady_circle(
        p.mass,
        axial,
        diametral,
        p.g,
        tilt,
        speed,
        p.radius,
        RIM_HALF_THICKNESS,
        p.contact_timeconst,
        DAMPRATIO,
        *SOLIMP,
        impratio=IMPRATIO,
        soft=soft,
        sink_rate=sink_rate,
    )


@closed_form_cache(maxsize=64)
def _circle_soft(p: DiskCircleParams) -> dict[str, float]:
    return _circle_state(p, p.tilt, p.speed)


@closed_form_cache(maxsize=64)
def _circle_ideal(p: DiskCircleParams) -> dict[str, float]:
    """Omega of the rigid contact on the rounded rim and of the textbook's sharp disk at
    the parameters (predict's two informational references, solved once a point)."""
    return {
        "precession_rigid_ratio": _circle_state(p, p.tilt, p.speed, soft=False)["precession_rate"],
        "precession_textbook_ratio": _circle_state(p, p.tilt, p.speed, rim=False)[
            "precession_rate"
        ],
    }


def _circle_gap(p: DiskCircleParams, reference: dict[str, float]) -> float:
    """Relative gap of the soft-contact precession rate to a reference's."""
    return abs(_circle_soft(p)["precession_rate"] / reference["precession_rate"] - 1)


def _circle_fit(x: np.ndarray, y: np.ndarray) -> float:
    """Radius of the least-squares circle through the points (x, y) (Kasa's fit) [m]."""
    design = np.stack([x, y, np.ones_like(x)], axis=1)
    (a, b, c), _ = measure.lstsq(design, x * x + y * y, None)
    return float(math.sqrt(c + a * a / 4 + b * b / 4))


def _row_sum(values: np.ndarray) -> np.ndarray:
    """``np.sum(values, axis=1)`` of an (n, 3) array, the same bits: numpy adds a short
    row's values in order onto 0.0, ((0 + v0) + v1) + v2 (tests/test_rolling.py), here
    column by column (its reduction's loop over rows of three cost 270-300 us for the
    default run's 3138 rows, load 13-15; the columns 17-50 us)."""
    return (0.0 + values[:, 0] + values[:, 1]) + values[:, 2]


def _disk_energy(traj: Trajectory, p: Any, on_axis: np.ndarray | None = None) -> np.ndarray:
    """Kinetic plus potential energy of the disk from its sensors [J], with the mass and
    the principal moments the compiled model carries (diametral, diametral, axial);
    ``on_axis``: the angular velocity's component on the axis, if made already (the
    measured spin's)."""
    body = traj.model.body("disk")
    diametral, axial = float(body.inertia[0]), float(body.inertia[2])
    mass = float(body.mass[0])
    vel, angvel = traj.sensor("disk_vel"), traj.sensor("disk_angvel")
    axis, height = traj.sensor("disk_axis"), traj.sensor("disk_pos")[:, 2]
    if on_axis is None:
        on_axis = _row_sum(angvel * axis)
    rotation = 0.5 * (axial * on_axis**2 + diametral * (_row_sum(angvel**2) - on_axis**2))
    gravity = -float(traj.model.opt.gravity[2])
    return 0.5 * mass * _row_sum(vel**2) + rotation + mass * gravity * height


def _circle_drift(p: DiskCircleParams) -> float:
    """|P| T / E: the energy the run loses over its length, relative (the closed-form
    power; E = 1.75 m V^2/2, translation + spin + precession of a thin disk)."""
    soft = _circle_soft(p)
    energy = 0.5 * p.mass * p.speed**2 * 1.75
    return (
        abs(soft["power"]) * p.turns * run_scale(p) * 2 * math.pi / soft["precession_rate"] / energy
    )


def _tangential_creep(p: DiskCircleParams) -> float:
    """The rolling's own creep, relative: the disk slows at V'/V = P/(2E), and the
    tangential friction row that decelerates it creeps, as the radial one does, at its
    acceleration over its damping B = 2/(dmax tc): v_t/V = (V'/V)/B [1]. The closed
    form's rolling condition leaves it out; the rate's and the circle's tolerances carry
    it (the spin's error is the rows' turning slip, :func:`_turning_slip`)."""
    energy = 0.5 * p.mass * p.speed**2 * 1.75
    damping = 2 / (SOLIMP[1] * p.contact_timeconst)
    return abs(_circle_soft(p)["power"]) / (2 * energy) / damping


#: the tangential creep's share of each quantity, measured over 11 points (tilt 0.1-0.6,
#: speed 1-4.6 m/s, a 0.03-0.1 m, tc 2-20 ms, 0.25-10 turns): the spin 1.5-1.8 v_t/V,
#: the precession rate 0.1-1.2 v_t/V, the path radius 0.3-1.1 (where the drift does not
#: dominate); 2 covers them, SAFETY over it
CREEP_SHARE = 2.0


def _turning_slip(p: DiskCircleParams) -> float:
    """(Omega/B) v_c/V [1]: the tangential slip the friction rows' turning with the heading
    gives (:func:`_turning_rows`): the tangential row's acceleration carries Omega v_c of
    the radial one's creep, so it slips at v_y = -(Omega/B) v_c, which the closed form's
    rolling condition leaves out. It is the spin's error: 0.95 to 1.02 of it at nine points
    (the defaults, tc 20 ms, g 0.1, 10 turns, five seeded points and the all-minimum
    corner, 2e-13 to 1.4e-5), 1.2 at one seeded point at h (1.0 at h/2). The deceleration's
    own creep v_t/V = (V'/V)/B (:func:`_tangential_creep`) is proportional to it (the spin
    read 1.66 to 2.1 of that), not its cause."""
    return math.sqrt(_turning_rows(p)) * abs(_circle_soft(p)["creep"]) / p.speed


#: the largest share of :func:`_turning_slip` the spin's error was measured at (1.2)
SLIP_SHARE = 1.25


def _settled_roundoff(p: DiskCircleParams, dt: float) -> float:
    """Relative: the round-off a steadily rolling state keeps, ULPS_PER_STEP eps n with
    n = tc/h the steps of one contact time constant (labs/engine/tolerance.py roundoff).
    A step's rounding that moves the disk along the family of steady circles (its speed,
    its tilt) is carried into the prediction, which is evaluated at the run's measured
    state; one that moves it off the steady relation is damped by the contact rows at
    B = 2/(dmax tc) (the no-slip rows tie the spin and the path to the speed), so
    round-off adds up over about tc/h steps, not over the run's N (at the all-minimum
    corner, N = 1.9e6: the spin and the circle read 1.02 and 1.2 of their slip and
    creep terms, no trace of a sqrt(N) eps = 3e-13 walk, let alone N eps)."""
    return roundoff(math.ceil(p.contact_timeconst / dt - 1e-9))


def _spin_tolerance(p: DiskCircleParams, dt: float) -> float:
    """Relative: SAFETY x SLIP_SHARE x the rows' tangential slip (:func:`_turning_slip`;
    the spin, w3 = -V/r_c at a fixed tilt, is linear in the speed: the mean of a linear
    drift is the mid-run value exactly, so the drift adds nothing to first or second
    order); plus the state's round-off (:func:`_settled_roundoff`). At the all-minimum
    corner the slip is 2.08e-13 and the error 2.12e-13 (it had sat 478x under the fixed
    1e-10 FLOOR this round-off replaces)."""
    return SAFETY * (SLIP_SHARE * _turning_slip(p) + _settled_roundoff(p, dt))


def _stepped_rotation(p: DiskCircleParams, dt: float) -> float:
    """RK4's relative rate error (w h)^4/120 at the fastest rate it steps, the spin
    |w3| = V/r_c about the axis: the body-frame angular velocity and the contact force turn
    at it in the body (labs/engine/tolerance.py rk4_phase_error). It is what moves the rate
    and the circle with the step: 0.13 to 0.15 of it at two seeded points (w h = 0.028 and
    0.055; 9.7e-9 at h, 5.7e-10 at h/2 on the rate at a = 0.33 m, tc 45 ms), far under the
    contact's terms elsewhere (8e-11 at the defaults)."""
    return rk4_phase_error(_circle_soft(p)["spin"], dt)


#: the rate's step-dependent part in units of RK4's (w3 h)^4/120 on the spin
#: (:func:`_stepped_rotation`): 0.13 to 0.15 of it at two seeded points; 0.2 covers them
RATE_STEP_SHARE = 0.2

#: the fitted circle's error in units of the drift's second order, (|P| T/E)^2: 0.14 of it
#: at 10 turns (before) and at 4 turns at the defaults (2.08e-5 against 1.46e-4); 0.25
#: covers it (the tilt's drift where larger, :func:`_radius_tolerance`)
RADIUS_DRIFT_SHARE = 0.25


def _rate_tolerance(p: DiskCircleParams, dt: float) -> float:
    """Relative: the heading's fitted slope is a weighted mean of Omega over the run
    (parabolic weights, <(t - t_m)^2> = T^2/20), Omega ~ 1/V (V^2 Omega''/Omega = 2), and
    the speed drifts by half the energy's drift: (1/2)(2)(drift/2)^2/20 = drift^2/80.
    The prediction is at the state weighted the same way (predict_measured), so the first
    order of a curved trend drops out (at a = 0.42 m, V = 0.72 m/s, 9 turns, the uniform
    mean state left 5.9e-8, growing with the run, the weighted one 7e-10); measured 2.0e-5
    against 1.14e-5 at 10 turns (the tilt's drift adds to the speed's). Plus the
    tangential creep's share and RK4's error on the spin, RATE_STEP_SHARE of
    :func:`_stepped_rotation`; x SAFETY. The creep's share is measured (0.1 to 1.2 of
    v_t/V, no closed form), so where it is small the margin is wide: 89x at a seeded
    point (a = 31 mm, tc 1.9 ms) where the error is the step's."""
    return (
        SAFETY
        * (
            max(_circle_drift(p) ** 2 / 80, _drift_second_order(p, "precession_rate", True))
            + CREEP_SHARE * _tangential_creep(p)
            + RATE_STEP_SHARE * _stepped_rotation(p, dt)
        )
        + FLOOR
    )


def _normal_row_stiffening(p: DiskCircleParams) -> float:
    """kappa [1]: the normal row's stiffness at the steady depth over K d, K = 1/(dmax tc
    zeta)^2. Its balance K d(x) x = (1 - d)/d g + a_n has the slope K (d + x d') +
    g d'/d^2 in x; with g = K d^2 x (1 - s)/(1 - d) (s the dynamic share,
    :func:`_dynamic_share`) that is K d [1 + x d'/d + (1 - s) x d'/(d (1 - d))]. d' is
    solimp's impedance slope (a central difference of
    :func:`analytic.rolling.impedance`): 1.0 at the impedance's foot (x << width),
    1.05 at x/width = 0.17 (the defaults), 1.57 at 0.53 (tc 20 ms)."""
    depth = _circle_soft(p)["depth"]
    d = theory.impedance(depth, *SOLIMP)
    delta = 1e-6 * depth
    slope = (
        theory.impedance(depth + delta, *SOLIMP) - theory.impedance(depth - delta, *SOLIMP)
    ) / (2 * delta)
    share = _dynamic_share(p)
    return 1 + depth * slope / d + (1 - share) * depth * slope / (d * (1 - d))


def _dynamic_share(p: DiskCircleParams) -> float:
    """s = 1 - x_static/x [1]: the share of the steady depth x the rolling's normal
    acceleration a_n carries (x_static: the resting disk's,
    :func:`analytic.rolling.contact_penetration`); 0.35 at the defaults, 0.11 at a
    seeded point (tilt 0.14)."""
    static = theory.contact_penetration(p.g, p.contact_timeconst, DAMPRATIO, *SOLIMP)
    return max(0.0, 1 - static / _circle_soft(p)["depth"])


def _depth_step(p: DiskCircleParams, dt: float) -> float:
    """Relative: RK4's error on the depth, s kappa^2 (h/(dmax tc))^4/120: the phase error
    (w h)^4/120 (labs/engine/tolerance.py rk4_phase_error) at the normal row's rate
    w = sqrt(kappa)/(dmax tc) (:func:`_normal_row_stiffening`), on the dynamic share s of
    the depth (:func:`_dynamic_share`; the static part, gravity's, is a fixed point the
    step does not move). Measured (the error's change from h to h/2, x 16/15) 1.02 of it
    at the impedance's foot (g 1, tc 5 ms, a seeded point), 0.99 to 1.05 at the defaults,
    V 2 m/s and a 0.2 m, 1.04 at tc 20 ms: it moves as h^4 (16x from h to h/2)."""
    share = _dynamic_share(p)
    kappa = _normal_row_stiffening(p)
    return share * kappa**2 * rk4_phase_error(1 / (SOLIMP[1] * p.contact_timeconst), dt)


def _depth_tolerance(p: DiskCircleParams, dt: float) -> float:
    """Relative: the depth (predicted at the run's mean tilt and speed) is
    x0 + c V^2 (the normal row's a_n grows as V^2), so the mean of a linear drift differs
    from the depth at the mean speed by its second order, (1/2)(2)(drift/2)^2/12 =
    drift^2/48; RK4's error on the normal row, :func:`_depth_step` (the 1.2e-7 at
    a = 31 mm, tc 1.9 ms once read as 1.25 (x/a)^2 is it: 7.7e-9 at h/2); and a step-free
    offset, carried by (x/a)^2 (measured, not derived: 8.3e-7 at the defaults at 0.25, 1
    and 4 turns alike, 0.30 of (x/a)^2; 1.2 of it at tc 5 ms, 0.095 at tc 20 ms; 2.4e-5 at
    tilt 0.6, 1.0 of (x/a)^2 + drift^2/48). x SAFETY. The run starts with the creep's tilt
    drift (initial_states): the start's nutation that the mean took a part cycle of
    (-1.9e-6 to +1.3e-6 at the defaults' run lengths, carried by a literal 3.7e-7 that
    left the margin 20-300x where it was small) is gone, 85 to 275x smaller.
    The mean offset of 3.2e-6 once ascribed to the nutation was the normal row's damping
    as the disk sinks, now in the prediction.
    Where the depth is a few nm (g 0.1, tc 0.5 ms: 2.5e-9 m) its resolution counts: it is
    a difference of heights near a, resolved to a few eps a (ULPS_PER_STEP eps a/x; the
    error there was 9.2e-9, about 4.7 eps a/x)."""
    depth = _circle_soft(p)["depth"]
    resolution = roundoff(1, p.radius / depth)
    trend = max(_circle_drift(p) ** 2 / 48, _drift_second_order(p, "depth", False))
    second_order = (depth / p.radius) ** 2 + trend
    return SAFETY * (second_order + resolution + _depth_step(p, dt)) + FLOOR


def _radius_tolerance(p: DiskCircleParams, dt: float) -> float:
    """Relative: the circle fitted to the run's slowly inward spiral, second order in
    the state's drift, RADIUS_DRIFT_SHARE (|P| T/E)^2 (the fit is not a mean), or of the
    tilt's drift |theta'| T/theta where that is larger (near the stability bound, where
    the circle is soft in tilt: at tilt 0.05 and 0.15 over ten turns, 1.06 V_high, the
    energy's drift alone left the fit 2.6-2.8x over 0.25 of it), plus
    the tangential creep's share and RK4's error on the spin (:func:`_stepped_rotation`),
    and the positions' round-off as a random walk over the run's N steps, ULPS_PER_STEP
    eps sqrt(N): the centre's position integrates its velocity and no row pulls the path
    back (unlike the spin, :func:`_settled_roundoff`); x SAFETY. At the all-minimum corner
    (N = 1.9e6) the creep's share is 2.4e-13 and the fit's error 2.8e-13, at h/2
    (N = 3.8e6) 1.04e-12, where a settled round-off, 4 eps tc/h, held it by 1.26x only; the
    walk is 1.2e-12 and 1.7e-12 (the fixed 1e-10 FLOOR it replaces was 358x over)."""
    drift = max(_circle_drift(p), abs(_tilt_drift(p)) * _duration(p) / p.tilt)
    return SAFETY * (
        RADIUS_DRIFT_SHARE * drift**2
        + CREEP_SHARE * _tangential_creep(p)
        + _stepped_rotation(p, dt)
        + ULPS_PER_STEP * EPS * math.sqrt(default_steps(p, dt))
    )


def _turning_rows(p: DiskCircleParams) -> float:
    """(Omega/B)^2, B = 2/(dmax tc) [1]: the friction rows' slip velocity turns with the
    heading at Omega, so each row's acceleration carries Omega x v of the other's, which
    the closed form's steady rows leave out; the radial creep is then v_c/(1 + (Omega/B)^2)
    and the power |P| lower by (Omega/B)^2 (measured 0.83 to 1.46 of it at 7 points,
    tc 5 to 20 ms at the defaults and 3 seeded points, as tc^2)."""
    rate = _circle_soft(p)["precession_rate"]
    return (rate * SOLIMP[1] * p.contact_timeconst / 2) ** 2


#: the largest measured share of (Omega/B)^2 in the power's error (1.46 at a = 0.42 m,
#: V = 0.72 m/s, tc 5.7 ms; 0.83 to 0.94 at the defaults' tilt and tc 5 to 20 ms)
TURNING_SHARE = 1.5

#: the energy's least-squares slope is a parabolically weighted mean of the power, which
#: curves in time over a long run: slope = P(mid) + P'' T^2/20, second order in the drift,
#: beyond the state's trend that the mean state carries. Per quarter of a 10-turn run the
#: error is the rows' turning alone (8.6e-5 to 9.0e-5, (Omega/B)^2 = 9.05e-5), over the
#: whole run 1.4e-4 more: 0.16 (|P| T/E)^2 at 5 and at 10 turns (3.5e-5, 1.4e-4); 0.25
#: covers it
DRIFT_SHARE = 0.25

#: the power's step-dependent part in units of RK4's (w3 h)^4/120 on the spin: 5.9 at
#: a = 0.33 m, tc 45 ms (w3 h = 0.055: 4.4e-7 at h, 2.1e-8 at h/2) and 6.6 at a = 31 mm,
#: tc 1.9 ms (w3 h = 0.028), as (w3 h)^4 between the two; elsewhere under 1e-8. The
#: power is a small difference of the rows' balance, which carries the spin's error
#: amplified; 8 covers the two
STEP_SHARE = 8.0

#: the power's step-dependent part in units of RK4's (h/(dmax tc))^4/120 on the contact
#: rows (rate 1/(dmax tc)): measured, not derived. At the default step h = tc/10 that is
#: 1.0e-6 everywhere; the step part read 0.43 of it at a = 0.33 m, tc 45 ms (4.4e-7; the
#: spin's (w3 h)^4/120 there 7.5e-8), 0.28 at random_points(4, 918)[0] (tilt 0.10,
#: 2.7 m/s, a = 63 mm, tc 4.2 ms, 9 turns: 2.55e-7 at h, -1.05e-8 at h/2, 8.6e-5 at 2h,
#: where the spin's term is 8.9e-10, 320x short of it: the point failed at 1.4x its
#: tolerance) and 0.033 at a = 31 mm, tc 1.9 ms; 0.5 covers them. Its order is steeper
#: than h^4 (x21 and x24 from h/2 to h at the first two, x338 from h to 2h at the second),
#: so it holds at the default step and finer, not at a user's coarser one
CONTACT_STEP_SHARE = 0.5


def _contact_step(p: DiskCircleParams, dt: float) -> float:
    """RK4's (h/(dmax tc))^4/120 at the contact rows' rate 1/(dmax tc) [1]
    (labs/engine/tolerance.py rk4_phase_error)."""
    return rk4_phase_error(1 / (SOLIMP[1] * p.contact_timeconst), dt)


def _power_tolerance(p: DiskCircleParams, dt: float) -> float:
    """Relative: the rows' turning, TURNING_SHARE (Omega/B)^2 (:func:`_turning_rows`);
    the step's part, the larger of STEP_SHARE (w3 h)^4/120 on the spin
    (:func:`_stepped_rotation`) and CONTACT_STEP_SHARE (h/(dmax tc))^4/120 on the contact
    rows (:func:`_contact_step`; both measured shares); the
    energy's round-off against the energy the run loses: the state's round-off adds up
    as a random walk, ULPS_PER_STEP eps sqrt(N) of E, over |P| T/E (at the all-minimum
    corner, 1.9e6 steps and 9.5e-8 of E lost, that is 1.3e-5: the error there was 1.1e-6,
    and 2.6e-5 at h/2 against 1.8e-5, where the other terms are under 1e-10; at a seeded
    point with 1.8e6 steps and 2.3e-5 lost, 6.3e-8 and -2.0e-7 at h/2 against 5.3e-8
    and 7.5e-8: up to 2.6 of the walk, its sign changing with the step); and the
    power's own curvature over the run, DRIFT_SHARE (|P| T/E)^2; x SAFETY."""
    drift = _circle_drift(p)
    walk = ULPS_PER_STEP * EPS * math.sqrt(default_steps(p, dt)) / drift
    step = max(STEP_SHARE * _stepped_rotation(p, dt), CONTACT_STEP_SHARE * _contact_step(p, dt))
    terms = TURNING_SHARE * _turning_rows(p) + step + walk
    trend = max(DRIFT_SHARE * drift**2, _drift_second_order(p, "power", True))
    return SAFETY * (terms + trend) + FLOOR


#: how far the tilt may wander from its start, as a share of it, while the disk keeps its
#: steady circle: on a held circle it drifts by the slow spiral alone (a few 1e-4 of it
#: over the longest runs); a disk that falls leaves by more than this within the run
HELD_TILT_SHARE = 0.5


def _check_held(tilt: np.ndarray, p: DiskCircleParams) -> None:
    """Refuse to compare a run whose disk did not keep its steady circle (read from the
    run's tilt alone): slow, nearly upright circles next to the pivoting limit are
    unstable (at tilt 0.1 rad, speed 0.5 m/s the tilt ran from 0.1 to -0.40 rad: the disk
    fell and rolled back up on its other face), and no steady-circle closed form applies
    to what it then does. check() refuses those before the run (:func:`_check_stable`);
    this stays for a run whose step or duration the user set."""
    from labs.engine.errors import MeasurementFailed

    wander = float(np.max(np.abs(tilt - p.tilt)))
    if wander <= HELD_TILT_SHARE * p.tilt:
        return
    low, high = float(np.min(tilt)), float(np.max(tilt))
    raise MeasurementFailed(
        f"rolling_disk_circle: the disk did not keep its steady circle: its tilt ran from "
        f"{p.tilt:g} rad over [{low:.3g}, {high:.3g}] rad within the run (it fell): the "
        f"steady circle at speed = {p.speed:g} m/s and tilt = {p.tilt:g} rad is unstable; "
        "a faster disk holds it (raise the speed)"
    )


def _window_deviations(
    time: np.ndarray, series: list[np.ndarray]
) -> tuple[np.ndarray, list[np.ndarray]]:
    """(time about its mean [s], each of ``series`` less its least-squares parabola in
    it), the parabolas fitted in one solve (measure.polyfit_each)."""
    centred = time - np.mean(time)
    fits = measure.polyfit_each(centred, series, 2)
    return centred, [
        values - np.polyval(fit, centred) for values, fit in zip(series, fits, strict=True)
    ]


def _spread(deviation: np.ndarray) -> float:
    """sqrt(2) x the RMS of a deviation from a window's parabola (:func:`_window_spread`)."""
    return float(math.sqrt(2 * np.mean(deviation**2)))


def _window_spread(time: np.ndarray, values: np.ndarray) -> float:
    """sqrt(2) x the RMS of ``values`` about their least-squares parabola in time: the
    amplitude of their fast oscillation (a wobble) over a window, its slow trend removed."""
    return _spread(_window_deviations(time, [values])[1][0])


def _contact_shake(
    time: np.ndarray, depth: np.ndarray, tilt: np.ndarray, heading: np.ndarray, dt: float
) -> dict[str, float]:
    """From the trajectory alone: the depth's spread over the run's last tenth (about its
    parabola, :func:`_window_spread`) over the run's mean depth [1], the tilt's fast
    oscillation over the first and the last tenth [rad], the heading's over the last
    [rad], the wobble's rate w = rms(dev')/rms(dev) of the tilt's there [rad/s], the least
    depth [m] (negative: the rim left the floor) and the run's step [s];
    :func:`_check_steady_contact` reads them."""
    count = len(time)
    tail = slice(count - max(3, count // 10), count)
    head = slice(0, max(3, count // 10))
    # the last tenth's three parabolas against the same clock in one solve
    centred, (dev, heading_dev, depth_dev) = _window_deviations(
        time[tail], [tilt[tail], heading[tail], depth[tail]]
    )
    spread = float(np.mean(dev**2))
    rate = math.sqrt(float(np.mean(np.gradient(dev, centred) ** 2)) / spread) if spread else 0.0
    return {
        "heading_wobble": _spread(heading_dev),
        "wobble_rate": rate,
        "depth_shake": _spread(depth_dev) / abs(float(np.mean(depth))),
        "wobble_start": _window_spread(time[head], tilt[head]),
        "wobble_end": _spread(dev),
        "least_depth": float(np.min(depth)),
        "run_step": dt,
    }


def _check_steady_contact(p: DiskCircleParams, measured: Mapping[str, float]) -> None:
    """Refuse to compare a run whose wobble grew until it shook the contact (the run's
    depth and tilt spreads, :func:`_contact_shake`, read from the trajectory alone; the
    refusal is predict_measured's, where the closed-form tolerance may be read). The
    steady circle's wobble is neutral on a rigid contact, but MuJoCo's soft rows can feed
    it: at random_points(2, 921)[0] (tilt 0.54, 4.85 m/s,
    a = 49 mm, g 0.62, tc 0.6 ms, 48 s) the tilt's 150 rad/s wobble grew from 6e-12 to
    6e-4 rad (e-folding at about 0.56 /s) until the rim left the floor 11 % of the time;
    at tc 5 ms the same circle's wobble decays (2e-11 to 1e-14 rad).
    A depth x oscillating by r of itself (r = the spread over the run's last tenth, about
    its parabola, over the run's mean depth) has a mean off by a part second order in r,
    which the impedance's curvature and the contact's one-sidedness rectify: at most r^2
    (read 0.01 to 0.24 of r^2 over 2.4-s windows of that run at r = 0.02 to 1; at smaller
    r the windows' part cycle, first order, r/(w T), dominates); the run is refused where
    r^2 exceeds the depth's tolerance (at r^2 = tolerance the depth alone would read at
    most 0.24 of it). Passing runs keep r^2 at 1e-16 to 1e-13 (the defaults, g 9.81 or
    tc 5 ms at that point), the refused one 2.2. The heading's fitted slope takes the
    growing wobble's last part cycle, first order: 6 A/(w T^2 Omega) of Omega for a heading
    wobble A at the rate w over a run of T (the least-squares slope's weight at the run's
    end, T/2 over T^3/12, on the last cycle's A/w); at 0.25 turns of that point (30 s, A =
    2e-5 rad, r^2 = 1.5e-3) the rate's error read 1.32 of it (2.16e-8, its tolerance
    4.6e-10). The rate's tolerance does not carry it: refused where it exceeds 1/SAFETY of
    that tolerance (it would take the margin), so at the edge it takes about 0.26."""
    shake, step = measured["depth_shake"], measured["run_step"]
    span, rate = measured["run_time"], measured["wobble_rate"]
    part_cycle = (
        6 * measured["heading_wobble"] / (rate * span**2 * abs(measured["precession_rate"]))
        if rate > 0
        else 0.0
    )
    if shake**2 <= _depth_tolerance(p, step) and part_cycle <= _rate_tolerance(p, step) / SAFETY:
        return
    raise InputError(
        f"the disk's wobble grew during the run (its tilt's fast oscillation "
        f"from {measured['wobble_start']:.2g} rad over the first tenth of the run to "
        f"{measured['wobble_end']:.2g} rad over the last), until the depth shook by "
        f"{shake:.2g} of itself"
        + (" and the rim left the floor" if measured["least_depth"] < 0 else "")
        + f" (it moved the heading's rate by {part_cycle:.2g} of itself): on this stiff "
        f"contact (contact_timeconst = {p.contact_timeconst:g} s) the "
        f"steady circle at speed = {p.speed:g} m/s is not steady over a "
        f"{measured['run_time']:.3g}-s run, and its means are not the circle's; raise the "
        "contact_timeconst (a softer contact damps the wobble)"
    )


def _duration(p: DiskCircleParams) -> float:
    """The run's length [s]: its turns of the soft circle's precession."""
    return p.turns * 2 * math.pi / _circle_soft(p)["precession_rate"]


def _tilt_drift(p: DiskCircleParams) -> float:
    """theta' [rad/s]: the rate the soft contact's radial creep drifts the tilt at
    (:func:`analytic.rolling.disk_circle_tilt_drift`, the rigid thin disk's stiffness in
    tilt with the soft circle's Omega and creep)."""
    axial, diametral = theory.thin_disk_inertia(p.mass, p.radius)
    soft = _circle_soft(p)
    return theory.disk_circle_tilt_drift(
        p.radius,
        p.mass,
        axial,
        diametral,
        p.g,
        p.tilt,
        p.speed,
        soft["precession_rate"],
        soft["creep"],
    )


@closed_form_cache(maxsize=64)
def _drift_span(p: DiskCircleParams) -> tuple[float, float]:
    """(Delta theta [rad], Delta V [m/s]): the state's predicted drift over the run, the
    tilt's theta' T (:func:`_tilt_drift`) and the speed's V P T/(2 E) (the energy
    E = 1.75 m V^2/2 falls at the power P: V'/V = P/(2E))."""
    energy = 0.5 * p.mass * p.speed**2 * 1.75
    span = _duration(p)
    return _tilt_drift(p) * span, p.speed * _circle_soft(p)["power"] * span / (2 * energy)


@closed_form_cache(maxsize=64)
def _drift_states(p: DiskCircleParams) -> tuple[dict[str, float], ...]:
    """The soft steady circle at the run's predicted first, middle and last states (the
    parameters, drifted by half and by all of :func:`_drift_span`)."""
    tilt_span, speed_span = _drift_span(p)
    return tuple(
        _circle_state(p, p.tilt + u * tilt_span, p.speed + u * speed_span) for u in (0, 0.5, 1)
    )


def _drift_second_order(p: DiskCircleParams, key: str, weighted: bool) -> float:
    """Relative: what the state's drift over the run leaves between a run's mean of the
    closed form ``key`` and the closed form at the run's mean state, to second order. With
    the state x(t) = x_m + u Delta x, u in [-1/2, 1/2], f(u) = f(x_m + u Delta x): the mean
    of f is f(0) + f''(0) <u^2>/2, <u^2> = 1/12 for a uniform mean (the depth) and 1/20 for
    a least-squares slope's parabolic weights (the heading's rate, the energy's power),
    and the second difference f(1/2) + f(-1/2) - 2 f(0) is f''/4: the term is 1/6 (uniform)
    or 1/10 (parabolic) of it. Along the predicted drift of both tilt and speed
    (:func:`_drift_states`), so the tilt's drift and its cross term with the speed's count:
    near the stability bound the creep drifts the tilt as 1/lambda^2 (at tilt 0.05, 10
    turns, lambda^2 a/g = 0.04: the tilt by 0.019 of itself, the speed by 8e-4, the rate's
    second order 8.3e-7, read 9.2e-7, where the speed's alone, drift^2/80, is 3.4e-8)."""
    first, middle, last = (state[key] for state in _drift_states(p))
    return abs(first + last - 2 * middle) / abs(middle) / (10 if weighted else 6)


def _tilt_stiffness(p: DiskCircleParams, speed: float, tilt: float | None = None) -> float:
    """lambda^2 a/g [1] of the rigid thin disk's circle at ``tilt`` (the parameter's by
    default) and ``speed``."""
    axial, diametral = theory.thin_disk_inertia(p.mass, p.radius)
    square = theory.disk_circle_wobble_squared(
        p.radius, p.mass, axial, diametral, p.g, p.tilt if tilt is None else tilt, speed
    )
    return square * p.radius / p.g


#: RK4 steps of the quasi-static drift's integration over the run (:func:`_time_to_fall`)
DRIFT_STEPS = 32


def _time_to_fall(p: DiskCircleParams) -> float | None:
    """The time [s] at which the creep's drift carries the circle out of the quasi-static
    steady circle within the run, or None if it does not. The tilt follows the creep at
    theta' = m a Omega^2 cos(theta) v_c/((A + m a^2) lambda^2)
    (:func:`analytic.rolling.disk_circle_tilt_drift`, with the soft circle's Omega and
    creep v_c at the drifting state, and lambda^2 of the rigid thin disk,
    :func:`_tilt_stiffness`), and the speed at V' = V P/(2E) (the power P of the soft
    circle at that state, E = 1.75 m V^2/2); integrated over the run (RK4, DRIFT_STEPS
    steps). That holds while the tilt's oscillation follows its moving equilibrium: while
    lambda^2 changes by less than itself within one period 2 pi/lambda (the adiabatic
    condition |d lambda^2/dt| 2 pi/lambda < lambda^2). Where it changes faster, or falls to
    0 (the stability bound), the disk falls: at tilt 0.2, 10 turns, lambda^2 a/g =
    0.025-0.04 and tc 10-25 ms; at tilt 0.175, 7.4 turns, 0.040, where the drift alone
    reaches lambda^2 a/g = 0.0045 by the end, the condition fails 19.5 s into the 22-s run
    and the disk fell at 15.5 s (the quasi-static drift lags the run's near the bound:
    0.1512 against 0.1484 rad at 10 s), so the time it names is late. Short of it (tilt
    0.2 at 0.077, the tilt drifting by 0.42 of itself; lambda^2 a/g = 0.012 at tilt 0.05
    and 0.1) it held and passed."""
    stiffness = _tilt_stiffness(p, p.speed)
    span = _duration(p)
    tilt_span, speed_span = _drift_span(p)
    held = 0 < p.tilt + tilt_span < math.pi / 2
    end = _tilt_stiffness(p, p.speed + speed_span, p.tilt + tilt_span) if held else 0.0
    period = 2 * math.pi / math.sqrt(stiffness * p.g / p.radius)
    if held and abs(end / stiffness - 1) * max(1.0, period / span) < 0.1:
        # lambda^2 moves by under 0.1 of itself over the run at the start's drift, and
        # under 0.1 of itself a period: the drift (~ 1/lambda^2) stays within 0.1 of its
        # start's, which cannot carry it to either limit
        return None
    axial, diametral = theory.thin_disk_inertia(p.mass, p.radius)
    step = span / DRIFT_STEPS

    def slope(state: np.ndarray) -> np.ndarray | None:
        tilt, speed = state
        if not 0 < tilt < math.pi / 2 or _tilt_stiffness(p, speed, tilt) <= 0:
            return None
        soft = _circle_state(p, tilt, speed)
        rate = theory.disk_circle_tilt_drift(
            p.radius,
            p.mass,
            axial,
            diametral,
            p.g,
            tilt,
            speed,
            soft["precession_rate"],
            soft["creep"],
        )
        return np.array([rate, soft["power"] / (1.75 * p.mass * speed)])

    state = np.array([p.tilt, p.speed])
    for n in range(DRIFT_STEPS):
        k1 = slope(state)
        k2 = None if k1 is None else slope(state + step / 2 * k1)
        k3 = None if k2 is None else slope(state + step / 2 * k2)
        k4 = None if k3 is None else slope(state + step * k3)
        if k4 is None:
            return n * step
        state = state + step * (k1 + 2 * k2 + 2 * k3 + k4) / 6
        if not 0 < state[0] < math.pi / 2:
            return (n + 1) * step
        previous, stiffness = stiffness, _tilt_stiffness(p, state[1], state[0])
        if stiffness <= 0:
            return (n + 1) * step
        period = 2 * math.pi / math.sqrt(stiffness * p.g / p.radius)
        if abs(stiffness - previous) / step * period >= stiffness:
            return (n + 1) * step
    return None


def _check_stable(p: DiskCircleParams) -> None:
    """Refuse a steady circle the rigid thin disk cannot keep: inside the band of speeds
    :func:`analytic.rolling.disk_circle_unstable_speeds` (7.15-7.16, the linearized
    Euler-angle equations about the circle) its tilt's small oscillation grows as
    exp(sqrt(-lambda^2) t) and the disk falls. The band's lower edge always lies inside
    the pivoting refusal (R < 2a; R/a = 0.069 at tilt 0.1), so only its upper edge
    V_high bounds what the lab accepts (0.561 m/s at tilt 0.1, the upright disk's
    sqrt(g a/3) = 0.572 as the tilt -> 0; above tilt 0.21 the whole band is a pivot).
    MuJoCo's soft disk keeps the same bound: at tilt 0.1 over ten turns it fell at
    0.999 V_high and held at 1.001 V_high. Just above the bound the circle is stable
    but soft in tilt: refused where the run is shorter than one period of the tilt's
    oscillation, 2 pi/lambda (the run's means and slopes then take a part cycle of it,
    whose size near the bound grows as g/(a lambda^2): at tilt 0.086, 0.73 turns,
    lambda^2 a/g = 0.0034, a 10.8-s period against a 4.6-s run, the rate read 4.95x its
    tolerance and the path radius 1.27x), and, as the creep drifts its tilt as
    1/lambda^2, where that
    drift carries it to the bound within the run (:func:`_time_to_fall`); short of it the
    tolerances carry the drift's second order (:func:`_drift_second_order`)."""
    stiffness = _tilt_stiffness(p, p.speed)
    if stiffness < 0:
        axial, diametral = theory.thin_disk_inertia(p.mass, p.radius)
        band = theory.disk_circle_unstable_speeds(p.radius, p.mass, axial, diametral, p.g, p.tilt)
        raise InputError(
            f"this steady circle is unstable: at tilt = {p.tilt:g} rad the rolling disk "
            f"needs speed >= {band[1]:.4g} m/s to keep it (at speed = {p.speed:g} m/s its "
            f"tilt's small oscillation grows at {math.sqrt(-stiffness * p.g / p.radius):.3g} "
            "/s and the disk falls): raise the speed or the tilt"
        )
    period = 2 * math.pi / math.sqrt(stiffness * p.g / p.radius)
    if period > _duration(p):
        raise InputError(
            f"this steady circle is soft in tilt (tilt = {p.tilt:g} rad, speed = "
            f"{p.speed:g} m/s, near its stability bound: lambda^2 a/g = {stiffness:.3g}): "
            f"its tilt oscillates with a period of {period:.3g} s, longer than the "
            f"{_duration(p):.3g}-s run, whose means would take a part of one oscillation; "
            f"raise the turns to >= {p.turns * period / _duration(p):.3g} or the speed"
        )
    reached = _time_to_fall(p)
    if reached is not None:
        raise InputError(
            f"the soft contact's creep drifts this circle's tilt (tilt = {p.tilt:g} rad, "
            f"speed = {p.speed:g} m/s) toward its stability bound: {reached:.3g} s into "
            f"the {_duration(p):.3g}-s run its stiffness in tilt lambda^2 reaches 0 or "
            "changes by more than itself within one period of the tilt's oscillation, "
            "which then no longer follows the steady circle, and the disk would fall; "
            "lower the turns or the contact_timeconst, or raise the speed"
        )


@register
class RollingDiskCircle(System):
    overlays = (
        Trail("disk", name="disk_path", role="marker", description="the path of the disk's centre"),
    )
    name = "rolling_disk_circle"
    view_plot = Plot("lean", ("disk",), "lean of the disk")
    title = "Rolling disk in steady circular motion"
    section = "7.15"
    tags = ("rolling", "contact", "core", "rigid body", "gyroscopic")
    model_file = "rolling/disk.xml"
    Params = DiskCircleParams
    integrator = "RK4"
    named_elements = ("disk", "floor", "disk_pos", "disk_vel", "disk_angvel", "disk_axis")
    notes = NOTES_CIRCLE + contact_accuracy_note(DISK_STEPS_PER_TIMECONST)
    quantities = (
        Quantity(
            "precession_rate",
            "rad/s",
            "rate of the heading (raw), against the soft-contact steady circle at the "
            "run's mean tilt and speed (the prediction is evaluated at that measured state)",
            "relative",
            _rate_tolerance,
            "the fitted slope is a weighted mean of $\\Omega$ over the slow drift of the "
            "speed and the tilt: second order, 1/10 of $\\Omega$'s second difference along "
            "the predicted drift (at least $(|P| T/E)^2/80$, the speed's); plus the "
            "tangential creep the closed form's rolling condition leaves out, $2 v_t/V$, "
            "$v_t/V = (V'/V)/B$, "
            "$B = 2/(d_{max} t_c)$; plus RK4's $(w_3 h)^4/120$ on the spin, 0.2 of it "
            "(measured 0.13-0.15); x SAFETY. bound: the creep's share is measured (0.1 to "
            "1.2 of $v_t/V$), not derived, and taken at its largest: where it is small the "
            "margin is wide (89x at a seeded point, a = 31 mm, tc 1.9 ms)",
        ),
        Quantity(
            "path_radius",
            "m",
            "radius of the centre's path (least-squares circle, raw), "
            "against the steady circle at the mean tilt and speed",
            "relative",
            _radius_tolerance,
            "the circle fitted to the slow spiral: second order in the drift, "
            "$0.25 (|P| T/E)^2$ (measured 0.14 of it; the tilt's drift "
            "$|\\dot\\theta| T/\\theta$ where larger), plus the tangential creep's "
            "$2 v_t/V$ and RK4's "
            "$(w_3 h)^4/120$ on the spin and the positions' round-off as a random walk, "
            "$4 \\epsilon \\sqrt{N}$; x SAFETY",
        ),
        Quantity(
            "spin",
            "rad/s",
            "angular velocity on the disk's axis (raw mean), against the steady circle "
            "at the mean tilt and speed",
            "relative",
            _spin_tolerance,
            "the tangential slip the closed form's rolling condition leaves out: the "
            "friction rows turn with the heading, so the tangential row slips at "
            "$(\\Omega/B) v_c$, $B = 2/(d_{max} t_c)$ (measured 0.95 to 1.2 of it), x 1.25, "
            "x SAFETY; the spin is linear in the speed, so the drift's mean is exact; plus "
            "the round-off a settled state keeps, $4 \\epsilon\\, t_c/h$ (the rows damp a "
            "step's rounding within $t_c$)",
        ),
        Quantity(
            "depth",
            "m",
            "penetration: rim height over the floor minus the centre's (raw mean), against "
            "the steady circle's at the mean tilt and speed",
            "relative",
            _depth_tolerance,
            "the closed form with the normal row's $a_n$ at the run's mean tilt and speed: "
            "second order in the drift of speed and tilt, 1/6 of the depth's second "
            "difference along it (at least $(|P| T/E)^2/48$); RK4 on the normal row, "
            "$s \\kappa^2 (h/(d_{max} t_c))^4/120$ ($s$ the rolling's share of the depth, "
            "$\\kappa$ the row's stiffening by the impedance's slope; measured 0.99 to 1.05 "
            "of it at 7 points); the heights' round-off $4 \\epsilon a/x$; and a step-free "
            "offset (measured 0.1 to 1.2 of $(x/a)^2$, not derived), carried by $(x/a)^2$; "
            "x SAFETY (the run starts with the creep's tilt drift, so no nutation is left "
            "for the mean to take a part cycle of). bound: the step-free offset is "
            "measured, not derived, and carried at its largest share of $(x/a)^2$: where "
            "its share is small the margin is wide (0.012 of it at a seeded point, tilt "
            "0.07, a = 0.19 m, tc 26.5 ms: 414x; 0.095 at tc 20 ms, 0.30 at the defaults, "
            "1.2 at tc 5 ms: it falls as tc grows, a law not found)",
        ),
        Quantity(
            "power",
            "W",
            "rate of change of the energy (the soft contact's creep dissipates it), against "
            "the radial creep's power at the tilt and speed weighted as the energy's "
            "slope weighs them, plus the normal row's work "
            "as the disk sinks, $-m g x'$",
            "relative",
            _power_tolerance,
            "the radial creep's closed form has steady rows; their slip velocity turns with "
            "the heading, which lowers the creep by $(\\Omega/B)^2$, $B = 2/(d_{max} t_c)$ "
            "(measured 0.83 to 1.46 of it): 1.5 of it; the step's part, the larger of 8 "
            "$(w_3 h)^4/120$ on the spin (measured 5.9 and 6.6 of it) and 0.5 "
            "$(h/(d_{max} t_c))^4/120$ on the contact rows (measured 0.03 to 0.43 of it, "
            "steeper than $h^4$); the energy's round-off as a "
            "random walk, $4 \\epsilon \\sqrt{N}$ over the energy lost, $|P| T/E$; the "
            "power's curvature over the run, $(|P| T/E)^2/4$ (measured 0.16 of it), or 1/10 "
            "of its second difference along the drift of speed and tilt where larger (the "
            "prediction is at the state the energy's slope weighs); x SAFETY. "
            "bound: the round-off walk is an estimate of a random sum (read 0.08 and 1.4 of "
            "it at h and h/2 at the all-minimum corner, where it dominates)",
        ),
        Quantity(
            "precession_rigid_ratio",
            "rad/s",
            "the simulated $\\Omega$ against the rigid contact's steady "
            "circle (same rounded rim) at the mean tilt and speed: the error is the soft "
            "contact's own gap (informational)",
            "relative",
            lambda p, dt: (
                1.2 * _circle_gap(p, _circle_state(p, p.tilt, p.speed, soft=False))
                + _rate_tolerance(p, dt)
            ),
            "informational: the gap to a rigid contact the model does not have; the "
            "closed-form gap between soft and rigid contact, x1.2, for scale. Its "
            "convergence as $t_c^2$ is the graded check",
            graded=False,
        ),
        Quantity(
            "precession_textbook_ratio",
            "rad/s",
            "the simulated $\\Omega$ against the textbook's thin disk "
            "(sharp rim, rigid contact) at the mean tilt and speed (informational)",
            "relative",
            lambda p, dt: (
                1.2 * _circle_gap(p, _circle_state(p, p.tilt, p.speed, rim=False))
                + _rate_tolerance(p, dt)
            ),
            "informational: the gap of rounded rim and soft contact to the textbook's "
            "idealization; the closed-form gap, x1.2, for scale",
            graded=False,
        ),
    )
    convergence = Convergence(
        "precession_rigid_ratio",
        factors=(2.0, 1.0, 0.5),
        expected_order=2.0,
        parameter="contact_timeconst",
    )

    def check(self, p: DiskCircleParams) -> None:
        soft = _circle_soft(p)
        if soft["path_radius"] < 2 * p.radius:
            raise InputError(
                f"tilt = {p.tilt:g} rad at speed = {p.speed:g} m/s gives a circle of radius "
                f"{soft['path_radius']:.3g} m, under twice the disk's radius: the disk would "
                "pivot rather than roll on a circle; raise the speed or lower the tilt"
            )
        _check_stable(p)
        if soft["depth"] > MAX_PENETRATION_RATIO * p.radius:
            raise InputError(
                f"contact_timeconst = {p.contact_timeconst:g} s is too soft for radius = "
                f"{p.radius:g} m: the disk would sink {soft['depth']:.3g} m"
            )
        friction = soft["precession_rate"] ** 2 * soft["path_radius"] / p.g
        if friction > p.mu:
            raise InputError(
                f"mu = {p.mu:g} cannot hold the disk on its circle: the centripetal force "
                f"needs mu >= Omega^2 R / g = {friction:.3g}"
            )

    def edit(self, spec: mujoco.MjSpec, p: DiskCircleParams) -> None:
        _edit_disk(spec, p)

    def timestep(self, p: DiskCircleParams) -> float:
        return p.contact_timeconst / DISK_STEPS_PER_TIMECONST

    def default_accuracy(self, p: DiskCircleParams) -> float:
        """The soft contact's closed-form gap to the textbook's rigid contact for the
        convergence quantity: what the contact time constant costs (the step does not
        set it)."""
        return _circle_gap(p, _circle_state(p, p.tilt, p.speed, soft=False))

    def duration(self, p: DiskCircleParams) -> float:
        return _duration(p)

    def initial_states(self, data: mujoco.MjData, p: DiskCircleParams) -> Iterator[None]:
        soft = _circle_soft(p)
        omega, spin3 = soft["precession_rate"], soft["spin"]
        centre, rotation = _disk_pose(p.radius, p.tilt, soft["depth"], soft["path_radius"])
        axis = rotation[:, 2]
        angular = omega * np.array([0.0, 0.0, 1.0]) + (spin3 - omega * math.sin(p.tilt)) * axis
        # the tilt already drifting as the creep makes it (the slow spiral's own rate):
        # about n x z / cos(theta), and the centre rolls with it, -w' x d
        tilting = _tilt_drift(p) * np.cross(axis, [0.0, 0.0, 1.0]) / math.cos(p.tilt)
        rho, sigma = theory.ellipsoid_rim_contact(p.radius, RIM_HALF_THICKNESS, p.tilt)
        to_contact = -rho * rotation[:, 1] - sigma * axis + [0.0, 0.0, soft["depth"] / 2]
        joint = data.joint("disk")
        joint.qpos[:3] = centre
        joint.qpos[3:] = _quat(rotation)
        # the centre moves on the circle, and outward at the contact's radial creep
        joint.qvel[:3] = np.array([soft["creep"], p.speed, 0.0]) - np.cross(tilting, to_contact)
        angular = angular + tilting
        joint.qvel[3:] = rotation.T @ angular  # a free joint's angular velocity is local
        yield

    def measure(self, trajectories: list[Trajectory], p: DiskCircleParams) -> dict[str, float]:
        traj = trajectories[0]
        _check_step(traj.timestep, p.contact_timeconst)
        pos, axis = traj.sensor("disk_pos"), traj.sensor("disk_axis")
        vel, angvel = traj.sensor("disk_vel"), traj.sensor("disk_angvel")
        heading = np.unwrap(np.arctan2(axis[:, 1], axis[:, 0]))
        # measure.rate(t, heading) unwraps it again, which changes no sample where no step
        # turns it by pi or more (np.unwrap corrects those alone): its fit, without that pass
        unwrapped = np.max(np.abs(np.diff(heading))) < math.pi
        rated = heading if unwrapped else np.unwrap(heading)
        rim = np.hypot(p.radius * np.sqrt(1 - axis[:, 2] ** 2), RIM_HALF_THICKNESS * axis[:, 2])
        tilt, speed = np.arcsin(axis[:, 2]), np.hypot(vel[:, 0], vel[:, 1])
        _check_held(tilt, p)
        on_axis = _row_sum(angvel * axis)
        depth = rim - pos[:, 2]
        # the least-squares slopes against the run's clock, in one solve: the heading's
        # (the precession rate), the energy's (the power), the tilt's and the speed's
        slopes = measure.polyfit_each(
            traj.time, [rated, _disk_energy(traj, p, on_axis), tilt, speed], 1
        )
        omega, power, tilt_rate, speed_rate = (float(c[0]) for c in slopes)
        # a least-squares slope of the heading is a mean of its rate with parabolic weights
        centred = traj.time - 0.5 * (traj.time[0] + traj.time[-1])
        slope_weights = centred[-1] ** 2 - centred**2 + (traj.time[1] - traj.time[0]) ** 2
        # the raw measured values; the closed forms are in predict (at the parameters)
        return {
            "precession_rate": omega,
            "path_radius": _circle_fit(pos[:, 0], pos[:, 1]),
            "spin": float(np.mean(on_axis)),
            "depth": float(np.mean(depth)),
            "power": power,
            "precession_rigid_ratio": omega,
            "precession_textbook_ratio": omega,
            "mean_tilt": float(np.mean(tilt)),
            "mean_speed": float(np.mean(speed)),
            # their trends over the run (least-squares slopes) and its length
            "tilt_rate": tilt_rate,
            "speed_rate": speed_rate,
            "run_time": float(traj.time[-1] - traj.time[0]),
            # the state weighted as the heading's fitted slope weighs the rate
            "rate_tilt": float(np.average(tilt, weights=slope_weights)),
            "rate_speed": float(np.average(speed, weights=slope_weights)),
            # the wobble's size at the run's start and end (predict_measured's refusal)
            **_contact_shake(traj.time, depth, tilt, heading, traj.timestep),
        }

    def predict_measured(
        self, p: DiskCircleParams, measured: Mapping[str, float]
    ) -> dict[str, float]:
        """The steady circle at the run's mean tilt and speed (the disk slowly loses speed,
        8.6e-4 of it by mid-run at the defaults, so the parameters' circle is 1.2e-3 off in
        Omega): the relation holds there to second order in the drift. The depth drifts with
        the state: x' from the closed-form depth at the run's fitted first and last states
        (mean -+ slope x T/2), and the normal row's damping B x' moves the mean depth
        (:func:`analytic.rolling.disk_soft_steady_circle`, ``sink_rate``). The energy's slope
        is the contact rows' power: the radial creep's f_x v_c, plus the normal row's work as
        the disk sinks, -m g x' (the normal force m g at the normal velocity -x') [W], at the
        state weighted as a least-squares slope weighs (parabolically, as the heading's): at
        the uniform mean state a tilt curving in time (near the stability bound, where the
        creep drifts it as 1/lambda^2) left the weights' difference, theta'' T^2/60 (the
        uniform mean of u^2 is T^2/12, the weighted T^2/20), times P's sensitivity (P ~
        theta^2 on a large circle): at tilt 0.05, 10 turns, lambda^2 a/g = 0.04, 5.2e-5
        estimated from the run's fitted theta'', the error 5.5e-5 at the mean state, 1.8e-5
        at the weighted one. At the defaults the predicted power moves by 3.1e-7."""
        _check_steady_contact(p, measured)
        tilt, speed = measured["mean_tilt"], measured["mean_speed"]
        half = 0.5 * measured["run_time"]
        first = _circle_state(
            p, tilt - half * measured["tilt_rate"], speed - half * measured["speed_rate"]
        )
        last = _circle_state(
            p, tilt + half * measured["tilt_rate"], speed + half * measured["speed_rate"]
        )
        sink = (last["depth"] - first["depth"]) / measured["run_time"]
        at_state = _circle_state(p, tilt, speed, sink_rate=sink)
        # the heading's slope weighs the rate parabolically over the run, and the energy's
        # slope weighs the power the same way: their state
        weighted = measured["rate_tilt"], measured["rate_speed"]
        at_weighted = _circle_state(p, *weighted, sink_rate=sink)
        return self.predict(p) | {
            "precession_rate": at_weighted["precession_rate"],
            "path_radius": at_state["path_radius"],
            "spin": at_state["spin"],
            "depth": at_state["depth"],
            "power": at_weighted["power"] - p.mass * p.g * sink,
            "precession_rigid_ratio": _circle_state(p, *weighted, soft=False)["precession_rate"],
            "precession_textbook_ratio": _circle_state(p, *weighted, rim=False)["precession_rate"],
        }

    def predict(self, p: DiskCircleParams) -> dict[str, float]:
        soft = _circle_soft(p)
        return {
            "precession_rate": soft["precession_rate"],
            "path_radius": soft["path_radius"],
            "spin": soft["spin"],
            "depth": soft["depth"],
            "power": soft["power"],
            **_circle_ideal(p),
        }
