"""A lumped bar striking a wall (8.3): contact time and rebound.

Tiers: analytic (the modal solution of the lumped impact against scipy's solve_ivp on the
piecewise-linear equations, its tridiagonal modes against the dense generalized
eigenproblem; its approach to the continuum's 2L/c and v as the lumps multiply, and the
wall's compliance lengthening the contact; the contact time's error model: RK4's modal
solution against RK4 itself, the kink's crossing term against RK4 on one node);
instantaneous (MuJoCo's mass matrix and forces, the wall a dead-band tendon spring,
against the lumped bar's); simulation (points within their derived tolerances and within
10x of them, the error model against MuJoCo's error, RK4's order); refusals.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from sampling import random_points
from scipy import integrate

from analytic import bar_waves as theory
from labs.catalog import registry
from labs.engine import compare, measure
from labs.engine.build import build_model
from labs.engine.errors import InputError, MeasurementFailed
from labs.waves import bar_impact

SYSTEM = registry().get("bar_impact")


def test_modal_solution_against_direct_integration():
    n, k, m, kappa, v = 10, 400.0, 0.1, 1.0, 1.0
    k_matrix, m_matrix = theory.free_free_lumped_matrices(k, m, n, 0.0)
    masses = np.diag(m_matrix)

    def rhs(t, y):
        u, w = y[: n + 1], y[n + 1 :]
        force = -k_matrix @ u
        force[0] += kappa * k * max(0.0, -u[0])
        return np.concatenate([w, force / masses])

    def leaves(t, y):
        return y[0] if t > 1e-9 else -1.0

    leaves.terminal, leaves.direction = True, 1
    y0 = np.concatenate([np.zeros(n + 1), -v * np.ones(n + 1)])
    solution = integrate.solve_ivp(
        rhs, (0, 1.0), y0, method="DOP853", rtol=1e-12, atol=1e-15, events=leaves
    )
    end = float(solution.t_events[0][0])
    speed = float(masses @ solution.y_events[0][0][n + 1 :] / masses.sum())
    contact, exit_speed = theory.lumped_impact(k, m, n, kappa * k, v)
    assert contact == pytest.approx(end, rel=1e-9)
    assert exit_speed == pytest.approx(speed, rel=1e-9)


def test_the_tridiagonal_modes_are_the_dense_eigenproblems():
    # the chain's modes from the symmetric tridiagonal M^-1/2 K M^-1/2 against scipy's
    # dense generalized K phi = w^2 M phi (the sign of each mode is free: compare the
    # products that enter the solution)
    from scipy import linalg

    n, k, m, kappa = 40, 3.0e8, 0.02, 0.7
    omegas, lead, participation = theory.lumped_impact_modes(k, m, n, kappa * k)
    k_matrix, m_matrix = theory.free_free_lumped_matrices(k, m, n, kappa * k)
    squares, modes = linalg.eigh(k_matrix, m_matrix)
    np.testing.assert_allclose(omegas, np.sqrt(squares), rtol=1e-12)
    dense = modes[0] * (modes.T @ np.diag(m_matrix))
    np.testing.assert_allclose(
        lead * participation, dense, rtol=0, atol=1e-12 * np.abs(dense).max()
    )


def _rk4_steps(accelerate, u, w, h, steps):
    """Classical RK4 on u'' = accelerate(u), a record of (u, u') at every step."""
    record = [(u.copy(), w.copy())]
    for _ in range(steps):
        a1 = accelerate(u)
        a2 = accelerate(u + h / 2 * w)
        a3 = accelerate(u + h / 2 * w + h * h / 4 * a1)
        a4 = accelerate(u + h * w + h * h / 2 * a2)
        u = u + h * w + h * h / 6 * (a1 + a2 + a3)
        w = w + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
        record.append((u.copy(), w.copy()))
    return record


def test_the_rk4_modal_solution_is_rk4_on_the_bar_in_contact():
    # RK4 on M u'' = -K u (the wall's spring held on: the linear contact) at a coarse step
    # against the modal solution that advances each mode by R(i w h) a step: the same
    # leading node on the grid to round-off, and the RK4 bar leaves in the step where
    # the modal solution's contact time falls (the exact one does not, at this step)
    n, k, m, kappa, v = 12, 400.0, 0.1, 1.25, 1.0
    k_matrix, m_matrix = theory.free_free_lumped_matrices(k, m, n, kappa * k)
    masses = np.diag(m_matrix)
    h = 0.5 / np.sqrt((4 + 2 * kappa) * k / m)  # w h = 0.5 at the bound on the fastest
    end, _, _, _ = theory.lumped_impact_end(k, m, n, kappa * k, v, rk4_step=h)
    steps = int(end / h)
    record = _rk4_steps(
        lambda u: -(k_matrix @ u) / masses, np.zeros(n + 1), -v * np.ones(n + 1), h, steps + 1
    )
    lead = np.array([u[0] for u, _ in record])
    modal = theory.lumped_impact_lead(k, m, n, kappa * k, v, h * np.arange(steps + 2), rk4_step=h)
    np.testing.assert_allclose(modal, lead, rtol=0, atol=1e-12 * np.abs(lead).max())  # 4.5e-14
    exact = theory.lumped_impact_lead(k, m, n, kappa * k, v, h * np.arange(steps + 2))
    assert np.abs(exact - lead).max() > 1e-4 * np.abs(lead).max()  # RK4's error is there
    assert lead[steps] < 0 <= lead[steps + 1]


@pytest.mark.parametrize("start", [0.31, 0.47, 0.62, 0.88])
def test_the_kink_crossing_term_against_rk4_on_one_node(start):
    # one node on the wall's spring, u'' = b max(0, -u), from u = -A, u' = V: in contact
    # u = -A cos(w t) + (V/w) sin(w t), w = sqrt(b), leaving at t_e = atan(A w/V)/w; RK4
    # runs it at w' = arg R(i w h)/h, leaving at t_e w/w' (1 % of the shift here), and
    # the kink adds -(k_w/m_0) h^3 C(theta) (the force, and so u'', is zero at the end)
    b, h, speed = 1.0e4, 1.0e-4, 1.0  # w = 100 rad/s
    omega = np.sqrt(b)
    amplitude = speed / omega * np.tan(omega * (120 + start) * h)  # t_e = (120 + start) h
    end = np.arctan(amplitude * omega / speed) / omega
    record = _rk4_steps(
        lambda u: b * np.maximum(0.0, -u), np.array([-amplitude]), np.array([speed]), h, 200
    )
    t = h * np.arange(201)
    u = np.array([x[0] for x, _ in record])
    w = np.array([y[0] for _, y in record])
    (measured,) = measure.crossings(t, u, w, level=0.0, direction=1)
    theta = np.fmod(end / h, 1.0)
    z = 1j * omega * h
    rk4_rate = np.angle(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24) / h
    predicted = end * (omega / rk4_rate - 1) - b * h**3 * bar_impact.crossing_kink(theta)
    assert measured - end == pytest.approx(predicted, rel=1e-3)  # measured 2e-5 to 1.6e-4


def test_the_contact_ends_at_the_first_separation_however_brief():
    # at 175 lumps, kappa 1.25 the leading node leaves the wall for 1.4e-4 of the contact,
    # 0.8 of one of the search's samples: the end is that first separation (sampled 20x
    # finer, the node is in the wall at every time before it), and the free bar's node
    # is back at the wall 1.4e-4 of the contact later
    n, kappa = 175, 1.25
    k, m = 1e9 * n / 50, 0.0156 * 50 / n
    end, _, _, _ = theory.lumped_impact_end(k, m, n, kappa * k, 1.0)
    fastest = np.sqrt((4 + 2 * kappa) * k / m)
    before = np.linspace(0.9 * end, end, int(0.1 * end * fastest / (2 * np.pi) * 800))[:-1]
    assert theory.lumped_impact_lead(k, m, n, kappa * k, 1.0, before).max() < 0
    back = theory.lumped_impact_return(k, m, n, kappa * k, 1.0, 0.02 * end)
    assert back is not None and back < 1e-3 * end
    # at the defaults the bar leaves for good: no return within the run
    assert theory.lumped_impact_return(1e9, 0.0156, 50, 1e9, 1.0, 0.3 * end) is None


def test_the_lumped_impact_approaches_the_continuum():
    length, c = 1.0, 5000.0
    gaps, losses = [], []
    for n in (25, 50, 100, 200):
        k, m = n * n * c * c / length**2, 1.0  # sqrt(k/m) = N c/L
        contact, speed = theory.lumped_impact(k, m, n, k, 1.0)
        gaps.append(contact / theory.continuum_contact_time(length, c) - 1)
        losses.append(1 - speed)
    assert all(g > 0 for g in gaps) and all(a > b for a, b in zip(gaps[:-1], gaps[1:], strict=True))
    assert all(loss > 0 for loss in losses) and losses[-1] < 0.005
    # a softer wall spring lengthens the contact
    k = 100**2 * c * c
    soft, _ = theory.lumped_impact(k, 1.0, 100, 0.25 * k, 1.0)
    stiff, _ = theory.lumped_impact(k, 1.0, 100, 1.0 * k, 1.0)
    assert soft > stiff


def test_mujoco_forces_are_the_lumped_bars_and_the_walls():
    p = SYSTEM.params({"lumps": 30, "wall_stiffness": 0.5})
    model = build_model(SYSTEM, p)
    data = mujoco.MjData(model)
    n = 30
    k = theory.lump_stiffness(p.youngs_modulus, 1e-4, p.length, n)
    m = theory.lump_mass(p.density, 1e-4, p.length, n)
    k_matrix, m_matrix = theory.free_free_lumped_matrices(k, m, n, 0.5 * k)
    data.qpos[:] = np.random.default_rng(5).normal(scale=1e-6, size=n + 1)
    data.qpos[0] = -2e-6  # pressed into the wall: the wall spring acts
    mujoco.mj_forward(model, data)
    full = np.zeros((n + 1, n + 1))
    mujoco.mj_fullM(model, data, full)
    np.testing.assert_allclose(full, m_matrix, rtol=1e-14, atol=0)
    np.testing.assert_allclose(
        data.qfrc_passive, -k_matrix @ data.qpos, rtol=0, atol=1e-9 * k * 1e-6
    )
    # off the wall (u_0 > 0) the wall's spring is slack: the bar's own springs only
    data.qpos[0] = 2e-6
    mujoco.mj_forward(model, data)
    free, _ = theory.free_free_lumped_matrices(k, m, n, 0.0)
    np.testing.assert_allclose(data.qfrc_passive, -free @ data.qpos, rtol=0, atol=1e-9 * k * 1e-6)


POINTS = [
    {},
    {"lumps": 25, "wall_stiffness": 1.25},
    {"lumps": 80, "wall_stiffness": 0.25},
    # the linear contact solution (its wall spring in tension) returns into the wall;
    # the free bar, and MuJoCo's run, do not: not refused
    {"lumps": 100, "wall_stiffness": 1.1},
    # the third of random_points of 4 at seed 12: the contact time's margin was 101
    random_points(SYSTEM, 4, seed=12)[2],
]


@pytest.mark.parametrize(
    "values", POINTS, ids=lambda v: ",".join(f"{k}={x:g}" for k, x in v.items()) or "defaults"
)
def test_simulation_within_the_derived_tolerances(values):
    result = compare.run(SYSTEM, values)
    failed = [(q.name, q.error, q.tolerance) for q in result.graded if not q.passed]
    assert not failed
    # the contact time's tolerance is its error model x SAFETY (5): within 10x of the error
    contact = next(q for q in result.graded if q.name == "contact_time")
    assert contact.tolerance < 10 * contact.error
    shown = {q.name: q for q in result.quantities if not q.graded}
    assert shown["contact_time_continuum"].simulated > shown["contact_time_continuum"].predicted
    assert 0.98 < shown["restitution"].simulated < 1


@pytest.mark.parametrize("factor", [1.0, 0.7, 0.5])
def test_the_contact_times_error_is_its_model(factor):
    # 25 lumps on the stiffest wall, where RK4's decay of the modes (order h^5) and the
    # kink at the end are both a large share: the simulated error against the signed
    # sum of the RK4 modal solution's shift and the kink's crossing term
    values = {"lumps": 25, "wall_stiffness": 1.25}
    p = SYSTEM.params(values)
    h = factor * SYSTEM.timestep(p)
    k = theory.lump_stiffness(p.youngs_modulus, 1e-4, p.length, 25)
    m = theory.lump_mass(p.density, 1e-4, p.length, 25)
    exact, _, _, _ = theory.lumped_impact_end(k, m, 25, 1.25 * k, p.impact_speed)
    rk4, _, _, _ = theory.lumped_impact_end(k, m, 25, 1.25 * k, p.impact_speed, rk4_step=h)
    kink = -1.25 * k / (m / 2) * h**3 * bar_impact.crossing_kink(np.fmod(exact / h, 1.0))
    result = compare.run(SYSTEM, values, timestep=h)
    simulated = next(q.simulated for q in result.quantities if q.name == "contact_time")
    assert simulated - exact == pytest.approx(rk4 - exact + kink, rel=2e-3)  # 2e-5 to 6e-5


def test_contact_time_converges_at_rk4_order():
    study = compare.convergence(SYSTEM)
    assert study.observed_order == pytest.approx(4.0, abs=0.3)


@pytest.mark.parametrize(
    ("values", "match"),
    [
        ({"wall_stiffness": 1.5}, "wall_stiffness"),
        # in range, the leading node grazes off the wall and is pushed back: it chatters
        ({"lumps": 175, "wall_stiffness": 1.25}, "wall_stiffness = 1.25 at lumps = 175"),
        # the free bar's leading node comes back 4e-3 of the contact after it left
        ({"lumps": 70, "wall_stiffness": 1.15}, "wall_stiffness = 1.15 at lumps = 70"),
    ],
)
def test_refusals(values, match):
    with pytest.raises(InputError, match=match):
        SYSTEM.params(values)


def test_the_wall_force_drawn_is_the_wall_springs():
    # the view's plot and the report's curve: kappa k max(0, -u_0), read from the wall's
    # own tendon, positive only while the leading node is in the wall
    p = SYSTEM.params({"wall_stiffness": 0.5})
    result = compare.run(SYSTEM, {"wall_stiffness": 0.5})
    (traj,) = result.trajectories
    force = SYSTEM.time_history(result.trajectories, p)["wall force"]["simulated"]
    k = theory.lump_stiffness(p.youngs_modulus, 1e-4, p.length, int(p.lumps))
    np.testing.assert_allclose(force, 0.5 * k * np.maximum(0.0, -traj.qpos[:, 0]), rtol=1e-15)
    assert force.max() > 0 and force[-1] == 0


def test_a_coarse_step_that_makes_the_bar_strike_again_says_so():
    # 400 lumps at 4x the default step: the exact bar's end comes within 1e-8 m of the
    # wall again just before the contact ends, and RK4's error at that step crosses it;
    # the failure names the second strike and the step, not a generic "lengthen --duration"
    p = SYSTEM.params({"lumps": 400})
    with pytest.raises(MeasurementFailed, match=r"struck it again .* x the default"):
        compare.run(SYSTEM, {"lumps": 400}, timestep=4 * SYSTEM.timestep(p))


def test_the_free_bar_cannot_come_back_past_its_latest_return():
    # the bound the second-strike search stops at: past it the drift keeps the leading
    # node off the wall, and the free bar's own u_0 (sampled finely beyond it) says so;
    # at 190 lumps, kappa 1.25 the node is back 0.0026 of 2L/c after the end, before it
    p = SYSTEM.Params(lumps=190, wall_stiffness=1.25)
    k, m, n = bar_impact._segment(p)
    end = bar_impact._exact(p)[0]
    latest = theory.lumped_impact_latest_return(k, m, n, 1.25 * k, 1.0, end)
    free = theory._Free(k, m, n, 1.25 * k, 1.0, end)
    assert 0 < bar_impact._chatter(p, 10 * end) - end < latest < 0.05 * end
    beyond = np.linspace(latest, 20 * latest, 20001)
    assert free.lead_at(beyond).min() > 0
    # just before it the reach is used: the bound is not loose by orders
    assert free.lead_at(np.linspace(0, latest, 20001)).min() < 0


def test_a_longer_run_that_strikes_again_is_refused_and_a_shorter_one_passes(monkeypatch):
    # at 190 lumps, kappa 1.25 the free bar's leading node is back at the wall 20 steps
    # after it left (1.0082 x 2L/c), inside the lab's own run (1.3 x 2L/c): refused as
    # such. Over the ranges no point strikes after the own run (the search's bound, 0.056
    # of 2L/c at most, against 0.167 left), so to follow a --duration across a second
    # strike the lab's own run is cut to 1.003 x 2L/c here: a --duration past the strike
    # is refused, naming its time and the longest run; that run itself measures and passes
    values = {"lumps": 190, "wall_stiffness": 1.25}
    with pytest.raises(InputError, match="within the run"):
        SYSTEM.params(values)
    monkeypatch.setattr(bar_impact, "RUN_CONTACTS", 1.003)
    monkeypatch.setattr(SYSTEM, "_checked", {}, raising=False)  # points checked under it
    p = SYSTEM.params(values)  # the own run now ends before the strike
    strike = bar_impact._chatter(p, 10 * SYSTEM.duration(p))
    with pytest.raises(InputError, match=r"--duration .* pushes it back in at ") as refusal:
        compare.run(SYSTEM, values, duration=strike + 3 * SYSTEM.timestep(p))
    message = str(refusal.value)
    assert f"{strike:.6g} s" in message
    longest = float(message.split("ask --duration ")[1].split(" s")[0])
    assert SYSTEM.duration(p) < longest < strike
    assert compare.run(SYSTEM, values, duration=longest).passed
