"""Brachistochrone and tautochrone (9.13-9.14): descent times along frictionless curves.

Tiers: analytic (each descent time against scipy quad of ds/v along the curve's own
parametrization, v = sqrt(2 g depth); the cycloid's least time against every other arc
tried); simulation (several parameter points within their derived tolerances, RK4's order,
the tautochrone's flat time); refusals.
"""

from __future__ import annotations

import math

import pytest
from scipy import integrate

from analytic import brachistochrone as theory
from labs.catalog import registry
from labs.engine import compare
from labs.engine.errors import InputError

SYSTEM = registry().get("brachistochrone")
G = 9.81


def _descent_time(x, depth, dx, ddepth, start, stop):
    """T = integral of ds / sqrt(2 g depth) along a parametrized curve."""

    def integrand(u):
        return math.hypot(dx(u), ddepth(u)) / math.sqrt(2 * G * (depth(u) - depth(start)))

    return integrate.quad(integrand, start, stop, limit=200, epsabs=0, epsrel=1e-12)[0]


def test_cycloid_time_from_its_parametrization_and_from_any_start():
    a = 1.3
    for start in (0.0, 0.7, 2.0):  # the parameter theta of the start; the bottom is pi
        time = _descent_time(
            lambda t: a * (t - math.sin(t)),
            lambda t: a * (1 - math.cos(t)),
            lambda t: a * (1 - math.cos(t)),
            lambda t: a * math.sin(t),
            start,
            math.pi,
        )
        assert time == pytest.approx(theory.cycloid_time(a, G), rel=1e-9)


def test_chute_and_arc_times_from_quadrature():
    a = 1.3
    length = theory.chute_length(a)
    sine = 2 * a / length
    chute = _descent_time(
        lambda s: s, lambda s: s * sine, lambda s: math.sqrt(1 - sine**2), lambda s: sine, 0, length
    )
    assert chute == pytest.approx(theory.chute_time(a, G), rel=1e-9)
    radius, start = theory.arc_radius(a), theory.arc_start_angle(a)
    # the arc by the angle u turned from the start, phi = phi0 - u from the lowest radius
    arc = _descent_time(
        lambda u: radius * (math.sin(start) - math.sin(start - u)),
        lambda u: radius * (math.cos(start - u) - math.cos(start)),
        lambda u: radius * math.cos(start - u),
        lambda u: radius * math.sin(start - u),
        0.0,
        start,
    )
    assert arc == pytest.approx(theory.arc_time(a, G), rel=1e-9)
    # the geometry: the arc passes through the start and ends horizontal at (pi a, 2 a)
    assert radius * math.sin(start) == pytest.approx(math.pi * a, rel=1e-14)
    assert radius * (1 - math.cos(start)) == pytest.approx(2 * a, rel=1e-14)


def test_the_cycloid_is_the_fastest_and_the_textbook_ratio():
    a = 1.0
    assert theory.chute_time(a, G) / theory.cycloid_time(a, G) == pytest.approx(
        math.sqrt(math.pi**2 + 4) / math.pi, rel=1e-15
    )
    assert theory.cycloid_time(a, G) < theory.arc_time(a, G) < theory.chute_time(a, G)


POINTS = [{}, {"a": 0.1, "g": 30.0, "late_start": 0.95}, {"a": 10.0, "g": 1.0, "late_start": 0.0}]


@pytest.mark.parametrize(
    "values", POINTS, ids=lambda v: ",".join(f"{k}={x:g}" for k, x in v.items()) or "defaults"
)
def test_simulation_within_the_derived_tolerances(values):
    result = compare.run(SYSTEM, values)
    failed = [(q.name, q.error, q.tolerance) for q in result.graded if not q.passed]
    assert not failed


def test_the_tautochrone_arrives_at_one_time_from_every_start():
    times = [
        {q.name: q.simulated for q in r.quantities}["tautochrone_time"]
        for r in compare.run_many(SYSTEM, [{"late_start": f} for f in (0.0, 0.3, 0.9)])
    ]
    assert max(times) - min(times) < 1e-7 * times[0]


def test_descent_time_converges_at_rk4_order():
    study = compare.convergence(SYSTEM)
    assert study.observed_order == pytest.approx(4.0, abs=0.3)


@pytest.mark.parametrize(
    ("values", "match"), [({"a": 0.0}, "a"), ({"late_start": 1.0}, "late_start")]
)
def test_refusals(values, match):
    with pytest.raises(InputError, match=match):
        SYSTEM.params(values)
