"""Physics tests of the rolling labs (Housner & Hudson 7.11, 7.15, 7.16).

Three tiers: the closed forms of analytic/rolling.py against independent checks (limits,
published values, the equations written another way and integrated with scipy), the
simulation against the contact-aware prediction at parameter points beyond the defaults
(including the hard ones: friction near its limit, a hopping ball, near-critical spins),
and the refusals of parameters whose contact the closed forms cannot honour.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy import integrate

from analytic import rolling as theory
from labs.catalog import registry
from labs.engine import build, compare, simulate
from labs.engine.errors import InputError
from labs.engine.tolerance import SAFETY
from labs.rolling import rolling_disk_circle as circle
from labs.rolling import rolling_disk_stability as stability
from labs.rolling.common import SOLIMP, _disk_pose
from labs.rolling.rolling_disk_stability import FALLEN_TILT, _fitted_lambda_squared, _sweep_spins
from labs.rolling.struck_ball import _struck_rest_depth


def system(name: str):
    return registry().get(name)


def assert_passes(result: compare.RunResult) -> None:
    failed = [
        (q.name, q.simulated, q.predicted, q.error, q.tolerance)
        for q in result.quantities
        if not q.passed
    ]
    assert not failed, failed


# ---- closed forms against independent checks --------------------------------------------


@pytest.mark.parametrize(
    ("shape", "fraction"), [("sphere", 5 / 7), ("cylinder", 2 / 3), ("hoop", 1 / 2)]
)
def test_incline_acceleration_textbook_fractions(shape: str, fraction: float) -> None:
    alpha, g = 0.4, 9.81
    a = theory.incline_acceleration(g, alpha, theory.INERTIA_RATIO[shape])
    assert a == pytest.approx(fraction * g * math.sin(alpha), rel=1e-14)
    # the friction force is what Newton's second law leaves over, and mu_needed = F / N
    force = theory.incline_friction_force(1.0, g, alpha, theory.INERTIA_RATIO[shape])
    assert force == pytest.approx(g * math.sin(alpha) - a, rel=1e-13)
    assert theory.friction_needed(alpha, theory.INERTIA_RATIO[shape]) == pytest.approx(
        force / (g * math.cos(alpha)), rel=1e-13
    )


def test_struck_ball_closed_forms_against_integrated_sliding() -> None:
    """v' = -mu g, w' = mu g r / k^2 until v = w r (solve_ivp with an event)."""
    v0, mu, g, r = 3.0, 0.2, 9.81, 0.03
    k2 = 0.4 * r * r

    def stop(_t: float, y: np.ndarray) -> float:
        return y[0] - y[1] * r

    stop.terminal = True
    solution = integrate.solve_ivp(
        lambda t, y: [-mu * g, mu * g * r / k2],
        (0, 10),
        [v0, 0.0],
        events=stop,
        rtol=1e-12,
        atol=1e-14,
    )
    t_star = solution.t_events[0][0]
    assert theory.roll_start_time(v0, mu, g) == pytest.approx(2 * v0 / (7 * mu * g), rel=1e-14)
    assert theory.roll_start_time(v0, mu, g) == pytest.approx(t_star, rel=1e-10)
    assert theory.rolling_speed(v0) == pytest.approx(5 / 7 * v0, rel=1e-14)
    assert theory.sliding_distance(v0, mu, g) == pytest.approx(
        12 * v0**2 / (49 * mu * g), rel=1e-13
    )
    # with a depth that never changes, the soft model is the textbook's on r - x/2
    t_soft, v_soft = theory.soft_roll_start(v0, mu, g, r, 0.4, lambda s, a: 0.0)
    assert t_soft == pytest.approx(t_star, rel=1e-9)
    assert v_soft == pytest.approx(5 / 7 * v0, rel=1e-9)


def test_critical_spin_published_value() -> None:
    """sympy.physics.mechanics' rolling disc: critical speed 1/sqrt(3) at r = g = m = 1."""
    axial, diametral = theory.thin_disk_inertia(1.0, 1.0)
    assert theory.disk_critical_spin(1.0, 1.0, axial, diametral, 1.0) == pytest.approx(
        1 / math.sqrt(3), rel=1e-14
    )
    assert theory.disk_wobble_frequency(
        1.0, 1.0, axial, diametral, 1.0, 1 / math.sqrt(3)
    ) == pytest.approx(0.0, abs=1e-7)


def test_wobble_closed_form_against_rolling_body_equations() -> None:
    """The linearized lambda^2 against Newton-Euler for a rolling body, integrated."""
    axial, diametral = theory.thin_disk_inertia(1.0, 0.1)
    for spin in (7.0, 10.0, 30.0):
        closed = theory.disk_wobble_frequency(0.1, 1.0, axial, diametral, 9.81, spin)
        numeric = theory.rolling_disk_wobble_numeric(1.0, axial, diametral, 9.81, spin, 0.1, 1e-6)
        assert numeric == pytest.approx(closed, rel=1e-7)
    # FIDELITY.md measured 12.72 rad/s at w = 10 for a = 0.1 m; linear theory 12.71
    assert theory.disk_wobble_frequency(0.1, 1.0, axial, diametral, 9.81, 10.0) == pytest.approx(
        12.709, abs=1e-3
    )


def test_steady_circle_satisfies_rolling_body_equations() -> None:
    """In the steady circle the angular velocity only turns with the heading:
    w' = Omega z x w. Checked on the rigid-body equations (another derivation)."""
    a, m, g, b = 0.1, 1.0, 9.81, 0.002
    axial, diametral = theory.thin_disk_inertia(m, a)
    for tilt, speed in ((0.3, 1.0), (0.7, 2.0)):
        rho, sigma = theory.ellipsoid_rim_contact(a, b, tilt)
        radius, omega, spin3 = theory.disk_steady_circle_offset(
            m, axial, diametral, g, tilt, speed, rho, sigma
        )
        _, rotation = _disk_pose(a, tilt, 0.0)
        axis = rotation[:, 2]
        w = omega * np.array([0, 0, 1.0]) + (spin3 - omega * math.sin(tilt)) * axis
        rate = theory.rolling_ellipsoid_rhs(
            np.concatenate([rotation.ravel(), w]),
            m,
            np.array([diametral, diametral, axial]),
            np.array([a, a, b]),
            0.0,
            g,
        )[9:]
        np.testing.assert_allclose(rate, np.cross([0, 0, omega], w), atol=1e-10)
        # rolling: the centre moves at V = Omega R
        assert omega * radius == pytest.approx(speed, rel=1e-13)


def test_steady_circle_thin_disk_limits() -> None:
    a, g, tilt, speed = 0.1, 9.81, 0.25, 1.3
    axial, diametral = theory.thin_disk_inertia(1.0, a)
    radius, omega = theory.disk_steady_circle(a, 1.0, axial, diametral, g, tilt, speed)
    assert omega**2 == pytest.approx(
        g * math.tan(tilt) / (1.5 * radius + 0.25 * a * math.sin(tilt)), rel=1e-12
    )
    # a sharp rim is the rho = a, sigma = 0 case of the general contact point
    general = theory.disk_steady_circle_offset(1.0, axial, diametral, g, tilt, speed, a, 0.0)
    assert general[0] == pytest.approx(radius, rel=1e-12)
    assert general[2] == pytest.approx(-speed / a, rel=1e-12)
    # a large circle: V^2 -> (2/3) g R tan(theta)
    radius, _ = theory.disk_steady_circle(
        1e-4, 1.0, *theory.thin_disk_inertia(1.0, 1e-4), g, tilt, speed
    )
    assert speed**2 == pytest.approx(2 / 3 * g * radius * math.tan(tilt), rel=1e-3)


def _circle_on_rolling_body(tilt: float, speed: float, kick: float, duration: float):
    """The thin disk (sharp rim) started on its steady circle with a tilt-rate kick
    [rad/s], integrated on Newton-Euler for a rolling body (theory.rolling_ellipsoid_rhs,
    DOP853): the sampled times and the tilt's departure from its start [s, rad]."""
    a, m, g = 0.1, 1.0, 9.81
    axial, diametral = theory.thin_disk_inertia(m, a)
    radius, omega = theory.disk_steady_circle(a, m, axial, diametral, g, tilt, speed)
    _, rotation = _disk_pose(a, tilt, 0.0)
    axis = rotation[:, 2]
    w = omega * np.array([0, 0, 1.0]) + (-speed / a - omega * math.sin(tilt)) * axis
    w = w + kick * np.cross(axis, [0.0, 0.0, 1.0])
    solution = integrate.solve_ivp(
        lambda _t, y: theory.rolling_ellipsoid_rhs(
            y, m, np.array([diametral, diametral, axial]), np.array([a, a, 0.0]), 0.0, g
        ),
        (0.0, duration),
        np.concatenate([rotation.ravel(), w]),
        method="DOP853",
        rtol=1e-11,
        atol=1e-14,
        dense_output=True,
    )
    t = np.linspace(0.0, duration, 3001)
    return t, np.arcsin(solution.sol(t)[8]) - tilt


def test_circle_stability_against_rolling_body_equations() -> None:
    """lambda^2 of the steady circle (linearized Euler-angle equations) against the
    rigid rolling body's equations in 3D, integrated: a stable circle's tilt wobbles at
    sqrt(lambda^2) (read from its zero crossings), an unstable one's departure grows as
    exp(sqrt(-lambda^2) t) (its log-slope between 1e-7 and 1e-4 rad). The point (0.1,
    0.5) is one the lab used to run and watch fall."""
    a, m, g = 0.1, 1.0, 9.81
    axial, diametral = theory.thin_disk_inertia(m, a)
    for tilt, speed in ((0.1, 0.7), (0.3, 0.5), (0.6, 0.5)):
        square = theory.disk_circle_wobble_squared(a, m, axial, diametral, g, tilt, speed)
        rate = math.sqrt(square)
        t, d = _circle_on_rolling_body(tilt, speed, 1e-6, 6 * 2 * math.pi / rate)
        up = np.flatnonzero(np.diff(np.sign(d - d.mean())) > 0)
        period = np.polyfit(np.arange(up.size), t[up], 1)[0]
        assert 2 * math.pi / period == pytest.approx(rate, rel=1e-3)  # 3000 samples
    for tilt, speed in ((0.1, 0.5), (0.05, 0.35), (0.3, 0.35)):
        square = theory.disk_circle_wobble_squared(a, m, axial, diametral, g, tilt, speed)
        growth = math.sqrt(-square)
        t, d = _circle_on_rolling_body(tilt, speed, 1e-9, 18 / growth)
        first, last = np.argmax(np.abs(d) > 1e-7), np.argmax(np.abs(d) > 1e-4)
        slope = np.polyfit(t[first:last], np.log(np.abs(d[first:last])), 1)[0]
        assert slope == pytest.approx(growth, rel=1e-3)


def test_circle_stability_is_the_linearized_euler_angle_equations() -> None:
    """The closed-form lambda^2 against the eigenvalues of an exact (central-difference)
    Jacobian of the reduced equations in (theta, theta', psi', w3), written here from
    Newton-Euler: the characteristic polynomial is s^2 (s^2 + lambda^2)."""
    a, m, g = 0.1, 1.0, 9.81
    axial, diametral = theory.thin_disk_inertia(m, a)
    c_m, a_m = axial + m * a * a, diametral + m * a * a

    def rhs(y: np.ndarray) -> np.ndarray:
        theta, rate, psi_rate, w3 = y
        sin, cos = math.sin(theta), math.cos(theta)
        accel = (c_m * psi_rate * cos * w3 - diametral * psi_rate**2 * sin * cos) / a_m
        return np.array(
            [
                rate,
                accel + m * g * a * sin / a_m,
                (2 * diametral * psi_rate * sin - axial * w3) * rate / (diametral * cos),
                -m * a * a * psi_rate * cos * rate / c_m,
            ]
        )

    for tilt, speed in ((0.1, 0.5), (0.1, 0.7), (0.3, 1.0), (0.9, 2.0)):
        radius, omega = theory.disk_steady_circle(a, m, axial, diametral, g, tilt, speed)
        state = np.array([tilt, 0.0, omega, -speed / a])
        assert np.max(np.abs(rhs(state))) < 1e-12  # the steady circle
        step = 1e-6
        jacobian = np.stack(
            [(rhs(state + step * e) - rhs(state - step * e)) / (2 * step) for e in np.eye(4)],
            axis=1,
        )
        roots = np.linalg.eigvals(jacobian)
        square = theory.disk_circle_wobble_squared(a, m, axial, diametral, g, tilt, speed)
        largest = roots[np.argmax(np.abs(roots))]
        assert (largest**2).real == pytest.approx(-square, rel=1e-7)
        assert np.sort(np.abs(roots))[:2] == pytest.approx(
            [0, 0], abs=1e-6 * math.sqrt(abs(square))
        )


def test_circle_stability_band_upright_limit() -> None:
    """As the tilt -> 0 the band's upper edge is the upright disk's critical speed:
    V^2 = g a/3 for the thin disk (w^2 > g/(3a)), and for any inertia
    C (C + m a^2) (V/a)^2 = A m g a (here a thick disk and a ring's moments); the band
    closes above tan^2(theta) = (gamma + 1)/(3 gamma + 1) (0.6 for the thin disk); its
    edges are the zeros of lambda^2."""
    a, m, g = 0.1, 1.0, 9.81
    for axial, diametral in (
        theory.thin_disk_inertia(m, a),
        (0.5 * m * a * a, 0.4 * m * a * a),
        (m * a * a, 0.5 * m * a * a),
    ):
        critical = a * theory.disk_critical_spin(a, m, axial, diametral, g)
        low, high = theory.disk_circle_unstable_speeds(a, m, axial, diametral, g, 1e-6)
        assert high == pytest.approx(critical, rel=1e-10)
        assert low < 1e-5
        gamma = axial / (m * a * a)
        closing = math.atan(math.sqrt((gamma + 1) / (3 * gamma + 1)))
        assert theory.disk_circle_unstable_speeds(a, m, axial, diametral, g, closing) is None
        for tilt in (0.05, 0.1, 0.2):
            edges = theory.disk_circle_unstable_speeds(a, m, axial, diametral, g, tilt)
            for speed in edges:
                square = theory.disk_circle_wobble_squared(a, m, axial, diametral, g, tilt, speed)
                assert abs(square) < 1e-9 * g / a
            middle = theory.disk_circle_wobble_squared(
                a, m, axial, diametral, g, tilt, sum(edges) / 2
            )
            assert middle < 0
    axial, diametral = theory.thin_disk_inertia(m, a)
    assert theory.disk_circle_unstable_speeds(a, m, axial, diametral, g, 1e-6)[1] == pytest.approx(
        math.sqrt(g * a / 3), rel=1e-10
    )


def test_impedance_and_penetration_closed_forms() -> None:
    dmin, dmax, width = SOLIMP[:3]
    assert theory.impedance(0.0, *SOLIMP) == dmin
    assert theory.impedance(width, *SOLIMP) == dmax
    assert theory.impedance(width / 2, *SOLIMP) == pytest.approx((dmin + dmax) / 2)
    # constant impedance: x = (1 - d) dmax^2 tc^2 g / d^2, in closed form
    x = theory.contact_penetration(9.81, 0.01, 1.0, 0.95, 0.95, 0.001)
    assert x == pytest.approx(0.05 * 0.95**2 * 1e-4 * 9.81 / 0.95**2, rel=1e-12)
    # the sliding depth without friction is the resting depth, and the push lowers it
    rest = theory.contact_penetration(9.81, 0.01, 1.0, *SOLIMP)
    assert theory.sliding_penetration(0.5, 0.0, 0.0, 9.81, 0.01, 1.0, *SOLIMP) == pytest.approx(
        rest, rel=1e-12
    )
    depths = [
        theory.sliding_penetration(v, -1.0, 0.01, 9.81, 0.01, 1.0, *SOLIMP, impratio=10)
        for v in (0.0, 0.1, 0.3)
    ]
    assert depths[0] > depths[1] > depths[2] > 0
    assert (
        theory.sliding_penetration(2.0, -1.0, 0.2, 9.81, 0.01, 1.0, *SOLIMP, impratio=10) < 0
    )  # lifted off: the ball hops


def test_sliding_penetration_of_is_the_residual_with_the_impedance_function() -> None:
    """:func:`theory.sliding_penetration_of` writes :func:`theory.impedance` into its
    residual with the constants hoisted: the root must be the one the plain residual
    (the impedance called, every term formed in place) gives, bit for bit, on both
    sides of the midpoint, past the width, at a zero slip, with a depth drift, and
    where the ball hops (the rest branch); a changed operation moves the last bits."""
    from scipy import optimize

    def plain(v, a, mu, g, tc, zeta, dmin, dmax, width, midpoint, power, impratio, rate):
        stiffness = 1 / (dmax**2 * tc**2 * zeta**2)
        damping = 2 / (dmax * tc)
        mu_r2 = mu * mu / impratio
        push = mu * abs(a + damping * v)

        def residual(x: float) -> float:
            d = theory.impedance(x, dmin, dmax, width, midpoint, power)
            return stiffness * d * x + damping * rate - (g * (1 + mu_r2) * (1 - d) / d - push)

        if residual(0.0) >= 0:
            d = dmin
            return (g * (1 + mu_r2) * (1 - d) / d - push - damping * rate) / (stiffness * d)
        upper = 1.0
        while residual(upper) < 0:
            upper *= 2
        return float(optimize.brentq(residual, 0.0, upper, xtol=1e-16, rtol=1e-14))

    rng = np.random.default_rng(3)
    branches = set()
    for _ in range(300):
        solimp = (0.9, 0.95, float(10 ** rng.uniform(-5, -2)), float(rng.uniform(0.1, 0.9)))
        power = float(rng.choice([1.5, 2.0, 3.0]))
        contact = (float(rng.uniform(0, 0.3)), 9.81, float(10 ** rng.uniform(-3, -1.5)), 1.0)
        impratio = float(rng.choice([1.0, 10.0]))
        slip = (float(rng.choice([0.0, rng.uniform(0, 2)])), float(rng.uniform(-3, 0)))
        rate = float(rng.choice([0.0, rng.uniform(-1e-3, 1e-3)]))
        depth = theory.sliding_penetration_of(*contact, *solimp, power=power, impratio=impratio)(
            *slip, rate
        )
        assert depth == plain(*slip, *contact, *solimp, power, impratio, rate)
        width, midpoint = solimp[2:]
        side = "hop" if depth <= 0 else "past" if depth >= width else depth / width < midpoint
        branches.add(side)
    assert branches == {"hop", "past", True, False}


# ---- simulation against the contact-aware prediction -------------------------------------


def test_incline_steep_and_near_the_friction_limit() -> None:
    """alpha = 0.6 with mu 5% above what the hoop needs (0.342): still rolling."""
    result = compare.run(
        system("rolling_incline"),
        {"alpha": 0.6, "mu": 0.36, "radius": 0.1, "contact_timeconst": 0.005},
    )
    assert_passes(result)
    accel = {q.name: q.simulated for q in result.quantities}
    assert (
        accel["sphere_acceleration"] > accel["cylinder_acceleration"] > accel["hoop_acceleration"]
    )


def test_incline_creep_tolerance_reads_the_model_solver_tolerance() -> None:
    """The creep's solver term uses the tolerance the run's model asks for: the model
    file's SOLVER_TOLERANCE at the defaults, scaled with the drive g sin(alpha) below
    them (at g = 0.1, 1/98 of it); the creep (0.45 um/s there) passes."""
    from labs.rolling import rolling_incline as incline

    s = system("rolling_incline")
    spec = build.load_spec("rolling/incline.xml")
    assert spec.option.tolerance == incline.SOLVER_TOLERANCE
    s.edit(spec, s.params({}))
    assert spec.option.tolerance == incline.SOLVER_TOLERANCE
    slow = s.params({"g": 0.1})
    s.edit(spec, slow)
    assert spec.option.tolerance == pytest.approx(incline.SOLVER_TOLERANCE * 0.1 / 9.81)
    assert_passes(compare.run(s, {"g": 0.1}))


#: rolling_incline at seed 902, index 1 of the lead's hunt (random_points of 2): a drive
#: g sin(alpha) of 3.9e-3 m/s^2; at the model's solver tolerance 1e-12 the hoop's
#: acceleration was 1.69e-12 off against its round-off tolerance 5.0e-13
INCLINE_WEAK_DRIVE = {
    "alpha": 0.023461003616577995,
    "radius": 0.057030078109190696,
    "mass": 0.01777969515585058,
    "mu": 0.08486459535279844,
    "g": 0.16835883794793177,
    "contact_timeconst": 0.025515008769678785,
    "duration_s": 0.7192322437886239,
}


def test_incline_weak_drive_reaches_round_off() -> None:
    """Where g sin(alpha) is 1/740 of the default's, the solver (stopping on an absolute
    residual in m/s^2) runs to a tolerance scaled down with it: every shape's acceleration
    passes, the hoop's at round-off (4.6e-15 measured)."""
    result = compare.run(system("rolling_incline"), INCLINE_WEAK_DRIVE)
    assert_passes(result)
    hoop = next(q for q in result.quantities if q.name == "hoop_acceleration")
    assert hoop.error < 0.1 * hoop.tolerance


def test_incline_refuses_sliding() -> None:
    s = system("rolling_incline")
    needed = theory.friction_needed(0.5, 1.0)
    with pytest.raises(InputError, match="hoop needs"):
        s.params({"alpha": 0.5, "mu": 0.99 * needed})
    s.params({"alpha": 0.5, "mu": 1.01 * needed})  # just enough: accepted


def test_incline_refuses_unresolved_contact_step() -> None:
    """Bad input (exit 2), raised by measure(): no longer turned into exit 3."""
    s = system("rolling_incline")
    with pytest.raises(InputError, match="does not resolve the contact"):
        compare.run(s, timestep=0.006)  # tc = 0.01 s needs dt <= 0.005 s


def test_struck_ball_other_point() -> None:
    assert_passes(
        compare.run(
            system("struck_ball"),
            {"v0": 0.3, "mu": 0.005, "radius": 0.05, "contact_timeconst": 0.02},
        )
    )


def test_struck_ball_sliding_depth_at_twice_the_default_friction() -> None:
    """mu = 0.02: the depth 3 tc after launch is 1.7e-4 off the quasi-static closed form
    (the old literal 1e-4 failed it): the row's inertia and the drift's own correction,
    5 tau^2 x''/(d^2 x), which grows as mu^4; within 2x of that model."""
    from labs.rolling import struck_ball as ball

    values = {"mu": 0.02}
    result = compare.run(system("struck_ball"), values)
    assert_passes(result)
    q = next(q for q in result.quantities if q.name == "sliding_depth")
    model = (ball._sliding_depth_tolerance(system("struck_ball").params(values), 0) - 1e-10) / 5
    assert 0.5 * model < q.error < 2 * model


#: seed 957's second accepted point (tests/sampling.py accepted_points(struck_ball, 2,
#: seed=957)[1]): a long slide (5.2 s, 2 000 tc) whose depth at 3 tc was 9.7e-9
#: off its closed form against a tolerance of 5.65e-9 without the launch's transient
SEED_957_POINT = {
    "v0": 0.16995305574971142,
    "radius": 0.02922395422187294,
    "mass": 8.084996140866421,
    "mu": 0.002851058708337594,
    "g": 11.5280012144796,
    "contact_timeconst": 0.002634066316323978,
}


def test_struck_ball_sliding_depth_carries_the_launch_transient() -> None:
    """The lab launches the ball at the steady state of the rest depth's lever arm, the
    prediction follows the launch depth's: the offset relaxes through the critically
    damped normal row (_launch_transient). Launched instead at the launch arm's own
    steady state, the run's depth differs from the lab's by that transient, within 15 %
    (0.94-1.07 measured at 3 tc), and seed 957's point, which failed without it, passes:
    the error, 9.7e-9, is that transient (7.5e-10 is left once launched consistently)."""
    import mujoco

    from labs.rolling import struck_ball as ball

    s = system("struck_ball")
    result = compare.run(s, SEED_957_POINT)
    assert_passes(result)
    p = s.params(SEED_957_POINT)
    read = ball.StruckBall._depth_time(p)
    steps = round(read / s.timestep(p))
    model = build.build_model(s, p)
    depths = []
    for consistent in (False, True):
        data = mujoco.MjData(model)
        next(iter(s.initial_states(data, p)))
        if consistent:
            rate = ball._launch_slip_rate(p)
            joint = data.joint("ball")
            joint.qpos[2] = p.radius - ball._struck_depth_of_slip(p)(p.v0, rate)
            joint.qvel[2] = -ball._depth_rate_at_launch(p, rate)
        mujoco.mj_forward(model, data)
        traj = simulate.simulate(model, build.state_of(model, data)[None], steps)[0]
        assert traj.time[-1] == pytest.approx(read, rel=1e-9)
        depths.append(p.radius - traj.sensor("ball_pos")[-1, 2])
    measured = abs(depths[0] - depths[1]) / depths[1]
    assert measured == pytest.approx(ball._launch_transient(p, read), rel=0.15)


def test_struck_ball_hops_where_refused() -> None:
    """The refusal's reason is real: built without the check, the ball leaves the floor."""
    s = system("struck_ball")
    with pytest.raises(InputError, match="would hop"):
        s.params({"v0": 2.0, "mu": 0.2})
    p = s.Params(v0=2.0, mu=0.2)  # bypasses check()
    model = build.build_model(s, p)
    data = __import__("mujoco").MjData(model)
    data.joint("ball").qpos[2] = p.radius - _struck_rest_depth(p)
    data.joint("ball").qvel[0] = p.v0
    __import__("mujoco").mj_forward(model, data)
    traj = simulate.simulate(model, build.state_of(model, data)[None], 400)[0]
    height = traj.sensor("ball_pos")[:, 2]
    assert np.max(height) > p.radius  # airborne: its centre above r, no contact


def test_struck_ball_refuses_a_short_slide() -> None:
    with pytest.raises(InputError, match="slide lasts"):
        system("struck_ball").params({"v0": 0.01})


def test_struck_ball_depth_cache_is_exact() -> None:
    """The sliding depth keeps its last depths (DEPTH_CACHE): the soft start (the rolling
    speed's prediction, the study's tolerances) reads the same roll start and rolling
    speed bit for bit as with every depth computed afresh, and over a third of the depths
    it asks are repeats it no longer computes (44 % at the defaults). A slip of -0.0
    shares 0.0's entry: its depth is 0.0's."""
    from labs.rolling import struck_ball as ball

    p = system("struck_ball").params({})
    depth = ball._struck_depth_of_slip(p)
    args = (p.v0, p.mu, p.g, p.radius, theory.INERTIA_RATIO["sphere"])
    cached = theory.soft_roll_start(*args, depth)
    fresh = theory.soft_roll_start(*args, depth.__wrapped__)
    assert [x.hex() for x in cached] == [x.hex() for x in fresh]
    info = depth.cache_info()
    assert info.hits > (info.hits + info.misses) / 3, info
    rate = ball._struck_slip_rate(p)
    for slip in (-0.0, 0.0, p.v0):
        assert depth(slip, rate).hex() == depth.__wrapped__(slip, rate).hex()
    assert depth.__wrapped__(-0.0, rate).hex() == depth.__wrapped__(0.0, rate).hex()


def test_disk_circle_other_point() -> None:
    assert_passes(
        compare.run(system("rolling_disk_circle"), {"tilt": 0.5, "speed": 1.5, "turns": 0.5})
    )


def test_disk_circle_long_run_carries_the_drift_and_the_creep() -> None:
    """Ten turns (the range's end): the disk loses 3 % of its energy. The depth at the
    run's mean state passes (at the parameters it was 3e-3 off); the spin is off by the
    tangential slip (Omega/B) v_c/V of the friction rows turning with the heading, which
    the rolling condition leaves out (3.9e-6, against a tolerance of 1e-10 from the drift,
    which the spin, linear in V, does not have)."""
    s = system("rolling_disk_circle")
    values = {"turns": 10.0}
    result = compare.run(s, values)
    assert_passes(result)
    p = s.params(values)
    spin = next(q for q in result.quantities if q.name == "spin")
    slip = circle._turning_slip(p)
    assert 0.9 * slip < spin.error < 1.1 * slip
    rate = next(q for q in result.quantities if q.name == "precession_rate")
    # predicted at the state weighted as the heading's slope weighs the rate, what is left
    # is second order in the drift: drift^2/80 from the speed, 1.75 of it measured (the
    # tilt's own drift adds to it; at the uniform mean state the first order of the
    # trend's curvature had cancelled part of it, 0.96 of it read there)
    assert 1.0 < rate.error / (circle._circle_drift(p) ** 2 / 80) < 2.5


def test_disk_circle_sinks_deeper_than_at_rest() -> None:
    """MuJoCo's rows see J qacc (no velocity-product term): the circling disk's normal row
    carries a_n = -s Omega cos(theta) d_x and sinks 54% deeper than the static depth."""
    s = system("rolling_disk_circle")
    result = compare.run(s)
    depth = next(q for q in result.quantities if q.name == "depth")
    static = theory.contact_penetration(9.81, 0.01, 1.0, *SOLIMP)
    assert depth.simulated / static - 1 > 0.4
    assert depth.passed
    power = next(q for q in result.quantities if q.name == "power")
    assert power.simulated < 0  # the creep dissipates: no steady circle in MuJoCo


def test_disk_circle_power_is_the_rows_work() -> None:
    """The energy's slope is the contact rows' power: the radial creep's f_x v_c at the
    run's mean state plus the normal row's work as the disk sinks, -m g x' (3.6e-4 of it
    at the defaults, which the creep alone misses); what is left is the rows' turning
    with the heading, (Omega/B)^2 (0.85 of it at the defaults, 0.86 at tc = 20 ms)."""
    s = system("rolling_disk_circle")
    for values in ({}, {"contact_timeconst": 0.02}):
        result = compare.run(s, values)
        p = s.params(values)
        power = next(q for q in result.quantities if q.name == "power")
        assert power.passed
        assert 0.6 < power.error / circle._turning_rows(p) < 1.2
        measured = s.measure(result.trajectories, p)
        creep = circle._circle_state(p, measured["mean_tilt"], measured["mean_speed"])["power"]
        assert abs(power.simulated / creep - 1) > 2 * power.error


def test_disk_circle_depth_moves_with_the_step_as_its_rk4_term() -> None:
    """The depth's step-dependent part is RK4's on the normal row, s kappa^2 (h/(dmax
    tc))^4/120 (circle._depth_step): the error's change from h to h/2, x 16/15, is 1.02
    of it at the defaults and 1.04 at tc = 20 ms, where the impedance's slope stiffens the
    row (kappa = 1.57); a term in h^2 or a wrong rate would miss by 4x or more."""
    s = system("rolling_disk_circle")
    for values in ({}, {"contact_timeconst": 0.02}):
        p = s.params(values)
        h = s.timestep(p)
        signed = []
        for dt in (h, 0.5 * h):
            depth = next(
                q for q in compare.run(s, values, timestep=dt).quantities if q.name == "depth"
            )
            assert depth.passed
            signed.append(depth.simulated / depth.predicted - 1)
        step_part = (signed[0] - signed[1]) * 16 / 15
        assert 0.9 < step_part / circle._depth_step(p, h) < 1.15


@pytest.mark.slow
def test_disk_circle_corner_spin_and_circle_are_their_slip_and_creep() -> None:
    """At the all-minimum corner (1.9e6 steps) the spin's error is the rows' turning slip
    (1.02 of it, 2.1e-13), not round-off: its floor is the settled state's round-off,
    4 eps tc/h (8.9e-15), and its tolerance sits within 10x of the error (478x under the
    1e-10 FLOOR before). The circle's error (2.8e-13) carries the positions' round-off
    walk, 4 eps sqrt(N) = 1.2e-12 (1.04e-12 read at h/2): 26x at h (358x before)."""
    from sampling import corner_points

    s = system("rolling_disk_circle")
    values = corner_points(s)[0]
    result = compare.run(s, values)
    p = s.params(values)
    found = {q.name: q for q in result.quantities}
    spin, radius = found["spin"], found["path_radius"]
    assert spin.passed and radius.passed
    assert 0.9 < spin.error / circle._turning_slip(p) < 1.1
    assert spin.tolerance < 10 * spin.error
    assert radius.tolerance < 30 * radius.error


def _disk_circle_tilt(values: dict[str, float]) -> tuple[np.ndarray, np.ndarray]:
    """A MuJoCo run of the circle at ``values``, past the lab's refusals (Params bypasses
    check()): its times and its tilt [s, rad]."""
    s = system("rolling_disk_circle")
    p = s.Params(**values)
    point = compare._prepare(s, p, None, None, None)
    trajectory = compare.simulate_points(s, [point])[0][0]
    return trajectory, np.arcsin(trajectory.sensor("disk_axis")[:, 2])


def test_disk_circle_falls_below_the_rigid_bound_and_holds_above() -> None:
    """MuJoCo's soft disk keeps the rigid thin disk's stability bound (tilt 0.1 rad:
    V_high = 0.5606 m/s) to 1e-3 over ten turns (54 s, where the bound's growth rate at
    0.999 V_high, 0.18 /s, takes the start's offset to a fall): at 0.999 V_high it falls and
    the lab names the fall (the run's own tilt), at 1.001 V_high its tilt stays within 2 %."""
    from labs.engine.errors import MeasurementFailed

    s = system("rolling_disk_circle")
    axial, diametral = theory.thin_disk_inertia(1.0, 0.1)
    high = theory.disk_circle_unstable_speeds(0.1, 1.0, axial, diametral, 9.81, 0.1)[1]
    assert high == pytest.approx(0.5606, abs=1e-4)
    fallen, tilt = _disk_circle_tilt({"tilt": 0.1, "speed": 0.999 * high, "turns": 10.0})
    assert np.min(tilt) < 0  # over onto its other face
    with pytest.raises(MeasurementFailed, match="did not keep its steady circle"):
        s.measure([fallen], s.Params(tilt=0.1, speed=0.999 * high, turns=10.0))
    _, tilt = _disk_circle_tilt({"tilt": 0.1, "speed": 1.001 * high, "turns": 10.0})
    assert np.max(np.abs(tilt / 0.1 - 1)) < 0.02


def test_disk_circle_tilt_drifts_as_the_creep_makes_it() -> None:
    """The soft contact's radial creep drifts the tilt at m a Omega^2 cos(theta) v_c /
    ((A + m a^2) lambda^2) (analytic.rolling.disk_circle_tilt_drift): the run's fitted tilt
    rate is 0.92 to 1.01 of it at five points (it rises at the defaults; at tilt 0.1 on a
    soft contact it falls at 1.1 V_high and rises at 1.5 V_high, where the creep v_c turns
    inward)."""
    for values in (
        {},
        {"tilt": 0.5},
        {"tilt": 0.1, "speed": 0.6167, "contact_timeconst": 0.05},
        {"tilt": 0.1, "speed": 0.8409, "contact_timeconst": 0.05},
        {"tilt": 0.5, "speed": 3.0, "contact_timeconst": 0.02},
    ):
        p = system("rolling_disk_circle").Params(**values)
        trajectory, tilt = _disk_circle_tilt(values)
        rate = np.polyfit(trajectory.time, tilt, 1)[0]
        assert 0.85 < rate / circle._tilt_drift(p) < 1.08


@pytest.mark.parametrize(
    ("values", "match"),
    [
        (
            {"tilt": 0.1, "speed": 0.5},
            "unstable: at tilt = 0.1 rad the rolling disk needs speed >= 0.5606",
        ),
        (
            {"tilt": 0.05, "speed": 0.35},
            "unstable: at tilt = 0.05 rad the rolling disk needs speed >= 0.5691",
        ),
        (
            {"tilt": 0.2, "speed": 0.5396, "turns": 10.0, "contact_timeconst": 0.01},
            "drifts this circle's tilt .* toward its stability bound: 10.5 s into the 26-s "
            "run.*the disk would fall; lower the turns",
        ),
    ],
)
def test_disk_circle_refuses_an_unstable_or_soft_circle(values, match) -> None:
    with pytest.raises(InputError, match=match):
        system("rolling_disk_circle").params(values)


#: circles just above the stability bound, soft in tilt (lambda^2 a/g 0.012 to 0.077), that
#: the measured thresholds refused (lambda^2 a/g under 0.05, a tilt drift over 0.2 of
#: itself): with the drift's second order in the rate's, depth's and power's tolerances and
#: the power predicted at the state its slope weighs, each passes (before, 6.6x on the
#: power at the second). The first at 1 turn is refused: its run, 5.4 s, is shorter than
#: its tilt's period, 5.8 s (its path radius read 0.89 of its tolerance there)
SOFT_CIRCLES = [
    {"tilt": 0.1, "speed": 0.565, "turns": 3.0},
    {"tilt": 0.05, "speed": 0.5734, "turns": 10.0},
    {"tilt": 0.2, "speed": 0.5545, "turns": 10.0, "contact_timeconst": 0.025},
]


def test_disk_circle_refuses_a_run_shorter_than_its_tilts_period() -> None:
    """Near the bound the tilt's period 2 pi/lambda outgrows the run; the run's means then
    take a part of one oscillation (at tilt 0.086, 0.73 turns, lambda^2 a/g = 0.0034: a
    10.8-s period, a 4.6-s run, the rate 4.95x its tolerance): refused, naming the turns
    that fit one period."""
    with pytest.raises(InputError, match="period of 5.82 s, longer than the 5.43-s run.*>= 1.07"):
        system("rolling_disk_circle").params({"tilt": 0.1, "speed": 0.565})


@pytest.mark.parametrize("values", SOFT_CIRCLES)
def test_disk_circle_soft_in_tilt_passes(values) -> None:
    assert_passes(compare.run(system("rolling_disk_circle"), values))


def test_disk_circle_rate_carries_the_tilts_drift() -> None:
    """Near the bound the creep drifts the tilt as 1/lambda^2 (at tilt 0.05, 10 turns,
    lambda^2 a/g = 0.04: by 0.019 of itself, the speed by 8e-4), and the heading's slope, a
    weighted mean of Omega(theta, V), leaves Omega's second order along that drift
    (circle._drift_second_order, 8.3e-7), 24x the speed's drift^2/80 alone: the error
    reads 1.1 of it (1.76x over the tolerance without it)."""
    s = system("rolling_disk_circle")
    values = {"tilt": 0.05, "speed": 0.5833, "turns": 10.0}
    p = s.params(values)
    rate = next(q for q in compare.run(s, values).quantities if q.name == "precession_rate")
    assert rate.passed
    assert 0.7 < rate.error / circle._drift_second_order(p, "precession_rate", True) < 1.5


def test_disk_circle_falls_where_refused() -> None:
    """The drift refusal's reason is real: built past the check, the circle that the
    creep's drift carries out of its steady circle 10.5 s into the run falls (its tilt runs
    through 0 to the other face)."""
    values = {"tilt": 0.2, "speed": 0.5396, "turns": 10.0, "contact_timeconst": 0.01}
    assert circle._time_to_fall(system("rolling_disk_circle").Params(**values)) < 11
    _, tilt = _disk_circle_tilt(values)
    assert np.min(tilt) < 0


@pytest.mark.slow
def test_disk_circle_point_918_wobble_grows_over_its_nine_turns() -> None:
    """random_points(system, 4, 918)[0] (tilt 0.10, 2.7 m/s, a = 63 mm, tc 4.2 ms, 9 turns;
    2.8 M steps at h = tc/10, 44 s of CPU: 9 turns of a 132-s precession at the contact's
    step) once failed its power, 2.55e-7 against 1.82e-7, and passed at 10.8x once the
    power's tolerance took the contact rows' (h/(dmax tc))^4/120. The wobble refusal
    (:func:`circle._check_steady_contact`, merged later) refuses it: its tilt's 66 rad/s
    wobble grows from 4.7e-12 rad over the run's first tenth to 8.7e-6 rad over its last
    (e-folding about 0.014 /s), the depth shakes by r = 9.6e-4 of itself, r^2 = 9.2e-7
    against the depth's tolerance 3.2e-7. Every quantity read inside its tolerance there
    (depth 4.46e-8 against 3.2e-7, power 2.50e-7 against 2.70e-6), but not as the step's
    alone: at 3 turns (0.94 M steps, 15 s of CPU), where the wobble is still small, the
    point passes and the power reads 2.0e-8, 0.020 of the contact rows' term, against
    0.24 of it over 9 turns (whether the 12x is the grown wobble's or the run's length's
    is not separated yet; the power's tolerance is 136x its error at 3 turns)."""
    from sampling import random_points

    s = system("rolling_disk_circle")
    values = random_points(s, 4, seed=918)[0]
    assert values["turns"] == pytest.approx(8.958, rel=1e-3)
    with pytest.raises(InputError, match=r"wobble grew .*contact_timeconst") as refusal:
        compare.run(s, values)
    assert "\n" not in str(refusal.value)
    assert_passes(compare.run(s, {**values, "turns": 3.0}))


@pytest.mark.slow
def test_disk_circle_point_921_wobble_grows_on_the_stiff_contact() -> None:
    """random_points(system, 2, 921)[0] (tilt 0.54, 4.85 m/s, a = 49 mm, g 0.62,
    tc 0.6 ms, 0.4 turns of a 48-s precession: 807 k steps, 20-25 s of CPU) failed every
    quantity by 1e4-1e5x: its tilt's 150 rad/s wobble grows from 6e-12 rad (e-folding
    about 0.56 /s) until the rim leaves the floor; refused now from the run's depth."""
    from sampling import random_points

    s = system("rolling_disk_circle")
    values = random_points(s, 2, seed=921)[0]
    assert values["contact_timeconst"] == pytest.approx(5.965e-4, rel=1e-3)
    with pytest.raises(InputError, match=r"wobble grew .* rim left the floor.*contact_timeconst"):
        compare.run(s, values)


def test_disk_circle_point_921_softer_contact_damps_the_wobble() -> None:
    """The same circle on a softer contact (tc 5 ms, 48 s, 97 k steps): the wobble decays
    (2e-11 to 1e-14 rad over the run) and every quantity passes."""
    from sampling import random_points

    s = system("rolling_disk_circle")
    values = random_points(s, 2, seed=921)[0] | {"contact_timeconst": 0.005, "turns": 0.4}
    assert_passes(compare.run(s, values))


def test_disk_circle_refuses_a_pivot() -> None:
    with pytest.raises(InputError, match="pivot"):
        system("rolling_disk_circle").params({"tilt": 1.0, "speed": 0.2})


def test_disk_stability_smaller_disk() -> None:
    """a = 0.05 m: critical spin sqrt(g/(3a)) = 8.09 rad/s, wobble measured at 15 rad/s."""
    result = compare.run(
        system("rolling_disk_stability"), {"radius": 0.05, "spin": 15.0, "contact_timeconst": 0.005}
    )
    assert_passes(result)


def test_disk_stability_refuses_spin_below_critical() -> None:
    with pytest.raises(InputError, match="critical spin"):
        system("rolling_disk_stability").params({"spin": 5.0})


@pytest.mark.parametrize(
    "values",
    [
        {},
        {"kick": 0.5},  # the declared maximum: the old "fell past 0.1 rad" read 6.341
        {"sweep_points": 11.0},
        {"sweep_points": 3.0, "sweep_low": 0.5, "sweep_high": 0.7},
    ],
)
def test_disk_threshold_from_the_simulated_wobble(values) -> None:
    """The threshold where the fitted lambda^2 changes sign, within 5e-4 of sqrt(g/3a)
    (measured 1.75e-4 above it: the model's rim and soft contact) whatever the sweep or the
    diagram's kick, inside the refined bracket, with a tolerance far below 3 %."""
    s = system("rolling_disk_stability")
    result = compare.run(s, values)
    assert_passes(result)
    critical = math.sqrt(9.81 / 0.3)
    q = next(q for q in result.quantities if q.name == "critical_spin")
    assert q.simulated == pytest.approx(critical, rel=5e-4)
    assert q.tolerance < 0.01
    p = s.params(values)
    found = s.threshold(p, result.trajectories)
    low, high = found.bracket
    assert low < found.value == q.simulated < high
    spins = _sweep_spins(p)
    assert high - low == pytest.approx((spins[1] - spins[0]) / 64)
    # the sweep's fitted lambda^2 changes sign once, where the textbook says
    n = spins.size
    assert len(result.trajectories) == n + 1  # the threshold's runs and the wobble case
    for spin, run in zip(spins, result.trajectories[:n], strict=True):
        tilt = s._tilts([run])[0]
        assert (_fitted_lambda_squared(run.time, tilt) > 0) == (spin > critical), spin


def test_disk_threshold_of_a_soft_wide_disk_carries_the_contact_shift() -> None:
    """a = 0.39 m on a 36 ms contact: the soft contact shifts the simulated threshold by
    3.3e-3 above sqrt(g/3a) (3.0e-3 estimated at 1.2 w_c); the tolerance covers it and
    stays far below 3 %."""
    # spin 20 rad/s (was 42.5, where lambda tau = 2.2 is now refused: the contact lag)
    values = {"spin": 20.0, "radius": 0.3946, "mass": 91.4533, "mu": 1.4849, "g": 60.0685}
    values |= {"contact_timeconst": 0.0357, "kick": 0.1626, "wobble_kick": 0.0852}
    result = compare.run(system("rolling_disk_stability"), values)
    q = next(q for q in result.quantities if q.name == "critical_spin")
    assert q.passed and 2e-3 < q.error < q.tolerance < 0.01


def test_disk_sweep_that_misses_the_threshold_is_refused() -> None:
    """A sweep above sqrt(1/3) sqrt(g/a) (or one that ends within 1 % of it) cannot
    bracket the threshold: refused before the run, naming the sweep's parameters."""
    for values in ({"sweep_low": 0.6, "sweep_high": 0.9}, {"sweep_low": 0.2, "sweep_high": 0.58}):
        with pytest.raises(InputError, match="sweep_low .* must straddle"):
            system("rolling_disk_stability").params(values)


@pytest.mark.parametrize("spin", [10.0, 30.0])
def test_disk_wobble_carries_the_contact_creep(spin: float) -> None:
    """The simulated wobble sits off the quasi-static contact's closed form by
    -K tau^2 (C w^2/A - lambda^2), the side force per tilt times tau^2: slower at spin 10
    rad/s (a w^2/g = 1.02, measured -3.8e-6), faster at 30 (9.2, +2.7e-5); the tolerance
    carries it and would fail without it."""
    s = system("rolling_disk_stability")
    values = {"spin": spin, "sweep_points": 3.0}
    result = compare.run(s, values)
    assert_passes(result)
    q = next(q for q in result.quantities if q.name == "wobble_frequency")
    p = s.params(values)
    side = stability._side_force_rate(p)
    assert (side < 0) == (spin > math.sqrt(2 * p.g / p.radius))
    assert (q.simulated > q.predicted) == (side < 0)
    shift = abs(stability._contact_creep(p))
    assert 0.8 < q.error / shift < 1.25
    assert q.tolerance - SAFETY * shift < q.error < q.tolerance


def test_disk_wobble_too_fast_for_the_contact_is_refused() -> None:
    """spin 100 rad/s on a 20 ms contact: lambda tau = 2.9, past the 2 where the gap stops
    growing as (lambda tau)^2; refused, naming the spin and the time constant."""
    with pytest.raises(InputError, match="spin = 100 .*contact_timeconst to at most"):
        system("rolling_disk_stability").params({"spin": 100.0, "contact_timeconst": 0.02})


def test_stability_diagram(tmp_path) -> None:
    s = system("rolling_disk_stability")
    summary = s.diagram(str(tmp_path / "stability.svg"))
    assert (tmp_path / "stability.svg").read_text().lstrip().startswith(("<?xml", "<svg"))
    json.dumps(summary)  # JSON-able
    critical = summary["analytic_threshold"]
    assert critical == pytest.approx(math.sqrt(9.81 / 0.3), rel=1e-12)
    spins = np.array(summary["spins"])
    tilts = np.array(summary["max_tilts"])
    # every spin below the threshold fell, every one above stayed up
    assert np.all(tilts[spins < critical] > FALLEN_TILT)
    assert np.all(tilts[spins > critical] < FALLEN_TILT)
    # above it the tilt is the linear theory's theta'0 / lambda to 5% (nonlinearity)
    for spin, tilt, linear in zip(spins, tilts, summary["linear_max_tilt"], strict=True):
        if spin > 1.05 * critical:
            assert tilt == pytest.approx(linear, rel=0.05)
    with pytest.raises(InputError, match=".png or .svg"):
        s.diagram(str(tmp_path / "stability.pdf"))


def test_disk_study_of_a_finite_wobble_has_no_floor() -> None:
    """At a seeded point (wobble_kick 0.118 rad/s: amplitude 0.027 rad) the study against
    the rigid rim's linear wobble sat on a floor of +7.77e-4 (errors 7.0e-4, 7.6e-4,
    7.7e-4: order -0.07 of 2), 7.8e-6 at a tenth of the kick: the finite wobble's own
    shift. Against the rim kicked as the run (7.769e-4 above the linear) the soft
    contact's gap falls as tc^2."""
    s = registry().get("rolling_disk_stability")
    values = {
        "spin": 3.851,
        "kick": 0.0793,
        "wobble_kick": 0.118,
        "radius": 0.2302,
        "mass": 0.0352,
        "mu": 0.2206,
        "g": 4.561,
        "contact_timeconst": 0.006266,
        "sweep_low": 0.3209,
        "sweep_high": 0.8877,
        "sweep_points": 6.0,
        "duration_s": 11.88,
    }
    result = compare.convergence(s, values)
    assert abs(result.observed_order - 2) < 0.1, result
    assert result.errors[-1] < 1e-5  # was 7.7e-4


def test_the_closed_forms_root_finder_is_scipys_brentq_bit_for_bit() -> None:
    """analytic.rolling._brentq (scipy's C solver without its wrapper's per-value NaN
    check) finds scipy.optimize.brentq's root, bit for bit, on the soft circle's own
    residuals and on functions of every shape, and refuses a NaN as brentq does."""
    from scipy import optimize

    rng = np.random.default_rng(31)
    for _ in range(300):
        root, scale, power = rng.normal(), 10 ** rng.uniform(-6, 6), int(rng.choice([1, 3, 5]))
        f = lambda x, r=root, s=scale, k=power: s * (x - r) ** k + 1e-3 * s * (x - r)  # noqa: E731
        a, b = root - rng.uniform(0.1, 3), root + rng.uniform(0.1, 3)
        for xtol, rtol in ((2e-12, 4 * np.finfo(float).eps), (1e-16, 1e-14), (1e-15, 1e-14)):
            expected = optimize.brentq(f, a, b, xtol=xtol, rtol=rtol)
            assert theory._brentq(f, a, b, xtol=xtol, rtol=rtol) == expected
    p = system("rolling_disk_circle").params()
    for tilt, speed in ((p.tilt, p.speed), (0.31, 0.97), (0.9, 4.0)):
        fast = circle._circle_state(p, tilt, speed)
        with pytest.MonkeyPatch.context() as patched:
            patched.setattr(
                theory,
                "_brentq",
                lambda f, a, b, xtol, rtol: optimize.brentq(f, a, b, xtol=xtol, rtol=rtol),
            )
            assert circle._circle_state(p, tilt, speed) == fast
    with pytest.raises(ValueError, match="NaN"):
        theory._brentq(lambda x: math.nan if x > 0.5 else x - 0.7, 0.0, 1.0, 1e-12, 1e-14)


def test_the_energys_row_sums_are_numpys() -> None:
    """rolling_disk_circle._row_sum gives np.sum(values, axis=1)'s bits for (n, 3) rows,
    the signs of zeros included."""
    rng = np.random.default_rng(37)
    for n in (1, 2, 7, 3138, 50_001):
        values = rng.normal(size=(n, 3)) * 10 ** rng.uniform(-8, 8, size=3)
        values[rng.random((n, 3)) < 0.2] = -0.0
        expected = np.sum(values, axis=1)
        got = circle._row_sum(values)
        assert np.array_equal(got, expected) and np.array_equal(
            np.signbit(got), np.signbit(expected)
        )
