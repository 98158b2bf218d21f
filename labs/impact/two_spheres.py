"""Direct central impact of two spheres (Housner & Hudson 4.4): the declaration of
``two_spheres``; the family's shared helpers are in ``labs.impact.common``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

from analytic import impact as theory
from labs.engine import measure
from labs.engine.errors import InputError
from labs.engine.overlays import Plot, Vector
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import (
    BOUND,
    EPS,
    FLOOR,
    SAFETY,
    rk4_phase_error,
    roundoff_over_run,
)
from labs.impact.common import (
    IMPEDANCE,
    SOLVER_TOLERANCE,
    START_OVERLAP,
    ContactParams,
    _release_on_grid,
    aligned_timestep,
    check_contact,
    check_depth,
    kink_error,
    rk4_contact_error,
    set_contact,
    stiffness_damping,
)

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory


@dataclass(frozen=True)
class SpheresParams(ContactParams):
    mass1: float = param(1.0, unit="kg", min=0.01, max=100.0, description="mass $m_1$ of sphere 1")
    mass2: float = param(3.0, unit="kg", min=0.01, max=100.0, description="mass $m_2$ of sphere 2")
    velocity1: float = param(
        2.0,
        unit="m/s",
        min=-10.0,
        max=10.0,
        description="velocity $v_1$ of sphere 1 along x (it is on the left)",
    )
    velocity2: float = param(
        -0.5, unit="m/s", min=-10.0, max=10.0, description="velocity $v_2$ of sphere 2 along x"
    )


SPHERE_RADIUS = 0.05


def _spheres_response(p: SpheresParams) -> theory.ContactResponse:
    k, b = stiffness_damping(p)
    return theory.contact_response(
        p.velocity1 - p.velocity2, k, b, impedance=IMPEDANCE, start_depth=-START_OVERLAP
    )


def _spheres_tolerance(p: SpheresParams, dt: float) -> float:
    """Relative error of the separating speed: RK4 over the contact, plus the release kink
    when it is not on the step grid (no touch-down error: it starts on the grid)."""
    response = _spheres_response(p)
    tolerance = rk4_contact_error(p, dt) / response.restitution
    if not _release_on_grid(response, dt):
        tolerance += kink_error(p, dt, p.velocity1 - p.velocity2)
    return tolerance


def _velocity_tolerance(p: SpheresParams, dt: float, sphere: int) -> float:
    """Absolute (m/s), on sphere ``sphere``'s final velocity. The contact force is internal,
    so the momentum M V = m1 v1 + m2 v2 is kept (to round-off) and only the separating
    speed s = e (v1 - v2) carries RK4's error: v1' = V - (m2/M) s, v2' = V + (m1/M) s, so
    sphere 1 takes m2/M of the separating speed's error and sphere 2 m1/M
    (:func:`_spheres_tolerance`, relative, times s). Plus each velocity's round-off over
    the contact's N steps, a random walk of EPS sqrt(N) of its size, x SAFETY (its RK4
    share vanishes with its mass fraction: m1/M = 4.9e-4 at a seeded point)."""
    m1, m2 = p.mass1, p.mass2
    share = (m2 if sphere == 1 else m1) / (m1 + m2)
    separating = _spheres_tolerance(p, dt) * p.restitution * abs(p.velocity1 - p.velocity2)
    before = p.velocity1 if sphere == 1 else p.velocity2
    after = theory.central_impact(m1, m2, p.velocity1, p.velocity2, p.restitution)[sphere - 1]
    steps = math.ceil(_spheres_response(p).force_time / dt)
    return share * separating + SAFETY * EPS * math.sqrt(steps) * max(abs(before), abs(after))


#: the convergence study's ladders, nearest the default first: the coarsest rung at most 8x
#: the default step (the release stays on the step grid: the default's steps per force
#: time are a multiple of 8)
STUDY_LADDERS = ((4.0, 2.0, 1.0, 0.5), (8.0, 4.0, 2.0, 1.0), (8.0, 4.0, 2.0))


#: how far above its round-off floor each rung's estimated error must sit
#: (:meth:`TwoSpheres.convergence_at`): 10x, over the estimate's constant, which the error
#: was measured at 0.37 (e = 0.21) to 0.92 (e = 0.71) of
STUDY_FLOOR_MARGIN = 10.0 / 0.37


def _study_error(p: SpheresParams, dt: float) -> float:
    """Estimated RK4 error of velocity2_final (m/s) at step ``dt``: (w h)^4/120 of the
    approach speed over the contact, of which sphere 2 takes m1/(m1 + m2)."""
    k, _ = stiffness_damping(p)
    exchange = (p.velocity1 - p.velocity2) * p.mass1 / (p.mass1 + p.mass2)
    return rk4_phase_error(math.sqrt(k), dt) * exchange


def _study_floor(p: SpheresParams, dt: float) -> float:
    """velocity2_final's round-off over the contact (m/s): a random walk of EPS sqrt(N) of
    its size over the contact's N steps (the cradle's floor)."""
    final = theory.central_impact(p.mass1, p.mass2, p.velocity1, p.velocity2, p.restitution)[1]
    size = max(abs(final), abs(p.velocity2))
    return EPS * size * math.sqrt(_spheres_response(p).force_time / dt)


@register
class TwoSpheres(System):
    name = "two_spheres"
    view_plot = Plot("speed", ("sphere1", "sphere2"), "speeds of the spheres")
    title = "Direct central impact of two spheres"
    section = "4.4"
    tags = ("impact", "core", "contact")
    model_file = "impact/spheres.xml"
    Params = SpheresParams
    integrator = "RK4"
    named_elements = ("sphere1", "sphere2", "sphere1_vel", "sphere2_vel")
    overlays = (
        Vector(
            "velocity1",
            at="sphere1",
            kind="sensor",
            sensor="sphere1_vel",
            scale=0.05,
            unit="m/s",
            role="ball",
            description="sphere 1's velocity; 1 m/s draws 5 cm",
        ),
        Vector(
            "velocity2",
            at="sphere2",
            kind="sensor",
            sensor="sphere2_vel",
            scale=0.05,
            unit="m/s",
            role="body_secondary",
            description="sphere 2's velocity; 1 m/s draws 5 cm",
        ),
    )
    notes = (
        "Textbook: momentum $m_1 v_1 + m_2 v_2$ is kept, the separating speed is $e$ times "
        "the approach speed, and $(1 - e^2) m_1 m_2 (v_1 - v_2)^2 / (2 (m_1 + m_2))$ of "
        "kinetic energy "
        "is lost, all at one instant. MuJoCo: the contact force is internal (equal and "
        "opposite), so momentum is kept to roundoff, and it acts on the relative motion per "
        "unit effective mass, so its restitution is the closed form of the damping ratio "
        "for any masses: with gravity off the soft contact gives the textbook's final "
        "velocities exactly. What differs is time and space: the impact lasts about $t_c$ "
        "(10.07 ms at the defaults, the ideal 0), the spheres overlap by up to "
        "$(v_1 - v_2) / \\sqrt{k}$ (8 mm), and the energy is lost gradually in the dashpot."
    )
    quantities = (
        Quantity(
            "velocity1_final",
            "m/s",
            "sphere 1 after the impact",
            "absolute",
            lambda p, dt: _velocity_tolerance(p, dt, 1),
            "momentum is kept, so sphere 1 takes $m_2/(m_1 + m_2)$ of the separating "
            "speed's error: that share of its relative bound (RK4 over the contact, "
            "release on the step grid) times $e (v_1 - v_2)$; plus $5 \\epsilon \\sqrt{N}"
            " |v_1|$, the velocity's round-off over the contact's $N$ steps",
        ),
        Quantity(
            "velocity2_final",
            "m/s",
            "sphere 2 after the impact",
            "absolute",
            lambda p, dt: _velocity_tolerance(p, dt, 2),
            "as velocity1_final, with sphere 2's share $m_1/(m_1 + m_2)$ of the "
            "separating speed's error",
        ),
        Quantity(
            "restitution",
            "1",
            "separating over approach speed",
            "relative",
            lambda p, dt: _spheres_tolerance(p, dt),
            "RK4 over the contact oscillator, $5 (\\omega h)^4/120$",
        ),
        Quantity(
            "momentum_change",
            "1",
            "$|\\Delta p| / (m_1 |v_1| + m_2 |v_2|)$: the change of the total momentum p",
            "absolute",
            lambda p, dt: roundoff_over_run(p, dt),
            f"{BOUND} internal forces: MuJoCo applies $J^T f$ to both bodies, so momentum "
            "is kept to round-off, $4 \\epsilon N$ over the $N$ steps",
        ),
        Quantity(
            "energy_loss_fraction",
            "1",
            "kinetic energy lost over the initial",
            "absolute",
            lambda p, dt: 2 * p.restitution**2 * _spheres_tolerance(p, dt) + FLOOR,
            "$(1 - e^2) m_1 m_2 (v_1 - v_2)^2 / (2 (m_1 + m_2)) / T_0$ moves by $2 e^2\\, de/e$ at "
            "most (the relative-motion energy is at most $T_0$)",
        ),
        Quantity(
            "contact_duration",
            "s",
            "touching to parting (ideal: 0)",
            "relative",
            lambda p, dt: 2 * _spheres_tolerance(p, dt),
            "parting from the Hermite crossing of the gap, $O(h^4)$; the exit speed's error, x2",
        ),
    )
    convergence = Convergence("velocity2_final", factors=(4.0, 2.0, 1.0, 0.5), expected_order=4.0)

    def convergence_at(self, p: SpheresParams) -> Convergence:
        """The first ladder of :data:`STUDY_LADDERS` on whose finest rung velocity2_final's
        estimated error (:func:`_study_error`) is :data:`STUDY_FLOOR_MARGIN` times its
        round-off (:func:`_study_floor`); refused where none is. A light sphere 1 against
        a heavy sphere 2 changes v2 by m1/(m1 + m2) of the exchange only: at a seeded point
        (m1/(m1 + m2) = 4.9e-4, 732 steps per contact) the default ladder read 2.6e-13,
        2.0e-14, 3.6e-15, 5.7e-14 (order 0.91 of 4), round-off from its second rung."""
        step = self.timestep(p)
        for factors in STUDY_LADDERS:
            finest = step * min(factors)
            if _study_error(p, finest) >= STUDY_FLOOR_MARGIN * _study_floor(p, finest):
                return dataclasses.replace(self.convergence, factors=factors)
        finest = step * min(STUDY_LADDERS[-1])
        raise InputError(
            f"mass1 = {p.mass1:g} kg, mass2 = {p.mass2:g} kg, steps_per_contact = "
            f"{p.steps_per_contact:g}: sphere 2's velocity changes by m1/(m1 + m2) = "
            f"{p.mass1 / (p.mass1 + p.mass2):.3g} of the exchange, so its RK4 error "
            f"({_study_error(p, finest):.3g} m/s at {min(STUDY_LADDERS[-1]):g}x the "
            f"step) stays within {STUDY_FLOOR_MARGIN:.3g}x its round-off "
            f"({_study_floor(p, finest):.3g} m/s) on every ladder up to 8x the step: the "
            "convergence study would read round-off; lower steps_per_contact or mass2 / mass1"
        )

    def check(self, p: SpheresParams) -> None:
        check_contact(p)
        if p.velocity1 - p.velocity2 < 0.05:
            raise InputError(
                f"velocity1 - velocity2 = {p.velocity1 - p.velocity2:g} m/s: sphere 1 (on the "
                "left) must approach sphere 2 at 0.05 m/s or more"
            )
        check_depth(_spheres_response(p).max_penetration, SPHERE_RADIUS, "spheres")

    def edit(self, spec: mujoco.MjSpec, p: SpheresParams) -> None:
        set_contact(spec, p, ("sphere1", "sphere2"))
        spec.geom("sphere1").mass = p.mass1
        spec.geom("sphere2").mass = p.mass2
        spec.option.tolerance = SOLVER_TOLERANCE

    def timestep(self, p: SpheresParams) -> float:
        return aligned_timestep(p, _spheres_response(p).force_time)

    def step_grid(self, p: SpheresParams) -> tuple[float, int]:
        # an --accuracy step keeps the reference impact's release on a step boundary, in
        # a multiple of 8 steps, as the default's does (aligned_timestep)
        return _spheres_response(p).force_time, 8

    def duration(self, p: SpheresParams) -> float:
        return 1.5 * _spheres_response(p).contact_time

    def initial_states(self, data: mujoco.MjData, p: SpheresParams) -> Iterator[None]:
        one, two = data.joint("sphere1"), data.joint("sphere2")
        one.qpos[0] = two.qpos[0] - 2 * SPHERE_RADIUS + START_OVERLAP
        one.qvel[0], two.qvel[0] = p.velocity1, p.velocity2
        yield

    def measure(self, trajectories: list[Trajectory], p: SpheresParams) -> dict[str, float]:
        traj = trajectories[0]
        v1 = traj.sensor("sphere1_vel")[:, 0]
        v2 = traj.sensor("sphere2_vel")[:, 0]
        x1 = traj.named.qpos["sphere1"][:, 0]
        x2 = traj.named.qpos["sphere2"][:, 0]
        gap = x2 - x1 - 2 * SPHERE_RADIUS
        parting = measure.crossings(traj.time, gap, v2 - v1, direction=+1)
        if parting.size == 0 or gap[-1] <= 0:
            raise ValueError("the spheres did not part")
        m1, m2 = p.mass1, p.mass2
        before = m1 * v1[0] + m2 * v2[0]
        after = m1 * v1[-1] + m2 * v2[-1]
        energy = 0.5 * m1 * v1**2 + 0.5 * m2 * v2**2
        return {
            "velocity1_final": float(v1[-1]),
            "velocity2_final": float(v2[-1]),
            "restitution": float((v2[-1] - v1[-1]) / (v1[0] - v2[0])),
            "momentum_change": float(abs(after - before) / (m1 * abs(v1[0]) + m2 * abs(v2[0]))),
            "energy_loss_fraction": float((energy[0] - energy[-1]) / energy[0]),
            "contact_duration": float(parting[0]),
        }

    def predict(self, p: SpheresParams) -> dict[str, float]:
        m1, m2, v1, v2 = p.mass1, p.mass2, p.velocity1, p.velocity2
        # the contact's own e: the asked one plus what the START_OVERLAP (1e-12 m) the run
        # starts with adds, about w x overlap / v_n (as in oblique_impact): at v_n =
        # 0.05 m/s, t_c = 1 ms, 1500 steps a contact the asked e was 1.5e-8 off the run
        # against a tolerance of 1.4e-10
        response = _spheres_response(p)
        e = response.exit_speed / (v1 - v2)
        w1, w2 = theory.central_impact(m1, m2, v1, v2, e)
        initial = 0.5 * m1 * v1**2 + 0.5 * m2 * v2**2
        return {
            "velocity1_final": w1,
            "velocity2_final": w2,
            "restitution": e,
            "momentum_change": 0.0,
            "energy_loss_fraction": theory.impact_energy_loss(m1, m2, v1, v2, e) / initial,
            "contact_duration": response.contact_time,
        }
