"""The one budget every simulation is checked against before it starts, and the refusals of
a timestep or a duration the system's own time scales make meaningless.

A run records every step of every case: the full physics state, the controls (the
components of the system's control spec: actuators, or 6 per body for applied Cartesian
forces) and the sensors, 8 bytes each: :func:`recorded_bytes`, the one count both this
budget and ``labs.engine.simulate`` (which streams a batch by it) use. What the process
really holds:

* up to ``labs.engine.simulate.STREAM_BYTES`` (256 MB) of records, the records in memory
  (rollout writes the states into them; its sensor array is the rest; a run without
  controls records zeros that are never touched);
* past it, the records are in a temporary file and the process holds one stretch of
  ``STREAM_STEPS`` (20 000) steps of one case while simulating, and, while measuring,
  the pages of the record it reads: one block for a lab that reads its record a block at
  a time (``labs.engine.blocks``: the tops, which let go of each block's pages after it),
  all of it for the others;
* the measurement's signals: a block's (8192 samples, about 1.3 MB) for the tops; the
  other labs still derive whole-run signals, 100 to 1800 B a case-step measured beside
  the record (README, "Cost against length").

So the budget on the recorded size bounds the record's memory up to 256 MB and the
temporary disk past it, and the budget on the steps bounds the time (a top's step with
its sensors costs about 30 us on one core, so 10 M case-steps are about 5 minutes).
run, sweep, validate, view and the interactive page all go through
:func:`check_budget` (labs/engine/compare.py calls it for every batch it prepares).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

from labs.engine.errors import InputError

#: recorded state one batch may take, bytes: in memory up to simulate.STREAM_BYTES, in a
#: temporary file (its room reserved before the run starts) past that
BYTES_BUDGET = 2e9
#: steps x cases one batch may take (about 5 minutes of the slowest lab on one core)
STEPS_BUDGET = 10e6
#: RK4's error grows as h^4: at (1/accuracy)^(1/4) times the default step the estimated
#: relative error of a lab whose default meets 1e-6 reaches 1 (31.6x the step), and
#: past that the run measures nothing (RK4 is unstable on an oscillator from w h = 2.83,
#: 28x to 47x the labs' default steps)
COARSEST_FACTOR = 1e6**0.25


def _size(value: float) -> str:
    if not math.isfinite(value):
        return "unbounded bytes"
    for unit, scale in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if value >= scale:
            return f"{value / scale:.3g} {unit}"
    return f"{value:.3g} bytes"


def _steps(value: float) -> str:
    if not math.isfinite(value):
        return "more steps than a float counts"
    if value >= 1e6:
        return f"{value / 1e6:.3g} M steps"
    if value >= 1e3:
        return f"{value / 1e3:.3g} k steps"
    return f"{value:.0f} steps"


def recorded_bytes(nstep: float, ncase: int, row_size: int) -> float:
    """Bytes of recorded state: (nstep + 1) rows of ``row_size`` float64 per case (state,
    controls, sensors: ``labs.engine.compare._row_size``)."""
    return (nstep + 1) * ncase * row_size * 8.0


def check_budget(
    system: Any, points: list[Any], nstep: float, ncase: int, row_size: int, user_set: dict
) -> None:
    """Refuse a batch of ``ncase`` cases of ``nstep`` steps over the budget, naming it and
    what to lower. ``points`` are the batch's parameters (for the advice)."""
    size = recorded_bytes(nstep, ncase, row_size)
    steps = nstep * ncase
    if math.isfinite(size) and size <= BYTES_BUDGET and steps <= STEPS_BUDGET:
        return
    over = (
        f"the budget is {_size(BYTES_BUDGET)}"
        if not (size <= BYTES_BUDGET)
        else f"the budget is {_steps(STEPS_BUDGET)}"
    )
    cases = f"{ncase} case" + ("s" if ncase != 1 else "")
    raise InputError(
        f"{system.name}: needs {_steps(nstep)} x {cases}, about {_size(size)} of recorded "
        f"state; {over}: {_advice(system, points[0], user_set)}"
    )


def _advice(system: Any, p: Any, user_set: dict) -> str:
    """Which parameters lengthen the run (lower them) and which shorten the step."""
    lower, higher = [], []
    length = user_set.get("duration")
    base = _nstep_of(system, p, length)
    for f in dataclasses.fields(p):
        lo, hi = f.metadata["min"], f.metadata["max"]
        value = getattr(p, f.name)
        for target, bucket in ((lo, lower), (hi, higher)):
            if target == value:
                continue
            trial = value + 0.5 * (target - value)
            try:
                point = dataclasses.replace(p, **{f.name: trial})
                system.checked(point)
                fewer = _nstep_of(system, point, length) < 0.9 * base
            except Exception:  # a combination the lab refuses is no advice
                continue
            if fewer:
                bucket.append(f.name)
    parts = []
    if lower:
        parts.append("lower " + " or ".join(lower))
    if higher:
        parts.append("raise " + " or ".join(higher))
    if user_set.get("duration") is not None:
        parts.append("shorten --duration")
    parts.append("raise --timestep (or --accuracy)")
    return ", ".join(parts[:-1]) + (", or " if len(parts) > 1 else "") + parts[-1]


def _nstep_of(system: Any, p: Any, duration: float | None) -> float:
    return (duration or system.duration(p)) / system.timestep(p)


def check_timestep(system: Any, p: Any, timestep: float) -> None:
    """Refuse a step coarser than :data:`COARSEST_FACTOR` times the system's default."""
    default = system.timestep(p)
    if timestep > COARSEST_FACTOR * default:
        raise InputError(
            f"timestep {timestep:g} s is coarse against {system.name}'s own time scale: "
            f"its default step is {default:.4g} s, and at more than {COARSEST_FACTOR:.3g}x "
            f"that (here {timestep / default:.3g}x) RK4's error, growing as h^4, reaches "
            f"the size of the motion; use at most {COARSEST_FACTOR * default:.4g} s"
        )
    shortest, longest = system.error_model_steps(p)
    if not shortest * (1 - 1e-9) <= timestep <= longest * (1 + 1e-9):
        side = "coarser" if timestep > longest else "finer"
        bound = f"at most {longest:.10g} s" if timestep > longest else f"at least {shortest:.10g} s"
        raise InputError(
            f"timestep {timestep:g} s is {side} than {system.name}'s error model holds for "
            f"({system.error_model_reason}); use {bound}"
        )
    grid = system.step_grid(p)
    if grid is not None:
        # the lab reads an event (a pulse's end, a contact's duration) on a step boundary,
        # in a multiple of m steps: a step that does not divide it moves the event inside
        # a step, which the lab's error model does not cover
        event, multiple = grid
        cells = event / (multiple * timestep)
        if abs(cells - round(cells)) > 1e-6 * cells or round(cells) < 1:
            finer = system.step_on_grid(p, timestep)
            cells_text = "" if multiple == 1 else f" in a multiple of {multiple} steps"
            raise InputError(
                f"timestep {timestep:g} s does not put {system.name}'s event at {event:.6g} s "
                f"on a step boundary{cells_text}, which its error model needs; the nearest "
                f"finer step that does is {finer:.10g} s"
            )


def check_length_parameter(system: Any, p: Any, duration: float, own: float) -> None:
    """Refuse a ``duration`` other than ``own`` (the lab's) on a lab that declares its run
    length as a parameter (``System.length_parameter``): its measurement windows and its
    refusals are read over that parameter, so a run lengthened past it is not measured
    over its length; the message names the parameter and its range."""
    name = getattr(system, "length_parameter", None)
    fixed = getattr(system, "duration_fixed_by", "")
    if (name is None and not fixed) or abs(duration - own) <= 1e-9 * own:
        return
    asked = f"--duration {duration:g} s does not apply to {system.name}"
    if name is None:
        raise InputError(f"{asked}: its run is {fixed} ({own:.4g} s here)")
    spec = next(f for f in dataclasses.fields(p) if f.name == name)
    unit = "" if spec.metadata["unit"] == "1" else f" {spec.metadata['unit']}"
    raise InputError(
        f"{asked}: its run's length is set by its parameter {name} "
        f"({spec.metadata['min']:g} to {spec.metadata['max']:g}{unit}, now "
        f"{getattr(p, name):g}{unit}: {own:.4g} s), over which it reads its windows, "
        f"tolerances and refusals; use --set {name}=VALUE instead"
    )


def shortest_duration(system: Any, p: Any, dt: float | None = None) -> tuple[float, Any]:
    """The shortest run (s) the lab can be measured over at ``p``, and the run-length
    parameter that sets it (its ``dataclasses.Field``), or None.

    A lab whose readings follow the run it is given declares the parameter that counts its
    run (``param(..., run_length=True)``: periods, orbits, a time simulated): its shortest
    run is :meth:`System.duration` with that parameter at its minimum (the shortest of
    several such, each alone; a combination the lab's ``check`` refuses sets no limit).
    Any other lab is measured over its own run alone (a flight to its landing, a probe to
    the distance it is read at, a sweep's slowest case): its shortest run is
    ``duration(p)``. Both at the run's step ``dt`` (None: the default step) where the lab
    pads its run by some steps past its reading (:meth:`System.duration_for`: a coarser
    ``--accuracy`` moves it).
    """

    def length(point: Any) -> float:
        return system.duration(point) if dt is None else system.duration_for(point, dt)

    shortest, limiting = length(p), None
    for f in dataclasses.fields(p):
        if not f.metadata.get("run_length") or not f.metadata["min"] < getattr(p, f.name):
            continue
        try:
            point = dataclasses.replace(p, **{f.name: f.metadata["min"]})
            system.checked(point)
            least = length(point)
        except Exception:  # a combination the lab refuses sets no limit
            continue
        if least < shortest:
            shortest, limiting = least, f
    return shortest, limiting


def rounded_up(value: float, digits: int = 4) -> str:
    """``value`` printed to ``digits`` significant digits, rounded up: a limit the user may
    type back (2.13947 s prints 2.14, not 2.139, which would be refused again)."""
    shown = float(f"{value:.{digits}g}")
    if shown < value:
        shown += 10.0 ** (math.floor(math.log10(value)) - digits + 1)
    return f"{shown:.{digits}g}"


def check_duration(system: Any, p: Any, duration: float, dt: float | None = None) -> None:
    """Refuse a duration shorter than the shortest run the lab can be measured over
    (:func:`shortest_duration`), naming it and why, before any simulation: a run that
    stops before the lab's readings would otherwise fail to measure (exit 4) or read an
    empty window (NaN); ``dt`` the run's step. And any other than the lab's own on a lab
    whose run length is a parameter it reads its windows over (``System.length_parameter``).
    A long enough run is the lab's to refuse still (``System.check_length``: an event it
    reaches that the lab's own run does not)."""
    check_length_parameter(system, p, duration, system.duration(p))
    shortest, limiting = shortest_duration(system, p, dt)
    if duration >= shortest * (1 - 1e-9):
        system.check_length(p, duration, dt)
        return
    least = rounded_up(shortest)
    asked = (
        f"duration {duration:g} s is too short to measure {system.name}: the run must "
        f"last at least {least} s"
    )
    if limiting is not None:
        meta = limiting.metadata
        unit = "" if meta["unit"] == "1" else f" {meta['unit']}"
        raise InputError(
            f"{asked}, {limiting.name} = {meta['min']:g}{unit} ({meta['description']}), "
            f"the fewest it measures over; ask --duration {least} or longer"
        )
    covers = system.run_covers or "the run its readings are made over"
    raise InputError(
        f"{asked} at these parameters: {covers}; ask --duration {least} or longer, or leave it out"
    )
