"""A lumped elastic bar striking a rigid wall end-on: contact time and rebound.

Housner & Hudson 8.3. The continuous bar striking a rigid wall at speed v stays in contact
for 2L/c and leaves at v. Here the bar is lumped into N segments (N + 1 nodes on slide
joints, the end nodes with half a segment's mass, springs E A N/L between neighbours)
and the wall is a one-sided linear spring k_w on the leading node, k_w max(0, -u_0): a
fixed tendon of length u_0 whose spring has a dead band, spring length [0, mjMAXVAL], so
MuJoCo's own passive force evaluates it at every RK4 stage (as ``mjcb_passive`` did, the
same force, the same trajectories; the Python callback cost 67 us a step at the defaults,
CPU time, against 52 us without it, most of it the 51 bodies' kinematics). MuJoCo's own
contact is a constraint whose force solves for the node's acceleration (f = d m (a_ref -
a_0): it cancels a fraction d of the bar's own push on the node), so it is not a spring on
the node with a closed form; the one-sided spring is.

The bar starts touching the wall (u = 0) with every node at -v, so the contact begins on
the step grid (t = 0). In contact the bar is a linear system whose exact solution by
modes gives the contact's end (the leading node's penetration back to zero) and the
centre of mass's speed then (``analytic.bar_waves.lumped_impact``): the graded
prediction. Against the continuum's 2L/c and v the lumped bar shows two gaps, each
computed from that solution and shown (informational):

* the wall's stiffness: the wall spring gives the bar's impedance Z = E A/c a
  compliance time Z/k_w = L/(kappa N c) (kappa = k_w/k), which delays the start of the
  compression wave, and the contact's end with it;
* the lumps: the compression front is a step that the lumped bar disperses (its
  shortest waves lag, Airy-like ripples behind the front), so the relief returns
  smeared over a time that shrinks with N, and some of the energy stays behind as
  vibration: the bar leaves slower than it came (e < 1).

A stiff wall does not approach the rigid one on a lumped bar: at kappa above about 3 the
leading node (mass m/2) bounces off the wall spring before the bar behind it has been
stopped, and chatters (measured with the exact solution: at kappa = 5 the first
separation comes after 1 % of 2L/c; at kappa = 1.42 and N = 50, 105 or 400 the bar, once
off, strikes the wall again within the run, and at 1.5 for N = 64, 105, 150). The lab
keeps kappa in [0.25, 1.25]. Inside it the bar can still strike again within the run:
at N = 175, kappa = 1.25 the leading node leaves at 0.996 of the contact, for 1.4e-4 of
it, and the bar behind pushes it back in (MuJoCo's run strikes again, 1.2e-7 m deep, at
h and h/2; the exact solution's search had stepped over that excursion, 0.8 of one
sample); at N = 70, kappa 1.15 and N = 265, kappa 1.2 the free bar's leading node comes
back 4e-3 and 6e-4 of the contact after it left. Such a point is refused with its reason
(``check``: the free bar from the exact contact's state at its end,
``analytic.bar_waves.lumped_impact_return``, back at the wall within the run: what
``measure`` would find); at N = 100, kappa = 1.1, flagged by the linear contact solution
(whose wall spring pulls in tension), neither it nor MuJoCo's run strikes again. Over
N = 25..400 by 15 at nine kappa from 0.25 to 1.25, 14 of the 234 are refused, all at
kappa >= 1.1.

Tolerances. In contact the bar is linear, and RK4 on a linear system is exact in each
mode but for a phase error (w h)^4/120 and a decay (w h)^6/144 a step: the modal
solution so advanced (``analytic.bar_waves.lumped_impact_end`` with ``rk4_step``) is
RK4's solution on the step grid, to round-off. The contact ends where the wall's force
k_w (-u_0) reaches zero with a non-zero slope: a kink in the force's derivative that RK4
steps across and the cubic Hermite crossing interpolates across, an O(h^3) term beside
the modes' O(h^4) (``crossing_kink``); its sign and size change with where in its step
the end falls, so it has no clean order in h. The default step (``STEP_RATE``) keeps the
kink's share small. The contact time's tolerance is the two together
(``contact_time_tolerance``). The exit speed is the momentum over the mass, and only the
wall moves the momentum: its error is the same modal solution's plus RK4's quadrature of
the wall's impulse on the step across the kink, k_w |u_0'| h^2 g(theta) with the end at
theta h in its step (``exit_speed_tolerance``).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import bar_waves as theory
from analytic import closed_form_cache
from labs.engine import measure
from labs.engine.errors import InputError, MeasurementFailed
from labs.engine.overlays import Plot, Trail
from labs.engine.system import COARSE_LADDER, Convergence, Quantity, System, param, register
from labs.engine.tolerance import FLOOR, SAFETY

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory

#: the bar's cross-section (m^2); it cancels from every result (models/waves/README.md)
AREA = 1e-4
#: the run: the continuum's contact time 2L/c, times this (the lumped contact lasts up to
#: 9 % longer over the ranges, and the speed is read after it)
RUN_CONTACTS = 1.3
#: the fixed tendon that is the wall's one-sided spring
WALL_SPRING = "wall_spring"


@dataclass(frozen=True)
class BarImpactParams:
    length: float = param(1.0, unit="m", min=0.1, max=10.0, description="bar length L")
    youngs_modulus: float = param(
        2.0e11, unit="Pa", min=1e6, max=5e11, description="Young's modulus E (steel: 2e11)"
    )
    density: float = param(
        7800.0, unit="kg/m^3", min=500.0, max=25000.0, description="density $\\rho$ (steel: 7800)"
    )
    lumps: float = param(
        50,
        unit="1",
        min=25,
        max=400,
        description="segments N the bar is lumped into (N + 1 nodes)",
        integer=True,
    )
    wall_stiffness: float = param(
        1.0,
        unit="1",
        min=0.25,
        max=1.25,
        description="the wall's spring over a segment's, kappa = k_w/k (E A N/L)",
    )
    impact_speed: float = param(
        1.0,
        unit="m/s",
        min=1e-3,
        max=10.0,
        description="the bar's speed toward the wall (a linear bar: the picture's scale)",
        state=True,
    )


def _segment(p: BarImpactParams) -> tuple[float, float, int]:
    """(k, m, N): a segment's stiffness (N/m) and mass (kg), the segments."""
    n = int(p.lumps)
    return (
        theory.lump_stiffness(p.youngs_modulus, AREA, p.length, n),
        theory.lump_mass(p.density, AREA, p.length, n),
        n,
    )


def fastest_rate(p: BarImpactParams) -> float:
    """A bound on the bar's fastest frequency (rad/s), Gershgorin's on M^-1 K: interior
    rows 4 k/m, the leading node's (2k + k_w)/(m/2) = (4 + 2 kappa) k/m."""
    k, m, _ = _segment(p)
    return math.sqrt((4.0 + 2.0 * p.wall_stiffness) * k / m)


@closed_form_cache(maxsize=64)
def _exact(p: BarImpactParams) -> tuple[float, float, float, float]:
    """(contact time (s), exit speed (m/s), the leading node's u_0' (m/s) and u_0''
    (m/s^2) at the contact's end) of the lumped bar's exact modal solution
    (``analytic.bar_waves.lumped_impact_end``); cached per parameter point: the
    prediction and the four tolerances ask for it at every run and rung."""
    k, m, n = _segment(p)
    return theory.lumped_impact_end(k, m, n, p.wall_stiffness * k, p.impact_speed)


@closed_form_cache(maxsize=64)
def _rk4(p: BarImpactParams, dt: float) -> tuple[float, float, float, float]:
    """:func:`_exact` for the modal solution RK4 computes at step ``dt`` on the bar in
    contact, each mode's phase and amplitude advanced by R(i w dt) a step (cached per
    point and step: two tolerances ask for it)."""
    k, m, n = _segment(p)
    return theory.lumped_impact_end(k, m, n, p.wall_stiffness * k, p.impact_speed, rk4_step=dt)


@closed_form_cache(maxsize=64)
def _chatter(p: BarImpactParams, length: float) -> float | None:
    """When (s, from the strike) the leading node of the free bar is back at the wall, if
    within a run of ``length`` s (``analytic.bar_waves.lumped_impact_return``: what
    ``measure`` would find as a second strike), else None. The search ends where the
    free bar's drift has carried it out of its vibration's reach (``latest_return``): at
    most 0.056 of 2L/c after the end (N = 25, kappa = 0.25) over N = 25..400 by 15 and
    nine kappa from 0.25 to 1.25, where the default run has 0.167 of it left at least,
    so a longer ``--duration`` finds no strike the default run does not."""
    k, m, n = _segment(p)
    end = _exact(p)[0]
    back = theory.lumped_impact_return(
        k, m, n, p.wall_stiffness * k, p.impact_speed, length - end, end=end
    )
    return None if back is None else end + back


def _rounded_down(value: float, digits: int = 6) -> str:
    """``value`` (> 0) to ``digits`` significant digits, rounded down: a limit the user may
    type back."""
    shown = float(f"{value:.{digits}g}")
    if shown > value:
        shown -= 10.0 ** (math.floor(math.log10(value)) - digits + 1)
    return f"{shown:.{digits}g}"


def _prediction(p: BarImpactParams) -> tuple[float, float]:
    """(contact time (s), exit speed (m/s)) of the exact modal solution."""
    contact, speed, _, _ = _exact(p)
    return contact, speed


#: the step over 1/(the fastest rate): RK4's error on the striking end's ringing and on
#: the contact's end, where the wall force's slope jumps (an O(h^3) term of the step and
#: of the Hermite crossing across it), reaches its order-4 range only below w h = 0.25
#: (measured orders of the contact time 2.5, 3.7, 3.9 from w h = 0.5 to 0.06)
STEP_RATE = 0.125


def crossing_kink(theta: float) -> float:
    """The contact's end read by a cubic Hermite crossing on RK4's steps: its error from
    the kink in the wall's force alone, over -(k_w/m_0) h^3 (1), the end at theta h in
    its step (0 <= theta < 1).

    The force on the leading node (mass m_0 = m/2) is k_w max(0, -u_0): near the end
    -u_0 = u_0' (t_e - t), so u_0''' jumps by J = k_w u_0'/m_0 there, and u_0 is a smooth
    function plus (J/6) max(0, t - t_e)^3. On the step across the end (s = t - t_n, the
    kinked part of the acceleration J max(0, theta h - s), RK4's stages at s = 0, h/2,
    h/2, h) RK4 misses J h^2 g(theta) of the velocity (:func:`kink_quadrature`) and
    J h^3 X(theta) of the position, X = (theta + 2 max(0, theta - 1/2))/6 - theta^2/2 +
    theta^3/6 (its update h^2 (a_1 + a_2 + a_3)/6 against the exact
    J h^3 (theta^2/2 - theta^3/6)). The Hermite cubic through the step's two ends
    (weights h01 = 3 theta^2 - 2 theta^3 on the end value, h h11 = h (theta^3 - theta^2)
    on its slope) misses the kinked cubic by -J h^3 theta^3 (1 - theta)^3/3 at t_e and
    carries the step's errors; the root moves by minus the sum over u_0', so the contact
    time is off by -(k_w/m_0) h^3 C(theta), C = -theta^3 (1 - theta)^3/3 + X h01 +
    g h11: 0 at theta = 0 (the end on the grid)."""
    g = kink_quadrature(theta)
    position = (theta + 2 * max(0.0, theta - 0.5)) / 6 - theta**2 / 2 + theta**3 / 6
    h01 = 3 * theta**2 - 2 * theta**3
    h11 = theta**3 - theta**2
    return -(theta**3) * (1 - theta) ** 3 / 3 + position * h01 + g * h11


def contact_time_tolerance(p: BarImpactParams, dt: float) -> float:
    """Relative: SAFETY x (RK4's error on the bar in contact, as it moves the contact's
    end, + the crossing's error from the kink at the end), plus the floor.

    In contact the bar is linear, and RK4 runs each mode at arg R(i w_j h)/h and decays
    it at -ln|R|/h (:func:`_rk4`: a phase error (w h)^4/120 and a decay (w h)^6/144 a
    step, the decay's share of order h^5 over the run): that modal solution's contact
    time less the exact one. The step across the end adds (k_w/m_0) h^3 |C(theta)|
    (:func:`crossing_kink`), theta where in its step the exact end falls (the contact
    starts at t = 0, on the grid). Their signed sum matched the error to 1.2 % at six
    steps from h to 0.3 h at 25 lumps, kappa 1.25 (at the default step 2.06e-7: the
    modes 1.49e-7, the kink 5.7e-8); the phase alone (the decay left out) made 0.03-0.4
    of it there."""
    k, m, _ = _segment(p)
    exact = _exact(p)[0]
    smooth = abs(_rk4(p, dt)[0] / exact - 1)
    theta = math.fmod(exact / dt, 1.0)  # the contact starts at t = 0, a step
    kink = p.wall_stiffness * k / (m / 2) * dt**3 * abs(crossing_kink(theta)) / exact
    return SAFETY * (smooth + kink) + FLOOR


_CONTACT_REASON = (
    "RK4 on the bar in contact (linear there): the modal solution with each mode's phase "
    "and amplitude advanced by $R(i\\omega_j h)$ a step (phase error "
    "$(\\omega h)^4/120$, decay $(\\omega h)^6/144$), its contact time less the exact "
    "one, plus the crossing's error from the kink in the wall's force at the end, "
    "$(k_w/m_0) h^3 |C(\\vartheta)|$ (RK4's step and the Hermite cubic across it, the "
    "end at $\\vartheta h$ in its step), over the contact time; x5, plus the floor"
)


def kink_quadrature(theta: float) -> float:
    """RK4's weights (1, 2, 2, 1)/6 at 0, h/2, h/2, h on one step integrating
    f = max(0, t_e - t), a unit slope ending at theta h inside the step, minus the exact
    (theta h)^2/2, over h^2 (1): theta/6 - theta^2/2 for theta < 1/2 (the end before the
    mid stages), (5 theta - 2)/6 - theta^2/2 after; between -1/24 (theta = 1/2) and
    +1/72, zero at theta = 0, 1/3 and 1."""
    if theta < 0.5:
        return theta / 6 - theta**2 / 2
    return (5 * theta - 2) / 6 - theta**2 / 2


def _phase_share(p: BarImpactParams, dt: float) -> float:
    """The exit speed's relative change (1) in the modal solution RK4 computes on the bar
    in contact (:func:`_rk4`: each mode's phase and amplitude advanced by R(i w_j h) a
    step, the bar linear there): RK4's error on the smooth part of the contact."""
    return abs(_rk4(p, dt)[1] / _exact(p)[1] - 1)


def exit_speed_tolerance(p: BarImpactParams, dt: float) -> float:
    """Relative: SAFETY x (RK4's error on the bar's modes, as it moves the exit speed,
    + the impulse RK4 misses on the step across the contact's end), plus the floor.

    The bar's springs are internal (equal and opposite at every stage), so the momentum,
    and the exit speed with it, changes only by the wall's force f = k_w max(0, -u_0).
    In contact the bar is linear and RK4 runs each mode at w_j (1 - (w_j h)^4/120) and
    decays it by (w_j h)^6/144 a step: the exit speed of the modal solution so advanced
    (:func:`_phase_share`; the decay moved its margins by up to 20 %, both ways). On the
    step across the end f has a kink, f = k_w u_0' (t_e - t) before it, and RK4's weights
    (1, 2, 2, 1)/6 miss k_w |u_0'| h^2 g(theta) (:func:`kink_quadrature`), theta where in
    the step the exact end falls (the contact starts at t = 0, on the grid); the mid
    stages' positions are predicted from the first stage's velocity, (h/2)^2 u_0''/2 off:
    at most k_w |u_0''| h^3/24 more. u_0', u_0'' at the end are the exact modal
    solution's. Each part was measured where it dominates: the kink's +2.99e-7 and
    -1.69e-7 against the error's +2.97e-7 and -1.70e-7 at 25 lumps, kappa 0.25 (h, h/2);
    the phase's 3.3e-7 and 2.0e-8 against 3.1e-7 and 2.0e-8 at 400 lumps. Their sum
    covers the error at 0.45 to 1.0 of it at six points (h, h/2), except where the two
    cancel at one step (0.05 at 86 lumps, 0.72 there at h/2). The kink's part changes
    sign with theta, so the error has no order in h. Signed, the two parts' sum matched the
    error to 1-3 % at seven points (h, h/2; 50 % at 400 lumps, kappa 1.25, the parts
    8e-8 each and opposite), so where they cancel the margin reaches 50-260 (three of 12
    seeded points); a signed sum would need a bound on what is left, not yet found."""
    k, m, n = _segment(p)
    _, _, velocity, acceleration = _exact(p)
    wall = p.wall_stiffness * k
    theta = math.fmod(_prediction(p)[0] / dt, 1.0)  # the contact starts at t = 0, a step
    kink = wall * (abs(velocity * kink_quadrature(theta)) * dt**2 + abs(acceleration) * dt**3 / 24)
    return SAFETY * (kink / (m * n * p.impact_speed) + _phase_share(p, dt)) + FLOOR


_SPEED_REASON = (
    "only the wall moves the momentum (the springs are internal): RK4's phase error on the "
    "bar's modes in contact, $\\omega_j (\\omega_j h)^4/120$ and their decay "
    "$(\\omega_j h)^6/144$ a step, as they move the exact modal "
    "solution's exit speed, plus the impulse RK4's quadrature misses on the step across the "
    "contact's end, where the force $k_w \\max(0, -u_0)$ has a kink: "
    "$k_w (|u_0' g(\\vartheta)| h^2 + |u_0''| h^3/24)$, $g = \\vartheta/6 - \\vartheta^2/2$ "
    "($\\vartheta < 1/2$, else $(5\\vartheta - 2)/6 - \\vartheta^2/2$) with the end at "
    "$\\vartheta h$ in its step, over $M v$; x5, plus the floor"
)


def _continuum_gap(name: str):  # noqa: ANN202 - a tolerance function for Quantity
    def tolerance(p: BarImpactParams, dt: float) -> float:
        contact, speed = _prediction(p)
        c = theory.wave_speed(p.youngs_modulus, p.density)
        if name == "contact_time_continuum":
            gap = abs(contact / theory.continuum_contact_time(p.length, c) - 1)
            return gap + contact_time_tolerance(p, dt)
        return abs(speed / p.impact_speed - 1) + exit_speed_tolerance(p, dt)

    return tolerance


_GAP_REASON = (
    "the lumped bar's own gap to the continuum, from its exact modal solution (the wall's "
    "compliance time $Z/k_w$ and the lumps' dispersed front), plus the graded "
    "quantity's tolerance (RK4's share)"
)


@register
class BarImpact(System):
    name = "bar_impact"
    title = "A lumped elastic bar striking a wall: contact time 2L/c"
    section = "8.3"
    tags = ("continuum", "waves", "impact", "lumped model")
    model_file = "waves/bar_impact.xml"
    Params = BarImpactParams
    named_elements = ("wall", "node_0", "u_0", "lead", "tail", WALL_SPRING)
    notes = (
        "A free steel bar (c = 5064 m/s), lumped into N segments (N + 1 nodes, the ends "
        "with half a segment's mass), strikes a wall end-on at 1 m/s. The wall is a "
        "one-sided linear spring kappa k on the leading node, a tendon spring with a dead "
        "band at $u_0$ > 0 (MuJoCo's contact is a constraint, not a spring with a closed "
        "form). Graded: the "
        "contact time and the speed after it, against the lumped bar's exact solution by "
        "modes. Shown: their gaps to the continuous bar's 2L/c and v. The wall's "
        "compliance (time Z/k_w = L/(kappa N c), Z = E A/c) delays the compression wave "
        "and lengthens the contact; the lumps disperse the compression front (its short "
        "waves lag), so the relief returns smeared and some energy stays behind as "
        "vibration (restitution below 1). At the defaults the contact lasts 2.3 % longer "
        "than 2L/c and the bar leaves at 0.991 v. A stiffer wall does not reach the rigid "
        "limit on a lumped bar: above kappa of about 2 the light leading node bounces off "
        "the wall spring before the bar behind it stops, and chatters (from kappa 1.4 the "
        "bar may strike again after leaving); kappa is kept in [0.25, 1.25], and a point "
        "where the bar strikes again within the run (some at kappa >= 1.1) is refused."
    )
    quantities = (
        Quantity(
            "contact_time",
            "s",
            "contact time of the lumped bar on the wall spring (its exact modal solution)",
            "relative",
            contact_time_tolerance,
            _CONTACT_REASON,
        ),
        Quantity(
            "exit_speed",
            "m/s",
            "the bar's centre-of-mass speed after the contact (its exact modal solution)",
            "relative",
            exit_speed_tolerance,
            _SPEED_REASON,
        ),
        Quantity(
            "contact_time_continuum",
            "s",
            "the lumped bar's contact time against the continuous bar's 2L/c",
            "relative",
            _continuum_gap("contact_time_continuum"),
            _GAP_REASON,
            graded=False,
        ),
        Quantity(
            "restitution",
            "1",
            "speed after over speed before, against the continuous bar's 1",
            "relative",
            _continuum_gap("restitution"),
            _GAP_REASON,
            graded=False,
            presented=lambda p, speed: speed / p.impact_speed,
        ),
    )
    #: from the default step down: at twice it the kink's O(h^3) terms still show (order 1.9)
    convergence = Convergence("contact_time", factors=COARSE_LADDER[1:], expected_order=4.0)
    overlays = (
        Trail("lead", name="leading_end", role="ball", description="the striking end"),
        Trail("tail", name="free_end", role="bob", description="the far end"),
    )
    view_plot = Plot("time_history", ("wall force",), "the wall's force on the bar")

    def check(self, p: BarImpactParams) -> None:
        self.check_length(p, self.duration(p), None)

    def check_length(self, p: BarImpactParams, duration: float, dt: float | None) -> None:
        """Refuse a run of ``duration`` s in which the free bar strikes the wall again
        (:func:`_chatter`), naming when, and the longest run that stops before it."""
        strike = _chatter(p, duration)
        if strike is None:
            return
        contact = _exact(p)[0]
        c = theory.wave_speed(p.youngs_modulus, p.density)
        own = self.duration(p)
        where = (
            f"wall_stiffness = {p.wall_stiffness:g} at lumps = {int(p.lumps)}: the "
            "leading node leaves the wall at "
            f"{contact / theory.continuum_contact_time(p.length, c):.4f} x 2L/c "
            f"({contact:.6g} s) and the bar behind pushes it back in at {strike:.6g} s, "
            f"{(strike - contact) / contact:.2g} of the contact later"
        )
        if strike <= own:
            raise InputError(
                f"{where}, within the run (it chatters: the contact time is not one "
                "number); lower wall_stiffness or change lumps"
            )
        # a run measures its samples up to its last step, ceil(duration/h) h: the longest
        # that stops a step before the strike
        step = self.timestep(p) if dt is None else dt
        longest = max(own, (math.floor(strike / step) - 1) * step)
        raise InputError(
            f"--duration {duration:g} s: {where}, within that run (it chatters: the "
            f"contact time is not one number); ask --duration {_rounded_down(longest)} s "
            "or shorter, or leave it out"
        )

    def edit(self, spec: mujoco.MjSpec, p: BarImpactParams) -> None:
        import mujoco

        k, m, n = _segment(p)
        dx = p.length / n
        plate = [0.15 * dx, 0.03, 0.03]
        for i in range(n + 1):
            body = spec.worldbody.add_body(name=f"node_{i}", pos=[i * dx, 0.0, 0.0])
            body.add_joint(name=f"u_{i}", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[1.0, 0.0, 0.0])
            body.mass = m / 2 if i in (0, n) else m
            body.inertia = [1e-9, 1e-9, 1e-9]
            body.explicitinertial = True
            body.add_geom(
                name=f"plate_{i}",
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=plate,
                material="body" if i % 2 else "body_secondary",
                contype=0,
                conaffinity=0,
                mass=0,
            )
            if i == 0:
                body.add_site(name="lead", pos=[0.0, 0.0, 0.04])
            if i == n:
                body.add_site(name="tail", pos=[0.0, 0.0, 0.04])
            if i > 0:
                tendon = spec.add_tendon(name=f"spring_{i}", stiffness=[k, 0.0, 0.0])
                tendon.springlength = [0.0, 0.0]
                tendon.wrap_joint(f"u_{i}", 1.0)
                tendon.wrap_joint(f"u_{i - 1}", -1.0)
        # the wall: k_w max(0, -u_0), a spring on the length u_0 that is slack on [0, max]
        wall = spec.add_tendon(name=WALL_SPRING, stiffness=[p.wall_stiffness * k, 0.0, 0.0])
        wall.springlength = [0.0, mujoco.mjMAXVAL]
        wall.wrap_joint("u_0", 1.0)

    def timestep(self, p: BarImpactParams) -> float:
        return STEP_RATE / fastest_rate(p)

    def duration(self, p: BarImpactParams) -> float:
        c = theory.wave_speed(p.youngs_modulus, p.density)
        return RUN_CONTACTS * theory.continuum_contact_time(p.length, c)

    def initial_states(self, data: mujoco.MjData, p: BarImpactParams) -> Iterator[None]:
        data.qvel[:] = -p.impact_speed
        yield

    def measure(self, trajectories: list[Trajectory], p: BarImpactParams) -> dict[str, float]:
        (traj,) = trajectories
        model = traj.model
        lead, lead_speed = traj.qpos[:, 0], traj.qvel[:, 0]
        leaving = measure.crossings(traj.time, lead, lead_speed, level=0.0, direction=1)
        if leaving.size == 0:
            raise ValueError("the bar did not leave the wall")
        end = float(leaving[0])
        after = traj.time > end
        if np.any(lead[after] < 0):
            again = float(traj.time[after][np.argmax(lead[after] < 0)])
            step, default = float(model.opt.timestep), self.timestep(p)
            coarse = (
                f"the run's step {step:.4g} s is {step / default:.3g} x the default "
                f"{default:.4g} s: "
                if step > 1.001 * default
                else ""
            )
            raise MeasurementFailed(
                f"{self.name}: the simulated bar left the wall at {end:.6g} s and struck it "
                f"again at {again:.6g} s, so it has no one contact to measure; {coarse}"
                "near such points (lumps and wall_stiffness set them) the exact bar's end "
                "comes within a hair of the wall again, and a coarse step's error crosses "
                "it: ask a finer --timestep or --accuracy, or move lumps or wall_stiffness"
            )
        masses = np.asarray(model.body_mass[1:], dtype=float)
        momentum = float(masses @ traj.qvel[-1])
        speed = momentum / float(masses.sum())
        return {
            "contact_time": end,
            "exit_speed": speed,
            "contact_time_continuum": end,
            "restitution": speed,  # presented over the striking speed
        }

    def time_history(self, trajectories: list[Trajectory], p: BarImpactParams) -> dict:
        """The wall's force k_w max(0, -u_0) against the continuous bar's on a rigid wall:
        Z v (Z = E A/c, the bar's impedance) while the compression wave runs to the free
        end and back, 0 from 2L/c on."""
        (traj,) = trajectories
        model = traj.model
        wall = float(model.tendon_stiffness[model.tendon(WALL_SPRING).id])
        c = theory.wave_speed(p.youngs_modulus, p.density)
        plateau = p.youngs_modulus * AREA / c * p.impact_speed
        ends = theory.continuum_contact_time(p.length, c)
        return {
            "wall force": {
                "time": traj.time,
                "simulated": wall * np.maximum(0.0, -traj.qpos[:, 0]),
                "predicted": np.where(traj.time < ends, plateau, 0.0),
                "unit": "N",
            }
        }

    def predict(self, p: BarImpactParams) -> dict[str, float]:
        contact, speed = _prediction(p)
        c = theory.wave_speed(p.youngs_modulus, p.density)
        return {
            "contact_time": contact,
            "exit_speed": speed,
            "contact_time_continuum": theory.continuum_contact_time(p.length, c),
            "restitution": 1.0,
        }
