"""A thrown pair on a spring (6.1-6.4): the centre of mass flies the parabola.

Tiers: analytic (the steady turning radius balances spring and centrifugal pull, the
radial frequency against the linearized equation, the parabola, the energy and moment of
momentum of the throw); instantaneous (the written state: centre of mass, its velocity,
the relative energy and H read back from MuJoCo's sensors); simulation (several points
within their derived tolerances, the momentum's RK4 order, a spring attached off the
centre of mass would move it off the parabola; the close pass at the centrifugal barrier
and the drifts' estimates against the simulated drifts); refusals.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
from scipy import integrate

from analytic import thrown_pair as theory
from labs.catalog import registry
from labs.engine import compare
from labs.engine.build import build_model
from labs.engine.errors import InputError
from labs.engine.tolerance import FLOOR, SAFETY
from labs.particle_systems.thrown_pair import _drift_estimates

SYSTEM = registry().get("thrown_pair")


def test_turning_radius_balances_the_spring_and_the_centrifugal_pull():
    m1, m2, k, l0, h = 1.0, 2.0, 200.0, 0.5, 1.21
    mu = theory.reduced_mass(m1, m2)
    r = theory.turning_radius(m1, m2, k, l0, h)
    w = h / (mu * r**2)
    assert k * (r - l0) == pytest.approx(mu * w**2 * r, rel=1e-12)
    assert theory.turning_radius(m1, m2, k, l0, 0.0) == l0


def test_radial_frequency_against_the_equation_of_the_separation():
    # mu r'' = H^2/(mu r^3) - k (r - l0): a small push off r_e, period from DOP853
    m1, m2, k, l0, h = 1.0, 2.0, 200.0, 0.5, 1.21
    mu = theory.reduced_mass(m1, m2)
    r_e = theory.turning_radius(m1, m2, k, l0, h)

    def rhs(t, y):
        return [y[1], (h**2 / (mu * y[0] ** 3) - k * (y[0] - l0)) / mu]

    def up(t, y):
        return y[0] - r_e

    up.direction = 1
    solution = integrate.solve_ivp(
        rhs, (0, 2), [r_e - 1e-6, 0.0], method="DOP853", rtol=1e-12, atol=1e-16, events=up
    )
    period = np.diff(solution.t_events[0]).mean()
    omega = theory.radial_frequency(m1, m2, k, r_e, h)
    assert 2 * math.pi / period == pytest.approx(omega, rel=1e-8)


#: the lead's hunt point (903, 1): a swing of 1.12 r_e that passes the centre at 0.021 m
CLOSE_PASS = (0.22318890031879196, 5.132753896517266, 318.76167425420897, 0.20828447889064497)


@pytest.mark.parametrize(
    ("args", "d0", "spin"),
    [((1.0, 2.0, 200.0, 0.5), 0.55, 6.0), (CLOSE_PASS, 0.44465460070212626, 0.5885554186347286)],
    ids=["defaults", "close_pass"],
)
def test_closest_approach_against_the_equation_of_the_separation(args, d0, spin):
    # mu r'' = H^2/(mu r^3) - k (r - l0) from d0 at rest radially: the inner turning point
    m1, m2, k, l0 = args
    mu = theory.reduced_mass(m1, m2)
    h = theory.spin_momentum(m1, m2, d0, spin)

    def rhs(t, y):
        return [y[1], (h**2 / (mu * y[0] ** 3) - k * (y[0] - l0)) / mu]

    def turning(t, y):
        return y[1]

    turning.direction = 1  # inward to outward: the closest approach
    solution = integrate.solve_ivp(
        rhs, (0, 1), [d0, 0.0], method="DOP853", rtol=1e-12, atol=1e-15, events=turning
    )
    inner = solution.y_events[0][0, 0]
    assert theory.closest_approach(m1, m2, k, l0, d0, spin) == pytest.approx(inner, rel=1e-8)


def test_parabola_and_flight_time():
    t = np.array([0.0, theory.flight_time(8.0, math.pi / 3, 9.81)])
    r = theory.centre_of_mass(np.array([0.0, 0.0, 1.0]), 8.0, math.pi / 3, 9.81, t)
    assert r[1, 2] == pytest.approx(1.0, abs=1e-12)  # back at the launch height
    assert r[1, 0] == pytest.approx(64 * math.sin(2 * math.pi / 3) / 9.81, rel=1e-12)


def test_the_written_throw_reads_back_from_the_sensors():
    p = SYSTEM.params()
    model = build_model(SYSTEM, p)
    data = mujoco.MjData(model)
    next(iter(SYSTEM.initial_states(data, p)))
    mujoco.mj_forward(model, data)
    com = data.sensor("centre_of_mass").data
    np.testing.assert_allclose(com, [0.0, 0.0, 1.0], atol=1e-15)
    np.testing.assert_allclose(
        data.sensor("centre_velocity").data, theory.launch_velocity(8.0, math.pi / 3), atol=1e-14
    )
    assert data.sensor("separation").data[0] == pytest.approx(0.55, rel=1e-14)
    # the relative motion's energy: the turning pair at d0 plus the stretched spring
    v_cm = data.sensor("centre_velocity").data
    ke_rel = sum(
        0.5 * m * np.sum((data.sensor(f"{n}_vel").data - v_cm) ** 2)
        for n, m in (("first", 1.0), ("second", 2.0))
    )
    expected = theory.relative_energy(1.0, 2.0, 200.0, 0.5, 0.55, 6.0)
    assert ke_rel + 0.5 * 200.0 * 0.05**2 == pytest.approx(expected, rel=1e-14)


POINTS = [
    {},
    {"spin": 0.0},
    {"stretch": 0.0},
    {"stretch": 0.3, "angle": 1.5},
    {"stiffness": 2000.0, "mass1": 0.1, "mass2": 10.0},
    {"stiffness": 10.0, "spin": 0.7, "mass1": 10.0, "mass2": 10.0, "speed": 30.0},
]


@pytest.mark.parametrize(
    "values", POINTS, ids=lambda v: ",".join(f"{k}={x:g}" for k, x in v.items()) or "defaults"
)
def test_simulation_within_the_derived_tolerances(values):
    result = compare.run(SYSTEM, values)
    failed = [(q.name, q.error, q.tolerance) for q in result.graded if not q.passed]
    assert not failed


#: the lead's hunt point, random_points(thrown_pair, 4, seed=903)[1] (was a strict xfail in
#: tests/test_ranges.py): d0 = 0.445 m against r_e = 0.21 m, a swing of 1.12 r_e through
#: the centrifugal barrier at 0.021 m, turning there at 266 rad/s. At the step chosen on
#: the radial vibration alone (0.00269 s, w h = 0.71 at the barrier: the pass took one to
#: five steps) the energy read 7.5x and H 1.4x over the tolerances from the linear
#: vibration's RK4 error; the default step now meets the target on the turning at the
#: barrier (w h = 0.105, 1980 steps)
CLOSE_PASS_POINT = {
    "mass1": 0.22318890031879196,
    "mass2": 5.132753896517266,
    "stiffness": 318.76167425420897,
    "natural_length": 0.20828447889064497,
    "speed": 3.028898864453416,
    "angle": 1.0450208959187304,
    "spin": 0.5885554186347286,
    "stretch": 0.23637012181148132,
    "g": 6.737710236424623,
}
#: the drift estimates leave out the global error times the local error's gradient (the
#: steps taken from the exact orbit's states, not the simulated ones): a relative share of
#: the order of the drift itself and of the phase it lost, measured 0.1 % to 1 % (the
#: close pass's H at accuracy 1e-5, drift 6e-4); 5 % holds it and still fails a drift
#: that the estimate misreads by one part in twenty
ESTIMATE_MISS = 0.05
DRIFTS = ("relative_energy_drift", "spin_momentum_drift")


#: the step chosen on the radial vibration alone at the close pass (its default before)
VIBRATION_STEP = 0.002692102586285231


@pytest.mark.parametrize(
    "how",
    [{"accuracy": 1e-5}, {}, {"accuracy": 1e-8}, {"timestep": VIBRATION_STEP}],
    ids=["accuracy-1e-5", "default", "accuracy-1e-8", "vibration-step"],
)
def test_the_close_pass_within_its_tolerances(how):
    result = compare.run(SYSTEM, CLOSE_PASS_POINT, **how)
    failed = [(q.name, q.error, q.tolerance) for q in result.graded if not q.passed]
    assert not failed
    # and tight: SAFETY x an estimate that reads the drift, so within 2 SAFETY of it
    ratios = {q.name: q.tolerance / q.error for q in result.quantities if q.name in DRIFTS}
    assert all(ratio <= 2 * SAFETY for ratio in ratios.values()), ratios


@pytest.mark.parametrize(
    "values",
    [{}, CLOSE_PASS_POINT, {"stiffness": 2000.0, "mass1": 0.1, "mass2": 10.0}, {"stretch": 0.0}],
    ids=["defaults", "close_pass", "stiff", "at_rest_radially"],
)
def test_the_drift_estimates_read_the_simulated_drifts(values):
    # the tolerance over SAFETY, less the floor, is RK4's local changes summed along the
    # exact orbit: the simulated drift itself, to ESTIMATE_MISS
    result = compare.run(SYSTEM, values)
    for q in result.quantities:
        if q.name in DRIFTS:
            estimate = (q.tolerance - FLOOR) / SAFETY
            assert q.error == pytest.approx(estimate, rel=ESTIMATE_MISS), (q.name, q.error)


#: a long flight (reach 1130 m) of a slowly spinning pair: read at accuracy 1e-13 (176 k
#: steps) its E and H carry the round-off of the masses' world coordinates, which the
#: separation and the relative velocity inherit (thrown_pair._coordinate_walk): E read
#: 4.3e-10 and H 3.6e-10 against 1.6e-10 before, RK4's part 1.2e-11 and 7.8e-13
LONG_FLIGHT = {"g": 1.0, "speed": 30.0, "angle": 0.785, "spin": 0.05}


def test_a_long_flight_read_finely_carries_its_coordinates_round_off():
    """About 2 s of CPU."""
    result = compare.run(SYSTEM, LONG_FLIGHT, accuracy=1e-13)
    p = SYSTEM.params(LONG_FLIGHT)
    estimates = dict(zip(DRIFTS, _drift_estimates(p, result.timestep, result.steps), strict=True))
    for q in result.quantities:
        if q.name in DRIFTS:
            assert q.passed, (q.name, q.error, q.tolerance)
            # round-off, not RK4's drift: that is under a tenth of the error
            assert estimates[q.name] < 0.1 * q.error, (q.name, estimates[q.name], q.error)
            # and the walk is tight: its draws spread 4x (0.05 to 0.2 of it), so the
            # tolerance within 8 SAFETY of the error (E 6.5x, H 21x here)
            assert q.tolerance < 8 * SAFETY * q.error, (q.name, q.error, q.tolerance)


def test_the_pair_really_vibrates_and_spins_while_the_centre_flies_straight():
    result = compare.run(SYSTEM)
    traj = result.trajectories[0]
    separation = traj.sensor("separation")
    # the spring stretches and relaxes by centimetres around its turning radius
    assert np.ptp(separation) > 0.02
    # and the line of the pair turns: more than a full turn over the flight
    axis = traj.sensor("first_pos") - traj.sensor("second_pos")
    angle = np.unwrap(np.arctan2(axis[:, 2], axis[:, 0]))
    assert abs(angle[-1] - angle[0]) > 2 * math.pi
    # each mass alone leaves the parabola by centimetres; the centre of mass by 1e-13 m
    path = next(q for q in result.quantities if q.name == "centre_of_mass_path")
    assert path.simulated < 1e-12


def test_momentum_drift_converges_at_rk4s_amplitude_order():
    study = compare.convergence(SYSTEM)
    assert study.observed_order == pytest.approx(5.0, abs=0.3)


def test_an_external_force_on_one_mass_moves_the_centre_off_the_parabola():
    # the check can fail: half the first mass's weight held up (gravcomp 0.5, a force
    # m1 g/2 at its centre) is an external force: the centre of mass falls slower by
    # m1 g/(2 M) = 1.6 m/s^2 and leaves the parabola by metres
    class Heavier(type(SYSTEM)):
        def edit(self, spec, p):
            super().edit(spec, p)
            spec.body("first").gravcomp = 0.5

    heavier = Heavier.__new__(Heavier)
    result = compare.run(heavier)
    path = next(q for q in result.quantities if q.name == "centre_of_mass_path")
    assert not path.passed and path.simulated > 0.1


@pytest.mark.parametrize(
    ("values", "match"),
    [
        ({"spin": 0.0, "stretch": 0.0}, "no motion relative"),
        ({"spin": 0.0, "stretch": 0.3, "natural_length": 0.1}, "zero length"),
        ({"spin": 20.0, "stiffness": 10.0}, "half the vibration"),
        ({"angle": 1.6}, "angle"),
    ],
)
def test_refusals(values, match):
    with pytest.raises(InputError, match=match):
        SYSTEM.params(values)
