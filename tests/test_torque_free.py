"""Torque-free bodies (7.12): the closed forms against independent checks, and the
simulation against them at several parameter points, near-symmetric bodies included."""

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from analytic import torque_free as theory
from labs.engine import compare
from labs.engine.errors import InputError
from labs.engine.extrema import extrema

INERTIA = np.array([1.0, 2.0, 3.0])


def euler_rhs(inertia):
    i1, i2, i3 = inertia

    def rhs(_, w):
        return [
            (i2 - i3) * w[1] * w[2] / i1,
            (i3 - i1) * w[2] * w[0] / i2,
            (i1 - i2) * w[0] * w[1] / i3,
        ]

    return rhs


def rigid_body_rhs(inertia):
    """w (body frame) and the rotation matrix R (body to space), R' = R [w]x."""
    euler = euler_rhs(inertia)

    def rhs(t, y):
        w, rot = y[:3], y[3:].reshape(3, 3)
        cross = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
        return np.concatenate([euler(t, w), (rot @ cross).ravel()])

    return rhs


# ---- analytic -----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "omega0",
    [
        [0.0, 10.0, 0.1],
        [0.1, 10.0, 0.0],
        [0.3, -10.0, -0.2],
        [5.0, 1.0, -0.5],
        [0.5, 1.0, -5.0],
        [2.0, -3.0, -1.0],
        [-3.0, 0.0, 0.01],
    ],
)
def test_exact_solution_matches_solve_ivp(omega0):
    period = theory.flip_period(INERTIA, omega0)
    t = np.linspace(0, 2 * period, 400)
    sol = solve_ivp(
        euler_rhs(INERTIA), (0, t[-1]), omega0, t_eval=t, method="DOP853", rtol=1e-12, atol=1e-12
    )
    # DOP853 at 1e-12 over two periods: about 1e-10 rad/s on w of order 10
    np.testing.assert_allclose(theory.angular_velocity(INERTIA, omega0, t), sol.y.T, atol=1e-8)


def test_exact_solution_keeps_both_integrals_and_is_periodic():
    omega0 = [0.4, 7.0, -0.3]
    period = theory.flip_period(INERTIA, omega0)
    t = np.linspace(0, 3 * period, 300)
    w = theory.angular_velocity(INERTIA, omega0, t)
    energy, momentum = theory.energy(INERTIA, w), theory.momentum_squared(INERTIA, w)
    assert np.ptp(energy) / energy[0] < 1e-13 and np.ptp(momentum) / momentum[0] < 1e-13
    np.testing.assert_allclose(theory.angular_velocity(INERTIA, omega0, t + period), w, atol=1e-9)


def test_flip_period_grows_as_log_of_one_over_the_perturbation():
    # k'^2 = 1 - m is proportional to eps^2, K ~ ln(4/k'): a tenfold smaller eps adds
    # 4 ln(10) / lambda, lambda -> s sqrt((I3 - I2)(I2 - I1)/(I1 I3)) (the linear growth rate)
    s = 10.0
    growth = -theory.linearized_frequency(INERTIA, 2, s)
    assert growth == pytest.approx(s * math.sqrt((3 - 2) * (2 - 1) / (1 * 3)), rel=1e-14)
    gap = theory.flip_period(INERTIA, [0, s, 1e-6 * s]) - theory.flip_period(
        INERTIA, [0, s, 1e-5 * s]
    )
    assert gap == pytest.approx(4 * math.log(10) / growth, rel=1e-8)


def test_max_deviation_tends_to_the_linearized_bound_at_second_order():
    for axis, direction in ((3, [1.0, 0.0, 0.0]), (1, [0.0, 0.0, 1.0])):
        base = np.array([0.0, 0.0, 10.0]) if axis == 3 else np.array([10.0, 0.0, 0.0])
        gaps = []
        for eps in (0.02, 0.01):
            exact = theory.max_axis_deviation(INERTIA, base + 10 * eps * np.array(direction))
            linear = theory.linearized_deviation_bound(INERTIA, axis, eps)
            gaps.append(abs(exact / linear - 1))
        assert gaps[0] < 1e-2
        assert gaps[0] / gaps[1] == pytest.approx(4, rel=0.02)  # O(eps^2)


def test_symmetric_cones_against_a_rigid_body_integration():
    # the body cone rate (I3 - I1)/I1 w3 and the space cone rate |H|/I1, from R' = R [w]x
    i1, i3, w3, wp = 1.0, 1.6, 10.0, 3.0
    inertia = np.array([i1, i1, i3])
    t = np.linspace(0, 2.0, 2001)
    sol = solve_ivp(
        rigid_body_rhs(inertia),
        (0, t[-1]),
        np.concatenate([[wp, 0, w3], np.eye(3).ravel()]),
        t_eval=t,
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
    )
    w = sol.y[:3].T
    rot = sol.y[3:].T.reshape(-1, 3, 3)
    body_angle = np.unwrap(np.arctan2(w[:, 1], w[:, 0]))
    assert np.polyfit(t, body_angle, 1)[0] == pytest.approx(
        theory.body_cone_rate(i1, i3, w3), rel=1e-9
    )
    h = rot[0] @ (inertia * w[0])
    unit = h / np.linalg.norm(h)
    ref = np.cross(unit, [0.0, 1.0, 0.0])
    ref /= np.linalg.norm(ref)
    other = np.cross(unit, ref)
    axis = rot[:, :, 2]
    space_angle = np.unwrap(np.arctan2(axis @ other, axis @ ref))
    assert np.polyfit(t, space_angle, 1)[0] == pytest.approx(
        theory.space_cone_rate(i1, i3, w3, wp), rel=1e-9
    )
    w_space = np.einsum("nij,nj->ni", rot, w)
    angle = np.arccos(w_space @ unit / np.linalg.norm(w_space, axis=1))
    np.testing.assert_allclose(angle, theory.space_cone_angle(i1, i3, w3, wp), atol=1e-9)
    tilt = np.arccos(axis @ unit)
    np.testing.assert_allclose(tilt, theory.nutation_angle(i1, i3, w3, wp), atol=1e-9)


def test_linearized_frequency_signs():
    assert theory.linearized_frequency(INERTIA, 1, 1.0) > 0
    assert theory.linearized_frequency(INERTIA, 3, 1.0) > 0
    assert theory.linearized_frequency(INERTIA, 2, 1.0) < 0  # growth: unstable
    with pytest.raises(ValueError, match="I1 < I2 < I3"):
        theory.flip_period(np.array([2.0, 1.0, 3.0]), [0, 1, 0.1])


# ---- simulation -------------------------------------------------------------------------


def _assert_within(result):
    failed = [
        (q.name, q.simulated, q.predicted, q.error, q.tolerance)
        for q in result.quantities
        if not q.passed
    ]
    assert not failed, failed


@pytest.mark.parametrize(
    "values",
    [
        {},  # oblate (flat) body, the default
        {"inertia_axial": 0.5e-3},  # prolate (long): the body cone turns backwards
        {"inertia_axial": 1.9e-3, "spin": 40.0, "transverse_rate": 1.0},
        {"inertia_axial": 1.06e-3, "periods": 2.0},  # near-spherical, just allowed: slow cone
    ],
)
def test_symmetric_body_cones_measured(registry, values):
    system = registry.get("torque_free_symmetric")
    result = compare.run(system, values)
    _assert_within(result)
    rate = next(q for q in result.quantities if q.name == "body_cone_rate")
    assert math.copysign(1, rate.simulated) == math.copysign(
        1, system.params(values).inertia_axial - 1e-3
    )


def test_symmetric_body_refuses_impossible_and_near_spherical_bodies(registry):
    system = registry.get("torque_free_symmetric")
    with pytest.raises(InputError, match="inertia_axial.*triangle"):
        system.params({"inertia_axial": 2.5e-3})
    with pytest.raises(InputError, match="near-spherical"):
        system.params({"inertia_axial": 1.02e-3})


def test_flip_period_at_several_perturbations_in_one_batch(registry):
    system = registry.get("torque_free_asymmetric")
    points = [{"perturbation": eps} for eps in (0.001, 0.01, 0.1)]
    results = compare.run_many(system, points)
    periods = []
    for result in results:
        _assert_within(result)
        periods.append(next(q.simulated for q in result.quantities if q.name == "flip_period"))
    assert periods[0] > periods[1] > periods[2]  # smaller disturbance, later flip


@pytest.mark.parametrize(
    "values",
    [
        # near-symmetric: I2 close to I1 (axis 1 only marginally stable, large wobble) and
        # I2 close to I3 (axis 3 marginal); the flip is slow in both
        {"inertia_1": 1.0e-3, "inertia_2": 1.02e-3, "inertia_3": 1.8e-3, "flips": 1.0},
        {"inertia_1": 1.0e-3, "inertia_2": 1.78e-3, "inertia_3": 1.8e-3, "flips": 1.0},
        {"spin": 60.0, "perturbation": 0.05},
    ],
)
def test_asymmetric_body_near_symmetric_and_fast(registry, values):
    _assert_within(compare.run(registry.get("torque_free_asymmetric"), values))


def test_stable_axes_stay_near_h_and_the_intermediate_turns_over(registry):
    system = registry.get("torque_free_asymmetric")
    p = system.params()
    result = compare.run(system)
    inertia = np.array([p.inertia_1, p.inertia_2, p.inertia_3])
    measured = {q.name: q.simulated for q in result.quantities}
    # exact largest deviations within O(eps^2) of the linearized bounds (eps = 0.01)
    for name, axis in (("max_deviation_largest", 3), ("max_deviation_smallest", 1)):
        bound = theory.linearized_deviation_bound(inertia, axis, p.perturbation)
        assert measured[name] == pytest.approx(bound, rel=5 * p.perturbation)
        assert measured[name] < 0.05
    # the intermediate axis: axis 2 reverses in space (angle to H from ~0 to ~pi)
    flip = result.trajectories[0]
    w = flip.sensor("omega_body")
    axes = [flip.sensor(f"axis{i}") for i in (1, 2, 3)]
    h = sum(inertia[i] * w[0, i] * axes[i][0] for i in range(3))
    angle = np.arccos(np.clip(axes[1] @ (h / np.linalg.norm(h)), -1, 1))
    assert angle[0] < 0.02 and angle.max() > math.pi - 0.02


def test_simulated_w_follows_the_exact_solution(registry):
    system = registry.get("torque_free_asymmetric")
    p = system.params({"perturbation": 0.05})
    result = compare.run(system, {"perturbation": 0.05})
    inertia = np.array([p.inertia_1, p.inertia_2, p.inertia_3])
    flip = result.trajectories[0]
    exact = theory.angular_velocity(inertia, [0, p.spin, 0.05 * p.spin], flip.time)
    # a phase error of the flip-period tolerance accumulated over the run, times the
    # largest rate of change |w'| <= s * lambda: 2 periods * 5e-7 * 2 pi * s ~ 1e-4 rad/s
    tolerance = (
        2
        * system.quantity("flip_period").tolerance_at(p, result.timestep)
        * p.flips
        * 2
        * math.pi
        * p.spin
    )
    assert np.max(np.abs(flip.sensor("omega_body") - exact)) < tolerance


def test_rk4_keeps_energy_where_euler_does_not(registry):
    system = registry.get("torque_free_asymmetric")
    rk4 = compare.run(system, timestep=1e-3)
    euler = compare.run(system, timestep=1e-3, integrator="Euler")
    drift = {
        r.integrator: next(q.simulated for q in r.quantities if q.name == "energy_drift")
        for r in (rk4, euler)
    }
    assert drift["RK4"] < 1e-9 and drift["Euler"] > 1e-3


def test_asymmetric_body_refuses_bad_moments(registry):
    system = registry.get("torque_free_asymmetric")
    with pytest.raises(InputError, match="ordered"):
        system.params({"inertia_2": 0.5e-3})
    with pytest.raises(InputError, match="inertia_3.*exceeds"):
        system.params({"inertia_3": 2.6e-3})
    with pytest.raises(InputError, match="symmetric"):
        system.params({"inertia_2": 1.0005e-3})


def test_model_has_every_named_element(registry):
    from labs.engine.build import build_model

    for name in ("torque_free_symmetric", "torque_free_asymmetric"):
        system = registry.get(name)
        model = build_model(system, system.params())
        for element in system.named_elements:
            found = False
            for kind in ("body", "joint", "geom", "site", "sensor"):
                try:
                    getattr(model, kind)(element)
                    found = True
                except KeyError:
                    pass
            assert found, element
        # the compiled inertia is what the lab asked for
        expected = [1e-3, 1e-3, 1.6e-3] if name == "torque_free_symmetric" else [1e-3, 1.5e-3, 2e-3]
        np.testing.assert_allclose(model.body("body").inertia, expected)


def test_simulated_attitude_follows_the_exact_free_motion(registry):
    # the ghost's Euler angles about H against the simulated quaternion (up to sign);
    # |dq| ~ half the attitude error, at most the rate tolerance times W t
    system = registry.get("torque_free_symmetric")
    p = system.params()
    result = compare.run(system)
    traj = result.trajectories[0]
    exact = system.analytic_qpos(p, traj.time)
    q = traj.named.qpos["ball"]
    distance = np.minimum(np.linalg.norm(q - exact, axis=1), np.linalg.norm(q + exact, axis=1))
    fastest = (
        theory.space_cone_rate(p.inertia_transverse, p.inertia_axial, p.spin, p.transverse_rate)
        + p.spin
    )
    assert distance[0] < 1e-12
    assert np.all(distance <= result.quantities[0].tolerance * fastest * traj.time + 1e-12)


@pytest.mark.parametrize("name", ["torque_free_symmetric", "torque_free_asymmetric"])
def test_every_body_records_its_view_with_its_overlays(registry, name):
    from labs.view.recording import record_run
    from labs.view.scene import SceneRecorder

    system = registry.get(name)
    recording = record_run(system, compare.run(system), SceneRecorder())
    assert set(recording.overlays) == {o.name for o in system.overlays}


def test_angular_acceleration_at_an_instant_is_eulers(registry):
    # instantaneous tier: with no moment, qacc of the ball joint (body frame) is Euler's
    # I w' = -w x I w, for any attitude and w
    import mujoco

    from labs.engine.build import build_model

    system = registry.get("torque_free_asymmetric")
    model = build_model(system, system.params())
    data = mujoco.MjData(model)
    inertia = model.body("body").inertia.copy()
    rng = np.random.default_rng(5)
    for _ in range(5):
        quat = rng.normal(size=4)
        data.joint("ball").qpos = quat / np.linalg.norm(quat)
        data.joint("ball").qvel = rng.normal(size=3) * 10
        mujoco.mj_forward(model, data)
        w = data.joint("ball").qvel.copy()
        expected = -np.cross(w, inertia * w) / inertia
        np.testing.assert_allclose(
            data.joint("ball").qacc, expected, rtol=1e-10, atol=1e-12 * np.abs(expected).max()
        )


def test_symmetric_default_step_meets_its_accuracy_target(registry):
    """The symmetric body's default step meets 1e-6 on the body-cone rate's estimate
    (lambda h)^4/120, where W h stays at most 0.2: at the defaults the estimate sets it
    and the rate is 2.5e-7 off (0.25 of the target); a fast slender body (spin 300 rad/s,
    I3 = 0.2 I1) is held by W h = 0.2 instead, below the target."""
    from labs.torque_free.torque_free_symmetric import LARGEST_WH, _symmetric_fastest

    system = registry.get("torque_free_symmetric")
    for values in ({}, {"spin": 300.0, "inertia_axial": 2e-4}):
        result = compare.run(system, values)
        rate = next(q for q in result.quantities if q.name == "body_cone_rate")
        assert rate.passed and rate.error <= 1e-6, (values, rate.error)
        fastest = _symmetric_fastest(system.params(values))
        assert result.timestep * fastest <= LARGEST_WH * (1 + 1e-12)
    default = compare.run(system)
    rate = next(q for q in default.quantities if q.name == "body_cone_rate")
    assert 0.1e-6 < rate.error


#: the lead's hunt point (random_points(torque_free_symmetric, 2, seed=917)[1]): a slender
#: body (I3/I1 = 5.4e-4) spinning at 0.158 rad/s about its axis while tumbling at 346 rad/s;
#: the body-cone rate was 3.65e-9 off against a tolerance collapsed to FLOOR (1e-10)
SLENDER_TUMBLE = {
    "inertia_transverse": 1.3789610018420217,
    "inertia_axial": 0.000748055531999069,
    "spin": 0.1579329932803413,
    "transverse_rate": 346.20743831527886,
    "periods": 6.827216715402404,
}


@pytest.mark.slow
def test_slender_tumbling_body_passes_with_the_axial_walk(registry):
    """The hunt point itself (470 k steps, 4.7 s of CPU): every quantity passes; the
    body-cone rate's tolerance is now the walk's (9e-8), not FLOOR."""
    result = compare.run(registry.get("torque_free_symmetric"), SLENDER_TUMBLE)
    _assert_within(result)
    rate = next(q for q in result.quantities if q.name == "body_cone_rate")
    assert rate.error > 1e-9 and rate.tolerance < 1e-6


def test_body_cone_rate_tolerance_covers_and_is_near_its_round_off_walk(registry):
    """One body-cone period of the hunt point (69 k steps): started 1-ulp apart in w
    (w1, w3), the runs' body-cone rates spread by w3's round-off walk, 1e-9 to 6e-9; every
    one passes, and the tolerance is within 20x of the spread's rms (the error is a random
    walk: a single run may land near 0, the rms over starts may not)."""
    system = registry.get("torque_free_symmetric")
    p = system.params({**SLENDER_TUMBLE, "periods": 1.0})
    rate, errors = _one_ulp_starts(system, p, "body_cone_rate", (0, 2))  # w1, w3
    rms = math.sqrt(sum(e * e for e in errors) / len(errors))
    assert rate.tolerance < 20 * rms, (rate.tolerance, errors)


def test_axial_rounding_a_step_is_the_walks_step(registry):
    """w3's change a step, which is its rounding alone (exact: 0), at the hunt point's first
    20 k steps and at the sampled slender point's: the rms is BALL_AXIAL_ROUNDING x
    RK4_STAGE_WEIGHT of eps |w| |H| h/I3 to within 7 % (0.955 and 0.973 of it here; 0.140
    to 0.147 of eps |w| |H| h/I3 over 10 whole runs, against 0.148), the steps uncorrelated
    (a walk: the lag-1 correlation under 0.05) and their mean within 4 standard errors of 0
    (not the shared sign of a linear round-off)."""
    import mujoco

    from labs.engine.tolerance import BALL_AXIAL_ROUNDING, EPS, RK4_STAGE_WEIGHT

    system = registry.get("torque_free_symmetric")
    for values in (SLENDER_TUMBLE, SLENDER_ANGLE):
        p = system.params(values)
        point = compare._prepare(system, p, None, None, None)
        model, nq = point.model, point.model.nq
        data = mujoco.MjData(model)
        data.qpos[:] = point.states[0, 1 : 1 + nq]
        data.qvel[:] = point.states[0, 1 + nq : 1 + nq + model.nv]
        w3 = [data.qvel[2]]
        for _ in range(20_000):
            mujoco.mj_step(model, data)
            w3.append(data.qvel[2])
        i1, i3 = p.inertia_transverse, p.inertia_axial
        momentum = math.hypot(i1 * p.transverse_rate, i3 * p.spin)
        unit = EPS * math.hypot(p.spin, p.transverse_rate) * momentum * point.timestep / i3
        steps = np.diff(w3) / unit
        rms = math.sqrt(np.mean(steps**2))
        assert 0.93 < rms / (BALL_AXIAL_ROUNDING * RK4_STAGE_WEIGHT) < 1.0, rms
        assert abs(np.corrcoef(steps[:-1], steps[1:])[0, 1]) < 0.05
        assert abs(steps.mean()) < 4 * rms / math.sqrt(steps.size)


def _one_ulp_starts(system, p, name: str, columns: tuple[int, int]):
    """``name``'s last result and its errors over four runs of ``p``: started as prepared,
    then with 1, 2 and 3 of the angular-velocity components ``columns`` (alternating, of
    qvel) moved one ulp up; each run must pass."""
    point = compare._prepare(system, p, None, None, None)
    nq = point.model.nq
    points = []
    for k in range(4):
        states = point.states.copy()
        for j in range(k):
            index = 1 + nq + columns[j % 2]
            states[0, index] = np.nextafter(states[0, index], 1e9)
        points.append(dataclasses.replace(point, states=states))
    errors = []
    for trajectories in compare.simulate_points(system, points):
        measured, predicted = system.measure(trajectories, p), system.predict(p)
        (quantity,) = (
            q
            for q in compare._compare(system, p, point.timestep, measured, predicted)
            if q.name == name
        )
        assert quantity.passed, (quantity.error, quantity.tolerance)
        errors.append(quantity.error)
    return quantity, errors


#: the lead's hunt point (random_points(torque_free_symmetric, 2, seed=922)[1]): a slender
#: body (I3/I1 = 0.0089) tumbling at 0.362 rad/s about a spin of 1.38 rad/s; the space-cone
#: rate was 5.10e-5 off against a tolerance of 4.78e-5 (its h^4 terms alone): the error is
#: RK4's amplitude loss of w_perp slowing phi' (30-31x per halving of h, h^5)
SLENDER_SLOW = {
    "inertia_transverse": 0.370643912018447,
    "inertia_axial": 0.003296697627331694,
    "spin": 1.3785327737405006,
    "transverse_rate": 0.3621149254980957,
    "periods": 47.28909975126339,
}


def test_slender_body_space_cone_rate_carries_the_amplitude_loss(registry):
    """The hunt point passes, and the space-cone rate's tolerance stays within 10x of its
    error (5.7x: the amplitude-loss term sin^2(theta) N (lambda h)^6/288 is 4.89e-5 of the
    estimate's 5.85e-5), at the default step and at half of it (h^5: 1.67e-6 off)."""
    system = registry.get("torque_free_symmetric")
    step = system.timestep(system.params(SLENDER_SLOW))
    for timestep in (None, step / 2):
        result = compare.run(system, SLENDER_SLOW, timestep=timestep)
        _assert_within(result)
        (rate,) = (q for q in result.quantities if q.name == "space_cone_rate")
        assert rate.tolerance < 10 * rate.error, (timestep, rate.error, rate.tolerance)


#: found by accepted_points(torque_free_symmetric, 40, seed=3)[0] (tests/sampling.py): a
#: body still more slender (I3/I1 = 7.4e-6) at w3 = 0.115, w_perp = 18.9 rad/s, 49 body-cone
#: periods (253 k steps): the body-cone angle read 3.05e-10 rad against FLOOR (1e-10), w3's
#: round-off walk (the body-cone rate's 5.4e-8) times sin(2 beta)/2 = 6.1e-3
SLENDER_ANGLE = {
    "inertia_transverse": 6.22575225714589,
    "inertia_axial": 4.5763448121488615e-05,
    "spin": 0.11493009124855452,
    "transverse_rate": 18.945858303365682,
    "periods": 48.9089718948318,
}


@pytest.mark.parametrize("periods", [pytest.param(48.9089718948318, marks=pytest.mark.slow), 8.0])
def test_slender_body_cone_angle_follows_the_axial_walk(registry, periods):
    """The sampled point (slow: 253 k steps) and 8 of its periods (41 k steps): the
    body-cone angle passes, and its error is sin(2 beta)/2 of the body-cone rate's (both
    w3's walk, within a factor 3: the angle is a mean over the run, the rate a fit)."""
    system = registry.get("torque_free_symmetric")
    values = {**SLENDER_ANGLE, "periods": periods}
    result = compare.run(system, values)
    _assert_within(result)
    quantities = {q.name: q for q in result.quantities}
    p = system.params(values)
    half_sine = p.transverse_rate * p.spin / (p.transverse_rate**2 + p.spin**2)
    ratio = quantities["body_cone_angle"].error / (half_sine * quantities["body_cone_rate"].error)
    assert 1 / 3 < ratio < 3, ratio


#: in-range points of torque_free_asymmetric found failing by sampling (seeds 3001-3400 of
#: random_points, the three moments sorted, 9 of 400 draws a body), both near-symmetric
#: about I2 = I3; each passes now, at its cause. 3020: the momentum drift, RK4's (16.1x
#: per halving, 2.2e-5), was 7.4x the estimate (S h)^4/120 at the spin: each fast passage
#: over the flip turns H by about 10 (lambda h)^4/120, and the passages' errors add up as
#: they turn about H with the body by psi/2 = 0.71 rad a passage (2.88 passages' worth);
#: the estimate counts both (_momentum_estimates: 0.49 of it now). 3076: the flip period
#: was off by round-off (8.7e-9, 3.2e-10, 1.9e-8, 4.9e-9 at h, 0.7 h, 0.5 h, 0.25 h: not
#: h^4) against 5.4e-9: the period is set by delta = M^2 - 2 T I2, tiny there (I2/I3 =
#: 0.9978, eps = 1.9e-4), whose round-off walk the tolerance now carries (_flip_walk)
ASYMMETRIC_SAMPLED_POINTS = {
    "momentum_drift": {
        "inertia_1": 0.0009595151586060996,
        "inertia_2": 0.008255049647404552,
        "inertia_3": 0.008931888026950933,
        "spin": 4.234265836981305,
        "perturbation": 0.0067457495729860385,
        "flips": 19.22200533354935,
    },
    "flip_period": {
        "inertia_1": 0.001131258870002232,
        "inertia_2": 0.002616078906915388,
        "inertia_3": 0.0026218090740480083,
        "spin": 124.90929327963221,
        "perturbation": 0.00019056743587219158,
        "flips": 10.199735290514797,
    },
}


@pytest.mark.parametrize("name", sorted(ASYMMETRIC_SAMPLED_POINTS))
def test_asymmetric_sampled_points_pass(registry, name):
    result = compare.run(registry.get("torque_free_asymmetric"), ASYMMETRIC_SAMPLED_POINTS[name])
    _assert_within(result)
    (quantity,) = (q for q in result.quantities if q.name == name)
    # not passing by a tolerance blown up for the point: within 30x of its error (the flip
    # period's is one draw of a round-off walk of rms 2.8e-8, 8x under its tolerance)
    assert quantity.tolerance < 30 * quantity.error, (quantity.error, quantity.tolerance)


def test_momentum_drift_adds_up_over_the_passages(registry):
    """At the momentum point H's error is made in the fast passages over the flip (each
    leaves a step in it) and adds up as the passages turn about H: after one period it is
    2 cos(psi/4) = 1.88 times the first passage's (the second is the first turned by
    psi/2 about H), and the run's largest is more than one period's, as _passage_sum
    says (2.88 passages' worth there); the drift falls as h^4 (16x per halving)."""
    from labs.torque_free.common import _momentum_world
    from labs.torque_free.torque_free_asymmetric import _flip_periods, _passage_sum

    system = registry.get("torque_free_asymmetric")
    values = ASYMMETRIC_SAMPLED_POINTS["momentum_drift"]
    p = system.params(values)
    inertia = np.array([p.inertia_1, p.inertia_2, p.inertia_3])
    drifts = []
    for factor in (1.0, 0.5):
        result = compare.run(system, values, timestep=factor * compare.run(system, values).timestep)
        flip = result.trajectories[0]
        momentum = _momentum_world(flip, inertia)
        drift = np.linalg.norm(momentum - momentum[0], axis=1) / np.linalg.norm(momentum[0])
        drifts.append(drift.max())
        if factor == 1.0:
            period = int(round(_flip_periods(p)[0] / result.timestep))
            before = drift[: period // 8].max()  # the first passage is at a quarter period
            assert before < 0.1 * drift[period // 2]
            assert 1.5 < drift[period] / drift[period // 2] < 2.1
            assert drift.max() > 1.5 * drift[period]
            assert 2.6 < _passage_sum(p, flip.time[-1]) < 3.2
    assert 14 < drifts[0] / drifts[1] < 18  # RK4's h^4


def test_precession_per_period_against_a_rigid_body_integration():
    """The body's turn about H over one period (analytic.torque_free.precession_per_period)
    against R' = R [w]x integrated with DOP853: the attitude after T is the start's turned
    about H by that angle (mod 2 pi), near the intermediate axis and about a stable one."""
    for omega0 in ([0.0, 10.0, 0.1], [10.0, 0.5, 1.0], [1.0, 0.3, 10.0]):
        period = theory.flip_period(INERTIA, omega0)
        sol = solve_ivp(
            rigid_body_rhs(INERTIA),
            (0, period),
            np.concatenate([omega0, np.eye(3).ravel()]),
            method="DOP853",
            rtol=1e-12,
            atol=1e-12,
        )
        rot = sol.y[3:, -1].reshape(3, 3)
        h = INERTIA * np.asarray(omega0)
        unit = h / np.linalg.norm(h)
        # the attitude after T is Rot(unit, psi) (R0 = identity): its angle about unit
        np.testing.assert_allclose(sol.y[:3, -1], omega0, atol=1e-8)
        axis = np.array([1.0, 0.0, 0.0]) - unit[0] * unit
        turned = rot @ axis
        angle = math.atan2(np.cross(axis, turned) @ unit, axis @ turned)
        psi = theory.precession_per_period(INERTIA, omega0)
        assert math.remainder(psi - angle, 2 * math.pi) == pytest.approx(0, abs=1e-8)


def test_delta_rounding_an_evaluation_is_the_flip_walks(registry):
    """At the flip point over 3 flips (6.3 k steps): MuJoCo's qacc against Euler's
    equations in long double on the same w, the rounding of delta' = sum 2 I_i (I_i - I2)
    w_i w_i' (exactly 0) has the rms DELTA_ROUNDING eps f_rms to within 10 % (0.309 there,
    0.294 to 0.309 over 4 whole runs), f = 2 |w| |H| sum |(I_i - I2) w_i|."""
    import mujoco

    from labs.engine.tolerance import EPS
    from labs.torque_free.torque_free_asymmetric import DELTA_ROUNDING, _asymmetric_inertia

    system = registry.get("torque_free_asymmetric")
    p = system.params({**ASYMMETRIC_SAMPLED_POINTS["flip_period"], "flips": 3.0})
    point = compare._prepare(system, p, None, None, None)
    model, nq = point.model, point.model.nq
    data = mujoco.MjData(model)
    data.qpos[:] = point.states[0, 1 : 1 + nq]
    data.qvel[:] = point.states[0, 1 + nq : 1 + nq + model.nv]
    inertia = np.array(_asymmetric_inertia(p), dtype=np.longdouble)
    gap = inertia - inertia[1]
    rounding, scale = [], []
    for _ in range(point.nstep):
        mujoco.mj_forward(model, data)
        w = np.array(data.qvel[:3], dtype=np.longdouble)
        euler = np.array(
            [
                (inertia[1] - inertia[2]) * w[1] * w[2] / inertia[0],
                (inertia[2] - inertia[0]) * w[2] * w[0] / inertia[1],
                (inertia[0] - inertia[1]) * w[0] * w[1] / inertia[2],
            ]
        )
        error = np.array(data.qacc[:3], dtype=np.longdouble) - euler
        rounding.append(float(np.sum(2 * inertia * gap * w * error)))
        speed, momentum = np.linalg.norm(w), np.linalg.norm(inertia * w)
        scale.append(float(2 * speed * momentum * np.sum(np.abs(gap * w))))
        mujoco.mj_step(model, data)
    ratio = math.sqrt(np.mean(np.square(rounding)) / np.mean(np.square(scale))) / EPS
    assert 0.9 < ratio / DELTA_ROUNDING < 1.0, ratio


def test_flip_period_tolerance_covers_and_is_near_its_round_off_walk(registry):
    """At the flip point (I2/I3 = 0.9978, eps = 1.9e-4: 21 k steps) runs started 1 ulp
    apart in w2 or w3 spread the flip period by round-off, not by the step (RK4's part is
    1.1e-9): every one passes, the spread is more than 5x RK4's part, and the tolerance is
    within 20x of the spread's rms."""
    from labs.torque_free.torque_free_asymmetric import _flip_rate

    system = registry.get("torque_free_asymmetric")
    p = system.params(ASYMMETRIC_SAMPLED_POINTS["flip_period"])
    period, errors = _one_ulp_starts(system, p, "flip_period", (1, 2))  # w2, w3
    point = compare._prepare(system, p, None, None, None)
    rms = math.sqrt(sum(e * e for e in errors) / len(errors))
    assert rms > 5 * (_flip_rate(p) * point.timestep) ** 4 / 120, errors
    assert period.tolerance < 20 * rms, (period.tolerance, errors)


@pytest.mark.parametrize(
    "values",
    [{}, {"spin": 60.0, "perturbation": 0.05}, {"inertia_2": 1.78e-3, "inertia_3": 1.8e-3}],
)
def test_asymmetric_measurement_of_the_stacked_cases_is_each_cases_own(registry, values):
    """The three cases measured at once (their sensors stacked, labs.torque_free.common
    ``_case_sensors``) give, bit for bit, the numbers of each case's own helpers
    (``_momentum_world``, ``_invariant_drifts``, the angle with ``np.cross``)."""
    from labs.torque_free import common

    system = registry.get("torque_free_asymmetric")
    trajectories = compare.run(system, values).trajectories
    p = system.params(values)
    inertia = np.array([p.inertia_1, p.inertia_2, p.inertia_3])
    measured = system.measure(trajectories, p)
    momenta = [common._momentum_world(tr, inertia) for tr in trajectories]
    deviations = []
    for traj, momentum, axis in (
        (trajectories[1], momenta[1], 3),
        (trajectories[2], momenta[2], 1),
    ):
        vectors = traj.sensor(f"axis{axis}")
        unit = momentum[0] / np.linalg.norm(momentum[0])
        angle = np.arctan2(np.linalg.norm(np.cross(vectors, unit), axis=1), vectors @ unit)
        assert np.array_equal(common._angle_between(vectors, momentum[0]), angle)
        deviations.append(float(np.mean(extrema(traj.time, angle)[1])))
    drifts = np.array(
        [
            common._invariant_drifts(tr, inertia, h)
            for tr, h in zip(trajectories, momenta, strict=True)
        ]
    )
    assert measured["max_deviation_largest"] == deviations[0]
    assert measured["max_deviation_smallest"] == deviations[1]
    assert measured["energy_drift"] == float(drifts[:, 0].max())
    assert measured["momentum_drift"] == float(drifts[:, 1].max())
