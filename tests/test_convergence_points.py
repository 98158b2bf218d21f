"""Every system's convergence study at seeded in-range points (issue 12).

``dynlab validate`` runs each study at the defaults only. Here each system's study runs at
the first two seeded random points (tests/sampling.py: random_points of 4 at seeds 0, 1,
...) that its run accepts and its lab does not refuse the study at
(:meth:`labs.engine.system.System.convergence_at`); its observed order must be the
expected one within the study's own slack (labs/engine/compare.py: ORDER_SLACK), or the
ladder is refused (InputError, exit 2: the budget, a rung's check) with a reason naming a
parameter. A point the run refuses is skipped over, not counted: the range tests
(tests/test_ranges.py) judge those.

The registry-wide cases are ``slow`` (21 min with ``-n 2`` at load 11-16): run them with
``pytest -m slow tests/test_convergence_points.py``. The failures they found and that are
not yet fixed are strict xfails (STUDY_FAILING), each with what was measured, so that the
list must shrink when one is fixed. The fast tests pin the studies fixed here.
"""

from __future__ import annotations

import functools
import math

import pytest
from sampling import random_points

from labs.catalog import registry as load_registry
from labs.engine import compare
from labs.engine.errors import InputError
from labs.engine.tolerance import EPS

SYSTEMS = [s.name for s in load_registry()]

#: the points a system's study runs at
POINTS = 2

#: how many seeds of 4 random points are searched for POINTS the run accepts
SEEDS = 100

#: (system, point): the study's failure at that point, as measured (errors from the
#: coarsest rung to the finest), not yet fixed. Most are a floor under the rungs' errors
#: that is not the integrator's (a closed form's own approximation, a fit, round-off), or
#: a reading whose error jumps from rung to rung. (A ladder outside the integrator's
#: asymptotic range is moved into it, and an order above the expected one with every
#: rung under its tolerance passes: tests/test_study_orders.py.)
STUDY_FAILING: dict[tuple[str, int], str] = {}


@functools.cache
def study_points(name: str) -> tuple[tuple[tuple[str, float], ...], ...]:
    """The first POINTS seeded random points of ``name`` that its run accepts and whose
    study the lab does not refuse (:meth:`System.convergence_at`: gyrocompass_scaled's
    first two accepted points are beyond its first-order distortion)."""
    system = load_registry().get(name)
    found = []
    for seed in range(SEEDS):
        for values in random_points(system, 4, seed=seed):
            try:
                system.convergence_at(system.params(values))
            except InputError:
                continue
            found.append(tuple(values.items()))
            if len(found) == POINTS:
                return tuple(found)
    return tuple(found)


def study_outcome(system, values: dict[str, float]) -> str:
    """'' if the study at ``values`` reads its expected order, or is refused with a reason
    naming a parameter; else what went wrong."""
    try:
        result = compare.convergence(system, values)
    except InputError as error:
        names = [q.name for q in system.parameters()] + ["budget", "timestep"]
        message = str(error)
        if "\n" in message or not any(name in message for name in names):
            return f"refused without naming a parameter: {message!r}"
        return ""
    except Exception as error:  # a MuJoCo flag, a measurement failure or a traceback
        return f"{type(error).__name__}: {error}"
    if result.passed:
        return ""
    errors = ", ".join(f"{e:.3g}" for e in result.errors)
    scales = ", ".join(f"{s:.3g}" for s in (result.parameter_values or result.timesteps))
    return (
        f"observed order {result.observed_order:.3f}, expected {result.expected_order:g} "
        f"(errors {errors} at {scales})"
    )


def _case(name: str, index: int):
    reason = STUDY_FAILING.get((name, index))
    marks = [pytest.mark.slow]
    if reason:
        marks.append(pytest.mark.xfail(strict=True, reason=reason))
    return pytest.param(name, index, marks=marks, id=f"{name}-{index}")


@pytest.mark.parametrize(("name", "index"), [_case(n, k) for n in SYSTEMS for k in range(POINTS)])
def test_study_at_a_seeded_point(registry, name, index):
    system = registry.get(name)
    points = study_points(name)
    if index >= len(points):
        pytest.skip(f"fewer than {index + 1} of {4 * SEEDS} seeded points are accepted")
    values = dict(points[index])
    what = study_outcome(system, values)
    assert not what, f"{values}: {what}"


def test_every_system_has_points_to_study():
    """The slow cases above test something: every system's run accepts at least one of its
    seeded points."""
    missing = [name for name in SYSTEMS if not study_points(name)]
    assert not missing, missing


# ---- gyrocompass_scaled ---------------------------------------------------------------


def test_scaled_compass_study_has_no_amplitude_floor(registry):
    """The raw reading's gap was measured against the prototype's linear period, so the
    swing's amplitude shift (1 + phi0^2/16) stayed in it as a floor that does not fall with
    n: at phi0 = 0.05, n = 400 the closed form of that gap reads order 0.955 over the
    ladder (a seeded point, phi0 = 0.029, n = 10 670, read 0.55). Measured against the
    full-scale period at the run's amplitude, the gap is the distortion alone."""
    result = compare.convergence(
        registry.get("gyrocompass_scaled"), {"amplitude": 0.05, "earth_rate_scale": 400.0}
    )
    assert result.passed
    assert abs(result.observed_order - 1) < 0.01, result


def test_scaled_compass_study_is_refused_beyond_first_order_distortion(registry):
    """At a seeded in-range point (n = 9947, latitude 1.42, a heavy case on a slow rotor)
    the fastest model's period read with the book's law is 90x the full scale's and grows
    as n^0.52 over the ladder: every ladder read order 0.51. The run is accepted; the
    study is refused, naming the parameter."""
    system = registry.get("gyrocompass_scaled")
    values = dict(random_points(system, 2, seed=2)[0])
    assert values["earth_rate_scale"] == pytest.approx(9947.2, abs=0.1)
    p = system.params(values)
    with pytest.raises(InputError, match="earth_rate_scale = 9947.* first-order theory"):
        system.convergence_at(p)
    assert system.convergence_at(system.params()) == system.convergence


# ---- newtons_cradle -------------------------------------------------------------------


def test_cradle_study_ladder_stays_above_round_off(registry):
    """At steps_per_contact 2000 (its maximum) the default ladder's finest rung (4000 steps
    per t_c) read 1.1e-14, at round-off, and the order 3.40. The ladder moves coarser:
    every rung's error at least 10x its floor EPS sqrt(N) over the contact's N steps."""
    system = registry.get("newtons_cradle")
    values = {"steps_per_contact": 2000.0}
    study = system.convergence_at(system.params(values))
    assert min(study.factors) > 1
    result = compare.convergence(system, values)
    assert result.passed, result
    contact_time = system.params(values).contact_time
    for error, dt in zip(result.errors, result.timesteps, strict=True):
        assert error > 10 * EPS * math.sqrt(contact_time / dt)


def test_cradle_study_of_an_undamped_contact_is_order_five(registry):
    """RK4's h^4 error on the exit speed is proportional to the contact's damping: at e = 1
    only the h^5 term is left (the default ladder read 5.00 against the 4 expected)."""
    system = registry.get("newtons_cradle")
    result = compare.convergence(system, {"restitution": 1.0})
    assert result.expected_order == 5.0
    assert result.passed and abs(result.observed_order - 5) < 0.05, result


def test_cradle_study_is_refused_where_its_terms_compete(registry):
    """At e = 0.99 the two terms compete on every ladder above round-off: refused, naming
    the parameters, while the run is accepted."""
    system = registry.get("newtons_cradle")
    p = system.params({"restitution": 0.99})
    with pytest.raises(InputError, match="restitution = 0.99.*cannot show an order"):
        system.convergence_at(p)
