"""Chapter 9 labs: closed forms against independent checks, simulations against them.

Tiers (STYLE.md): the analytic functions against limits, published values and scipy's
solve_ivp of the equations written another way; instantaneous MuJoCo accelerations
against Lagrange's and Hamilton's equations; simulated quantities against the closed
forms at several parameter points, including the hard ones (nearly equal frequencies:
weak coupling, a near-degenerate chain, an absorber with a small mass ratio; the hoop
near its bifurcation); invariants; bad parameter combinations refused.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
from scipy import integrate

from analytic import lagrange as theory
from analytic import pendulum as pendulum_theory
from labs.catalog import registry
from labs.engine import compare
from labs.engine.build import build_model
from labs.engine.errors import InputError
from labs.engine.tolerance import FLOOR, SAFETY, rk4_phase_error
from labs.lagrange.common import _fit_frequencies
from labs.lagrange.phase_portrait import _enclosed_area
from labs.lagrange.vibration_absorber import _absorber_system, _free_modes, _resonance_leak

G = 9.81


def system(name: str):
    return registry().get(name)


def assert_all_pass(results) -> None:
    for result in results:
        failed = [
            (q.name, q.simulated, q.predicted, q.error, q.tolerance)
            for q in result.quantities
            if not q.passed
        ]
        assert not failed, (result.parameters, failed)


def solve(rhs, y0, t_end, **kwargs):
    return integrate.solve_ivp(
        rhs, (0, t_end), y0, method="DOP853", rtol=1e-12, atol=1e-14, dense_output=True, **kwargs
    )


# ---- analytic: the one-dof amplitude correction ------------------------------------------


def test_amplitude_shift_reproduces_the_pendulum_series():
    # the pendulum's T/T0 = 1 + A^2/16 + ...: the shift is -w0 A^2/16
    omega0, amplitude = 2.0, 0.05
    shift = theory.amplitude_frequency_shift(omega0, 0.0, omega0**2 / 6, amplitude)
    exact = omega0 / pendulum_theory.period_ratio(amplitude) - omega0
    assert shift == pytest.approx(-omega0 * amplitude**2 / 16)
    assert abs(shift - exact) < 1e-3 * abs(exact)  # next term is O(A^4)


def test_amplitude_shift_quadratic_term_against_solve_ivp():
    # x'' = -x + a2 x^2: the quadratic term lowers the frequency by 5 a2^2 A^2 / 12
    a2, amplitude = 0.3, 0.02
    solution = solve(
        lambda t, y: [y[1], -y[0] + a2 * y[0] ** 2],
        [amplitude, 0.0],
        40.0,
        events=lambda t, y: y[1],
    )
    turning = solution.t_events[0]
    turning = turning[turning > 1.0]
    period = 2 * np.mean(np.diff(turning))
    shift = theory.amplitude_frequency_shift(1.0, a2, 0.0, amplitude)
    assert 2 * np.pi / period - 1.0 == pytest.approx(shift, rel=0.05)


# ---- analytic: bead on the hoop ----------------------------------------------------------


def test_hoop_equilibria_and_bifurcation():
    radius = 0.2
    critical = theory.hoop_critical_spin(radius, G)
    below = theory.hoop_equilibria(radius, G, 0.9 * critical)
    above = theory.hoop_equilibria(radius, G, 1.5 * critical)
    assert [stable for _, stable in below] == [True, False]
    assert [stable for _, stable in above] == [False, True, False]
    for theta, _ in above:
        assert abs(theory.hoop_acceleration(theta, radius, G, 1.5 * critical)) < 1e-12
    # the branch leaves the bottom continuously: theta0 ~ sqrt(2 (1 - w_c^2/w^2))
    for epsilon in (1e-4, 1e-6):
        spin = critical * (1 + epsilon)
        theta0 = theory.hoop_off_axis_angle(radius, G, spin)
        assert theta0 == pytest.approx(math.sqrt(4 * epsilon), rel=2 * epsilon + 1e-3)
    with pytest.raises(ValueError):
        theory.hoop_off_axis_angle(radius, G, 0.99 * critical)
    with pytest.raises(ValueError):
        theory.hoop_bottom_frequency(radius, G, 1.01 * critical)


@pytest.mark.parametrize("ratio", [0.0, 0.5, 0.95])
def test_hoop_bottom_frequency_is_the_slope_of_the_acceleration(ratio):
    radius = 0.3
    spin = ratio * theory.hoop_critical_spin(radius, G)
    h = 1e-5
    slope = (
        theory.hoop_acceleration(h, radius, G, spin) - theory.hoop_acceleration(-h, radius, G, spin)
    ) / (2 * h)
    assert theory.hoop_bottom_frequency(radius, G, spin) == pytest.approx(
        math.sqrt(-slope), rel=1e-8
    )


def test_hoop_off_axis_frequency_against_solve_ivp_of_the_energy_form():
    # the same system written from the rotating-frame energy
    # E = m R^2 theta'^2/2 - m R^2 w^2 sin^2(theta)/2 - m g R cos(theta), differentiated
    radius, spin = 0.2, 1.5 * theory.hoop_critical_spin(0.2, G)
    theta0 = theory.hoop_off_axis_angle(radius, G, spin)

    def rhs(t, y):
        # dE/dt = 0  =>  theta'' = -(dV/dtheta)/(m R^2), V = -m R^2 w^2 sin^2/2 - m g R cos
        dv = -(spin**2) * math.sin(y[0]) * math.cos(y[0]) + (G / radius) * math.sin(y[0])
        return [y[1], -dv]

    def upward(t, y):
        return y[0] - theta0

    upward.direction = 1  # one crossing a period: the swing is not symmetric about theta0
    amplitude = 1e-4
    solution = solve(rhs, [theta0 + amplitude, 0.0], 20.0, events=upward)
    period = np.mean(np.diff(solution.t_events[0]))
    predicted = theory.hoop_off_axis_frequency(radius, G, spin)
    shift = theory.hoop_amplitude_shift(radius, G, spin, theta0, amplitude)
    assert 2 * np.pi / period == pytest.approx(predicted + shift, rel=1e-9)
    assert predicted == pytest.approx(math.sqrt(spin**2 - (G / (spin * radius)) ** 2))


# ---- analytic: coupled pendulums ---------------------------------------------------------


def test_coupled_modes_are_the_eigenproblem_and_beat_against_solve_ivp():
    m, length, k, a = 1.0, 1.0, 0.5, 0.4
    mass, stiffness = theory.coupled_mass_stiffness(m, length, G, k, a)
    omegas, shapes = theory.principal_modes(mass, stiffness)
    w1, w2 = theory.coupled_mode_frequencies(m, length, G, k, a)
    assert omegas == pytest.approx([w1, w2], rel=1e-13)
    assert shapes[0, 0] / shapes[1, 0] == pytest.approx(1.0)
    assert shapes[0, 1] / shapes[1, 1] == pytest.approx(-1.0)
    # the linear equations, released with theta1 = A: pendulum 2's amplitude envelope
    # A |sin(dw t/2)| peaks (complete transfer) at half the beat period
    inverse = np.linalg.inv(mass)
    beat = theory.beat_period(w1, w2)
    solution = solve(
        lambda t, y: np.concatenate([y[2:], -inverse @ stiffness @ y[:2]]), [1e-3, 0, 0, 0], beat
    )
    t = np.linspace(0, beat, 20001)
    theta1, theta2 = solution.sol(t)[:2]
    assert (
        np.max(np.abs(theta1 - 1e-3 * np.cos((w1 + w2) / 2 * t) * np.cos((w2 - w1) / 2 * t)))
        < 1e-12
    )
    assert (
        np.max(np.abs(theta2 - 1e-3 * np.sin((w1 + w2) / 2 * t) * np.sin((w2 - w1) / 2 * t)))
        < 1e-12
    )


# ---- analytic: the chain -----------------------------------------------------------------


def test_chain_uniform_closed_form_and_coordinates():
    k, m = 100.0, 2.0
    mass = theory.chain_mass_matrix(np.full(3, m))
    stiffness = theory.chain_stiffness_matrix(np.full(3, k))
    omegas, shapes = theory.principal_modes(mass, stiffness)
    assert omegas == pytest.approx(theory.uniform_chain_frequencies(3, k, m), rel=1e-13)
    # the same eigenproblem in absolute coordinates: diagonal M, tridiagonal K
    absolute_k = np.array([[2 * k, -k, 0], [-k, 2 * k, -k], [0, -k, k]])
    absolute_omegas, _ = theory.principal_modes(m * np.eye(3), absolute_k)
    assert omegas == pytest.approx(absolute_omegas, rel=1e-13)
    # M-orthonormal and K-orthogonal (9.10)
    assert shapes.T @ mass @ shapes == pytest.approx(np.eye(3), abs=1e-13)
    assert shapes.T @ stiffness @ shapes == pytest.approx(np.diag(omegas**2), abs=1e-10)
    assert mass == pytest.approx(np.array([[6, 4, 2], [4, 4, 2], [2, 2, 2]], dtype=float))


def test_chain_end_spring_makes_a_fixed_fixed_chain():
    # four equal springs between two walls: w_j = 2 sqrt(k/m) sin(j pi / 8)
    k, m = 50.0, 1.0
    mass = theory.chain_mass_matrix(np.full(3, m))
    stiffness = theory.chain_stiffness_matrix(np.full(3, k), k)
    omegas, _ = theory.principal_modes(mass, stiffness)
    expected = 2 * math.sqrt(k / m) * np.sin(np.arange(1, 4) * np.pi / 8)
    assert omegas == pytest.approx(expected, rel=1e-13)


# ---- analytic: the absorber --------------------------------------------------------------


def test_absorber_closed_forms():
    m1, k1, m2, k2, force = 1.0, 100.0, 0.2, 20.0, 1.0
    # tuned: the main mass is still and the absorber's spring balances the force
    x1, x2 = theory.absorber_steady_state(m1, k1, m2, k2, force, math.sqrt(k2 / m2))
    assert x1 == 0.0 and x2 == pytest.approx(-force / k2)
    # the steady state satisfies both equations of motion at any forcing frequency
    for omega in (3.0, 9.0, 14.0):
        x1, x2 = theory.absorber_steady_state(m1, k1, m2, k2, force, omega)
        assert -m1 * omega**2 * x1 + (k1 + k2) * x1 - k2 * x2 == pytest.approx(force)
        assert -m2 * omega**2 * x2 + k2 * (x2 - x1) == pytest.approx(0.0, abs=1e-14)
    # the resonances are the eigenvalues of the free system, and straddle the tuning
    low, high = theory.absorber_natural_frequencies(m1, k1, m2, k2)
    omegas, _ = theory.principal_modes(np.diag([m1, m2]), np.array([[k1 + k2, -k2], [-k2, k2]]))
    assert [low, high] == pytest.approx(list(omegas), rel=1e-13)
    # Den Hartog's form for tuning 1, mass ratio mu: (W/w)^2 = 1 + mu/2 -+ sqrt(mu + mu^2/4)
    mu = m2 / m1
    assert (low / 10) ** 2 == pytest.approx(1 + mu / 2 - math.sqrt(mu + mu**2 / 4))
    assert (high / 10) ** 2 == pytest.approx(1 + mu / 2 + math.sqrt(mu + mu**2 / 4))


# ---- analytic: Hamilton's equations ------------------------------------------------------


def test_orbit_periods_against_solve_ivp_of_hamiltons_equations():
    m, length = 2.0, 0.5
    separatrix = theory.separatrix_energy(m, length, G)

    def rhs(t, y):
        return list(theory.hamilton_rates(y[0], y[1], m, length, G))

    for level in (0.3, 0.9, 1.2, 3.0):
        energy = level * separatrix
        momentum = math.sqrt(2 * m * length**2 * energy)
        period = theory.orbit_period(energy, m, length, G)
        if level < 1:
            solution = solve(rhs, [0.0, momentum], 3 * period, events=lambda t, y: y[0])
            times = solution.t_events[0][::2]  # upward crossings of q = 0
        else:
            solution = solve(
                rhs, [0.0, momentum], 3 * period, events=lambda t, y: math.sin(y[0] / 2)
            )
            times = solution.t_events[0]  # q = 0, 2 pi, 4 pi, ...
        assert np.mean(np.diff(times)) == pytest.approx(period, rel=1e-9)
        energies = theory.pendulum_hamiltonian(
            *solution.sol(np.linspace(0, 3 * period, 50)), m, length, G
        )
        assert np.max(np.abs(energies - energy)) < 1e-9 * separatrix
    assert theory.orbit_period(separatrix, m, length, G) == math.inf
    # a libration's period is the pendulum's period at its amplitude
    amplitude = 2.0
    energy = m * G * length * (1 - math.cos(amplitude))
    assert theory.orbit_period(energy, m, length, G) == pytest.approx(
        pendulum_theory.period(length, G, amplitude), rel=1e-14
    )


def test_separatrix_time_and_branch():
    length = 1.0
    omega0 = math.sqrt(G / length)
    solution = solve(
        lambda t, y: [y[1], -(omega0**2) * math.sin(y[0])],
        [0.0, 2 * omega0],
        2.0,
        events=lambda t, y: y[0] - 3.0,
    )
    assert solution.t_events[0][0] == pytest.approx(
        theory.separatrix_time(3.0, length, G), rel=1e-9
    )
    q = np.linspace(-3, 3, 7)
    assert theory.pendulum_hamiltonian(
        q, theory.separatrix_momentum(q, 1.0, length, G), 1.0, length, G
    ) == pytest.approx(2 * G * length)


# ---- instantaneous: MuJoCo's accelerations against the equations -------------------------


def _forward(name: str, values: dict, qpos: dict, qvel: dict) -> tuple:
    s = system(name)
    p = s.params(values)
    model = build_model(s, p)
    data = mujoco.MjData(model)
    for joint, value in qpos.items():
        data.joint(joint).qpos = value
    for joint, value in qvel.items():
        data.joint(joint).qvel = value
    mujoco.mj_forward(model, data)
    return model, data, p


@pytest.mark.parametrize("theta", [0.3, 1.0, 2.5])
def test_hoop_acceleration_is_lagranges_equation(theta):
    values = {"radius": 0.4, "mass": 0.05}
    spin = 2.0 * theory.hoop_critical_spin(0.4, G)
    model, data, p = _forward("spinning_hoop", values, {"bead": theta}, {"spin": spin})
    expected = theory.hoop_acceleration(theta, p.radius, p.g, spin)
    assert data.joint("bead").qacc[0] == pytest.approx(expected, rel=1e-9)
    # the sensor pair the lab reads gives the same theta''
    angacc = data.sensor("bead_angacc").data
    axis = data.sensor("hoop_yaxis").data
    assert float(angacc @ axis) == pytest.approx(expected, rel=1e-9)


def test_portrait_accelerations_are_hamiltons_equations():
    model, data, p = _forward(
        "phase_portrait", {"length": 0.7, "mass": 3.0}, {"pivot": 2.2}, {"pivot": 1.3}
    )
    inertia = p.mass * p.length**2
    q_rate, p_rate = theory.hamilton_rates(2.2, inertia * 1.3, p.mass, p.length, p.g)
    assert data.joint("pivot").qvel[0] == pytest.approx(q_rate)
    assert inertia * data.joint("pivot").qacc[0] == pytest.approx(p_rate, rel=1e-9)


def test_chain_mass_matrix_is_constant_and_analytic():
    values = {"m1": 1.5, "m2": 0.7, "m3": 2.2, "k4": 30.0}
    model, data, p = _forward("spring_chain", values, {"q1": 0.05, "q2": -0.03, "q3": 0.02}, {})
    full = np.zeros((3, 3))
    mujoco.mj_fullM(model, data, full)
    assert full == pytest.approx(theory.chain_mass_matrix(np.array([1.5, 0.7, 2.2])), abs=1e-14)
    # the spring forces are K q with the end spring on x3 = q1 + q2 + q3
    stiffness = theory.chain_stiffness_matrix(np.array([p.k1, p.k2, p.k3]), p.k4)
    assert -data.qfrc_passive == pytest.approx(stiffness @ data.qpos, rel=1e-12)


def test_coupled_spring_is_linear_coupling_at_small_angles():
    values = {"spring_stiffness": 3.0, "spring_height": 0.6}
    theta = (1e-5, -2e-5)
    model, data, p = _forward(
        "coupled_pendulums", values, {"left_pivot": theta[0], "right_pivot": theta[1]}, {}
    )
    mass, stiffness = theory.coupled_mass_stiffness(
        p.mass, p.length, p.g, p.spring_stiffness, p.spring_height
    )
    expected = -np.linalg.solve(mass, stiffness @ np.array(theta))
    assert data.qacc == pytest.approx(expected, rel=1e-8)


# ---- simulations against the closed forms, several points ---------------------------------


def test_hoop_points_including_near_the_bifurcation():
    results = compare.run_many(
        system("spinning_hoop"),
        [
            {"spin_ratio": 1.1, "slow_spin_ratio": 0.9},
            {"spin_ratio": 3.0, "slow_spin_ratio": 0.0, "radius": 1.0, "mass": 0.3},
            {"spin_ratio": 1.5, "amplitude": 0.05},  # the amplitude shift enters the tolerance
        ],
    )
    assert_all_pass(results)


def test_hoop_bifurcation_curve_from_a_sweep():
    s = system("spinning_hoop")
    ratios = [1.05, 1.2, 2.0, 4.0]
    results = compare.run_many(s, [{"spin_ratio": r, "periods": 3} for r in ratios])
    for ratio, result in zip(ratios, results, strict=True):
        angle = next(q for q in result.quantities if q.name == "equilibrium_angle")
        assert math.cos(angle.simulated) == pytest.approx(1 / ratio**2, abs=1e-9)


def test_hoop_unstable_bottom_runs_away_as_cosh():
    s = system("spinning_hoop")
    result = compare.run(s)
    p = s.params()
    spin = p.spin_ratio * theory.hoop_critical_spin(p.radius, p.g)
    rate = theory.hoop_bottom_growth_rate(p.radius, p.g, spin)
    traj = result.trajectories[2]
    theta = traj.sensor("theta")
    early = np.abs(theta) < 1e-4  # linear regime: the cubic term is 1e-8 of the linear one
    expected = p.amplitude * np.cosh(rate * traj.time[early])
    # RK4's relative error on an exponential: (lambda h)^5/120 a step, over the t/h steps
    # of the linear regime, lambda t (lambda h)^4/120; x SAFETY
    h = result.timestep
    bound = SAFETY * rate * traj.time[early][-1] * (rate * h) ** 4 / 120
    assert np.max(np.abs(theta[early] / expected - 1)) < bound
    assert np.max(np.abs(theta)) > 1.0  # and then it leaves for the off-axis equilibrium
    assert rate == pytest.approx(math.sqrt(spin**2 - p.g / p.radius))
    with pytest.raises(ValueError):
        theory.hoop_bottom_growth_rate(p.radius, p.g, 0.9 * math.sqrt(p.g / p.radius))


def test_hoop_spin_stays_constant():
    result = compare.run(system("spinning_hoop"))
    for traj in result.trajectories:
        spin = traj.sensor("spin_rate")
        assert np.max(np.abs(spin - spin[0])) <= 1e-9 * max(abs(spin[0]), 1.0)


def test_coupled_pendulums_weak_coupling_nearly_equal_frequencies():
    # coupling k a^2/(m g L) = 2.5e-3: the two frequencies differ by 0.25 %. Separate runs:
    # a batch shares the longest point's step count
    s = system("coupled_pendulums")
    weak = compare.run(s, {"spring_stiffness": 0.1, "beats": 1.5})
    strong = compare.run(s, {"spring_stiffness": 20.0, "spring_height": 0.8, "length": 2.0})
    assert_all_pass([weak, strong])
    omega1, omega2 = weak.quantities[0].simulated, weak.quantities[1].simulated
    assert 0 < omega2 / omega1 - 1 < 3e-3


def test_coupled_in_phase_mode_leaves_the_spring_idle():
    result = compare.run(system("coupled_pendulums"), {"amplitude": 0.2})
    length = result.trajectories[1].sensor("spring_length")  # case 0 is the view's beat
    assert np.max(np.abs(length - 0.5)) < 1e-12


def test_chain_points_including_a_near_degenerate_pair():
    s = system("spring_chain")
    uneven = compare.run(s, {"m1": 2.0, "m2": 0.5, "m3": 1.0, "k1": 300.0, "k2": 50.0, "k3": 120.0})
    # two masses on stiff walls, weakly linked through the middle: w2, w3 1 % apart
    close = compare.run(s, {"k1": 100.0, "k2": 10.0, "k3": 10.0, "k4": 100.0})
    assert_all_pass([uneven, close])
    omegas = [q.simulated for q in close.quantities[:3]]
    assert omegas[2] / omegas[1] - 1 < 0.011


def test_chain_light_mass_frequency_tolerance_follows_the_fits_response():
    """With one mass light (m1 or m2 = 0.01) the fast mode (142 rad/s) decays under RK4 and
    its residual moves the slow mode's fitted frequency: the fit's linearized response
    (_chain_frequency_leaks) is what it moved, so the tolerance is within 20x of the
    error (the end-phase bound it replaced sat 499x and 2363x above it); at m1 = 0.01 the
    leak term is needed: the phase error alone, x SAFETY, would not cover the error."""
    from labs.engine.tolerance import SAFETY, rk4_phase_error
    from labs.lagrange.spring_chain import _chain_modes

    s = system("spring_chain")
    for values in ({"m2": 0.01}, {"m1": 0.01}):
        result = compare.run(s, values)
        slow = next(q for q in result.quantities if q.name == "omega_1")
        assert slow.passed and slow.tolerance < 20 * slow.error, (values, slow)
        phase = rk4_phase_error(float(_chain_modes(s.params(values))[0][0]), result.timestep)
        if "m1" in values:
            assert SAFETY * phase < slow.error, values


def test_chain_ladder_stays_in_rk4s_range():
    """The study's coarsest rung is 4x the default step (the fastest mode's w h = 0.42,
    4 (120e-6)^(1/4)): at the seeded point (tests/test_convergence_points.py) where the
    8x rung (w h = 0.84) read 0.40 against RK4's (w h)^4/120 = 4e-3, the order is 4."""
    s = system("spring_chain")
    seeded = {
        "m1": 0.010731365843523704,
        "m2": 0.16722815024153315,
        "m3": 1.5162523752981998,
        "k1": 140.4823253368227,
        "k2": 20.22701525388717,
        "k3": 790.7055439261145,
        "k4": 0.0,
        "amplitude": 3.3335229609803676e-05,
        "periods": 30.16850694891206,
    }
    assert max(s.convergence.factors) == 4.0
    study = compare.convergence(s, seeded)
    assert study.passed and study.observed_order == pytest.approx(4.0, abs=0.1), study


def test_absorber_points_detuned_and_small_mass_ratio():
    results = compare.run_many(
        system("vibration_absorber"),
        [
            {"forcing_ratio": 0.7},
            {"forcing_ratio": 1.3},
            {"mass_ratio": 0.02, "tuning": 1.0},  # resonances 7 % either side of the tuning
            {"tuning": 1.5, "mass_ratio": 0.5, "forcing_ratio": 1.0},
        ],
    )
    assert_all_pass(results)
    # tuned: the main mass still to 1e-10 of the static deflection
    for result in (results[2], results[3]):
        peak = next(q for q in result.quantities if q.name == "main_peak")
        assert peak.simulated < 1e-10


def test_absorber_response_curve_changes_sign_through_the_tuning():
    s = system("vibration_absorber")
    results = compare.run_many(s, [{"forcing_ratio": r} for r in (0.9, 0.95, 1.05, 1.1)])
    amplitudes = [
        next(q.simulated for q in r.quantities if q.name == "main_amplitude") for r in results
    ]
    # X1 = F0 (k2 - m2 W^2)/D: negative below the tuning, zero at it, positive above
    assert amplitudes[0] < amplitudes[1] < 0 < amplitudes[2] < amplitudes[3]


#: issue 12's hunted point (random_points(vibration_absorber, 2, 928)[0]): a heavy absorber
#: tuned far off, modes at 158.6 and 2209 rad/s; the step set by the upper one
FAR_APART_ABSORBER = {
    "main_mass": 0.020366374033748615,
    "main_stiffness": 1462.1361903712288,
    "mass_ratio": 1.8263670654559736,
    "tuning": 4.880676446858786,
    "forcing_ratio": 0.6873900891020418,
    "shaker_amplitude": 0.013531958347793142,
    "periods": 17.239720169391333,
}


def test_absorber_far_apart_modes_low_resonance_takes_the_fast_modes_decay():
    # the low resonance's error, 1.25e-9, is 47x RK4's own phase error on it, (w h)^4/120
    # (its exact discrete map R(hA) is off by -2.7e-11): the fast mode's RK4 decay leaks
    # into the constant-amplitude fit. The leak term covers it, within 10x
    s = system("vibration_absorber")
    result = compare.run(s, FAR_APART_ABSORBER)
    assert_all_pass([result])
    low = next(q for q in result.quantities if q.name == "resonance_low")
    p = s.params(FAR_APART_ABSORBER)
    own = (
        SAFETY
        * rk4_phase_error(
            theory.absorber_natural_frequencies(*_absorber_system(p)[:4])[0], result.timestep
        )
        + FLOOR
    )
    assert low.error > 2 * own
    assert low.tolerance / 10 < low.error < low.tolerance


def test_absorber_resonance_leak_matches_a_decaying_synthetic_fit():
    # the free case's two modes built in closed form, the upper one shrinking at RK4's
    # rate (w h)^6/(144 h): the fit's bias on the low frequency lies between 0 and twice
    # the phase-averaged first-order estimate (its (1 - cos) factor spans 0..2)
    s = system("vibration_absorber")
    p = s.params(FAR_APART_ABSORBER)
    h, duration = s.timestep(p), s.duration(p)
    low, high = theory.absorber_natural_frequencies(*_absorber_system(p)[:4])
    (lo_shape, hi_shape) = (np.array(m) for m in _free_modes(p))
    t = np.arange(0.0, duration + h / 2, h)
    decay = (high * h) ** 6 / (144 * h)
    x = np.outer(np.cos(low * t), lo_shape) + np.outer(
        np.exp(-decay * t) * np.cos(high * t), hi_shape
    )
    steady = np.outer(np.cos(low * t), lo_shape) + np.outer(np.cos(high * t), hi_shape)
    assert _fit_frequencies(t, steady, 2)[0][0] == pytest.approx(low, rel=1e-13)
    bias = _fit_frequencies(t, x, 2)[0][0] / low - 1
    estimate = _resonance_leak(p, h, 0)
    assert 0.2 * estimate < abs(bias) < 2 * estimate


def test_portrait_points():
    results = compare.run_many(
        system("phase_portrait"),
        [
            {"length": 0.3, "mass": 5.0, "patch_energy": 0.3, "patch_radius": 0.2},
            {"g": 1.6, "periods": 5.0},
        ],
    )
    assert_all_pass(results)


def test_portrait_rk4_drifts_less_than_euler():
    s = system("phase_portrait")
    rk4 = compare.run(s).quantities[0]
    euler = compare.run(s, integrator="Euler").quantities[0]
    assert rk4.name == "contour_deviation"
    assert euler.simulated > 100 * rk4.simulated


def test_enclosed_area_is_spectrally_exact_on_an_ellipse():
    s = 2 * np.pi * np.arange(32) / 32
    q, p = 0.3 + 2.0 * np.cos(s + 0.4), -1.0 + 0.5 * np.sin(s) + 0.2 * np.cos(s)
    # |oint q dp| = 2 pi a (b cos(phi) + c sin(phi)) / 2 for q = a cos(s + phi),
    # p = b sin(s) + c cos(s): exact from 32 points (the polygon's shoelace is not)
    area = _enclosed_area(q, p)
    analytic = abs(np.pi * 2.0 * (0.5 * math.cos(0.4) + 0.2 * math.sin(0.4)))
    assert area == pytest.approx(analytic, rel=1e-13)
    shoelace = 0.5 * abs(np.sum(q * np.roll(p, -1) - np.roll(q, -1) * p))
    assert abs(shoelace / analytic - 1) > 1e-3


# ---- bad parameter combinations ----------------------------------------------------------


def test_bad_combinations_are_refused_with_the_parameter_named():
    with pytest.raises(InputError, match="spring_height"):
        system("coupled_pendulums").params({"spring_height": 1.5, "length": 1.0})
    with pytest.raises(InputError, match="spring_stiffness"):
        system("coupled_pendulums").params({"spring_stiffness": 0.01})
    with pytest.raises(InputError, match="forcing_ratio"):
        low, _ = theory.absorber_natural_frequencies(1.0, 100.0, 0.2, 20.0)
        system("vibration_absorber").params({"forcing_ratio": low / 10})
    with pytest.raises(InputError, match="m1..m3"):
        system("spring_chain").params({"k2": 1.0, "k3": 1.0, "k4": 100.0})
    with pytest.raises(InputError, match="spin_ratio"):
        system("spinning_hoop").params({"spin_ratio": 1.0})
    with pytest.raises(InputError, match="slow_spin_ratio"):
        system("spinning_hoop").params({"slow_spin_ratio": 1.0})


# ---- the closed-form motions the view and report draw ------------------------------------


def test_linear_ghosts_follow_the_simulation_within_rk4s_phase_drift():
    for name in ("spring_chain", "vibration_absorber"):
        s = system(name)
        p = s.params()
        result = compare.run(s)
        traj = result.trajectories[0]
        ghost = s.analytic_qpos(p, traj.time)
        dt = traj.timestep
        fastest = max(q.predicted for q in result.quantities if q.unit == "rad/s")
        # RK4's phase drift w t (w h)^4/120 on the fastest motion, times its size, x10
        size = np.max(np.abs(ghost))
        bound = 10 * size * fastest * traj.time[-1] * (fastest * dt) ** 4 / 120
        assert np.max(np.abs(ghost - traj.qpos)) < bound, name


def test_time_histories_match_their_closed_forms():
    rates = {
        "spinning_hoop": lambda p, r: max(
            q.predicted for q in r.quantities if q.unit in ("rad/s", "1/s")
        ),
        "coupled_pendulums": lambda p, r: r.quantities[1].predicted,
        "phase_portrait": lambda p, r: 2 * math.sqrt(p.g / p.length),
    }
    for name, rate in rates.items():
        s = system(name)
        p = s.params()
        result = compare.run(s)
        omega, dt = rate(p, result), result.timestep
        for label, curve in s.time_history(result.trajectories, p).items():
            scale = np.max(np.abs(curve["predicted"]))
            # RK4's relative drift over the curve, w t (w h)^4/120 (the growth of the
            # hoop's unstable bottom has the same form with lambda for w), x10
            bound = 10 * omega * curve["time"][-1] * (omega * dt) ** 4 / 120
            assert curve["time"].size > 10, (name, label)
            error = np.max(np.abs(curve["simulated"] - curve["predicted"])) / scale
            assert error < bound, (name, label, error, bound)


def test_hoop_finite_amplitude_matches_lindstedt():
    # at amplitude 0.05 rad the measured frequency sits off the small-oscillation one by
    # the Lindstedt shift (to its a^4 terms); at slow_spin_ratio 0.5 the bottom's cubic
    # term vanishes (w^2 = g/(4R)) and the a^4 term is all there is
    s = system("spinning_hoop")
    for slow in (0.5, 0.9):
        result = compare.run(s, {"amplitude": 0.05, "slow_spin_ratio": slow})
        p = s.params({"amplitude": 0.05, "slow_spin_ratio": slow})
        spin = slow * theory.hoop_critical_spin(p.radius, p.g)
        bottom = next(q for q in result.quantities if q.name == "bottom_frequency")
        shift = theory.hoop_amplitude_shift(p.radius, p.g, spin, 0.0, 0.05)
        fourth = theory.hoop_fourth_order_bound(p.radius, p.g, spin, 0.0, 0.05)
        rk4 = 10 * (bottom.predicted * result.timestep) ** 4 / 120 * bottom.predicted
        # the prediction is the small-oscillation frequency plus the shift
        linear = theory.hoop_bottom_frequency(p.radius, p.g, spin)
        assert bottom.predicted == linear + shift
        assert abs(bottom.simulated - bottom.predicted) <= fourth + rk4
        assert bottom.passed


def test_extreme_parameter_points_pass():
    cases = {
        "spring_chain": [{"k4": 1e5}, {"m1": 0.01}, {"k2": 0.1}],
        "coupled_pendulums": [{"mass": 0.01}],  # strong coupling: the beat outruns a swing
        "spinning_hoop": [{"amplitude": 0.2}, {"radius": 5.0, "mass": 10.0}],
    }
    for name, points in cases.items():
        s = system(name)
        assert_all_pass([compare.run(s, point) for point in points])


def test_hoop_study_at_a_finite_amplitude_has_no_floor():
    """At a seeded point (release offset 2.2e-3 rad, spin_ratio 4.93) the off-axis
    frequency's study against the small-oscillation Omega stopped on a floor of -1.39e-6
    (order 3.07 of 4): the Lindstedt shift, -1.19e-6 of Omega, now in the prediction; the
    rungs then read the RK4 errors alone, those of the same point at a negligible release
    (amplitude 1e-5 rad: order 3.877 on both at the default step's ladder, its coarsest pair
    3.70 from RK4's next term). The finest rung's error, where a floor shows, is within 4e-9
    of that release's: 10x the prediction's fourth-order remainder, 3.5e-4 of the shift
    (4e-10); the shift left out would differ by 1.19e-6. (The coarse rungs' RK4 errors
    themselves move with the amplitude, 2e-4 of themselves.)"""
    s = system("spinning_hoop")
    values = {
        "radius": 0.2183,
        "mass": 3.865,
        "g": 1.568,
        "spin_ratio": 4.934,
        "slow_spin_ratio": 0.4426,
        "amplitude": 0.002177,
        "periods": 5.26,
    }
    result = compare.convergence(s, values)
    negligible = compare.convergence(s, {**values, "amplitude": 1e-5})
    assert result.passed, result
    assert abs(result.errors[-1] - negligible.errors[-1]) < 4e-9, (
        result.errors,
        negligible.errors,
    )
