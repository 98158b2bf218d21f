"""The gyrocompass labs (Housner & Hudson 7.14; theory of models 1.8).

Tiers: the closed forms against independent checks (elliptic limits, a scipy solve_ivp of
the azimuth equation, a rotation-matrix Routhian linearized by finite differences),
MuJoCo's accelerations at t = 0 against the reduced equations (tight), the simulations
against the predictions at several points (high latitude, the southern hemisphere, a
slow Earth rate, a large swing), invariants, and refused parameters.
"""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np
import pytest
from sampling import accepted_points, random_points
from scipy import integrate, linalg, special

from analytic import gyrocompass as theory
from labs.catalog import registry
from labs.engine import compare
from labs.engine.build import build_model, initial_states
from labs.engine.errors import InputError
from labs.gyrocompass import common as lab
from labs.gyrocompass import gyrocompass_scaled as scaled
from labs.gyrocompass.pendulous_gyrocompass import PendulousGyrocompass

LAT45 = math.radians(45.0)


def system(name: str):
    return registry().get(name)


# ---- analytic: the horizontal gyro ---------------------------------------------------------


def test_horizontal_period_reduces_to_the_pendulum_integral_without_the_omega_squared_term():
    # kappa = 0 when A_t + B = A_s: gimbal moments (A_s, A_t, A_u) = (0.02, 0.01, 0.01), B 0.01
    gimbal = (0.02, 0.01, 0.01)
    inertia, k0, kappa = theory.horizontal_stiffnesses(2.0, 0.01, gimbal, 0.3, LAT45)
    assert kappa == pytest.approx(0.0, abs=1e-18)
    for amplitude in (0.01, 1.0, 2.5):
        exact = theory.horizontal_period(2.0, 0.01, gimbal, 0.3, LAT45, amplitude)
        k = math.sin(amplitude / 2)
        assert exact == pytest.approx(
            4 * math.sqrt(inertia / k0) * special.ellipk(k * k), rel=1e-12
        )


def test_horizontal_small_amplitude_period_includes_kappa():
    gimbal = (0.01, 0.01, 0.01)
    inertia, k0, kappa = theory.horizontal_stiffnesses(0.5, 0.005, gimbal, 0.5, LAT45)
    assert kappa > 0
    period = theory.horizontal_period(0.5, 0.005, gimbal, 0.5, LAT45, 1e-6)
    assert period == pytest.approx(2 * math.pi * math.sqrt(inertia / (k0 - kappa)), rel=1e-11)
    # and the book's formula is its kappa -> 0, small-amplitude limit
    book = theory.horizontal_period_gyroscopic(0.5, inertia, 0.5, LAT45)
    assert book == pytest.approx(2 * math.pi * math.sqrt(inertia / k0), rel=1e-14)


def test_horizontal_period_against_solve_ivp_of_the_azimuth_equation():
    """I_z phi'' = -K0 sin(phi) + kappa sin(phi) cos(phi), integrated by DOP853; the period
    from the time between the release at rest and the next rest at the far side (x2)."""
    gimbal = (0.004, 0.01, 0.01)
    h, b, omega, lat, amplitude = 0.1, 0.006, 0.6, math.radians(30), 2.2
    inertia, k0, kappa = theory.horizontal_stiffnesses(h, b, gimbal, omega, lat)
    assert kappa > 0.05 * k0  # a strong Omega^2 couple

    def rhs(t, y):
        return [y[1], (-k0 * math.sin(y[0]) + kappa * math.sin(y[0]) * math.cos(y[0])) / inertia]

    def at_rest(t, y):
        return y[1]

    at_rest.direction = 1.0  # phi' crosses 0 upward at the far turning point
    solution = integrate.solve_ivp(
        rhs, (0, 100), [amplitude, 0.0], method="DOP853", rtol=1e-13, atol=1e-15, events=at_rest
    )
    half = solution.t_events[0][0]
    assert 2 * half == pytest.approx(
        theory.horizontal_period(h, b, gimbal, omega, lat, amplitude), rel=1e-9
    )


def test_no_north_at_the_poles():
    with pytest.raises(ValueError, match="poles"):
        theory.horizontal_period_gyroscopic(1.0, 0.01, 0.1, math.pi / 2)
    with pytest.raises(ValueError, match="poles"):
        theory.PendulousCompass(
            spin_momentum=1,
            case_inertias=(0.01, 0.01, 0.01),
            gimbal_inertias=(0.001,) * 3,
            pendulous_moment=0.1,
            g=9.81,
            earth_rate=0.1,
            latitude=-math.pi / 2,
        )


# ---- analytic: the pendulous compass ---------------------------------------------------------


def _compass(
    omega: float,
    lat: float = LAT45,
    spin_momentum: float = 1.0,
    inertia: float = 0.01,
    damping: float = 0.0,
) -> theory.PendulousCompass:
    return theory.PendulousCompass(
        spin_momentum=spin_momentum,
        case_inertias=(inertia, inertia * 1.2, inertia * 0.9),
        gimbal_inertias=(0.002, 0.002, 0.002),
        pendulous_moment=0.1,
        g=9.81,
        earth_rate=omega,
        latitude=lat,
        tilt_damping=damping,
    )


def _routhian_matrices(compass: theory.PendulousCompass, q: np.ndarray, h: float = 1e-4):
    """M, G, K of the same compass from a Routhian written with rotation matrices, not the
    hand-expanded components, linearized by central finite differences at rest at q."""
    c, s = math.cos(compass.latitude), math.sin(compass.latitude)
    earth = compass.Omega * np.array([0.0, c, s])  # in the station's (E, N, U)

    def rotation(axis: int, angle: float) -> np.ndarray:
        r = np.eye(3)
        i, j = [(1, 2), (2, 0), (0, 1)][axis]
        r[i, i] = r[j, j] = math.cos(angle)
        r[i, j], r[j, i] = -math.sin(angle), math.sin(angle)
        return r

    def routhian(x: np.ndarray) -> float:
        phi, theta, phi_rate, theta_rate = x
        gimbal = rotation(2, phi)  # about up
        case = gimbal @ rotation(0, theta)  # then about the gimbal's x (east at phi = 0)
        w_gimbal = gimbal.T @ earth + np.array([0, 0, phi_rate])
        w_case = (
            case.T @ earth
            + rotation(0, theta).T @ np.array([0, 0, phi_rate])
            + np.array([theta_rate, 0, 0])
        )
        # case axes (x: tilt axis, y: spin axis, z: up): J2 about x, J1 about y, J3 about z
        moments = np.array([compass.J[1], compass.J[0], compass.J[2]])
        return (
            0.5 * w_case @ (moments * w_case)
            + compass.H * w_case[1]
            + 0.5 * w_gimbal @ (compass.A * w_gimbal)
            + compass.mgl * math.cos(theta)
        )

    point = np.concatenate([q, [0.0, 0.0]])

    def second(i: int, j: int) -> float:
        e_i, e_j = np.eye(4)[i] * h, np.eye(4)[j] * h
        return (
            routhian(point + e_i + e_j)
            - routhian(point + e_i - e_j)
            - routhian(point - e_i + e_j)
            + routhian(point - e_i - e_j)
        ) / (4 * h * h)

    mass = np.array([[second(2 + i, 2 + j) for j in range(2)] for i in range(2)])
    mixed = np.array([[second(2 + i, j) for j in range(2)] for i in range(2)])  # d2R/dq'_i dq_j
    gyro = mixed - mixed.T
    stiffness = -np.array([[second(i, j) for j in range(2)] for i in range(2)])
    return mass, gyro, stiffness


@pytest.mark.parametrize(
    "omega, lat", [(0.05, LAT45), (0.2, math.radians(80)), (0.3, math.radians(-30))]
)
def test_linearization_against_a_rotation_matrix_routhian(omega, lat):
    compass = _compass(omega, lat)
    mass, gyro, stiffness = compass.linearized()
    q = np.array(compass.equilibrium())
    m_fd, g_fd, k_fd = _routhian_matrices(compass, q)
    assert np.allclose(mass, m_fd, rtol=1e-6, atol=1e-9)
    assert np.allclose(gyro, g_fd, rtol=1e-6, atol=1e-8)
    assert np.allclose(stiffness, k_fd, rtol=1e-5, atol=1e-8)
    state = np.block(
        [
            [np.zeros((2, 2)), np.eye(2)],
            [-np.linalg.solve(m_fd, k_fd), -np.linalg.solve(m_fd, g_fd)],
        ]
    )
    values = linalg.eigvals(state)
    slow = min(v.imag for v in values if v.imag > 0)
    assert 2 * math.pi / slow == pytest.approx(compass.slow_period(), rel=1e-5)


def test_slow_period_tends_to_the_book_as_the_distortion_groups_vanish():
    """The book's T = 2 pi sqrt(H/(m g l Omega cos l)) is the limit Omega cos(l) H/(m g l)
    -> 0 and M_phi m g l / H^2 -> 0; to first order T/T_book = 1 - eps_a/2 + eps_p/2."""
    for omega, spin_momentum in ((1e-4, 10.0), (1e-5, 30.0)):
        compass = _compass(omega, spin_momentum=spin_momentum)
        mass, _, _ = compass.linearized()
        eps_a = omega * math.cos(LAT45) * spin_momentum / compass.mgl
        eps_p = mass[0, 0] * compass.mgl / spin_momentum**2
        first_order = 1 - eps_a / 2 + eps_p / 2
        assert theory.distortion_factor(compass) == pytest.approx(first_order, abs=2e-5)


def test_rest_tilt_tends_to_the_gyroscopic_value():
    compass = _compass(1e-4)
    _, theta = compass.equilibrium()
    assert theta == pytest.approx(
        theory.pendulous_tilt_gyroscopic(1.0, 0.1, 9.81, 1e-4, LAT45), rel=1e-3
    )
    # southern hemisphere: the north end dips
    assert _compass(0.05, math.radians(-40)).equilibrium()[1] < 0


def test_tilt_damping_damps_the_slow_mode_as_the_gyroscopic_limit_says():
    """Gyroscopic limit: phi'' + (c Omega cos l / H) phi' + w^2 phi = 0: sigma = c Omega c/(2H)."""
    c, omega = 0.01, 1e-3
    compass = _compass(omega, spin_momentum=3.0, damping=c)
    assert compass.decay_rate() == pytest.approx(c * omega * math.cos(LAT45) / (2 * 3.0), rel=1e-2)
    assert _compass(0.05).decay_rate() == pytest.approx(0.0, abs=1e-12)


# ---- instantaneous: MuJoCo's accelerations at t = 0 against the reduced equations ---------


def _accelerations(
    name: str, values: dict, joints: dict[str, float], rates: dict[str, float] | None = None
) -> tuple:
    sys_ = system(name)
    p = sys_.params(values)
    model = build_model(sys_, p)
    data = mujoco.MjData(model)
    omega = lab._earth_rate(p)
    data.joint("earth_spin").qvel = omega
    for joint, value in joints.items():
        data.joint(joint).qpos = value
    for joint, value in (rates or {}).items():
        data.joint(joint).qvel = value
    mujoco.mj_forward(model, data)
    return p, data


@pytest.mark.parametrize(
    "lat, phi, transverse",
    [
        (LAT45, 0.7, 0.005),
        (math.radians(80), -1.9, 0.005),
        (math.radians(-20), 2.8, 0.005),
        # B = 30 C: the gimbal carries B - C/2 of it (the rotor keeps C/2), so the Earth
        # rate's term kappa, (Omega cos(lambda))^2 (A_t + B - A_s), reads that split
        (math.radians(30), 1.1, 0.3),
    ],
)
def test_horizontal_azimuth_acceleration_matches_the_reduced_equation(lat, phi, transverse):
    p, data = _accelerations(
        "gyrocompass",
        {"latitude": lat, "rotor_transverse_inertia": transverse},
        {"azimuth": phi},
        {"spin": 50.0},
    )
    # the absolute spin: relative 50 rad/s plus the Earth rate's component on the axis
    spin = 50.0 + lab._earth_rate(p) * math.cos(lat) * math.cos(phi)
    inertia, k0, kappa = theory.horizontal_stiffnesses(
        p.rotor_axial_inertia * spin,
        p.rotor_transverse_inertia,
        (p.gimbal_inertia,) * 3,
        lab._earth_rate(p),
        lat,
    )
    expected = (-k0 * math.sin(phi) + kappa * math.sin(phi) * math.cos(phi)) / inertia
    assert data.joint("azimuth").qacc[0] == pytest.approx(expected, rel=1e-9)
    assert abs(data.joint("earth_spin").qacc[0]) < 1e-10 * lab._earth_rate(p)


@pytest.mark.parametrize(
    "lat, phi, theta",
    [(LAT45, 0.3, 0.2), (math.radians(80), -0.5, 0.4), (math.radians(-35), 1.2, -0.3)],
)
def test_pendulous_accelerations_match_the_reduced_equations(lat, phi, theta):
    """At rest relative to the Earth the gyroscopic terms vanish: M q'' = dU0/dq."""
    p, data = _accelerations(
        "pendulous_gyrocompass", {"latitude": lat}, {"azimuth": phi, "tilt": theta}
    )
    omega = lab._earth_rate(p)
    c, s = math.cos(lat), math.sin(lat)
    along_axis = omega * c * math.cos(phi) * math.cos(theta) + omega * s * math.sin(theta)
    data.joint("spin").qvel = p.spin - along_axis
    mujoco.mj_forward(build_model(system("pendulous_gyrocompass"), p), data)
    compass = lab._compass(p)
    expected = np.linalg.solve(
        compass.mass_matrix(theta), np.real(compass.potential_gradient(phi, theta))
    )
    simulated = np.array([data.joint("azimuth").qacc[0], data.joint("tilt").qacc[0]])
    assert simulated == pytest.approx(expected, rel=1e-8, abs=1e-12 * np.abs(expected).max())


def test_gravity_turned_with_the_earth_points_down_the_station_axis():
    """Model gravity plus the centrifugal field at the station is -g along the station's up
    (the station R out: tests' _Far model, the horizontal gyro's)."""
    sys_ = _Far()
    for lat in (LAT45, math.radians(80), math.radians(-60)):
        p = sys_.params({"latitude": lat})
        model = build_model(sys_, p)
        data = mujoco.MjData(model)
        data.joint("earth_spin").qvel = lab._earth_rate(p)
        mujoco.mj_forward(model, data)
        station = data.body("station")
        position = station.xpos
        centrifugal = lab._earth_rate(p) ** 2 * np.array([position[0], position[1], 0.0])
        apparent = model.opt.gravity + centrifugal
        up = station.xmat.reshape(3, 3)[:, 2]
        assert apparent == pytest.approx(-p.g * up, abs=1e-12 * p.g)


def test_the_local_vertical_on_the_axis_points_down_the_station_axis():
    """The pivot on the Earth's axis: model gravity plus the case's local-vertical force per
    unit mass (its site actuator's gear, in the station's frame as MuJoCo turns it) is -g
    along the station's up, at every latitude sign, with the Earth turned."""
    sys_ = system("pendulous_gyrocompass")
    for lat in (LAT45, math.radians(80), math.radians(-60)):
        p = sys_.params({"latitude": lat})
        model = build_model(sys_, p)
        data = mujoco.MjData(model)
        data.joint("earth_spin").qpos = 0.7
        data.joint("earth_spin").qvel = lab._earth_rate(p)
        mujoco.mj_forward(model, data)
        station = data.body("station")
        assert np.abs(station.xpos).max() == 0.0
        frame = station.xmat.reshape(3, 3)
        force = frame @ model.actuator("local_vertical").gear[:3] * data.actuator_force[0]
        apparent = model.opt.gravity + force / p.case_mass
        assert apparent == pytest.approx(-p.g * frame[:, 2], abs=1e-12 * p.g)


# ---- trajectories: simulation against prediction ------------------------------------------


def _assert_passed(result) -> None:
    failures = [
        (q.name, q.simulated, q.predicted, q.error, q.tolerance)
        for q in result.quantities
        if not q.passed
    ]
    assert not failures, failures


def test_horizontal_gyro_at_several_latitudes_and_amplitudes():
    points = [
        {"latitude": 0.0},
        {"latitude": math.radians(60)},
        {"latitude": math.radians(80)},
        {"latitude": math.radians(-45), "amplitude": 2.0},
        {"earth_rate_scale": 200.0, "amplitude": 0.05},
    ]
    results = compare.run_many(system("gyrocompass"), points)
    for result in results:
        _assert_passed(result)
    periods = {round(r.parameters["latitude"], 6): r.quantities[0].simulated for r in results[:3]}
    # the period grows as 1/sqrt(cos(lambda)) (small Omega^2 terms aside)
    ratio = periods[round(math.radians(80), 6)] / periods[0.0]
    assert ratio == pytest.approx(1 / math.sqrt(math.cos(math.radians(80))), rel=0.02)


@pytest.mark.parametrize(
    "values",
    [
        {"latitude": math.radians(80)},
        {"latitude": math.radians(-30)},
        {"earth_rate_scale": 686.0},  # Omega = 0.05 rad/s
        # far from the gyroscopic limit the phi0^2 coefficient of the period is 1.63/16, not
        # the pendulum's 1/16: the pendulum's law read 3.9e-6 (phi0 = 0.01) and 3.9e-4
        # (phi0 = 0.1) against tolerances of 1.9e-6 and 1.9e-4
        {"spin": 200.0, "pendulous_moment": 1.0},
        {"spin": 200.0, "pendulous_moment": 1.0, "amplitude": 0.1},
    ],
)
def test_pendulous_compass_at_hard_points(values):
    result = compare.run(system("pendulous_gyrocompass"), values)
    _assert_passed(result)
    tilt = {q.name: q.simulated for q in result.quantities}["settled_tilt"]
    assert math.copysign(1.0, tilt) == math.copysign(1.0, values.get("latitude", LAT45))


def test_book_period_is_off_by_the_predicted_distortion():
    result = compare.run(system("pendulous_gyrocompass"), {"earth_rate_scale": 6000.0})
    ratio = {q.name: q for q in result.quantities}["period_over_book"]
    assert ratio.passed and ratio.simulated < 0.95  # the book's period is 8 % long here


def test_damped_compass_settles_on_north_at_high_latitude():
    values = {"latitude": math.radians(80), "tilt_damping": 0.1}
    result = compare.run(system("damped_gyrocompass"), values)
    _assert_passed(result)
    q = {x.name: x for x in result.quantities}
    assert abs(q["settled_azimuth"].simulated) < 1e-6
    assert q["decay_rate"].simulated > 0
    # and the swing has really died down by the end of a long run
    long = compare.run(system("damped_gyrocompass"), {"periods": 12.0, "tilt_damping": 0.3})
    azimuth = long.trajectories[0].sensor("azimuth")
    assert abs(azimuth[-1]) < 0.01 * abs(azimuth[0])


def test_scaled_models_give_one_dimensionless_period_and_the_full_scale_period():
    result = compare.run(system("gyrocompass_scaled"))
    _assert_passed(result)
    q = {x.name: x.simulated for x in result.quantities}
    assert q["raw_spread"] > 1e4 * q["corrected_spread"]  # the correction is what makes it
    assert q["dimensionless_period"] == pytest.approx(2 * math.pi, rel=2e-3)
    assert q["full_scale_period"] / 60 == pytest.approx(84.9, abs=0.1)  # minutes


def test_scaled_models_blurred_by_round_off_are_refused():
    """A seeded point (g = 94 m/s^2, earth_rate_scale 320, a 0.09 mm deep pendulum) put the
    slowest model's station 2.1e8 m from its Earth's axis: round-off read its period 1 %
    off. Refused, naming round-off; the defaults' blur is 6.9e-5 of the distortion."""
    values = {
        "spin": 2923.4521,
        "rotor_axial_inertia": 0.0018,
        "rotor_transverse_inertia": 0.0027,
        "case_mass": 27.6841,
        "pendulous_moment": 0.0025,
        "case_inertia": 2.9327,
        "gimbal_inertia": 0.0001,
        "latitude": 0.2366,
        "g": 93.7976,
        "earth_rate_scale": 320.0317,
        "amplitude": 0.0112,
    }
    with pytest.raises(InputError, match="round-off blurs the models' periods"):
        system("gyrocompass_scaled").params(values)
    system("gyrocompass_scaled").params({**values, "g": 9.81})  # R ten times nearer


# ---- issue 12: the scaled models' rotor about its tree's centre of mass (seed 946) --------

#: accepted_points(gyrocompass_scaled, 2, seed=946)[0], found by the lead's hunt: C = 8.2e-4
#: kg m^2 at w3 = 3874 rad/s, m l = 8.7 kg m on m = 4.3 kg, so the rotor sits d = 1.06 m
#: from its tree's centre of mass (m_r d^2 = 1360 C); 3064 steps. The mean period 1.05e-7
#: against 6.65e-8 and the corrected spread 4.34e-7 against 1.87e-7 with the positions'
#: walk alone
_SCALED_SEED_946 = {
    "spin": 3873.9205214848957,
    "rotor_axial_inertia": 0.000819943997932288,
    "rotor_transverse_inertia": 0.8658421772740383,
    "case_mass": 4.255185210130763,
    "pendulous_moment": 8.718395833964133,
    "case_inertia": 8.485944171396103e-05,
    "gimbal_inertia": 0.011055044293535498,
    "latitude": 1.4126408779417816,
    "g": 0.17089188055308452,
    "earth_rate_scale": 237.38865332828567,
    "amplitude": 0.0071148469442188925,
    "periods": 7.741860853000606,
}


def _scaled_hinge_bias_over_earth_angles(values: dict, count: int, prefix: str) -> np.ndarray:
    """(count, 2): MuJoCo's bias force on the azimuth and tilt hinges of the scaled model
    ``prefix`` (N m) at the run's start, its Earth turned to ``count`` seeded angles: the
    same but for round-off (gravity is along the Earth's axis)."""
    sys_ = system("gyrocompass_scaled")
    p = sys_.params(values)
    model = build_model(sys_, p)
    data = mujoco.MjData(model)
    start = initial_states(sys_, model, p)[0]
    earth = model.jnt_qposadr[model.joint(prefix + "earth_spin").id]
    dofs = [model.jnt_dofadr[model.joint(prefix + hinge).id] for hinge in ("azimuth", "tilt")]
    bias = np.zeros((count, 2))
    for k, angle in enumerate(np.random.default_rng(0).uniform(0, 2 * math.pi, count)):
        mujoco.mj_setState(model, data, start, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        data.qpos[earth] = angle
        mujoco.mj_forward(model, data)
        bias[k] = data.qfrc_bias[dofs]
    return bias


def test_the_rotor_couples_round_off_is_of_its_moment_about_the_trees_centre():
    """MuJoCo takes the rotor's inertia about its tree's centre of mass, d = m l/(m + 4 kg)
    from the rotor's (lab._tree_centre_offset: the compiled model's subtree centre of mass
    against the rotor's), so its couple's terms of size m_r d^2 w3^2 cancel beside C w3^2:
    at _SCALED_SEED_946 the hinges' bias scatters over the Earth's angle by 0.3 eps J w3^2
    on the azimuth, J = C + m_r d^2 = 1360 C (lab._rotor_couple_moment), in proportion to
    w3^2 at a fixed H (J is m_r d^2 there), under ROTOR_COUPLE_RMS."""
    sys_ = system("gyrocompass_scaled")
    p = sys_.params(_SCALED_SEED_946)
    model = build_model(sys_, p)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    for prefix, compass in scaled._copies(p):
        rotor = model.body(prefix + "rotor")
        centre = data.subtree_com[rotor.rootid[0]]
        offset = np.linalg.norm(data.xipos[rotor.id] - centre)
        assert offset == pytest.approx(lab._tree_centre_offset(compass), rel=1e-9)
    moment = lab._rotor_couple_moment(compass)
    assert moment > 1000 * compass.rotor_axial_inertia
    for factor in (1.0, 0.5):
        values = {
            **_SCALED_SEED_946,
            "spin": _SCALED_SEED_946["spin"] * factor,
            "rotor_axial_inertia": _SCALED_SEED_946["rotor_axial_inertia"] / factor,
        }
        couple = lab.EPS * moment * (compass.spin * factor) ** 2
        azimuth = _scaled_hinge_bias_over_earth_angles(values, 200, "n2_").std(axis=0)[0]
        assert 0.2 * couple < azimuth < scaled.ROTOR_COUPLE_RMS * couple, azimuth / couple


def test_a_scaled_point_at_the_rotor_couples_walk_passes():
    """At _SCALED_SEED_946 the models' periods erred by -3.7e-8, -3.6e-7, +7.8e-8 (+9.8e-9,
    +3.8e-7, -2.2e-7 at h/2: at random with the step; 1.0e-7 at most at w3/2 with H held,
    as w3^2): the rotor couple's walk (scaled._couple_walk, 0.09 to 0.80 of it here, 10x
    the positions' walk), which the tolerance missed. It passes at margins 16 (mean) and
    12 (spread)."""
    result = compare.run(system("gyrocompass_scaled"), _SCALED_SEED_946)
    _assert_passed(result)
    quantities = {q.name: q for q in result.quantities}
    mean, spread = quantities["full_scale_period"], quantities["corrected_spread"]
    assert mean.error > 6.65e-8
    assert spread.error > 1.87e-7
    assert mean.tolerance < 30 * mean.error
    assert spread.tolerance < 30 * spread.error


# ---- issue 12: the slowest scaled model's turning points under the start's ripple (958) ----

#: accepted_points(gyrocompass_scaled, 2, seed=958)[1]: the slowest model's nutation is
#: w_n/w_s = 1.9e4 times its swing, which starts at a turning point: the nutation the
#: linear start excites at second order (3e-8 rad/s on the azimuth's rate, RK4-damped in
#: ~10 steps) outgrows the swing's rate w_s^2 phi0 t = 5.0e-7 t rad/s for t < 0.06 s
_SCALED_SEED_958 = {
    "spin": 3411.2303909243037,
    "rotor_axial_inertia": 0.09548278161780456,
    "rotor_transverse_inertia": 0.9806085349162914,
    "case_mass": 5.674652611542,
    "pendulous_moment": 0.08313875222110328,
    "case_inertia": 0.4640786157990534,
    "gimbal_inertia": 0.012877508361110623,
    "latitude": -0.7802192729378892,
    "g": 0.24537700187258835,
    "earth_rate_scale": 543.1637686857538,
    "amplitude": 0.003826715267647412,
    "periods": 1.4231839962987114,
}


def test_a_ripple_beside_a_turning_point_is_one_turning_point():
    """The azimuth's rate at _SCALED_SEED_958's slowest model crossed zero at 0, 0.026,
    0.035, 0.051, 274 and 548 s, x moving 4e-11 to 4.7e-10 rad between the first four
    against swings of 7.65e-3 rad: those are one turning point, and the half period is
    274 s, not the crossings' index slope (102 s: the fit then locked on a 223 s period
    growing at 0.032 1/s, for 548 s). Crossings a swing apart are kept bit for bit."""
    a = 3.83e-3
    turns = np.array([0.0, 0.0255, 0.0352, 0.0506, 273.97, 548.27])
    levels = np.array([a, a + 4.7e-10, a + 4.3e-10, a + 5.7e-10, -a, a])
    merged = lab._ripple_merged(turns, levels)
    assert merged.size == 3
    assert merged[1:].tolist() == [273.97, 548.27]
    assert merged[0] == pytest.approx(np.mean(turns[:4]))
    swings = np.array([0.0, 68.5, 137.1, 205.6])
    alternating = np.array([a, -0.9 * a, 0.8 * a, -0.7 * a])
    assert lab._ripple_merged(swings, alternating) is swings


def test_the_slowest_scaled_model_is_measured_on_its_slow_swing():
    """At _SCALED_SEED_958 the slowest model's period read 223 s for 548 s (the ripple's
    extra turning points, above): the full-scale period and the dimensionless period erred
    by 0.198 against 7.5e-10, the corrected spread read 0.739. With one turning point per
    ripple the three models' periods err by -3.2e-10, +5.1e-10, +1.9e-9, and the mean
    passes at margin 1.10 (6.9e-10 against 7.5e-10)."""
    result = compare.run(system("gyrocompass_scaled"), _SCALED_SEED_958)
    quantities = {q.name: q for q in result.quantities}
    for name in ("full_scale_period", "dimensionless_period"):
        assert quantities[name].passed, (name, quantities[name].error)
    assert quantities["corrected_spread"].error < 1e-8


@pytest.mark.xfail(strict=True, reason="the slowest model's round-off, 5.9x its positions' walk")
def test_the_scaled_seed_958_spread_is_within_its_round_off():
    """Unfinished: at _SCALED_SEED_958, measured on the slow swing, the corrected spread
    reads 2.20e-9 against its tolerance 2.07e-9 (margin 0.94): the slowest model's period
    errs by +1.88e-9, 5.9x its round-off walk (scaled._roundoff_walk, 3.2e-10; SAFETY x the
    walk plus its systematic part 1.5e-10 is 1.73e-9). Round-off, not physics: the
    latitude x (1 + 1e-7) flips every model's error (-1.29e-9 for the slowest), the ripple
    in the fit's model (its nutation columns) or 200 samples cut from the start moves it by
    under 5e-13. At h/2 it read +2.5e-9 (the walk predicts 1/sqrt(2) of it), at twice the
    amplitude 1.16e-9, at twice the periods 9.6e-10: a walk whose size in the positions'
    model (0.08 eps R W, measured up to 1.5x the walk at 15 points) is under-estimated
    here, the slowest model sitting R = 2.4e5 m from its Earth's axis with the pendulum
    l = 1.5 cm deep (eps R/l = 3.6e-9 rad). Not yet derived."""
    result = compare.run(system("gyrocompass_scaled"), _SCALED_SEED_958)
    _assert_passed(result)


def test_scaled_positions_walk_follows_the_azimuths_response():
    """The positions' round-off walk (scaled._positions_walk) is read through the slow
    swing's response to a couple on the azimuth, S_phi, not the book's 1/H. At
    accepted_points(gyrocompass_scaled, 4, seed=8)[0] (m = 80 kg, S_phi H = 0.58 to 1.16)
    the 1/H walk put the tolerances 1096 (mean) and 1810 (spread) times their errors; now 68
    and 119. At seed 9 [0] at h/2 (S_phi H = 32 to 52) a period erred by 2.4 of the 1/H walk
    and the mean passed at a margin of 1.9 (the spread 2.5); now 5.8 and 7.7."""
    sys_ = system("gyrocompass_scaled")
    over_covered = accepted_points(sys_, 4, seed=8)[0]
    result = compare.run(sys_, over_covered)
    _assert_passed(result)
    for quantity in result.quantities:
        if quantity.name in ("full_scale_period", "corrected_spread"):
            assert quantity.tolerance < 150 * quantity.error, quantity.name
    under_covered = accepted_points(sys_, 4, seed=9)[0]
    step = sys_.timestep(sys_.params(under_covered)) / 2
    result = compare.run(sys_, under_covered, timestep=step)
    _assert_passed(result)
    for quantity in result.quantities:
        if quantity.name in ("full_scale_period", "corrected_spread"):
            assert quantity.tolerance > 4 * quantity.error, quantity.name


def test_mocap_like_earth_without_rate_does_not_seek_north():
    """With the Earth's hinge at rest (what a mocap Earth amounts to) the axis stays put."""
    sys_ = system("gyrocompass")
    p = sys_.params()
    model = build_model(sys_, p)
    states = initial_states(sys_, model, p)
    data = mujoco.MjData(model)
    mujoco.mj_setState(model, data, states[0], mujoco.mjtState.mjSTATE_FULLPHYSICS)
    data.joint("earth_spin").qvel = 0.0
    mujoco.mj_forward(model, data)
    assert abs(data.joint("azimuth").qacc[0]) < 1e-12


# ---- refused parameters ------------------------------------------------------------------


def test_bad_combinations_are_refused():
    with pytest.raises(InputError, match="spin"):
        system("gyrocompass").params(
            {"spin": 1.0, "rotor_transverse_inertia": 1.0, "earth_rate_scale": 20000.0}
        )
    with pytest.raises(InputError, match="rotor_axial_inertia"):
        system("gyrocompass").params({"rotor_axial_inertia": 0.5, "rotor_transverse_inertia": 0.1})
    with pytest.raises(InputError, match="latitude"):
        system("pendulous_gyrocompass").params({"latitude": math.radians(89)})
    with pytest.raises(InputError, match="pendulous_moment"):
        system("pendulous_gyrocompass").params({"pendulous_moment": 5.0, "case_mass": 1.0})
    with pytest.raises(InputError, match="overdamps"):
        system("damped_gyrocompass").params({"tilt_damping": 100.0})
    with pytest.raises(InputError, match="tilt_damping"):
        system("damped_gyrocompass").params({"tilt_damping": 1.0})
    with pytest.raises(InputError, match="tilt of"):
        system("pendulous_gyrocompass").params({"spin": 1000.0})
    # the scaled models keep the prototype's rest tilt, 36 deg here: refused as above
    with pytest.raises(InputError, match="tilt of 36"):
        system("gyrocompass_scaled").params({"spin": 5000.0, "pendulous_moment": 1e-4})


def _reduced_rhs(compass: theory.PendulousCompass):
    """The nonlinear reduced equations d/dt(M q' + b) - dR/dq = 0 as a first-order ODE,
    from R's terms (U0's gradient, b, M) by complex-step derivatives: the averaging in
    mean_shift is checked against them, not against itself."""
    J1, _, J3 = compass.J

    def rhs(_t: float, y: np.ndarray) -> np.ndarray:
        q, rate = y[:2], y[2:]
        theta = q[1]
        mass = compass.mass_matrix(theta)
        d_mass = np.zeros((2, 2, 2))  # [k] = dM/dq_k
        d_mass[1, 0, 0] = 2 * (J1 - J3) * math.sin(theta) * math.cos(theta)
        db = compass._complex_step(compass.gyroscopic_vector, q)  # [i, j] = d b_i / d q_j
        dr_dq = (
            np.array([0.5 * rate @ d_mass[k] @ rate for k in range(2)])
            + db.T @ rate
            + np.real(compass.potential_gradient(*q))
        )
        m_dot = d_mass[1] * rate[1]
        acceleration = np.linalg.solve(mass, dr_dq - m_dot @ rate - db @ rate)
        return np.concatenate([rate, acceleration])

    return rhs


def test_mean_shift_is_the_mean_of_the_nonlinear_reduced_swing():
    """The second-order mean tilt (analytic PendulousCompass.mean_shift) against the mean
    of the reduced equations integrated over three slow periods from the slow mode at
    phi0 = 0.01 rad: 1.385e-7 rad, within 1 %. (The window ends where the azimuth turns,
    at the linear period, 6e-6 short of the swing's: the tilt, a quarter period behind,
    crosses its mean there, so the mismatch enters the tilt's mean at second order; the
    azimuth's mean it would move by 6e-8, so the azimuth is not compared.)"""
    p = system("pendulous_gyrocompass").params({})
    compass = lab._compass(p)
    amplitude = 0.01
    t = np.linspace(0, 3 * compass.slow_period(), 20001)
    solution = integrate.solve_ivp(
        _reduced_rhs(compass),
        (0, t[-1]),
        compass.slow_mode_state(amplitude),
        t_eval=t,
        rtol=1e-11,
        atol=1e-14,
    )
    mean_tilt = integrate.trapezoid(solution.y[1], t) / t[-1]
    shift = compass.mean_shift(amplitude)
    rest_tilt = compass.equilibrium()[1]
    assert 1e-7 < abs(shift[1]) < 2e-7
    assert abs(mean_tilt - rest_tilt - shift[1]) < 0.01 * abs(shift[1]), (
        mean_tilt - rest_tilt,
        shift,
    )
    assert abs(shift[0]) < 1e-15
    # twice the amplitude, four times the shift
    assert compass.mean_shift(2 * amplitude)[1] == pytest.approx(4 * shift[1], rel=1e-6)


def test_a_nutation_barely_faster_than_the_swing_is_refused():
    with pytest.raises(InputError, match="nutation .* times faster"):
        system("pendulous_gyrocompass").params({"case_inertia": 10.0})


def test_slow_orbit_is_the_pendulum_in_the_gyroscopic_limit_and_not_beside_it():
    """The harmonic balance's period shift: phi0^2/16 + 11 phi0^4/3072 (7.10) when the
    corrections to the gyroscopic limit vanish (eps_a = Omega cos(lambda) H/(m g l) and
    eps_p = M_phi m g l/H^2 about 1e-4 here), and far from it (spin 200 rad/s, m l = 1 kg m:
    eps's 0.03) 1.63/16, the coefficient a solve_ivp of the reduced equations fitted as the
    lab fits the run (1.018e-3 at phi0 = 0.1)."""
    limit = theory.PendulousCompass(
        spin_momentum=1.0,
        case_inertias=(1e-4, 1e-4, 1e-4),
        gimbal_inertias=(1e-5,) * 3,
        pendulous_moment=0.1,
        g=10.0,
        earth_rate=1e-4,
        latitude=math.radians(45),
    )
    a = 0.1
    shift = limit.slow_period_at(a) / limit.slow_period() - 1
    assert shift == pytest.approx(a**2 / 16 + 11 * a**4 / 3072, rel=2e-3)
    params = system("pendulous_gyrocompass").Params(spin=200.0, pendulous_moment=1.0, amplitude=a)
    far = lab._compass(params)
    shift = far.slow_period_at(a) / far.slow_period() - 1
    assert shift == pytest.approx(1.0178e-3, rel=1e-3)
    assert shift / (a**2 / 16) > 1.6  # the pendulum's law misses it by 63 %


@pytest.mark.parametrize("tilt_damping", [0.0, 31.7])
def test_the_residual_over_many_states_is_the_residual_at_each(tilt_damping):
    """equation_residuals (the harmonic balance's residual at its 4K + 4 points in one pass)
    is equation_residual state by state, to round-off (the same formula on arrays: numpy's
    sine against math's, the 2x2 products written out), at states far from the rest."""
    params = system("pendulous_gyrocompass").Params(spin=200.0, pendulous_moment=1.0)
    compass = lab._compass(dataclasses.replace(params, tilt_damping=tilt_damping))
    rng = np.random.default_rng(7)
    q, rate, acceleration = (rng.normal(size=(2, 20)) for _ in range(3))
    each = [compass.equation_residual(q[:, j], rate[:, j], acceleration[:, j]) for j in range(20)]
    many = compass.equation_residuals(q, rate, acceleration)
    scale = np.abs(np.array(each)).max()
    assert np.abs(many - np.array(each).T).max() <= 8 * np.finfo(float).eps * scale


def test_the_undamped_orbit_is_solved_once_per_point():
    """_undamped_orbit and _omitted_harmonics read one solve of the periodic orbit, which a
    damped point shares with its undamped twin."""
    params = system("pendulous_gyrocompass").Params(amplitude=0.07)
    damped = dataclasses.replace(params, tilt_damping=0.5)
    lab._solved_orbit.cache_clear()
    lab._undamped_orbit(params), lab._omitted_harmonics(params), lab._omitted_harmonics(damped)
    assert lab._solved_orbit.cache_info().misses == 1


@pytest.mark.parametrize("values", [{}, {"spin": 200.0, "pendulous_moment": 1.0, "amplitude": 0.1}])
def test_slow_cubic_coefficient_is_the_orbit_shift_and_mean_without_damping(values):
    """The normal form (PendulousCompass.slow_cubic_coefficient, central differences of the
    reduced equations) against the harmonic balance and the second-order mean, two
    independent routes: undamped, -Im(kappa) phi0^2/w is the orbit's period shift (to
    phi0^2 relative: 7.6e-6 at the defaults, 1.9e-4 at phi0 = 0.1), Re(kappa) vanishes,
    the seen coefficient is kappa itself and h11 phi0^2 is mean_shift."""
    p = system("pendulous_gyrocompass").params(values)
    compass = lab._compass(p)
    s, kappa, seen, h11 = compass.slow_cubic_coefficient()
    a = p.amplitude
    shift = compass.slow_period_at(a) / compass.slow_period() - 1
    assert -kappa.imag * a**2 / s.imag == pytest.approx(shift, rel=3 * a**2)
    assert abs(kappa.real) < 1e-9 * abs(kappa)
    assert seen == pytest.approx(np.array([kappa, kappa]), rel=1e-9)
    mean = compass.mean_shift(a)
    assert h11[1].real * a**2 == pytest.approx(mean[1], rel=1e-6)


#: the damped compass's period failed at these in-range points (random_points(damped, 4,
#: seed)[index] at (70, 3), (169, 2), (325, 3): heavy damping, 1-8 slow periods, 1-12x its
#: tolerance, error independent of the step)
_FORMER_FAILURES = [
    random_points(system("damped_gyrocompass"), 4, seed=seed)[index]
    for seed, index in ((70, 3), (169, 2), (325, 3))
]


def test_tilt_damping_moves_the_cubic_coefficient_far_more_than_the_eigenvalue():
    """At tilt_damping 31.7 N m s/rad (zeta 0.04) the damped swing's frequency shift at its
    start is 22x the undamped orbit's: the old tolerance (twice the undamped shift) failed
    there at 2.6x."""
    p = system("damped_gyrocompass").params(_FORMER_FAILURES[1])
    s, _, seen, _ = lab._compass(p).slow_cubic_coefficient()
    damped = abs(seen[0].imag) * p.amplitude**2 / s.imag
    assert damped > 3 * lab._undamped_orbit(p)[0]


@pytest.mark.parametrize("values", _FORMER_FAILURES)
def test_heavily_damped_points_pass(values):
    result = compare.run(system("damped_gyrocompass"), values)
    _assert_passed(result)


@pytest.mark.parametrize(
    "values", [{}, {"periods": 1.0}, {"tilt_damping": 0.5}, {"amplitude": 0.1}, _FORMER_FAILURES[2]]
)
def test_fit_bias_is_what_the_damped_fit_reads_beside_the_linear_values(values):
    """The fit's error on a damped swing is its least-squares response to the terms its
    model leaves out (lab._fit_bias: the nonlinear drift of the swing's complex rate, the
    second-order mean where it has no d term), to first order in them: measured over
    modelled 0.55 to 1.18 at 13 points (the decay rate and the frequency 1.00), so a
    wrong cubic coefficient or a wrong fit model fails here."""
    damped = system("damped_gyrocompass")
    p = damped.params(values)
    result = compare.run(damped, values)
    q = {x.name: x for x in result.quantities}
    predicted = damped.predict(p)
    d_sigma, d_omega, d_azimuth, d_tilt = lab._fit_bias(p, result.timestep)
    omega = 2 * math.pi / q["period"].simulated - 2 * math.pi / predicted["period"]
    assert omega == pytest.approx(d_omega, rel=0.05)
    sigma = q["decay_rate"].simulated - predicted["decay_rate"]
    assert sigma == pytest.approx(d_sigma, rel=0.05)
    # the centres: where the drift's share is small (one period: 3e-11 rad of tilt), the
    # orbit's 4th harmonic, left out of the model, is as large as it
    tilt = q["settled_tilt"].simulated - predicted["settled_tilt"]
    assert 0.5 < tilt / d_tilt < 2, (tilt, d_tilt)
    azimuth = q["settled_azimuth"].simulated - predicted["settled_azimuth"]
    assert 0.5 < azimuth / d_azimuth < 2, (azimuth, d_azimuth)


class _LinearStart(PendulousGyrocompass):
    """The pendulous compass started on its linear slow mode, as it was before it started
    on the periodic orbit (labs/gyrocompass/common.py: _write_orbit); gyrocompass_scaled's
    copies still start so."""

    def initial_states(self, data, p):
        lab._write_mode(data, p, 0, p.amplitude)
        yield
        lab._write_mode(data, p, 1, lab.NUTATION_AMPLITUDE)
        yield


def test_the_swing_moves_the_nutation_it_excites_by_the_cross_coefficient():
    """PendulousCompass.start_nutation: the start on the linear slow mode excites the
    nutation at second order (1.38e-6 rad of azimuth at phi0 = 0.1 rad) and the swing moves
    its rate by Im(kappa_n) phi0^2 (-2.46e-4 relative). Measured on the MuJoCo run by the
    lab's fit with the nutation's rate set free: -2.52e-4 (RK4's own nutation phase error
    is 4e-6 relative there); the lab's fit, holding the second case's rate, leaves that
    drift out, and lab._fit_bias carries it for a linear start (the scaled models')."""
    from scipy import optimize

    values = {"amplitude": 0.1}
    p = system("pendulous_gyrocompass").params(values)
    s_n, kappa_n, nutation = lab._compass(p).start_nutation(p.amplitude)
    assert abs(nutation[0]) == pytest.approx(1.379e-6, rel=1e-3)
    result = compare.run(_LinearStart(), values)
    slow = result.trajectories[0]
    thin = max(1, slow.time.size // lab.FIT_SAMPLES)
    t, x = slow.time[::thin], slow.sensor("azimuth")[::thin]

    def residual(rates: np.ndarray) -> np.ndarray:
        sigma, omega, nutation_rate = rates
        columns = [np.ones_like(t)]
        for n in (1, 2, 3):
            envelope = np.exp(-n * sigma * t)
            columns += [envelope * np.cos(n * omega * t), envelope * np.sin(n * omega * t)]
        columns += lab._nutation_columns(t, complex(0.0, nutation_rate), sigma, omega)
        design = np.stack(columns, axis=1)
        return design @ np.linalg.lstsq(design, x, rcond=None)[0] - x

    start = [0.0, 2 * math.pi / lab._compass(p).slow_period(), s_n.imag]
    fit = optimize.least_squares(residual, start, x_scale="jac", xtol=1e-15, ftol=1e-15)
    measured = fit.x[2] / s_n.imag - 1
    assert measured == pytest.approx(kappa_n.imag * p.amplitude**2 / s_n.imag, rel=0.05)


# ---- the positions' round-off: the Earth's axis through the pivot ------------------------


class _Far(PendulousGyrocompass):
    """The pendulous compass as it was built before its pivot was put on the Earth's axis
    (labs/gyrocompass/common.py: _place_on_axis, _local_vertical_force): the station
    R = g cos(lambda)/Omega^2 from the axis, the local vertical from the centrifugal field
    there."""

    def edit(self, spec, p):
        lab._place_station(spec, p.latitude, lab._earth_rate(p), p.g)
        lab._edit_compass(spec, p)


@pytest.mark.parametrize("lat, phi, theta", [(LAT45, 0.3, 0.2), (math.radians(-35), 1.2, -0.3)])
def test_the_earth_axis_through_the_pivot_gives_the_same_accelerations(lat, phi, theta):
    """The same dynamics as the station R out (a uniform field in the Earth's frame plus a
    turning about the station): at a state moving relative to the Earth (gyroscopic and
    Coriolis terms in), both models' accelerations agree to the far model's round-off,
    eps R/l of its lever arms, a few roundings deep: 10 eps R/l of the largest (measured
    0.9 and 3.8 eps R/l at R = 173 m and 201 m, l = 0.1 m)."""
    far = _Far()
    values = {"latitude": lat}
    accelerations = []
    for sys_ in (far, system("pendulous_gyrocompass")):
        p = sys_.params(values)
        model = build_model(sys_, p)
        data = mujoco.MjData(model)
        data.joint("earth_spin").qvel = lab._earth_rate(p)
        data.joint("azimuth").qpos, data.joint("tilt").qpos = phi, theta
        data.joint("azimuth").qvel, data.joint("tilt").qvel = 0.03, -0.02
        data.joint("spin").qvel = p.spin
        mujoco.mj_forward(model, data)
        accelerations.append([data.joint(j).qacc[0] for j in ("azimuth", "tilt", "spin")])
    far_, near = np.array(accelerations)
    p = far.params(values)
    radius = p.g * math.cos(lat) / lab._earth_rate(p) ** 2
    roundoff = 10 * np.finfo(float).eps * radius / (p.pendulous_moment / p.case_mass)
    assert np.abs(near - far_).max() <= roundoff * np.abs(far_).max()


def test_the_undamped_point_found_failing_was_the_positions_round_off():
    """tests/test_ranges.py's point (seed 20, index 1, phi0 = 4e-4 rad), a strict xfail
    with the station R out: the slow period's error there is the positions' round-off
    eps R/(l phi0) (R = 36 m from the Earth's
    axis, l = 0.0103 m: 1.9e-9), measured 1.74 of it at the default step (0.3 to 3.1 over
    phi0 1e-4 to 1e-3 and steps 2h to h/4); with the Earth's axis through the pivot the
    same run's error is 8.9e-13 (0.3e-12 to 4.4e-12 over those), under 1/100 of it."""
    far = _Far()
    values = {**random_points(far, 4, seed=20)[1], "tilt_damping": 0.0, "amplitude": 4e-4}
    p = far.params(values)
    bound = lab._position_roundoff(p) * lab._station_radius(p) / lab._positions_radius(p)

    def error(result):
        return next(q.error for q in result.quantities if q.name == "period")

    assert error(compare.run(far, values)) > 0.3 * bound
    assert error(compare.run(system("pendulous_gyrocompass"), values)) < bound / 100


def test_the_first_nutation_rate_reads_the_first_crossings_only():
    """A nutation gone within the first second of a long run (tilt_damping 52.9 at a seeded
    point): the crossings of the mean later on are the slow swing's, seconds apart. The
    mean spacing over the quarter read 5.9 rad/s for a 105.6 rad/s nutation there (and
    Prony's stride, set from it, aliased the rate at one step of the study's ladder); the
    first crossings' median spacing reads the nutation."""
    from labs.gyrocompass.common import _crossing_rate

    t = np.arange(0.0, 550.0, 0.002)
    decay, omega, slow = 3.0, 105.6, 2 * np.pi / 45.8
    nutation_rate = (
        -2e-5 * np.exp(-decay * t) * (decay * np.cos(omega * t) + omega * np.sin(omega * t))
    )
    swing_rate = 1e-6 * slow * np.cos(slow * t)
    rate = _crossing_rate(t, nutation_rate + swing_rate)
    assert rate == pytest.approx(105.6, rel=0.01)


def test_a_nutation_dying_within_two_periods_is_timed_by_its_turning_points():
    """At zeta 0.32 (accepted_points(damped_gyrocompass, 2, seed=952)[1]: sigma 4.82 1/s,
    w 14.07 rad/s, a 6.29 s run) the decaying nutation's net area, A sigma/(sigma^2 + w^2),
    sets the first quarter's mean 2.8e-7 rad off its centre, more than the 2e-5 rad
    nutation keeps after 1.7 periods: the tilt crosses that mean upward once (the run was
    not measured). Its rate crosses zero at the turning points, a period apart whatever
    the centre."""
    from labs.gyrocompass.common import _crossing_rate

    t = np.arange(0.0, 6.29, 0.00704)
    decay, omega = 4.82, 14.07
    tilt = -0.401 + 2e-5 * np.exp(-decay * t) * np.cos(omega * t)
    quarter = t <= t[-1] / 4
    centred = tilt[quarter] - np.mean(tilt[quarter])
    assert np.count_nonzero((centred[:-1] < 0) & (centred[1:] >= 0)) < 2
    tilt_rate = -2e-5 * np.exp(-decay * t) * (decay * np.cos(omega * t) + omega * np.sin(omega * t))
    assert _crossing_rate(t, tilt_rate) == pytest.approx(omega, rel=0.02)


#: accepted_points(damped_gyrocompass, 4, seed=952)[1] and [2] (the former is
#: accepted_points(..., 2, seed=952)[1]): tilt_damping 96.9 and 0.52 N m s/rad, nutation
#: damping ratios 0.32 and 0.39; the tilt crossed the first quarter's mean upward once and
#: the runs ended in "the nutation shows fewer than two oscillations in the run"
_NUTATION_GONE_IN_TWO_PERIODS = accepted_points(system("damped_gyrocompass"), 4, seed=952)[1:3]


@pytest.mark.parametrize("values", _NUTATION_GONE_IN_TWO_PERIODS)
def test_a_nutation_damped_to_a_ratio_near_the_limit_is_measured(values):
    _assert_passed(compare.run(system("damped_gyrocompass"), values))


# ---- the undamped compass's finite swing: the start on its orbit, the run's own clock ------

#: random_points(pendulous_gyrocompass, 4, seed=3)[3] at tilt_damping 0, phi0 = 0.1 rad (a
#: strict xfail of tests/test_ranges.py until the start moved onto the orbit)
_AT_AMPLITUDE = {
    **random_points(system("pendulous_gyrocompass"), 4, seed=3)[3],
    "tilt_damping": 0.0,
    "amplitude": 0.1,
}


def test_a_linear_start_excites_a_nutation_that_moves_the_swing():
    """At (3, 3) with phi0 = 0.1 rad (gimbal_inertia 7.1 kg m^2) the linear mode lacks the
    orbit's second-order tilt, 2.04e-4 rad (its swing's own tilt 4.2e-5): a nutation of
    that size, which moves the swing's rate by a cross coefficient times its square. The
    run started so reads the period 2.87e-9 over the orbit's (26x its tolerance; 2.871e-9
    on an exact solve of the reduced equations, DOP853 at rtol 1e-13, fitted as the run
    is); started on the orbit, 6.96e-11, 0.2 of its tolerance, the 5th harmonic's leakage
    into the fit (lab._omitted_harmonics: -6.97e-11 modelled)."""
    p = system("pendulous_gyrocompass").params(_AT_AMPLITUDE)
    compass, _, orbit = lab._solved_orbit(p)
    lack = compass.slow_mode_state(p.amplitude) - orbit
    assert abs(lack[1]) == pytest.approx(2.04e-4, rel=0.01)

    def period(result):
        return next(q for q in result.quantities if q.name == "period")

    linear = period(compare.run(_LinearStart(), _AT_AMPLITUDE))
    on_orbit = compare.run(system("pendulous_gyrocompass"), _AT_AMPLITUDE)
    _assert_passed(on_orbit)
    assert linear.error == pytest.approx(2.87e-9, rel=0.05)
    assert period(on_orbit).error < linear.error / 20
    d_omega = lab._fit_bias(p, on_orbit.timestep)[1]
    modelled = -d_omega / (2 * math.pi / period(on_orbit).predicted)
    measured = period(on_orbit).simulated / period(on_orbit).predicted - 1
    assert measured == pytest.approx(modelled, rel=0.2)


#: random_points(pendulous_gyrocompass, 2, seed=910)[1] (the lead's hunt): spin 2.58 rad/s,
#: case_inertia 4.4 kg m^2, 12.7 slow periods, 192 580 steps
_LONG_RUN = random_points(system("pendulous_gyrocompass"), 2, seed=910)[1]


def test_a_long_run_is_timed_by_its_steps_not_by_the_running_sum():
    """MuJoCo's recorded time is t += h rounded at every step; over 192 580 steps it drifts
    from k h by about 1e-12 relative, which the slow fit read as the period's error
    (1.49e-12 against a tolerance of 8.9e-14 then, at the default step; +8.8e-12 at h/2).
    On the run's own clock k h (the engine's Trajectory.time since labs/engine/simulate.py
    keeps the clock) the point passes and reads 5.4e-14; the same
    fit on MuJoCo's running sum, rebuilt here as it adds (t += h a step), reads the drift
    again."""
    pendulous = system("pendulous_gyrocompass")
    assert _LONG_RUN["tilt_damping"] == 0.0
    result = compare.run(pendulous, _LONG_RUN)
    _assert_passed(result)
    slow = result.trajectories[0]
    steps = slow.time[0] + slow.timestep * np.arange(slow.time.size)
    assert np.array_equal(slow.time, steps)  # the engine's clock is the step clock
    running = np.cumsum(np.r_[slow.time[0], np.full(slow.time.size - 1, slow.timestep)])
    assert np.abs(running - steps).max() / steps[-1] > 1e-13
    q = {x.name: x for x in result.quantities}
    period = q["period"]
    nutation = complex(0.0, 2 * math.pi / q["nutation_period"].simulated)
    raw = lab._damped_sinusoid_fit(
        running, slow.sensor("azimuth"), slow.sensor("azimuth_rate"), nutation=nutation
    )
    raw_error = abs(2 * math.pi / raw["omega"] / period.predicted - 1)
    assert raw_error > 1e-12
    assert period.error < raw_error / 10


#: random_points(pendulous_gyrocompass, 2, seed=914)[0], the lead's hunt: tilt_damping 16
#: N m s/rad yet the swing decays by sigma T = 9.7e-4 over the run (B/C = 107), so the
#: fit has no d term and its centre read the second-order mean Re(h11) phi0^2 beside the
#: rest: settled_tilt 1.121e-11 rad off at h, h/2, h/4 against a tolerance of 5.5e-14
_HUNT_914 = {
    "spin": 64.94939181316404,
    "rotor_axial_inertia": 0.04112360245468589,
    "rotor_transverse_inertia": 4.398776013692615,
    "case_mass": 59.32863067101757,
    "pendulous_moment": 5.500166786884202,
    "case_inertia": 0.030517571416060374,
    "gimbal_inertia": 0.47313489545764115,
    "latitude": -0.891305491378359,
    "earth_rate_scale": 637.3837118490829,
    "amplitude": 0.001241781660110377,
    "tilt_damping": 16.054365402813065,
    "g": 24.492354480352297,
    "periods": 2.4108605054740564,
}


def _bodies_tilt_couple(p, theta: float) -> tuple[float, float]:
    """(residual, size) of the couple along the tilt hinge (N m) on the case and rotor of
    the MJCF at rest relative to the Earth at tilt theta, azimuth 0, from the bodies alone
    (not the reduced equations): the configuration turns rigidly with the Earth, so the
    hinge's couple is d L/dt - tau = w x L - r x (-m g up) about the pivot, L the case's
    I w + m r x (w x r) (its centre r = -l up the case, its moments those the lab gives
    the body, the rotor's transverse B beyond C/2 carried) plus the rotor's
    (C/2 or B, C, C/2 or B) at the absolute spin w3; size the largest term (round-off)."""
    c, s = math.cos(p.latitude), math.sin(p.latitude)
    omega = lab._earth_rate(p)
    carried = max(0.0, p.rotor_transverse_inertia - p.rotor_axial_inertia / 2)
    own = p.rotor_axial_inertia / 2 if carried else p.rotor_transverse_inertia
    depth = p.pendulous_moment / p.case_mass
    # the case's axes (x tilt hinge, y spin axis, z up) as columns in east-north-up
    axes = np.array(
        [
            [1.0, 0.0, 0.0],
            [0.0, math.cos(theta), math.sin(theta)],
            [0.0, -math.sin(theta), math.cos(theta)],
        ]
    ).T
    w = axes.T @ np.array([0.0, omega * c, omega * s])
    r = np.array([0.0, 0.0, -depth])
    case = np.diag([p.case_inertia + carried, p.case_inertia, p.case_inertia + carried]) @ w
    case = case + p.case_mass * np.cross(r, np.cross(w, r))
    rotor = np.array([own * w[0], p.rotor_axial_inertia * p.spin, own * w[2]])
    turning = np.cross(w, case + rotor)
    weight = np.cross(r, -p.case_mass * p.g * (axes.T @ np.array([0.0, 0.0, 1.0])))
    size = max(np.max(np.abs(np.cross(w, rotor))), np.max(np.abs(weight)), np.max(np.abs(turning)))
    return float(turning[0] - weight[0]), float(size)


@pytest.mark.parametrize("values", [{}, {"tilt_damping": 0.15}, _HUNT_914])
def test_the_rest_tilt_is_the_root_of_the_bodies_equations(values):
    """The reduced equations' rest (with every Omega^2 term: the case's and rotor's
    transverse moments turning with the Earth) is the root of the MJCF bodies' own balance
    on the tilt hinge, to the round-off of that balance: SAFETY eps (largest couple) over
    its stiffness d/d theta (about m g l)."""
    from scipy import optimize

    p = system("pendulous_gyrocompass").params(values)
    _, rest = lab._compass(p).equilibrium()
    root = optimize.brentq(
        lambda theta: _bodies_tilt_couple(p, theta)[0],
        rest - 1e-3 * abs(rest) - 1e-12,
        rest + 1e-3 * abs(rest) + 1e-12,
        xtol=1e-300,
        rtol=8.9e-16,
    )
    _, size = _bodies_tilt_couple(p, rest)
    stiffness = p.pendulous_moment * p.g * math.cos(rest)
    assert abs(root - rest) <= 5 * np.finfo(float).eps * (size / stiffness + abs(rest))


def test_a_slowly_damped_swing_is_centred_on_its_second_order_mean():
    """At the hunt's point (seed 914) the fit has no d term (sigma T < 0.05): its centre
    reads the rest plus Re(h11) phi0^2 (-1.1221e-11 rad of tilt), which the prediction now
    carries; the settled tilt passes at 1.10e-14 against 5.5e-14 where it had failed at
    1.121e-11, and the residual is far below the shift it removes."""
    sys_ = system("pendulous_gyrocompass")
    p = sys_.params(_HUNT_914)
    slow, _ = lab._pendulous_modes(p)
    assert not lab._fit_has_mean_term(-slow.real, sys_.duration(p))
    result = compare.run(sys_, _HUNT_914)
    _assert_passed(result)
    tilt = next(q for q in result.quantities if q.name == "settled_tilt")
    shift = np.real(lab._slow_cubic(p)[3][1]) * p.amplitude**2
    assert abs(shift) > 1e-11
    assert tilt.error < 1e-2 * abs(shift)


# ---- issue 12's three strict xfails of tests/test_ranges.py: MuJoCo's round-off ----------

#: (system, seed, index) of random_points(system, 4, seed)[index] once failing (strict xfails
#: of tests/test_ranges.py FOUND_FAILING), each at MuJoCo's round-off, which the tolerance
#: now carries (labs/gyrocompass/common.py): the weight couple's on the rest tilt
#: (_tilt_weight_roundoff), the positions' walk on the decay rate (_damped_decay_tolerance),
#: the rotor's couple on the decay rate (the same)
_ROUNDOFF_POINTS = [
    ("pendulous_gyrocompass", 1110, 2, "settled_tilt"),
    ("pendulous_gyrocompass", 1240, 0, "decay_rate"),
    ("damped_gyrocompass", 1016, 0, "decay_rate"),
]


@pytest.mark.parametrize(("name", "seed", "index", "quantity"), _ROUNDOFF_POINTS)
def test_a_range_point_at_round_off_passes(name, seed, index, quantity):
    """Each passes, and its once-failing quantity's error is over the tolerance it had then
    (7.2e-18 > 2.07e-18 rad; 8.86e-13 > 3.96e-13 and 6.88e-11 > 5.67e-11 1/s): the new
    term carries it, and the rest of the tolerance is unchanged."""
    sys_ = system(name)
    values = random_points(sys_, 4, seed=seed)[index]
    result = compare.run(sys_, values)
    _assert_passed(result)
    q = next(x for x in result.quantities if x.name == quantity)
    before = {"settled_tilt": 2.07e-18, "decay_rate": 3.96e-13 if seed == 1240 else 5.67e-11}
    assert q.error > before[quantity]
    assert q.tolerance < 200 * q.error


def _rest_tilt_offset(sys_, values: dict, steps: int) -> float:
    """MuJoCo's mean tilt less the reduced equations' rest (rad) over ``steps`` steps of the
    lab's model started at that rest, at the lab's step."""
    p = sys_.params(values)
    model = build_model(sys_, p)
    model.opt.timestep = sys_.timestep(p)
    data = mujoco.MjData(model)
    phi_e, theta_e = lab._equilibrium(p)
    lab._write_state(data, p, np.array([phi_e, theta_e, 0.0, 0.0]))
    tilt = np.empty(steps)
    address = model.jnt_qposadr[model.joint("tilt").id]
    for k in range(steps):
        mujoco.mj_step(model, data)
        tilt[k] = data.qpos[address]
    return float(tilt.mean() - theta_e)


def test_the_rest_tilt_keeps_a_share_of_the_weight_couples_round_off():
    """At random_points(pendulous_gyrocompass, 4, seed=1110)[2] the rotor's couple moves the
    rest by at most eps C w3^2/(m g l) = 1.2e-18 rad, yet MuJoCo's compass started at its
    exact rest sits -0.11 eps (-2.4e-17 rad) off it: the round-off of the weight's couple,
    eps m g l against the tilt's stiffness (lab._tilt_weight_roundoff), whose measured
    share TILT_RESTING_ULPS holds, and which the lab's swing there reads as -7.2e-18."""
    sys_ = system("pendulous_gyrocompass")
    values = random_points(sys_, 4, seed=1110)[2]
    p = sys_.params(values)
    offset = _rest_tilt_offset(sys_, values, 4000)
    share = lab._tilt_weight_roundoff(p)
    assert abs(offset) <= share
    assert abs(offset) > 0.1 * share
    assert share > 20 * lab._tilt_rest_roundoff(p)


# ---- the rotor couple's round-off walk on the settled azimuth (lab._rotor_couple_walk) ----

#: random_points(pendulous_gyrocompass, 4, seed=2052)[1], a strict xfail of
#: tests/test_ranges.py until the walk was in the tolerance: B/C = 22, m g l = 1.2e-4 N m
#: against H Omega = 3.7 N m, 552 216 steps (14 to 20 s of CPU)
_WALK_2052 = random_points(system("pendulous_gyrocompass"), 4, seed=2052)[1]

#: accepted_points(pendulous_gyrocompass, 300, seed=7)[80] and [74], found failing by a
#: search near _WALK_2052 (large B/C, small m g l, undamped): the settled azimuth 5.07e-14
#: and 4.73e-13 rad against 3.61e-14 and 4.57e-13 before the walk's term
_WALK_SEED_7_80 = {
    "spin": 13.405937362290262,
    "rotor_axial_inertia": 0.01211021473129403,
    "rotor_transverse_inertia": 0.9514635277336523,
    "case_mass": 0.06431687957868813,
    "pendulous_moment": 0.0021666056240116625,
    "case_inertia": 0.0007168729614977614,
    "gimbal_inertia": 0.000765474663484566,
    "latitude": -1.4314482703437672,
    "earth_rate_scale": 8523.850644818229,
    "amplitude": 0.0014974699240355332,
    "tilt_damping": 0.0,
    "g": 0.37163992253544004,
    "periods": 5.32637513818555,
}
_WALK_SEED_7_74 = {
    "spin": 86.80441082327704,
    "rotor_axial_inertia": 0.004082988565206197,
    "rotor_transverse_inertia": 6.649857632174922,
    "case_mass": 4.164784843991785,
    "pendulous_moment": 0.0006588732411322069,
    "case_inertia": 1.377582567540575e-05,
    "gimbal_inertia": 0.003606866174975373,
    "latitude": -0.8151965243304395,
    "earth_rate_scale": 845.1028726151877,
    "amplitude": 0.00010321795980292701,
    "tilt_damping": 0.0,
    "g": 0.13948777427616615,
    "periods": 5.583417580510675,
}


def _hinge_couples_at(values: dict, angles: np.ndarray) -> np.ndarray:
    """(len(angles), 2): MuJoCo's net couple M qacc on the azimuth and tilt hinges (N m) at
    the reduced equations' rest, the Earth turned to each of ``angles``: zero but for
    round-off."""
    sys_ = system("pendulous_gyrocompass")
    p = sys_.params(values)
    model = build_model(sys_, p)
    data = mujoco.MjData(model)
    phi_e, theta_e = lab._equilibrium(p)
    lab._write_state(data, p, np.array([phi_e, theta_e, 0.0, 0.0]))
    earth = model.jnt_qposadr[model.joint("earth_spin").id]
    dofs = [model.jnt_dofadr[model.joint(name).id] for name in ("azimuth", "tilt")]
    couples = np.zeros((len(angles), 2))
    force = np.zeros(model.nv)
    for k, angle in enumerate(angles):
        data.qpos[earth] = angle
        mujoco.mj_forward(model, data)
        mujoco.mj_mulM(model, data, force, data.qacc)
        couples[k] = force[dofs]
    return couples


def _hinge_couples_over_earth_angles(values: dict, count: int) -> np.ndarray:
    """:func:`_hinge_couples_at` ``count`` seeded Earth angles."""
    return _hinge_couples_at(values, np.random.default_rng(0).uniform(0, 2 * math.pi, count))


def _earth_rate_harmonic(values: dict, count: int = 1024) -> np.ndarray:
    """F (N m, complex, per hinge): the first harmonic of the hinges' couples at the rest
    over the Earth's angle theta_E, couple = mean + Re(F e^{i theta_E}), from ``count``
    angles evenly spaced."""
    angles = np.arange(count) * 2 * math.pi / count
    return 2 * np.fft.rfft(_hinge_couples_at(values, angles), axis=0)[1] / count


def test_the_rotor_couples_round_off_scatters_with_the_earths_angle():
    """At _WALK_2052 the hinges' couples at the rest scatter over the Earth's angle by 0.31
    to 0.46 eps C w3^2 (lab._rotor_couple_walk; 2000 angles), in proportion to w3 at a
    fixed H, and 1e5 times eps m g l (the weight's round-off, which the positions' walk
    counts): the rotor's couple, random from one RK4 stage to the next. The swing's
    response to it, S, is 343 times the book's 1/H there (the Earth rate's stiffness
    holds the swing), so the walk it drives, not the rest's offset, is the centre's term."""
    p = system("pendulous_gyrocompass").params(_WALK_2052)
    couple = lab.EPS * p.rotor_axial_inertia * p.spin**2
    for factor in (1.0, 4.0):
        values = {
            **_WALK_2052,
            "spin": _WALK_2052["spin"] * factor,
            "rotor_axial_inertia": _WALK_2052["rotor_axial_inertia"] / factor,
        }
        spread = _hinge_couples_over_earth_angles(values, 400).std(axis=0)
        assert np.all(spread > 0.2 * factor * couple), spread / couple
        assert np.all(spread < factor * couple), spread / couple
    assert couple > 1e5 * lab.EPS * p.pendulous_moment * p.g
    assert lab._slow_sensitivity(p) > 300 / (p.rotor_axial_inertia * p.spin)
    dt = system("pendulous_gyrocompass").timestep(p)
    assert lab._rotor_couple_on_centre(p, dt, 0) > 100 * lab._azimuth_rest_roundoff(p)


#: accepted_points(damped_gyrocompass, 4, seed=7)[2] without its tilt damping (the couples
#: at the rest do not see it): m l = 9.9 kg m on m = 19.9 kg, so the rotor sits d = 0.41 m
#: from its tree's centre of mass, J = C + m_r d^2 = 159 C (lab._rotor_couple_moment)
_FAR_ROTOR_SEED_7_2 = {
    "spin": 76.85603375461663,
    "rotor_axial_inertia": 0.0010794129464175985,
    "rotor_transverse_inertia": 0.050695872271057804,
    "case_mass": 19.947557686976925,
    "pendulous_moment": 9.885156818906296,
    "case_inertia": 2.1872598344438736,
    "gimbal_inertia": 0.19298105491474465,
    "latitude": 1.0268377985859556,
    "earth_rate_scale": 194.0893614139062,
    "amplitude": 0.00015269869465386058,
    "g": 34.28386521168295,
    "periods": 3.5531978338758163,
}


def test_the_pendulous_rotor_couples_scatter_is_of_its_moment_about_the_trees_centre():
    """At _FAR_ROTOR_SEED_7_2 (J = 159 C) the azimuth's couple at the rest scatters over
    the Earth's angle by 0.26 and 0.23 eps J w3^2 at w3 and 2 w3 with H held (41 eps C w3^2
    at w3): x4 a doubling of w3, as J w3^2 (J is m_r d^2 there), not x2 as C w3^2 would:
    lab._rotor_couple_walk's couple is eps J w3^2."""
    p = system("pendulous_gyrocompass").params(_FAR_ROTOR_SEED_7_2)
    assert lab._rotor_couple_moment(p) > 100 * p.rotor_axial_inertia
    spreads = []
    for factor in (1.0, 2.0):
        values = {
            **_FAR_ROTOR_SEED_7_2,
            "spin": _FAR_ROTOR_SEED_7_2["spin"] * factor,
            "rotor_axial_inertia": _FAR_ROTOR_SEED_7_2["rotor_axial_inertia"] / factor,
        }
        q = system("pendulous_gyrocompass").params(values)
        couple = lab.EPS * lab._rotor_couple_moment(q) * q.spin**2
        spreads.append(_hinge_couples_over_earth_angles(values, 400).std(axis=0)[0])
        assert 0.15 * couple < spreads[-1] < couple, spreads[-1] / couple
    assert 3.0 < spreads[1] / spreads[0] < 5.0, spreads


@pytest.mark.parametrize(
    ("values", "before"),
    [
        pytest.param(_WALK_SEED_7_80, 3.61e-14, id="seed-7-80"),
        pytest.param(_WALK_SEED_7_74, 4.57e-13, id="seed-7-74"),
        pytest.param(_WALK_2052, 7.26e-15, marks=pytest.mark.slow, id="2052-1"),
    ],
)
def test_a_settled_azimuth_at_the_rotor_couples_walk_passes(values, before):
    """Each passes, its settled azimuth over the tolerance it had before the walk's term
    (random in sign with the start and the step: at _WALK_2052 +8.13e-13, +1.10e-12,
    -2.36e-13 rad at the start's tilt 0, 1, -1 ulps off) and within 10 times of the new
    one (margins 6.5, 7.3, 8.6)."""
    result = compare.run(system("pendulous_gyrocompass"), values)
    _assert_passed(result)
    q = next(x for x in result.quantities if x.name == "settled_azimuth")
    assert q.error > before
    assert q.tolerance < 10 * q.error


#: accepted_points(pendulous_gyrocompass, 300, seed=8)[156], found by the same search near
#: _WALK_2052 (B/C = 28 500, w3 = 567 rad/s, m g l = 0.10 N m, 1070 steps)
_ROTOR_STEADY_SEED_8_156 = {
    "spin": 567.4997419352619,
    "rotor_axial_inertia": 0.00031951809293373604,
    "rotor_transverse_inertia": 9.107588080045575,
    "case_mass": 5.3980256054754285,
    "pendulous_moment": 0.23090667217801134,
    "case_inertia": 1.0626350681305659,
    "gimbal_inertia": 0.0016322172569822424,
    "latitude": -0.9786838903990975,
    "earth_rate_scale": 126.04161595030223,
    "amplitude": 0.00025289740609827906,
    "tilt_damping": 0.0,
    "g": 0.4440255705368415,
    "periods": 1.4414460759275267,
}


def test_a_period_at_the_rotor_couples_steady_part_passes():
    """The period reads 1.22e-8, 1.33e-8, 1.22e-8 over its prediction at h, h/2, h/4
    (steady, not the walk), +5.13e-9 at w3 / 2 with H held (in proportion to w3: the rotor
    couple's steady part). Its tolerance was 8.12e-9, whose rotor-couple term
    5 eps C w3^2/(m g l cos(lambda) phi0) it was 7.7 times: that form assumes the pendulum
    holds the swing, here m g l = 0.10 N m against the azimuth's stiffness 6.9e-4 N m/rad.
    The slow rate's first-order shift under an azimuth couple of eps C w3^2, the whole
    couple in phase with the swing, made it 3.29e-7 (margin 27); its share in phase is the
    round-off's harmonic at the Earth rate, within 1/T of the swing's here
    (lab._rotor_couple_shift: at most 0.6 eps C w3^2 a hinge, 0.45 measured): 2.11e-7,
    margin 17. The undamped decay rate, |s| times the period's tolerance, failed with
    the m g l form (-7.77e-11 against 6.66e-11 1/s): 2.70e-9, now 1.73e-9, margin 22.
    The settled azimuth passes (3.1e-13 against 2.55e-11)."""
    result = compare.run(system("pendulous_gyrocompass"), _ROTOR_STEADY_SEED_8_156)
    _assert_passed(result)
    quantities = {q.name: q for q in result.quantities}
    period, decay = quantities["period"], quantities["decay_rate"]
    assert period.error > 8.12e-9
    assert decay.error > 6.66e-11
    assert period.tolerance < 20 * period.error
    assert decay.tolerance < 25 * decay.error


#: accepted_points(pendulous_gyrocompass, 2, seed=944)[0], found by the lead's hunt
#: (B/C = 171, w3 = 148 rad/s, at the equator, 1 slow period, 17 864 steps): the period
#: 7.62e-11 against 4.55e-11 and the undamped decay rate 1.69e-12 against 1e-12 under the
#: m g l form of the rotor couple's term
_ROTOR_STEADY_SEED_944 = {
    "spin": 148.17662237977018,
    "rotor_axial_inertia": 0.00033258823419327353,
    "rotor_transverse_inertia": 0.056857420039799544,
    "case_mass": 1.3411208649771575,
    "pendulous_moment": 0.6589895143900274,
    "case_inertia": 0.012703536658150678,
    "gimbal_inertia": 1.6782681077524297,
    "latitude": -0.04600908127646042,
    "earth_rate_scale": 229.72571371152674,
    "amplitude": 0.0010101217544407374,
    "tilt_damping": 0.0,
    "g": 5.84655510281127,
    "periods": 1.0222117545179583,
}


def test_a_period_at_the_rotor_couples_steady_part_at_the_equator_passes():
    """The rotor couple's steady part again: the period's error 7.62e-11, 1.8e-10 and
    3.2e-11 at w3, 2 w3 and w3/2 with H held (in proportion to w3), over its old tolerance
    (4.55e-11); with the slow rate's first-order shift it passed at a margin of 66 (the
    whole couple in phase with the swing: 0.015 of it here), with that round-off's
    harmonic at the Earth rate as the fit reads it (lab._rotor_couple_shift) at 42."""
    result = compare.run(system("pendulous_gyrocompass"), _ROTOR_STEADY_SEED_944)
    _assert_passed(result)
    period = next(q for q in result.quantities if q.name == "period")
    assert period.error > 4.55e-11
    assert period.tolerance < 100 * period.error


# ---- the rotor couple's round-off at the Earth's rate (lab._rotor_couple_shift) ----------

#: accepted_points(pendulous_gyrocompass, 4, seed=7)[3]: the swing 10.5 rad of phase off
#: the Earth rate over the run, where a drive at the Earth rate moves the fitted rate by
#: |R| = 0.07 of a steady one
_DETUNED_SEED_7_3 = {
    "spin": 117.0785610948068,
    "rotor_axial_inertia": 0.006834735973506177,
    "rotor_transverse_inertia": 0.0209906778426527,
    "case_mass": 1.438093957598242,
    "pendulous_moment": 0.06513779102530859,
    "case_inertia": 1.9578154204191213e-05,
    "gimbal_inertia": 0.350673434071412,
    "latitude": -0.3063932755638157,
    "earth_rate_scale": 17246.142610634815,
    "amplitude": 0.00010583740917847014,
    "tilt_damping": 0.0,
    "g": 1.9990192415034795,
    "periods": 7.312995782707042,
}


def test_the_rotor_couples_round_off_has_a_harmonic_at_the_earths_rate():
    """At _ROTOR_STEADY_SEED_8_156 the hinges' couples at the rest, over the Earth's angle,
    carry a first harmonic of 0.45 eps C w3^2 on the azimuth and 0.25 on the tilt (a fixed
    vector in space seen from the turning Earth), under lab.ROTOR_COUPLE_HARMONIC, and in
    proportion to w3 at a fixed H (0.49 of the halved couple at w3/2): the rotor's."""
    values = _ROTOR_STEADY_SEED_8_156
    p = system("pendulous_gyrocompass").params(values)
    couple = lab.EPS * p.rotor_axial_inertia * p.spin**2
    harmonic = np.abs(_earth_rate_harmonic(values)) / couple
    assert np.all(harmonic <= lab.ROTOR_COUPLE_HARMONIC), harmonic
    assert harmonic[0] > 0.5 * lab.ROTOR_COUPLE_HARMONIC, harmonic
    halved = {
        **values,
        "spin": values["spin"] / 2,
        "rotor_axial_inertia": values["rotor_axial_inertia"] * 2,
    }
    ratio = abs(_earth_rate_harmonic(halved)[0]) / (harmonic[0] * couple)
    assert 0.4 < ratio < 0.6, ratio


def _with_earth_rate_couple(harmonic: np.ndarray) -> PendulousGyrocompass:
    """The pendulous compass with Re(F e^{i theta_E}) added on its azimuth and tilt hinges
    (F = ``harmonic``, N m; theta_E the Earth's angle): a drive at the Earth rate."""

    class Driven(PendulousGyrocompass):
        def passive_force(self, model, data, p):
            angle = data.qpos[model.jnt_qposadr[model.joint("earth_spin").id]]
            couple = np.real(harmonic * np.exp(1j * angle))
            for name, value in zip(("azimuth", "tilt"), couple, strict=True):
                data.qfrc_passive[model.jnt_dofadr[model.joint(name).id]] += value

    return Driven()


def _earth_rate_period_shift(values: dict, harmonic: np.ndarray) -> float:
    """The period's relative shift under Re(F e^{i theta_E}) on the hinges, the run started
    at the Earth's angle 0 and the swing's turning point: ds = sum over e^{+-i Omega t} of
    (l . F)/phi0 R(kappa) (lab._slow_drive, lab._fitted_rate_of_forcing), -Im(ds)/w."""
    sys_ = system("pendulous_gyrocompass")
    p = sys_.params(values)
    dt = sys_.timestep(p)
    slow, _ = lab._pendulous_modes(p)
    length = lab.default_steps(p, dt) * dt
    drive = lab._slow_drive(p)
    shift = 0j
    for sign, couple in ((1, harmonic), (-1, np.conj(harmonic))):
        kappa = (sign * 1j * lab._earth_rate(p) - slow) * length
        rate = lab._fitted_rate_of_forcing(kappa, -slow.real * length)
        shift += (drive @ couple) / p.amplitude * rate
    return -shift.imag / slow.imag


@pytest.mark.parametrize(
    "values",
    [
        pytest.param(_ROTOR_STEADY_SEED_8_156, id="seed-8-156"),
        pytest.param(_DETUNED_SEED_7_3, id="seed-7-3"),
    ],
)
def test_a_couple_at_the_earths_rate_moves_the_period_as_derived(values):
    """1e4 times the measured harmonic of the rotor couple's round-off, injected as a
    couple at the Earth rate, moves the period by 0.91 and 0.93 of the derived shift
    (lab._fitted_rate_of_forcing: near resonance at seed 8, index 156, (w - Omega) T =
    -1.1; 10.5 rad of phase off it at seed 7, index 3, where a steady drive's shift would
    be 14 times too large)."""
    sys_ = system("pendulous_gyrocompass")
    p = sys_.params(values)
    harmonic = 1e4 * _earth_rate_harmonic(values)
    plain = compare.run(sys_, values)
    driven = compare.run(_with_earth_rate_couple(harmonic), values)
    period = [next(q for q in r.quantities if q.name == "period") for r in (plain, driven)]
    measured = (period[1].simulated - period[0].simulated) / period[0].predicted
    derived = _earth_rate_period_shift(values, harmonic)
    # the drive, not the round-off that changes with it, moves the period
    assert abs(measured) > 100 * lab._rotor_couple_roundoff(p, sys_.timestep(p))
    assert 0.8 < measured / derived < 1.25, (measured, derived)


#: accepted_points(damped_gyrocompass, 4, seed=7)[0]: a swing that decays by e^-6.4 over
#: the run (tilt damping 96 N m s/rad), w3 = 733 rad/s, 80 349 steps
_DECAYING_SEED_7_0 = {
    "spin": 733.2853631118157,
    "rotor_axial_inertia": 0.2121198948772027,
    "rotor_transverse_inertia": 2.157712858758091,
    "case_mass": 30.0605899374028,
    "pendulous_moment": 0.11991017787099985,
    "case_inertia": 6.93781226327378e-05,
    "gimbal_inertia": 0.01700281742488311,
    "latitude": 0.4779181263974388,
    "earth_rate_scale": 2435.3323353377896,
    "amplitude": 0.0002446086419705238,
    "tilt_damping": 95.65510971643464,
    "g": 1.7511808652008876,
    "periods": 3.1733850087408046,
}


def test_a_decaying_swing_at_the_rotor_couples_harmonic_passes():
    """The damped period's error, -7.68e-9 (-3.81e-9 at w3/2 with H held, -7.73e-9 at h/2:
    the rotor couple's, steady), is 3.1 times the former rotor term (S_phi/2) eps C w3^2/
    (phi0 |s|), the whole couple in phase with a swing of constant size, which the
    tolerance covered by 1.66: the drive at the Earth rate outlasts a swing that decays by
    e^-6.4 over the run, and moves its fitted rate by R = 3.9 of a steady drive on a
    steady swing (lab._earth_rate_detuning)."""
    sys_ = system("damped_gyrocompass")
    p = sys_.params(_DECAYING_SEED_7_0)
    result = compare.run(sys_, _DECAYING_SEED_7_0)
    _assert_passed(result)
    period = next(q for q in result.quantities if q.name == "period")
    slow, _ = lab._pendulous_modes(p)
    couple = lab.EPS * p.rotor_axial_inertia * p.spin**2
    former = lab._slow_responses(p)[0] / 2 * couple / (p.amplitude * abs(slow))
    assert period.error > 2 * former
    assert period.tolerance < 10 * period.error
    assert lab._earth_rate_detuning(p, sys_.timestep(p)) > 3


# ---- issue 12: the horizontal compass's needle rotor (accepted_points seed 943) -----------

#: accepted_points(gyrocompass, 2, seed=943)[0]: a rotor with B/C = 5.6e4 (a needle spun
#: about its length) at w3 = 1578 rad/s, 21 600 rad of spin a step at the default 13.7 s
_NEEDLE_ROTOR_POINT = {
    "spin": 1578.319868292322,
    "rotor_axial_inertia": 0.00014075825726080597,
    "rotor_transverse_inertia": 7.8287457593724445,
    "gimbal_inertia": 3.7093043850178535,
    "latitude": 1.056461712937621,
    "earth_rate_scale": 694.9406527912232,
    "amplitude": 0.006300342567491678,
    "g": 46.302191686755016,
    "periods": 12.00503276114337,
}


def test_a_needle_rotor_point_passes():
    """Failed on main a5a47b3: period 1.60e-5 against 5.0e-6, jacobi_drift 2.65e-4 against
    6.6e-5, spin_momentum_drift 2.80e-11 against 6.6e-13. Not the step: at h/2, h/4, h/8,
    h/16 the period's error was 2.7e-6, 4.0e-6, 1.4e-5, 2.0e-6 (RK4's estimate falls 16x a
    halving), the Jacobi drift's 1.2e-4, 2.3e-4, 7.7e-5, 5.6e-5, H's 1.3e-11, 1.1e-11,
    8.6e-12, 5.1e-12. Not the positions' (the same errors with g / 10, / 100). The rotor's
    couple w x (I w) with its transverse moment B on the rotor: its terms of size B w3^2
    cancel, and mujoco.mj_forward over 2000 Earth angles scattered the azimuth's couple by
    0.57 eps B w3^2 (2.5e-9 N m against the swing's K0 phi0 = 3.5e-5 N m, at w3 h = 21 600
    rad a step, B/C = 5.6e4).
    With B - C/2 carried by the gimbal (the pendulous labs' split) the same point reads
    period 9.96e-7 (margin 5.0, RK4's), jacobi_drift 1.60e-6 (41), spin_momentum_drift
    5.00e-12 (6.9, 0.74 of its round-off walk, 0.07 eps C w3^2 a stage along the axis).
    At accuracy 1e-9 and 1e-11 (4053 and 12 816 steps) all pass, margins 10 to 337 (the
    period's at 1e-11 its steady round-off's worst case, 9.2e-9 against 2.8e-11)."""
    result = compare.run(system("gyrocompass"), _NEEDLE_ROTOR_POINT)
    _assert_passed(result)
    quantities = {q.name: q for q in result.quantities}
    # the errors the B w3^2 round-off made are gone, not covered by a wider tolerance
    assert quantities["period"].error < 2e-6
    assert quantities["jacobi_drift"].error < 1e-5
    drift = quantities["spin_momentum_drift"]
    assert drift.error < 1.5e-11
    assert drift.tolerance < 100 * drift.error


#: accepted_points(gyrocompass, 4, seed=109)[1]: B/C = 27, w3 = 819 rad/s, w3 h = 2890 rad a
#: step over 273 steps
_FAST_ROTOR_POINT = {
    "spin": 819.2649363558855,
    "rotor_axial_inertia": 0.00020662946591321044,
    "rotor_transverse_inertia": 0.0056647061558821425,
    "gimbal_inertia": 2.0936709040213337,
    "latitude": 1.1218522928459445,
    "earth_rate_scale": 346.0906538102009,
    "amplitude": 0.007256620310785181,
    "g": 5.771650916668952,
    "periods": 4.545077477055066,
}


def test_a_fast_rotor_points_spin_momentum_walks_within_its_tolerance():
    """Failed on main (spin_momentum_drift 4.22e-13 against 4 eps N = 2.5e-13, found by a
    sweep of accepted_points(gyrocompass, 4, seed=100 to 109)): the rotor couple's round-off
    along the spin axis walks H by about 0.1 x 0.53 eps w3 h a step; it reads 4.15e-13, 0.74
    of that walk over its 273 steps, against 3.04e-12 (margin 7.3)."""
    result = compare.run(system("gyrocompass"), _FAST_ROTOR_POINT)
    _assert_passed(result)
    drift = next(q for q in result.quantities if q.name == "spin_momentum_drift")
    assert drift.error > 2.5e-13  # the old tolerance, 4 eps N, did not hold it
    assert drift.tolerance < 20 * drift.error


def test_the_rotor_couples_steady_part_in_the_jacobi_drift():
    """accepted_points(gyrocompass, 2, seed=20)[0] with C = B/10 (w3 = 2298 rad/s), phi0 =
    1e-3 rad, at accuracy 1e-9 (519 steps): the Jacobi drift 9.8e-8, flat in the step (8.7e-8
    at 1e-11), in proportion to w3 at fixed H, not the positions' (the same at g/100), against
    RK4's 3e-10: the work 2 c0 phi0 of the rotor couple's steady round-off c0, 0.30 of its
    bound eps C w3^2, which E_J leaves out. Its walk alone (x SAFETY, 6.5e-8) did not hold it;
    the tolerance with the bound, 3.9e-7 (margin 4.0)."""
    values = dict(accepted_points(system("gyrocompass"), 2, seed=20)[0])
    values["rotor_axial_inertia"] = values["rotor_transverse_inertia"] / 10
    values["amplitude"] = 1e-3
    result = compare.run(system("gyrocompass"), values, accuracy=1e-9)
    _assert_passed(result)
    jacobi = next(q for q in result.quantities if q.name == "jacobi_drift")
    assert jacobi.error > 5e-8
    assert jacobi.tolerance < 10 * jacobi.error
