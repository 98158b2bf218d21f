"""The upright rolling disk's wobble and the friction it needs (Housner & Hudson 7.16).

The wobble case of ``rolling_disk_stability`` rolls only while the friction cone holds
the side force of its wobble; past it the disk slips sideways (and MuJoCo's convex
contact turns the slip into hops), and the rolling closed forms no longer describe it.
The closed form of the needed friction against the rolling body's Newton-Euler equations
integrated with scipy; the lab's refusal at the point the lead's hunt found failing; the
slip itself, simulated, when the refusal is lifted.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from sampling import random_points
from scipy import integrate

from analytic import rolling as theory
from labs.catalog import registry
from labs.engine import compare
from labs.engine.errors import InputError
from labs.rolling import rolling_disk_stability as stability


def system():
    return registry().get("rolling_disk_stability")


def _peak_side_force_ratio(
    mass: float, axial: float, diametral: float, radius: float, g: float, spin: float, kick: float
) -> float:
    """max |F_horizontal| / F_z over one wobble of a near-sharp rim (b = 1e-6 a) rolling
    without slip, from :func:`analytic.rolling.rolling_ellipsoid_rhs` (the nonlinear
    Newton-Euler equations): the contact force is m (a_G + g z), a_G = -w' x d - w x d'."""
    semi_axes = np.array([radius, radius, 1e-6 * radius])
    inertia = np.array([diametral, diametral, axial])
    rotation = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    start = np.concatenate([rotation.ravel(), [-spin, kick, 0.0]])

    def rhs(_t: float, y: np.ndarray) -> np.ndarray:
        return theory.rolling_ellipsoid_rhs(y, mass, inertia, semi_axes, 0.0, g)

    def contact(y: np.ndarray) -> np.ndarray:  # d: from the centre to the contact point
        z_b = y[:9].reshape(3, 3).T @ np.array([0.0, 0.0, 1.0])
        squares = semi_axes**2
        return y[:9].reshape(3, 3) @ (-squares * z_b / math.sqrt(np.sum(squares * z_b**2)))

    period = 2 * math.pi / theory.disk_wobble_frequency(radius, mass, axial, diametral, g, spin)
    solution = integrate.solve_ivp(
        rhs, (0.0, period), start, method="DOP853", rtol=1e-11, atol=1e-15, dense_output=True
    )
    ratios = []
    for t in np.linspace(0.0, period, 4001):
        y = solution.sol(t)
        omega, omega_rate = y[9:], rhs(t, y)[9:]
        step = 1e-6 * period
        contact_rate = (contact(solution.sol(t + step)) - contact(solution.sol(t - step))) / (
            2 * step
        )
        accel = -np.cross(omega_rate, contact(y)) - np.cross(omega, contact_rate)
        force = mass * (accel + np.array([0.0, 0.0, g]))
        ratios.append(math.hypot(force[0], force[1]) / force[2])
    return max(ratios)


@pytest.mark.parametrize(
    ("radius", "g", "spin", "shape"),
    [
        (0.1, 9.81, 8.0, "thin"),  # a w^2/g = 0.65: the side force's sign of slow spins
        (0.1, 9.81, 30.0, "thin"),  # 9.2
        (0.3515, 0.3573, 75.19, "thin"),  # the hunt's disk: 5563
        (0.2, 3.0, 12.0, "thick"),  # C = 0.6 m a^2, A = 0.35 m a^2: the general form
    ],
)
def test_friction_needed_against_rolling_body_equations(radius, g, spin, shape) -> None:
    """(2/5) theta0 |a w^2/g - 2| (thin disk; the general a theta0 |C (A - C) w^2 +
    A m g a| / (g A (A + m a^2))) against the peak side force over the normal force of the
    nonlinear rolling body at an amplitude of 1e-4 rad, with the normal force's
    second-order rise at the peak tilt (a lambda^2 theta0^2/g) the closed form leaves out."""
    mass = 1.3
    if shape == "thin":
        axial, diametral = theory.thin_disk_inertia(mass, radius)
    else:
        axial, diametral = 0.6 * mass * radius**2, 0.35 * mass * radius**2
    kick = 1e-4 * theory.disk_wobble_frequency(radius, mass, axial, diametral, g, spin)
    closed = theory.disk_wobble_friction_needed(radius, mass, axial, diametral, g, spin, kick)
    if shape == "thin":
        assert closed == pytest.approx(0.4 * 1e-4 * abs(radius * spin**2 / g - 2), rel=1e-12)
    numeric = _peak_side_force_ratio(mass, axial, diametral, radius, g, spin, kick)
    # the normal force at the peak tilt, m g (1 + a lambda^2 theta0^2/g): its rise is
    # 1.3e-4 on the hunt's disk (lambda 116 rad/s, g 0.357), 4e-9 to 1e-7 on the others;
    # the sampled peak of a sinusoid, 4000 samples a period, is low by at most 3e-7
    rise = radius * kick**2 / g
    assert numeric == pytest.approx(closed / (1 + rise), rel=1e-5)
    assert numeric < closed


def test_friction_needed_refuses_a_falling_disk() -> None:
    axial, diametral = theory.thin_disk_inertia(1.0, 0.1)
    with pytest.raises(ValueError, match="critical spin"):
        theory.disk_wobble_friction_needed(0.1, 1.0, axial, diametral, 9.81, 5.0, 0.01)


#: the point of the lead's hunt (default accuracy): random_points(system, 2, seed=911)[1]:
#: spin 75 rad/s (75 sqrt(g/a)), wobble_kick 0.15 rad/s, a = 0.35 m, m = 13 g, g = 0.357,
#: mu = 0.79, tc = 0.7 ms, 0.71 s. Its wobble_frequency read 1.07e-2 fast (tolerance
#: 7.0e-6): the wobble needs 2.87 m g of side force, 3.6x the cone; the largest kick
#: accepted, 0.0409 rad/s, uses 0.990 of it (the margin 5 (a theta'0^2/g + 3e-4) = 9.7e-3)
HUNT_SEED, HUNT_INDEX = 911, 1


def test_the_hunts_slipping_disk_is_refused_naming_the_kick() -> None:
    values = random_points(system(), 2, seed=HUNT_SEED)[HUNT_INDEX]
    assert values["wobble_kick"] == pytest.approx(0.15010962979293158, rel=1e-15)
    with pytest.raises(InputError, match=r"wobble_kick = 0.15.* 2\.87 m g .*at most 0\.0409 rad/s"):
        system().params(values)


def _hunt_point(share: float) -> dict[str, float]:
    """The hunt's disk with the kick that needs ``share`` of the friction cone (a short
    sweep: the threshold is not what is tested here)."""
    values = random_points(system(), 2, seed=HUNT_SEED)[HUNT_INDEX]
    values |= {"sweep_points": 3.0, "sweep_low": 0.3, "sweep_high": 0.9}
    per_kick = stability._friction_needed(system().params({**values, "wobble_kick": 1e-4})) / 1e-4
    return values | {"wobble_kick": share * values["mu"] / per_kick}


def test_the_hunts_disk_passes_at_the_largest_kick_accepted() -> None:
    """At the largest kick the lab accepts (0.0409 rad/s: a use of 0.990 of the cone) the
    same disk rolls and its wobble passes (measured 1.163e-6 against 5.84e-6, the same as at
    0.9 of the cone: no slip until the use reaches mu), and a kick 1e-9 larger is refused."""
    values = _hunt_point(0.5)
    wide = dataclasses.replace(system().params(values), wobble_kick=1.0)
    largest = stability._largest_friction_kick(wide)
    assert largest == pytest.approx(0.0409, rel=1e-3)
    with pytest.raises(InputError, match="too hard for its friction"):
        system().params(values | {"wobble_kick": largest * (1 + 1e-9)})
    result = compare.run(system(), values | {"wobble_kick": largest})
    q = next(q for q in result.quantities if q.name == "wobble_frequency")
    assert q.passed and q.error < q.tolerance / 3, q


def test_past_the_cone_the_disk_slips(monkeypatch) -> None:
    """With the refusal lifted, the hunt's disk at 1.05 of the cone slips: the wobble
    reads 5.3e-5 fast (7x its tolerance), and 1.07e-2 at the hunt's own kick (3.6x)."""
    monkeypatch.setattr(stability, "_friction_refused", lambda p: False)
    result = compare.run(system(), _hunt_point(1.05))
    q = next(q for q in result.quantities if q.name == "wobble_frequency")
    assert q.simulated > q.predicted
    assert q.error > 3 * q.tolerance, q


@pytest.mark.parametrize(
    ("values", "measured"),
    [
        # 1.14 critical: the constant-amplitude fit read +8.6e-5 over the default 1.5 s
        # (against 3.1e-6; 1.1 periods, now refused), +5.3e-5 over 3 s, +1.4e-5 over 7.5 s;
        # fitted with the growth, -6.0e-6 over each
        ({"spin": 6.5, "duration_s": 3.0}, -6.0e-6),
        # kicked at 0.3 rad/s (a 1.08 % finite-amplitude shift) over 9 s: the contact grows
        # the amplitude and so drifts the frequency, -7.1e-5 (-6.1e-6 at a linear kick)
        ({"spin": 6.5, "wobble_kick": 0.3, "duration_s": 9.0}, -7.1e-5),
    ],
)
def test_a_growing_wobble_near_the_critical_spin(values, measured) -> None:
    """Near the critical spin the soft contact grows the wobble (at 2.2e-3 tau (C w^2/A -
    lambda^2)); fitted with its growth the frequency is the same for any run length, and
    the tolerance carries the drift of a finite wobble's frequency with its amplitude."""
    values = {**values, "sweep_points": 3.0}
    result = compare.run(system(), values)
    q = next(q for q in result.quantities if q.name == "wobble_frequency")
    assert q.passed, q
    assert q.simulated / q.predicted - 1 == pytest.approx(measured, rel=0.1)


def test_a_run_shorter_than_two_wobble_periods_is_refused() -> None:
    """Spin 6.06 rad/s (1.06 critical, lambda 3.1 rad/s): the default 1.5 s holds 0.74
    periods (the fit read 1.29e-5 against the contact's -6.3e-6; 0.25 periods 5.9e-5,
    over its tolerance): refused, naming duration_s and the length that would do; at
    4.4 s (2.2 periods) the wobble passes at the contact's shift."""
    with pytest.raises(InputError, match=r"duration_s = 1.5 s holds 0.74 .*at least 4.04 s"):
        system().params({"spin": 6.06})
    values = {"spin": 6.06, "duration_s": 4.4, "sweep_points": 3.0}
    result = compare.run(system(), values)
    q = next(q for q in result.quantities if q.name == "wobble_frequency")
    assert q.passed, q
    p = system().params(values)
    assert q.simulated / q.predicted - 1 == pytest.approx(stability._contact_creep(p), rel=0.2)


def _state_space_wobble(radius, mass, axial, diametral, g, spin, compliance, relax_time):
    """The wobble root as an eigenvalue: the same linear equations as
    :func:`analytic.rolling.disk_wobble_soft_roots`, written as x' = M^-1 N x over the
    state (theta, theta', psi', u) with the side force F an unknown of the linear solve
    (not the cubic's algebra): A theta'' + a F + C w psi' = m g a theta, A psi'' = C w theta',
    F - m (a theta'' + a w psi' + u') = 0, u' + (kappa/m) F = -u/T."""
    a, c, A, m = radius, axial, diametral, mass
    # unknowns (theta'', psi'', u', F) in terms of the state (theta, theta', psi', u)
    lhs = np.array(
        [
            [A, 0.0, 0.0, a],
            [0.0, A, 0.0, 0.0],
            [-m * a, 0.0, -m, 1.0],
            [0.0, 0.0, 1.0, compliance / m],
        ]
    )
    rhs = np.array(
        [
            [m * g * a, 0.0, -c * spin, 0.0],
            [0.0, c * spin, 0.0, 0.0],
            [0.0, 0.0, m * a * spin, 0.0],
            [0.0, 0.0, 0.0, -1 / relax_time],
        ]
    )
    rates = np.linalg.solve(lhs, rhs)  # rows: theta'', psi'', u', F
    system_matrix = np.array([[0.0, 1.0, 0.0, 0.0], rates[0], rates[1], rates[2]])
    eigenvalues = np.linalg.eigvals(system_matrix)
    return eigenvalues[np.argmax(eigenvalues.imag)]


@pytest.mark.parametrize(
    ("radius", "g", "spin", "timeconst", "compliance"),
    [
        (0.1, 9.81, 10.0, 0.01, 0.011),  # the defaults (d = 0.90)
        (0.1, 9.81, 60.0, 0.02, 0.0095),  # lambda tau 1.76
        (0.5, 100.0, 30.0, 0.02, 0.0053),  # d = dmax
        (0.1, 9.81, 6.5, 0.01, 0.3),  # near critical, a compliance 27x the model's
    ],
)
def test_soft_wobble_root_against_the_state_space_eigenvalue(
    radius, g, spin, timeconst, compliance
) -> None:
    """The cubic's root is the eigenvalue of the same equations solved as a 4x4 system
    (to round-off: both are double-precision roots of a well-separated spectrum, 1e-12 of
    lambda); with kappa = 0 it is the textbook's i lambda; at the defaults its first-order
    forms (growth kappa m a^2 T S/(2 (A + m a^2)), frequency lowered by that x T) hold to
    the next order, (lambda T)^2 = 3.6e-3 and kappa = 1.1e-2 relative."""
    mass = 1.3
    axial, diametral = theory.thin_disk_inertia(mass, radius)
    relax = 0.95 * timeconst / 2
    args = (radius, mass, axial, diametral, g, spin)
    root = theory.disk_wobble_soft_roots(*args, compliance, relax)
    eigen = _state_space_wobble(*args, compliance, relax)
    wobble = theory.disk_wobble_frequency(*args)
    assert abs(root - eigen) < 1e-12 * wobble
    rigid = theory.disk_wobble_soft_roots(*args, 0.0, relax)
    assert abs(rigid - 1j * wobble) < 1e-12 * wobble
    if spin == 10.0:
        side = axial * spin**2 / diametral - wobble**2
        arm = mass * radius**2
        growth = compliance * arm * relax * side / (2 * (diametral + arm))
        next_order = (wobble * relax) ** 2 + compliance
        assert root.real == pytest.approx(growth, rel=2 * next_order)
        assert root.imag / wobble - 1 == pytest.approx(-growth * relax, rel=2 * next_order)


@pytest.mark.parametrize(
    ("values", "shift_error"),
    [
        ({}, 3e-4),  # the defaults: a w^2/g = 1.02, lambda tau 0.12, d 0.90
        ({"spin": 30.0}, 4e-4),  # a w^2/g = 9.2: faster, decaying; lambda tau 0.43
        ({"radius": 0.5, "g": 100.0, "contact_timeconst": 0.02, "spin": 30.0}, 9.3e-3),  # d = dmax
    ],
)
def test_the_simulated_wobble_on_the_creeping_contact(values, shift_error) -> None:
    """The wobble case kicked linearly (1e-3 rad/s), its frequency and growth fitted
    together: the frequency sits off the prediction (a contact that follows at once) by
    the creeping contact's shift Im s/lambda - 1 and grows at Re s, both from the exact
    root (:func:`stability._soft_wobble_root`), not a fitted constant. Measured: the shift
    to 3e-4, 4e-4 and 9.3e-3 of itself (-3.80e-6, +2.67e-5, +3.22e-5), the growth to 1.3e-4,
    2.1e-4 and 3.6e-3; asserted at 2x those (the runs are deterministic: the margin is for
    a MuJoCo or BLAS build's round-off, 1e-9 of lambda), the fit's floor 2e-9 added."""
    from labs.engine import measure
    from labs.engine.simulate import simulate

    values = {**values, "wobble_kick": 1e-3, "sweep_points": 3.0}
    s = system()
    p = s.params(values)
    point = compare._prepare(s, p, None, None, None)
    (run,) = simulate(point.model, point.states[-1:], point.nstep)
    tilt = s._tilts([run])[0]
    guess = float(measure.frequencies(run.time, tilt, 1)[0][0])
    rate, growth = stability._fitted_wobble(run.time, tilt, guess)
    shift = stability._contact_creep(p)
    measured = rate / stability._wobble_rim(p, True) - 1
    assert abs(measured - shift) < 2 * shift_error * abs(shift) + stability.WOBBLE_FLOOR
    sigma = stability._contact_growth(p)
    assert growth == pytest.approx(sigma, rel=2 * shift_error)


def _simulated_friction_use(p: stability.DiskStabilityParams) -> float:
    """max |f_t|/f_n over the wobble case, MuJoCo's contact force read at every step."""
    import mujoco

    point = compare._prepare(system(), p, None, None, None)
    model, data = point.model, mujoco.MjData(point.model)
    mujoco.mj_setState(model, data, point.states[-1], mujoco.mjtState.mjSTATE_FULLPHYSICS)
    force, peak = np.zeros(6), 0.0
    for _ in range(point.nstep):
        mujoco.mj_step(model, data)
        assert data.ncon == 1
        mujoco.mj_contactForce(model, data, 0, force)
        peak = max(peak, math.hypot(force[1], force[2]) / force[0])
    return peak


@pytest.mark.parametrize(
    ("values", "use"),
    [
        (random_points(system(), 2, seed=HUNT_SEED)[HUNT_INDEX], 0.99),  # a w^2/g = 5563
        ({"radius": 0.02, "spin": 30.0, "g": 0.5, "mu": 0.1}, 0.99),  # a w^2/g = 36.7
    ],
)
def test_friction_use_against_the_simulated_contact_force(values, use) -> None:
    """The closed form's use of the cone, (2/5) theta0 |a w^2/g - 2| over the normal
    force's rise 1 + a theta'0^2/g, against the peak |f_t|/f_n of the simulated wobble at
    the kick that uses 0.99 of mu (the rise 1.6e-3 and 4.5e-3 there): measured -0.9e-4 and
    +2.7e-4 apart, under :data:`stability.FRICTION_FLOOR`, which bounds this residual in
    the refusal's margin; the linear need alone is off by the rise."""
    values = values | {"sweep_points": 3.0, "sweep_low": 0.3, "sweep_high": 0.9}
    linear = system().params(values | {"wobble_kick": 1e-4})
    per_kick = stability._friction_needed(linear) / 1e-4
    kick = use * values["mu"] / per_kick
    for _ in range(20):  # the use is per_kick kick/(1 + a kick^2/g): the kick that meets it
        kick = use * values["mu"] * (1 + values["radius"] * kick**2 / values["g"]) / per_kick
    # past the refusal's margin (the refusal is what this measures): the check is bypassed
    p = dataclasses.replace(linear, wobble_kick=kick)
    assert stability._friction_use(p) == pytest.approx(use * values["mu"], rel=1e-9)
    simulated = _simulated_friction_use(p)
    assert abs(simulated / stability._friction_use(p) - 1) < stability.FRICTION_FLOOR
    rise = values["radius"] * kick**2 / values["g"]
    assert simulated / stability._friction_needed(p) < 1 - rise / 2
