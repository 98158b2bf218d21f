"""Every simulated value is measured from the trajectory alone.

With every function of every ``analytic/`` module perturbed (its result times 1 + 1e-3,
arrays, tuples and dicts too) while ``System.measure`` runs, and only then, every
measured value of every system at its defaults is bit-identical to the unperturbed
measurement of the same trajectories: no closed form sets a measurement's grid, window,
criterion or scale. (Closed forms that set an initial state run in ``initial_states``,
before the run; those that predict run in ``predict``; neither is perturbed.)

And every graded quantity can fail: its prediction scaled by 1.03 lies outside its
tolerance at the defaults, unless the quantity's reason says why 3 % is within its physics.
"""

from __future__ import annotations

import contextlib
import functools
import importlib
import inspect
import pkgutil
import sys
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest

import analytic
from labs.catalog import registry as load_registry
from labs.engine import compare

SYSTEMS = load_registry().names()
PERTURBATION = 1e-3


def _perturbed(value: Any) -> Any:
    """``value`` times 1 + 1e-3 wherever it is a real or complex number."""
    if isinstance(value, bool | int | np.integer):
        return value  # counts and flags are not closed-form values
    if isinstance(value, float | complex | np.floating | np.complexfloating):
        return value * (1 + PERTURBATION)
    if isinstance(value, np.ndarray):
        if np.issubdtype(value.dtype, np.floating) or np.issubdtype(
            value.dtype, np.complexfloating
        ):
            return value * (1 + PERTURBATION)
        return value
    if isinstance(value, tuple) and hasattr(value, "_fields"):
        return type(value)(*(_perturbed(v) for v in value))
    if isinstance(value, tuple | list):
        return type(value)(_perturbed(v) for v in value)
    if isinstance(value, dict):
        return {k: _perturbed(v) for k, v in value.items()}
    if callable(value) and not isinstance(value, type):
        return _wrapped(value)
    return value


def _wrapped(function: Any) -> Any:
    @functools.wraps(function)
    def perturbed(*args: Any, **kwargs: Any) -> Any:
        return _perturbed(function(*args, **kwargs))

    perturbed.__perturbed__ = True  # type: ignore[attr-defined]
    return perturbed


def _analytic_modules() -> list[Any]:
    names = [m.name for m in pkgutil.iter_modules(analytic.__path__)]
    return [importlib.import_module(f"analytic.{n}") for n in names]


def _lab_caches() -> list[Any]:
    """The lru_caches of the labs' helpers: cleared around the perturbed call, so that a
    closed form cached by predict() cannot hide its use in measure()."""
    caches = []
    for name, module in list(sys.modules.items()):
        if not (name == "labs" or name.startswith("labs.")) or module is None:
            continue
        for value in vars(module).values():
            if hasattr(value, "cache_clear") and callable(value):
                caches.append(value)
            if isinstance(value, type):
                caches += [v for v in vars(value).values() if hasattr(v, "cache_clear")]
    return caches


def closed_form_definitions() -> list[tuple[Any, str, Any]]:
    """(owner, name, function) of every function an ``analytic`` module defines and every
    method (not a dunder) of the classes it defines."""
    definitions = []
    for module in _analytic_modules():
        for name, value in list(vars(module).items()):
            if inspect.isfunction(value) and value.__module__ == module.__name__:
                definitions.append((module, name, value))
            elif inspect.isclass(value) and value.__module__ == module.__name__:
                for attr, member in list(vars(value).items()):
                    if inspect.isfunction(member) and not attr.startswith("__"):
                        definitions.append((value, attr, member))
    return definitions


@contextlib.contextmanager
def analytic_perturbed() -> Iterator[int]:
    """Every function and method of ``analytic/`` returns its result x (1 + 1e-3), under
    every name it is reachable by (``theory.f`` and ``from analytic.x import f``)."""
    patches = closed_form_definitions()
    originals = {id(value): value for owner, _, value in patches if inspect.ismodule(owner)}
    for name, module in list(sys.modules.items()):
        if module is None or not (name.startswith("labs") or name.startswith("analytic")):
            continue
        for attr, value in list(vars(module).items()):
            if inspect.isfunction(value) and id(value) in originals:
                if (module, attr, value) not in patches:
                    patches.append((module, attr, value))
    caches = _lab_caches()
    for cache in caches:
        cache.cache_clear()
    for owner, attr, value in patches:
        setattr(owner, attr, _wrapped(value))
    try:
        yield len(patches)
    finally:
        for owner, attr, value in patches:
            setattr(owner, attr, value)
        for cache in caches:
            cache.cache_clear()


def _same(a: Any, b: Any) -> bool:
    """Bit-identical raw measurements: numbers, arrays, and tuples or lists of them (a
    sampled curve, a list of periods), NaN equal to NaN."""
    if isinstance(a, tuple | list) or isinstance(b, tuple | list):
        return (
            isinstance(a, tuple | list)
            and isinstance(b, tuple | list)
            and len(a) == len(b)
            and all(_same(x, y) for x, y in zip(a, b, strict=True))
        )
    x, y = np.asarray(a), np.asarray(b)
    return x.shape == y.shape and bool(np.array_equal(x, y, equal_nan=x.dtype.kind in "fc"))


def test_the_perturbation_reaches_the_closed_forms():
    """The harness itself: a closed form called through a lab's name for its module
    returns 1 + 1e-3 of itself while perturbed, and exactly itself after."""
    from labs.pendulum import simple_pendulum as pendulum

    exact = pendulum.theory.period(1.0, 9.81, 1.0)
    with analytic_perturbed() as count:
        assert count > 100
        assert pendulum.theory.period(1.0, 9.81, 1.0) == exact * (1 + PERTURBATION)
    assert pendulum.theory.period(1.0, 9.81, 1.0) == exact


#: labs whose measure() still evaluates a closed form, with what it uses: each would be a
#: strict xfail, so a fix turns it into a pass that must be taken off this list. (A ratio
#: to a closed form, a conversion or a comparison of a sampled curve with the closed-form
#: curve moves to the quantity's ``presented``, applied at the comparison)
STILL_USES_A_CLOSED_FORM: dict[str, str] = {}  # none today


def _independence_case(name: str) -> Any:
    reason = STILL_USES_A_CLOSED_FORM.get(name)
    if reason is None:
        return name
    return pytest.param(name, marks=pytest.mark.xfail(reason=reason, strict=True))


@pytest.mark.parametrize("name", [_independence_case(n) for n in SYSTEMS])
def test_measure_reads_the_trajectory_alone(name, registry, default_validations):
    system = registry.get(name)
    p = system.params()
    point = compare._prepare(system, p, None, None, None)
    # the default run's trajectories (simulated once a session: tests/default_runs.py),
    # measured here twice, unperturbed and perturbed
    trajectories = default_validations(name).run.trajectories
    exact = compare._measure(system, trajectories, point)
    with analytic_perturbed():
        perturbed = compare._measure(system, trajectories, point)
    moved = {q: (exact[q], perturbed[q]) for q in exact if not _same(exact[q], perturbed[q])}
    assert not moved, f"{name}: measure() uses a closed form for {sorted(moved)}: {moved}"


def _three_percent_is_physics(reason: str) -> bool:
    return "3 %" in reason or "3%" in reason


#: graded quantities whose tolerance at the defaults is over 3 %: the tolerances
#: themselves are the `tolerances` branch's to derive again (strict xfails, as above)
LENIENT_TOLERANCES: dict[str, str] = {}


def _lenient_case(name: str) -> Any:
    reason = LENIENT_TOLERANCES.get(name)
    if reason is None:
        return name
    return pytest.param(name, marks=pytest.mark.xfail(reason=reason, strict=True))


@pytest.mark.parametrize("name", [_lenient_case(n) for n in SYSTEMS])
def test_a_three_percent_error_fails_every_graded_quantity(name, registry):
    """predicted x 1.03 is outside the tolerance: every graded quantity can fail."""
    system = registry.get(name)
    p = system.params()
    dt = system.timestep(p)
    predicted = system.predict(p)
    lenient = []
    for q in system.quantities:
        if not q.graded or _three_percent_is_physics(q.reason):
            continue
        value = float(predicted[q.name])
        if q.error_kind == "absolute" and abs(value) <= q.tolerance_at(p, dt):
            continue  # a drift or a residual predicted to vanish (to within its tolerance)
        if q.error(value * 1.03, value) <= q.tolerance_at(p, dt):
            lenient.append((q.name, q.tolerance_at(p, dt)))
    assert not lenient, f"{name}: a 3 % error passes {lenient}"
