"""A system's ``view_frame``: the 3-D view seen from a body, in real headless Chromium.

The gyrocompass sits on a station that turns with the Earth 27 m (scaled models: further)
from the Earth's axis; seen from the world it orbits out of the picture. Declared
``view_frame = "station"``, the page must draw every geom at its MuJoCo pose expressed in
the station's frame, x_F = R_F^T (x - p_F), X_F = R_F^T X, with (p_F, R_F) the station's
xpos and xmat at the same instant: computed here afresh by mj_kinematics on the recorded
qpos, independently of the viewer's code. The compass then stays at the origin, swings
about the local north (the station's +y) by the recorded azimuth, and fills the picture.
A system without a view frame is drawn in world coordinates, as before.

Tolerances: the page holds poses in float32 (relative rounding 6e-8, a few roundings deep);
in the station frame the compass's geoms are within 0.2 m of the origin, so 1e-6 m is a
large margin over 0.2 x 6e-8 x a few, and 1e-6 on rotation matrix entries likewise. Had
the page received world coordinates and subtracted the station there, float32 at 27 m
would leave 2e-6 m, and at the scaled models' stations more: the check would see it.
"""

from __future__ import annotations

import json
import math
import os

import mujoco
import numpy as np
import pytest

pytest.importorskip("playwright.sync_api")

from playwright.sync_api import sync_playwright
from test_view import (
    _READ_SCENE,
    ARGS,
    CHROMIUM,
    _check_canvas,
    _image,
    _world,
)

import labs.view as view
from labs.engine import compare
from labs.view import kinematics
from labs.view.server import wait_until

pytestmark = pytest.mark.skipif(not os.path.exists(CHROMIUM), reason="no /usr/bin/chromium")

TOL = 1e-6  # m, and for rotation matrix entries (module docstring)


@pytest.fixture(scope="module")
def browser():
    with sync_playwright() as pw:
        chromium = pw.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        yield chromium
        chromium.close()


def _seen_from(model, qpos, frame: str) -> tuple[np.ndarray, np.ndarray]:
    """Geom positions (ngeom, 3) and frames (ngeom, 3, 3) in body ``frame``'s frame, by
    mj_kinematics here: R_F^T (geom_xpos - p_F), R_F^T geom_xmat."""
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
    origin = np.array(data.body(frame).xpos)
    axes = np.array(data.body(frame).xmat).reshape(3, 3)
    xmat = np.array(data.geom_xmat).reshape(-1, 3, 3)
    return (data.geom_xpos - origin) @ axes, np.einsum("ji,gjk->gik", axes, xmat)


def _ancestors(paths) -> list[str]:
    out = set()
    for path in paths:
        parts = path.split("/")
        out |= {"/".join(parts[:i]) for i in range(2, len(parts) + 1)}
    return sorted(out)


def _open(browser, html: str, tmp_path, name: str):
    target = tmp_path / f"{name}.html"
    target.write_text(html)
    page = browser.new_page(viewport={"width": 640, "height": 480})
    page.goto(target.as_uri())
    page.wait_for_function("window.dynlab_loaded === true", timeout=20000)
    return page


def _seek_time(recording, j: int) -> float:
    """Keyframe j's time as the page computes it (float32 fps, float32 key times): seeking
    there shows keyframe j itself (see test_view.check_page)."""
    return float(np.float32(j * (1.0 / float(np.float32(recording.fps)))))


@pytest.mark.parametrize("name, prefix", [("gyrocompass", ""), ("gyrocompass_scaled", "n1_")])
def test_compass_seen_from_its_station(browser, registry, tmp_path, name, prefix):
    system = registry.get(name)
    assert system.view_frame == prefix + "station"
    result = compare.run(system)
    traj = result.trajectories[0]
    model = traj.model
    _, recording = view.record(system, result)
    page = _open(browser, view.static_html(system, result), tmp_path, name)
    errors = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    try:
        assert f"seen from the {prefix}station frame" in page.inner_text("#dynlab-caption")
        compass = [prefix + g for g in ("rotor", "spin_axis", "gimbal")]
        paths = {g: recording.geoms[g] for g in compass}
        frames = recording.sample_of_frame
        far = 0.0
        # eight instants over the run, the last keyframe included
        for j in np.linspace(0, len(frames) - 1, 8).round().astype(int):
            k = int(frames[j])
            out = page.evaluate(
                _READ_SCENE, {"t": _seek_time(recording, j), "paths": _ancestors(paths.values())}
            )
            seen_xpos, seen_xmat = _seen_from(model, traj.qpos[k], prefix + "station")
            for geom, path in paths.items():
                g = model.geom(geom).id
                pose = _world(out, path)
                np.testing.assert_allclose(
                    pose[:3, 3], seen_xpos[g], atol=TOL, err_msg=f"{name}: {geom} at sample {k}"
                )
                np.testing.assert_allclose(
                    pose[:3, :3],
                    seen_xmat[g],
                    atol=TOL,
                    err_msg=f"{name}: {geom} frame at sample {k}",
                )
                far = max(far, float(np.linalg.norm(pose[:3, 3])))
            # the spin axis swings about the local north (+y, about up +z) by the azimuth
            # phi and tilts (pendulous compass) by theta: its centre in the station frame
            # is 0.075 m (cos theta (-sin phi, cos phi), sin theta)
            axis = _world(out, paths[prefix + "spin_axis"])[:3, 3]
            azimuth = float(traj.sensor(prefix + "azimuth")[k])
            assert math.atan2(-axis[0], axis[1]) == pytest.approx(azimuth, abs=1e-5)
            has_tilt = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, prefix + "tilt") >= 0
            tilt = float(traj.sensor(prefix + "tilt")[k]) if has_tilt else 0.0
            assert math.asin(axis[2] / np.linalg.norm(axis)) == pytest.approx(tilt, abs=1e-5)
        # the compass stays at the station's origin over the whole run (in the world it
        # is tens of metres from the origin and goes round the Earth's axis)
        assert far < 0.2
        assert np.linalg.norm(_world_xpos(model, traj.qpos[-1], prefix + "rotor")) > 10.0
        _check_canvas(page, name)
        # the compass itself is big in the picture: hiding its bodies (gimbal, case,
        # rotor) changes at least 2 % of the pixels (seen from the world: none)
        shown = _image(page)
        for body in ("gimbal", "case", "rotor"):
            if prefix + body in recording.bodies:
                tree = json.dumps(recording.bodies[prefix + body].split("/")[1:])
                page.evaluate(f"() => {{ viewer.scene_tree.find({tree}).object.visible = false; }}")
        hidden = _image(page)
        changed = float(np.mean(np.any(np.abs(shown - hidden) > 8, axis=-1)))
        assert changed > 0.02, f"{name}: the compass covers {changed:.4f} of the canvas"
        assert not errors, errors
    finally:
        page.close()


def _world_xpos(model, qpos, geom: str) -> np.ndarray:
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
    return np.array(data.geom(geom).xpos)


def test_system_without_view_frame_is_drawn_in_the_world(browser, registry, tmp_path):
    system = registry.get("simple_pendulum")
    assert system.view_frame is None
    result = compare.run(system)
    traj = result.trajectories[0]
    _, recording = view.record(system, result)
    page = _open(browser, view.static_html(system, result), tmp_path, system.name)
    try:
        assert "seen from" not in page.inner_text("#dynlab-caption")
        j = len(recording.sample_of_frame) // 3
        k = int(recording.sample_of_frame[j])
        out = page.evaluate(
            _READ_SCENE,
            {"t": _seek_time(recording, j), "paths": _ancestors(recording.geoms.values())},
        )
        data = mujoco.MjData(traj.model)
        data.qpos[:] = traj.qpos[k]
        mujoco.mj_kinematics(traj.model, data)
        for geom, path in recording.geoms.items():
            np.testing.assert_allclose(
                _world(out, path)[:3, 3], data.geom(geom).xpos, atol=3e-6, err_msg=geom
            )  # 1e-6 of ~2 m + 1e-6
    finally:
        page.close()


def test_live_mode_is_seen_from_the_station(browser, registry):
    system = registry.get("gyrocompass")
    result = compare.run(system)
    server = view.serve(system, result, open_browser=False, block=False, announce=False, live=True)
    page = browser.new_page(viewport={"width": 640, "height": 480})
    try:
        page.goto(server.url)
        page.wait_for_function("window.dynlab_connected === true", timeout=20000)
        assert "seen from the station frame" in page.inner_text("#dynlab-caption")
        assert wait_until(lambda: server.live.last_frame[0] > 0.5, 10.0)
        server.live.pause()
        t, qpos = server.live.last_frame
        clock = json.dumps(["meshcat", system.name, "clock"])
        page.wait_for_function(
            f"Math.abs(viewer.scene_tree.find({clock}).object.sim_time - {t!r}) < 1e-5",
            timeout=5000,
        )
        path = f"/meshcat/{system.name}/bodies/rotor/spin_axis"  # the recorded layout
        out = page.evaluate(_READ_SCENE, {"t": None, "paths": _ancestors([path])})
        model = server.live.model
        seen_xpos, seen_xmat = _seen_from(model, qpos, "station")
        g = model.geom("spin_axis").id
        np.testing.assert_allclose(_world(out, path)[:3, 3], seen_xpos[g], atol=TOL)
        np.testing.assert_allclose(_world(out, path)[:3, :3], seen_xmat[g], atol=TOL)
        assert server.live.error is None
    finally:
        page.close()
        server.close()


def test_frame_kinematics(registry):
    """Without a browser: which bodies move relative to the station, and a bad name."""
    system = registry.get("gyrocompass")
    model = compare.run(system).trajectories[0].model
    station = kinematics.frame_body(model, "station", system.name)
    moving = {model.geom(g).name for g in kinematics.moving_geoms(model, station)}
    # the Earth's axis, the station's ground and north mark turn with the station
    assert moving == {"gimbal", "rotor", "spin_axis"}
    assert {model.geom(g).name for g in kinematics.moving_geoms(model)} == {
        "earth_axis",
        "ground",
        "north",
        "gimbal",
        "rotor",
        "spin_axis",
    }
    assert kinematics.frame_body(model, None) == 0
    with pytest.raises(ValueError, match="gyrocompass: view_frame 'nowhere'"):
        kinematics.frame_body(model, "nowhere", system.name)


# ---- every overlay kind seen from a frame, on a model made for the purpose ----------------

_TURNTABLE = """
<mujoco model="turntable">
  <compiler angle="radian"/>
  <option timestep="0.002" integrator="RK4" gravity="0 0 -9.81"/>
  <worldbody>
    <geom name="base" type="cylinder" size="0.6 0.02" pos="0 0 -0.02" rgba="0.5 0.5 0.5 1"
          contype="0" conaffinity="0"/>
    <body name="table" pos="3 0 0">
      <joint name="table_spin" type="hinge" axis="0 0 1" pos="-3 0 0"/>
      <inertial pos="0 0 0" mass="1e6" diaginertia="1e6 1e6 1e6"/>
      <geom name="deck" type="box" size="0.3 0.3 0.01" rgba="0.7 0.7 0.7 1"
            contype="0" conaffinity="0"/>
      <body name="arm" pos="0 0 0.6">
        <joint name="swing" type="hinge" axis="1 0 0"/>
        <inertial pos="0 0 -0.4" mass="1" diaginertia="0.001 0.001 0.001"/>
        <geom name="rod" type="capsule" fromto="0 0 0 0 0 -0.4" size="0.01"
              rgba="0.2 0.2 0.8 1" contype="0" conaffinity="0"/>
        <geom name="bob" type="sphere" pos="0 0 -0.4" size="0.04" rgba="0.8 0.2 0.2 1"
              contype="0" conaffinity="0"/>
        <site name="pivot" pos="0 0 0"/>
        <site name="bob" pos="0 0 -0.4"/>
      </body>
    </body>
  </worldbody>
  <sensor>
    <framelinvel name="bob_velocity" objtype="site" objname="bob"/>
  </sensor>
</mujoco>
"""


def test_every_overlay_kind_seen_from_a_turning_table(browser, tmp_path):
    """A pendulum on a table that turns about an axis 3 m away (a small gyrocompass
    station): trail, every vector kind and a ghost, all checked by test_view.check_page,
    which expects them in the view frame from mj_kinematics / mj_forward of its own."""
    from dataclasses import dataclass
    from types import SimpleNamespace

    from test_view import check_page

    from labs.engine.overlays import Ghost, Trail, Vector
    from labs.engine.simulate import simulate, state_of
    from labs.engine.system import System

    @dataclass(frozen=True)
    class NoParams:
        pass

    spin, swing0 = 1.5, 0.6

    class Turntable(System):  # not registered: exists for this test only
        name, title, section = "turntable", "A pendulum on a turning table", "-"
        Params = NoParams
        view_frame = "table"
        overlays = (
            Trail("bob", name="bob_trail", role="bob"),
            Vector("omega", at="pivot", kind="angular_velocity", body="arm", scale=0.1),
            Vector("momentum", at="pivot", kind="angular_momentum", body="arm", scale=0.5),
            Vector("torque", at="pivot", kind="gravity_torque", body="arm", scale=0.05),
            Vector("velocity", at="bob", kind="sensor", sensor="bob_velocity", scale=0.05),
            Ghost("analytic_qpos"),
        )

        def analytic_qpos(self, p, t):
            """The table at its constant rate, the arm held at its release angle."""
            t = np.asarray(t)
            return np.stack([spin * t, np.full_like(t, swing0)], axis=1)

    model = mujoco.MjModel.from_xml_string(_TURNTABLE)
    data = mujoco.MjData(model)
    data.joint("table_spin").qvel = spin
    data.joint("swing").qpos = swing0
    mujoco.mj_forward(model, data)
    traj = simulate(model, state_of(model, data)[None], 1500)[0]
    result = SimpleNamespace(trajectories=[traj], parameters={})
    system = Turntable()
    _, recording = view.record(system, result)
    # the table turns the world's base under the view: it is animated; the deck is not
    assert set(recording.geoms) == {"base", "deck", "rod", "bob"}
    page = _open(browser, view.static_html(system, result), tmp_path, system.name)
    errors = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    try:
        check_page(page, system, result, recording)
        assert not errors, errors
    finally:
        page.close()
