"""What the 3-D view teaches, in the real headless Chromium, over every registered system.

One offline page load per system at 1280x800, made 390x844 (a phone) after the checks,
several seeks at each size:

* framing: at 7 instants of the run the projected corners of every framed moving body's
  meshes (three.js's own geometry bounding boxes, through the page's camera) lie inside
  the canvas, and over the run they span a sensible part of it;
* the legend names every overlay of the scene tree, in distinct colours;
* time: pausing stops the animation's clock, playing advances it at the chosen speed
  (default and changed through the speed control), a loop lasts a few seconds of wall
  time at the default speed, and an event shorter than a frame still animates;
* the plot's cursor sits at the animation's time and a click on the plot seeks there;
* on the phone's screen the caption folds to one line with a toggle, and the scene keeps
  at least half the screen's height.
"""

from __future__ import annotations

import os

import pytest

pytest.importorskip("playwright.sync_api")
from playwright.sync_api import sync_playwright

import labs.view as view
from labs.view.presentation import MIN_LOOP_WALL

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--no-first-run"]
VIEWPORTS = {"desktop": (1280, 800), "phone": (390, 844)}
#: over the run, the framed bodies span at least this fraction of the canvas's width or
#: height: the fit fills 90 % of the tighter direction with the whole motion (trails,
#: arrows and ghosts included), and no overlay of any system is more than about twice the
#: bodies' own motion, so 0.3 fails a view that leaves the motion a speck (the
#: gyrocompass's 13 % before this page) and passes every fitted one
MIN_SPAN = 0.3
#: NDC slack for "inside the canvas": the fit is exact for its framing points (the boxes
#: at 80 instants); between two of them a body moves a little further (float32 poses,
#: keyframe interpolation): 2 % of the half-canvas
INSIDE_SLACK = 0.02

pytestmark = pytest.mark.skipif(not os.path.exists(CHROMIUM), reason="no /usr/bin/chromium")


@pytest.fixture(scope="module")
def browser():
    with sync_playwright() as pw:
        chromium = pw.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        yield chromium
        chromium.close()


def _names():
    from labs.catalog import registry as load

    return load().names()


@pytest.fixture(scope="module")
def pages(registry, default_validations, tmp_path_factory):
    """The offline page of every system (written on first use) and its recording."""
    made = {}
    folder = tmp_path_factory.mktemp("teaching")

    def get(name):
        if name not in made:
            system = registry.get(name)
            # the default run, simulated once a session (tests/default_runs.py)
            result = default_validations(name).run
            recorder, recording = view.record(system, result)
            from labs.view.page import offline_page

            path = folder / f"{name}.html"
            path.write_text(
                offline_page(recording.caption, recording.system_path, recorder.messages())
            )
            made[name] = (system, recording, path)
        return made[name]

    return get


_PROJECT = """(args) => {
  const find = p => {
    let node = viewer.scene_tree;
    for (const name of p.split('/').filter(x => x.length)) {
      node = node && node.children[name];
    }
    return node;
  };
  const THREE = MeshCat.THREE;
  dynlab_view.pause();
  const duration = viewer.animator.duration;
  const boxes = [];
  for (const f of args.fractions) {
    dynlab_view.seek(f * duration);
    let lo = [Infinity, Infinity], hi = [-Infinity, -Infinity];
    for (const path of args.bodies) {
      const node = find(path);
      if (!node) continue;
      node.object.updateMatrixWorld(true);
      node.object.traverse(o => {
        if (!o.isMesh || !o.geometry) return;
        o.geometry.computeBoundingBox();
        const b = o.geometry.boundingBox;
        for (const x of [b.min.x, b.max.x]) for (const y of [b.min.y, b.max.y])
          for (const z of [b.min.z, b.max.z]) {
            const v = new THREE.Vector3(x, y, z).applyMatrix4(o.matrixWorld)
              .project(viewer.camera);
            lo = [Math.min(lo[0], v.x), Math.min(lo[1], v.y)];
            hi = [Math.max(hi[0], v.x), Math.max(hi[1], v.y)];
          }
      });
    }
    boxes.push([lo, hi]);
  }
  const canvas = viewer.renderer.domElement;
  const pane = document.getElementById('meshcat-pane').getBoundingClientRect();
  const caption = document.getElementById('dynlab-side').getBoundingClientRect();
  return {boxes, duration, aspect: viewer.camera.aspect,
          canvas: [canvas.clientWidth, canvas.clientHeight],
          pane: [pane.left, pane.top, pane.right, pane.bottom],
          side: [caption.left, caption.top, caption.right, caption.bottom]};
}"""

_RATE = """async (speed) => {
  if (speed !== null) {
    const select = document.getElementById('dynlab-speed');
    select.value = String(speed);
    select.dispatchEvent(new Event('change'));
  }
  dynlab_view.pause();
  dynlab_view.seek(0);
  const time = () => Math.max(...viewer.animator.actions.map(a => a.time));
  const frame = () => new Promise(r => requestAnimationFrame(() => r()));
  await frame();
  const paused0 = time();
  await new Promise(r => setTimeout(r, 250));
  await frame();
  const paused1 = time();
  // the animator's clock reads performance.now() once per frame, before it advances the
  // mixer: the animation's time against that clock's own readings, frame for frame
  const clock = viewer.animator.clock;
  dynlab_view.play();
  await frame();
  await frame();
  const t0 = time(), w0 = clock.oldTime;
  // a few frames (however long the machine makes them); the time wraps at the loop's end
  for (let k = 0; k < 3; k++) { await frame(); }
  const t1 = time(), w1 = clock.oldTime;
  const duration = viewer.animator.duration, dw = (w1 - w0) / 1000;
  let advance = t1 - t0;
  advance += Math.round((viewer.animator.mixer.timeScale * dw - advance) / duration) * duration;
  dynlab_view.pause();
  return {paused: paused1 - paused0, rate: advance / dw, window: dw,
          scale: viewer.animator.mixer.timeScale, speed: dynlab_view.speed,
          text: document.getElementById('dynlab-speed-text').textContent};
}"""


def _load(browser, path, size):
    page = browser.new_page(viewport={"width": size[0], "height": size[1]})
    errors = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    page.goto(path.as_uri())
    page.wait_for_function(
        "window.dynlab_loaded === true && window.dynlab_view && dynlab_view.fits > 0",
        polling=50,
        timeout=60000,
    )
    # paused until a check plays it, and the bodies not drawn: every check reads the scene
    # tree's matrices and the animation's clock, never pixels, and software WebGL takes up
    # to seconds a frame to draw some scenes on a loaded machine
    page.evaluate(
        "() => { dynlab_view.pause(); viewer.scene_tree.find(['meshcat']).object.visible = false; }"
    )
    return page, errors


def check_framing(page, recording, name: str, viewport: str) -> dict:
    """At 7 instants the framed bodies lie inside the canvas; over the run they span a
    sensible part of it; the side panel does not overlap the canvas."""
    size = VIEWPORTS[viewport]
    fractions = [0.0, 1 / 6, 2 / 6, 3 / 6, 4 / 6, 5 / 6, 1.0]
    out = page.evaluate(_PROJECT, {"fractions": fractions, "bodies": recording.framed})
    assert recording.framed, f"{name}: no framed body"
    assert out["canvas"][0] <= size[0] and out["canvas"][1] <= size[1]
    union_lo, union_hi = [1e9, 1e9], [-1e9, -1e9]
    for f, (lo, hi) in zip(fractions, out["boxes"], strict=True):
        for axis in (0, 1):
            assert lo[axis] >= -1 - INSIDE_SLACK and hi[axis] <= 1 + INSIDE_SLACK, (
                f"{name} ({viewport}): bodies leave the canvas at {f:.2f} of the run: "
                f"NDC box {lo} .. {hi}"
            )
            union_lo[axis] = min(union_lo[axis], lo[axis])
            union_hi[axis] = max(union_hi[axis], hi[axis])
    span = max((union_hi[0] - union_lo[0]) / 2, (union_hi[1] - union_lo[1]) / 2)
    assert span >= MIN_SPAN, f"{name} ({viewport}): the motion spans {span:.0%} of the canvas"
    # the side panel (caption, legend, plot) never overlaps the canvas
    pane, side = out["pane"], out["side"]
    overlap_x = min(pane[2], side[2]) - max(pane[0], side[0])
    overlap_y = min(pane[3], side[3]) - max(pane[1], side[1])
    assert overlap_x <= 0.5 or overlap_y <= 0.5, f"{name}: caption over the scene"
    return out


def check_cursor(page, recording, duration: float) -> None:
    """After a seek, the plot's cursor stands at the animation's time (plus the run's
    start), to the float32 rounding of the key times."""
    for f in (0.25, 0.75):
        cursor, shown = page.evaluate(
            "async (t) => { dynlab_view.pause(); dynlab_view.seek(t);"
            " await new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)));"
            " return [dynlab_view.cursorTime,"
            " Math.max(...viewer.animator.actions.map(a => a.time))]; }",
            f * duration,
        )
        assert shown == pytest.approx(f * duration, rel=1e-6, abs=1e-9)
        assert cursor == pytest.approx(recording.caption.start_time + shown, rel=1e-9, abs=1e-12)


def check_folded_caption(page, name: str) -> None:
    """On a phone the caption is one line (title, time, speed, a "more" toggle) under a
    scene that keeps most of the screen; "more" opens the parameters and "less" folds
    them again; the canvas keeps its size (the panel scrolls below it)."""
    caption = page.locator("#dynlab-caption")
    line = page.evaluate(
        "() => parseFloat(getComputedStyle(document.getElementById('dynlab-caption')).lineHeight)"
    )
    folded = caption.bounding_box()
    # one line of 12 px text beside a 26 px button: under two lines' height
    assert folded["height"] < 2 * max(line, 26), f"{name}: the folded caption is {folded}"
    assert not page.locator("#dynlab-parameters").is_visible()
    assert page.locator("#dynlab-time").is_visible()
    assert page.locator("#dynlab-speed-text").is_visible()
    pane = page.locator("#meshcat-pane").bounding_box()
    assert pane["height"] >= 0.5 * 844 and pane["width"] >= 389, f"{name}: scene {pane}"
    page.click("#dynlab-fold")
    assert page.locator("#dynlab-parameters").is_visible()
    assert caption.bounding_box()["height"] > folded["height"]
    assert page.locator("#meshcat-pane").bounding_box() == pane
    page.click("#dynlab-fold")
    assert not page.locator("#dynlab-parameters").is_visible()


@pytest.mark.parametrize("name", _names())
def test_view_frames_explains_and_plays(browser, pages, name):
    """One page load per system: every check at 1280x800, then the window made a phone's
    (390x844): the page re-fits on the resize, and the framing and the plot's cursor are
    checked again."""
    _, recording, path = pages(name)
    viewport = "desktop"
    page, errors = _load(browser, path, VIEWPORTS[viewport])
    try:
        out = check_framing(page, recording, name, viewport)
        # ---- legend: one line per overlay in the scene tree, distinct colours
        in_tree = page.evaluate(
            "(p) => { const n = viewer.scene_tree.find(p.split('/').filter(x => x.length));"
            " return Object.keys(n.children); }",
            f"{recording.system_path}/overlays",
        )
        items = page.eval_on_selector_all(
            "#dynlab-legend li[data-overlay]",
            "els => els.map(e => [e.getAttribute('data-overlay'),"
            " e.querySelector('.dynlab-swatch').style.background, e.textContent])",
        )
        assert sorted(i[0] for i in items) == sorted(in_tree) == sorted(recording.overlays)
        assert len({i[1] for i in items}) == len(items), f"{name}: two overlays share a colour"
        for _name, _colour, text in items:
            assert text.split(":")[0] in ("trail", "arrow", "ghost", "ellipsoid"), text
        arrows = page.eval_on_selector_all(
            "#dynlab-labels .dynlab-label", "els => els.map(e => e.getAttribute('data-overlay'))"
        )
        assert sorted(arrows) == sorted(
            e["name"] for e in recording.view["legend"] if e["kind"] == "arrow"
        )

        # ---- time: the default speed, pause, speed control, loop length
        # (a system where nothing moves, such as the compiled inertias, has no clock to run)
        if recording.animated:
            scale = recording.time_scale
            loop = out["duration"] / scale
            assert out["duration"] > 0, f"{name}: the animation does not animate"
            # the loop: MIN_LOOP_WALL of the run's duration, less the last stride's rest
            assert loop >= 0.75 * MIN_LOOP_WALL, f"{name}: a loop lasts {loop:.2f} s of wall time"
            caption = page.inner_text("#dynlab-speed-text")
            assert caption == ("true speed" if scale == 1 else f"x{scale:g} slow motion")
            rate = page.evaluate(_RATE, None)
            assert rate["paused"] == 0, f"{name}: time moves while paused"
            assert rate["scale"] == pytest.approx(scale)
            # the animation's time against the wall clock read at the same frames: float32 key
            # times and the mixer's float arithmetic, far below 1e-3
            assert rate["rate"] == pytest.approx(scale, rel=1e-3), rate
            options = page.eval_on_selector_all(
                "#dynlab-speed option", "els => els.map(e => Number(e.value))"
            )
            assert scale in options and 1.0 in options, options
            faster = options[options.index(scale) + 1]  # the next speed up
            changed = page.evaluate(_RATE, faster)
            assert changed["scale"] == pytest.approx(faster)
            assert changed["rate"] == pytest.approx(faster, rel=1e-3), changed
            assert changed["text"] != caption

        # ---- the plot: the cursor at the animation's time; a click seeks
        if recording.view["plot"] is not None:
            check_cursor(page, recording, out["duration"])
            box = page.locator("#dynlab-plot-svg").bounding_box()
            # the plot area runs from x = 46 to 312 of the 320-wide view box
            x = box["x"] + box["width"] * (46 + 0.5 * (320 - 46 - 8)) / 320
            page.mouse.click(x, box["y"] + box["height"] / 2)
            page.wait_for_timeout(50)
            plot_time = recording.view["plot"]["time"]
            seeked = page.evaluate("Math.max(...viewer.animator.actions.map(a => a.time))")
            middle = (plot_time[0] + plot_time[-1]) / 2 - recording.caption.start_time
            one_pixel = (plot_time[-1] - plot_time[0]) / box["width"] * 320 / 266
            assert seeked == pytest.approx(min(middle, out["duration"]), abs=2 * one_pixel)
            assert not page.evaluate("viewer.animator.playing"), "a click on the plot pauses"
        # ---- the same page on a phone's screen: re-fitted on the resize
        fits = page.evaluate("dynlab_view.fits")
        viewport = "phone"
        page.set_viewport_size(dict(zip(("width", "height"), VIEWPORTS[viewport], strict=True)))
        page.wait_for_function(
            f"dynlab_view.fits > {fits} && viewer.camera.aspect < 1", polling=50, timeout=30000
        )
        check_framing(page, recording, name, viewport)
        if recording.view["plot"] is not None:
            check_cursor(page, recording, out["duration"])
        check_folded_caption(page, name)
        assert not errors, errors
    finally:
        page.close()
