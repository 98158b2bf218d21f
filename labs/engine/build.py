"""From a system and its parameters to a compiled model and initial states.

Parameters are applied to a :class:`mujoco.MjSpec` parsed from the system's model file
and then compiled, so that mass and inertia are always recomputed by MuJoCo's compiler,
never written into a compiled model. The parsed spec is cached per file and copied per
build (a copy and compile costs about 0.2 ms for a small model; parsing twice that).

Initial states are written through MuJoCo's own named accessors
(``data.joint('pivot').qpos``) in the system's :meth:`~labs.engine.system.System.initial_states`.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

import models
from labs.engine.errors import InputError, MeasurementFailed
from labs.engine.simulate import state_of
from labs.engine.system import INTEGRATORS, System

_INTEGRATOR_ENUM = {
    "Euler": mujoco.mjtIntegrator.mjINT_EULER,
    "RK4": mujoco.mjtIntegrator.mjINT_RK4,
    "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
    "discrete": mujoco.mjtIntegrator.mjINT_DISCRETE,
}
assert set(_INTEGRATOR_ENUM) == set(INTEGRATORS)


@lru_cache(maxsize=64)
def _parsed_spec(model_file: str) -> mujoco.MjSpec:
    path = models.path(model_file)
    if not path.is_file():
        raise InputError(f"model file {path} does not exist")
    try:
        return mujoco.MjSpec.from_file(str(path))
    except Exception as error:  # MuJoCo raises ValueError with the parser's message
        raise InputError(f"malformed model file {path}: {error}") from None


def load_spec(model_file: str) -> mujoco.MjSpec:
    """A fresh, editable spec of ``models/<model_file>``."""
    return _parsed_spec(model_file).copy()


def check_integrator(name: str) -> str:
    if name not in _INTEGRATOR_ENUM:
        raise InputError(f"unknown integrator {name!r}; valid: {', '.join(INTEGRATORS)}")
    return name


def check_positive(name: str, value: float, unit: str = "s") -> float:
    if not (value > 0 and np.isfinite(value)):
        raise InputError(f"{name} must be a positive number of {unit}, got {value!r}")
    return float(value)


#: the spec's element lists whose orientation is a ``quat`` or an alternative (MjSpec's
#: ``alt``: euler, axisangle, xyaxes, zaxis), and each one's name in the model file
_ORIENTED = (
    ("bodies", "body"),
    ("geoms", "geom"),
    ("sites", "site"),
    ("cameras", "camera"),
    ("frames", "frame"),
)
_ALT_NAMES = {
    mujoco.mjtOrientation.mjORIENTATION_AXISANGLE: "axisangle",
    mujoco.mjtOrientation.mjORIENTATION_XYAXES: "xyaxes",
    mujoco.mjtOrientation.mjORIENTATION_ZAXIS: "zaxis",
    mujoco.mjtOrientation.mjORIENTATION_EULER: "euler",
}


@lru_cache(maxsize=64)
def _alternative_slots(model_file: str) -> tuple[tuple[str, int], ...]:
    """(list, index) of every element of the parsed model oriented by an alternative to
    its quat: MuJoCo's compiler orients such an element by the alternative, so a quat
    set on it is ignored. Most models have none: their builds check nothing."""
    spec = _parsed_spec(model_file)
    return tuple(
        (kind, index)
        for kind, _ in _ORIENTED
        for index, element in enumerate(getattr(spec, kind))
        if element.alt.type in _ALT_NAMES
    )


def _apply_edit(system: System, spec: mujoco.MjSpec, p: Any) -> None:
    """``system.edit(spec, p)``, refusing a quat it sets that the compiler would ignore.

    An element whose model file writes its orientation as euler, axisangle, xyaxes or
    zaxis keeps it in MjSpec's ``alt``, and compiling applies ``alt`` in place of ``quat``:
    a quat that edit() writes there changes nothing, silently (a new lab's incline stayed
    at its model's 0.5 rad whatever was asked). Raised as :class:`MeasurementFailed`
    (exit 4, a fault in the lab), naming the model file, the element and the fix."""
    slots = _alternative_slots(system.model_file)
    before = [(kind, index, tuple(getattr(spec, kind)[index].quat)) for kind, index in slots]
    system.edit(spec, p)
    singular = dict(_ORIENTED)
    for kind, index, quat in before:
        element = getattr(spec, kind)[index]
        written = _ALT_NAMES.get(element.alt.type)
        if written is None or tuple(element.quat) == quat:
            continue
        name = f"{singular[kind]} {element.name!r}" if element.name else f"{kind}[{index}]"
        where = Path(system.model_file)
        where = where if where.is_absolute() else Path("models") / where
        raise MeasurementFailed(
            f"{system.name}: edit() sets the quat of {name}, but {where.as_posix()} "
            f"orients it by {written}=, which MuJoCo's compiler "
            f"applies in place of the quat (the edit is silently lost): write that "
            f'element\'s orientation as quat="w x y z" in the model file'
        )


def edited_spec(
    system: System, p: Any, *, integrator: str | None = None, timestep: float | None = None
) -> mujoco.MjSpec:
    """The system's spec with parameters ``p``, integrator and timestep applied, to compile
    (an edited quat the model's euler/axisangle/xyaxes/zaxis would override is refused:
    :func:`_apply_edit`)."""
    spec = load_spec(system.model_file)
    _apply_edit(system, spec, p)
    spec.option.integrator = _INTEGRATOR_ENUM[check_integrator(integrator or system.integrator)]
    spec.option.timestep = check_positive("timestep", timestep or system.timestep(p))
    return spec


def build_model(
    system: System, p: Any, *, integrator: str | None = None, timestep: float | None = None
) -> mujoco.MjModel:
    """Compile the system's model with parameters ``p``, integrator and timestep applied,
    its idle stages turned off (:func:`skip_idle_stages`)."""
    return compile_spec(system, edited_spec(system, p, integrator=integrator, timestep=timestep))


def compile_spec(system: System, spec: mujoco.MjSpec) -> mujoco.MjModel:
    """The system's edited ``spec`` compiled, its idle stages turned off
    (:func:`skip_idle_stages`): every model the engine simulates is compiled here."""
    try:
        model = spec.compile()
    except Exception as error:
        raise InputError(f"model {system.model_file} does not compile: {error}") from None
    return skip_idle_stages(model, passive_callback=_has_passive_force(system))


def _has_passive_force(system: System) -> bool:
    from labs.engine.forces import has_passive_force

    return has_passive_force(system)


_DISABLE = mujoco.mjtDisableBit


def _can_collide(model: mujoco.MjModel) -> bool:
    """Whether any two geoms may ever be tested for contact: an explicit pair, or two
    geoms whose contype and conaffinity share a bit (same-body pairs counted too: the
    test errs on the side of a contact)."""
    if model.opt.disableflags & _DISABLE.mjDSBL_CONTACT:
        return False
    if model.npair:
        return True
    contype, conaffinity = model.geom_contype, model.geom_conaffinity
    mutual = (contype[:, None] & conaffinity[None, :]) | (conaffinity[:, None] & contype[None, :])
    return bool(np.triu(mutual, 1).any())


def _constraint_free(model: mujoco.MjModel) -> bool:
    """Whether the model can never have a constraint row: no contact (:func:`_can_collide`),
    no equality, no joint or tendon limit, no friction loss, no flex."""
    return not (
        _can_collide(model)
        or model.neq
        or model.nflex
        or model.jnt_limited.any()
        or model.dof_frictionloss.any()
        or model.tendon_limited.any()
        or model.tendon_frictionloss.any()
    )


def _passive_free(model: mujoco.MjModel) -> bool:
    """Whether MuJoCo's passive stage adds nothing: no joint, tendon or actuator stiffness
    or damping (their polynomial terms included), no gravity compensation, no fluid
    (density and viscosity 0), no flex."""
    opt = model.opt
    terms = (
        model.jnt_stiffness,
        model.jnt_stiffnesspoly,
        model.dof_damping,
        model.dof_dampingpoly,
        model.tendon_stiffness,
        model.tendon_stiffnesspoly,
        model.tendon_damping,
        model.tendon_dampingpoly,
        model.actuator_damping,
        model.actuator_dampingpoly,
        model.body_gravcomp,
    )
    return not (any(term.any() for term in terms) or model.nflex or opt.density or opt.viscosity)


def skip_idle_stages(model: mujoco.MjModel, *, passive_callback: bool) -> mujoco.MjModel:
    """``model`` with the stages of MuJoCo's step that can only compute zeros turned off
    (``opt.disableflags``): contact detection and the constraint stage when no constraint
    row can ever exist (:func:`_constraint_free`: a pendulum, a top, a particle under a
    Python force), and springs and dampers when none exists (:func:`_passive_free`)
    and no ``mjcb_passive`` force is added (``passive_callback``: MuJoCo skips the callback
    with both off). Skipped, they leave every number as it was (no constraint row: qacc
    is qacc_smooth either way; tests/test_idle_stages.py compares runs sample for sample
    with the plainly compiled model, and ``dynlab validate --json`` gave the same 5 599
    numbers), and a step costs less: a double pendulum's RK4 step 8.0 -> 6.7 us, a
    sleeping top's 7.9 -> 6.6 us (interleaved 20 k-step turns, load 15), 0.3-0.4 us less
    again with springs and dampers off. With no rows, the constraint stage and the
    collision pass cost their fixed overhead, 1.2-1.6 us a step over the registry's 48
    constraint-free models (one a rung or a point: the flags are the compiled model's)."""
    flags = 0
    if _constraint_free(model):
        flags |= _DISABLE.mjDSBL_CONTACT | _DISABLE.mjDSBL_CONSTRAINT
    if not passive_callback and _passive_free(model):
        flags |= _DISABLE.mjDSBL_SPRING | _DISABLE.mjDSBL_DAMPER
    model.opt.disableflags |= flags
    return model


def initial_states(
    system: System, model: mujoco.MjModel, p: Any, data: mujoco.MjData | None = None
) -> np.ndarray:
    """(ncase, nstate) initial states: one per time the system's hook yields.

    ``data`` may be reused across models of the same sizes (models compiled from one spec
    with other parameters), as rollout itself does; it saves allocating MuJoCo's arena
    (about 0.4 ms a point) in a sweep.
    """
    data = mujoco.MjData(model) if data is None else data
    mujoco.mj_resetData(model, data)
    rows = []
    for _ in system.initial_states(data, p):
        mujoco.mj_forward(model, data)
        rows.append(state_of(model, data))
        mujoco.mj_resetData(model, data)
    return np.array(rows)
