"""Chapter 5, vibrating systems: the closed forms against independent checks, the
simulations against the closed forms at several parameter points (light damping near
resonance among them), what each integrator does to a damping ratio, and bad inputs.
"""

from __future__ import annotations

import cmath
import dataclasses
import math

import numpy as np
import pytest
from sampling import corner_points, random_points
from scipy import integrate, optimize

from analytic import vibration as theory
from labs.catalog import registry
from labs.engine import compare
from labs.engine.errors import InputError
from labs.engine.tolerance import FLOOR, SAFETY
from labs.vibration.common import (
    BASE_MASS_RATIO,
    _forcing,
    _lag,
    _lagged_angle,
    _ratio_error,
    _settle,
    _wn,
    drive_frequency,
    held_base_ratio,
    hold_error_base,
    interval_accelerations,
    maxima,
    peak_reading_error,
    phasor,
    rk4_forced_error,
    rk4_free_error,
)
from labs.vibration.forced_vibration import forced_error, hold_error_forced, rk4_held_error
from labs.vibration.free_vibration import fit_weight, rk4_effective, rk4_natural_error

W = 2 * math.pi  # the labs' default natural frequency (m = 1 kg, k = 4 pi^2 N/m)


def system(name: str):
    return registry().get(name)


def assert_within(result) -> None:
    """Every quantity of a run within its derived tolerance, with the numbers on failure."""
    for q in result.quantities:
        assert q.passed, (
            f"{result.system} {result.parameters}: {q.name} sim {q.simulated!r} "
            f"pred {q.predicted!r} error {q.error:.3e} > tolerance {q.tolerance:.3e}"
        )


# ---- closed forms against independent checks -----------------------------------------------


def ode(zeta: float, force=lambda t: 0.0):
    return lambda t, s: [s[1], force(t) - 2 * zeta * W * s[1] - W * W * s[0]]


@pytest.mark.parametrize("zeta", [0.0, 0.2, 0.999999, 1.0, 1.000001, 2.0])
def test_free_response_solves_the_equation(zeta):
    """x, x' from the closed form match a solve_ivp of m x'' + c x' + k x = 0 in every regime,
    and the three branches join continuously at zeta = 1."""
    t = np.linspace(0, 2, 201)
    x0, v0 = 0.1, -0.3
    sol = integrate.solve_ivp(
        ode(zeta), (0, 2), [x0, v0], t_eval=t, rtol=1e-12, atol=1e-14, method="DOP853"
    )
    x, v = theory.free_response(t, x0, v0, W, zeta)
    assert np.max(np.abs(x - sol.y[0])) < 1e-10
    assert np.max(np.abs(v - sol.y[1])) < 1e-9


def test_decrement_and_its_inverse():
    """delta from zeta and back; and delta is the log ratio of the closed form's successive
    maxima (impulse_peak gives the first, the next is a damped period later)."""
    for zeta in (0.0, 0.01, 0.3, 0.9):
        delta = theory.log_decrement(zeta)
        assert theory.damping_ratio_from_decrement(delta) == pytest.approx(zeta, abs=1e-15)
        t_p, _ = theory.impulse_peak(1.0, 1.0, W, zeta)
        t = np.array([t_p, t_p + 2 * math.pi / theory.damped_frequency(W, zeta)])
        x, v = theory.free_response(t, 0.0, 1.0, W, zeta)
        assert np.max(np.abs(v)) < 1e-12  # both are maxima
        assert math.log(x[0] / x[1]) == pytest.approx(delta, abs=1e-12)
    assert theory.log_decrement(0.01) == pytest.approx(2 * math.pi * 0.01, rel=1e-4)


@pytest.mark.parametrize("zeta", [0.01, 0.1, 0.5])
def test_resonance_curve(zeta):
    """Magnification 1 at r = 0, 1/(2 zeta) at r = 1, its maximum 1/(2 zeta sqrt(1 - zeta^2))
    at r = sqrt(1 - 2 zeta^2) (found by a scalar optimizer); phase pi/2 at r = 1."""
    assert theory.amplitude_ratio(0.0, zeta) == 1.0
    assert theory.amplitude_ratio(1.0, zeta) == pytest.approx(1 / (2 * zeta), rel=1e-14)
    best = optimize.minimize_scalar(
        lambda r: -theory.amplitude_ratio(r, zeta),
        bounds=(0.0, 1.0),
        method="bounded",
        options={"xatol": 1e-12},
    )
    assert best.x == pytest.approx(theory.resonant_frequency_ratio(zeta), abs=1e-6)
    assert -best.fun == pytest.approx(1 / (2 * zeta * math.sqrt(1 - zeta**2)), rel=1e-10)
    assert theory.phase_angle(1.0, zeta) == pytest.approx(math.pi / 2, abs=1e-15)
    # the complex frequency response 1 / (1 - r^2 + 2 i zeta r) written another way
    for r in (0.3, 1.7, 6.0):
        h = 1 / (1 - r * r + 2j * zeta * r)
        assert abs(h) == pytest.approx(theory.amplitude_ratio(r, zeta), rel=1e-14)
        assert -np.angle(h) == pytest.approx(theory.phase_angle(r, zeta), abs=1e-14)


@pytest.mark.parametrize("zeta", [0.0, 0.05, 0.3, 0.7, 2.0])
def test_transmissibility_crossover(zeta):
    """T = 1 at r = sqrt(2) for every damping; below 1 above it, above 1 below it."""
    assert theory.transmissibility(math.sqrt(2), zeta) == pytest.approx(1.0, abs=1e-14)
    assert theory.transmissibility(1.3, zeta) > 1 > theory.transmissibility(1.5, zeta)
    r = 3.0
    h = (1 + 2j * zeta * r) / (1 - r * r + 2j * zeta * r)
    assert abs(h) == pytest.approx(theory.transmissibility(r, zeta), rel=1e-14)
    assert -np.angle(h) == pytest.approx(theory.transmissibility_phase(r, zeta), abs=1e-14)


def test_instruments_limits():
    """The seismometer reads displacement far above resonance, the accelerometer
    acceleration far below; the accelerometer's lag is a time delay 2 zeta / w_n."""
    assert theory.seismometer_ratio(1e3, 0.6) == pytest.approx(1.0, abs=1e-5)
    assert theory.seismometer_phase_lead(1e3, 0.6) == pytest.approx(2 * 0.6 / 1e3, rel=1e-5)
    assert theory.accelerometer_ratio(1e-3, 0.7) == pytest.approx(1.0, abs=1e-5)
    lag = theory.accelerometer_phase_lag(1e-3, 0.7)
    assert lag / (1e-3 * W) == pytest.approx(2 * 0.7 / W, rel=1e-5)


@pytest.mark.parametrize("zeta", [0.0, 0.1, 0.4])
def test_step_and_pulse_against_duhamel_quadrature(zeta):
    """The closed-form step and rectangular-pulse responses against Duhamel's integral
    evaluated by adaptive quadrature."""
    t1 = 0.37
    for t in (0.1, 0.37, 0.5, 1.3):
        step = theory.step_response(np.array(t), 2.0, W * W, W, zeta)
        assert float(step) == pytest.approx(
            theory.duhamel_integral(t, lambda tau: 2.0, 1.0, W, zeta), abs=1e-13
        )
        pulse = theory.rectangular_pulse_response(np.array(t), 2.0, t1, W * W, W, zeta)
        assert float(pulse) == pytest.approx(
            theory.duhamel_integral(
                t, lambda tau: 2.0 if tau < t1 else 0.0, 1.0, W, zeta, breakpoints=(t1,)
            ),
            abs=1e-13,
        )
    if zeta > 0:
        x_st = 2.0 / (W * W)
        peak_t = theory.step_peak_time(W, zeta)
        peak = float(theory.step_response(np.array(peak_t), 2.0, W * W, W, zeta))
        assert peak / x_st - 1 == pytest.approx(theory.step_overshoot(zeta), rel=1e-12)


@pytest.mark.parametrize("zeta", [0.0, 0.05, 0.3])
def test_shock_spectrum_against_a_dense_search(zeta):
    """The shock spectrum's closed form against the largest value of the pulse response on
    a dense grid; undamped, against 2 sin(pi t1/T) and 2."""
    t = np.linspace(0, 5, 500001)
    for ratio in (0.02, 0.1, 0.3, 0.5, 0.7, 1.4):
        x = theory.rectangular_pulse_response(t, 1.0, ratio * 1.0, W * W, W, zeta) * W * W
        assert theory.shock_spectrum(ratio, zeta) == pytest.approx(np.max(x), abs=2e-9)
        if zeta == 0:
            assert theory.shock_spectrum(ratio, 0.0) == pytest.approx(
                theory.shock_spectrum_undamped(ratio), abs=1e-14
            )


def test_impulse_peak_against_the_response():
    for zeta in (0.0, 0.1, 0.6):
        t_p, x_p = theory.impulse_peak(0.2, 1.0, W, zeta)
        t = np.linspace(0, 1, 1000001)
        x = theory.impulse_response(t, 0.2, 1.0, W, zeta)
        assert x_p == pytest.approx(np.max(x), rel=1e-11)
        assert t_p == pytest.approx(t[np.argmax(x)], abs=2e-6)


@pytest.mark.parametrize("zeta", [0.01, 0.2, 0.8])
@pytest.mark.parametrize("r", [0.2, 1.0, 3.0])
def test_transient_bound_bounds_the_transient(zeta, r):
    """The free part started by a harmonic force on a mass at rest is at most
    transient_bound times the steady amplitude (its envelope at t = 0)."""
    phi = theory.phase_angle(r, zeta)
    omega = r * W
    x0, v0 = -math.sin(phi), -omega * math.cos(phi)  # minus the steady state at t = 0
    wd = theory.damped_frequency(W, zeta)
    envelope = math.hypot(x0, (v0 + zeta * W * x0) / wd)
    assert envelope <= theory.transient_bound(r, zeta)


# ---- simulation against the closed forms ---------------------------------------------------


def test_free_vibration_points():
    """Undamped, very light, moderate and heavy damping, with a starting velocity."""
    points = [
        {"damping_ratio": 0.0},
        {"damping_ratio": 0.01, "initial_velocity": 0.5},
        {"damping_ratio": 0.3, "stiffness": 100.0, "mass": 2.0},
        {"damping_ratio": 0.5, "periods": 3.0},
    ]
    for result in compare.run_many(system("free_vibration"), points):
        assert_within(result)


def test_free_vibration_follows_a_shorter_or_longer_duration():
    """`periods` counts the run (run_length=True): --duration may shorten the run to two
    damped periods, the fewest it fits over, and the tolerances follow the run's length
    (run_scale); shorter is refused naming the parameter. It was refused below the default
    six periods ("the run must last at least 6.008 s")."""
    s = system("free_vibration")
    period = s.duration(s.params(None)) / 6
    for periods in (2.0, 3.5, 12.0):
        assert_within(compare.run(s, duration=periods * period))
    with pytest.raises(InputError, match="periods = 2"):
        compare.run(s, duration=1.9 * period)


def test_rk4_error_estimate_is_the_error():
    """The leading-order estimate (t h^4/120) A^5 e^{tA} s0 is the error itself (within
    10 %), not just a bound: the tolerance, SAFETY (5) times it, is tight by design."""
    s = system("free_vibration")
    result = compare.run(s, {"damping_ratio": 0.1})
    q = {q.name: q for q in result.quantities}["response_error"]
    estimate = (q.tolerance - FLOOR) / SAFETY
    assert 0.9 < q.simulated / estimate < 1.1


def test_natural_frequency_error_model_is_rk4s_own():
    """The combined estimate e4 + e5 of d ln w_n (:func:`rk4_natural_error`) is RK4's
    exact |lambda_h| error (ln T4(h lambda)/h) to within its next-order size |e6| plus
    twice the bound (w h)^7/1152 of the term after it (z^8/1152 in ln T4), across the
    damping range and at steps from T/60 to T/15 (e6 itself vanishes near zeta 0.25)."""
    for zeta in np.linspace(0.0, 0.5, 11).tolist() + [math.cos(3 * math.pi / 8), 0.4035]:
        for wh in (0.105, 0.2, 0.4):
            exact = rk4_effective(1.0, zeta, wh)[0] - 1.0
            combined, next_order = rk4_natural_error(1.0, zeta, wh)
            bound = next_order + 2 * wh**7 / 1152
            assert abs(exact - combined) <= bound, (zeta, wh, exact, combined)
    # the least-squares slope's weight: 2 (n = 2), 0.8 (n = 4), 3/n for odd n
    assert fit_weight(2) == 2.0 and fit_weight(4) == 0.8 and fit_weight(5) == 0.625


def test_natural_frequency_where_rk4s_terms_cancel():
    """issue 12: at zeta 0.41 (seeded points) the tolerance on w_n was 139x and 178x the
    error: the w_d and delta errors cancel there, and their magnitudes were summed. Now
    the signed combination (and |e6| where it cancels too) sets it: within 20x of the
    error at the seeded points, at zeta = cos(3 pi/8) where the leading order cancels,
    at 0.4035 where e4 + e5 cancel at the lab's step, and passing at each."""
    points = [
        {"damping_ratio": math.cos(3 * math.pi / 8)},
        {"damping_ratio": 0.4035},
        {"damping_ratio": 0.409, "periods": 2.0},
        {  # seeded point (seed 1) that read 178x
            "mass": 8.495532936342515,
            "stiffness": 602.6933176451616,
            "damping_ratio": 0.4075561764764399,
            "initial_displacement": 0.00022768260678110777,
            "initial_velocity": -3.85213886357501,
            "periods": 15.218064324186733,
        },
    ]
    for result in compare.run_many(system("free_vibration"), points):
        q = {q.name: q for q in result.quantities}["natural_frequency"]
        assert q.passed and q.tolerance <= 20 * q.error, (result.parameters, q)


def test_damping_regimes_points():
    s = system("damping_regimes")
    points = [
        {},
        {"underdamped_ratio": 0.9, "overdamped_ratio": 1.05},
        {"underdamped_ratio": 0.02, "overdamped_ratio": 8.0, "initial_velocity": -1.0},
    ]
    results = compare.run_many(s, points)
    for result in results:
        assert_within(result)
    # released from rest: the under-damped mass crosses zero, the others never do
    traj = results[0].trajectories[0]
    assert np.min(traj.sensor("x_under")) < 0
    assert np.min(traj.sensor("x_critical")) > 0 and np.min(traj.sensor("x_over")) > 0
    # critical damping returns fastest of the non-crossing two
    assert traj.sensor("x_critical")[-1] < traj.sensor("x_over")[-1]


def test_forced_light_damping_near_resonance():
    """The hard point: zeta = 0.01 (and 0.005) at resonance, magnification 50 (100), phase
    pi/2, the transient taking 340 (680) natural periods to fall below 1e-9; and at the
    peak of the curve, r = sqrt(1 - 2 zeta^2)."""
    s = system("forced_vibration")
    peak = theory.resonant_frequency_ratio(0.01)
    points = [
        {"damping_ratio": 0.01},
        {"damping_ratio": 0.005},
        {"damping_ratio": 0.01, "frequency_ratio": peak},
    ]
    results = compare.run_many(s, points)
    for result in results:
        assert_within(result)
    amplitudes = [r.quantities[0].simulated for r in results]
    assert amplitudes[0] == pytest.approx(50, rel=1e-3)
    assert amplitudes[2] > amplitudes[0]  # the peak is just below r = 1


def test_forced_points_across_the_curve():
    s = system("forced_vibration")
    points = [
        {"frequency_ratio": 0.05},
        {"frequency_ratio": 0.5, "damping_ratio": 0.2},
        {"frequency_ratio": 3.0, "damping_ratio": 0.1},
        {"frequency_ratio": 1.2, "damping_ratio": 0.9, "mass": 3.0},
    ]
    for result in compare.run_many(s, points):
        assert_within(result)


def test_forced_long_run_phase_uses_step_times():
    """A long light-damped run far above resonance (1.2e5 steps to t = 584 s): MuJoCo's
    accumulated data.time drifts from k h by about 1e-9 s, which would shift the fitted
    phase by 1e-8 rad against a 3e-9 tolerance; the labs fit against k h."""
    s = system("forced_vibration")
    values = {
        "mass": 0.7358,
        "stiffness": 2.3232,
        "damping_ratio": 0.0221,
        "frequency_ratio": 7.5579,
        "force_amplitude": 589.4141,
    }
    result = compare.run(s, values)
    assert_within(result)
    traj = result.trajectories[0]
    clock = traj.time[0] + traj.timestep * np.arange(traj.time.size)
    assert np.array_equal(traj.time, clock)  # the engine's clock, not MuJoCo's running sum


def test_forced_error_is_the_hold_and_rk4():
    """The amplitude error is the zero-order hold's (exact) plus RK4's (leading order):
    predicted to 2 % of itself; and it is second order, (Omega h)^2/24 at leading order."""
    s = system("forced_vibration")
    p = s.params({"damping_ratio": 0.1, "frequency_ratio": 0.7})
    result = compare.run(s, {"damping_ratio": 0.1, "frequency_ratio": 0.7})
    dt = result.timestep
    omega = 0.7 * W
    expected = (hold_error_forced(W, 0.1, omega, dt) + rk4_forced_error(W, 0.1, omega, dt)).real
    sim = result.quantities[0]
    assert (sim.simulated - sim.predicted) / sim.predicted == pytest.approx(expected, rel=0.02)
    assert expected == pytest.approx(-((omega * dt) ** 2) / 24, rel=0.01)
    assert p.frequency_ratio == 0.7


@pytest.mark.parametrize(("zeta", "r"), [(0.05, 1.0), (0.1, 0.7), (0.9, 10.0), (0.005, 0.05)])
def test_forced_exact_model_is_the_hold_and_rk4_to_leading_order(zeta, r):
    """RK4's steady state under the held force solved exactly (rk4_held_error, the
    tolerances' model) against its two parts derived apart: the hold's exact error
    (the exact discretization, scipy's expm) plus RK4's leading-order error under it.
    They agree to the next order: the gap falls as h^5 (measured 32x with h halved at each
    point, 2.8e-8 of 1.6e-4 at the defaults' T/100), more than 2^4 here."""
    omega = r * W
    gaps = []
    for h in (2 * math.pi / max(W, omega) / 100, 2 * math.pi / max(W, omega) / 200):
        exact = rk4_held_error(W, zeta, omega, h)
        parts = hold_error_forced(W, zeta, omega, h) + rk4_forced_error(W, zeta, omega, h)
        gaps.append(abs(exact - parts))
        assert gaps[-1] < 0.05 * abs(exact)
    assert gaps[1] < gaps[0] / 16


def test_forced_measured_after_the_transient():
    """A longer wait leaves the fitted amplitude unchanged (the transient is gone), while
    a fit started too early (t_s / 4) is off by far more than the tolerance: so the engine
    refuses such a duration (too short to measure), and the early fit is made here on the
    first part of the normal run's own samples."""
    s = system("forced_vibration")
    p = s.params({"damping_ratio": 0.02})
    tol = s.quantity("amplitude_ratio").tolerance_at(p, s.timestep(p))
    late = compare.run(s, {"damping_ratio": 0.02}, duration=s.duration(p) + 20.0)
    normal = compare.run(s, {"damping_ratio": 0.02})
    assert late.quantities[0].simulated == pytest.approx(normal.quantities[0].simulated, rel=1e-8)
    early_length = _settle(p) / 4 + 4.0
    with pytest.raises(InputError, match="too short to measure"):
        compare.run(s, {"damping_ratio": 0.02}, duration=early_length)
    n = int(round(early_length / normal.timestep)) + 1
    trimmed = [
        dataclasses.replace(
            tr,
            time=tr.time[:n],
            qpos=tr.qpos[:n],
            qvel=tr.qvel[:n],
            act=tr.act[:n],
            ctrl=tr.ctrl[:n],
            sensordata=tr.sensordata[:n],
        )
        for tr in normal.trajectories
    ]
    early = s.measure(trimmed, p)["amplitude_ratio"]
    predicted = s.predict(p)["amplitude_ratio"]
    # 4.5x the tolerance (11x when this lab's safety factor was 2; it is the one SAFETY = 5)
    assert s.quantity("amplitude_ratio").error(early, predicted) > 4 * tol


def test_isolation_crossover_at_root_two():
    s = system("vibration_isolation")
    points = [{"frequency_ratio": math.sqrt(2), "damping_ratio": z} for z in (0.05, 0.3, 0.7)]
    for result in compare.run_many(s, points):
        assert_within(result)
        # T = 1 at r = sqrt 2 whatever zeta, within the lab's tolerance at its step (the
        # default meets 1e-6 on the estimate: 1.0e-6 off at zeta = 0.05)
        crossover = result.quantities[0]
        assert crossover.simulated == pytest.approx(1.0, abs=crossover.tolerance)


def test_isolation_points():
    s = system("vibration_isolation")
    points = [
        {"frequency_ratio": 0.3},
        {"frequency_ratio": 1.0, "damping_ratio": 0.02},
        {"frequency_ratio": 6.0, "damping_ratio": 0.05},
    ]
    results = compare.run_many(s, points)
    for result in results:
        assert_within(result)
    # the base really performs the prescribed motion, to the base mass ratio
    traj = results[0].trajectories[0]
    p = s.params(points[0])
    y = phasor(traj.time[-2000:], traj.sensor("y")[-2000:], _forcing(p))
    assert abs(y) == pytest.approx(p.base_amplitude, rel=3 / BASE_MASS_RATIO)


def test_instruments_points():
    seis, acc = system("seismometer"), system("accelerometer")
    # r = 0.05: far below its range the seismometer reads almost nothing, a lead near pi
    for result in compare.run_many(
        seis,
        [
            {},
            {"frequency_ratio": 1.5, "damping_ratio": 0.2},
            {"frequency_ratio": 10.0, "damping_ratio": 0.7},
            {"frequency_ratio": 0.05},
        ],
    ):
        assert_within(result)
    for result in compare.run_many(
        acc,
        [
            {},
            {"frequency_ratio": 0.5, "damping_ratio": 0.05},
            {"frequency_ratio": 0.05},
            {"frequency_ratio": 8.0, "damping_ratio": 0.3},
        ],
    ):
        assert_within(result)
    # well above resonance the seismometer's error is small; the accelerometer's well below
    high = compare.run(seis, {"frequency_ratio": 10.0, "damping_ratio": 0.7})
    assert abs(high.quantities[0].simulated) < 0.01
    low = compare.run(acc, {"frequency_ratio": 0.05})
    assert abs(low.quantities[0].simulated) < 1e-3


#: the lead's hunt at the default accuracy (issue 12): random_points(seismometer, 2,
#: seed=912)[1]. Its phase error, -8.26e-7 rad, was 1.18x a tolerance built on the leading
#: (Omega h)^4 part of Z/Y's error alone
SEISMOMETER_HUNT = {
    "mass": 0.03371648427711305,
    "stiffness": 10.94696640433637,
    "damping_ratio": 0.08192242898858497,
    "frequency_ratio": 0.3248500505630284,
    "base_amplitude": 0.0002454320744281424,
    "window_periods": 47.567684155347045,
}


def test_seismometer_phase_where_its_leading_error_has_no_imaginary_part():
    """At zeta = 0.082, r = 0.325, w h = 0.243 the leading part of Z/Y's complex error,
    8.46e-6 - 1.38e-7 i, is nearly real (light damping), so the phase error is the next
    order's: the exact map of base and mass under the held force (held_base_ratio) is the
    run's amplitude error to 1e-14 and its phase error to 2e-13 rad (round-off, the same
    at h, h/2 and h/4) where the phase error is -8.21e-7, 2.31e-8, 3.74e-9: its gap to the
    leading part falls as h^5 (32.6x from h to h/2), and SAFETY x the leading imaginary
    part alone (6.9e-7) would not cover the phase at h."""
    s = system("seismometer")
    p = s.params(SEISMOMETER_HUNT)
    h = s.timestep(p)
    w, zeta, omega = _wn(p), p.damping_ratio, _forcing(p)
    ratio = theory.seismometer_ratio(p.frequency_ratio, zeta)
    gaps = []
    for step in (h, h / 2):
        result = compare.run(s, SEISMOMETER_HUNT, timestep=step)
        assert_within(result)
        amplitude, phase = result.quantities
        exact = _ratio_error(p, step)
        leading = rk4_forced_error(w, zeta, omega, step) + hold_error_base(w, zeta, omega, step)
        gaps.append(abs(exact - leading))
        assert amplitude.simulated - amplitude.predicted == pytest.approx(
            ratio * (abs(1 + exact) - 1), abs=5e-14
        )
        assert phase.simulated - phase.predicted == pytest.approx(cmath.phase(1 + exact), abs=1e-12)
        if step == h:
            assert abs(phase.simulated - phase.predicted) > SAFETY * abs(leading.imag)
    assert 2**4.5 < gaps[0] / gaps[1] < 2**5.5


def test_seismometer_amplitude_far_below_its_range_at_a_fine_accuracy():
    """random_points(seismometer, 2, seed=900)[0], r = 0.072, where |Z/Y| = 0.0052: at
    --accuracy 1e-8 the amplitude error (absolute, of |Z/Y| - 1) is 2.3e-11, and the
    transient's part of its tolerance is RESIDUAL of Z, so it scales with |Z/Y| (it was 2e-9
    unscaled: 96x the error; 9.8x now, the floor most of it)."""
    s = system("seismometer")
    values = {
        "mass": 2.7817216631064285,
        "stiffness": 3.404172519850378,
        "damping_ratio": 0.04601003668016974,
        "frequency_ratio": 0.0723638071659892,
        "base_amplitude": 0.0001687283626172743,
        "window_periods": 48.40088051899384,
    }
    result = compare.run(s, values, accuracy=1e-8)
    assert_within(result)
    amplitude = result.quantities[0]
    assert amplitude.tolerance < 20 * amplitude.error


@pytest.mark.parametrize(("zeta", "r"), [(0.6, 4.0), (0.7, 0.2), (0.0819, 0.3249), (0.005, 1.0)])
def test_base_exact_model_is_the_hold_and_rk4_to_leading_order(zeta, r):
    """The sampled steady Z/Y of RK4's map of base and mass under the held force, solved
    exactly (held_base_ratio, the base-excited tolerances' model), against its two parts
    derived apart: the hold's exact error on an infinitely heavy base (hold_error_base,
    scipy's expm) plus RK4's leading-order error under it (rk4_forced_error). They agree
    to the next order: the gap falls as h^5 (31.2x to 34x with h halved, T/100 to T/400,
    at these points), 0.04 % to 1.6 % of the error at T/100 (10 % at r = 2, zeta = 0.1,
    16 % at r = 0.05, where the leading imaginary part nearly vanishes)."""
    omega = r * W
    gaps = []
    for h in (2 * math.pi / max(W, omega) / 100, 2 * math.pi / max(W, omega) / 200):
        held, continuous = held_base_ratio(W, zeta, omega, h)
        exact = held / continuous - 1
        parts = rk4_forced_error(W, zeta, omega, h) + hold_error_base(W, zeta, omega, h)
        gaps.append(abs(exact - parts))
        assert gaps[-1] < 0.05 * abs(exact)
    assert 2**4.5 < gaps[0] / gaps[1] < 2**5.5


def test_base_exact_model_takes_the_base_reaction():
    """The base's 1e-4 reaction (BASE_MASS_RATIO) moves the sampled Z/Y: at the
    seismometer's hunt point its error differs from an infinitely heavy base's
    (base_mass_ratio 1e12) by 1.5e-10 rad in phase, which the run reads (to 2e-13 rad:
    test above); both tend to the same continuous ratio."""
    s = system("seismometer")
    p = s.params(SEISMOMETER_HUNT)
    h = s.timestep(p)
    args = (_wn(p), p.damping_ratio, _forcing(p), h)
    held, continuous = held_base_ratio(*args)
    heavy, heavy_continuous = held_base_ratio(*args, base_mass_ratio=1e12)
    assert heavy_continuous == continuous
    shift = cmath.phase(held / heavy)
    assert 1e-10 < abs(shift) < 2e-10


def test_transients_points():
    for result in compare.run_many(
        system("step_response"),
        [
            {"damping_ratio": 0.0},
            {"damping_ratio": 0.5},
            {"damping_ratio": 0.9, "stiffness": 400.0},
        ],
    ):
        assert_within(result)
    undamped = compare.run(system("step_response"), {"damping_ratio": 0.0})
    assert undamped.quantities[0].simulated == pytest.approx(1.0, abs=1e-5)  # peak 2 F0/k
    for result in compare.run_many(
        system("rectangular_pulse"),
        [
            {"pulse_ratio": r, "damping_ratio": z}
            for r in (0.02, 0.25, 0.5, 1.0, 2.5)
            for z in (0.0, 0.2)
        ],
    ):
        assert_within(result)
    for result in compare.run_many(
        system("impulse_response"),
        [{"damping_ratio": 0.0}, {"damping_ratio": 0.6}, {"pulse_ratio": 0.002}],
    ):
        assert_within(result)


def test_impulse_blow_error_is_second_order():
    """Undamped, the blow's peak is the impulse's times sinc(w tau/2): (w tau)^2/24 low."""
    s = system("impulse_response")
    result = compare.run(s, {"damping_ratio": 0.0, "pulse_ratio": 0.02})
    q = result.quantities[0]
    wtau = W * 0.02
    assert q.simulated / q.predicted == pytest.approx(math.sin(wtau / 2) / (wtau / 2), rel=1e-6)


# ---- what each integrator does to a damping ratio ------------------------------------------


def one_step_damping(traj) -> tuple[float, float]:
    """Damping ratio and natural frequency of the simulated one-step map s_k+1 = Phi s_k,
    fitted to the states by least squares (exact for a linear integrator)."""
    states = np.stack([traj.sensor("x"), traj.sensor("x_rate")])
    phi = states[:, 1:] @ np.linalg.pinv(states[:, :-1])
    mu = np.linalg.eigvals(phi)
    lam = np.log(mu[np.argmax(mu.imag)]) / traj.timestep
    return float(-lam.real / abs(lam)), float(abs(lam))


def test_what_each_integrator_does_to_a_damping_ratio():
    """zeta = 0.05 at h = T/100: RK4's map is exactly T4(hA) (zeta off by 4e-7 relative,
    as ln T4(h lambda)/h predicts to 1e-9); Euler, implicit and implicitfast lower it by
    0.17 %; `discrete` adds about w h/2 to it (+62 %), and halving h halves that."""
    s = system("free_vibration")
    found = {}
    for integrator in ("RK4", "Euler", "implicit", "implicitfast", "discrete"):
        for dt in (0.01, 0.005):
            r = compare.run(s, {"damping_ratio": 0.05}, integrator=integrator, timestep=dt)
            found[integrator, dt] = one_step_damping(r.trajectories[0])[0]
    assert found["RK4", 0.01] == pytest.approx(rk4_effective(W, 0.05, 0.01)[1], rel=1e-9)
    assert abs(found["RK4", 0.01] / 0.05 - 1) < 1e-6
    for integrator in ("Euler", "implicit", "implicitfast"):
        assert -3e-3 < found[integrator, 0.01] / 0.05 - 1 < -1e-3
    added = found["discrete", 0.01] - 0.05
    assert added == pytest.approx(W * 0.01 / 2, rel=0.05)
    assert found["discrete", 0.005] - 0.05 == pytest.approx(added / 2, rel=0.1)


# ---- helpers and bad inputs ------------------------------------------------------------------


def test_hermite_peaks_on_a_known_signal():
    t = np.arange(0, 3, 0.05)
    w, s = 2.0, 0.1
    x = np.exp(-s * t) * np.sin(w * t)
    v = np.exp(-s * t) * (w * np.cos(w * t) - s * np.sin(w * t))
    a = np.exp(-s * t) * ((s * s - w * w) * np.sin(w * t) - 2 * s * w * np.cos(w * t))
    times, peaks = maxima(t, x, v, a)
    exact_t = (math.atan2(w, s) + 2 * math.pi * np.arange(times.size)) / w
    assert np.max(np.abs(times - exact_t)) < 1e-5
    # the quintic reading: under h^6 |lambda|^6/46080 = 2.2e-11 (the cubic's was 1e-6)
    assert np.max(np.abs(peaks - np.exp(-s * exact_t) * np.sin(w * exact_t))) < 3e-11
    omega = 3.0
    signal = 0.2 + 0.01 * t + 1.5 * np.sin(omega * t - 0.4)
    assert phasor(t, signal, omega) == pytest.approx(1.5 * np.exp(-0.4j), abs=1e-12)


def test_bad_parameters_refused():
    with pytest.raises(InputError, match="damping_ratio"):
        system("forced_vibration").params({"damping_ratio": 0.005, "frequency_ratio": 10.0})
    with pytest.raises(InputError, match="damping_ratio"):
        system("vibration_isolation").params({"damping_ratio": 0.005, "frequency_ratio": 10.0})
    with pytest.raises(InputError, match="damping_ratio"):
        system("forced_vibration").params({"damping_ratio": 0.0})  # never settles
    with pytest.raises(InputError, match="overdamped_ratio"):
        system("damping_regimes").params({"overdamped_ratio": 1.0})
    with pytest.raises(InputError, match="damping_ratio"):
        system("free_vibration").params({"damping_ratio": 1.0})  # no oscillation to measure


def test_midpoint_hold_has_no_phase_error_and_an_endpoint_hold_lags_by_half_a_step():
    """Why the labs sample the force at step midpoints: the same run with the force sampled
    at the start of each step lags by Omega h/2 (first order), the midpoint hold only by
    RK4's and the aliasing's tiny amounts; both amplitudes are low by (Omega h)^2/24."""
    from labs.engine.build import build_model, initial_states
    from labs.engine.simulate import simulate

    s = system("forced_vibration")
    p = s.params({"damping_ratio": 0.1, "frequency_ratio": 0.8})
    model = build_model(s, p)
    dt, nstep = model.opt.timestep, round(s.duration(p) / model.opt.timestep)
    omega = _forcing(p)
    lags = {}
    for name, offset in (("midpoint", 0.5), ("start", 0.0)):
        force = p.force_amplitude * np.sin(omega * (np.arange(nstep) + offset) * dt)
        traj = simulate(
            model, initial_states(s, model, p), nstep, controls=force.reshape(1, nstep, 1)
        )[0]
        window = traj.time >= traj.time[-1] - 4 * 2 * math.pi / omega
        ratio = phasor(traj.time[window], traj.sensor("x")[window], omega)
        lags[name] = _lag(ratio) - theory.phase_angle(0.8, 0.1)
    assert abs(lags["midpoint"]) < 1e-5
    assert lags["start"] == pytest.approx(omega * dt / 2, rel=1e-3)


def test_more_damping_isolates_worse_above_the_crossover():
    s = system("vibration_isolation")
    light, heavy = compare.run_many(
        s,
        [
            {"frequency_ratio": 3.0, "damping_ratio": 0.05},
            {"frequency_ratio": 3.0, "damping_ratio": 0.5},
        ],
    )
    assert light.quantities[0].simulated < heavy.quantities[0].simulated < 1


@pytest.mark.parametrize("zeta, r", [(0.01, 1.0), (0.2, 0.6), (0.05, 2.5)])
def test_harmonic_response_from_rest_solves_the_equation(zeta, r):
    """Steady state plus transient from rest against solve_ivp of x'' + 2 zeta w x' + w^2 x
    = w^2 x_st sin(Omega t)."""
    t = np.linspace(0, 10, 1001)
    omega = r * W
    sol = integrate.solve_ivp(
        ode(zeta, lambda s: W * W * 0.02 * math.sin(omega * s)),
        (0, 10),
        [0.0, 0.0],
        t_eval=t,
        rtol=1e-12,
        atol=1e-15,
        method="DOP853",
    )
    x = theory.harmonic_response_from_rest(t, 0.02, W, zeta, r)
    assert np.max(np.abs(x - sol.y[0])) < 1e-10


def test_forced_whole_history_light_damping_at_resonance():
    """zeta = 0.01 at r = 1: the amplitude builds up over hundreds of periods; the whole
    simulated history follows the closed form from rest, low by the held force's
    sinc(Omega h/2) (the response is linear in the force). The rest is smaller: the
    staircase's start (its first step holds F0 sin(Omega h/2), not the ramp) leaves an
    O(h^2) transient of its own, measured at 8 % of the sinc term, and RK4's O(h^4)."""
    s = system("forced_vibration")
    values = {"damping_ratio": 0.01}
    p = s.params(values)
    traj = compare.run(s, values).trajectories[0]
    exact = s.analytic_qpos(p, traj.time)[:, 0]
    omega_h = _forcing(p) * traj.timestep
    sinc = math.sin(omega_h / 2) / (omega_h / 2)
    peak = np.max(np.abs(exact))
    error = np.max(np.abs(traj.sensor("x") - exact)) / peak
    assert 0.5 * (1 - sinc) < error < 2 * (1 - sinc)
    assert np.max(np.abs(traj.sensor("x") - sinc * exact)) / peak < 0.5 * (1 - sinc)


def test_forced_phase_at_a_fine_accuracy_is_read_against_the_drive():
    """issue 12: at --accuracy 1e-6 (h = T/1293, 9.3e4 steps) the drive frequency read
    from the controls at lag 1 is off by about 1e-11 of itself (acos near 1 amplifies the
    sums' rounding by 1/(Omega h)^2), and a phase fitted against t = 0 moves by dOmega
    t_mean (t_mean = 70 s): 3.9e-9 rad against a 2.6e-9 tolerance. Read at a lag of a
    quarter period the frequency is exact to 1e-14, and the phase, read as the lag behind
    the drive's own phasor, is its error model (RK4's steady state and the transient's
    part) to 1e-12 rad."""
    s = system("forced_vibration")
    p = s.params({})
    result = compare.run(s, {}, accuracy=1e-6)
    assert_within(result)
    phase = result.quantities[1]
    assert phase.name == "phase"
    model = -cmath.phase(1 + forced_error(p, result.timestep))
    assert phase.simulated - phase.predicted == pytest.approx(model, abs=1e-12)
    # the mechanism: the lag-1 reading's error, and the phase it gives against t = 0
    traj = result.trajectories[0]
    t = traj.time
    omega = drive_frequency(traj)
    assert abs(omega / _forcing(p) - 1) < 1e-14
    lag_one = _lagged_angle(traj.ctrl[:-1, 0], 1) / traj.timestep
    shift = lag_one - _forcing(p)
    assert 1e-12 < abs(shift / omega) < 1e-10
    window = t >= t[-1] - p.window_periods * 2 * math.pi / lag_one - 1e-9
    response = phasor(t[window], traj.sensor("x")[window], lag_one)
    against_zero = _lag(response / p.force_amplitude)
    assert against_zero - phase.simulated == pytest.approx(shift * t[window].mean(), rel=0.05)
    assert abs(against_zero - phase.predicted) > phase.tolerance


#: points of forced_vibration whose margins are checked at a fine accuracy: the defaults,
#: r at its minimum, both corners, and three seeded in-range points
def _forced_points():
    s = system("forced_vibration")
    return [{}, {"frequency_ratio": 0.05}, *corner_points(s), *random_points(s, 3, seed=12)]


def _forced_margins(accuracy: float, points) -> list[str]:
    """tolerance / error of both quantities at each point, those over 10 or failing."""
    s = system("forced_vibration")
    bad = []
    for values in points:
        result = compare.run(s, values, accuracy=accuracy)
        for q in result.quantities:
            margin = q.tolerance / q.error if q.error > 0 else math.inf
            if not (q.passed and margin <= 10):
                bad.append(f"{q.name} at {values}: {q.error:.3g} against {q.tolerance:.3g}")
    return bad


def test_forced_margins_at_a_fine_accuracy():
    """issue 12: at --accuracy 1e-6 the phase's tolerance was 2e-9 of a transient bound
    (the largest starting transient, 1e-9 at the window's start, x2) over errors of 1e-12
    to 1e-10 rad: margins 44 at the defaults, 332 at r = 0.05, 1691 at the largest corner,
    and 213 at a seeded point at 1e-4 (RK4's |dX/X| in place of its phase part). Now
    each quantity's tolerance is SAFETY x its error model (RK4's steady state solved
    exactly, the transient's actual part in the fit) plus what the fit resolves: every
    margin within 5 to 10 at 1e-4 and 1e-6 (about 7 s of CPU)."""
    points = _forced_points()
    assert not _forced_margins(1e-4, points) + _forced_margins(1e-6, points)


@pytest.mark.slow
def test_forced_margins_at_1e8():
    """The same at --accuracy 1e-8, at the points that cost under 1.5 M steps (the lightly
    damped seeded point takes 3.1 M: left out; about 25 s of CPU)."""
    s = system("forced_vibration")
    points = [{}, {"frequency_ratio": 0.05}, *corner_points(s), *random_points(s, 2, seed=12)]
    assert not _forced_margins(1e-8, points)


# ---- the transients' peaks: the quintic reading and RK4's error to every order -------------

#: step_response's second seeded study point (tests/test_convergence_points.py), which read
#: order 3.64 with the cubic Hermite reading of the peak
STEP_POINT = {
    "mass": 5.2518,
    "stiffness": 7.6702,
    "damping_ratio": 0.1025,
    "force_amplitude": 0.0046,
}


def test_rk4_free_error_is_the_map_iterated():
    """RK4's samples of a free vibration are T4(hA)^n s0; rk4_free_error is their error to
    rounding (the leading order is 1.7x it at w h = 0.5)."""
    w, zeta, h = 2.0, 0.1, 0.25
    a = np.array([[0.0, 1.0], [-w * w, -2 * zeta * w]])
    ha = h * a
    t4 = np.eye(2) + ha + ha @ ha / 2 + ha @ ha @ ha / 6 + ha @ ha @ ha @ ha / 24
    s = np.array([0.3, -0.2])
    times, states = [0.0], [s]
    for _ in range(40):
        s = t4 @ s
        states.append(s)
        times.append(times[-1] + h)
    states = np.array(states)
    exact_x, exact_v = theory.free_response(np.array(times), 0.3, -0.2, w, zeta)
    ex, ev = rk4_free_error(np.array(times), 0.3, -0.2, w, zeta, h)
    np.testing.assert_allclose(ex, states[:, 0] - exact_x, atol=1e-15)
    np.testing.assert_allclose(ev, states[:, 1] - exact_v, atol=1e-15)


def test_step_peak_error_is_rk4s_to_every_order():
    """Down the study's ladder at the seeded point, the overshoot's error is RK4's at the
    peak time to 1 % (8.42e-6, 7.10e-7, 4.98e-8, 3.28e-9 against rk4_free_error's 8.49e-6,
    7.10e-7, 4.97e-8, 3.27e-9; the leading order said 1.41e-5 on the coarsest rung), and
    the study reads order 3.76 (3.64 with the cubic reading)."""
    s = system("step_response")
    result = compare.convergence(s, STEP_POINT)
    assert result.passed and result.passed_by == "order"
    assert abs(result.observed_order - 3.76) < 0.02, result.observed_order
    p = s.params(STEP_POINT)
    x_st = p.force_amplitude / p.stiffness
    t_p = np.array([theory.step_peak_time(_wn(p), p.damping_ratio)])
    for error, dt in zip(result.errors, result.timesteps, strict=True):
        model = rk4_free_error(t_p, -x_st, 0.0, _wn(p), p.damping_ratio, dt)[0][0] / x_st
        reading = peak_reading_error(_wn(p), p.damping_ratio, dt) * theory.step_overshoot(
            p.damping_ratio
        )
        assert abs(error - abs(model)) <= reading + 1e-3 * abs(model), (dt, error, model)


def test_quintic_reading_of_the_exact_step_response():
    """The reading's own error, from the exact response's samples at the study's coarsest
    rung: 4.2e-10 of x_st, where the cubic reading of x and v had read -1.8e-6 (the
    quintic's bound, its own part of peak_reading_error, 1.2e-9)."""
    s = system("step_response")
    p = s.params(STEP_POINT)
    w, zeta = _wn(p), p.damping_ratio
    x_st = p.force_amplitude / p.stiffness
    h = 2 * s.timestep(p)
    t = np.arange(0, s.duration(p), h)
    dx, v = theory.free_response(t, -x_st, 0.0, w, zeta)
    a = -2 * zeta * w * v - w * w * dx
    _, peaks = maxima(t, x_st + dx, v, a)
    error = abs(peaks[0] / x_st - 1 - theory.step_overshoot(zeta))
    own = 1 / 46080 * (w * h) ** 6 / math.sqrt(1 - zeta**2) * theory.step_overshoot(zeta)
    assert 1e-11 < error < own


def test_pulse_study_refused_where_rk4s_next_term_flattens_its_ladder():
    """rectangular_pulse's first seeded point (t1/T 1.11, zeta 0.048: the peak inside the
    pulse, where RK4's h^4 error is small) read 3.25 with the cubic reading; its errors
    without it, 4.76e-7, 4.74e-8, 3.51e-9, 2.36e-10, are RK4's own (the model's slope over
    the ladder 3.67), and the ladder moved into the model's asymptotic range would read
    estimates under the measurement floor: the study is refused, naming the timestep."""
    s = system("rectangular_pulse")
    values = {
        "mass": 0.021088,
        "stiffness": 611.9602,
        "damping_ratio": 0.047701,
        "force_amplitude": 7.8209,
        "pulse_ratio": 1.1111,
    }
    with pytest.raises(InputError, match="cannot show its order.*timestep of"):
        s.convergence_at(s.params(values))
    assert compare.run(s, values).passed


def test_pulse_study_keeps_an_odd_pulse_whole_on_its_coarsest_rung():
    """The pulse in an even number of steps: at t1/T = 0.25 (25 steps at T/100) the 2x
    rung had ended it half a step off and read 0.034 off the shock spectrum."""
    s = system("rectangular_pulse")
    values = {"pulse_ratio": 0.25, "damping_ratio": 0.2}
    p = s.params(values)
    steps = p.pulse_ratio * 2 * math.pi / _wn(p) / s.timestep(p)
    assert abs(steps - 26) < 1e-9
    result = compare.convergence(s, values)
    assert result.passed and max(result.errors) < 1e-6, result


def test_undamped_peaks_pass_within_tolerance():
    """Undamped, RK4's h^4 error at a peak vanishes and the studies read order 5.0: every
    rung's error under its tolerance (RK4's to every order: the leading order said 2e-10
    at a peak inside the pulse whose error is 6.7e-7)."""
    for name, values in (
        ("step_response", {"damping_ratio": 0.0}),
        ("rectangular_pulse", {"pulse_ratio": 1.0}),
    ):
        result = compare.convergence(system(name), values)
        assert result.passed_by == "within tolerance", (name, result)
        assert abs(result.observed_order - 5) < 0.05
        # the tolerances less the floor are SAFETY x the model, which the errors meet to 1 %
        margins = [(t - FLOOR) / e for t, e in zip(result.tolerances, result.errors, strict=True)]
        assert all(0.98 * SAFETY < m < 1.05 * SAFETY for m in margins), (name, margins)


def test_pulse_peak_read_with_the_acceleration_the_step_ends_with():
    """At t1/T = 0.515 (zeta 0.2) the peak falls in the pulse's last step, whose end sample
    records x'' with the force off: read with that step's own x'' at its end
    (interval_accelerations) the peak is off by 1.5e-7 (tolerance 7.5e-7); with the
    recorded one, 5.9e-5."""
    s = system("rectangular_pulse")
    values = {"pulse_ratio": 0.515, "damping_ratio": 0.2}
    result = compare.run(s, values)
    assert result.passed
    traj, p = result.trajectories[0], s.params(values)
    t, x, v = traj.time, traj.sensor("x"), traj.sensor("x_rate")
    a, a_end = interval_accelerations(traj)
    peak = {q.name: q for q in result.quantities}["peak_ratio"]
    x_st = p.force_amplitude / p.stiffness
    _, own = maxima(t, x, v, a, a_end)
    _, recorded = maxima(t, x, v, a)
    assert abs(own.max() / x_st - peak.predicted) < peak.tolerance
    assert abs(recorded.max() / x_st - peak.predicted) > 10 * peak.tolerance
