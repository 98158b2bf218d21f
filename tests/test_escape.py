"""Escape: the area-law time against Barker's and the hyperbolic Kepler equation and a
DOP853 integration; the simulation against the closed forms across the declared ranges."""

from __future__ import annotations

import math

import pytest
from scipy import integrate

from analytic import kepler as theory
from labs.engine import compare
from labs.engine.errors import InputError


@pytest.mark.parametrize("ratio", [1.0, 1.2, 2.0, 3.0])
def test_the_time_to_a_distance_three_ways(ratio):
    mu, rp, r = 1.0, 0.5, 5.0
    v = ratio * theory.escape_speed(mu, rp)
    area_law = theory.time_to_distance(mu, rp, v, r)
    if ratio == 1.0:
        assert area_law == pytest.approx(theory.parabolic_time_to_distance(mu, rp, r), rel=1e-12)
    else:
        assert area_law == pytest.approx(
            theory.hyperbolic_time_to_distance(mu, rp, v, r), rel=1e-12
        )

    def rhs(t, y):
        r3 = (y[0] ** 2 + y[1] ** 2) ** 1.5
        return [y[2], y[3], -mu * y[0] / r3, -mu * y[1] / r3]

    def reached(t, y):
        return math.hypot(y[0], y[1]) - r

    reached.terminal = True
    solution = integrate.solve_ivp(
        rhs, (0, 100), [rp, 0, 0, v], method="DOP853", rtol=1e-12, atol=1e-14, events=reached
    )
    assert solution.t_events[0][0] == pytest.approx(area_law, rel=1e-9)
    x, y, vx, vy = solution.y_events[0][0]
    assert math.atan2(y, x) == pytest.approx(theory.true_anomaly_at(mu, rp, v, r), abs=1e-9)
    assert math.hypot(vx, vy) == pytest.approx(theory.speed_at(mu, rp, v, r), rel=1e-9)


def test_escape_speed_and_the_hyperbola():
    mu, rp = 2.0, 0.4
    escape = theory.escape_speed(mu, rp)
    assert theory.hyperbola_eccentricity(mu, rp, escape) == pytest.approx(1.0, rel=1e-15)
    # the asymptote: far out the polar angle tends to arccos(-1/e)
    v = 1.5 * escape
    e = theory.hyperbola_eccentricity(mu, rp, v)
    assert theory.true_anomaly_at(mu, rp, v, 1e12) == pytest.approx(
        theory.asymptote_angle(e), abs=1e-9
    )
    assert theory.speed_at(mu, rp, v, 1e15) == pytest.approx(
        theory.hyperbolic_excess_speed(mu, rp, v), rel=1e-9
    )


POINTS = [
    {},
    {"speed_ratio": 1.0},
    {"speed_ratio": 1.0, "distance_ratio": 50.0},
    {"speed_ratio": 3.0, "distance_ratio": 2.0},
    {"speed_ratio": 1.7, "distance_ratio": 35.0},
    {"mu": 80.0, "pericentre": 0.2, "speed_ratio": 1.3},
    {"mu": 0.1, "pericentre": 9.0, "speed_ratio": 2.5, "distance_ratio": 4.0},
]


def test_escape_at_several_points(registry):
    system = registry.get("escape")
    for values in POINTS:
        result = compare.run(system, values)
        failed = [(q.name, q.error, q.tolerance) for q in result.quantities if not q.passed]
        assert not failed, (values, failed)


def test_faster_launches_turn_less(registry):
    """The angle reached at 50 r_p falls towards the asymptote's, which closes in on pi/2 as
    the launch speed grows (arccos(-1/e), e = 2 ratio^2 - 1)."""
    system = registry.get("escape")
    ratios = (1.1, 1.5, 2.5)
    results = compare.run_many(system, [{"speed_ratio": r, "distance_ratio": 50.0} for r in ratios])
    angles = [
        next(q.simulated for q in r.quantities if q.name == "angle_at_distance") for r in results
    ]
    assert angles[0] > angles[1] > angles[2] > math.pi / 2
    for ratio, angle in zip(ratios, angles, strict=True):
        assert angle < theory.asymptote_angle(2 * ratio**2 - 1)


def test_a_bound_launch_is_refused(registry):
    with pytest.raises(InputError, match="speed_ratio"):
        registry.get("escape").params({"speed_ratio": 0.9})
