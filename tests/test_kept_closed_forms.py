"""What is kept of the closed forms never hides a changed closed form.

The engine keeps each point's prediction, tolerances, step, initial states and model, and
the labs keep closed-form values in caches (``analytic.closed_form_cache``). A test or a
student who replaces a function of ``analytic/`` after a first run (``mock.patch``,
``monkeypatch``), or a method of one of its classes, must get the replaced closed form's
prediction at the next run, and the original's, bit for bit, once it is restored.
"""

from __future__ import annotations

import contextlib
import inspect
import sys
from collections.abc import Iterator
from typing import Any
from unittest import mock

import numpy as np
import pytest
from test_independence import PERTURBATION, _wrapped, closed_form_definitions

import analytic
import analytic.gyrocompass
import analytic.pendulum
import analytic.top
from labs.engine import compare
from labs.engine.errors import InputError


@contextlib.contextmanager
def every_closed_form_perturbed() -> Iterator[tuple[int, int]]:
    """Every function of every ``analytic`` module and every method of its classes returns
    its result x (1 + 1e-3), replaced by ``setattr`` as a student's patch is, and nothing
    cleared by hand (unlike tests/test_independence.py's harness): yields how many module
    functions and class methods were replaced."""
    patches = closed_form_definitions()
    for owner, attr, value in patches:
        setattr(owner, attr, _wrapped(value))
    try:
        yield (
            sum(1 for owner, _, _ in patches if inspect.ismodule(owner)),
            sum(1 for owner, _, _ in patches if inspect.isclass(owner)),
        )
    finally:
        for owner, attr, value in patches:
            setattr(owner, attr, value)


def _caches() -> list[Any]:
    """Every lru_cache of a module of ``labs`` or ``analytic`` (module functions and class
    members), found by what it is, not by what registered it."""
    found = []
    for name, module in list(sys.modules.items()):
        if module is None or name.split(".")[0] not in ("labs", "analytic"):
            continue
        for value in vars(module).values():
            if hasattr(value, "cache_clear") and callable(value):
                found.append((name, value))
            if isinstance(value, type):
                found += [(name, v) for v in vars(value).values() if hasattr(v, "cache_clear")]
    return found


def _clear_by_hand(caches: list[Any]) -> None:
    """Nothing kept: every cache of ``caches`` (:func:`_caches`) and the engine's kept
    predictions."""
    for _, cache in caches:
        cache.cache_clear()
    compare._PREDICTIONS.clear()


def _predicted(system: Any, p: Any, kept: bool) -> Any:
    """The prediction (through the engine's kept one if ``kept``, else afresh), or the
    type of the error it raised."""
    try:
        return compare._prediction(system, p) if kept else system.predict(p)
    except Exception as error:  # a perturbed root-finding may refuse: the same both ways
        return type(error)


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, type) or isinstance(b, type):
        return a is b
    return bool(np.array_equal(np.asarray(a), np.asarray(b), equal_nan=True))


def test_a_patched_closed_form_is_predicted_anew_and_restored_bit_for_bit(registry):
    """The pendulum's exact period patched after a first run: the next run predicts the
    patched period, and runs for the patched duration (``periods`` x T, a kept prepared
    point's), and the run after the patch's end is the first one's, number for number."""
    system = registry.get("simple_pendulum")
    first = compare.run(system)
    exact = analytic.pendulum.period
    factor = 1 + PERTURBATION
    with mock.patch("analytic.pendulum.period", lambda *a: exact(*a) * factor):
        patched = compare.run(system)
    again = compare.run(system)
    predicted = {q.name: q.predicted for q in first.quantities}
    assert {q.name: q.predicted for q in patched.quantities} == {
        **predicted,
        "period": predicted["period"] * factor,
    }
    assert patched.duration != first.duration
    assert again.to_json() == first.to_json()


@pytest.mark.slow  # 6 s of CPU: 64 systems predicted three times, once perturbed
def test_no_kept_prediction_outlives_a_closed_forms_change(registry):
    """Every system's prediction at its defaults is kept (one run's worth), then every
    closed form is perturbed: each system's prediction through the engine equals its
    prediction with nothing kept (every cache cleared by hand), under the perturbation;
    and after it, the kept prediction is the unperturbed one again. (The default run
    keeps the pendulum's case above and the registration of every cache below.)"""
    systems = [registry.get(name) for name in registry.names()]
    points = [system.params() for system in systems]
    before = [_predicted(s, p, kept=True) for s, p in zip(systems, points, strict=True)]
    with every_closed_form_perturbed() as (functions, methods):
        assert functions > 100 and methods > 10  # the harness reaches the classes too
        through_engine = [_predicted(s, p, kept=True) for s, p in zip(systems, points, strict=True)]
        fresh, caches = [], _caches()
        for system, p in zip(systems, points, strict=True):
            _clear_by_hand(caches)
            fresh.append(_predicted(system, p, kept=False))
    stale = [
        s.name for s, a, b in zip(systems, through_engine, fresh, strict=True) if not _same(a, b)
    ]
    assert not stale, f"kept predictions hid the perturbed closed forms: {stale}"
    moved = [s.name for s, a, b in zip(systems, before, fresh, strict=True) if not _same(a, b)]
    assert len(moved) > len(systems) // 2  # the perturbation does reach the predictions
    after = [_predicted(s, p, kept=True) for s, p in zip(systems, points, strict=True)]
    assert all(_same(a, b) for a, b in zip(before, after, strict=True))


def test_a_point_checked_before_a_closed_form_is_patched_is_checked_again(registry):
    """The spinning rod's check refuses a release where the centrifugal pull beats the
    springs (``radial_force`` >= 0): a point accepted, then the closed form patched to
    say so, is refused; and accepted again after the patch."""
    system = registry.get("masses_on_spinning_rod")
    system.params()
    with mock.patch("analytic.masses_on_spinning_rod.radial_force", lambda *a: 1.0):
        with pytest.raises(InputError, match="slide outward"):
            system.params()
    system.params()


def test_every_cache_of_the_closed_forms_is_forgotten_on_a_change(registry):
    """Every lru_cache of a lab or of ``analytic`` is registered to be forgotten when a
    closed form changes (``analytic.closed_form_cache``); only the engine's own (model
    files, BLAS pools, parameter declarations), the report's and the viewer's, which read
    no closed form, are not."""
    for name in registry.names():
        registry.get(name).params()  # every lab module imported, its closed forms loaded
    registered = analytic._FORGETS
    unregistered = sorted(
        f"{module}.{cache.__name__}"
        for module, cache in _caches()
        if cache.cache_clear not in registered
        and not module.startswith(("labs.engine", "labs.report", "labs.view"))
    )
    assert not unregistered, f"caches not forgotten when a closed form changes: {unregistered}"


@pytest.mark.parametrize("how", ["module", "class"])
def test_a_replacement_forgets_what_was_kept(how):
    """A name set on an ``analytic`` module or on one of its classes clears a closed-form
    cache; the import system's binding of a submodule to the package does not."""
    calls = []

    @analytic.closed_form_cache(maxsize=4)
    def square(x: float) -> float:
        calls.append(x)
        return x * x

    try:
        assert square(3.0) == square(3.0) == 9.0 and calls == [3.0]
        analytic.top = analytic.top  # what an import does once the module has run
        assert square(3.0) == 9.0 and calls == [3.0]
        owner = analytic.top if how == "module" else analytic.gyrocompass.PendulousCompass
        name = "nutation" if how == "module" else "equilibrium"
        with mock.patch.object(owner, name, getattr(owner, name)):
            assert square(3.0) == 9.0 and calls == [3.0, 3.0]
        assert square(3.0) == 9.0 and calls == [3.0, 3.0, 3.0]
    finally:
        analytic._FORGETS.remove(square.cache_clear)
