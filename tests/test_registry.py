"""The generic tier: the same checks over every registered system, now and later.

Compiles; runs without MuJoCo warnings; identical trajectories on rerun; every element the
code names exists in the model; parameter ranges enforced; every model declares radians
and every model folder has its README; validation at the defaults passes, with the
convergence study's observed order within 0.3 of the expected one.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import mujoco
import numpy as np
import pytest

import models
from labs.catalog import registry as load_registry
from labs.engine import compare
from labs.engine.build import build_model
from labs.engine.errors import InputError
from labs.engine.system import Registry, System

SYSTEMS = load_registry().names()


@pytest.fixture(params=SYSTEMS)
def system(request, registry) -> System:
    return registry.get(request.param)


def test_the_registry_refuses_duplicates(registry):
    fresh = Registry()
    first = next(iter(registry))
    fresh.add(first)
    with pytest.raises(ValueError, match="duplicate"):
        fresh.add(first)


def test_unknown_system_lists_the_valid_ones(registry):
    with pytest.raises(InputError, match="valid: .*simple_pendulum"):
        registry.get("no_such_system")


def test_declarations_are_complete(system):
    assert system.name and system.title and system.section and system.model_file
    names = [q.name for q in system.quantities]
    assert len(names) == len(set(names)), "duplicate quantity names"
    assert system.convergence.quantity in names
    assert system.parameters(), "a system without parameters"
    for p in system.parameters():
        assert p.unit and p.description, p.name
        assert p.min <= p.default <= p.max
    for q in system.quantities:
        assert q.reason, f"{q.name}: a tolerance needs its reason"


def test_related_systems_are_registered_and_link_back(system, registry):
    # a "see also" names systems of the registry, never itself, and the link goes both ways
    for other in system.related:
        assert other != system.name
        assert system.name in registry.get(other).related, f"{other} does not link back"


ELEMENT_KINDS = (
    (mujoco.mjtObj.mjOBJ_BODY, "nbody"),
    (mujoco.mjtObj.mjOBJ_JOINT, "njnt"),
    (mujoco.mjtObj.mjOBJ_GEOM, "ngeom"),
    (mujoco.mjtObj.mjOBJ_SITE, "nsite"),
    (mujoco.mjtObj.mjOBJ_SENSOR, "nsensor"),
    (mujoco.mjtObj.mjOBJ_ACTUATOR, "nu"),
    (mujoco.mjtObj.mjOBJ_TENDON, "ntendon"),
    (mujoco.mjtObj.mjOBJ_EQUALITY, "neq"),
    (mujoco.mjtObj.mjOBJ_CAMERA, "ncam"),
    (mujoco.mjtObj.mjOBJ_LIGHT, "nlight"),
    (mujoco.mjtObj.mjOBJ_MATERIAL, "nmat"),
    (mujoco.mjtObj.mjOBJ_MESH, "nmesh"),
    (mujoco.mjtObj.mjOBJ_PAIR, "npair"),
    (mujoco.mjtObj.mjOBJ_KEY, "nkey"),
)


def test_compiles_and_names_every_element_the_code_uses(system):
    model = build_model(system, system.params())
    known = {
        mujoco.mj_id2name(model, kind, i)
        for kind, count in ELEMENT_KINDS
        for i in range(getattr(model, count))
    }
    missing = [n for n in system.named_elements if n not in known]
    assert not missing, f"{system.name}: elements not in the model: {missing}"


def test_model_file_declares_radians_and_its_folder_a_readme(system):
    path = models.path(system.model_file)
    compiler = ElementTree.parse(path).getroot().find("compiler")
    assert compiler is not None and compiler.get("angle") == "radian", path
    assert (Path(path).parent / "README.md").is_file(), f"no README.md beside {path}"


def test_parameter_ranges_are_enforced(system):
    for p in system.parameters():
        span = max(abs(p.max - p.min), 1.0)
        for bad in (p.min - 0.1 * span, p.max + 0.1 * span, math.nan, math.inf):
            with pytest.raises(InputError, match=p.name):
                system.params({p.name: bad})
    with pytest.raises(InputError, match="unknown parameter"):
        system.params({"no_such_parameter": 1.0})


def test_runs_without_warnings_and_reruns_identically(system, default_validations):
    # the default run as validate made it (tests/default_runs.py), and a fresh compare.run
    first = default_validations(system.name).run
    second = compare.run(system)
    assert len(first.trajectories) == len(second.trajectories)
    for a, b in zip(first.trajectories, second.trajectories, strict=True):
        assert np.all(np.isfinite(a.qpos)) and np.all(np.isfinite(a.sensordata))
        np.testing.assert_array_equal(a.qpos, b.qpos)
        np.testing.assert_array_equal(a.qvel, b.qvel)
        np.testing.assert_array_equal(a.sensordata, b.sensordata)
    assert [q.simulated for q in first.quantities] == [q.simulated for q in second.quantities]


def test_validates_at_the_defaults(system, default_validations):
    result = default_validations(system.name)
    failed = [
        (q.name, q.simulated, q.predicted, q.error, q.tolerance)
        for q in result.run.graded
        if not q.passed
    ]
    assert not failed, f"{system.name}: outside tolerance: {failed}"
    study = result.convergence
    assert study.passed, (
        f"{system.name}: observed order {study.observed_order:.2f} vs "
        f"{study.expected_order} (errors {study.errors})"
    )
