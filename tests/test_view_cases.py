"""A run's cases as a choice: ``dynlab view --case N`` and the offline page's case menu.

The cradle's page holds both rows (touching, gapped); choosing the gapped row in the real
Chromium replays that case's scene: the balls stand where the gapped row's initial state
puts them (the trajectory's own first sample), the plot is that case's, and the caption
says which case it is. The double pendulum's menu adds each normal mode alone.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

pytest.importorskip("playwright.sync_api")
from playwright.sync_api import sync_playwright

import labs.view as view
from labs.engine import compare

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--no-first-run"]


def test_case_out_of_range_is_refused(dynlab, tmp_path):
    target = tmp_path / "cradle.html"
    result = dynlab("view", "newtons_cradle", "--case", "3", "--html", str(target))
    assert result.code == 2
    assert "--case 3" in result.stderr and "cases 1 to 2" in result.stderr
    assert "1: touching row; 2: gapped row" in result.stderr
    assert "Traceback" not in result.stderr and not target.exists()
    result = dynlab("view", "simple_pendulum", "--case", "2", "--html", str(target))
    assert result.code == 2 and "case 1 only" in result.stderr


def test_case_option_shows_that_case_alone(dynlab, tmp_path):
    target = tmp_path / "gapped.html"
    result = dynlab("view", "newtons_cradle", "--case", "2", "--html", str(target))
    assert result.code == 0, result.stderr
    page = target.read_text()
    assert "case 2 of 2" in page and 'id="dynlab-case"' not in page


def test_double_pendulum_modes_alone_keep_their_shape(registry):
    """Cases 3 and 4 release one normal mode each: theta2/theta1 stays the mode's shape
    (absolute angles) over the run, to the amplitude's nonlinearity ($A^2$ = 1 % at
    A = 0.1 rad; the other mode, if started, would swing theta2/theta1 through every
    value)."""
    system = registry.get("double_pendulum")
    result = compare.run(system)
    assert len(result.trajectories) == 4 == len(system.view_cases)
    p = system.params(result.parameters)
    from analytic.pendulum import double_normal_modes

    _, shapes = double_normal_modes(p.upper_mass, p.lower_mass, p.upper_length, p.lower_length, p.g)
    for case, mode in ((2, 0), (3, 1)):
        traj = result.trajectories[case]
        theta1 = traj.named.qpos["shoulder"]
        theta2 = theta1 + traj.named.qpos["elbow"]
        swinging = np.abs(theta1) > 0.5 * p.mode_amplitude  # away from the zero crossings
        ratio = theta2[swinging] / theta1[swinging]
        assert np.max(np.abs(ratio / shapes[1, mode] - 1)) < 0.02, (case, ratio.min(), ratio.max())


@pytest.mark.skipif(not os.path.exists(CHROMIUM), reason="no /usr/bin/chromium")
def test_the_page_offers_both_rows_of_the_cradle(registry, tmp_path):
    system = registry.get("newtons_cradle")
    result = compare.run(system)
    path = tmp_path / "cradle.html"
    path.write_text(view.static_html(system, result))
    gapped_x = [float(result.trajectories[1].qpos[0, 7 * i]) for i in range(5)]
    touching_x = [float(result.trajectories[0].qpos[0, 7 * i]) for i in range(5)]
    assert not np.allclose(gapped_x, touching_x)
    positions = (
        "() => { dynlab_view.pause(); dynlab_view.seek(0); return [1, 2, 3, 4, 5].map(i =>"
        " viewer.scene_tree.find(['meshcat', 'newtons_cradle', 'bodies', 'ball' + i])"
        ".object.position.x); }"
    )
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        try:
            page = browser.new_page(viewport={"width": 1280, "height": 800})
            errors = []
            page.on("pageerror", lambda error: errors.append(str(error)))
            page.goto(path.as_uri())
            page.wait_for_function("window.dynlab_loaded === true && dynlab_view.fits > 0")
            labels = page.eval_on_selector_all("#dynlab-case option", "els => els.map(e => e.text)")
            assert labels == ["1: touching row", "2: gapped row"]
            assert page.inner_text("#dynlab-note") == "case 1 of 2"
            # float32 poses: 1e-7 m on 0.3 m
            assert page.evaluate(positions) == pytest.approx(touching_x, abs=1e-6)
            plot = page.evaluate("dynlab_view.view.plot.series[4].values")
            fits = page.evaluate("dynlab_view.fits")
            page.select_option("#dynlab-case", "1")
            page.wait_for_function(f"dynlab_view.fits > {fits}")
            assert page.inner_text("#dynlab-note") == "case 2 of 2"
            assert page.evaluate(positions) == pytest.approx(gapped_x, abs=1e-6)
            assert page.evaluate("dynlab_view.view.plot.series[4].values") != plot
            # one scene at a time: the touching row's nodes are gone, not hidden
            count = page.evaluate(
                "Object.keys(viewer.scene_tree.find(['meshcat', 'newtons_cradle', 'bodies'])"
                ".children).length"
            )
            assert count == len(result.trajectories[1].model.body_mass)  # world + 5 balls
            assert page.evaluate("viewer.animator.duration") > 0
            assert not errors, errors
        finally:
            browser.close()
