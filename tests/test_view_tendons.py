"""The springs in the view: a model's spatial tendons between sites, drawn per keyframe.

In the real Chromium, at several keyframes of the free vibration and the spring chain,
each drawn segment runs from its first site to its second as MuJoCo places them at that
keyframe's sample (mj_kinematics here, on the recorded qpos): a spring that did not
stretch with the motion, or ended anywhere else, would fail.
"""

from __future__ import annotations

import os

import mujoco
import numpy as np
import pytest

pytest.importorskip("playwright.sync_api")
from playwright.sync_api import sync_playwright

import labs.view as view
from labs.engine import compare
from labs.view.recording import spatial_tendons, tendon_name

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--no-first-run"]
pytestmark = pytest.mark.skipif(not os.path.exists(CHROMIUM), reason="no /usr/bin/chromium")

_ENDS = """(args) => {
  dynlab_view.pause();
  dynlab_view.seek(args.t);
  const THREE = MeshCat.THREE;
  return args.paths.map(p => {
    const node = viewer.scene_tree.find(p.split('/').filter(x => x.length));
    const o = node.object;
    o.updateMatrix();
    const a = new THREE.Vector3(0, 0, 0).applyMatrix4(o.matrix);
    const b = new THREE.Vector3(0, 0, 1).applyMatrix4(o.matrix);
    return [[a.x, a.y, a.z], [b.x, b.y, b.z]];
  });
}"""


def test_fixed_tendons_and_geom_wraps_are_not_drawn(registry):
    model = compare.run(registry.get("spring_chain")).trajectories[0].model
    drawn = {tendon_name(model, t) for t, _ in spatial_tendons(model)}
    spatial = {
        model.tendon(t).name
        for t in range(model.ntendon)
        if np.all(
            model.wrap_type[model.tendon_adr[t] : model.tendon_adr[t] + model.tendon_num[t]]
            == int(mujoco.mjtWrap.mjWRAP_SITE)
        )
    }
    assert drawn == spatial and len(drawn) < model.ntendon  # the chain's fixed tendon is not


@pytest.mark.parametrize("name", ["free_vibration", "spring_chain"])
def test_springs_stretch_with_the_motion(registry, tmp_path, name):
    system = registry.get(name)
    result = compare.run(system)
    traj = result.trajectories[0]
    model = traj.model
    recorder, recording = view.record(system, result)
    from labs.view.page import offline_page

    path = tmp_path / f"{name}.html"
    path.write_text(offline_page(recording.caption, recording.system_path, recorder.messages()))
    segments = [
        (f"{recording.system_path}/tendons/{tendon_name(model, t)}/{k}", a, b)
        for t, pairs in spatial_tendons(model)
        for k, (a, b) in enumerate(pairs)
    ]
    assert segments
    data = mujoco.MjData(model)
    frames = recording.sample_of_frame
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        try:
            page = browser.new_page(viewport={"width": 640, "height": 480})
            page.goto(path.as_uri())
            page.wait_for_function("window.dynlab_loaded === true && dynlab_view.fits > 0")
            for j in (0, len(frames) // 3, len(frames) - 1):
                # keyframe j's time as the page computes it (float32 fps and key times)
                t = float(np.float32(j * (1.0 / float(np.float32(recording.fps)))))
                ends = page.evaluate(_ENDS, {"t": t, "paths": [s[0] for s in segments]})
                data.qpos[:] = traj.qpos[frames[j]]
                mujoco.mj_kinematics(model, data)
                for (segment, a, b), (start, end) in zip(segments, ends, strict=True):
                    # float32 poses and scale: 1e-6 of the scene's metre
                    np.testing.assert_allclose(start, data.site_xpos[a], atol=2e-6, err_msg=segment)
                    np.testing.assert_allclose(end, data.site_xpos[b], atol=2e-6, err_msg=segment)
        finally:
            browser.close()
