"""An orientation the model writes as euler/axisangle/xyaxes/zaxis overrides a quat that
``edit()`` sets (MuJoCo's compiler applies MjSpec's ``alt`` in place of ``quat``): the
engine refuses such an edit, naming the model file, the element and the fix, instead of
compiling a model that silently ignores the parameter. Real MjSpec compiles of a scratch
model in a temporary directory."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from labs.engine import build
from labs.engine.errors import MeasurementFailed
from labs.engine.system import System

#: the incline's tilt the scratch lab asks (rad), against the model file's 0.5
ASKED = 0.2

MODEL = """<mujoco>
  <worldbody>
    <body name="incline" {orientation}>
      <geom name="slab" type="box" size="1 0.5 0.05" mass="1"/>
      <site name="mark" pos="0 0 0.05" {site}/>
    </body>
  </worldbody>
</mujoco>
"""


def _lab(path, edit):
    class Scratch(System):  # never registered: built directly
        name = "scratch_incline"
        model_file = str(path)

        def edit(self, spec, p):
            edit(spec)

    return Scratch()


def _tilt(spec):
    spec.body("incline").quat = [math.cos(ASKED / 2), 0.0, math.sin(ASKED / 2), 0.0]


def _model(tmp_path, orientation, site="", edit=_tilt):
    path = tmp_path / f"incline_{abs(hash((orientation, site)))}.xml"
    path.write_text(MODEL.format(orientation=orientation, site=site))
    return build.build_model(_lab(path, edit), None, timestep=0.01)


@pytest.mark.parametrize(
    "written",
    [
        'euler="0 0.5 0"',
        'axisangle="0 1 0 0.5"',
        'xyaxes="0.8776 0 -0.4794 0 1 0"',
        'zaxis="0.4794 0 0.8776"',
    ],
)
def test_an_edited_quat_the_model_overrides_is_refused(tmp_path, written):
    with pytest.raises(MeasurementFailed) as refused:
        _model(tmp_path, written)
    message = str(refused.value)
    kind = written.split("=")[0]
    assert "scratch_incline" in message and "body 'incline'" in message
    assert f"orients it by {kind}=" in message and "incline_" in message
    assert 'as quat="w x y z" in the model file' in message


def test_the_same_edit_on_a_quat_model_compiles_to_the_asked_tilt(tmp_path):
    model = _model(tmp_path, 'quat="0.9689 0 0.2474 0"')
    expected = [math.cos(ASKED / 2), 0.0, math.sin(ASKED / 2), 0.0]
    np.testing.assert_allclose(model.body_quat[1], expected, atol=1e-12)
    # what the check guards against: with euler the compiled tilt is the file's, not ASKED
    spec = mujoco.MjSpec.from_string(MODEL.format(orientation='euler="0 0.5 0"', site=""))
    _tilt(spec)
    compiled = spec.compile()
    assert abs(compiled.body_quat[1][2] - math.sin(ASKED / 2)) > 1e-3


def test_editing_the_alternative_itself_or_other_elements_is_allowed(tmp_path):
    def turn_euler(spec):
        spec.body("incline").alt.euler = [0.0, 20.0, 0.0]  # degrees: the compiler's default

    model = _model(tmp_path, 'euler="0 0.5 0"', edit=turn_euler)
    assert model.body_quat[1][2] == pytest.approx(math.sin(math.radians(10.0)), abs=1e-12)
    # a site with zaxis is left alone while the edit turns its body, written as a quat
    model = _model(tmp_path, 'quat="1 0 0 0"', site='zaxis="0 1 1"')
    assert model.body_quat[1][2] == pytest.approx(math.sin(ASKED / 2), abs=1e-12)


def test_an_unnamed_element_is_named_by_its_place(tmp_path):
    def tilt_slab(spec):
        spec.geoms[0].quat = [math.cos(ASKED / 2), 0.0, math.sin(ASKED / 2), 0.0]

    path = tmp_path / "unnamed.xml"
    path.write_text(
        '<mujoco><worldbody><body name="b"><geom type="box" size="1 1 1" '
        'euler="0 0.5 0"/></body></worldbody></mujoco>'
    )
    with pytest.raises(MeasurementFailed, match=r"quat of geoms\[0\].*by euler="):
        build.build_model(_lab(path, tilt_slab), None, timestep=0.01)


def test_no_lab_edits_a_quat_its_model_overrides(registry):
    """The labs whose models carry an alternative orientation build at their defaults."""
    checked = []
    for system in registry:
        if build._alternative_slots(system.model_file):
            p = system.params({})
            build.build_model(system, p)
            checked.append(system.name)
    assert checked, "no model carries euler/axisangle/xyaxes/zaxis: the check is untested"
