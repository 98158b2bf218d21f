"""What an exercise task is: the function a student writes, where it is evaluated, the
reference it is graded against, and the typical wrong answers with the hint for each.

A task is graded at ``points`` (some of them never shown in the worksheet) against the
``reference`` from ``analytic/`` at a relative ``tolerance``, and, where the lab can
measure the same number, against the simulation at ``simulation_points``. A wrong answer
is matched against each :class:`Hypothesis` (a typical mistake written out as a function);
the first that reproduces the student's values gives the hint.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

Point = Mapping[str, float]

#: the task's share of a simulation check's tolerance (``lab_tolerance=True``): its own, a
#: closed form's round-off
TASK_SHARE = 1e-9


@dataclass(frozen=True)
class Hypothesis:
    """A typical wrong answer: ``function(**point)`` is what it returns; ``hint`` is shown
    when it reproduces the student's values. The hint may use ``{worst}`` (the relative
    error at the worst point, in percent) and ``{where}`` (that point)."""

    name: str
    function: Callable[..., Any]
    hint: str


@dataclass(frozen=True)
class SimulationCheck:
    """The lab measures the task's quantity: ``measure(point)`` runs the engine and returns
    the simulated value; the student's answer must agree within ``tolerance`` (relative),
    which is the lab's own tolerance plus the task's.

    With ``lab_tolerance=True`` the lab's share is not a literal: ``measure`` is a
    :class:`LabMeasurement`, which reports the lab's tolerance at the point (at the step
    the lab takes there, so a lab whose default step moves keeps its worksheet honest),
    and ``tolerance`` is the task's own share, added to it (:meth:`measured`)."""

    measure: Callable[[Point], float]
    points: tuple[dict[str, float], ...]
    tolerance: float
    reason: str
    lab_tolerance: bool = False

    def measured(self, point: Point) -> tuple[float, float]:
        """(simulated value, relative tolerance of the check) at ``point``."""
        if not self.lab_tolerance:
            return float(self.measure(point)), self.tolerance
        if not isinstance(self.measure, LabMeasurement):
            raise TypeError("lab_tolerance=True needs a LabMeasurement as the measure")
        value, lab = self.measure.measured(point)
        return value, lab + self.tolerance


@dataclass(frozen=True)
class LabMeasurement:
    """A :class:`SimulationCheck` measure that also knows the lab's tolerance: the lab
    ``system``'s simulated ``quantity`` at the lab parameters ``convert(point)`` (the
    task's arguments in the lab's own terms), run at the lab's default step there.
    ``quantity`` may be a function of the point naming it (the hoop's bottom or off-axis
    frequency, by the spin)."""

    system: str
    quantity: str | Callable[[Point], str]
    convert: Callable[[Point], Mapping[str, float]]

    def measured(self, point: Point) -> tuple[float, float]:
        """(simulated value, the lab's tolerance on it, relative): an absolute tolerance
        (a decrement's) is divided by the simulated value's size."""
        from labs.catalog import registry
        from labs.engine import compare

        name = self.quantity(point) if callable(self.quantity) else self.quantity
        result = compare.run(registry().get(self.system), dict(self.convert(point)))
        q = next(q for q in result.quantities if q.name == name)
        relative = q.tolerance if q.error_kind == "relative" else q.tolerance / abs(q.simulated)
        return q.simulated, relative

    def __call__(self, point: Point) -> float:
        return self.measured(point)[0]


def lab_measurement(system: str, quantity: str, **fixed: float) -> Callable[[Point], float]:
    """A :class:`SimulationCheck` measure: the lab ``system``'s simulated ``quantity`` at a
    task's point (those of its arguments that are the system's parameters), with the
    ``fixed`` parameters over them. The engine runs only when the checker calls it."""

    def measure(point: Point) -> float:
        from labs.catalog import registry
        from labs.engine import compare

        lab = registry().get(system)
        names = {p.name for p in lab.parameters()}
        values = {k: v for k, v in point.items() if k in names} | fixed
        result = compare.run(lab, values)
        return next(q.simulated for q in result.quantities if q.name == quantity)

    return measure


@dataclass(frozen=True)
class Task:
    function: str
    arguments: tuple[str, ...]
    unit: str
    description: str
    reference: Callable[..., Any]
    points: tuple[dict[str, float], ...]
    tolerance: float
    reason: str
    hypotheses: tuple[Hypothesis, ...] = ()
    simulation: SimulationCheck | None = None
    #: number of values returned (a tuple of that length when > 1)
    outputs: int = 1
    #: arguments that are angles in radians (for the degrees-for-radians hint)
    angles: tuple[str, ...] = ()
    #: the hint when the function raises or returns NaN (a formula used outside the range
    #: where it holds: a square root of a negative number, arccos of more than one)
    failure_hint: str = ""

    def signature(self) -> str:
        return f"{self.function}({', '.join(self.arguments)})"


@dataclass(frozen=True)
class Exercise:
    name: str
    title: str
    section: str
    worksheet: str  # file name under labs/exercises/worksheets/
    tasks: tuple[Task, ...]
    notes: str = ""

    def task(self, function: str) -> Task:
        for t in self.tasks:
            if t.function == function:
                return t
        raise KeyError(function)


def as_values(value: Any, outputs: int) -> tuple[float, ...] | None:
    """The returned value as a tuple of ``outputs`` floats, or None if it has another shape."""
    try:
        if outputs == 1:
            if isinstance(value, (list, tuple)):
                return None
            number = float(value)
            return (number,)
        items = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        return None
    return items if len(items) == outputs else None


def relative_difference(a: tuple[float, ...], b: tuple[float, ...]) -> float:
    """max_i |a_i - b_i| / max(|b_i|, tiny); infinite when either is not finite."""
    worst = 0.0
    for x, y in zip(a, b, strict=True):
        if not (math.isfinite(x) and math.isfinite(y)):
            if x == y:
                continue
            return math.inf
        worst = max(worst, abs(x - y) / max(abs(y), 1e-300))
    return worst


@dataclass
class TaskReport:
    task: str
    signature: str
    status: str  # "right", "wrong" or "error"
    message: str
    hint: str = ""
    checked_points: int = 0
    worst: dict[str, Any] | None = None
    simulation: list[dict[str, Any]] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        return self.status == "right"

    def to_json(self) -> dict[str, Any]:
        """The report as strict JSON: a non-finite number (a student's inf) is null."""
        return json_safe(
            {
                "task": self.task,
                "signature": self.signature,
                "status": self.status,
                "passed": self.passed,
                "message": self.message,
                "hint": self.hint,
                "checked_points": self.checked_points,
                "worst": self.worst,
                "simulation": self.simulation,
            }
        )


def json_safe(value: Any) -> Any:
    """``value`` with every non-finite float replaced by None (JSON has no inf or NaN)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    return value
