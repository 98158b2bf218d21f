"""Closed-form textbook predictions (Housner & Hudson, Applied Mechanics: Dynamics).

numpy and scipy only: nothing here imports MuJoCo, so the predictions stay independent
of the simulation they check. SI units and radians throughout. scipy is imported inside
the functions that use it, so that declaring the systems (``dynlab list``, ``show``) loads
none of it (tests/test_startup.py).

Every kept value computed from these closed forms (a lab's ``closed_form_cache``, the
engine's kept predictions, tolerances, steps, initial states and compiled models) is
forgotten when a closed form is replaced: a name set or deleted on an ``analytic``
module (``unittest.mock.patch("analytic.pendulum.period", ...)``, pytest's
``monkeypatch.setattr``, a plain assignment, and each of their restorations) or on one of
its classes (:class:`ClosedForms`). Nothing is checked per run: the replacement itself
calls every registered forget (:func:`forget_on_change`): 49 once the registry's labs
are loaded (the exercise checker's one more), 4.8 us of CPU a replacement (load 12).
"""

from __future__ import annotations

import functools
import sys
import types
from collections.abc import Callable
from typing import Any, TypeVar

_Function = TypeVar("_Function", bound=Callable[..., Any])

#: what forgets each kept value of the closed forms (:func:`forget_on_change`)
_FORGETS: list[Callable[[], None]] = []


def forget_on_change(forget: Callable[[], None]) -> Callable[[], None]:
    """Register ``forget`` (a cache's ``clear``), called whenever a closed form is
    replaced; returns it."""
    _FORGETS.append(forget)
    return forget


def closed_form_cache(maxsize: int) -> Callable[[_Function], _Function]:
    """``functools.lru_cache(maxsize)``, forgotten when a closed form is replaced (the
    cache a lab or a closed form keeps of values computed from ``analytic``): no cost on a
    call beyond the lru_cache's own."""

    def decorate(function: _Function) -> _Function:
        cached = functools.lru_cache(maxsize=maxsize)(function)
        forget_on_change(cached.cache_clear)
        return cached  # type: ignore[return-value]

    return decorate


def _changed() -> None:
    for forget in _FORGETS:
        forget()


class _ForgetOnReplace:
    """Setting or deleting a name forgets every kept value (:func:`forget_on_change`)."""

    __slots__ = ()

    def __setattr__(self, name: str, value: Any) -> None:
        super().__setattr__(name, value)
        _changed()

    def __delattr__(self, name: str) -> None:
        super().__delattr__(name)
        _changed()


class ClosedFormModule(_ForgetOnReplace, types.ModuleType):
    """An ``analytic`` module: setting or deleting one of its names forgets every kept
    value (module docstring). Its own code's assignments (``global``) do not pass here."""


class ClosedForms(_ForgetOnReplace, type):
    """The metaclass of the classes of ``analytic``: replacing a method or attribute on
    the class (``mock.patch.object(PendulousCompass, "modes", ...)``) forgets every kept
    value, as for a module's function. (The class's construction, a dataclass setting its
    methods, forgets too, once at the import.)"""


class _Package(types.ModuleType):
    """The ``analytic`` package: the import system binds each submodule here once it has
    run (``setattr(analytic, "pendulum", module)``), which makes the submodule a
    :class:`ClosedFormModule`; any other name set here is a replacement."""

    def __setattr__(self, name: str, value: Any) -> None:
        if isinstance(value, types.ModuleType) and value.__name__ == f"{__name__}.{name}":
            if not isinstance(value, ClosedFormModule):
                value.__class__ = ClosedFormModule
        else:
            _changed()
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package
