"""``write_report``: validation results to a folder of HTML, SVG and JSON, atomically.

The report only reads what the engine produced (physics and presentation stay apart): the
run's trajectories and their compiled models, the comparison and the convergence study.
Two things are computed here, both generic: the conserved quantities recomputed by MuJoCo
on the recorded states (:mod:`labs.report.invariants`) and, for a system that declares
``report_sweep``, a run at each point of its grid (:mod:`labs.report.sweeps`).

Layout of ``DIR``::

    index.html              summary and one row per system and quantity
    results.json            the ``dynlab validate --json`` document, plus "report"
    systems/<name>.html     a page per system
    systems/<name>/*.svg    its figures; view.html its 3-D view (when labs.view imports)

The report is built in a temporary folder beside ``DIR`` and moved over it only when
complete, so an interrupted or failed run leaves the previous report as it was.
"""

from __future__ import annotations

import ctypes
import json
import math
import multiprocessing
import os
import platform
import shutil
import tempfile
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from labs.engine import compare
from labs.engine.errors import InputError, MeasurementFailed, SimulationFailed
from labs.engine.system import System
from labs.output import directory_target, report_lock
from labs.report import pages, plots
from labs.report.invariants import invariants
from labs.report.sweeps import report_sweep
from labs.report.units import axis_label, unit_text

Progress = Callable[[str], None] | None

#: cases of one run whose invariants are plotted (a batched run may hold many)
MAX_CASES = 4


def write_report(
    validations: Sequence[compare.ValidationResult],
    directory: str | os.PathLike,
    *,
    wall_time: float,
    progress: Progress = None,
) -> Path:
    """Write the validation report of ``validations`` to ``directory`` and return its path.

    The pages' parts that read the runs' trajectories (figures, invariants, sweep, view:
    :meth:`Staging.part`) are made here, one process per core; ``dynlab validate
    --report`` instead makes them in the validation's own workers right after each run
    (:func:`staged_report`), so the trajectories never cross a pipe.

    Args:
      validations: the results of :func:`labs.engine.compare.validate`, one per system,
        in the order the index lists them.
      directory: the report's folder; replaced as a whole if it holds a previous report,
        refused if it holds anything else.
      wall_time: the total run time (s) shown in the summary.
      progress: called once per system with a short message (``report: <name>``) as its
        page is written.

    Raises:
      InputError: ``directory`` exists and is not a report, cannot be written
        (:func:`labs.output.directory_target`), is being written by another run (its
        lock), or a system is given twice (nothing is written).
    """
    _check_once([v.run.system for v in validations])
    with staged_report(directory) as staging:
        parts = staging.parts(list(validations))
        return staging.finish(validations, parts, wall_time=wall_time, progress=progress)


def _check_once(names: Sequence[str]) -> None:
    twice = sorted({n for n in names if list(names).count(n) > 1})
    if twice:
        raise InputError(f"the report lists each system once; given twice: {', '.join(twice)}")


@contextmanager
def staged_report(directory: str | os.PathLike) -> Iterator[Staging]:
    """The report's folder checked and locked, and a staging folder beside it that
    :meth:`Staging.finish` moves over it; removed if the block ends otherwise.

    Raises:
      InputError: as :func:`write_report`, before anything is simulated or written.
    """
    # a link to a folder: the folder it points to is replaced, the link kept
    target = directory_target(os.fspath(directory), "report directory")
    with report_lock(target):  # the CLI holds it already, from before the validation
        _check_target(target)
        _remove_stale_staging(target)
        staging = Path(
            tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".partial", dir=target.parent)
        )
        try:
            (staging / "systems").mkdir()
            (staging / pages.STYLESHEET).parent.mkdir(parents=True, exist_ok=True)
            (staging / pages.STYLESHEET).write_text(pages.STYLE, encoding="utf-8")
            yield Staging(target, staging, _shared_viewer_script(staging))
        finally:
            shutil.rmtree(staging, ignore_errors=True)  # gone already once finished


@dataclass
class Part:
    """What a system's page needs from its run's trajectories, made where the run was
    (a pool worker): a few kB of rows and captions; its figures and view are files in
    the staging folder already."""

    figures: dict[str, list[pages.Figure]]
    invariant_rows: list[tuple[str, str, float | None, str]]
    not_conserved: list[str]
    sweep_table: tuple[list[str], list[list[Any]]] | None
    sweep_note: str
    view_file: str | None
    view_note: str
    model_settings: list[tuple[str, str]]
    contact_rows: list[list[str]]
    joint_rows: list[list[str]]
    problems: list[str]
    #: CPU seconds of each part of the work (invariants, figures, sweep, view)
    cpu: dict[str, float] = field(default_factory=dict)


@dataclass
class Staging:
    """A report being built: its target, its staging folder and the views' shared files."""

    target: Path
    folder: Path
    viewer_src: str | None
    #: the wall time (s) :meth:`finish` spent on the pages before writing the index (a
    #: timed finish), else None
    pages_time: float | None = None

    def cost(self, system: System, steps: int) -> int:
        """The cost of :meth:`part` in steps of the run (``steps`` times its cases): one
        pass for the invariants and the view, and the sweep's runs."""
        sweep = report_sweep(system)
        if sweep is None:
            return steps
        # a sweep at a coarser accuracy target runs fewer steps: h scales as
        # (target / estimate)^(1/order) (System.timestep_for)
        fewer = 1.0
        if sweep.accuracy is not None:
            own = system.default_accuracy(system.params({}))
            fewer = (own / sweep.accuracy) ** (1 / system.convergence.expected_order)
        return steps + int(steps * sweep.points * fewer)

    def part(self, system: System, run: compare.RunResult) -> Part:
        """The page's parts made from ``run``'s trajectories: safe in a forked worker
        (every file it writes is in ``systems/<name>/``). BLAS on one thread
        (compare.one_blas_thread): the time histories, the invariants and the view's
        recording are small products that two threads per worker only spin on; measured
        over 8 systems (load 13-15) 3.24 s of CPU against 3.43 s, bicycle_free_runs' page
        198 ms against 308 ms."""
        with compare.one_blas_thread():
            return _part(system, run, self.folder / "systems", self.viewer_src)

    def parts(self, validations: list[compare.ValidationResult]) -> list[Part]:
        """:meth:`part` of every validation, one process per core (the costliest first)."""
        return _parts(self, validations)

    def finish(
        self,
        validations: Sequence[compare.ValidationResult],
        parts: Sequence[Part],
        *,
        wall_time: float,
        progress: Progress = None,
        timed: bool = False,
    ) -> Path:
        """Write the pages, the index and results.json, and put the report in place.

        ``wall_time``: the validation's wall time (s), with the parts made in its workers.
        ``timed``: measure the pages' own time here too (:attr:`pages_time`), so that the
        index's run time and results.json cover the whole command as its printed time
        does; without it (``write_report``) the index shows ``wall_time`` alone and the
        same inputs give the same bytes."""
        _check_once([v.run.system for v in validations])
        clock = time.perf_counter() if timed else None
        self.pages_time = _build(
            list(validations),
            list(parts),
            self.folder,
            wall_time=wall_time,
            progress=progress,
            clock=clock,
        )
        _make_public(self.folder)
        _replace(self.folder, self.target)
        return self.target


# ---- the folder --------------------------------------------------------------------------


def _remove_stale_staging(target: Path) -> None:
    """Remove staging folders that a killed run (SIGKILL: no cleanup ran) left beside
    ``target``; safe because the caller holds the report's lock (one run at a time)."""
    for stale in target.parent.glob(f".{target.name}.*.partial"):
        if stale.is_dir() and not stale.is_symlink():
            shutil.rmtree(stale, ignore_errors=True)


def _check_target(target: Path) -> None:
    if not target.exists():
        return
    if not target.is_dir():
        raise InputError(f"report directory {target} exists and is not a directory")
    if any(target.iterdir()) and not (
        (target / "results.json").is_file() and (target / "index.html").is_file()
    ):
        raise InputError(
            f"report directory {target} exists and is not a dynlab report "
            "(no results.json and index.html); refusing to replace it"
        )


def _make_public(folder: Path) -> None:
    """mkdtemp makes a private folder: give the report the permissions of a new folder."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(folder, 0o777 & ~umask)


_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


def _exchange(a: Path, b: Path) -> bool:
    """Swap two paths in one step (Linux renameat2 RENAME_EXCHANGE); False if unsupported."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    result = renameat2(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE)
    return result == 0


def _replace(staging: Path, target: Path) -> None:
    """Put the finished ``staging`` folder at ``target``, removing a previous report."""
    if not target.exists():
        os.rename(staging, target)
        return
    # once the new report is in place, failing to delete the old one is not a failure
    if _exchange(staging, target):
        shutil.rmtree(staging, ignore_errors=True)  # now the previous report
        return
    previous = Path(
        tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".previous", dir=target.parent)
    )
    os.rmdir(previous)
    os.rename(target, previous)
    os.rename(staging, target)
    shutil.rmtree(previous, ignore_errors=True)


# ---- the content -------------------------------------------------------------------------


def _say(progress: Progress, message: str) -> None:
    if progress:
        progress(message)


def _registry_system(name: str) -> System:
    from labs.catalog import registry

    return registry().get(name)


def _jsonable(value: Any) -> Any:
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.generic):
        return _jsonable(value.item())
    return value


def _environment(wall_time: float) -> dict[str, Any]:
    """The run's software and machine. dynlab's version is ``labs.__version__``, the one
    that ``--version`` prints and pyproject.toml's dynamic version reads: the code that
    ran, installed or a checkout (importlib.metadata has none for a checkout, and would
    name an older install's version when a checkout is imported over it)."""
    import labs

    return {
        "dynlab": labs.__version__,
        "mujoco": mujoco.__version__,
        "python": platform.python_version(),
        "machine": f"{platform.system()} {platform.release()} {platform.machine()}, "
        f"{os.cpu_count()} CPUs",
        "wall_time": float(wall_time),
    }


def _build(
    validations: list[compare.ValidationResult],
    parts: list[Part],
    folder: Path,
    *,
    wall_time: float,
    progress: Progress,
    clock: float | None = None,
) -> float | None:
    """Write the system pages, then results.json and the index; returns the pages' wall
    time when ``clock`` (the perf_counter at which the pages began) is given."""
    documents = [v.to_json() for v in validations]
    passed = all(v.passed for v in validations)
    environment = _environment(wall_time)
    included = frozenset(v.run.system for v in validations)
    problems = []
    for validation, document, part in zip(validations, documents, parts, strict=True):
        _system(validation, document, part, folder / "systems", included)
        problems += part.problems
        _say(progress, f"report: {validation.run.system}")
    environment["problems"] = problems
    summary = [
        (
            "graded quantities passing",
            f"{sum(q.passed for v in validations for q in v.run.graded)}"
            f" of {sum(len(v.run.graded) for v in validations)}"
            f" ({sum(len(v.run.quantities) - len(v.run.graded) for v in validations)}"
            " informational)",
        ),
        ("systems passing", f"{sum(v.passed for v in validations)} of {len(validations)}"),
        ("run time", _RUN_TIME),
        ("dynlab", environment["dynlab"]),
        ("MuJoCo", environment["mujoco"]),
        ("Python", environment["python"]),
        ("machine", environment["machine"]),
    ]
    index = pages.index_page(
        documents,
        summary=summary,
        passed=passed,
        problems=problems,
        entries={d["system"]: _entry(d) for d in documents},
    )
    # the pages' time to here: what is left (two files written, a rename) takes ms
    pages_time = None if clock is None else time.perf_counter() - clock
    environment["pages_time"] = pages_time
    document = {"passed": passed, "systems": documents, "report": environment}
    (folder / "results.json").write_text(
        json.dumps(_jsonable(document), separators=(",", ":"), allow_nan=False) + "\n",
        encoding="utf-8",
    )
    index = index.replace(pages.esc(_RUN_TIME), pages.esc(_run_time(wall_time, pages_time)), 1)
    (folder / "index.html").write_text(index, encoding="utf-8")
    return pages_time


#: the index's run time until it is known (the pages' time includes the index's making)
_RUN_TIME = "@@dynlab: the run time@@"


def _run_time(wall_time: float, pages_time: float | None) -> str:
    """The index's run time: the whole command, as ``dynlab validate --report`` prints it."""
    if pages_time is None:
        return f"{wall_time:.3g} s (validation, with the figures, sweeps and views)"
    return (
        f"{wall_time + pages_time:.1f} s (validation with the figures, sweeps and views "
        f"{wall_time:.1f} s, pages {pages_time:.1f} s)"
    )


#: the shared files of the 3-D views (meshcat's viewer script, the page's own script and
#: style), relative to the report's folder
VIEW_ASSETS = "assets"
#: the shared copy of meshcat's viewer script, relative to the report's folder
VIEWER_SCRIPT = "assets/meshcat-viewer.min.js"


def _shared_viewer_script(folder: Path) -> str | None:
    """Write the views' shared files once into the report (meshcat's script, and the
    page's own script and style, 22 kB, which every view would otherwise inline); their
    folder's URL from a system's view page, or None if labs.view is unavailable.

    meshcat's script (0.85 MB, the report's largest file) is written packed
    (:mod:`labs.report.packed_script`: deflated, 0.29 MB with its inflater), under its
    own name, so every view's ``<script src>`` loads it as it is."""
    try:
        from labs.view.page import SHARED_ASSETS, viewer_script, write_shared_assets
    except ImportError:
        return None
    from labs.report.packed_script import packed_script

    assets = folder / VIEW_ASSETS
    write_shared_assets(assets)
    (assets / SHARED_ASSETS["viewer"]).write_text(packed_script(viewer_script()), "utf-8")
    return f"../../{VIEW_ASSETS}"  # from systems/<name>/view.html


# The parts are made in worker processes forked from this one: a fork inherits the
# validations (trajectories and compiled models, tens of MB) without pickling them.
_JOBS: tuple | None = None


def _part_job(i: int) -> tuple[int, Part]:
    staging, validations = _JOBS  # type: ignore[misc]
    run = validations[i].run
    return i, staging.part(_registry_system(run.system), run)


def _workers(count: int) -> int:
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        cores = os.cpu_count() or 1
    return max(1, min(cores, count))


def _parts(staging: Staging, validations: list[compare.ValidationResult]) -> list[Part]:
    """Every system's :class:`Part`, one process per core, the costliest first (so that
    no long one starts last); in this process when there is one core or one system, or
    when the platform cannot fork."""
    global _JOBS
    workers = _workers(len(validations))
    try:
        context = multiprocessing.get_context("fork")
    except ValueError:  # pragma: no cover - no fork on this platform
        workers = 1
    if workers == 1:
        return [staging.part(_registry_system(v.run.system), v.run) for v in validations]

    def cost(i: int) -> int:
        run = validations[i].run
        steps = sum(t.time.size for t in run.trajectories)
        return staging.cost(_registry_system(run.system), steps)

    order = sorted(range(len(validations)), key=lambda i: -cost(i))
    _JOBS = (staging, validations)
    found: dict[int, Part] = {}
    pool = context.Pool(workers)
    try:
        for i, part in pool.imap_unordered(_part_job, order):
            found[i] = part
        pool.close()
    finally:
        pool.terminate()
        pool.join()
        _JOBS = None
    return [found[i] for i in range(len(validations))]


def _entry(document: dict) -> pages.SystemEntry:
    """The index's facts of a system: title, family (its lab module), chapter."""
    system = _registry_system(document["system"])
    family = type(system).__module__.removeprefix("labs.").split(".")[0]
    return pages.SystemEntry(system.title, family, pages.chapter_of(system.section))


def _safe_name(name: str) -> str:
    if not name or not all(c.isalnum() or c in "_-" for c in name):
        raise ValueError(f"system name {name!r} is not a safe file name")
    return name


def _part(system: System, run: compare.RunResult, folder: Path, viewer_src: str | None) -> Part:
    """The parts of ``system``'s page that read ``run``'s trajectories: its invariants and
    their figures, its time history, its sweep and its 3-D view (files written to
    ``folder/<name>/``), and the compiled model's settings."""
    name = _safe_name(run.system)
    p = system.params(run.parameters)
    assets = folder / name
    assets.mkdir(exist_ok=True)
    figures: dict[str, list[pages.Figure]] = {}
    cpu: dict[str, float] = {}
    problems = []

    def figure(group: str, file: str, svg: str, caption: str) -> None:
        (assets / file).write_text(svg, encoding="utf-8")
        figures.setdefault(group, []).append(pages.Figure(file, caption))

    clock = time.process_time()

    def lap(part: str) -> None:
        nonlocal clock
        now = time.process_time()
        cpu[part] = cpu.get(part, 0.0) + now - clock
        clock = now

    invariant_rows, reasons = [], {}
    families: dict[str, list] = {}  # energy; angular momentum: every case and component
    cases = run.trajectories[:MAX_CASES]
    for k, trajectory in enumerate(cases):
        label = f" (case {k + 1})" if len(cases) > 1 else ""
        found = invariants(trajectory)
        for reason in found.not_conserved:
            reasons.setdefault(reason, []).append(k + 1)
        for invariant in found.conserved:
            families.setdefault(invariant.family, []).append(
                (invariant.name.split(" about ")[0] + label, invariant)
            )
            invariant_rows.append((invariant.name + label, invariant.why, invariant.max_drift, ""))
    lap("invariants")
    for j, lines in enumerate(families.values()):
        first = lines[0][1]
        figure(
            "invariants",
            f"invariant_{j + 1}.svg",
            plots.invariant_drift(lines),
            f"{first.family}: change relative to {first.scale_meaning}"
            + (
                f" ({first.scale:.4g} {first.unit})"
                if len(lines) == 1
                else " of each line (in its legend)"
            ),
        )
    not_conserved = [
        reason + (f" (cases {', '.join(map(str, where))})" if len(cases) > 1 else "")
        for reason, where in reasons.items()
    ]

    history = _time_history(system, run, p)
    for j, (label, curve) in enumerate(sorted((history or {}).items())):
        figure(
            "history",
            f"history_{j + 1}.svg",
            plots.time_history(label, curve),
            f"{label}: simulated and predicted against time, and their difference",
        )
    lap("figures")

    sweep_table, sweep_note = None, ""
    if report_sweep(system) is not None:
        sweep_table, sweep_note, svg = _sweep(system, run)
        if svg:
            figure("sweep", "sweep.svg", svg, sweep_note)
        else:
            problems.append(f"{name}: {sweep_note}")
    lap("sweep")

    view_file, view_note = _view(system, run, assets, viewer_src)
    if view_file is None:
        problems.append(f"{name}: {view_note}")
    lap("view")

    model = run.trajectories[0].model if run.trajectories else None
    return Part(
        figures=figures,
        invariant_rows=invariant_rows,
        not_conserved=not_conserved,
        sweep_table=sweep_table,
        sweep_note=sweep_note,
        view_file=view_file,
        view_note=view_note,
        model_settings=[*_model_settings(model, len(run.trajectories)), _accuracy_row(run, system)]
        if model
        else [],
        contact_rows=_contact_rows(model) if model else [],
        joint_rows=_joint_rows(model) if model else [],
        problems=problems,
        cpu=cpu,
    )


def _system(
    validation: compare.ValidationResult,
    document: dict,
    part: Part,
    folder: Path,
    included: frozenset[str] = frozenset(),
) -> None:
    """Write the system's page and its convergence figure (the rest of its figures and
    its view are ``part``'s, written already).

    ``included``: the systems the report has pages for (a "see also" links only those)."""
    run = validation.run
    name = _safe_name(run.system)
    system = _registry_system(name)
    assets = folder / name
    assets.mkdir(exist_ok=True)
    conv = validation.convergence
    (assets / "convergence.svg").write_text(
        plots.convergence(
            conv.parameter_values if conv.parameter else conv.timesteps,
            conv.errors,
            observed_order=conv.observed_order,
            expected_order=conv.expected_order,
            quantity=conv.quantity,
            error_label=_error_label(system, conv.quantity),
            axis_label=_parameter_label(system, conv.parameter)
            if conv.parameter
            else "timestep h (s)",
        ),
        encoding="utf-8",
    )
    figures = {
        "convergence": [
            pages.Figure(
                "convergence.svg",
                f"error of {conv.quantity} against the "
                f"{conv.parameter or 'timestep'} (log-log), the fitted line and the expected "
                "slope",
            )
        ],
        **part.figures,
    }
    page = pages.SystemPage(
        name=name,
        title=system.title,
        section=system.section,
        notes=system.notes,
        related=[
            (other, _registry_system(other).title, other in included) for other in system.related
        ],
        passed=validation.passed,
        run=document,
        parameters=[{**q.to_json(), "value": run.parameters[q.name]} for q in system.parameters()],
        model_settings=part.model_settings,
        contact_rows=part.contact_rows,
        joint_rows=part.joint_rows,
        invariants=part.invariant_rows,
        not_conserved=part.not_conserved,
        figures=figures,
        sweep_table=part.sweep_table,
        sweep_note=part.sweep_note,
        view_file=part.view_file,
        view_note=part.view_note,
        wall_time=run.wall_time,
    )
    (folder / f"{name}.html").write_text(pages.system_page(page), encoding="utf-8")


def _parameter_label(system: System, name: str) -> str:
    unit = next((q.unit for q in system.parameters() if q.name == name), "")
    return axis_label(name, unit)


def _error_label(system: System, quantity: str) -> str:
    """The convergence plot's y axis: relative or absolute error, with the unit."""
    q = next((q for q in system.quantities if q.name == quantity), None)
    if q is None:
        return "|error|"
    if q.error_kind.startswith("rel"):
        return "relative |error| (dimensionless)"
    return axis_label("absolute |error|", q.unit)


def _time_history(system: System, run: compare.RunResult, p: Any) -> dict | None:
    """The system's own time history, else its closed-form qpos against the simulated one
    for every hinge and slide joint (first case), else None."""
    if not run.trajectories:
        return None
    history = system.time_history(run.trajectories, p)
    if history is not None:
        return history
    trajectory = run.trajectories[0]
    predicted = system.analytic_qpos(p, trajectory.time)
    if predicted is None:
        return None
    predicted = np.asarray(predicted, dtype=float)
    model = trajectory.model
    curves = {}
    units = {int(mujoco.mjtJoint.mjJNT_HINGE): "rad", int(mujoco.mjtJoint.mjJNT_SLIDE): "m"}
    for j in range(model.njnt):
        unit = units.get(int(model.jnt_type[j]))
        if unit is None:
            continue
        adr = model.jnt_qposadr[j]
        curves[f"joint {_name(model, mujoco.mjtObj.mjOBJ_JOINT, j)}"] = {
            "time": trajectory.time,
            "simulated": trajectory.qpos[:, adr],
            "predicted": predicted[:, adr],
            "unit": unit,
        }
    return curves or None


def _sweep(
    system: System, run: compare.RunResult
) -> tuple[tuple[list[str], list[list[Any]]] | None, str, str | None]:
    """The report's sweep (:func:`labs.report.sweeps.report_sweep`): (table, caption, svg).

    Each point is its own run (:func:`labs.engine.compare.run_many` of one point): a
    batch runs every point as long as its longest (forced_vibration's low frequencies
    run 7.6 times as long as its high ones; one by one its sweep took 5.5 s of CPU where
    the batch took 7.4 s), and the results are the same numbers, point by point. The
    point at the validated value is the validated ``run`` itself when that run is what
    ``run_many`` would make of it (the lab's own step and duration): 9 of the 30 sweeps'
    grids hold their default, and running it again gave the same numbers."""
    sweep = report_sweep(system)
    assert sweep is not None
    parameter, values = sweep.parameter, list(sweep.values)
    start, stop = values[0], values[-1]
    unit = next(q.unit for q in system.parameters() if q.name == parameter)
    reused = sweep.accuracy is None and _reusable(system, run)
    try:
        results = [
            run
            if reused and v == run.parameters[parameter]
            else compare.run_many(
                system, [{**run.parameters, parameter: v}], accuracy=sweep.accuracy
            )[0]
            for v in values
        ]
    except (InputError, SimulationFailed, MeasurementFailed) as error:
        return None, f"the sweep of {parameter} from {start:g} to {stop:g} failed: {error}", None
    quantities = []
    for i, q in enumerate(system.quantities):
        rows = [r.quantities[i] for r in results]
        quantities.append(
            {
                "name": q.name,
                "unit": q.unit,
                "simulated": [r.simulated for r in rows],
                "predicted": [r.predicted for r in rows],
                "error": [r.error for r in rows],
                "tolerance": [r.tolerance for r in rows],
            }
        )
    headers = [f"{parameter} ({unit_text(unit)})" if unit_text(unit) else parameter]
    for q in system.quantities:
        headers += [
            f"{q.name} predicted",
            f"{q.name} simulated",
            f"{q.name} error",
            f"{q.name} tolerance",
            f"{q.name} result",
        ]
    table = []
    for v, r in zip(values, results, strict=True):
        row: list[Any] = [v]
        for q in r.quantities:
            # as in the comparison: values with the digits their tolerance resolves, error
            # and tolerance two significant digits; a (html, class) cell is shown as it is
            shown = pages.resolution(q.to_json())
            row += [
                (pages.esc(pages.fitted(q.predicted, shown)), "num"),
                (pages.esc(pages.fitted(q.simulated, shown)), "num"),
                (pages.esc(pages.brief(q.error)), "num"),
                (pages.esc(pages.brief(q.tolerance)), "num"),
                (pages.quantity_verdict(q.to_json()), ""),
            ]
        table.append(row)
    failed = sum(not r.passed for r in results)
    caption = (
        f"{parameter} from {start:g} to {stop:g} {unit_text(unit)}".rstrip()
        + f", {sweep.description()}, each its own run (the other parameters as validated"
        + (f"; {sweep.step_description()}" if sweep.accuracy is not None else "")
        + "): "
        f"{len(values) - failed} of {len(values)} within every tolerance"
    )
    svg = plots.sweep(parameter, unit, values, quantities)
    return (headers, table), caption, svg


def _reusable(system: System, run: compare.RunResult) -> bool:
    """Whether ``run`` is the run :func:`labs.engine.compare.run_many` makes of its
    parameters: the lab's own integrator, step and duration (a ``validate --accuracy``
    run is at another step)."""
    p = system.params(run.parameters)
    return (
        run.integrator == system.integrator
        and run.timestep == system.timestep(p)
        and run.duration
        == max(1, math.ceil(system.duration(p) / run.timestep - 1e-9)) * run.timestep
    )


#: keyframes of a report's 3-D view, at most (the standalone ``view --html`` page keeps
#: labs.view's own budget, 1500). The animation is nearly all of a view's bytes (about
#: 28 bytes a moving body a keyframe, 4/3 of that in base64): with 1500 the 38 views came
#: to 6.3 MB, with 200 to 2.3 MB. The recorder keeps true speed at any budget (a longer
#: stride, a lower keyframe rate; three.js interpolates between keyframes), but a fast
#: spin seen at 120 keyframes turns further between two of them than labs.view's
#: 0.35 rad: a spinning top's spin may look slower than it is (the standalone page and
#: ``dynlab view`` show it at full rate).
REPORT_KEYFRAMES = 120


#: points of the plot in a report view's side panel, at most (labs.view's own budget is
#: 600): the panel is 340 px wide, so 300 points are about one a pixel, and the view's
#: JSON (plot and framing, 4 to 27 kB a view before deflating) about halves
REPORT_PLOT_POINTS = 300


#: samples of a run that a report view's recorder examines to choose its stride and
#: framing, at most (labs.view's own budget is 20000): with at most 120 keyframes a
#: keyframe spans 17 examined samples or more, and the camera's framing misses at most
#: the motion over 1/2000 of the run. The examination (MuJoCo's kinematics at every
#: examined sample) was the largest part of the views' 7 CPU seconds.
REPORT_EXAMINED = 2000


@contextmanager
def _keyframe_budget(frames: int) -> Iterator[None]:
    """labs.view.recording's MAX_FRAMES and MAX_EXAMINED (and presentation's
    MAX_PLOT_POINTS) lowered to the report's budgets for the block, and set back after."""
    from labs.view import presentation, recording

    saved = recording.MAX_FRAMES, recording.MAX_EXAMINED, presentation.MAX_PLOT_POINTS
    recording.MAX_FRAMES = min(saved[0], frames)
    recording.MAX_EXAMINED = min(saved[1], REPORT_EXAMINED)
    presentation.MAX_PLOT_POINTS = min(saved[2], REPORT_PLOT_POINTS)
    try:
        yield
    finally:
        recording.MAX_FRAMES, recording.MAX_EXAMINED, presentation.MAX_PLOT_POINTS = saved


def _view(
    system: System, run: compare.RunResult, assets: Path, viewer_src: str | None
) -> tuple[str | None, str]:
    """The meshcat page of the run, if the viewer package is present: its scene inline
    (deflated), the viewer's scripts and style from the report's shared copies in the
    folder at ``viewer_src``."""
    try:
        from labs.view import record
        from labs.view.page import shared_assets_page
    except ImportError as error:
        return None, f"The 3-D view is unavailable: labs.view does not import ({error})."
    if viewer_src is None:
        return None, "The 3-D view is unavailable: meshcat's viewer script is missing."
    try:
        with _keyframe_budget(REPORT_KEYFRAMES):
            recorder, recording = record(system, run)
        page = shared_assets_page(
            recording.caption, recording.system_path, recorder.messages(), assets=viewer_src
        )
    except Exception as error:  # a viewer bug: shown on the page, the index and the JSON
        return None, f"The 3-D view could not be made: {type(error).__name__}: {error}"
    (assets / "view.html").write_text(page, encoding="utf-8")
    return "view.html", (
        "The run in 3-D (meshcat, offline: drag to turn, scroll to zoom, the Animations "
        "panel plays it; the viewer script is the report's one shared copy)."
    )


# ---- model facts -------------------------------------------------------------------------


def _enum_name(enum: Any, value: int, prefix: str) -> str:
    return enum(int(value)).name.removeprefix(prefix)


def _flags(enum: Any, value: int, prefix: str) -> str:
    names = [
        name.removeprefix(prefix)
        for name, member in enum.__members__.items()
        if name.startswith(prefix) and int(member) and int(value) & int(member)
    ]
    return ", ".join(names) or "none"


def _vec(values: Any) -> str:
    return " ".join(f"{float(v):.6g}" for v in np.ravel(values))


def _accuracy_row(run: Any, system: System) -> tuple[str, str]:
    """The accuracy target the step was chosen for, and the steps it cost; as `dynlab show`
    says it, an estimate where the lab's own step meets no stated target (a fixed
    fraction of a period or of a contact time)."""
    target = "set by --timestep" if run.accuracy is None else f"{run.accuracy:.3g} relative"
    steps = f"{run.steps} step{'' if run.steps == 1 else 's'} per case"
    if (
        run.accuracy is not None
        and system.accuracy is None
        and run.timestep == system.timestep(system.params(run.parameters))
    ):
        return ("accuracy", f"{target}, estimated at the default step: {steps}")
    return ("accuracy target", f"{target}: {steps}")


def _model_settings(model: mujoco.MjModel, ncase: int) -> list[tuple[str, str]]:
    opt = model.opt
    return [
        ("integrator", _enum_name(mujoco.mjtIntegrator, opt.integrator, "mjINT_")),
        ("timestep", f"{opt.timestep:.6g} s"),
        ("gravity", f"{_vec(opt.gravity)} m/s²"),
        ("friction cone", _enum_name(mujoco.mjtCone, opt.cone, "mjCONE_")),
        ("impratio", f"{opt.impratio:.6g}"),
        (
            "constraint solver",
            f"{_enum_name(mujoco.mjtSolver, opt.solver, 'mjSOL_')}, "
            f"{opt.iterations} iterations, tolerance {opt.tolerance:.3g}",
        ),
        ("noslip iterations", str(opt.noslip_iterations)),
        ("disabled", _flags(mujoco.mjtDisableBit, opt.disableflags, "mjDSBL_")),
        ("enabled", _flags(mujoco.mjtEnableBit, opt.enableflags, "mjENBL_")),
        ("density, viscosity", f"{opt.density:.6g} kg/m³, {opt.viscosity:.6g} Pa s"),
        (
            "sizes",
            f"nq {model.nq}, nv {model.nv}, bodies {model.nbody}, geoms {model.ngeom}, "
            f"actuators {model.nu}, equality constraints {model.neq}, sensors "
            f"{model.nsensor}",
        ),
        ("cases in the run", str(ncase)),
    ]


def _name(model: mujoco.MjModel, kind: mujoco.mjtObj, index: int) -> str:
    return mujoco.mj_id2name(model, kind, index) or f"#{index}"


def _contact_rows(model: mujoco.MjModel) -> list[list[str]]:
    """The geoms that can collide with some geom of another body, or sit in a pair."""
    contype, conaffinity = model.geom_contype, model.geom_conaffinity
    touching = set()
    for i in range(model.ngeom):
        for j in range(i + 1, model.ngeom):
            if model.geom_bodyid[i] == model.geom_bodyid[j]:
                continue
            if (contype[i] & conaffinity[j]) or (contype[j] & conaffinity[i]):
                touching.update((i, j))
    for k in range(model.npair):
        touching.update((int(model.pair_geom1[k]), int(model.pair_geom2[k])))
    return [
        [
            _name(model, mujoco.mjtObj.mjOBJ_GEOM, g),
            _enum_name(mujoco.mjtGeom, model.geom_type[g], "mjGEOM_"),
            str(int(model.geom_condim[g])),
            _vec(model.geom_friction[g]),
            _vec(model.geom_solref[g]),
            _vec(model.geom_solimp[g]),
            f"{model.geom_margin[g]:.6g}",
            str(int(model.geom_priority[g])),
        ]
        for g in sorted(touching)
    ]


def _joint_rows(model: mujoco.MjModel) -> list[list[str]]:
    rows = []
    for j in range(model.njnt):
        dof = model.jnt_dofadr[j]
        limited = bool(model.jnt_limited[j])
        rows.append(
            [
                _name(model, mujoco.mjtObj.mjOBJ_JOINT, j),
                _enum_name(mujoco.mjtJoint, model.jnt_type[j], "mjJNT_"),
                f"{model.dof_damping[dof]:.6g}",
                f"{model.jnt_stiffness[j]:.6g}",
                f"{model.dof_armature[dof]:.6g}",
                f"{model.dof_frictionloss[dof]:.6g}",
                _vec(model.jnt_range[j]) if limited else "unlimited",
            ]
        )
    return rows
