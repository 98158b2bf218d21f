"""Theory of models (1.7-1.8): the pendulum's period group over scaled copies.

Tiers: analytic (the group against a scipy DOP853 integration of the pendulum's equation
in its own units, the model law, the textbook's 2 pi); simulation (several parameter
points within their derived tolerances; the mass copy's swing is the prototype's; copies
with the same sqrt(g/L) h take the same RK4 steps in dimensionless time and measure the
same group; RK4's order); the "see also" link to the scaled gyrocompass in `show` and in
the report; refusals.
"""

from __future__ import annotations

import math

import pytest
from scipy import integrate

from analytic import pendulum_similarity as theory
from labs.catalog import registry
from labs.engine import compare
from labs.engine.errors import InputError
from labs.similarity.pendulum_similarity import COPY_NAMES, copies

SYSTEM = registry().get("pendulum_similarity")


def _integrated_period(length: float, g: float, amplitude: float) -> float:
    """Four times the time from release at rest to theta = 0, from DOP853 on
    L theta'' = -g sin(theta)."""

    def rhs(t, y):
        return [y[1], -g / length * math.sin(y[0])]

    def bottom(t, y):
        return y[0]

    bottom.terminal = True
    bottom.direction = -1
    solution = integrate.solve_ivp(
        rhs, (0, 100), [amplitude, 0.0], method="DOP853", rtol=1e-12, atol=1e-14, events=bottom
    )
    return 4 * solution.t_events[0][0]


@pytest.mark.parametrize("amplitude", [0.01, 0.5, 1.0, 2.0, 3.0])
def test_the_group_depends_on_the_amplitude_alone(amplitude):
    # two pendulums of different length and gravity, one group
    for length, g in ((1.0, 9.81), (0.3, 25.0)):
        group = _integrated_period(length, g, amplitude) * math.sqrt(g / length)
        assert theory.period_group(amplitude) == pytest.approx(group, rel=1e-9)
        assert theory.period(length, g, amplitude) == pytest.approx(
            _integrated_period(length, g, amplitude), rel=1e-9
        )


def test_textbook_numbers():
    assert theory.small_amplitude_group() == pytest.approx(2 * math.pi, rel=1e-15)
    assert theory.period_group(1e-6) == pytest.approx(2 * math.pi, rel=1e-12)
    # the series 2 pi (1 + theta0^2/16 + 11 theta0^4/3072) at 0.2 rad, to its next term
    series = 2 * math.pi * (1 + 0.2**2 / 16 + 11 * 0.2**4 / 3072)
    assert theory.period_group(0.2) == pytest.approx(series, rel=1e-7)
    # the model law: a quarter-length model on a centrifuge at 4 g swings 4 times faster
    assert theory.prototype_period(0.5, 0.25, 4 * 9.81, 1.0, 9.81) == pytest.approx(2.0)


POINTS = [
    {},
    {"amplitude": 2.0},
    {"amplitude": 0.01, "periods": 2},
    {"length_scale": 10.0, "gravity_scale": 0.1, "mass_scale": 0.1, "mass": 0.1},
    {"length": 0.1, "g": 30.0, "length_scale": 0.1, "gravity_scale": 10.0, "mass_scale": 100.0},
]


@pytest.mark.parametrize(
    "values", POINTS, ids=lambda v: ",".join(f"{k}={x:g}" for k, x in v.items()) or "defaults"
)
def test_simulation_within_the_derived_tolerances(values):
    result = compare.run(SYSTEM, values)
    failed = [(q.name, q.error, q.tolerance) for q in result.graded if not q.passed]
    assert not failed


def _periods(values=None):
    result = compare.run(SYSTEM, values or {})
    p = SYSTEM.params(values or {})
    periods = SYSTEM.measure(result.trajectories, p)["period_group"]
    return dict(zip(COPY_NAMES, periods, strict=True)), p


def test_the_measured_periods_differ_and_their_groups_do_not():
    periods, p = _periods()
    by_name = {c.name: c for c in copies(p)}
    # the periods themselves differ by sqrt(L/g): the model swings 4 times as fast
    assert periods["model"] / periods["prototype"] == pytest.approx(0.25, rel=1e-6)
    assert periods["length"] / periods["prototype"] == pytest.approx(0.5, rel=1e-6)
    groups = [t * math.sqrt(by_name[n].g / by_name[n].length) for n, t in periods.items()]
    # within the lab's derived spread tolerance at its step (the largest plus the smallest
    # copy's period tolerance: 5.4e-6 at the defaults, measured 5.6e-7)
    spread = SYSTEM.quantity("group_spread").tolerance_at(p, SYSTEM.timestep(p))
    assert max(groups) - min(groups) < spread * min(groups)
    # the mass copy runs the same swing: its period is the prototype's to round-off
    assert periods["mass"] == pytest.approx(periods["prototype"], rel=1e-12)
    # the length and gravity copies share sqrt(g/L) = 2 sqrt(g0/L0): in dimensionless time
    # tau = t sqrt(g/L) they take the same RK4 steps, so even RK4's error is the same
    assert periods["length"] == pytest.approx(periods["gravity"], rel=1e-12)


def test_each_copy_feels_its_own_gravity():
    # one model, one gravity vector (the largest copy's): the gravity copy alone feels 4 g
    # (its period is half the prototype's); the others feel g through gravcomp 0.75, so
    # at length_scale 1 the length copy is the prototype again
    periods, _ = _periods({"length_scale": 1.0, "mass_scale": 1.0})
    assert periods["gravity"] / periods["prototype"] == pytest.approx(0.5, rel=1e-6)
    assert periods["length"] == pytest.approx(periods["prototype"], rel=1e-12)


def test_period_group_converges_at_rk4_order():
    study = compare.convergence(SYSTEM)
    assert study.observed_order == pytest.approx(4.0, abs=0.3)


def test_the_ladder_starts_where_the_decay_stays_under_the_phase():
    """The study's coarsest rung is the coarsest power of 2 of the default step at which
    every copy's decay term (order 5, of the opposite sign) stays under its phase term
    (order 4): at the next power of 2 one copy's decay passes it and the two cancel."""
    from labs.similarity.pendulum_similarity import _copy_period_terms

    p = SYSTEM.params({})
    coarsest = max(SYSTEM.convergence.factors) * SYSTEM.timestep(p)

    def worst(dt):
        return max(d / ph for ph, d in (_copy_period_terms(p, c, dt) for c in copies(p)))

    assert worst(coarsest) < 1 < worst(2 * coarsest)


def test_show_names_the_related_lab_both_ways(dynlab):
    shown = dynlab("show", "pendulum_similarity", "--json")
    assert shown.code == 0
    assert shown.json()["related"] == ["gyrocompass_scaled"]
    text = dynlab("show", "gyrocompass_scaled")
    assert "see also: pendulum_similarity" in text.stdout


def test_the_report_links_the_related_lab(tmp_path):
    from labs.report import pages
    from labs.report.writer import write_report

    validation = compare.validate(SYSTEM)
    alone = write_report([validation], tmp_path / "alone", wall_time=1.0)
    page = (alone / "systems" / "pendulum_similarity.html").read_text()
    # the scaled gyrocompass has no page in this report: named, not linked
    assert "See also:" in page
    assert "gyrocompass_scaled, not in this report" in page
    assert 'href="gyrocompass_scaled.html"' not in page
    # with its page in the report, the name is a link to it (the page itself, measured
    # once above, rendered again with the link)
    linked = pages.system_page(
        pages.SystemPage(
            name="pendulum_similarity",
            title=SYSTEM.title,
            section=SYSTEM.section,
            notes="",
            passed=validation.passed,
            run=validation.to_json(),
            parameters=[],
            model_settings=[],
            contact_rows=[],
            joint_rows=[],
            invariants=[],
            not_conserved=[],
            related=[("gyrocompass_scaled", "Scaled models", True)],
        )
    )
    assert '<a href="gyrocompass_scaled.html">Scaled models</a>' in linked


@pytest.mark.parametrize(
    ("values", "match"),
    [
        ({"amplitude": 2.5}, "amplitude"),
        ({"periods": 2.5}, "whole number"),
        ({"gravity_scale": 0.0}, "gravity_scale"),
        ({"size": 1.0}, "unknown parameter"),
    ],
)
def test_refusals(values, match):
    with pytest.raises(InputError, match=match):
        SYSTEM.params(values)
