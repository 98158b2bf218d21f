"""The controls of an interactive page and the messages a page may send back.

meshcat's viewer draws sliders and buttons in its "Open Controls" panel when sent
``set_control`` (a slider when the message has a value, a button when it has none),
moves one with ``set_control_value`` and removes one with ``delete_control``. A control's
callback is a JavaScript string that the viewer ``eval``s: the two callbacks here are
CONSTANTS, the same for every control, and never built from a name, a value or anything
else. They hand the control's own label (dat.GUI's ``this.property`` for a slider, the
handler object's one key for a button) to the page script ``window.dynlab``, which sends
``{"type": "set" | "press", "name": label, "value": v, "token": ...}`` over the viewer's
WebSocket. The server maps the label back to what it controls through its own table
(:class:`ControlTable`); a label it does not know is refused.

Every message is checked here before anything acts on it (:func:`parse_request`): the
run's token (constant-time comparison), the message's type and size, the control's name,
a finite number inside the control's declared range. A :class:`RateLimit` bounds how
many messages a page may send.
"""

from __future__ import annotations

import json
import math
import secrets
import threading
import time
from dataclasses import dataclass
from typing import Any, Literal

from labs.engine.errors import InputError
from labs.engine.system import INTEGRATORS, System

#: a slider's callback: dat.GUI calls it with the controller as ``this`` and the new value
SLIDER_CALLBACK = "(function (value) { window.dynlab.changed(this.property, value); })"
#: a button's callback: dat.GUI calls it with the handler object {label: callback} as ``this``
BUTTON_CALLBACK = "(function () { window.dynlab.pressed(Object.keys(this)[0]); })"

#: the largest control message accepted (bytes): a label, a number and the token fit in 300
MAX_MESSAGE = 1024
#: ticks a slider has at least, over its range (the step is at most range / MIN_TICKS)
MIN_TICKS = 200
#: the duration slider's range, as multiples of the system's default duration
DURATION_RANGE = (0.1, 10.0)

DURATION = "duration [s]"
RESET = "reset to defaults"
INTEGRATOR_PREFIX = "integrator: "


@dataclass(frozen=True)
class Control:
    """One control of the page: a slider (``kind="slider"``) or a button.

    ``target`` is what it sets: a parameter's name, ``"duration"``, ``"integrator"`` (with
    ``choice``) or ``"reset"``. ``label`` is the name the viewer shows and sends back.
    """

    label: str
    kind: Literal["slider", "button"]
    target: str
    value: float = 0.0
    min: float = 0.0
    max: float = 0.0
    step: float = 0.0
    choice: str = ""

    def set_control(self) -> dict[str, Any]:
        """The viewer's ``set_control`` command for this control (before msgpack)."""
        if self.kind == "button":
            return {"type": "set_control", "name": self.label, "callback": BUTTON_CALLBACK}
        return {
            "type": "set_control",
            "name": self.label,
            "callback": SLIDER_CALLBACK,
            "value": float(self.value),
            "min": float(self.min),
            "max": float(self.max),
            "step": float(self.step),
        }

    def to_json(self) -> dict[str, Any]:
        """What the page script needs to know of a slider: its range (to clamp dat.GUI's
        step rounding back into the declared range before sending)."""
        return {
            "label": self.label,
            "kind": self.kind,
            "target": self.target,
            "min": self.min,
            "max": self.max,
            "step": self.step,
        }


def slider_step(low: float, high: float, default: float | None = None) -> float:
    """A slider's step for the inclusive range [low, high]: a 1-2-5 number times a power of
    ten, at most (high - low) / MIN_TICKS, the largest such that both ends (and the
    ``default``, where one down to 1e-9 (high - low) does) are whole multiples of it:
    dat.GUI rounds every value to a multiple of the step and shows the step's decimals, so
    an end that is not one could not be reached and g = 9.81 would show as 9.8. Where no
    step divides both ends, the largest that divides ``low``, else (high - low) / 1000
    rounded down to 1-2-5.
    """
    span = float(high) - float(low)
    if not (math.isfinite(span) and span > 0):
        raise InputError(f"a slider needs low < high, got [{low:g}, {high:g}]")
    candidates = []
    exponent = math.floor(math.log10(span / MIN_TICKS))
    while True:
        for mantissa in (5.0, 2.0, 1.0):
            step = mantissa * 10.0**exponent
            if step <= span / MIN_TICKS * (1 + 1e-12):
                candidates.append(step)
        exponent -= 1
        if 10.0**exponent < span * 1e-9:
            break

    def multiple(value: float, step: float) -> bool:
        ratio = value / step
        return abs(ratio - round(ratio)) <= 1e-9 * max(1.0, abs(ratio))

    if default is not None:
        for step in candidates:
            if multiple(low, step) and multiple(high, step) and multiple(default, step):
                return step
    for step in candidates:
        if multiple(low, step) and multiple(high, step):
            return step
    for step in candidates:
        if multiple(low, step):
            return step
    return next(s for s in candidates if s <= span / 1000 * (1 + 1e-12))


class ControlTable:
    """The controls of a system's page, by label: one slider per parameter (ranged and
    stepped from its declaration, labelled with its unit), the duration, a button per
    integrator, and a reset button."""

    def __init__(
        self, system: System, values: dict[str, float], duration: float, default_duration: float
    ) -> None:
        controls = []
        for parameter in system.parameters():
            unit = "" if parameter.unit in ("", "1") else f" [{parameter.unit}]"
            controls.append(
                Control(
                    label=f"{parameter.name}{unit}",
                    kind="slider",
                    target=parameter.name,
                    value=float(values.get(parameter.name, parameter.default)),
                    min=parameter.min,
                    max=parameter.max,
                    step=slider_step(parameter.min, parameter.max, parameter.default),
                )
            )
        low, high = duration_range(default_duration)
        controls.append(
            Control(
                DURATION, "slider", "duration", float(duration), low, high, slider_step(low, high)
            )
        )
        controls += [
            Control(f"{INTEGRATOR_PREFIX}{name}", "button", "integrator", choice=name)
            for name in INTEGRATORS
        ]
        controls.append(Control(RESET, "button", "reset"))
        self.controls = {c.label: c for c in controls}
        self.by_target = {c.target: c for c in controls if c.kind == "slider"}

    def __getitem__(self, label: str) -> Control:
        return self.controls[label]

    def __contains__(self, label: object) -> bool:
        return label in self.controls

    def commands(self) -> list[dict[str, Any]]:
        return [c.set_control() for c in self.controls.values()]

    def to_json(self) -> list[dict[str, Any]]:
        return [c.to_json() for c in self.controls.values()]


def duration_range(default_duration: float) -> tuple[float, float]:
    """The duration slider's range (s): DURATION_RANGE times the system's default
    duration, each end to two significant figures."""
    low, high = (float(f"{f * float(default_duration):.2g}") for f in DURATION_RANGE)
    return low, high


class TokenRefused(InputError):
    """A state-changing request without the run's token (or with a wrong one)."""


class MalformedMessage(InputError):
    """A control message refused before its token could be checked (too long, not JSON,
    not an object): like a refused token, it is never charged to the rate limit."""


@dataclass(frozen=True)
class Request:
    """A checked control message: set ``control`` to ``value``, or press a button."""

    control: Control
    value: float | None = None


def parse_request(raw: str | bytes | dict, token: str, table: ControlTable) -> Request:
    """Check a page's control message and return what it asks; raise InputError (the
    message says why) on a missing or wrong token, a malformed message, an unknown control,
    or a value that is not a finite number inside the control's declared range."""
    if isinstance(raw, dict):
        message = raw
    else:
        if len(raw) > MAX_MESSAGE:
            raise MalformedMessage(
                f"control message too long ({len(raw)} bytes; at most {MAX_MESSAGE})"
            )
        try:
            message = json.loads(raw)
        except (ValueError, UnicodeDecodeError, RecursionError):
            raise MalformedMessage("a control message must be JSON") from None
    if not isinstance(message, dict):
        raise MalformedMessage("a control message must be a JSON object")
    given = message.get("token")
    if not isinstance(given, str) or not secrets.compare_digest(given.encode(), token.encode()):
        raise TokenRefused("refused: missing or wrong token (reload the page)")
    kind, name = message.get("type"), message.get("name")
    if kind not in ("set", "press"):
        raise InputError(f"unknown control message type {kind!r}; valid: set, press")
    if not isinstance(name, str) or name not in table:
        raise InputError(f"unknown control {str(name)[:60]!r}")
    control = table[name]
    if kind == "press":
        if control.kind != "button":
            raise InputError(f"control {name!r} is a slider, not a button")
        return Request(control)
    if control.kind != "slider":
        raise InputError(f"control {name!r} is a button, not a slider")
    value = message.get("value")
    try:  # a 400-digit integer is a number Python cannot make a float of: OverflowError
        number = None if isinstance(value, bool) else float(value)
    except (TypeError, ValueError, OverflowError):
        number = None
    if number is None or not isinstance(value, int | float) or not math.isfinite(number):
        raise InputError(f"{control.target} must be a finite number, got {str(value)[:40]}")
    value = number
    if not (control.min <= value <= control.max):
        raise InputError(
            f"{control.target} = {value:g} is out of range [{control.min:g}, {control.max:g}]"
        )
    return Request(control, value)


class RateLimit:
    """A token bucket: at most ``burst`` messages at once and ``rate`` a second after."""

    def __init__(self, rate: float = 60.0, burst: float = 120.0) -> None:
        self.rate, self.burst = float(rate), float(burst)
        self._tokens, self._last = float(burst), time.monotonic()
        self._lock = threading.Lock()

    def allow(self) -> bool:
        with self._lock:
            now = time.monotonic()
            self._tokens = min(self.burst, self._tokens + (now - self._last) * self.rate)
            self._last = now
            if self._tokens >= 1.0:
                self._tokens -= 1.0
                return True
            return False


__all__ = [
    "BUTTON_CALLBACK",
    "SLIDER_CALLBACK",
    "Control",
    "ControlTable",
    "MalformedMessage",
    "RateLimit",
    "Request",
    "TokenRefused",
    "duration_range",
    "parse_request",
    "slider_step",
]
