"""What the impact labs share: the helpers, parameter bases and tolerances that more
than one of the family's systems (or its tests) use."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from analytic import impact as theory
from labs.engine.errors import InputError
from labs.engine.system import param
from labs.engine.tolerance import FLOOR, SAFETY, rk4_phase_error

if TYPE_CHECKING:
    import mujoco

#: the contact's impedance d, constant (solimp = "d d width midpoint power")
IMPEDANCE = 0.99


SOLIMP = (IMPEDANCE, IMPEDANCE, 0.001, 0.5, 2.0)


#: each case's first contact starts this far inside (m): touch-down on the step grid
START_OVERLAP = 1e-12


#: MuJoCo's default Newton solver tolerance (option tolerance), which a model keeps unless
#: its lab sets SOLVER_TOLERANCE
MUJOCO_SOLVER_TOLERANCE = 1e-8


#: the Newton solver's tolerance of a contact lab whose contacts it must run to
#: convergence (newtons_cradle, two_spheres; struck_rod where the default's stop would
#: show). The solver stops on an absolute measure, its scaled cost improvement (or
#: gradient) under the tolerance, scale = 1/(meaninertia nv), so the generalized force it may leave
#: unbalanced is of a fixed size, tol meaninertia nv (and the acceleration
#: sqrt(tol meaninertia nv / m)), whatever the contact's force: 3.5e-4 m/s^2 at 1e-8 on
#: the cradle (meaninertia 0.05, nv 24, m 0.1 kg). A stopped iterate is not of the form
#: J^T f: the bodies' accelerations and the contact force disagree by that residual.
#: Cradle, at a contact's end where the force fades: the row's momentum moves, by about
#: n h da / v0 over the n steps it stops short. Measured on the touching row at e = 0.995,
#: t_c 17.8 ms, v0 0.147 m/s, 1331 steps a contact: sum qacc = 2.3e-4 m/s^2 over the 6
#: steps where the last two contacts end, momentum 6.5e-8 of m v0 against round-off's
#: 4 eps N = 1.8e-10. At 1e-16 it may leave 3.5e-8 m/s^2 (1e-8 of the slowest in-range
#: contact's acceleration scale v0 pi / t_c >= 3.1 m/s^2; 1.9e-11 of m v0 over those 6
#: steps): momentum 1.7e-15 there (from 1e-10 down; the contact's cost is quadratic on
#: its active set, so one more Newton step lands on it), Newton iterations a step 0.431
#: -> 0.435 there, 0.107 unchanged at the defaults. Not 0: the solver then never stops
#: on an improvement that is round-off (100 iterations at 117 of the defaults' 5164 steps).
#: Two spheres of 0.01 and 100 kg (meaninertia set by the heavy one, the light one's
#: acceleration left the larger) at 960 steps per t_c read the restitution 5.9e-10 off
#: against its 1.5e-10 (1200 steps: 3.0e-10; 1.3e-8 at 96, RK4's, passed), velocity1_final
#: 1.03e-9 m/s against 2.6e-10: at 1e-16, 1.34e-12 and 2.35e-12, RK4's h^4 again
SOLVER_TOLERANCE = 1e-16


#: the share of a step by which RK4's stages can mis-weigh a jump of the contact force
#: (module docstring): a force F switched on (or off) at theta h inside a step gets
#: RK4's impulse F h (1/6 + 4/6 [theta < 1/2]) for the exact F h (1 - theta) (on), the
#: complement (off): off by theta - 1/6 or theta - 5/6, within +-1/3. MuJoCo's stages
#: carry a further w h of it in the position (:func:`jump_error`): with that and the
#: force's ramp (w h)^2/24 every one of 128 touch-downs measured (30 to 96 steps per t_c,
#: e 0.05 to 0.95) was within 0.91 of the bound; 1/3 alone, 1.07 (|w| up to 0.358)
JUMP_FRACTION = 1 / 3


#: the largest quadrature error of RK4's stages on a force whose slope ends inside a step
#: (a ramp reaching zero at theta h: theta/6 - theta^2/2, or 5 theta/6 - 1/3 - theta^2/2
#: after the mid stages), over |df/dt| h^2: 1/24, at theta = 1/2
KINK_FRACTION = 1 / 24


def jump_error(jump: float, omega: float, dt: float) -> float:
    """Bound on the impulse error (per unit mass, m/s) of a force jump ``jump`` (m/s^2)
    inside a step: JUMP_FRACTION x jump x h from RK4's weights, times (1 + w h), the
    share the step's position error adds (the stages' positions move by F h^2/3, a
    force k x of it: w h of the jump's impulse at the contact's rate w)."""
    return JUMP_FRACTION * jump * dt * (1 + omega * dt)


#: the fewest steps per contact half period t_c = pi/sqrt(k) the labs accept (FIDELITY.md:
#: at 3 steps a bounce gave 0.891 for 0.857; too stiff a contact injected energy)
MIN_STEPS_PER_CONTACT = 30


@dataclass(frozen=True)
class ContactParams:
    restitution: float = param(
        0.7,
        unit="1",
        min=0.05,
        max=1.0,
        description="coefficient of restitution e asked of the contact "
        "(solref is computed from it)",
    )
    contact_time: float = param(
        0.01,
        unit="s",
        min=1e-3,
        max=0.05,
        description=(
            "undamped half period $t_c = \\pi/\\sqrt{k}$ of the contact spring (k per unit mass)"
        ),
    )
    steps_per_contact: float = param(
        96.0,
        unit="1",
        min=1.0,
        max=2000.0,
        description="timesteps per t_c (at least 30: a shorter contact is not resolved)",
    )


def check_contact(p: ContactParams) -> None:
    """Refuse a contact the timestep cannot resolve: pi/sqrt(k) >= 30 dt."""
    if p.steps_per_contact < MIN_STEPS_PER_CONTACT:
        raise InputError(
            f"steps_per_contact = {p.steps_per_contact:g}: a contact of $t_c = \\pi/\\sqrt{{k}}$ = "
            f"{p.contact_time:g} s needs at least {MIN_STEPS_PER_CONTACT} timesteps "
            f"(dt <= {p.contact_time / MIN_STEPS_PER_CONTACT:.3g} s); fewer and the contact "
            "is unresolved: restitution errs by percents and a stiff contact gains energy"
        )


def check_depth(depth: float, limit: float, what: str) -> None:
    """Refuse an impact whose overlap reaches ``limit``: the contact's distance is linear in
    the motion only while the bodies' centres have not crossed, and an impact that deep is
    no model of a brief collision; stiffen the contact (shorter contact_time) or slow it."""
    if depth > limit:
        raise InputError(
            f"contact_time / speed: the {what} would overlap by {1000 * depth:.3g} mm, more "
            f"than {1000 * limit:.3g} mm (half the radii it may use); lower contact_time "
            "(a stiffer contact) or the impact speed"
        )


def solref(p: ContactParams) -> tuple[float, float]:
    """MuJoCo's direct solref (-k, -b) for the asked restitution and contact time."""
    return theory.solref_for_restitution(p.restitution, p.contact_time)


def stiffness_damping(p: ContactParams) -> tuple[float, float]:
    """(k [1/s^2], b [1/s]) of the contact."""
    minus_k, minus_b = solref(p)
    return -minus_k, -minus_b


def set_contact(spec: mujoco.MjSpec, p: ContactParams, geoms: tuple[str, ...]) -> None:
    """solref and solimp on every geom named (BOTH geoms of a contact: MuJoCo mixes them)."""
    ref = list(solref(p))
    for name in geoms:
        geom = spec.geom(name)
        geom.solref = ref
        geom.solimp = list(SOLIMP)


def aligned_timestep(p: ContactParams, force_time: float) -> float:
    """h = force_time / M, M the multiple of 8 nearest steps_per_contact x force_time / t_c:
    about steps_per_contact steps per t_c, with the release of the reference impact on a
    step boundary for every factor (4, 2, 1, 1/2) of the convergence ladder."""
    steps = max(8, 8 * round(p.steps_per_contact * force_time / p.contact_time / 8))
    return force_time / steps


def rk4_contact_error(p: ContactParams, dt: float) -> float:
    """SAFETY x (w h)^4 / 120: RK4's error over one contact, relative to the impact speed
    (the scale of the contact's velocities; over an exit speed e v divide by e)."""
    k, _ = stiffness_damping(p)
    return SAFETY * rk4_phase_error(math.sqrt(k), dt) + FLOOR


def kink_error(p: ContactParams, dt: float, speed: float, load: float = 0.0) -> float:
    """Bound on the relative error of the separating speed when the force's end falls
    inside a step: |df/dt| h^2 / 8 over the separating speed (module docstring). When the
    overlap ends while the contact still pushes (a light damper under a load), the force
    jumps instead and the bound is the touch-down's, :func:`jump_error` (f h/3 (1 + w h)),
    on or off the grid (RK4's last stage may fall on either side), plus the kink of the
    force's slope that ends with it, KINK_FRACTION |df/dt| h^2, df/dt = -b x'' - k x' at
    the release (x'' = f - g per unit mass)."""
    k, b = stiffness_damping(p)
    response = theory.contact_response(speed, k, b, impedance=IMPEDANCE, load=load)
    if response.force_at_release > 0:
        jump = response.force_at_release
        slope = -b * (jump - load) - k * response.release_speed
        impulse = jump_error(jump, math.sqrt(k), dt) + KINK_FRACTION * abs(slope) * dt**2
        return impulse / response.exit_speed
    return abs(response.force_rate_at_release) * dt**2 / 8 / response.exit_speed


def _release_on_grid(response: theory.ContactResponse, dt: float) -> bool:
    """The force's end falls on a step boundary (and is a kink, not a jump)."""
    return response.force_at_release == 0 and _aligned(response.force_time, dt)


def _aligned(force_time: float, dt: float) -> bool:
    steps = force_time / dt
    return abs(steps - round(steps)) < 1e-6 * steps
