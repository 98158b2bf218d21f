"""Declarations of a textbook system: parameters, quantities, convergence, the registry.

A system is a subclass of :class:`System` registered with :func:`register`. It declares

* ``Params``: a frozen dataclass whose fields are made with :func:`param` (unit, range,
  meaning); the canonical textbook values are the defaults and stand in the model file;
* ``quantities``: what is measured and predicted, each with its tolerance and the reason;
* ``convergence``: which quantity the timestep study follows and the expected order;

and implements the hooks the engine calls, in this order: :meth:`System.check` (parameter
combinations), :meth:`System.edit` (MjSpec edits), :meth:`System.initial_states` (named
writes into an ``MjData``: ``data.joint('pivot').qpos = ...``), :meth:`System.controls`,
:meth:`System.passive_force` (applied forces, at every integrator stage),
:meth:`System.measure` (from the trajectories) and :meth:`System.predict` (from
``analytic/``).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import operator
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar, Literal

import analytic
from labs.engine import tolerance as _tolerance
from labs.engine.errors import InputError
from labs.engine.integrators import INTEGRATORS as INTEGRATORS  # re-exported: its old home

if TYPE_CHECKING:  # the engine's heavy imports stay out of `dynlab --help`
    import mujoco
    import numpy as np

    from labs.engine.overlays import Overlay, Plot
    from labs.engine.simulate import Trajectory


def param(
    default: float,
    *,
    unit: str,
    min: float,
    max: float,
    description: str,
    state: bool = False,
    integer: bool = False,
    run_length: bool = False,
) -> Any:
    """A parameter field of a system's ``Params`` dataclass.

    ``min`` and ``max`` are inclusive bounds in the parameter's unit (SI, radians).
    ``integer=True`` declares a count (sweep points, periods, cycles): a value that is
    not a whole number is refused, and ``dynlab show`` prints it as an integer.
    ``state=True`` declares that the parameter never reaches the model (an initial
    condition, a run length): points that differ only in such parameters share one
    compiled model, so a 256-point amplitude sweep compiles once. Leave it False for
    anything :meth:`System.edit` reads (the timestep is part of the
    cache's key anyway).
    ``run_length=True`` declares that the parameter counts the run's length (periods,
    orbits, a time simulated) and that the lab's readings follow the run it is given:
    ``--duration`` may then shorten the run down to :meth:`System.duration` with this
    parameter at its minimum, and no further (labs/engine/budget.py ``check_duration``).
    A lab without one refuses any ``--duration`` shorter than its own run.
    """
    if not (min <= default <= max):
        raise ValueError(f"default {default} outside [{min}, {max}]")
    if integer and not all(float(v).is_integer() for v in (default, min, max)):
        raise ValueError(f"an integer parameter needs whole default and bounds, got {default}")
    return field(
        default=float(default),
        metadata={
            "unit": unit,
            "min": float(min),
            "max": float(max),
            "description": description,
            "state": bool(state),
            "integer": bool(integer),
            "run_length": bool(run_length),
        },
    )


@dataclass(frozen=True)
class Parameter:
    """One parameter as the tool shows it: name, unit, default, inclusive range, meaning."""

    name: str
    unit: str
    default: float
    min: float
    max: float
    description: str
    #: a count: only whole numbers are accepted
    integer: bool = False

    def to_json(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


ErrorKind = Literal["relative", "absolute"]


@dataclass(frozen=True)
class Quantity:
    """A measured quantity compared with its prediction.

    ``tolerance`` is either a number or a function ``(params, timestep) -> number``, for
    tolerances derived from the integrator's error at the step in use; ``reason`` says how
    it was derived. ``error_kind`` "relative" compares |sim - pred| / |pred|, "absolute"
    compares |sim - pred| in the quantity's unit.

    ``graded=False`` makes the quantity informational: it shows the gap between the
    simulation and an idealization the model does not reach (a rigid contact, a textbook
    limit) with its value, error and reason, and is never counted as a pass or a fail
    (summary counts, exit codes, :attr:`RunResult.passed`). Its tolerance, if any, is the
    expected size of that gap, for the reader.

    ``presented`` ``(params, raw) -> value`` turns a raw measurement into the form the
    quantity is stated in: a ratio to the book's value (``T / T0``), a conversion by a
    kinematic identity (the damping ratio from the measured decrement), or the largest
    gap between a sampled curve ``(t, x)`` that :meth:`System.measure` returns and the
    closed-form curve. :meth:`System.measure` returns the raw measurement under the
    quantity's name, the comparison applies ``presented`` to it, and
    :meth:`System.predict` gives the prediction in the stated form: a closed form that only
    scales, converts or compares stays out of the measurement.
    """

    name: str
    unit: str
    description: str
    error_kind: ErrorKind
    tolerance: float | Callable[[Any, float], float]
    reason: str
    graded: bool = True
    presented: Callable[[Any, Any], float] | None = None

    def present(self, params: Any, raw: Any) -> float:
        """The raw measurement as the quantity states it (itself, unless ``presented``)."""
        return float(raw) if self.presented is None else float(self.presented(params, raw))

    def tolerance_at(self, params: Any, timestep: float) -> float:
        """The tolerance at ``params`` and ``timestep`` over the run being judged
        (:func:`labs.engine.tolerance.run_length`). A tolerance function is a closed form
        of those alone, so its value is kept per point (:data:`TOLERANCES` kept): a run
        asks it for the comparison and for its accuracy target, a validation again for
        its planning and its ladder, and some cost (the inertia lab's composite body's
        closed form, evaluated for three of its tolerances: 0.22 ms a run)."""
        if not callable(self.tolerance):
            return float(self.tolerance)
        key = (id(self), params, timestep, _tolerance.current_run_length())
        kept = _TOLERANCES.get(key)
        if kept is not None and kept[0] is self:
            return kept[1]
        value = float(self.tolerance(params, timestep))
        if len(_TOLERANCES) >= TOLERANCES:
            _TOLERANCES.clear()
        _TOLERANCES[key] = (self, value)
        return value

    def error(self, simulated: float, predicted: float) -> float:
        if self.error_kind == "relative":
            if predicted == 0:
                return math.inf if simulated != 0 else 0.0
            return abs(simulated - predicted) / abs(predicted)
        return abs(simulated - predicted)


#: a convergence ladder at the default step and coarser ones only (8h, 4h, 2h, h): the
#: default step's rung is the run itself, so the study costs 7/8 of the run instead of the
#: 2 + 4 = 6 runs of rungs at h/2 and h/4 (validation's largest cost). For a lab whose
#: default step meets 1e-6, 8h still sits in RK4's asymptotic range: measured over the
#: registry, the fitted orders of the labs that use it are 3.92-4.14 (order 4), 4.93-4.97
#: (order 5) and 2.11 (order 2), against 3.78-4.18, 4.80-5.00 and 2.00 on their earlier
#: ladders down to h/4; the other labs keep finer ladders (on this one the simple
#: pendulum read 3.48, Kepler 4.4, the asymmetric body 3.69, the cradle 3.61).
COARSE_LADDER = (8.0, 4.0, 2.0, 1.0)


@dataclass(frozen=True)
class Convergence:
    """The convergence study of a system: ``quantity`` at ``timestep * factors``.

    ``expected_order`` is the integrator's order for the quantity (4 for RK4 on a smooth
    system). The factors are chosen so that every error sits above the measurement floor
    and in the asymptotic range, where the log-log slope is the order.

    Where the textbook's idealization is a limit that the model reaches only as one of
    its own parameters shrinks (a blow's duration, a contact's stiffness), ``parameter``
    names it: the ladder then scales that parameter (the timestep follows through
    :meth:`System.timestep`) and the order is that of the approach to the limit.
    """

    quantity: str
    factors: tuple[float, ...] = (4.0, 2.0, 1.0, 0.5)
    expected_order: float = 4.0
    parameter: str | None = None


class System:
    """Base of every textbook system. Subclasses set the class attributes and hooks."""

    name: ClassVar[str]
    title: ClassVar[str]
    section: ClassVar[str]
    tags: ClassVar[tuple[str, ...]] = ()
    model_file: ClassVar[str]  # relative to models/
    Params: ClassVar[type]
    quantities: ClassVar[tuple[Quantity, ...]]
    convergence: ClassVar[Convergence]
    integrator: ClassVar[str] = "RK4"
    #: names of model elements the code refers to: checked by the generic tests
    named_elements: ClassVar[tuple[str, ...]] = ()
    #: notes shown by `dynlab show` and the report: idealizations, limits
    notes: ClassVar[str] = ""
    #: other systems shown with this one as "see also" (`dynlab show`, the report): names
    #: in the registry, another use of the same idea (two labs of similarity)
    related: ClassVar[tuple[str, ...]] = ()
    #: the report's parameter sweep: (parameter name, start, stop, count), or None
    report_sweep: ClassVar[tuple[str, float, float, int] | None] = None
    #: what the 3-D view draws beside the bodies (labs.engine.overlays: Trail, Vector, Ghost)
    overlays: ClassVar[tuple[Overlay, ...]] = ()
    #: the body whose frame the 3-D view holds fixed (None: the world's): every pose, trail,
    #: vector and ghost is drawn relative to that body's pose at each frame (a compass on a
    #: turning Earth, seen from its station)
    view_frame: ClassVar[str | None] = None
    #: the quantity the 3-D view plots beside the scene (labs.engine.overlays.Plot); None:
    #: the first curve of ``time_history``, else the first joint's position
    view_plot: ClassVar[Plot | None] = None
    #: the 3-D view's default playback speed (1: true speed, 0.01: slow motion); None: the
    #: largest of 1, 0.5, 0.2, 0.1, ... that makes the run's loop last a few seconds
    view_time_scale: ClassVar[float | None] = None
    #: the case (0-based, of those ``initial_states`` yields) the 3-D view shows by default
    view_case: ClassVar[int] = 0
    #: the cases the offline 3-D view offers as a choice, one label per case in the order
    #: ``initial_states`` yields them (the cradle's touching and gapped rows); empty: the
    #: page shows ``view_case`` alone (``dynlab view --case N`` shows another)
    view_cases: ClassVar[tuple[str, ...]] = ()
    #: the parameter that sets the run's length (in seconds, or a count of periods) and
    #: over which the lab reads its measurement windows, its tolerances or its refusals
    #: (the bicycle's free runs: ``duration_s``; the phase portrait's shear check:
    #: ``periods``), or None. Such a lab refuses a ``--duration`` other than its own run's,
    #: naming the parameter and its range: a longer run would be judged over the default's
    length_parameter: ClassVar[str | None] = None
    #: why the run's length is the lab's own when no parameter sets it (the thrown pair's
    #: run is its flight), or "": such a lab refuses any other ``--duration`` with it
    duration_fixed_by: ClassVar[str] = ""
    #: what the lab's own run must cover at its parameters, in words a student reads in
    #: the refusal of a shorter ``--duration`` ("the flight, to its landing at z = 0"), on a
    #: lab without a ``run_length`` parameter; "": a generic phrase
    run_covers: ClassVar[str] = ""

    # ---- hooks -------------------------------------------------------------------------
    def check(self, p: Any) -> None:
        """Refuse parameter combinations the lab cannot honour (raise :class:`InputError`)."""

    def check_length(self, p: Any, duration: float, dt: float | None) -> None:
        """Refuse a run of ``duration`` s (asked with ``--duration``) at the step ``dt``
        that the lab cannot measure though its own run measures (raise
        :class:`InputError`): an event the longer run reaches (the lumped bar striking
        the wall again). :meth:`check` covers the lab's own run."""

    def edit(self, spec: mujoco.MjSpec, p: Any) -> None:
        """Apply the parameters to the model spec (mass and inertia go through here)."""

    def timestep(self, p: Any) -> float:
        """The default timestep (s) for these parameters."""
        raise NotImplementedError

    #: the accuracy target the default timestep meets (relative error of the convergence
    #: quantity), or None: the lab estimates what its default step gives
    #: (:meth:`default_accuracy`)
    accuracy: ClassVar[float | None] = None

    def default_accuracy(self, p: Any) -> float:
        """The accuracy (relative error of the convergence quantity) of the default step:
        the lab's :attr:`accuracy` where its :meth:`timestep` is chosen to meet a target
        (``dynlab show`` says "its target"), else the estimate there, the quantity's
        tolerance over SAFETY (the error model without the safety factor; ``show`` says
        "estimated"; for a step set as a fixed fraction of a period or a contact time).
        A lab that chooses its step for a target must declare it: :meth:`timestep_for`
        scales the step from this value, so the lab's own accuracy gives back its default
        step (tests/test_default_accuracy.py)."""
        if self.accuracy is not None:
            return self.accuracy
        tolerance = self.quantity(self.convergence.quantity).tolerance_at(p, self.timestep(p))
        return tolerance / _tolerance.SAFETY

    def timestep_for(self, p: Any, accuracy: float | None) -> float:
        """The step whose estimated error meets ``accuracy`` (None: the default step).

        The default's estimate scales as h^order (the convergence study's expected order),
        so h = h_default (accuracy / estimate)^(1/order). A lab whose accuracy is set by a
        model parameter (its convergence ladder scales that parameter, not the step)
        refuses: its step cannot buy accuracy.
        """
        default = self.timestep(p)
        if accuracy is None:
            return default
        study = self.convergence
        if study.parameter is not None:
            raise InputError(
                f"{self.name}: its accuracy is set by {study.parameter}, not by the "
                f"timestep (the gap to the textbook's limit shrinks with {study.parameter}); "
                "--accuracy does not apply"
            )
        estimate = self.default_accuracy(p)
        order = study.expected_order
        step = default * (accuracy / estimate) ** (1 / order)
        shortest, longest = self.error_model_steps(p)
        # the accuracies the error model holds for: the estimate at the step range's ends
        # (it scales as h^order), with a relative slack of 1e-9 for the round trip
        finest = estimate * (shortest / default) ** order
        coarsest = estimate * (longest / default) ** order
        if not shortest * (1 - 1e-9) <= step <= longest * (1 + 1e-9):
            asked = "coarser" if step > longest else "finer"
            raise InputError(
                f"{self.name}: --accuracy {accuracy:.3g} asks a step of {step:.4g} s, "
                f"{asked} than its error model holds for ({self.error_model_reason}); "
                f"here ask --accuracy between {finest:.3g} and {coarsest:.3g}"
                if shortest > 0
                else f"{self.name}: --accuracy {accuracy:.3g} asks a step of {step:.4g} s, "
                f"{asked} than its error model holds for ({self.error_model_reason}); "
                f"here ask --accuracy <= {coarsest:.3g}"
            )
        return self.step_on_grid(p, step)

    def step_on_grid(self, p: Any, step: float) -> float:
        """``step`` (s) moved to the next finer step of :meth:`step_grid` (T/(m M), M whole),
        never coarser; ``step`` itself where the lab has no grid."""
        grid = self.step_grid(p)
        if grid is None:
            return step
        event, multiple = grid
        return event / (multiple * max(1, math.ceil(event / (multiple * step) - 1e-9)))

    def step_grid(self, p: Any) -> tuple[float, int] | None:
        """(T, m): a time T (s) the lab's readings need on a step boundary (a pulse's end,
        a contact's duration) in a multiple of m steps, as its default step has it; a step
        chosen for ``--accuracy`` is then the next finer T/(m M), M whole. None: any step
        (default)."""
        return None

    #: why the lab's error model holds only between the steps of :meth:`error_model_steps`
    #: (where its constants were measured, what a finer step stops resolving), for the
    #: refusal of an ``--accuracy`` outside them
    error_model_reason: ClassVar[str] = ""

    def error_model_steps(self, p: Any) -> tuple[float, float]:
        """The shortest and the longest step (s) for which the lab's error model holds at
        ``p`` (default: any step): ``--accuracy`` asking a step outside them is refused
        (exit 2) with :attr:`error_model_reason` and the accuracies that are valid."""
        return 0.0, math.inf

    def duration_for(self, p: Any, dt: float) -> float:
        """The default simulated time (s) at the step ``dt``: :meth:`duration`, unless the
        lab's run must reach some steps past an event (a reading's samples, a crossing's
        bracket), which an ``--accuracy`` coarser than the default moves."""
        return self.duration(p)

    def duration(self, p: Any) -> float:
        """The default simulated time (s), computed from the analytic time scale."""
        raise NotImplementedError

    def initial_states(self, data: mujoco.MjData, p: Any) -> Iterable[None]:
        """Write each case's initial state into ``data`` and yield once per case.

        The engine calls ``mj_forward`` and records the state at each yield, then resets
        ``data`` to the model's defaults for the next case.

        Most systems have one case; a system that needs several runs of the same model
        (two normal modes, two strike points) yields several times. ``data.model`` has
        the run's sizes and timestep, but may be another point's model of a batch (one
        MjData serves them all): read every other property from ``p``.
        """
        yield None

    #: the mjtState components that :meth:`controls` returns, by name (e.g.
    #: ``"mjSTATE_XFRC_APPLIED"``; None: mjSTATE_CTRL). A name, so that declaring it
    #: imports no MuJoCo (:meth:`control_components` gives the bits)
    control_spec: ClassVar[str | None] = None

    def control_components(self) -> int:
        """The mjtState bits of :attr:`control_spec` (mjSTATE_CTRL when it is None)."""
        import mujoco

        return int(getattr(mujoco.mjtState, self.control_spec or "mjSTATE_CTRL"))

    def controls(self, model: mujoco.MjModel, p: Any, nstep: int) -> np.ndarray | None:
        """Open-loop inputs, (ncase or 1, nstep, size of ``control_spec``), or None."""
        return None

    def passive_force(self, model: mujoco.MjModel, data: mujoco.MjData, p: Any) -> None:
        """An applied force (drag, central, Lorentz) added into ``data.qfrc_passive``.

        Override it to declare one: the engine then installs it as MuJoCo's
        ``mjcb_passive`` for its rollout only (``labs/engine/forces.py``), which MuJoCo
        evaluates at every RK4 stage, and simulates on one thread. It reads the state in
        ``data`` (qpos, qvel, time) and only the parameters that reach the model (not
        ``state=True``): points sharing a compiled model share the force.
        """

    def measure(self, trajectories: list[Trajectory], p: Any) -> dict[str, float]:
        raise NotImplementedError

    def predict(self, p: Any) -> dict[str, float]:
        raise NotImplementedError

    def predict_measured(self, p: Any, measured: Mapping[str, float]) -> dict[str, float]:
        """The predictions the comparison uses: :meth:`predict` unless overridden.

        A lab whose closed form holds at the state the run actually kept (a rolling disk
        that slowly loses speed) overrides this to evaluate it at the measured state that
        :meth:`measure` returns beside its quantities (e.g. ``mean_speed``); the closed
        form stays here, out of :meth:`measure`, which reads the trajectory only.
        """
        return self.predict(p)

    def convergence_at(self, p: Any) -> Convergence:
        """The convergence study at parameters ``p``: :attr:`convergence` unless overridden.

        A lab whose ladder must move with its parameters (every rung's error above the
        round-off floor and in the asymptotic range, where the log-log slope is the order)
        returns that ladder here, from its error model; one whose study cannot show its
        order at ``p`` raises :class:`InputError` saying why (the run is not refused). The
        quantity and the parameter it scales stay those of :attr:`convergence`.

        By default a timestep ladder is moved finer (its factors halved) until it is in the
        asymptotic range of the lab's own error model at ``p``: its coarsest rung within
        :meth:`error_model_steps`, the model's log-log slope over the rungs the expected
        order (:func:`labs.engine.asymptotic.asymptotic_study`); at the defaults no lab's
        ladder moves."""
        from labs.engine.asymptotic import asymptotic_study

        return asymptotic_study(self, p, self.convergence)

    # ---- a convergence rung: the study's quantity alone -----------------------------------
    # A rung is simulated for one number, the convergence quantity's error. A lab whose
    # other quantities cost far more than that one (a threshold refined by more runs, a
    # closed form integrated per contact stiffness) narrows a rung to it with these three
    # hooks; tests/test_validation.py checks, for every system, that at its defaults the
    # narrowed rung's measurement and prediction are the full run's, bit for bit.

    def study_cases(self, p: Any) -> slice | None:
        """The cases (in :meth:`initial_states`' order) the convergence quantity is read
        from, or None: every case. A convergence rung simulates only these (a lab whose
        :meth:`controls` differ by case keeps None: its rows would no longer match)."""
        return None

    def measure_study(self, trajectories: list[Trajectory], p: Any) -> dict[str, float]:
        """The convergence quantity's raw measurement, under its name, from the
        trajectories of :meth:`study_cases` (every case when that is None):
        :meth:`measure` unless overridden."""
        return self.measure(trajectories, p)

    def predict_study(self, p: Any, measured: Mapping[str, float]) -> float:
        """The convergence quantity's prediction, as :meth:`predict_measured` gives it
        (which it is unless overridden), from :meth:`measure_study`'s ``measured``."""
        return self.predict_measured(p, measured)[self.convergence.quantity]

    def time_history(self, trajectories: list[Trajectory], p: Any) -> dict | None:
        """Simulated against predicted over time, for the report, or None (no such prediction).

        ``{label: {"time": (n,) s, "simulated": (n,), "predicted": (n,), "unit": str}}``:
        each curve samples the simulation and the closed form at the same times.
        """
        return None

    def analytic_qpos(self, p: Any, t: np.ndarray) -> np.ndarray | None:
        """The closed-form generalized positions at times ``t`` (s): (n, nq), or None.

        The 3-D view's :class:`~labs.engine.overlays.Ghost` poses a translucent copy of the
        model with it; the closed form comes from ``analytic/`` only.
        """
        return None

    # ---- parameters ----------------------------------------------------------------------
    @classmethod
    def parameters(cls) -> tuple[Parameter, ...]:
        return _parameters(cls.Params)

    def params(self, values: Mapping[str, float] | None = None) -> Any:
        """The ``Params`` with ``values`` over the defaults, each checked against its range.

        :meth:`check` is a function of the frozen ``Params`` alone: a point it accepted is
        not checked again in this process (:data:`CHECKED` points a system; a validation
        checks its default point for the run and for the ladder, ``dynlab bench`` on every
        turn; ``bicycle_free_runs``' check evaluates the lean at 4001 times), until a closed
        form of ``analytic`` is replaced (:func:`analytic.forget_on_change`). A refusal is
        never kept: it is raised again each time."""
        values = dict(values or {})
        declared = {p.name: p for p in self.parameters()} if values else {}
        for name, value in values.items():
            if name not in declared:
                raise InputError(
                    f"unknown parameter {name!r} for system {self.name!r}; "
                    f"valid: {', '.join(declared)}"
                )
            spec = declared[name]
            if not isinstance(value, int | float) or not math.isfinite(value):
                raise InputError(f"parameter {name!r} must be a finite number, got {value!r}")
            if not (spec.min <= value <= spec.max):
                raise InputError(
                    f"parameter {name!r} = {value!r} is out of range "
                    f"[{spec.min:g}, {spec.max:g}] {spec.unit}"
                )
            if spec.integer and not float(value).is_integer():
                raise InputError(f"{name} must be a whole number, got {value:g}")
        return self.checked(self.Params(**{k: float(v) for k, v in values.items()}))

    def checked(self, p: Any) -> Any:
        """``p``, after :meth:`check` unless this process accepted it already (and no
        closed form was replaced since: :meth:`params`); a refusal is raised each time.
        A convergence ladder checks each rung's point, a lab's ``convergence_at`` and the
        budget's advice and run length the points they try: the same points again
        (gyrocompass_scaled's default three times and each rung's twice in a validation's
        planning, 4 repeats, 0.04-0.05 s of CPU of its 0.45-0.49 s of checks at load 16;
        the registry's other 63 systems check in 0.03 s)."""
        checked = self.__dict__.setdefault("_checked", {})
        changes = _CLOSED_FORM_CHANGES[0]  # a check may evaluate closed forms
        if checked.get(p) != changes:
            self.check(p)
            checked[p] = changes
            if len(checked) > CHECKED:
                checked.clear()
        return p

    def model_key(self, p: Any) -> tuple[float, ...]:
        """The values of the parameters that reach the model (not declared ``state``)."""
        return _model_fields(type(p))(p)

    def quantity(self, name: str) -> Quantity:
        for q in self.quantities:
            if q.name == name:
                return q
        raise KeyError(name)


#: parameter points a system keeps as checked (:meth:`System.params`)
CHECKED = 256
#: how many times a closed form of ``analytic`` was replaced: a point checked before the
#: last replacement is checked again (:meth:`System.params`; a count, not a forget
#: registered for each system's points, which a system made per call would pile up)
_CLOSED_FORM_CHANGES = [0]


def _count_closed_form_change() -> None:
    _CLOSED_FORM_CHANGES[0] += 1


analytic.forget_on_change(_count_closed_form_change)
#: tolerances kept, by quantity, point, step and run length (:meth:`Quantity.tolerance_at`)
TOLERANCES = 4096
_TOLERANCES: dict[tuple, tuple[Quantity, float]] = {}
analytic.forget_on_change(_TOLERANCES.clear)


@functools.cache
def _parameters(params: type) -> tuple[Parameter, ...]:
    """The declared parameters of a ``Params`` dataclass (made once a class: 37 us)."""
    return tuple(
        Parameter(
            name=f.name,
            unit=f.metadata["unit"],
            default=f.default,
            min=f.metadata["min"],
            max=f.metadata["max"],
            description=f.metadata["description"],
            integer=bool(f.metadata.get("integer", False)),
        )
        for f in dataclasses.fields(params)
    )


@functools.cache
def _model_fields(params: type) -> Callable[[Any], tuple[float, ...]]:
    """A getter of the values of ``params``' fields that reach the model, as a tuple."""
    names = [f.name for f in dataclasses.fields(params) if not f.metadata.get("state", False)]
    if not names:
        return lambda _p: ()
    getter = operator.attrgetter(*names)
    return (lambda p: (getter(p),)) if len(names) == 1 else getter


class Registry:
    """Every system by name; a duplicate name is refused."""

    def __init__(self) -> None:
        self._systems: dict[str, System] = {}

    def add(self, system: System) -> None:
        if system.name in self._systems:
            raise ValueError(f"duplicate system name {system.name!r}")
        self._systems[system.name] = system

    def get(self, name: str) -> System:
        try:
            return self._systems[name]
        except KeyError:
            raise InputError(
                f"unknown system {name!r}; valid: {', '.join(sorted(self._systems))}"
            ) from None

    def names(self) -> list[str]:
        return list(self._systems)

    def __iter__(self):
        return iter(self._systems.values())

    def __len__(self) -> int:
        return len(self._systems)


REGISTRY = Registry()


def register(cls: type[System]) -> type[System]:
    """Class decorator: instantiate the system and add it to :data:`REGISTRY`."""
    REGISTRY.add(cls())
    return cls
