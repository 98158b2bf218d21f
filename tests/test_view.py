"""The 3-D view in a real browser: Debian's headless Chromium driven by Playwright.

For one system of each family in the registry (a family is a lab module, labs/<stem>.py):
the page loads; the scene tree holds each drawn geom with the right three.js geometry
and size; with the animation paused and seeked to a keyframe time t, every moving geom's
pose in the page equals MuJoCo's geom_xpos / geom_xmat at t (computed here, afresh, by
mj_kinematics on the recorded qpos); the overlays exist (ghost poses against the closed
form); the canvas draws the scene. Both the offline HTML and the server, and the live mode.
Then the server's lifecycle: 1000 page loads, localhost-only binding and Host header, no
process or port left after Ctrl-C, SIGTERM or the death of the parent process.

Tolerance of pose comparisons: the page holds positions, quaternions and keyframes in
float32 (three.js Float32Array), relative rounding 2^-24 = 6e-8 per value, a few roundings
deep (keyframe, quaternion to matrix): 1e-6 relative to the scene's size (plus 1e-6 m)
is a 16x margin over 6e-8 x a few, and far below any visible error (a 1 m pendulum: 1 um).
"""

from __future__ import annotations

import base64
import http.client
import io
import json
import math
import os
import signal
import socket
import subprocess
import sys
import threading
import time

import mujoco
import numpy as np
import pytest

pytest.importorskip("playwright.sync_api")
from playwright.sync_api import sync_playwright

import labs.view as view
from labs.engine import compare
from labs.engine.overlays import Ghost, Trail, Vector
from labs.view.server import host_allowed, wait_until

CHROMIUM = "/usr/bin/chromium"
ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]
GEOMETRY = {
    0: "PlaneGeometry",
    2: "SphereGeometry",
    3: "CylinderGeometry",
    4: "SphereGeometry",
    5: "CylinderGeometry",
    6: "BoxGeometry",
    7: "BufferGeometry",
}

pytestmark = pytest.mark.skipif(not os.path.exists(CHROMIUM), reason="no /usr/bin/chromium")


# ---- fixtures ----------------------------------------------------------------------------


@pytest.fixture(scope="module")
def browser():
    with sync_playwright() as pw:
        chromium = pw.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        yield chromium
        chromium.close()


def families(registry) -> list:
    """The first system of each family, as families appear: a module directly under labs/ or a
    package (labs/pendulum/, labs/particles/, one module a system)."""
    first = {}
    for system in registry:
        first.setdefault(type(system).__module__.split(".")[1], system)
    return list(first.values())


@pytest.fixture(scope="module")
def runs(registry, default_validations):
    """Each family's first system's default run (made once a session: tests/default_runs.py)."""
    return {s.name: (s, default_validations(s.name).run) for s in families(registry)}


def _family_ids():
    from labs.catalog import registry as load

    return [s.name for s in families(load())]


# ---- what the page must show -------------------------------------------------------------

_READ_SCENE = """(args) => {
  const find = p => {
    let node = viewer.scene_tree;
    for (const name of p.split('/').filter(x => x.length)) {
      node = node.children[name];
      if (node === undefined) return null;
    }
    return node;
  };
  viewer.animator.pause();
  if (args.t !== null) viewer.animator.seek(args.t);
  const out = {};
  for (const path of args.paths) {
    const node = find(path);
    if (node === null) { out[path] = null; continue; }
    const o = node.object;
    const entry = {position: o.position.toArray(), quaternion: o.quaternion.toArray(),
                   scale: o.scale.toArray(), children: Object.keys(node.children)};
    const shape = node.children['<object>'];
    if (shape !== undefined) {
      const s = shape.object;
      entry.type = s.type;
      entry.matrix = s.matrix.elements.slice();
      if (s.geometry) {
        entry.geometry = s.geometry.type;
        entry.parameters = s.geometry.parameters || null;
        const a = s.geometry.attributes && s.geometry.attributes.position;
        entry.count = a ? a.count : null;
        entry.first = a ? [a.array[0], a.array[1], a.array[2]] : null;
      }
      if (s.material) {
        entry.opacity = s.material.opacity;
        entry.color = s.material.color ? s.material.color.toArray() : null;
      }
    }
    out[path] = entry;
  }
  out.duration = viewer.animator.duration;
  out.loops = viewer.animator.actions.map(a => [a.loop, a.repetitions]);
  out.time_scale = viewer.animator.mixer.timeScale;
  return out;
}"""


def _rotation(quaternion_xyzw) -> np.ndarray:
    x, y, z, w = quaternion_xyzw
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def _kinematics(model, qpos) -> mujoco.MjData:
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
    return data


def _ghost_paths(recording, ghost_path: str) -> dict[str, str]:
    """Where a ghost's copy of each geom is: <ghost>/<body>/<geom>, like bodies/<body>/<geom>."""
    bodies = f"{recording.system_path}/bodies"
    return {name: ghost_path + path[len(bodies) :] for name, path in recording.geoms.items()}


def _paths(recording, model) -> list[str]:
    paths = []
    for path in recording.geoms.values():
        paths += [path, f"{path}/shape", f"{path}/cap_top", f"{path}/cap_bottom"]
    for path in recording.overlays.values():
        paths += [path, f"{path}/line", f"{path}/shaft", f"{path}/head"]
        for ghost in _ghost_paths(recording, path).values():
            paths += [ghost, f"{ghost}/shape"]
    # every ancestor, to compose world poses from the page's local ones
    for path in list(paths):
        parts = path.split("/")
        paths += ["/".join(parts[:i]) for i in range(2, len(parts))]
    return sorted(set(paths))


def _world(out: dict, path: str) -> np.ndarray:
    """The 4x4 pose of ``path`` in /meshcat's frame (MuJoCo's world): the product of the
    page's local position, quaternion and scale of /meshcat and every node down to it."""
    parts = path.split("/")
    matrix = np.eye(4)
    for i in range(2, len(parts) + 1):
        node = out["/".join(parts[:i])]
        local = np.eye(4)
        local[:3, :3] = _rotation(node["quaternion"]) * np.array(node["scale"])
        local[:3, 3] = node["position"]
        matrix = matrix @ local
    return matrix


def view_frame_pose(system, data) -> tuple[np.ndarray, np.ndarray]:
    """(p_F, R_F): the world pose of the system's ``view_frame`` body in ``data`` (after
    mj_kinematics), or the world's own (0, I) for a system without one. The page draws a
    world point x at R_F^T (x - p_F) and a world frame X as R_F^T X."""
    if system.view_frame is None:
        return np.zeros(3), np.eye(3)
    body = data.body(system.view_frame)
    return np.array(body.xpos), np.array(body.xmat).reshape(3, 3)


def check_page(page, system, result, recording) -> None:
    """Every check of the issue on a loaded page (offline or served); poses are expected
    in the system's view frame (the world's where it declares none)."""
    traj = result.trajectories[0]
    model = traj.model
    frames = recording.sample_of_frame
    j = len(frames) // 3
    k = int(frames[j])
    # keyframe time j / fps is the simulated time of the sample shown: true speed
    assert j / recording.fps == pytest.approx(traj.time[k] - traj.time[0], abs=1e-9)
    # the page's own arithmetic for that time: fps arrives as float32, three.js scales the
    # frame numbers by 1 / fps and keeps key times in a Float32Array. Seeking to exactly
    # that time shows keyframe j itself (an unrepresentable time would interpolate, and
    # a spinning top turns w dt ~ 1e-5 rad in the rounding of 2 s to float32)
    t = float(np.float32(j * (1.0 / float(np.float32(recording.fps)))))
    assert t == pytest.approx(traj.time[k] - traj.time[0], rel=3e-7, abs=1e-9)
    out = page.evaluate(_READ_SCENE, {"t": t, "paths": _paths(recording, model)})
    data = _kinematics(model, traj.qpos[k])
    origin, axes = view_frame_pose(system, data)
    seen_xpos = (data.geom_xpos - origin) @ axes  # rows: R_F^T (x - p_F)
    size = float(np.max(np.abs(seen_xpos))) + float(np.max(model.geom_rbound)) + 1.0
    tol = 1e-6 * size + 1e-6

    if len(frames) > 1 and recording.animated:
        # looping (THREE.LoopRepeat = 2201, endlessly) at the run's default speed (true
        # speed, time scale 1, for runs of 4 s and more; slow motion for shorter ones)
        assert out["loops"] and all(loop == [2201, math.inf] for loop in out["loops"])
        assert out["time_scale"] == pytest.approx(recording.time_scale, rel=1e-12)
        run = traj.time[-1] - traj.time[0]
        if run >= 4.0:
            assert recording.time_scale == 1.0
        else:  # slowed so that a loop lasts 4 s of wall time, by at most 2.5x more
            assert 4.0 <= run / recording.time_scale < 10.0
        assert out["duration"] == pytest.approx(recording.duration, abs=1e-4)
        assert recording.duration == pytest.approx(
            traj.time[-1] - traj.time[0], abs=(frames[1] - frames[0]) * traj.timestep
        )
    for name, path in recording.geoms.items():
        geom = _geom_id(model, name)
        kind = int(model.geom_type[geom])
        size_ = model.geom_size[geom]
        shape = out[f"{path}/shape"]
        assert shape is not None, f"{system.name}: no shape at {path}/shape"
        assert shape["geometry"] == GEOMETRY[kind], (system.name, name)
        params = shape["parameters"]
        if kind == 6:
            assert [params["width"], params["height"], params["depth"]] == pytest.approx(
                list(2 * size_), rel=1e-6
            )
        elif kind in (3, 5):
            assert params["radiusTop"] == pytest.approx(size_[0], rel=1e-6)
            assert params["height"] == pytest.approx(2 * size_[1], rel=1e-6)
            # three.js's cylinder axis +Y is turned onto the geom's +Z
            local = np.array(shape["matrix"]).reshape(4, 4).T[:3, :3]
            np.testing.assert_allclose(local @ [0, 1, 0], [0, 0, 1], atol=1e-6)
        elif kind == 2:
            assert params["radius"] == pytest.approx(size_[0], rel=1e-6)
        elif kind == 4:
            local = np.array(shape["matrix"]).reshape(4, 4).T
            np.testing.assert_allclose(np.diag(local)[:3], size_, rtol=1e-6)
        if kind == 3:
            for cap, sign in (("cap_top", 1), ("cap_bottom", -1)):
                entry = out[f"{path}/{cap}"]
                assert entry["geometry"] == "SphereGeometry"
                offset = np.array(entry["matrix"]).reshape(4, 4).T[:3, 3]
                np.testing.assert_allclose(offset, [0, 0, sign * size_[1]], atol=1e-6)
        # the model's colour: the geom's material's rgba where it has one, else its own
        material = int(model.geom_matid[geom])
        rgba = model.mat_rgba[material] if material >= 0 else model.geom_rgba[geom]
        np.testing.assert_allclose(shape["color"], rgba[:3], atol=0.5 / 255 + 1e-6)
        assert shape["opacity"] == pytest.approx(rgba[3], abs=1e-6)
        # the pose: MuJoCo's own geom frame at t
        world = _world(out, path)
        np.testing.assert_allclose(
            world[:3, 3],
            seen_xpos[geom],
            atol=tol,
            err_msg=f"{system.name}: {name} position at t = {t}",
        )
        np.testing.assert_allclose(
            world[:3, :3],
            axes.T @ data.geom_xmat[geom].reshape(3, 3),
            atol=1e-6,
            err_msg=f"{system.name}: {name} orientation at t = {t}",
        )

    p = system.params(result.parameters)
    assert set(recording.overlays) == {
        o.name
        for o in system.overlays
        if not (isinstance(o, Ghost) and getattr(system, o.qpos)(p, traj.time[:1]) is None)
    }
    for overlay in system.overlays:
        path = recording.overlays.get(overlay.name)
        if path is None:
            continue
        assert out[path] is not None, f"{system.name}: overlay {overlay.name} missing"
        if isinstance(overlay, Trail):
            line = out[f"{path}/line"]
            assert line["type"] == "Line" and line["count"] >= 2
            first = _kinematics(model, traj.qpos[0])
            origin0, axes0 = view_frame_pose(system, first)
            start = axes0.T @ (first.site(overlay.site).xpos - origin0)
            np.testing.assert_allclose(line["first"], start, atol=tol)
        elif isinstance(overlay, Vector):
            assert out[f"{path}/shaft"]["geometry"] == "CylinderGeometry"
            assert out[f"{path}/head"]["geometry"] == "CylinderGeometry"
            full = _forward(model, traj, k)
            anchor, vector = _expected_vector(model, full, traj.sensordata[k], overlay)
            anchor, vector = axes.T @ (anchor - origin), axes.T @ vector
            np.testing.assert_allclose(out[path]["position"], anchor, atol=tol)
            # drawn to scale: the arrow's length is |v| times the declared scale, along v
            length = float(np.linalg.norm(vector)) * overlay.scale_at(p)
            assert out[path]["scale"][2] == pytest.approx(max(length, 1e-6), rel=1e-5, abs=1e-6), (
                overlay.name
            )
            if length > 1e-3:
                np.testing.assert_allclose(
                    _rotation(out[path]["quaternion"])[:, 2],
                    vector / np.linalg.norm(vector),
                    atol=1e-5,
                    err_msg=f"{system.name}: {overlay.name}",
                )
        elif isinstance(overlay, Ghost):
            qpos = getattr(system, overlay.qpos)(p, np.array([traj.time[k]]))
            ghost = _kinematics(model, qpos[0])
            copies = {n: g for n, g in _ghost_paths(recording, path).items() if out.get(g)}
            assert copies, f"{system.name}: ghost {overlay.name} has no bodies"
            for name, gpath in copies.items():
                geom = _geom_id(model, name)
                world = _world(out, gpath)
                # relative to the simulated frame at t, as everything else
                np.testing.assert_allclose(
                    world[:3, 3], axes.T @ (ghost.geom_xpos[geom] - origin), atol=tol
                )
                np.testing.assert_allclose(
                    world[:3, :3], axes.T @ ghost.geom_xmat[geom].reshape(3, 3), atol=1e-6
                )
                assert out[f"{gpath}/shape"]["opacity"] == pytest.approx(overlay.opacity, rel=1e-6)
    _check_canvas(page, system.name)
    assert system.title in page.inner_text("#dynlab-caption")
    if system.view_frame is not None:
        assert f"seen from the {system.view_frame} frame" in page.inner_text("#dynlab-caption")
    shown = f"{traj.time[0] + t:.3f}"
    assert wait_until(lambda: page.inner_text("#dynlab-time") == shown, 3.0), (
        page.inner_text("#dynlab-time"),
        shown,
    )


def _forward(model, traj, k: int) -> mujoco.MjData:
    data = mujoco.MjData(model)
    data.time, data.qpos[:], data.qvel[:] = traj.time[k], traj.qpos[k], traj.qvel[k]
    if model.na:
        data.act[:] = traj.act[k]
    mujoco.mj_forward(model, data)
    return data


def _expected_vector(model, data, sensordata, overlay) -> tuple[np.ndarray, np.ndarray]:
    """Anchor and vector of an overlay, computed here another way than the viewer does:
    angular velocity from cvel, momentum and gravity torque summed body by body."""
    try:
        anchor = data.site(overlay.at).xpos.copy()
    except KeyError:
        anchor = data.body(overlay.at).xpos.copy()
    if overlay.kind == "sensor":
        sensor = model.sensor(overlay.sensor)
        return anchor, sensordata[sensor.adr[0] : sensor.adr[0] + 3]
    root = model.body(overlay.body).id
    if overlay.kind == "angular_velocity":
        return anchor, data.cvel[root][:3].copy()  # cvel: [angular; linear], world axes
    subtree = [b for b in range(model.nbody) if b == root or _descends(model, b, root)]
    total = np.zeros(3)
    for b in subtree:
        mass, arm = model.body_mass[b], data.xipos[b] - anchor
        if overlay.kind == "gravity_torque":
            total += np.cross(arm, mass * model.opt.gravity)
            continue
        # [angular; linear] at the body's frame origin (XBODY; BODY would give the
        # centre of mass's), world axes
        velocity = np.zeros(6)
        mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_XBODY, b, velocity, 0)
        omega = velocity[:3]
        v_com = velocity[3:] + np.cross(omega, data.xipos[b] - data.xpos[b])
        rotation = data.ximat[b].reshape(3, 3)
        inertia = rotation @ np.diag(model.body_inertia[b]) @ rotation.T
        total += inertia @ omega + np.cross(arm, mass * v_com)
    return anchor, total


def _descends(model, body: int, root: int) -> bool:
    while body > 0:
        body = int(model.body_parentid[body])
        if body == root:
            return True
    return False


def _geom_id(model, name: str) -> int:
    try:
        return model.geom(name).id
    except KeyError:
        return int(name.removeprefix("geom"))


def _image(page) -> np.ndarray:
    from PIL import Image

    url = page.evaluate("() => viewer.capture_image()")
    return np.asarray(
        Image.open(io.BytesIO(base64.b64decode(url.split(",", 1)[1]))).convert("RGB"), dtype=int
    )


def _check_canvas(page, name: str) -> None:
    """The model's scene changes the picture: with /meshcat hidden only the background and
    grid remain; at least 0.5 % of the pixels must differ (a 640x480 pendulum: ~3 %)."""
    shown = _image(page)
    page.evaluate("() => { viewer.scene_tree.find(['meshcat']).object.visible = false; }")
    hidden = _image(page)
    page.evaluate("() => { viewer.scene_tree.find(['meshcat']).object.visible = true; }")
    changed = np.mean(np.any(np.abs(shown - hidden) > 8, axis=-1))
    assert changed > 0.005, f"{name}: the canvas shows nothing of the scene ({changed:.4f})"


# ---- the offline page and the served page, one system per family -------------------------


@pytest.mark.parametrize("name", _family_ids())
def test_offline_page(browser, runs, name, tmp_path):
    system, result = runs[name]
    html = view.static_html(system, result)
    assert len(html) < 2_000_000, f"{name}: offline page {len(html)} bytes"
    _, recording = view.record(system, result)
    target = tmp_path / f"{name}.html"
    target.write_text(html)
    page = browser.new_page(viewport={"width": 640, "height": 480})
    errors = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    try:
        # offline: the page must not fetch anything
        page.route(
            "**/*",
            lambda route: (
                route.continue_() if route.request.url.startswith("file:") else route.abort()
            ),
        )
        page.goto(target.as_uri())
        page.wait_for_function("window.dynlab_loaded === true", timeout=20000)
        check_page(page, system, result, recording)
        assert not errors, errors
    finally:
        page.close()


@pytest.mark.parametrize("name", _family_ids())
def test_served_page(browser, runs, name):
    system, result = runs[name]
    server = view.serve(system, result, open_browser=False, block=False, announce=False)
    page = browser.new_page(viewport={"width": 640, "height": 480})
    errors = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    try:
        page.goto(server.url)
        page.wait_for_function("window.dynlab_connected === true", timeout=20000)
        first = next(iter(server.recording.geoms.values())).split("/")[1:]
        animated = len(server.recording.sample_of_frame) > 1 and server.recording.animated
        page.wait_for_function(
            f"viewer.scene_tree.find({json.dumps(first)}).children"
            "['shape'] !== undefined && viewer.animator.actions.length"
            f" >= {1 if animated else 0}",
            timeout=20000,
        )
        # the first shape can land before the last pose (a view with nothing animated has
        # no last command to wait for): the same checks, retried until the scene is whole
        deadline = time.monotonic() + 20.0
        while True:
            try:
                check_page(page, system, result, server.recording)
                break
            except AssertionError:
                if time.monotonic() > deadline:
                    raise
                page.wait_for_timeout(250)
        assert not errors, errors
    finally:
        page.close()
        server.close()


def test_small_page_for_a_few_seconds_of_a_simple_system(runs):
    system, result = runs["simple_pendulum"]
    # 8.6 s of the pendulum: meshcat's viewer 0.85 MB, the scene about 0.15 MB
    assert len(view.static_html(system, result)) < 1_200_000


# ---- live --------------------------------------------------------------------------------


def test_live_mode_streams_the_simulation_in_real_time(browser, registry):
    system = registry.get("simple_pendulum")
    result = compare.run(system)
    start = time.monotonic()
    server = view.serve(system, result, open_browser=False, block=False, announce=False, live=True)
    page = browser.new_page(viewport={"width": 640, "height": 480})
    try:
        page.goto(server.url)
        page.wait_for_function("window.dynlab_connected === true", timeout=20000)
        assert wait_until(lambda: server.live.last_frame[0] > 1.0, 10.0)
        # real time: simulated time never runs ahead of the wall clock since the start
        # (by more than a frame)
        assert server.live.last_frame[0] <= time.monotonic() - start + 0.1
        server.live.pause()
        t, qpos = server.live.last_frame
        clock = ["meshcat", system.name, "clock"]
        page.wait_for_function(
            f"viewer.scene_tree.find({json.dumps(clock)}).object.sim_time"
            f" === {json.dumps(float(np.float32(t)))} || "
            f"Math.abs(viewer.scene_tree.find({json.dumps(clock)}).object"
            f".sim_time - {t!r}) < 1e-9",
            timeout=5000,
        )
        # framed, explained and plotted as the offline page: the recorded run's framing,
        # legend and plot; the plot's cursor at the live time (the page's next frame)
        page.wait_for_function("dynlab_view.fits > 0 && dynlab_view.view.live === true")
        legend = page.eval_on_selector_all(
            "#dynlab-legend li[data-overlay]", "els => els.map(e => e.getAttribute('data-overlay'))"
        )
        assert sorted(legend) == sorted(o.name for o in system.overlays)
        page.wait_for_function(
            f"Math.abs(dynlab_view.cursorTime - Math.min({t!r}, "
            "dynlab_view.view.plot.time[dynlab_view.view.plot.time.length - 1])) < 1e-6",
            timeout=5000,
        )
        assert page.locator("#dynlab-plot-svg path").count() >= 1
        bob_path = "/meshcat/simple_pendulum/bodies/pendulum/bob"
        ghost_path = "/meshcat/simple_pendulum/overlays/exact_ghost/pendulum/bob"
        wanted = set()
        for path in (bob_path, ghost_path):
            parts = path.split("/")
            wanted |= {"/".join(parts[:i]) for i in range(2, len(parts) + 1)}
        out = page.evaluate(_READ_SCENE, {"t": None, "paths": sorted(wanted)})
        bob = _world(out, bob_path)[:3, 3]
        # a fresh engine run to the same time gives the same state: the live thread steps
        # the engine's own model from the engine's initial state
        from labs.engine.build import build_model, initial_states
        from labs.engine.simulate import simulate

        p = system.params(result.parameters)
        model = build_model(system, p, timestep=result.timestep)
        steps = int(round(t / result.timestep))
        fresh = simulate(model, initial_states(system, model, p), steps)[0]
        assert fresh.time[-1] == pytest.approx(t, abs=1e-9)
        expected = _kinematics(model, fresh.qpos[steps]).geom("bob").xpos
        # float32 in the page: 1e-6 of the 1 m pendulum (see the module docstring)
        np.testing.assert_allclose(bob, expected, atol=2e-6)
        np.testing.assert_allclose(qpos, fresh.qpos[steps], atol=1e-12)
        # the exact theta(t) beside the simulation: RK4's phase error over a few periods is
        # about 1e-5 rad (the lab's own period tolerance), so 1e-4 m on a 1 m pendulum
        np.testing.assert_allclose(_world(out, ghost_path)[:3, 3], expected, atol=1e-4)
        server.live.resume()
        assert wait_until(lambda: server.live.last_frame[0] > t + 0.2, 5.0)
        assert server.live.error is None
    finally:
        page.close()
        server.close()
    assert not server.live._thread.is_alive()


# ---- server lifecycle --------------------------------------------------------------------


def _get(
    port: int, path: str = "/", host: str | None = None, headers: dict | None = None
) -> tuple[int, bytes]:
    connection = http.client.HTTPConnection("127.0.0.1", port, timeout=5)
    try:
        all_headers = dict(headers or {})
        if host is not None:
            all_headers["Host"] = host
        connection.request("GET", path, headers=all_headers)
        response = connection.getresponse()
        return response.status, response.read()
    finally:
        connection.close()


def _upgrade(port: int, host: str, origin: str | None = None) -> int:
    headers = {
        "Upgrade": "websocket",
        "Connection": "Upgrade",
        "Sec-WebSocket-Key": base64.b64encode(os.urandom(16)).decode(),
        "Sec-WebSocket-Version": "13",
    }
    if origin is not None:
        headers["Origin"] = origin
    return _get(port, "/ws", host=host, headers=headers)[0]


def _scene_loads(port: int, count: int, expected: int) -> list[int]:
    """Open the WebSocket ``count`` times, read the scene's ``expected`` messages each time
    (at most 5 s for each), close; the number of messages received each time."""
    import asyncio

    import tornado.websocket

    async def load() -> int:
        connection = await tornado.websocket.websocket_connect(f"ws://127.0.0.1:{port}/ws")
        received = 0
        while received < expected:
            try:
                message = await asyncio.wait_for(connection.read_message(), 5.0)
            except TimeoutError:
                break
            if message is None:
                break
            received += 1
        connection.close()
        return received

    async def loads() -> list[int]:
        return [await load() for _ in range(count)]

    # in a thread of its own: Playwright's sync API keeps an event loop in this one
    results: list[list[int]] = []
    worker = threading.Thread(target=lambda: results.append(asyncio.run(loads())))
    worker.start()
    worker.join(120)
    return results[0] if results else []


def _refused(port: int) -> bool:
    try:
        socket.create_connection(("127.0.0.1", port), timeout=1).close()
    except OSError:
        return True
    return False


def _listening_addresses(port: int) -> list[str]:
    """Local addresses in LISTEN state (st 0A) on ``port``, from /proc/net/tcp and tcp6."""
    found = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        if not os.path.exists(table):
            continue
        for line in open(table).read().splitlines()[1:]:
            fields = line.split()
            address, port_hex = fields[1].rsplit(":", 1)
            if int(port_hex, 16) == port and fields[3] == "0A":
                found.append(address)
    return found


def test_server_lifecycle_1000_page_loads_localhost_only(browser, runs):
    system, result = runs["simple_pendulum"]
    threads_before = {t.ident for t in threading.enumerate()}
    server = view.serve(system, result, open_browser=False, block=False, announce=False)
    port = server.port
    try:
        # bound to 127.0.0.1 only (IPv4 loopback, no wildcard, no IPv6)
        assert _listening_addresses(port) == ["0100007F"]
        # 20 full page loads in the browser: page, script, WebSocket, the whole scene
        page = browser.new_page(viewport={"width": 320, "height": 240})
        bob = json.dumps(["meshcat", system.name, "bodies", "pendulum", "bob", "shape"])
        for _ in range(20):
            page.goto(server.url)
            page.wait_for_function(
                f"window.dynlab_connected === true && viewer.scene_tree"
                f".find({bob}).children['<object>'] !== undefined",
                timeout=10000,
            )
        page.close()
        # 480 more loads of the scene over the WebSocket (meshcat's own server hung after
        # about 500 such connections), each reading every scene message, then closing
        expected = len(server.recorder.messages())
        assert _scene_loads(port, 480, expected) == [expected] * 480
        # and 500 as plain requests (the page; every tenth also the 0.85 MB script)
        for i in range(500):
            status, body = _get(port, "/")
            assert status == 200 and b"MeshCat.Viewer" in body
            if i % 10 == 0:
                status, script = _get(port, "/static/main.min.js")
                assert status == 200 and len(script) > 500_000
        # no hang, and every page's socket forgotten
        started = time.monotonic()
        assert _get(port, "/")[0] == 200
        assert time.monotonic() - started < 2.0  # a hung server would not answer at all
        assert wait_until(lambda: server.connections == 0, 5.0)
        # a page opened after all that still gets the scene
        page = browser.new_page(viewport={"width": 320, "height": 240})
        page.goto(server.url)
        page.wait_for_function(
            f"viewer.scene_tree.find({bob}).children['<object>'] !== undefined", timeout=10000
        )
        page.close()
        # DNS rebinding and cross-site requests are refused
        assert _get(port, "/", host="evil.example")[0] == 403
        assert _get(port, "/", host=f"evil.example:{port}")[0] == 403
        assert _get(port, "/static/main.min.js", host="127.0.0.1.evil.example")[0] == 403
        assert _upgrade(port, host=f"evil.example:{port}") == 403
        assert _upgrade(port, host=f"127.0.0.1:{port}", origin="http://evil.example") == 403
        assert _upgrade(port, host=f"localhost:{port}", origin=f"http://localhost:{port}") == 101
        assert _get(port, "/", host=f"localhost:{port}")[0] == 200
    finally:
        server.close()
    assert _refused(port)
    assert wait_until(lambda: {t.ident for t in threading.enumerate()} <= threads_before, 5.0)


def test_host_header_rule():
    assert (
        host_allowed("127.0.0.1:8000") and host_allowed("localhost") and host_allowed("LOCALHOST:1")
    )
    for foreign in (
        "evil.example",
        "127.0.0.1.evil.example:80",
        "[::1]:80",
        "0.0.0.0:80",
        "localhost.evil.example",
        "",
    ):
        assert not host_allowed(foreign), foreign


def _start_view_process(args: list[str]) -> tuple[subprocess.Popen, int, int]:
    """Start ``args`` (a process that runs, or starts, `dynlab view`); return the process,
    the server's pid and its port, read from the announced URL."""
    process = subprocess.Popen(
        args,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
    )
    deadline = time.monotonic() + 60
    pid, port = process.pid, None
    while time.monotonic() < deadline:
        line = process.stdout.readline()
        if not line:
            break
        if line.startswith("pid "):
            pid = int(line.split()[1])
        if "http://127.0.0.1:" in line:
            port = int(line.split("http://127.0.0.1:")[1].split("/")[0])
            break
    if port is None:
        process.kill()
        raise AssertionError(f"no URL announced: {process.stderr.read()}")
    return process, pid, port


def _gone(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as stat:
            return stat.read().split()[2] == "Z"  # a zombie holds no socket
    except FileNotFoundError:
        return True


VIEW = [
    sys.executable,
    "-m",
    "labs.cli",
    "view",
    "simple_pendulum",
    "--no-browser",
    "--set",
    "periods=1",
]


def test_ctrl_c_stops_the_command_and_frees_the_port():
    process, pid, port = _start_view_process(VIEW)
    try:
        assert _get(port, "/")[0] == 200
        process.send_signal(signal.SIGINT)
        assert process.wait(20) == 0
    finally:
        if process.poll() is None:
            process.kill()
    assert wait_until(lambda: _refused(port), 5.0)


def test_sigterm_stops_the_command():
    process, pid, port = _start_view_process(VIEW)
    try:
        process.send_signal(signal.SIGTERM)
        assert process.wait(20) == 0
    finally:
        if process.poll() is None:
            process.kill()
    assert wait_until(lambda: _refused(port), 5.0)


def test_no_orphan_server_when_the_parent_is_killed():
    # a parent process starts `dynlab view` and is then killed outright (SIGKILL): the
    # server must not outlive it
    parent = (
        "import subprocess, sys\n"
        f"child = subprocess.Popen({VIEW!r})\n"
        "print('pid', child.pid, flush=True)\n"
        "child.wait()\n"
    )
    process, pid, port = _start_view_process([sys.executable, "-c", parent])
    assert pid != process.pid
    try:
        assert _get(port, "/")[0] == 200
        process.kill()
        process.wait(10)
        assert wait_until(lambda: _gone(pid) and _refused(port), 15.0), (
            "the server outlived its parent"
        )
    finally:
        if not _gone(pid):
            os.kill(pid, signal.SIGKILL)


def test_overlay_declarations_are_checked():
    with pytest.raises(ValueError, match="needs sensor"):
        Vector("v", at="bob", kind="sensor", scale=1.0)
    with pytest.raises(ValueError, match="needs body"):
        Vector("v", at="bob", kind="angular_velocity", scale=1.0)
    with pytest.raises(ValueError, match="scale"):
        Vector("v", at="bob", kind="angular_velocity", body="b", scale=0.0)
    assert math.isclose(
        Vector("v", at="b", kind="gravity_torque", body="b", scale=lambda p: 2.0 * p).scale_at(0.5),
        1.0,
    )


# ---- every geom type and every vector kind, on a model made for the purpose --------------

_ALL_GEOMS = """
<mujoco model="all_geoms">
  <compiler angle="radian"/>
  <option timestep="0.002" integrator="RK4" gravity="0 0 -9.81"/>
  <asset>
    <mesh name="tetra" vertex="0 0 0  0.1 0 0  0 0.1 0  0 0 0.1"/>
    <material name="red" rgba="0.8 0.1 0.1 1"/>
    <material name="floor" rgba="0.7 0.7 0.7 1"/>
  </asset>
  <worldbody>
    <geom name="ground" type="plane" size="2 2 0.1" material="floor"/>
    <body name="thing" pos="0 0 1">
      <freejoint name="free"/>
      <inertial pos="0 0 0" mass="2" diaginertia="0.02 0.03 0.04"/>
      <geom name="ball" type="sphere" size="0.05" pos="0.2 0 0" material="red"
            contype="0" conaffinity="0"/>
      <geom name="pill" type="capsule" size="0.03 0.1" pos="0 0.2 0" euler="0.3 0.2 0.1"
            contype="0" conaffinity="0" rgba="0.1 0.8 0.1 1"/>
      <geom name="egg" type="ellipsoid" size="0.05 0.08 0.12" pos="0 0 0.2"
            euler="0.4 -0.3 0.2" contype="0" conaffinity="0"/>
      <geom name="can" type="cylinder" size="0.04 0.09" pos="-0.2 0 0" euler="0.5 0 0.3"
            contype="0" conaffinity="0"/>
      <geom name="brick" type="box" size="0.05 0.07 0.09" pos="0 -0.2 0" euler="0 0.4 0"
            contype="0" conaffinity="0"/>
      <geom name="tetra" type="mesh" mesh="tetra" pos="0 0 -0.2" contype="0" conaffinity="0"/>
      <geom type="sphere" size="0.02" pos="0.1 0.1 0.1" contype="0" conaffinity="0"/>
      <site name="tip" pos="0.25 0 0"/>
    </body>
  </worldbody>
  <sensor>
    <framelinvel name="velocity" objtype="body" objname="thing"/>
  </sensor>
</mujoco>
"""


def test_every_geom_type_and_vector_kind(browser, tmp_path):
    """A free body carrying a sphere, capsule, ellipsoid, cylinder, box, mesh and an
    unnamed geom over a plane, thrown and spinning; every kind of overlay."""
    from dataclasses import dataclass
    from types import SimpleNamespace

    from labs.engine.simulate import simulate, state_of
    from labs.engine.system import System

    @dataclass(frozen=True)
    class NoParams:
        pass

    v0, w0 = np.array([0.5, 0.2, 3.0]), np.array([2.0, -1.0, 4.0])

    class AllGeoms(System):  # not registered: exists for this test only
        name, title, section = "all_geoms", "Every geom type", "-"
        Params = NoParams
        overlays = (
            Trail("tip", name="tip_trail", role="red"),
            Vector("omega", at="thing", kind="angular_velocity", body="thing", scale=0.05),
            Vector("momentum", at="tip", kind="angular_momentum", body="thing", scale=0.5),
            Vector("torque", at="tip", kind="gravity_torque", body="thing", scale=0.02),
            Vector("velocity", at="thing", kind="sensor", sensor="velocity", scale=0.1),
            Ghost("ballistic"),
        )

        def analytic_qpos(self, p, t):
            """Free flight of the centre of mass, orientation held: x0 + v0 t + g t^2 / 2."""
            t = np.asarray(t)[:, None]
            position = np.array([0, 0, 1.0]) + v0 * t + 0.5 * np.array([0, 0, -9.81]) * t**2
            return np.hstack([position, np.tile([1.0, 0, 0, 0], (len(t), 1))])

    model = mujoco.MjModel.from_xml_string(_ALL_GEOMS)
    data = mujoco.MjData(model)
    data.qvel[:3], data.qvel[3:] = v0, w0
    mujoco.mj_forward(model, data)
    traj = simulate(model, state_of(model, data)[None], 250)[0]
    result = SimpleNamespace(trajectories=[traj], parameters={})
    system = AllGeoms()
    assert {int(t) for t in model.geom_type} == {0, 2, 3, 4, 5, 6, 7}
    html = view.static_html(system, result)
    _, recording = view.record(system, result)
    assert set(recording.geoms) == {
        "ground",
        "ball",
        "pill",
        "egg",
        "can",
        "brick",
        "tetra",
        "geom7",
    }
    target = tmp_path / "all_geoms.html"
    target.write_text(html)
    page = browser.new_page(viewport={"width": 640, "height": 480})
    errors = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    try:
        page.goto(target.as_uri())
        page.wait_for_function("window.dynlab_loaded === true", timeout=20000)
        check_page(page, system, result, recording)
        # the mesh: MuJoCo's compiled vertices, in the geom frame
        mesh = page.evaluate(
            _READ_SCENE, {"t": None, "paths": [recording.geoms["tetra"] + "/shape"]}
        )[recording.geoms["tetra"] + "/shape"]
        assert mesh["count"] == model.mesh_vertnum[0]
        np.testing.assert_allclose(mesh["first"], model.mesh_vert[0], atol=1e-7)
        assert not errors, errors
    finally:
        page.close()


def test_notebook_view_plays_in_an_iframe(browser, runs):
    system, result = runs["simple_pendulum"]
    cell = view.notebook(system, result, height=300)
    assert "<iframe srcdoc=" in cell.data and cell._repr_html_() == cell.data
    page = browser.new_page(viewport={"width": 640, "height": 400})
    try:
        page.set_content(cell.data)
        frame = page.frames[1]
        frame.wait_for_function("window.dynlab_loaded === true", timeout=20000)
        assert frame.evaluate("viewer.animator.actions.length") >= 1
    finally:
        page.close()


def test_server_replaces_the_run_in_open_pages(browser, runs):
    """A re-simulated run (what interactive controls will do) reaches an open page: the
    new scene, animation and caption, checked like any page."""
    system, result = runs["simple_pendulum"]
    server = view.serve(system, result, open_browser=False, block=False, announce=False)
    page = browser.new_page(viewport={"width": 640, "height": 480})
    try:
        page.goto(server.url)
        page.wait_for_function(
            "window.dynlab_connected === true && viewer.animator.actions.length > 0", timeout=20000
        )
        rerun = compare.run(system, {"amplitude": 2.0, "length": 0.5})
        recording = server.show(system, rerun)
        page.wait_for_function(
            "document.getElementById('dynlab-parameters').textContent"
            ".includes('amplitude = 2')"
            f" && Math.abs(viewer.animator.duration - {recording.duration}) < 1e-3",
            timeout=10000,
        )
        check_page(page, system, rerun, recording)
        # a page opened now gets the new run directly
        assert "amplitude = 2" in _get(server.port, "/")[1].decode()
    finally:
        page.close()
        server.close()
