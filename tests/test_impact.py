"""Impacts (4.4, 7.10): the contact's closed forms against independent solutions, the
simulations against the closed forms at hard parameter points, invariants, refusals."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
from scipy import integrate

from analytic import impact as theory
from analytic import pendulum as pendulum_theory
from labs.catalog import registry
from labs.engine import compare
from labs.engine.build import build_model, initial_states
from labs.engine.errors import InputError
from labs.engine.simulate import STATE_SPEC
from labs.impact.common import (
    IMPEDANCE,
    MUJOCO_SOLVER_TOLERANCE,
    SOLVER_TOLERANCE,
    START_OVERLAP,
    stiffness_damping,
)
from labs.impact.struck_rod import (
    ROD_CM,
    ROD_MASS,
    _crossing_shift,
    _mean_inertia,
    _rod_inertia,
    _rod_percussion,
    _rod_strikes,
    _slope_shift,
    _turn_shift,
)


def _spring_dashpot_ivp(
    zeta: float, omega: float = 10.0, load: float = 0.0, impedance: float = 1.0, speed: float = 1.0
) -> tuple[float, float]:
    """(exit speed, contact time) of the force-limited spring-dashpot by solve_ivp with
    events: the force's zero, then the free flight back to x = 0."""
    k, b = omega**2, 2 * zeta * omega

    def pressed(t, y):
        return [y[1], -(1 - impedance) * load - b * y[1] - k * y[0]]

    def released(t, y):
        return impedance * load - b * y[1] - k * y[0]

    released.terminal, released.direction = True, -1
    first = integrate.solve_ivp(
        pressed,
        (0, 50 / omega),
        [0.0, -speed],
        events=released,
        rtol=1e-12,
        atol=1e-15,
        method="DOP853",
    )
    t1, (x1, v1) = first.t_events[0][0], first.y_events[0][0]
    if load == 0:
        return v1, t1 - x1 / v1

    def flying(t, y):
        return [y[1], -load]

    def out(t, y):
        return y[0]

    out.terminal, out.direction = True, 1
    second = integrate.solve_ivp(
        flying, (0, 10), [x1, v1], events=out, rtol=1e-12, atol=1e-15, method="DOP853"
    )
    return second.y_events[0][0][1], t1 + second.t_events[0][0]


# ---- analytic: the force-limited spring-dashpot -------------------------------------------


@pytest.mark.parametrize("zeta", [0.0, 0.05, 0.3, 0.8, 0.999, 1.0, 1.001, 1.5, 3.0])
def test_restitution_closed_form_matches_an_ode_solution(zeta):
    exit_speed, _ = _spring_dashpot_ivp(zeta)
    assert theory.restitution_of_damping(zeta) == pytest.approx(exit_speed, rel=1e-9)


def test_restitution_matches_the_measured_values_in_fidelity():
    # FIDELITY.md: measured at 1 m/s, dt = 1e-4, from a drop: the touch-down fell inside a
    # step, an O(h) error bounded by (b + g/v) h / 3 (labs/impact/bouncing_ball.py); 0.857
    # is 1.8e-3 low
    for zeta, measured in [(0.05, 0.857), (0.1, 0.743), (0.3, 0.449), (0.5, 0.297), (1.0, 0.135)]:
        assert theory.restitution_of_damping(zeta) == pytest.approx(measured, abs=2e-3)


def test_restitution_is_continuous_and_falling_through_critical_damping():
    zetas = np.linspace(0.0, 4.0, 401)
    values = np.array([theory.restitution_of_damping(z) for z in zetas])
    assert np.all(np.diff(values) < 0)
    assert theory.restitution_of_damping(1 - 1e-7) == pytest.approx(math.exp(-2), rel=1e-5)
    assert theory.restitution_of_damping(1 + 1e-7) == pytest.approx(math.exp(-2), rel=1e-5)


def test_textbook_spring_dashpot_formula_is_not_mujocos():
    zeta = theory.damping_for_restitution(0.7)
    textbook = theory.textbook_spring_dashpot_restitution(zeta)
    assert textbook == pytest.approx(0.6792, abs=1e-4)
    assert textbook < 0.7 - 0.02


@pytest.mark.parametrize("restitution", [0.02, 0.1, 0.135, 0.5, 0.7, 0.95, 1.0])
def test_damping_for_restitution_inverts(restitution):
    zeta = theory.damping_for_restitution(restitution)
    assert theory.restitution_of_damping(zeta) == pytest.approx(restitution, rel=1e-12)


def test_inverse_under_load_calibrates_the_ball_for_one_speed():
    k = theory.stiffness_of_contact_time(0.01)
    zeta = theory.damping_for_restitution_under_load(0.7, 2.0, k, impedance=0.99, load=9.81)
    response = theory.contact_response(2.0, k, 2 * zeta * math.sqrt(k), impedance=0.99, load=9.81)
    assert response.restitution == pytest.approx(0.7, rel=1e-11)
    assert zeta < theory.damping_for_restitution(0.7)  # gravity's loss is made up
    # and the lab's ball, given that damping (asked for the load-free e of that zeta),
    # measures 0.7 at 2 m/s in MuJoCo
    asked = theory.restitution_of_damping(zeta)
    result = compare.run(registry().get("bouncing_ball"), {"restitution": asked})
    measured = {q.name: q for q in result.quantities}["restitution"]
    assert measured.simulated == pytest.approx(0.7, rel=1e-6)


def test_solref_is_direct_and_k_follows_the_contact_time():
    minus_k, minus_b = theory.solref_for_restitution(0.7, 0.01)
    assert -minus_k == pytest.approx((math.pi / 0.01) ** 2)
    assert -minus_b / (2 * math.sqrt(-minus_k)) == pytest.approx(
        theory.damping_for_restitution(0.7)
    )


@pytest.mark.parametrize("zeta,speed", [(0.12, 2.0), (0.5, 0.3), (1.4, 5.0)])
def test_contact_response_with_gravity_and_leak_matches_an_ode_solution(zeta, speed):
    omega = 300.0
    response = theory.contact_response(speed, omega**2, 2 * zeta * omega, impedance=0.99, load=9.81)
    exit_speed, contact_time = _spring_dashpot_ivp(zeta, omega, 9.81, 0.99, speed)
    assert response.exit_speed == pytest.approx(exit_speed, rel=1e-9)
    assert response.contact_time == pytest.approx(contact_time, rel=1e-9)
    # gravity during the contact lowers e below the load-free closed form
    assert response.restitution < theory.restitution_of_damping(zeta)


def test_a_light_damper_under_load_leaves_the_overlap_still_pushing():
    # zeta 0.01, w = 150, g = 25: b x' < d g when x returns to 0, so the contact ends at
    # x = 0 with a force jump; check it against an event-driven ODE solution
    omega, zeta, g, d, speed = 150.0, 0.01, 25.0, 0.99, 0.5
    k, b = omega**2, 2 * zeta * omega
    response = theory.contact_response(speed, k, b, impedance=d, load=g)
    assert response.release_depth == 0.0 and response.force_at_release > 0

    def pressed(t, y):
        return [y[1], -(1 - d) * g - b * y[1] - k * y[0]]

    def out(t, y):
        return y[0]

    out.terminal, out.direction = True, 1
    solution = integrate.solve_ivp(
        pressed, (0, 1), [0.0, -speed], events=out, rtol=1e-12, atol=1e-15, method="DOP853"
    )
    t_out, (_, v_out) = solution.t_events[0][0], solution.y_events[0][0]
    assert response.exit_speed == pytest.approx(v_out, rel=1e-9)
    assert response.contact_time == pytest.approx(t_out, rel=1e-9)
    assert response.force_at_release == pytest.approx(d * g - b * v_out, rel=1e-9)


def test_ideal_ball_height_lands_at_the_ideal_touchdown_times():
    v0, e, g = 2.0, 0.6, 9.81
    touchdowns = theory.ideal_touchdown_times(v0, e, 5, g)
    heights = theory.ideal_ball_height(touchdowns[1:] - 1e-12, v0, e, g)
    np.testing.assert_allclose(heights, 0.0, atol=1e-10)
    apex_times = touchdowns[:-1] + e ** np.arange(1, 5) * v0 / g
    np.testing.assert_allclose(
        theory.ideal_ball_height(apex_times, v0, e, g),
        theory.ideal_bounce_heights(v0**2 / (2 * g), e, 4),
        rtol=1e-12,
    )
    rest = 2 * e * v0 / (g * (1 - e))
    assert theory.ideal_ball_height(np.array([rest + 0.1]), v0, e, g)[0] == 0.0


def test_contact_response_without_load_is_independent_of_speed_and_stiffness():
    zeta = 0.3
    for speed, omega in [(0.1, 50.0), (3.0, 50.0), (1.0, 2000.0)]:
        response = theory.contact_response(speed, omega**2, 2 * zeta * omega)
        assert response.restitution == pytest.approx(theory.restitution_of_damping(zeta), rel=1e-12)
        # the deepest overlap of the undamped limit is v / w; damping makes it shallower
        assert response.max_penetration < speed / omega


def test_free_oscillator_branches_agree_at_critical_damping():
    t = np.linspace(0, 0.1, 7)
    k = 100.0
    for b in (20.0 - 1e-6, 20.0, 20.0 + 1e-6):
        y, v = theory.free_oscillator(0.01, -1.0, k, b, t)
        reference, reference_v = theory.free_oscillator(0.01, -1.0, k, 20.0, t)
        np.testing.assert_allclose(y, reference, atol=1e-8)
        np.testing.assert_allclose(v, reference_v, atol=1e-6)


def test_soft_contact_scale_is_one_for_an_exact_inverse_mass():
    assert theory.soft_contact_scale(0.99, 5.0, 5.0) == pytest.approx(1.0, rel=1e-15)
    assert theory.soft_contact_scale(0.99, 5.0, 2.5) > 1.0


# ---- analytic: ideal impacts --------------------------------------------------------------


def test_central_impact_keeps_momentum_and_loses_the_energy_the_formula_says():
    m1, m2, v1, v2 = 1.3, 0.4, 2.0, -1.0
    for e in (0.0, 0.4, 1.0):
        w1, w2 = theory.central_impact(m1, m2, v1, v2, e)
        assert m1 * w1 + m2 * w2 == pytest.approx(m1 * v1 + m2 * v2, rel=1e-14)
        assert w2 - w1 == pytest.approx(e * (v1 - v2), rel=1e-14)
        lost = 0.5 * (m1 * v1**2 + m2 * v2**2 - m1 * w1**2 - m2 * w2**2)
        assert theory.impact_energy_loss(m1, m2, v1, v2, e) == pytest.approx(lost, abs=1e-14)
    w1, w2 = theory.central_impact(m1, m2, v1, v2, 0.0)
    assert w1 == pytest.approx(w2)  # plastic: a common velocity


def test_oblique_friction_regimes_meet_at_the_slip_boundary():
    e, mu, vn = 0.7, 0.2, 1.0
    boundary = 3.5 * mu * (1 + e) * vn  # mu (1 + e) v_n = 2 v_t / 7
    _, slow_slide, slides = theory.oblique_with_friction(vn, boundary * 1.001, e, mu)
    _, stick, sticks = theory.oblique_with_friction(vn, boundary * 0.999, e, mu)
    assert slides and not sticks
    assert slow_slide == pytest.approx(stick, rel=3e-3)
    _, rolled, _ = theory.oblique_with_friction(vn, 0.5, e, 2.0)
    assert rolled == pytest.approx(5 / 7 * 0.5, rel=1e-14)
    assert theory.oblique_frictionless(vn, 2.0, e) == (e * vn, 2.0)


@pytest.mark.parametrize("count", [3, 4, 5])
def test_binary_chain_with_gaps_passes_the_velocity_down_the_row(count):
    masses = np.ones(count)
    positions = np.arange(count) * 0.07
    velocities = np.zeros(count)
    velocities[0] = 1.0
    final = theory.binary_collision_chain(masses, positions, velocities, 0.025, 1.0)
    np.testing.assert_allclose(final, np.eye(count)[-1], atol=1e-14)
    final = theory.binary_collision_chain(masses, positions, velocities, 0.025, 0.8)
    assert final.sum() == pytest.approx(1.0, rel=1e-14)
    assert final[-1] == pytest.approx(0.9 ** (count - 1), rel=1e-12)  # ((1 + e)/2)^(n-1)


def test_soft_chain_of_two_balls_is_the_central_impact():
    k, b = (-x for x in theory.solref_for_restitution(0.6, 0.01))
    final = theory.soft_chain_velocities(
        np.array([1.0, 2.0]),
        np.array([0.0]),
        np.array([1.0, 0.0]),
        k,
        b,
        impedance=0.99,
        duration=0.03,
    )
    np.testing.assert_allclose(final, theory.central_impact(1.0, 2.0, 1.0, 0.0, 0.6), atol=1e-8)


def test_an_undamped_coupled_release_jumps_a_damped_one_kinks():
    """Five touching balls: at e = 1 the first contact's force is still 1.7 % of its peak
    (m v0 sqrt(k)) when its overlap ends, pushed through the impedance's coupling by the
    contact still pressed behind it; at e = 0.8 the damper has ended every force first."""
    masses, gaps, velocities = np.full(5, 0.1), np.zeros(4), np.array([1.0, 0, 0, 0, 0])
    gaps[0] = -START_OVERLAP
    for restitution, first_jump in ((1.0, 0.0166), (0.8, 0.0)):
        k, b = (-x for x in theory.solref_for_restitution(restitution, 0.01))
        final, jumps, slopes = theory.soft_chain_releases(
            masses, gaps, velocities, k, b, impedance=IMPEDANCE, duration=0.05
        )
        reference = theory.soft_chain_velocities(
            masses, gaps, velocities, k, b, impedance=IMPEDANCE, duration=0.05
        )
        np.testing.assert_allclose(final, reference, atol=1e-12)
        assert jumps[0] / (0.1 * math.sqrt(k)) == pytest.approx(first_jump, abs=2e-4)
        # the first contact's force falls at about 0.63 (e = 0.8) to 0.78 k m v0
        assert 0.5 < slopes[0] / (0.1 * k) < 0.9


def test_bounce_sequence_tends_to_the_ideal_as_the_contact_stiffens():
    e, v0, g = 0.7, 2.0, 9.81
    zeta = theory.damping_for_restitution(e)
    gaps = []
    for contact_time in (0.01, 0.001, 0.0001):
        k = theory.stiffness_of_contact_time(contact_time)
        seq = theory.bounce_sequence(v0, 4, k, 2 * zeta * math.sqrt(k), g=g)
        ideal = theory.ideal_bounce_heights(v0**2 / (2 * g), e, 4)
        gaps.append(abs(seq.apex_heights[-1] / ideal[-1] - 1))
        np.testing.assert_allclose(
            seq.touchdown_times, theory.ideal_touchdown_times(v0, e, 4, g), atol=20 * contact_time
        )
    assert gaps[0] > 5 * gaps[1] > 25 * gaps[2]  # first order in the contact time


def test_bounce_sequence_starts_at_the_runs_start_overlap():
    """A ball started START_OVERLAP deep skips START_OVERLAP / v of the contact's
    deceleration b v - (1 - d) g: its exit is faster by (b - (1 - d) g/v) overlap / v
    (the rest, 3e-4 of it, is e's dependence on the speed) and the next touch-down later
    by the flight's share of that; the later impacts start at zero overlap."""
    e, v0, g, contact_time = 0.67, 0.514, 1.126, 0.00119
    k = theory.stiffness_of_contact_time(contact_time)
    b = 2 * theory.damping_for_restitution(e) * math.sqrt(k)
    args = (v0, 2, k, b)
    plain = theory.bounce_sequence(*args, impedance=IMPEDANCE, g=g)
    deep = theory.bounce_sequence(*args, impedance=IMPEDANCE, g=g, start_depth=-START_OVERLAP)
    shift = (b - (1 - IMPEDANCE) * g / v0) * START_OVERLAP / v0
    assert shift > 1e-9
    exits = deep.impact_speeds[1] / plain.impact_speeds[1] - 1
    assert exits == pytest.approx(shift, rel=1e-2)
    flight = 2 * plain.impact_speeds[1] / g
    delay = deep.touchdown_times[1] - plain.touchdown_times[1]
    # the contact itself is START_OVERLAP / v0 shorter (2e-12 s), the flight longer
    assert delay == pytest.approx(flight * shift - START_OVERLAP / v0, rel=1e-2)


# ---- simulation: instantaneous tier -------------------------------------------------------


def test_contact_acceleration_at_touch_down_is_the_dashpots():
    system = registry().get("bouncing_ball")
    p = system.params({})
    model = build_model(system, p)
    state = initial_states(system, model, p)[0]
    data = mujoco.MjData(model)
    mujoco.mj_setState(model, data, state, STATE_SPEC)
    mujoco.mj_forward(model, data)
    k, b = stiffness_damping(p)
    overlap = START_OVERLAP
    # x'' = -(1 - d) g - b x' - k x  with x = -overlap, x' = -v0
    expected = -(1 - IMPEDANCE) * p.g + b * p.impact_speed + k * overlap
    assert data.qacc[2] == pytest.approx(expected, rel=1e-9)


# ---- simulation: trajectories against the closed forms ------------------------------------

HARD_POINTS = {
    "bouncing_ball": [
        {"restitution": 0.95, "impact_speed": 0.5, "contact_time": 0.003},
        # over-damped (zeta 1.15), stiff
        {"restitution": 0.1, "impact_speed": 10.0, "bounces": 2, "contact_time": 0.002},
        {"restitution": 0.5, "steps_per_contact": 30, "g": 25.0, "impact_speed": 3.0, "bounces": 3},
        # the lead's hunt (random_points(system, 2, seed=910)[0]): a stiff, heavily damped
        # contact (b = 736 1/s), a slow impact, low g: the run's start 1e-12 m inside
        # leaves 1.43e-9 faster, which the prediction left out (bounce_interval 1.33e-9
        # against 3.92e-10; 9.1e-11 once the sequence starts there too)
        {
            "restitution": 0.6693958392619674,
            "contact_time": 0.001185805222662777,
            "steps_per_contact": 644.4336386455129,
            "impact_speed": 0.5140793606073638,
            "bounces": 2.0,
            "g": 1.1257433027988515,
        },
    ],
    "two_spheres": [
        {"restitution": 1.0},
        {"restitution": 0.05, "mass1": 100.0, "mass2": 0.01, "velocity1": 0.1, "velocity2": -3.0},
        {"restitution": 0.5, "contact_time": 0.001, "steps_per_contact": 30},
        # a slow approach, a stiff contact, a fine step: the start overlap (1e-12 m) adds
        # about w overlap / v_n = 6e-8 to e, which the prediction now carries
        {"velocity1": 0.05, "velocity2": 0.0, "contact_time": 0.001, "steps_per_contact": 1500},
        # a light sphere on a heavy one at a fine step: at MuJoCo's default solver tolerance
        # (1e-8; labs/impact/common.py SOLVER_TOLERANCE) the restitution read 5.9e-10 and
        # 6.7x its tolerance off (the second); at 1e-16, RK4's 1.3e-12
        {"mass1": 0.01, "mass2": 100.0, "steps_per_contact": 960},
        {
            "mass1": 0.05,
            "mass2": 100.0,
            "restitution": 0.95,
            "velocity1": 0.5,
            "velocity2": 0.0,
            "steps_per_contact": 960,
        },
    ],
    "oblique_impact": [
        {"tangential_speed": 0.0},
        {"friction": 2.0, "tangential_speed": 10.0, "restitution": 0.2},
    ],
    "newtons_cradle": [
        {"n_balls": 3, "restitution": 1.0},
        {"n_balls": 4, "restitution": 0.5, "speed": 3.0, "gap": 0.08},
        # undamped, the coupled contacts' forces jump to zero as their overlaps end (an
        # error first order in h): 9.3e-6 against the kink-only bound's 4.2e-6 once
        {"restitution": 1.0, "steps_per_contact": 1536},
        # a slow first impact started 1e-12 m inside: the contact's own e in (1 + e)/2
        # (the asked e's was 6.4e-10 off against 1.1e-10)
        {
            "restitution": 0.6,
            "contact_time": 0.0039,
            "steps_per_contact": 839,
            "n_balls": 3,
            "speed": 0.17,
            "gap": 0.005,
        },
    ],
    "struck_rod": [
        {"strike_distance": 0.6666673333},
        {"strike_distance": 0.95, "ball_mass": 2.0, "restitution": 0.3},
    ],
}


@pytest.mark.parametrize(
    "name,values", [(n, v) for n, points in HARD_POINTS.items() for v in points]
)
def test_simulation_matches_the_contact_closed_form(name, values):
    result = compare.run(registry().get(name), values)
    failed = [
        f"{q.name}: {q.simulated} vs {q.predicted} ({q.error:.2e} > {q.tolerance:.2e})"
        for q in result.quantities
        if not q.passed
    ]
    assert not failed, failed


def test_an_unaligned_step_is_refused_naming_the_nearest_aligned_one():
    """The release's kink is read on a step boundary (off it, struck_rod and the cradle
    erred up to 28x their tolerance): a --timestep that moves the release inside a step is
    refused with the nearest finer step that keeps it on the grid, and that one passes."""
    system = registry().get("two_spheres")
    aligned = compare.run(system, {})
    with pytest.raises(InputError, match="nearest finer step that does is") as refusal:
        compare.run(system, {}, timestep=aligned.timestep * 1.037)
    finer = float(str(refusal.value).rsplit(" is ", 1)[1].split()[0])
    assert finer < aligned.timestep * 1.037
    assert compare.run(system, {}, timestep=finer).passed


def test_later_bounces_carry_the_touch_down_error_first_ones_do_not():
    result = compare.run(registry().get("bouncing_ball"), {})
    quantities = {q.name: q for q in result.quantities}
    assert quantities["restitution"].error < 1e-7
    assert 1e-5 < quantities["height_ratio"].error < quantities["height_ratio"].tolerance


def test_bounce_heights_fall_and_sit_below_the_ideal_e_2n():
    result = compare.run(registry().get("bouncing_ball"), {})
    quantities = {q.name: q for q in result.quantities}
    assert quantities["textbook_gap"].simulated < -0.03  # gravity during contact: lower e
    z = result.trajectories[0].sensor("ball_pos")[:, 2]
    apexes = [z[i] for i in range(1, z.size - 1) if z[i - 1] < z[i] >= z[i + 1]]
    assert len(apexes) >= 3 and np.all(np.diff(apexes) < 0)


def test_cradle_touching_row_misses_the_ideal_gapped_row_meets_it():
    result = compare.run(registry().get("newtons_cradle"), {"restitution": 1.0, "n_balls": 3})
    q = {x.name: x for x in result.quantities}
    assert q["gapped_last_speed"].simulated == pytest.approx(1.0, abs=1e-6)
    assert q["touching_last_speed"].simulated < 0.7
    assert q["touching_first_speed"].simulated < -0.3  # the first ball bounces back


#: the lead's hunt (random_points(newtons_cradle, 2, 928)[1]): a slow, long, nearly
#: undamped contact, whose forces at each contact's end fall under what MuJoCo's Newton
#: solver resolves at its default tolerance (1e-8): momentum moved by 6.5e-8 of m v0
CRADLE_HUNT_928 = {
    "restitution": 0.9950683928182649,
    "contact_time": 0.017830032646279085,
    "steps_per_contact": 1330.7267307006193,
    "n_balls": 4.0,
    "speed": 0.14700893233501186,
    "gap": 0.0967765909799706,
}


def test_cradle_touching_row_keeps_momentum_where_its_forces_fade():
    """Through the touching row's contacts (3 t_c: the last ends at 1.5 t_c) the row's
    momentum moves only by round-off, 4 eps N: the contact forces are internal, and the
    solver runs until it has them (at MuJoCo's default tolerance it stopped on an
    iterate whose accelerations did not sum to zero: 6.5e-8 where this allows 2.6e-12)."""
    system = registry().get("newtons_cradle")
    p = system.params(CRADLE_HUNT_928)
    model = build_model(system, p)
    data = mujoco.MjData(model)
    mujoco.mj_setState(model, data, initial_states(system, model, p)[0], STATE_SPEC)
    steps = math.ceil(3 * p.contact_time / model.opt.timestep)
    ended = 0
    for _ in range(steps):
        mujoco.mj_step(model, data)
        ended = ended + 1 if data.ncon == 0 else 0
    assert ended > 0  # every contact over, the row coasting
    balls = [data.joint(f"ball{i}").qvel[0] for i in range(1, int(p.n_balls) + 1)]
    assert abs(sum(balls) / p.speed - 1) <= 4 * np.finfo(float).eps * steps


@pytest.mark.slow
def test_cradle_passes_at_the_hunted_point():
    result = compare.run(registry().get("newtons_cradle"), CRADLE_HUNT_928)
    assert [q.name for q in result.graded if not q.passed] == []


def test_pivot_impulse_vanishes_only_at_the_center_of_percussion():
    system = registry().get("struck_rod")
    result = compare.run(system, {})
    traj_ratios = []
    for traj in result.trajectories:
        ball = traj.sensor("ball_vel")[:, 0]
        pivot = np.trapezoid(traj.sensor("pivot_force")[:, 0], traj.time)
        traj_ratios.append(pivot / (0.02 * (ball[0] - ball[-1])))
    strikes = _rod_strikes(system.params({}))
    inertia = _rod_inertia()
    for strike, ratio in zip(strikes, traj_ratios, strict=True):
        expected = pendulum_theory.pivot_impulse_ratio(inertia, 1.0, 0.5, strike)
        assert ratio == pytest.approx(expected, abs=1e-4)
    assert abs(traj_ratios[1]) < 1e-5  # the COP
    assert min(abs(r) for i, r in enumerate(traj_ratios) if i != 1) > 0.1


@pytest.mark.parametrize(
    "values",
    [
        {},  # the arm's shift dominates: +8.8e-7 m against the trapezoid's -2.8e-7 m
        # a short contact of 46 steps: the trapezoid sums' part dominates, -1.9e-6 m
        {
            "restitution": 0.358,
            "contact_time": 0.00166,
            "steps_per_contact": 46.1,
            "strike_distance": 0.31,
            "ball_mass": 0.0904,
            "ball_speed": 0.344,
        },
    ],
)
def test_struck_rod_percussion_error_is_the_arm_shift_and_the_trapezoid_sums(values):
    """The fitted crossing's error has the sign and the size the error model gives it
    (the arm shortening as the rod turns, and the trapezoid sums' kinks that end off the
    step grid at the other strike points): measured 0.68 and 0.77 of the model's shift
    here, 0.55 to 1.2 over seeded points and steps (the arm's part runs a quarter high)."""
    system = registry().get("struck_rod")
    p = system.params(values)
    result = compare.run(system, values)
    crossing = {q.name: q for q in result.quantities}["center_of_percussion"]
    error = crossing.simulated - crossing.predicted
    ratio = error / _crossing_shift(p, system.timestep(p))
    assert 0.5 < ratio < 1.3, ratio


@pytest.mark.parametrize(
    "values",
    [
        {},  # the trapezoid sums' common part dominates: -8.6e-5 of the slope
        # a heavy ball (2.26 kg) at 0.11 m: the rod turns 2e-3 rad; the trapezoid's
        # -8.0e-6 and the arm's -6.6e-7 against the turn's second order +4.3e-6
        {
            "restitution": 0.763,
            "contact_time": 0.0199,
            "steps_per_contact": 264.0,
            "strike_distance": 0.111,
            "ball_mass": 2.26,
            "ball_speed": 0.392,
        },
    ],
)
def test_struck_rod_slope_error_is_the_trapezoid_sums_and_the_turn(values):
    """The fitted slope's relative error has the sign and the size of the error model's
    parts summed with their signs (the trapezoid sums, the arm's first-order shortening,
    the turn's second order b <phi^2>): measured 1.00 of it at both points (0.88 to 1.47
    over 8 seeded points at 2h, h and h/2, but 0.50 for the heavy ball at h/2, where the
    parts cancel to +1.3e-6; without the second-order part the heavy ball's error at h
    was 0.50 of the model)."""
    system = registry().get("struck_rod")
    p = system.params(values)
    dt = system.timestep(p)
    result = compare.run(system, values)
    slope = {q.name: q for q in result.quantities}["ratio_slope"]
    error = (slope.simulated - slope.predicted) / slope.predicted
    model = (_slope_shift(p, dt) + _slope_shift(p, dt, second=True)) / (
        ROD_MASS * ROD_CM / _rod_inertia()
    )
    assert 0.9 < error / model < 1.1, error / model


#: the lead's hunt (random_points(struck_rod, 4, 937)[1]): a light, slow ball (1.15 g at
#: 0.077 m/s) and a long contact (t_c 12.2 ms, 1432 steps a t_c): a blow of 1.4e-4 N s
#: whose force (1e-2 N) the Newton solver's absolute stop at MuJoCo's default tolerance
#: left unbalanced by up to 1.6e-9 N at every step (it took the warm start, 1 iteration in
#: 1460 steps): the crossing erred 4.78e-8 against 4.59e-8, now 4.75e-9
ROD_HUNT_937 = {
    "restitution": 0.5773157159137392,
    "contact_time": 0.01221152060976934,
    "steps_per_contact": 1432.4174834582682,
    "strike_distance": 0.11004302343497699,
    "ball_mass": 0.0011463308804265575,
    "ball_speed": 0.07672414419844836,
}


def test_struck_rod_passes_at_the_hunted_point():
    result = compare.run(registry().get("struck_rod"), ROD_HUNT_937)
    assert [q.name for q in result.graded if not q.passed] == []


def test_struck_rod_percussion_ratio_is_the_arm_shift_where_the_solver_converges():
    """At the hunted point R/P at the center of percussion is the arm's shortening as the
    rod turns, -(m d / I_O)(r + w/2) <phi> = -6.63e-9 (plus the turn's second order,
    3e-13), read 0.98 of it: the solver runs to convergence there. At MuJoCo's default
    tolerance its stop's residual had added +5.3e-8 (R/P +4.6e-8: -7 times the model)."""
    system = registry().get("struck_rod")
    p = system.params(ROD_HUNT_937)
    assert system.solver_tolerance(p) == SOLVER_TOLERANCE
    result = compare.run(system, ROD_HUNT_937)
    ratio = {q.name: q for q in result.quantities}["percussion_pivot_impulse"].simulated
    assert 0.9 < ratio / _turn_shift(p, _rod_percussion()) < 1.1


def test_struck_rod_keeps_the_default_solver_where_its_stop_cannot_show():
    """The defaults' run is MuJoCo's default solver's (the stop's bound is 1/316 of the
    smallest tolerance there, the rebound's): its figures stay bit for bit; the model's
    meaninertia, which sets the stop's residual, is the closed form's."""
    system = registry().get("struck_rod")
    for values, tolerance in (({}, MUJOCO_SOLVER_TOLERANCE), (ROD_HUNT_937, SOLVER_TOLERANCE)):
        p = system.params(values)
        model = build_model(system, p)
        assert model.opt.tolerance == tolerance
        assert model.stat.meaninertia == pytest.approx(_mean_inertia(p), rel=1e-12)


def test_friction_impulse_never_exceeds_coulomb_and_falls_short_of_the_textbook():
    result = compare.run(registry().get("oblique_impact"), {})
    q = {x.name: x for x in result.quantities}
    assert q["coulomb_excess"].simulated <= 1e-9
    rough = result.trajectories[0].sensor("rough_vel")
    ratio = (rough[0, 0] - rough[-1, 0]) / (rough[-1, 2] - rough[0, 2])
    assert 0.1 < ratio < 0.2  # textbook: mu = 0.2 (sliding throughout)


# ---- refusals -----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "name,values,match",
    [
        ("bouncing_ball", {"steps_per_contact": 20}, "steps_per_contact"),
        ("two_spheres", {"steps_per_contact": 29.9}, "at least 30"),
        ("two_spheres", {"velocity1": 0.0, "velocity2": 1.0}, "approach"),
        ("newtons_cradle", {"gap": 0.005}, "gap"),
        ("newtons_cradle", {"n_balls": 3.5}, "whole number"),
        ("bouncing_ball", {"impact_speed": 0.2, "restitution": 0.1, "bounces": 8}, "bouncing"),
        ("struck_rod", {"steps_per_contact": 10}, "unresolved"),
        ("struck_rod", {"ball_mass": 5.0, "ball_speed": 1.0}, "turn"),
        ("struck_rod", {"contact_time": 0.05, "ball_speed": 5.0}, "overlap"),
        ("two_spheres", {"contact_time": 0.05, "velocity1": 10.0}, "overlap"),
        ("bouncing_ball", {"impact_speed": 0.5, "bounces": 6, "restitution": 0.5}, "resting"),
    ],
)
def test_unresolvable_or_meaningless_parameters_are_refused(name, values, match):
    with pytest.raises(InputError, match=match):
        registry().get(name).params(values)


@pytest.mark.parametrize("steps", [96.0, 192.0, 384.0])
def test_each_later_bounce_errs_by_rk4s_touch_down_inside_a_step(steps):
    # the exit speed of every bounce after the first against the contact's closed form at
    # the simulated impact speed: off by -(b + d g/v) h w(theta), theta where in its step
    # the simulated touch-down falls (labs/impact/bouncing_ball.py, touchdown_weight);
    # matched to 0.3-7 % (errors 2e-4 to 1.8e-3), an O(h) error, not the contact's physics
    from labs.impact import bouncing_ball

    system = registry().get("bouncing_ball")
    values = {"steps_per_contact": steps}
    p = system.params(values)
    result = compare.run(system, values)
    bounces = system._bounces(result.trajectories[0], p)
    k, b = stiffness_damping(p)
    h = result.timestep
    for j in range(1, int(p.bounces)):
        v = bounces["impact"][j]
        exact = theory.contact_response(v, k, b, impedance=IMPEDANCE, load=p.g).exit_speed
        theta = np.fmod(bounces["downs"][j] / h, 1.0)
        model = -(b + IMPEDANCE * p.g / v) * h * bouncing_ball.touchdown_weight(theta)
        assert bounces["exit"][j] / exact - 1 == pytest.approx(model, rel=0.1, abs=2e-5)


def test_struck_rod_study_reads_order_two_where_the_rod_turns():
    """At a seeded point (a 2.56 kg ball at b = 0.164 m: the rod turns 0.012 rad during
    the blow) the study against the textbook's R/P read order 1.10 of 2 on a floor of
    -5.2e-6 (errors 6.0e-5 .. 6.1e-6): the rod's turn during the blow, -5.34e-6 by its
    model (the arm's first order and the turn's second), which the prediction now holds."""
    system = registry().get("struck_rod")
    values = {
        "restitution": 0.0575,
        "contact_time": 0.00708,
        "steps_per_contact": 1411.0,
        "strike_distance": 0.1641,
        "ball_mass": 2.558,
        "ball_speed": 0.968,
    }
    p = system.params(values)
    assert _turn_shift(p, p.strike_distance) == pytest.approx(-5.34e-6, rel=0.02)
    result = compare.convergence(system, values)
    assert abs(result.observed_order - 2) < 0.1, result
    assert result.errors[-1] < 1e-6  # was 6.1e-6: the floor is gone


def test_two_spheres_study_is_refused_where_sphere_two_barely_moves():
    """At a seeded point (m1/(m1 + m2) = 4.9e-4, 732 steps per contact) the default
    ladder read 2.6e-13, 2.0e-14, 3.6e-15, 5.7e-14 (order 0.91 of 4): sphere 2's velocity
    takes 4.9e-4 of the exchange, and its RK4 error sits at round-off from the second
    rung. No ladder up to 8x the step keeps its finest rung 10x above round-off: refused,
    naming the masses; the run is not. The defaults keep the default ladder."""
    system = registry().get("two_spheres")
    values = {
        "restitution": 0.7056,
        "contact_time": 0.009958,
        "steps_per_contact": 732.2,
        "mass1": 0.01121,
        "mass2": 23.05,
        "velocity1": 4.869,
        "velocity2": 4.077,
    }
    p = system.params(values)
    with pytest.raises(InputError, match="mass1 = 0.01121 kg, mass2 = 23.05 kg.*round-off"):
        system.convergence_at(p)
    assert compare.run(system, values).passed
    assert system.convergence_at(system.params()) == system.convergence


@pytest.mark.parametrize(
    "values",
    [
        {"steps_per_contact": 60, "restitution": 0.95, "impact_speed": 3.0, "bounces": 8},
        {"steps_per_contact": 96, "restitution": 0.8, "impact_speed": 3.0, "bounces": 8},
    ],
)
def test_a_touch_down_inside_a_step_stays_within_the_derived_jump_bound(values):
    """JUMP_FRACTION is the derived 1/3 (RK4's weights on a force switched on inside a
    step): with the step's position share (1 + w h) and the force's ramp (w h)^2/24 it
    bounds every later bounce's exit error (the largest of 128 measured touch-downs sat
    at 0.91 of it); the weights alone do not: |w| reached 0.358 at the first point."""
    from labs.impact.common import JUMP_FRACTION, jump_error

    assert JUMP_FRACTION == pytest.approx(1 / 3)
    system = registry().get("bouncing_ball")
    p = system.params(values)
    result = compare.run(system, values)
    bounces = system._bounces(result.trajectories[0], p)
    k, b = stiffness_damping(p)
    h, wh = result.timestep, math.sqrt(k) * result.timestep
    ratios, weights = [], []
    for j in range(1, int(p.bounces)):
        v = bounces["impact"][j]
        exact = theory.contact_response(v, k, b, impedance=IMPEDANCE, load=p.g).exit_speed
        error = abs(bounces["exit"][j] / exact - 1)
        jump = b + IMPEDANCE * p.g / v  # the force per unit mass switched on, over v
        ratios.append(error / (jump_error(jump, math.sqrt(k), h) + wh**2 / 24))
        weights.append(error / (jump * h))
    assert max(ratios) < 1, ratios
    assert max(ratios) > 0.5  # the bound is within 2x of the worst bounce here
    if values["restitution"] == 0.95:
        assert max(weights) > 1 / 3  # the weights alone would not bound it


#: a random point (random_points(oblique_impact, 1500, 0)) where the cone binds on both
#: runs: a fast slide (16.8 m/s) with little friction (mu = 0.0103), the slower run's
#: excess the largest of 1500 points, 2.07e4 eps
OBLIQUE_BINDING = {
    "restitution": 0.4297742509825294,
    "contact_time": 0.02556469217179911,
    "steps_per_contact": 1270.4904770950861,
    "normal_speed": 0.07171512659776694,
    "tangential_speed": 16.750466249317626,
    "friction": 0.01032829703829689,
}


def test_coulomb_excess_where_the_cone_binds_is_the_velocities_walk():
    """Where the cone binds, J_t/(mu J_n) - 1 reads the velocities' round-off, not 0 (the
    clamp's 0 is where the cone does not bind): positive here, 4.6e-12, within its
    tolerance (labs/impact/oblique_impact.py _coulomb_tolerance, the walk
    eps sqrt(N/12) v_t/(mu J_n) of the faster run: 1.13e-10, margin 25 against the slower
    run's reading), and that tolerance, the largest over the parameter ranges (the fastest
    slide, nearly the least friction, a long run), is 8.9x below the fixed 1e-9 it replaced:
    a tangential impulse 2e-10 beyond the cone, which 1e-9 let pass, fails."""
    result = compare.run(registry().get("oblique_impact"), OBLIQUE_BINDING)
    q = {x.name: x for x in result.quantities}["coulomb_excess"]
    assert q.simulated > 0
    assert q.passed, (q.error, q.tolerance)
    assert q.tolerance < 2e-10
