"""Newton's cradle: touching and gapped rows of balls (Housner & Hudson 4.4): the declaration
of ``newtons_cradle``; the family's shared helpers are in ``labs.impact.common``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import closed_form_cache
from analytic import impact as theory
from labs.engine.errors import InputError
from labs.engine.overlays import Plot
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import BOUND, EPS, roundoff_over_run
from labs.impact.common import (
    IMPEDANCE,
    SOLVER_TOLERANCE,
    START_OVERLAP,
    ContactParams,
    aligned_timestep,
    check_contact,
    check_depth,
    jump_error,
    rk4_contact_error,
    set_contact,
    stiffness_damping,
)

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory


@dataclass(frozen=True)
class CradleParams(ContactParams):
    restitution: float = param(
        0.8,
        unit="1",
        min=0.3,
        max=1.0,
        description="coefficient of restitution e asked of each contact "
        "(below 0.3 the gapped row collapses into endless "
        "slow collisions)",
    )
    n_balls: float = param(
        5.0,
        unit="1",
        min=3.0,
        max=5.0,
        description="number of balls in the row (3, 4 or 5)",
        integer=True,
    )
    speed: float = param(
        1.0,
        unit="m/s",
        min=0.05,
        max=5.0,
        description="speed $v_0$ of the first ball as it touches the second",
    )
    gap: float = param(
        0.03,
        unit="m",
        min=0.0,
        max=0.2,
        description="gap between resting neighbours in the gapped case",
    )


CRADLE_RADIUS = 0.025


CRADLE_MASS = 0.1


MAX_BALLS = 5


def _cradle_n(p: CradleParams) -> int:
    return int(p.n_balls)


def _cradle_response(p: CradleParams) -> theory.ContactResponse:
    k, b = stiffness_damping(p)
    return theory.contact_response(p.speed, k, b, impedance=IMPEDANCE, start_depth=-START_OVERLAP)


def _first_exchange(p: CradleParams) -> float:
    """The gapped row's first exchange, (1 + e)/2 of the contact's own e (the struck ball's
    share of the speed, a binary collision of equal masses; section 4.4)."""
    return (1 + _cradle_response(p).exit_speed / p.speed) / 2


def _cradle_positions(p: CradleParams, gap: float) -> np.ndarray:
    """Ball centres: ball 1 overlapping ball 2 by START_OVERLAP, the others ``gap`` apart."""
    n = _cradle_n(p)
    x = np.zeros(n)
    x[1] = 2 * CRADLE_RADIUS - START_OVERLAP
    for i in range(2, n):
        x[i] = x[i - 1] + 2 * CRADLE_RADIUS + gap
    return x


def _cradle_duration(p: CradleParams) -> float:
    """Time for the gapped row's collisions: n - 1 contacts and the gaps at the slowest
    speed a struck ball carries, (1 + e) v0 / 2, plus the same again as margin."""
    n = _cradle_n(p)
    contact = _cradle_response(p).contact_time
    return 2 * ((n - 1) * contact + (n - 2) * p.gap / ((1 + p.restitution) * p.speed / 2))


def _cradle_touching_reference(p: CradleParams) -> np.ndarray:
    """The touching row's final velocities under the soft-contact law (the reference)."""
    return _cradle_touching_releases(p)[0]


def _cradle_ideal(p: CradleParams, gap: float) -> np.ndarray:
    n = _cradle_n(p)
    velocities = np.zeros(n)
    velocities[0] = p.speed
    return theory.binary_collision_chain(
        np.full(n, CRADLE_MASS), _cradle_positions(p, gap), velocities, CRADLE_RADIUS, p.restitution
    )


@closed_form_cache(maxsize=64)
def _cradle_touching_releases(p: CradleParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The touching row's reference (theory.soft_chain_releases): its final velocities
    (m/s), the force jumps at the overlaps' ends and the slopes at the force's kinks (N,
    N/s)."""
    k, b = stiffness_damping(p)
    n = _cradle_n(p)
    gaps = np.zeros(n - 1)
    gaps[0] = -START_OVERLAP
    velocities = np.zeros(n)
    velocities[0] = p.speed
    return theory.soft_chain_releases(
        np.full(n, CRADLE_MASS),
        gaps,
        velocities,
        k,
        b,
        impedance=IMPEDANCE,
        duration=_cradle_duration(p),
    )


def _cradle_touching_tolerance(p: CradleParams, dt: float) -> float:
    """Relative to v0, on any ball's final speed: each ending of a contact inside a step
    (the reference's own, theory.soft_chain_releases) mis-weighs RK4's stages. A kink (the
    force reaches zero with slope |df/dt|) costs |df/dt| h^2/8 of impulse; a jump (the
    overlap ends while the coupled force f is still positive: undamped, the neighbours'
    push leaks through the impedance's regularization, 1.7 % of the peak at e = 1) costs
    f h (1 + w h)/3 (common.jump_error), first order in h (at e = 1, 1536 steps a
    contact, 9.3e-6 measured against the old kink-only bound of 4.2e-6: it did not fall
    as h^2). Each impulse
    error moves a ball's speed by at most itself over m, so their sum over m v0 bounds
    every ball's; plus RK4 over each of the 2 (n - 1) engagements; the reference ODE is
    solved to 1e-9."""
    k, _ = stiffness_damping(p)
    _, jumps, slopes = _cradle_touching_releases(p)
    impulse = jump_error(float(np.sum(jumps)), math.sqrt(k), dt) + float(np.sum(slopes)) * dt**2 / 8
    engagements = 2 * (_cradle_n(p) - 1)
    return impulse / (CRADLE_MASS * p.speed) + engagements * rk4_contact_error(p, dt) + 1e-9


def _coasting_speed(velocity: np.ndarray) -> float:
    """A ball's speed while it coasts between its first and second impacts: the middle
    of the first run of samples after it has moved where its velocity stops changing (no
    contact force acts; the velocity is constant to the last bit), read from the run."""
    change = np.abs(np.diff(velocity))
    moving = np.abs(velocity[1:]) > 0.1 * np.max(np.abs(velocity))
    coasting = np.flatnonzero((change <= 1e-12 * np.max(change)) & moving)
    if coasting.size == 0:
        raise ValueError("the second ball never coasts between impacts")
    breaks = np.flatnonzero(np.diff(coasting) > 1)
    first = coasting[: breaks[0] + 1] if breaks.size else coasting
    return float(velocity[first[first.size // 2] + 1])


def _cradle_gapped_tolerance(p: CradleParams, dt: float) -> float:
    """Relative to v0: the first collision is on the step grid (RK4 only); each later one
    touches down inside a step, b h (1 + w h)/3 of the approach speed (<= v0,
    common.jump_error), and releases inside a step, (w h)^2 / 8; errors pass down the row
    undiminished (x the count)."""
    k, b = stiffness_damping(p)
    later = _cradle_n(p) - 2
    per = jump_error(b, math.sqrt(k), dt) + k * dt**2 / 8 + rk4_contact_error(p, dt)
    return rk4_contact_error(p, dt) + later * per * (later + 1) / 2 + 1e-12


#: the first exchange's error from RK4 over the first impact (the study's quantity),
#: relative: A zeta (w h)^4 - B (w h)^5, w = sqrt(k). The h^4 term is RK4's amplitude error
#: Re(-z^5/120) per step, z = lambda h, lambda = w i e^{i psi} (sin psi = zeta), over the
#: contact's pi/(w h) steps: pi zeta (w h)^4/24 on the exit speed, e/(1 + e) of it on
#: (1 + e)/2 (A zeta: derived 4.1e-3 at e = 0.8, fitted 3.9e-3). The h^5 term, of the
#: other sign, is the undamped contact's: at e = 1 the errors fall as h^5 with B = pi/360
#: (8.73e-3 at 24 to 192 steps per t_c), so at small damping the two compete (e = 0.9:
#: orders 3.1-3.7 on the default ladder)
STUDY_H5 = math.pi / 360


def _study_h4(p: CradleParams) -> float:
    """A zeta of the first exchange's error model (:data:`STUDY_H5`)."""
    k, b = stiffness_damping(p)
    zeta = b / (2 * math.sqrt(k))
    return p.restitution / (1 + p.restitution) * math.pi * zeta / 24


#: the largest share of the first exchange's error the other term of its error model may
#: hold on any rung: the fitted slope moves by about r/(1 - r) at the rung where the share
#: is r and by half of that over a halving ladder, 0.15 at r = 0.3 (the default ladder at
#: the defaults: r = 0.28 on its coarsest rung, order 3.85), half of ORDER_SLACK
STUDY_SHARE = 0.3


#: how far above its round-off floor the finest rung's error must sit: the floor, a random
#: walk of EPS sqrt(N) over the contact's N steps (1.1e-14 measured at 4000 steps per t_c
#: against 1.4e-14), then moves the slope by at most log(1.1)/log(2) = 0.14 at one end,
#: 0.05 over a ladder of four; at steps_per_contact 2000 the default ladder's finest
#: rung was at the floor and read order 3.40
STUDY_FLOOR_MARGIN = 10.0


#: the ladders the study may take: 2^s x (4, 2, 1, 1/2), then three rungs, the coarsest at
#: most 8 x the default step (the release stays on the step grid: the default's steps per
#: force time are a multiple of 8) and the finest 1/8 of it
STUDY_LADDERS = tuple(
    tuple(2.0**k for k in range(top, top - rungs, -1))
    for rungs in (4, 3)
    for top in (2, 1, 3, 0, -1)
    if top - rungs + 1 >= -3
)


@register
class NewtonsCradle(System):
    name = "newtons_cradle"
    #: every ball the model has (n_balls of them; the plot skips the names it lacks)
    view_plot = Plot("speed", tuple(f"ball{k}" for k in range(1, 10)), "speeds of the balls")
    #: the page offers both rows, in the order initial_states yields them
    view_cases = ("touching row", "gapped row")
    title = "Newton's cradle: touching and gapped rows of balls"
    section = "4.4"
    tags = ("impact", "core", "contact")
    model_file = "impact/cradle.xml"
    Params = CradleParams
    integrator = "RK4"
    named_elements = tuple(f"ball{i}" for i in range(1, MAX_BALLS + 1))
    notes = (
        "Textbook: the impacts pass down the row one pair at a time, each an instantaneous "
        "central impact; with $e = 1$ and equal balls the first stops and the last leaves "
        "with $v_0$, with $e < 1$ each pair passes on $(1 + e)/2$ of the speed and keeps "
        "$(1 - e)/2$ "
        "(the later ball-ball collisions follow from the same law; analytic/impact.py "
        "binary_collision_chain). MuJoCo, gapped row (neighbours 3 cm apart, more than "
        "twice the distance a ball travels during a contact): the contacts never overlap in time, "
        "so the simulation IS the textbook's sequence of binary impacts, to the integrator's "
        "error. MuJoCo, touching row: every ball presses on its neighbours at once, and "
        "the soft contacts form a chain of springs that spreads the pulse: several balls "
        "leave moving and the first one bounces back (5 balls, e = 0.8: the last leaves at "
        "$0.371 v_0$ against the textbook's $0.656 v_0$, the first at $-0.441 v_0$ where the "
        "textbook's drifts slowly forward; 3 balls, e = 1: $0.672 v_0$ and $-0.333 v_0$ against "
        "1 and 0). The reference for it is the same soft-contact law solved by scipy "
        "(soft_chain_velocities: MuJoCo's coupled soft-constraint problem, NNLS form). A "
        "real cradle's steel balls are Hertzian (force $\\propto x^{1.5}$), stiffer as they press, "
        "and come nearer the ideal than linear springs. The strings are left out: in the "
        "milliseconds of the impacts they exert nothing along the row."
    )
    quantities = (
        Quantity(
            "touching_last_speed",
            "1",
            "touching row: last ball's speed / $v_0$",
            "absolute",
            lambda p, dt: _cradle_touching_tolerance(p, dt),
            "each contact's ending inside a step, read from the reference: a kink of slope "
            "$|\\dot f|$ costs $|\\dot f| h^2/8$ of impulse, a jump of $f$ (the overlap ends "
            "while the coupled force pushes: undamped) $f h/2$; their sum over $m v_0$, plus "
            "RK4 over the $2(n-1)$ engagements",
        ),
        Quantity(
            "touching_first_speed",
            "1",
            "touching row: first ball's speed / $v_0$",
            "absolute",
            lambda p, dt: _cradle_touching_tolerance(p, dt),
            "as touching_last_speed",
        ),
        Quantity(
            "touching_textbook_gap",
            "1",
            "touching row: last ball's speed minus the textbook's (binary impacts), over $v_0$",
            "absolute",
            lambda p, dt: _cradle_touching_tolerance(p, dt),
            "as touching_last_speed (the textbook value is exact)",
            presented=lambda p, last: last - float(_cradle_ideal(p, 0.0)[-1]) / p.speed,
        ),
        Quantity(
            "momentum_change",
            "1",
            "touching row: $|\\sum m v - m v_0| / (m v_0)$",
            "absolute",
            lambda p, dt: roundoff_over_run(p, dt),
            f"{BOUND} contact forces are internal and the contact solver runs to "
            "convergence (at MuJoCo's default tolerance it stopped where the forces fade, "
            "6.5e-8 at e = 0.995, $v_0$ = 0.147 m/s): round-off, $4 \\epsilon N$ over the "
            "$N$ steps (measured 0 to 1.6e-15)",
        ),
        Quantity(
            "gapped_last_speed",
            "1",
            "gapped row: last ball's speed / $v_0$",
            "absolute",
            lambda p, dt: _cradle_gapped_tolerance(p, dt),
            "first impact RK4 only; each later one touch-down $b h/2$ and release "
            "$(\\omega h)^2/8$ inside a step, accumulated down the row",
        ),
        Quantity(
            "first_exchange",
            "1",
            "gapped row: second ball's speed / $v_0$ right after the first impact, (1 + e)/2",
            "relative",
            lambda p, dt: rk4_contact_error(p, dt),
            "one impact on the step grid: RK4 over the contact, $5 (\\omega h)^4/120$",
        ),
    )
    #: at small damping RK4's h^4 error term is proportional to zeta and an h^5 term
    #: competes until w h << zeta: at e = 0.9 (zeta = 0.034) the ladder shows 3.1-3.7, at
    #: e = 0.8 (zeta = 0.071) 3.7-3.9, hence the default e = 0.8. The ladder at other
    #: points moves with the error model (:meth:`convergence_at`): at steps_per_contact
    #: 2000 the finest rung of this one sat at round-off (1.1e-14) and read order 3.40,
    #: at e = 1 the order is 5
    convergence = Convergence("first_exchange", factors=(4.0, 2.0, 1.0, 0.5), expected_order=4.0)

    def convergence_at(self, p: CradleParams) -> Convergence:
        """The ladder nearest the default one, (4, 2, 1, 1/2) x h, on which one term of the
        first exchange's error model dominates on every rung (the other's share at most
        :data:`STUDY_SHARE`) and the finest rung's error stays :data:`STUDY_FLOOR_MARGIN`
        above round-off: order 4 where A zeta h^4 dominates (rungs fine enough against
        the h^5 term, coarse enough against the floor), order 5 where the contact is
        (nearly) undamped. Refused where no ladder has either."""
        a4, w0 = _study_h4(p), math.sqrt(stiffness_damping(p)[0]) * self.timestep(p)
        force_time = _cradle_response(p).force_time
        default = self.timestep(p)
        for factors in STUDY_LADDERS:
            coarse, fine = w0 * max(factors), w0 * min(factors)
            floor = EPS * math.sqrt(force_time / (default * min(factors)))
            for order, share, error in (
                (4.0, STUDY_H5 * coarse / a4 if a4 else math.inf, a4 * fine**4),
                (5.0, a4 / (STUDY_H5 * fine), STUDY_H5 * fine**5),
            ):
                if share <= STUDY_SHARE and error >= STUDY_FLOOR_MARGIN * floor:
                    return dataclasses.replace(
                        self.convergence, factors=factors, expected_order=order
                    )
        raise InputError(
            f"restitution = {p.restitution:g}, steps_per_contact = {p.steps_per_contact:g}: "
            "the convergence study cannot show an order here. RK4's error on the first "
            f"exchange is A zeta (w h)^4 (the contact's damping: A zeta = {a4:.3g}) against "
            f"B (w h)^5 (B = pi/360, undamped), and on no ladder within 8x to 1/8 of the step "
            f"does one term dominate on every rung (the other at most {STUDY_SHARE:g} of it) "
            f"with each rung's error {STUDY_FLOOR_MARGIN:g}x above round-off: the order would "
            "read between 4 and 5, or at the floor. Lower restitution (or set it to 1), or "
            "lower steps_per_contact"
        )

    def check(self, p: CradleParams) -> None:
        check_contact(p)
        if p.n_balls != round(p.n_balls):
            raise InputError(f"n_balls = {p.n_balls:g} must be a whole number (3, 4 or 5)")
        reach = p.speed * _cradle_response(p).contact_time
        if p.gap < 2 * reach:
            raise InputError(
                f"gap = {p.gap:g} m: the gapped row's contacts would overlap in time (a ball "
                f"moves {reach:.3g} m during one contact); use gap >= {2 * reach:.3g} m"
            )
        check_depth(_cradle_response(p).max_penetration, CRADLE_RADIUS, "balls")

    def edit(self, spec: mujoco.MjSpec, p: CradleParams) -> None:
        n = _cradle_n(p)
        for i in range(n + 1, MAX_BALLS + 1):
            spec.delete(spec.body(f"ball{i}"))
        set_contact(spec, p, tuple(f"ball{i}" for i in range(1, n + 1)))
        spec.option.tolerance = SOLVER_TOLERANCE

    def timestep(self, p: CradleParams) -> float:
        return aligned_timestep(p, _cradle_response(p).force_time)

    def step_grid(self, p: CradleParams) -> tuple[float, int]:
        # an --accuracy step keeps the reference impact's release on a step boundary, in
        # a multiple of 8 steps, as the default's does (aligned_timestep)
        return _cradle_response(p).force_time, 8

    def duration(self, p: CradleParams) -> float:
        return _cradle_duration(p)

    def initial_states(self, data: mujoco.MjData, p: CradleParams) -> Iterator[None]:
        for gap in (0.0, p.gap):
            for i, x in enumerate(_cradle_positions(p, gap)):
                data.joint(f"ball{i + 1}").qpos[0] = x
            data.joint("ball1").qvel[0] = p.speed
            yield

    def measure(self, trajectories: list[Trajectory], p: CradleParams) -> dict[str, float]:
        n = _cradle_n(p)
        touching, gapped = trajectories

        def velocities(traj: Trajectory) -> np.ndarray:
            return np.stack([traj.named.qvel[f"ball{i}"][:, 0] for i in range(1, n + 1)])

        vt, vg = velocities(touching) / p.speed, velocities(gapped) / p.speed
        return {
            "touching_last_speed": float(vt[-1, -1]),
            "touching_first_speed": float(vt[0, -1]),
            # presented as the gap to the textbook's binary chain by the quantity
            "touching_textbook_gap": float(vt[-1, -1]),
            "momentum_change": float(abs(vt[:, -1].sum() - 1)),
            "gapped_last_speed": float(vg[-1, -1]),
            "first_exchange": _coasting_speed(vg[1]),
        }

    def predict(self, p: CradleParams) -> dict[str, float]:
        soft = _cradle_touching_reference(p) / p.speed
        ideal = _cradle_ideal(p, p.gap) / p.speed
        textbook = _cradle_ideal(p, 0.0) / p.speed
        return {
            "touching_last_speed": float(soft[-1]),
            "touching_first_speed": float(soft[0]),
            "touching_textbook_gap": float(soft[-1] - textbook[-1]),
            "momentum_change": 0.0,
            "gapped_last_speed": float(ideal[-1]),
            # the contact's own e: the asked one plus what the START_OVERLAP (1e-12 m) the
            # first impact starts with adds, about w overlap / v0 (as in oblique_impact):
            # at v0 = 0.169 m/s, t_c = 3.9 ms, 839 steps a contact the asked e's (1 + e)/2
            # was 6.5e-10 off the run against a tolerance of 1.1e-10
            "first_exchange": _first_exchange(p),
        }

    def predict_study(self, p: CradleParams, measured: Mapping[str, float]) -> float:
        """The study's first exchange alone: a rung (its own step) does not integrate the
        touching row's soft chain (0.36 s of CPU), which only the run's other quantities
        need."""
        return _first_exchange(p)
