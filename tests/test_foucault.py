"""Foucault pendulum: the closed form (with Airy's term) against a DOP853 integration of
the spherical pendulum in the Earth's frame, the lab's simulation against it, the
Earth's numbers mapped back."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate

from analytic import foucault as theory
from labs.engine import compare
from labs.engine.errors import InputError
from labs.particles import foucault


def test_paris_turns_once_in_31_8_hours():
    # the Pantheon, 48.846 degrees north: 23.934 h / sin(lat) = 31.79 h ("about 32 hours")
    period = theory.precession_period(theory.EARTH_RATE, math.radians(48.846)) / 3600
    assert period == pytest.approx(31.79, abs=0.005)
    assert theory.precession_period(theory.EARTH_RATE, math.pi / 2) / 3600 == pytest.approx(
        23.934, abs=1e-3
    )


def _plane_rate_by_integration(
    amplitude, rate, latitude, length=1.0, g=9.81, swings=12, samples_per_swing=200
):
    """The plane's clockwise rate from DOP853 on the bob's Cartesian equations with the rod
    as a constraint force (Lagrange multiplier), Coriolis -2 Omega x v, rtol 1e-10."""
    omega = np.array([0.0, rate * math.cos(latitude), rate * math.sin(latitude)])

    def rhs(t, y):
        r, v = y[:3], y[3:]
        applied = np.array([0.0, 0.0, -g]) - 2 * np.cross(omega, v)
        # the rod's tension keeps |r| = L: a = applied - r (r.applied + v.v)/L^2
        tension = (r @ applied + v @ v) / (r @ r)
        return np.concatenate([v, applied - tension * r])

    start = [length * math.sin(amplitude), 0.0, -length * math.cos(amplitude), 0, 0, 0]
    period = 2 * math.pi * math.sqrt(length / g)
    times = np.linspace(0, swings * period, swings * samples_per_swing + 1)
    solution = integrate.solve_ivp(
        rhs, (0, times[-1]), start, method="DOP853", rtol=1e-10, atol=1e-12, t_eval=times
    )
    x, y = solution.y[0], solution.y[1]
    rho2 = x * x + y * y
    peaks = np.flatnonzero((rho2[1:-1] > rho2[:-2]) & (rho2[1:-1] >= rho2[2:])) + 1
    plane = np.unwrap(2 * np.arctan2(y[peaks], x[peaks])) / 2
    return -np.polyfit(times[peaks], plane, 1)[0]


def test_the_airy_corrected_rate_matches_an_integration():
    rate, latitude = 0.0729, 0.8526
    for amplitude in (0.05, 0.15):
        integrated = _plane_rate_by_integration(amplitude, rate, latitude)
        plain = theory.precession_rate(rate, latitude)
        corrected = theory.airy_corrected_rate(rate, latitude, amplitude)
        # the Airy term is resolved: the corrected form is nearer by far
        assert abs(integrated - corrected) < 0.1 * abs(integrated - plain)
        assert integrated == pytest.approx(corrected, rel=2e-4)


def test_the_exact_vertical_rate_matches_an_integration_beyond_airy():
    """analytic.foucault.coriolis_pendulum_rate (the apsidal precession in axes turning at
    W, by quadrature) against DOP853 on the Cartesian equations at the pole, where the
    Earth rate is vertical: at 0.15 rad the closed form misses 4e-5 (about 0.08 theta0^4),
    the exact rate a tenth of that at most (the integration's peaks, sampled 4000 times
    a swing, resolve the plane to about 3e-6 of the rate). Its first-order terms,
    -(W/w0)^2 theta0^2/8 and the sin^2 of Airy's, at a small amplitude (1e-3 rad, where
    theta0^4 is 1e-12)."""
    rate, latitude, w0 = 0.0729, math.pi / 2, math.sqrt(9.81)
    amplitude = 0.15
    integrated = _plane_rate_by_integration(
        amplitude, rate, latitude, swings=12, samples_per_swing=4000
    )
    exact = theory.coriolis_pendulum_rate(rate, latitude, amplitude, w0)
    closed = theory.airy_corrected_rate(rate, latitude, amplitude)
    assert 3e-5 < exact / closed - 1 < 5e-5
    assert abs(integrated / exact - 1) < 0.1 * abs(exact / closed - 1)
    small, fast = 1e-3, 0.3
    series = fast * (1 - 3 / 8 * math.sin(small) ** 2 - (fast / w0) ** 2 * small**2 / 8)
    exact = theory.coriolis_pendulum_rate(fast, latitude, small, w0)
    assert exact / series - 1 == pytest.approx(0.0, abs=0.02 * (fast / w0) ** 2 * small**2 / 8)


POINTS = [
    {},
    {"amplitude": 0.2},
    {"earth_rate_scale": 3000.0, "latitude": 1.5708},
    # Omega/w0 = 0.0989, just inside the lab's limit of 0.1
    {"length": 100.0, "earth_rate_scale": 425.0},
    {"amplitude": 0.01, "earth_rate_scale": 100.0, "latitude": 0.1},
]


def test_foucault_at_several_points(registry):
    system = registry.get("foucault")
    for values, result in zip(POINTS, compare.run_many(system, POINTS), strict=True):
        failed = [(q.name, q.error, q.tolerance) for q in result.quantities if not q.passed]
        assert not failed, (values, failed)


def test_a_model_earth_too_fast_against_the_swing_is_refused(registry):
    """Omega/w0 above 0.1: at 0.3 to 0.4 the rate erred by 5.5e-4 to 6.3e-4, beyond the
    measured (Omega/w0)^2 term; refused with the largest scale that is accepted."""
    system = registry.get("foucault")
    with pytest.raises(InputError, match=r"earth_rate_scale <= 429\.5"):
        system.params({"length": 100.0, "earth_rate_scale": 430.0})
    system.params({"length": 100.0, "earth_rate_scale": 429.0})


def test_the_horizontal_earth_rate_is_inside_the_tolerance_at_a_low_latitude(registry):
    """The point tests/test_ranges.py found failing: at latitude 0.102 rad, amplitude 0.149
    rad and 87 swings the horizontal Earth rate shifts the measured rate by 2.4e-4 (the
    closed form has the vertical part only); its measured bound is in the tolerance, and
    the tolerance is still far below that shift's size without the term."""
    system = registry.get("foucault")
    values = {
        "length": 9.135,
        "g": 2.092,
        "latitude": 0.102,
        "earth_rate_scale": 100.5,
        "amplitude": 0.1494,
        "swings": 87.0,
    }
    q = {x.name: x for x in compare.run(system, values).quantities}["precession_rate"]
    assert q.passed, (q.error, q.tolerance)
    assert q.error > 1e-4  # the shift is real: the closed form alone misses it
    p = system.params(values)
    assert foucault.horizontal_rate_gap(p) > q.error  # the term is what covers it


def test_the_rate_follows_sin_latitude_and_maps_back_to_the_earth(registry):
    system = registry.get("foucault")
    latitudes = (0.3, 0.8526, 1.4)
    results = compare.run_many(system, [{"latitude": lat} for lat in latitudes])
    for latitude, result in zip(latitudes, results, strict=True):
        q = {x.name: x for x in result.quantities}
        ratio = q["precession_rate"].simulated / math.sin(latitude)
        assert ratio == pytest.approx(1000 * theory.EARTH_RATE * (1 - 3 / 8 * 0.05**2), rel=1e-5)
        assert q["earth_precession_period"].simulated == pytest.approx(
            theory.precession_period(theory.EARTH_RATE, latitude) / 3600 / (1 - 3 / 8 * 0.05**2),
            rel=1e-5,
        )
