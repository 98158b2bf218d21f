"""Rutherford scattering: the hyperbola through the start against a DOP853 integration and
against Rutherford's formula far out; the simulation against it at random in-range points;
the cross-section's shape; refusals."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate

from analytic import rutherford as theory
from labs.engine import compare
from labs.engine.errors import InputError


@pytest.mark.parametrize("impact", [0.1, 1.0, 10.0])
def test_the_hyperbola_through_the_start_matches_an_integration(impact):
    k, m, v, start = 1.0, 1.0, 1.0, 20.0

    def rhs(t, y):
        r3 = (y[0] ** 2 + y[1] ** 2) ** 1.5
        return [y[2], y[3], k / m * y[0] / r3, k / m * y[1] / r3]

    def back(t, y):
        return math.hypot(y[0], y[1]) - start

    back.direction = 1
    back.terminal = True
    y0 = [-math.sqrt(start**2 - impact**2), impact, v, 0.0]
    solution = integrate.solve_ivp(
        rhs, (0, 500), y0, method="DOP853", rtol=1e-12, atol=1e-14, events=back, first_step=1e-3
    )
    vx, vy = solution.y_events[0][-1][2:]
    assert math.atan2(vy, vx) == pytest.approx(
        theory.deflection_between(k, m, v, impact, start), abs=1e-9
    )
    assert solution.t_events[0][-1] == pytest.approx(
        theory.transit_time(k, m, v, impact, start), rel=1e-9
    )
    r = np.hypot(solution.y[0], solution.y[1])
    assert r.min() == pytest.approx(theory.closest_approach(k, m, v, impact, start), rel=1e-3)


def test_far_out_the_deflection_is_rutherfords():
    for impact in (0.3, 1.0, 3.0):
        far = theory.deflection_between(1.0, 1.0, 1.0, impact, 1e8)
        assert far == pytest.approx(theory.rutherford_angle(1.0, 1.0, 1.0, impact), abs=1e-7)
    # head-on from far: the closest approach is 2 k/(m v0^2)
    assert theory.closest_approach(1.0, 1.0, 1.0, 1e-6, 1e9) == pytest.approx(2.0, rel=1e-6)
    # Rutherford's cross-section at 90 degrees: (k/(2 m v0^2))^2/sin^4(pi/4) = 1
    assert theory.cross_section(1.0, 1.0, 1.0, math.pi / 2) == pytest.approx(1.0)


def test_rutherford_at_random_points_in_range(registry):
    system = registry.get("rutherford")
    rng = np.random.default_rng(7)
    points = []
    while len(points) < 8:
        values = {
            "impact_parameter": float(10 ** rng.uniform(-1, 1)),
            "speed": float(10 ** rng.uniform(math.log10(0.3), math.log10(3))),
            "strength": float(10 ** rng.uniform(-1, 1)),
            "mass": float(10 ** rng.uniform(-1, 1)),
            "start": float(rng.uniform(20, 100)),
        }
        try:
            system.params(values)
        except InputError:
            continue
        points.append(values)
    for values in [{}, *points]:
        result = compare.run(system, values)
        failed = [(q.name, q.error, q.tolerance) for q in result.quantities if not q.passed]
        assert not failed, (values, failed)


def test_the_cross_section_shape_from_a_sweep(registry):
    """dsigma/dOmega = (b/sin theta) |db/dtheta| from simulated deflections at neighbouring
    b, against Rutherford's 1/sin^4(theta/2) shape (r0 = 100 m: the finite start shifts the
    angles by about 0.01 rad, and the derivative by a few per cent)."""
    system = registry.get("rutherford")
    impacts = np.array([0.9, 1.0, 1.1])
    results = compare.run_many(
        system, [{"impact_parameter": float(b), "start": 100.0} for b in impacts]
    )
    theta = np.array(
        [next(q.simulated for q in r.quantities if q.name == "deflection") for r in results]
    )
    slope = (impacts[2] - impacts[0]) / (theta[2] - theta[0])
    measured = impacts[1] / math.sin(theta[1]) * abs(slope)
    assert measured == pytest.approx(theory.cross_section(1.0, 1.0, 1.0, theta[1]), rel=0.05)


def test_out_of_the_measured_span_is_refused(registry):
    system = registry.get("rutherford")
    with pytest.raises(InputError, match="cot"):
        system.params({"impact_parameter": 0.1, "strength": 10.0})
    with pytest.raises(InputError, match="reach"):
        system.params({"strength": 5.0, "mass": 0.5, "impact_parameter": 10.0})
