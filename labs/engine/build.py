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
from typing import Any

import mujoco
import numpy as np

import models
from labs.engine.errors import InputError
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


def edited_spec(
    system: System, p: Any, *, integrator: str | None = None, timestep: float | None = None
) -> mujoco.MjSpec:
    """The system's spec with parameters ``p``, integrator and timestep applied, to compile."""
    spec = load_spec(system.model_file)
    system.edit(spec, p)
    spec.option.integrator = _INTEGRATOR_ENUM[check_integrator(integrator or system.integrator)]
    spec.option.timestep = check_positive("timestep", timestep or system.timestep(p))
    return spec


def build_model(
    system: System, p: Any, *, integrator: str | None = None, timestep: float | None = None
) -> mujoco.MjModel:
    """Compile the system's model with parameters ``p``, integrator and timestep applied."""
    spec = edited_spec(system, p, integrator=integrator, timestep=timestep)
    try:
        return spec.compile()
    except Exception as error:
        raise InputError(f"model {system.model_file} does not compile: {error}") from None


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
