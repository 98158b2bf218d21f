"""Oblique impact of a sphere on a plane, smooth and rough (Housner & Hudson 4.4): the
declaration of ``oblique_impact``; the family's shared helpers are in
``labs.impact.common``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

from analytic import impact as theory
from labs.engine.overlays import Plot, Trail, Vector
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import (
    BOUND,
    EPS,
    FLOOR,
    SAFETY,
    default_steps,
    rk4_phase_error,
    roundoff_over_run,
)
from labs.impact.common import (
    IMPEDANCE,
    START_OVERLAP,
    ContactParams,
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
class ObliqueParams(ContactParams):
    normal_speed: float = param(
        1.0,
        unit="m/s",
        min=0.05,
        max=10.0,
        description="approach speed v_n along the plane's normal",
    )
    tangential_speed: float = param(
        2.0,
        unit="m/s",
        min=0.0,
        max=20.0,
        description="speed v_t along the plane (the second case runs at v_t / 4)",
    )
    friction: float = param(
        0.2, unit="1", min=0.01, max=2.0, description="Coulomb coefficient $\\mu$ of the rough ball"
    )


OBLIQUE_RADIUS = 0.05


#: the second case's tangential speed, as a fraction of the first's
SLOWER_SLIDE = 0.25


def _oblique_response(p: ObliqueParams) -> theory.ContactResponse:
    k, b = stiffness_damping(p)
    return theory.contact_response(
        p.normal_speed, k, b, impedance=IMPEDANCE, start_depth=-START_OVERLAP
    )


def _oblique_tolerance(p: ObliqueParams, dt: float) -> float:
    """Relative, on e: RK4 over the contact, SAFETY (w h)^4/120 of the impact speed (over e
    v_n), the release's kink when it falls inside a step, and round-off over the run's
    steps: the exit speed over the approach speed is a ratio of two sensor readings, each
    carrying 4 eps per step (at 1950 steps a contact, where RK4 is below 1e-15, the error
    is 6.6e-14 against 2.6e-12; FLOOR's 1e-10 was 2000x above it)."""
    k, _ = stiffness_damping(p)
    tolerance = (
        SAFETY * rk4_phase_error(math.sqrt(k), dt) + roundoff_over_run(p, dt)
    ) / p.restitution
    if not _release_on_grid(_oblique_response(p), dt):
        tolerance += kink_error(p, dt, p.normal_speed)
    return tolerance


#: the rough ball's velocity round-off, in units of eps |v| sqrt(N/12): its rms over runs
#: where the cone binds (:func:`_coulomb_tolerance`), measured 0.39 (1226 runs), rounded up
COULOMB_WALK = 0.5


def _coulomb_tolerance(p: ObliqueParams, dt: float) -> float:
    """Absolute, on J_t/(mu J_n) - 1, where the cone binds (elsewhere the reading is 0, the
    ratio below 1 by at least 1.3e-3 over 1500 random points): SAFETY x COULOMB_WALK
    eps sqrt(N/12) (v_t/(mu J_n) + v_n/J_n), J_n = (1 + e) v_n.

    MuJoCo's elliptic cone puts a sliding contact's force on the cone |f_t| = mu f_n to
    round-off (RK4's stages are a positive combination of such forces), so a binding
    impulse ratio is mu, and what the reading shows is the velocities' round-off: J_t and
    J_n are velocity changes, each step's update of v rounding by up to half an ulp of it
    (random in sign, variance ulp^2/12), a walk of rms ~eps |v| sqrt(N/12), relative
    eps sqrt(N/12) v/J: largest for a fast slide (v_t up to 20 m/s) with small friction
    (J_t of a few mm/s), where a change of 1e-3 of v_t is read. Over 1500 random points
    (1226 binding runs): the reading in units of eps sqrt(N/12) (v_t/J_t + v_n/J_n) has
    rms 0.39 (0.46 to 0.34 from N < 200 to N > 1000, flat: a walk), mean -0.003 (sign at
    random), at most 1.97; the excess reached 2.07e4 eps = 4.6e-12 (the fixed 1e-9 was a
    bound 217x to 1e6x above it). The tolerance takes v_t, the faster of the two runs, and
    mu J_n for J_t (J_t <= mu J_n), so it bounds the slower run's walk from above: in its
    own units the readings have rms 0.29, median 0.10, at most 1.23 (1584 runs at 3000
    random points, 946 readings above 0), margins (tolerance over a nonzero reading)
    median 23 and 25 at two seeds, at least 1.42, 163 above 100 (at most 1.0e4): a
    bound, not an estimate of each reading."""
    normal_impulse = (1 + p.restitution) * p.normal_speed
    scale = (p.tangential_speed / p.friction + p.normal_speed) / normal_impulse
    walk = math.sqrt(default_steps(p, dt) / 12)
    return SAFETY * COULOMB_WALK * EPS * walk * scale


def _reflection_tolerance(p: ObliqueParams, dt: float) -> float:
    """Absolute (rad): the angle atan(v_t / (e v_n)) moves by sin(2 alpha)/2 de/e when e
    does (alpha the angle itself), so the restitution's bound (round-off included) times
    that factor."""
    alpha = math.atan2(p.tangential_speed, p.restitution * p.normal_speed)
    return abs(math.sin(2 * alpha)) / 2 * _oblique_tolerance(p, dt)


@register
class ObliqueImpact(System):
    name = "oblique_impact"
    view_plot = Plot("speed", ("smooth", "rough"), "speeds of the balls")
    title = "Oblique impact of a sphere on a plane, smooth and rough"
    section = "4.4"
    tags = ("impact", "core", "contact", "friction")
    model_file = "impact/wall.xml"
    Params = ObliqueParams
    integrator = "RK4"
    named_elements = ("smooth", "rough", "floor", "smooth_vel", "rough_vel", "rough_spin")
    overlays = (
        Trail("smooth", name="smooth_path", role="ball", description="the smooth ball"),
        Trail("rough", name="rough_path", role="body_secondary", description="the rough ball"),
        Vector(
            "smooth_velocity",
            at="smooth",
            kind="sensor",
            sensor="smooth_vel",
            scale=0.05,
            unit="m/s",
            description="1 m/s draws 5 cm",
        ),
        Vector(
            "rough_velocity",
            at="rough",
            kind="sensor",
            sensor="rough_vel",
            scale=0.05,
            unit="m/s",
            description="1 m/s draws 5 cm",
        ),
    )
    notes = (
        "Textbook, smooth plane: the tangential velocity is kept and the normal one reversed "
        "and scaled by $e$; MuJoCo's frictionless contact (condim 1) does exactly that, the "
        "tangential velocity to roundoff. Textbook, rough plane (Coulomb, instantaneous): "
        "the tangential impulse is $\\min(\\mu J_n, J_{stick})$, $J_n = (1 + e) v_n$, "
        "$J_{stick} = 2 v_t / 7$ for a solid sphere, so the ball either slides throughout "
        "or leaves rolling at $5 v_t/7$. MuJoCo (condim 3, elliptic cone): the tangential "
        "impulse never exceeds $\\mu J_n$ (the quantity coulomb_excess), but it is much "
        "smaller than the "
        "textbook's: its friction is soft too, a dashpot on the slip velocity with the "
        "normal contact's rate $b$ (1/s) that the cone caps at $\\mu f_n$. Inside the cone "
        "the slip decays as $e^{-b t}$, and an impact lasts $t_f \\approx t_c$, so "
        "$b t_f = 2 \\zeta \\pi t_f / t_c$ (0.71 at $e = 0.7$) is too short to stop it. "
        "Measured at the defaults ($e = 0.7$, $\\mu = 0.2$, $v_n = 1$ m/s): $v_t = 2$ m/s: "
        "$J_t / J_n = 0.159$ against the textbook's $\\mu = 0.2$ (sliding; the cone binds "
        "only near the end, when $f_n$ is small); $v_t = 0.5$ m/s: $J_t / J_n = 0.044$ "
        "against 0.084, and the ball leaves still slipping at 0.244 m/s instead of rolling "
        "(the textbook's $5 v_t/7 = 0.357$, MuJoCo's 0.426). A slip dashpot "
        "$f_t = m b u (2/7)$ capped at $\\mu f_n$, integrated "
        "alongside the normal contact, gives 0.153 and 0.042 for these ratios: the "
        "mechanism, within 4 %, but not MuJoCo's exact soft-cone solution, so the lab "
        "reports these numbers rather than testing them. Friction also moves the normal "
        "restitution: 0.7042 and 0.7007 for 0.7 (the elliptic cone couples the normal and "
        "friction forces). impratio (1 to 100) and a pyramidal cone change these by less "
        "than 1 %."
    )
    quantities = (
        Quantity(
            "smooth_restitution",
            "1",
            "smooth ball: normal exit / approach speed",
            "relative",
            lambda p, dt: _oblique_tolerance(p, dt),
            "RK4 over the contact, $5 (\\omega h)^4/120$; release on the step grid; "
            "round-off $4 \\epsilon N$; the prediction is the contact's own e, with the "
            "start's 1e-12 m overlap",
        ),
        Quantity(
            "smooth_tangential_change",
            "m/s",
            "smooth ball: change of $v_t$ (ideal 0)",
            "absolute",
            lambda p, dt: roundoff_over_run(p, dt, 1 + p.tangential_speed),
            f"{BOUND} a frictionless contact has no tangential force: round-off, "
            "$4 \\epsilon N (1 + v_t)$ over the $N$ steps",
        ),
        Quantity(
            "reflection_angle",
            "rad",
            "smooth ball: angle from the normal after the impact, $\\arctan(v_t / (e v_n))$",
            "absolute",
            lambda p, dt: _reflection_tolerance(p, dt),
            "$d\\alpha = \\sin(2 \\alpha)/2\\; de/e$: the restitution's bound times that",
        ),
        Quantity(
            "coulomb_excess",
            "1",
            "rough ball, both cases: $\\max(0, J_t/(\\mu J_n) - 1)$, "
            "the tangential impulse beyond Coulomb's limit",
            "absolute",
            lambda p, dt: _coulomb_tolerance(p, dt),
            f"{BOUND} the elliptic cone puts a sliding contact's force on $|f_t| = \\mu f_n$ to "
            "round-off, so a binding impulse ratio reads the velocities' round-off: a walk of "
            "rms $\\epsilon |v| \\sqrt{N/12}$ over the $N$ steps, relative to the impulses "
            f"($v_t/(\\mu J_n) + v_n/J_n$), 0.39 of that measured, x{SAFETY:g} x 0.5; "
            "for the faster of the two runs; most readings are the slower run's or a walk far "
            "below its rms, so the margins spread (median 24, 163 of 946 above 100 over 3000 "
            "random points); 0 where the cone does not bind",
        ),
        Quantity(
            "friction_lever_arm",
            "m",
            "rough ball: $(2/5) r^2 \\omega / J_t$, the arm of the "
            "friction impulse about the centre (textbook: r)",
            "absolute",
            lambda p, dt: _oblique_response(p).max_penetration / 4 + FLOOR,
            "MuJoCo puts the contact point midway through the overlap, so the arm is "
            "$r - \\mathrm{depth}/2$, between $r - \\mathrm{depth}_{max}/2$ and $r$: predicted the "
            "middle, "
            "tolerance half the range",
        ),
    )
    convergence = Convergence(
        "smooth_restitution", factors=(4.0, 2.0, 1.0, 0.5), expected_order=4.0
    )

    def check(self, p: ObliqueParams) -> None:
        check_contact(p)
        check_depth(_oblique_response(p).max_penetration, OBLIQUE_RADIUS / 2, "ball and plane")

    def edit(self, spec: mujoco.MjSpec, p: ObliqueParams) -> None:
        set_contact(spec, p, ("smooth", "rough", "floor"))
        floor = spec.geom("floor")
        floor.condim = 1
        floor.friction = [0.0, 0.0, 0.0]
        spec.geom("rough").friction = [p.friction, 0.0, 0.0]

    def timestep(self, p: ObliqueParams) -> float:
        return aligned_timestep(p, _oblique_response(p).force_time)

    def step_grid(self, p: ObliqueParams) -> tuple[float, int]:
        # an --accuracy step keeps the reference impact's release on a step boundary, in
        # a multiple of 8 steps, as the default's does (aligned_timestep)
        return _oblique_response(p).force_time, 8

    def duration(self, p: ObliqueParams) -> float:
        return 1.5 * _oblique_response(p).contact_time

    def initial_states(self, data: mujoco.MjData, p: ObliqueParams) -> Iterator[None]:
        for fraction in (1.0, SLOWER_SLIDE):
            for ball in ("smooth", "rough"):
                joint = data.joint(ball)
                joint.qpos[2] = OBLIQUE_RADIUS - START_OVERLAP
                joint.qvel[0] = fraction * p.tangential_speed
                joint.qvel[2] = -p.normal_speed
            yield

    def measure(self, trajectories: list[Trajectory], p: ObliqueParams) -> dict[str, float]:
        first = trajectories[0]
        smooth = first.sensor("smooth_vel")
        excess, arm = 0.0, OBLIQUE_RADIUS
        for traj in trajectories:
            rough = traj.sensor("rough_vel")
            if rough[-1, 2] <= 0 or traj.sensor("smooth_vel")[-1, 2] <= 0:
                raise ValueError("a ball did not leave the plane")
            normal = rough[-1, 2] - rough[0, 2]
            tangential = rough[0, 0] - rough[-1, 0]
            excess = max(excess, tangential / (p.friction * normal) - 1)
            if tangential > 1e-9:
                spin = traj.sensor("rough_spin")[-1, 1]
                arm = 0.4 * OBLIQUE_RADIUS**2 * spin / tangential
        return {
            "smooth_restitution": float(smooth[-1, 2] / -smooth[0, 2]),
            "smooth_tangential_change": float(abs(smooth[-1, 0] - smooth[0, 0])),
            "reflection_angle": float(math.atan2(smooth[-1, 0], smooth[-1, 2])),
            "coulomb_excess": float(max(excess, 0.0)),
            "friction_lever_arm": float(arm),
        }

    def predict(self, p: ObliqueParams) -> dict[str, float]:
        # the contact's own e: the asked one, plus what the START_OVERLAP (1e-12 m) the
        # run starts with adds, about w x overlap / v_n (6.0e-10 at v_n = 0.09 m/s,
        # t_c = 0.01 s: the whole error the range test found at steps_per_contact 1950,
        # proportional to the overlap when it was varied from 1e-13 to 1e-10 m)
        restitution = _oblique_response(p).exit_speed / p.normal_speed
        normal, tangential = theory.oblique_frictionless(
            p.normal_speed, p.tangential_speed, restitution
        )
        return {
            "smooth_restitution": restitution,
            "smooth_tangential_change": 0.0,
            "reflection_angle": math.atan2(tangential, normal),
            "coulomb_excess": 0.0,
            "friction_lever_arm": OBLIQUE_RADIUS - _oblique_response(p).max_penetration / 4,
        }
