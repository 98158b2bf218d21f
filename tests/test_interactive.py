"""Interactive pages in a real browser: move a slider, the physics answers.

Debian's headless Chromium driven by Playwright (``executable_path``, never
``playwright install``). A slider is moved as a user's edit moves it: its number box's
value is set and its ``change`` event dispatched. After the new run is drawn, the
animation is paused and seeked to a keyframe time and the bob's world pose in the page is
compared with MuJoCo's ``geom_xpos`` from a FRESH ``compare.run`` at the new value (and
``mj_kinematics`` on its qpos), so the page can only pass by showing the new run.

Tolerance of the pose comparison (as in test_view.py): the page holds positions,
quaternions and keyframes in float32 (relative rounding 6e-8, a few roundings deep):
1e-6 of the scene's size plus 1e-6 m is a 16x margin, far below the 0.5 m a length
change moves the bob. The readout's numbers arrive in double precision, and a rerun of
the same settings is identical (MuJoCo is deterministic), so they are compared exactly.
"""

from __future__ import annotations

import http.client
import json
import os
import signal
import subprocess
import sys
import time

import msgpack
import mujoco
import numpy as np
import pytest

pytest.importorskip("playwright.sync_api")
from playwright.sync_api import sync_playwright

from labs.engine import compare
from labs.engine.errors import InputError
from labs.engine.system import INTEGRATORS
from labs.view.controls import (
    BUTTON_CALLBACK,
    SLIDER_CALLBACK,
    ControlTable,
    RateLimit,
    TokenRefused,
    parse_request,
    slider_step,
)
from labs.view.interactive import serve_interactive, wait_idle
from labs.view.recording import record_run
from labs.view.scene import SceneRecorder
from labs.view.server import wait_until

CHROMIUM = "/usr/bin/chromium"
ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]
LENGTH = "length [m]"

pytestmark = pytest.mark.skipif(not os.path.exists(CHROMIUM), reason="no /usr/bin/chromium")


# ---- controls and request checks (no browser) --------------------------------------------


def test_a_control_per_parameter_ranged_and_stepped_from_its_declaration(registry):
    for system in registry:
        default = system.duration(system.params())
        table = ControlTable(system, {}, default, default)
        for parameter in system.parameters():
            control = table.by_target[parameter.name]
            assert (control.min, control.max, control.value) == (
                parameter.min,
                parameter.max,
                parameter.default,
            )
            assert parameter.name in control.label
            if parameter.unit not in ("", "1"):
                assert control.label.endswith(f"[{parameter.unit}]")
            assert 0 < control.step <= (parameter.max - parameter.min) / 200 * (1 + 1e-12)
        duration = table.by_target["duration"]
        assert duration.min < default < duration.max
        buttons = [c for c in table.controls.values() if c.kind == "button"]
        assert sorted(c.choice for c in buttons if c.target == "integrator") == sorted(INTEGRATORS)
        # the callback strings the viewer evals are the two constants, whatever the control
        for command in table.commands():
            assert command["callback"] in (SLIDER_CALLBACK, BUTTON_CALLBACK)
            assert ("value" in command) == (command["callback"] == SLIDER_CALLBACK)


def test_slider_step_reaches_both_ends():
    for low, high, step in [
        (0.05, 10.0, 0.01),
        (0.1, 100.0, 0.1),
        (0.0, 1e5, 500.0),
        (1.05, 5.0, 0.01),
        (0.001, 3.1, 0.001),
    ]:
        assert slider_step(low, high) == pytest.approx(step)
        for end in (low, high):
            assert abs(end / step - round(end / step)) < 1e-9 * max(1.0, end / step)
    with pytest.raises(InputError):
        slider_step(1.0, 1.0)


def test_control_messages_are_checked(registry):
    system = registry.get("simple_pendulum")
    table = ControlTable(system, {}, 8.0, 8.0)
    token = "secret-token"
    ok = parse_request(
        json.dumps({"type": "set", "name": LENGTH, "value": 2.0, "token": token}), token, table
    )
    assert (ok.control.target, ok.value) == ("length", 2.0)
    assert (
        parse_request(
            {"type": "press", "name": "integrator: Euler", "token": token}, token, table
        ).control.choice
        == "Euler"
    )
    with pytest.raises(TokenRefused):
        parse_request({"type": "set", "name": LENGTH, "value": 2.0}, token, table)
    with pytest.raises(TokenRefused):
        parse_request(
            {"type": "set", "name": LENGTH, "value": 2.0, "token": "secret-toke"}, token, table
        )
    bad = [
        ({"type": "set", "name": LENGTH, "value": 50.0}, "out of range"),
        ({"type": "set", "name": LENGTH, "value": float("nan")}, "finite"),
        ({"type": "set", "name": LENGTH, "value": True}, "finite"),
        ({"type": "set", "name": LENGTH, "value": "1"}, "finite"),
        ({"type": "set", "name": "lenght", "value": 1.0}, "unknown control"),
        ({"type": "eval", "name": LENGTH, "value": 1.0}, "unknown control message type"),
        ({"type": "press", "name": LENGTH}, "slider"),
        ({"type": "set", "name": "reset to defaults", "value": 1.0}, "button"),
    ]
    for message, reason in bad:
        with pytest.raises(InputError, match=reason):
            parse_request({**message, "token": token}, token, table)
    with pytest.raises(InputError, match="JSON"):
        parse_request("{not json", token, table)
    with pytest.raises(InputError, match="too long"):
        parse_request("x" * 5000, token, table)


def test_rate_limit_bounds_a_burst():
    limit = RateLimit(rate=60.0, burst=120.0)
    allowed = sum(limit.allow() for _ in range(300))
    # 120 at once, plus what 60/s refills during the loop (well under a second)
    assert 120 <= allowed < 180


def test_the_server_runs_numpys_blas_on_one_thread_and_gives_the_threads_back(registry):
    """OpenBLAS's threads only spun on a re-run's small arrays (recording 91 -> 70 ms of
    CPU with one): the server limits them while it serves, and close() restores them."""
    from threadpoolctl import threadpool_info

    def blas_threads() -> list[int]:
        return [i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"]

    system = registry.get("simple_pendulum")
    result = compare.run(system)  # every BLAS a run loads (numpy's, scipy's) loaded
    before = blas_threads()
    assert before, "numpy's BLAS not found"
    server = serve_interactive(system, result, open_browser=False, block=False, announce=False)
    try:
        assert blas_threads() == [1] * len(before)
    finally:
        server.close()
    assert blas_threads() == before


# ---- in the browser ------------------------------------------------------------------------


@pytest.fixture(scope="module")
def browser():
    with sync_playwright() as pw:
        chromium = pw.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        yield chromium
        chromium.close()


@pytest.fixture(scope="module")
def pendulum(registry):
    system = registry.get("simple_pendulum")
    server = serve_interactive(
        system,
        compare.run(system, {"periods": 2.0}),
        open_browser=False,
        block=False,
        announce=False,
    )
    yield system, server
    server.close()


@pytest.fixture
def page(browser, pendulum):
    _, server = pendulum
    page = browser.new_page(viewport={"width": 320, "height": 240})
    page.goto(server.url)
    page.wait_for_function("window.dynlab && window.dynlab.drawn >= 1", timeout=20000)
    yield page
    page.close()


_MOVE = """(args) => {
  for (const value of args.values) {
    const controller = viewer.gui_controllers[args.label];
    const input = controller.domElement.parentElement.querySelector('input');
    input.value = String(value);
    input.dispatchEvent(new Event('change'));
  }
  return window.dynlab.drawn;
}"""

_WORLD_POSE = """(args) => {
  viewer.animator.pause();
  viewer.animator.seek(args.t);
  let node = viewer.scene_tree;
  let matrix = null;
  for (const name of args.path.split('/').filter(x => x.length)) {
    node = node.children[name];
    const o = node.object;
    o.updateMatrix();
    matrix = matrix === null ? o.matrix.clone() : matrix.clone().multiply(o.matrix);
  }
  return matrix.elements.slice();
}"""


def move(page, server, label: str, *values: float) -> None:
    """Move a slider through ``values`` (set the number box, dispatch change) and wait
    until the page has drawn the run of the last one."""
    drawn = page.evaluate(_MOVE, {"label": label, "values": list(values)})
    control = server.table[label]
    page.wait_for_function(
        "([drawn, target, value]) => { const s = window.dynlab.state.settings; "
        "return window.dynlab.drawn > drawn && !window.dynlab.busy && "
        "(target === 'duration' ? s.duration : s.values[target]) === value; }",
        arg=[drawn, control.target, values[-1]],
        timeout=30000,
    )
    assert wait_idle(server)


def check_bob_against_fresh_run(page, system, values: dict[str, float]) -> None:
    """The bob's world position in the page, at a keyframe time, against MuJoCo's
    geom_xpos in a fresh run at ``values``; and the readout against that run."""
    fresh = compare.run(system, values)
    recording = record_run(system, fresh, SceneRecorder())
    traj = fresh.trajectories[0]
    j = len(recording.sample_of_frame) // 3
    k = int(recording.sample_of_frame[j])
    # the page's own arithmetic for keyframe j's time (float32 fps, Float32Array times)
    t = float(np.float32(j * (1.0 / float(np.float32(recording.fps)))))
    elements = page.evaluate(_WORLD_POSE, {"t": t, "path": recording.geoms["bob"]})
    data = mujoco.MjData(traj.model)
    data.qpos[:] = traj.qpos[k]
    mujoco.mj_kinematics(traj.model, data)
    bob = traj.model.geom("bob").id
    size = float(np.max(np.abs(data.geom_xpos))) + float(np.max(traj.model.geom_rbound)) + 1
    np.testing.assert_allclose(elements[12:15], data.geom_xpos[bob], atol=1e-6 * size + 1e-6)
    state = page.evaluate("window.dynlab.state")
    assert [q["simulated"] for q in state["quantities"]] == [q.simulated for q in fresh.quantities]
    assert [q["predicted"] for q in state["quantities"]] == [q.predicted for q in fresh.quantities]
    readout = page.inner_text("#dynlab-quantities")
    for q in fresh.quantities:
        assert q.name in readout


def test_moving_a_slider_resimulates_and_redraws(page, pendulum):
    system, server = pendulum
    assert page.evaluate("Object.keys(viewer.gui_controllers)") == list(server.table.controls)
    runs = server.worker.runs
    move(page, server, LENGTH, 1.5)
    assert server.worker.runs == runs + 1
    check_bob_against_fresh_run(page, system, {"periods": 2.0, "length": 1.5})
    # the caption's parameters (text, folded away under "more" on a 320 px screen)
    assert "length = 1.5 m" in page.text_content("#dynlab-parameters")
    # an integrator button: the run is RK4 -> Euler, and the readout says so
    page.evaluate("viewer.gui_controllers['integrator: Euler'].__button.click()")
    page.wait_for_function(
        "window.dynlab.state.settings.integrator === 'Euler' && !window.dynlab.busy", timeout=30000
    )
    assert "Euler" in page.inner_text("#dynlab-run")
    page.evaluate("viewer.gui_controllers['integrator: RK4'].__button.click()")
    page.wait_for_function(
        "window.dynlab.state.settings.integrator === 'RK4' && !window.dynlab.busy", timeout=30000
    )


def test_a_burst_of_50_moves_ends_on_the_last_value(page, pendulum):
    system, server = pendulum
    values = [round(0.5 + 0.02 * i, 2) for i in range(50)]  # 0.50 ... 1.48 m
    values[-1] = 0.75
    runs = server.worker.runs
    move(page, server, LENGTH, *values)
    # coalesced: a run for the first move, then one for the latest value (a few at most)
    assert server.worker.runs - runs < 10
    assert server.accepted.values["length"] == 0.75
    check_bob_against_fresh_run(page, system, {"periods": 2.0, "length": 0.75})
    # the slider shows the value simulated
    shown = page.evaluate(f"viewer.gui_controllers[{json.dumps(LENGTH)}].getValue()")
    assert shown == pytest.approx(0.75, abs=1e-12)
    # the page sent the burst throttled (the first at once, the last always)
    assert page.evaluate("window.dynlab.sent") < 10
    # 50 messages straight over the socket, as a page without the throttle would send them:
    # the server coalesces them and ends on the last value too
    runs = server.worker.runs
    drawn = page.evaluate("window.dynlab.drawn")
    page.evaluate(
        """(values) => {
      const token = JSON.parse(document.getElementById('dynlab-config').textContent).token;
      for (const value of values) {
        viewer.connection.send(JSON.stringify({type: 'set', name: 'length [m]', value: value,
                                               token: token}));
      }
    }""",
        [round(0.6 + 0.01 * i, 2) for i in range(49)] + [0.8],
    )
    page.wait_for_function(
        "(drawn) => window.dynlab.drawn > drawn && "
        "window.dynlab.state.settings.values.length === 0.8",
        arg=drawn,
        timeout=30000,
    )
    assert wait_idle(server)
    assert server.worker.runs - runs < 10
    check_bob_against_fresh_run(page, system, {"periods": 2.0, "length": 0.8})


def test_dragging_a_slider_with_the_mouse_ends_on_the_value_under_it(browser, pendulum):
    system, server = pendulum
    page = browser.new_page(viewport={"width": 640, "height": 480})
    try:
        page.goto(server.url)
        page.wait_for_function("window.dynlab && window.dynlab.drawn >= 1", timeout=20000)
        # the sliders are in the side panel, under the scene on a small screen: scrolled to
        x, y, width, height = page.evaluate(f"""() => {{
          const c = viewer.gui_controllers[{json.dumps(LENGTH)}];
          const slider = c.domElement.parentElement.querySelector('.slider');
          slider.scrollIntoView({{block: "center"}});
          const r = slider.getBoundingClientRect();
          return [r.x, r.y, r.width, r.height];
        }}""")
        assert 0 <= y and y + height <= 480, "the slider is not in view"
        page.mouse.move(x + 0.1 * width, y + height / 2)
        page.mouse.down()
        for i in range(30):
            page.mouse.move(x + (0.1 + 0.3 * i / 29) * width, y + height / 2)
        page.mouse.up()
        shown = page.evaluate(f"viewer.gui_controllers[{json.dumps(LENGTH)}].getValue()")
        page.wait_for_function(
            "(value) => !window.dynlab.busy && "
            "window.dynlab.state.settings.values.length === value",
            arg=shown,
            timeout=30000,
        )
        assert wait_idle(server)
        assert server.accepted.values["length"] == shown
        assert 0.05 + 0.39 * (10 - 0.05) < shown < 0.05 + 0.41 * (10 - 0.05)
        check_bob_against_fresh_run(page, system, {"periods": 2.0, "length": shown})
    finally:
        page.close()


def test_duration_slider_and_reset(browser, registry):
    system = registry.get("simple_pendulum")
    server = serve_interactive(
        system,
        compare.run(system, {"amplitude": 0.5}),
        open_browser=False,
        block=False,
        announce=False,
    )
    try:
        page = browser.new_page(viewport={"width": 320, "height": 240})
        page.goto(server.url)
        page.wait_for_function("window.dynlab && window.dynlab.drawn >= 1", timeout=20000)
        auto = page.evaluate("window.dynlab.state.duration")
        assert auto == pytest.approx(
            system.duration(system.params({"amplitude": 0.5})),
            abs=system.timestep(system.params({"amplitude": 0.5})),
        )
        move(page, server, "duration [s]", 5.0)
        state = page.evaluate("window.dynlab.state")
        assert state["settings"]["duration"] == 5.0
        # the run is a whole number of steps, the first at or past 5 s
        assert 5.0 <= state["duration"] < 5.0 + state["timestep"] + 1e-12
        assert server.last_result.trajectories[0].time[-1] == pytest.approx(state["duration"])
        # reset: the system's defaults, its own duration and integrator
        drawn = page.evaluate("window.dynlab.drawn")
        page.evaluate("viewer.gui_controllers['reset to defaults'].__button.click()")
        page.wait_for_function(
            "(drawn) => window.dynlab.drawn > drawn && !window.dynlab.busy",
            arg=drawn,
            timeout=30000,
        )
        state = page.evaluate("window.dynlab.state")
        assert state["settings"]["values"] == {p.name: p.default for p in system.parameters()}
        assert state["settings"]["duration"] is None
        assert state["settings"]["integrator"] == system.integrator
        page.close()
    finally:
        server.close()


def test_interactive_is_refused_with_live_or_html(dynlab):
    for extra in (["--live"], ["--html", "/tmp/never-written.html"]):
        result = dynlab("view", "simple_pendulum", "--interactive", "--no-browser", *extra)
        assert result.code == 2 and "--interactive cannot be combined" in result.stderr


def test_a_page_opened_later_shows_the_latest_run(browser, pendulum):
    system, server = pendulum
    assert wait_idle(server)
    values = dict(server.accepted.values)
    page = browser.new_page(viewport={"width": 320, "height": 240})
    try:
        page.goto(server.url)
        page.wait_for_function("window.dynlab && window.dynlab.drawn >= 1", timeout=20000)
        assert page.evaluate("window.dynlab.state.settings.values") == values
        check_bob_against_fresh_run(page, system, {"periods": 2.0, "length": values["length"]})
        shown = page.evaluate(f"viewer.gui_controllers[{json.dumps(LENGTH)}].getValue()")
        assert shown == pytest.approx(values["length"], abs=1e-12)
    finally:
        page.close()


_SEND = """(message) => {
  if (message.token === true) { message.token = JSON.parse(
      document.getElementById('dynlab-config').textContent).token; }
  window.dynlab.refused = '';
  viewer.connection.send(JSON.stringify(message));
}"""


def test_a_refused_value_shows_its_reason_and_the_server_keeps_serving(page, pendulum):
    system, server = pendulum
    move(page, server, LENGTH, 1.25)
    drawn, runs = page.evaluate("window.dynlab.drawn"), server.worker.runs
    # out of the declared range (a slider cannot go there: sent as a script would)
    page.evaluate(_SEND, {"type": "set", "name": LENGTH, "value": 50.0, "token": True})
    page.wait_for_function("window.dynlab.refused !== ''", timeout=10000)
    status = page.inner_text("#dynlab-status")
    assert "length = 50 is out of range [0.05, 10]" in status
    # without the token: refused, nothing simulated
    page.evaluate(_SEND, {"type": "set", "name": LENGTH, "value": 2.0})
    page.wait_for_function("window.dynlab.refused !== ''", timeout=10000)
    assert "token" in page.inner_text("#dynlab-status")
    time.sleep(0.2)
    assert server.worker.runs == runs and page.evaluate("window.dynlab.drawn") == drawn
    assert server.accepted.values["length"] == 1.25
    # still serving: the next move is simulated and drawn
    move(page, server, LENGTH, 1.0)
    check_bob_against_fresh_run(page, system, {"periods": 2.0, "length": 1.0})


def test_a_top_that_cannot_precess_steadily_is_refused_in_the_page(browser, registry):
    system = registry.get("heavy_top_steady")
    server = serve_interactive(
        system, compare.run(system), open_browser=False, block=False, announce=False
    )
    try:
        page = browser.new_page(viewport={"width": 320, "height": 240})
        page.goto(server.url)
        page.wait_for_function("window.dynlab && window.dynlab.drawn >= 1", timeout=20000)
        label = server.table.by_target["spin"].label
        before = page.evaluate("[window.dynlab.drawn, window.dynlab.state.quantities]")
        page.evaluate(_MOVE, {"label": label, "values": [10.0]})
        page.wait_for_function(
            "window.dynlab.refused !== '' && !window.dynlab.state.more", timeout=30000
        )
        status = page.inner_text("#dynlab-status")
        assert "spin = 10 rad/s is too low for any steady precession" in status
        # the previous run stays: same run drawn, same readout, the slider back at its value
        assert page.evaluate("[window.dynlab.drawn, window.dynlab.state.quantities]") == before
        assert page.evaluate(
            f"viewer.gui_controllers[{json.dumps(label)}].getValue()"
        ) == pytest.approx(100.0)
        assert server.accepted.values["spin"] == 100.0
        # and the server keeps serving
        page.evaluate(_MOVE, {"label": label, "values": [150.0]})
        page.wait_for_function(
            "window.dynlab.drawn > 1 && window.dynlab.refused === ''", timeout=30000
        )
        assert page.evaluate("window.dynlab.state.settings.values.spin") == 150.0
        page.close()
    finally:
        server.close()


def test_too_many_messages_are_refused(page, pendulum):
    _, server = pendulum
    page.evaluate("""() => {
      const token = JSON.parse(document.getElementById('dynlab-config').textContent).token;
      for (let i = 0; i < 300; i++) {
        viewer.connection.send(JSON.stringify({type: 'set', name: 'length [m]',
                                               value: 1.0 + 0.001 * (i % 2), token: token}));
      }
    }""")
    page.wait_for_function(
        "window.dynlab.refusals.some(r => r.startsWith('too many control messages'))", timeout=10000
    )
    assert wait_idle(server)


# ---- the security of state-changing requests --------------------------------------------


def _request(
    port: int,
    method: str,
    path: str,
    *,
    host: str | None = None,
    origin: str | None = None,
    body: dict | None = None,
    upgrade: bool = False,
) -> int:
    connection = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    headers = {"Host": host or f"127.0.0.1:{port}"}
    if origin:
        headers["Origin"] = origin
    if upgrade:
        headers.update(
            {
                "Connection": "Upgrade",
                "Upgrade": "websocket",
                "Sec-WebSocket-Version": "13",
                "Sec-WebSocket-Key": "dGhlIHNhbXBsZSBub25jZQ==",
            }
        )
    payload = json.dumps(body).encode() if body is not None else None
    connection.request(method, path, body=payload, headers=headers)
    status = connection.getresponse().status
    connection.close()
    return status


def test_foreign_host_foreign_origin_or_no_token_refused(pendulum):
    _, server = pendulum
    port, token = server.port, server.token
    wait_idle(server)
    runs = server.worker.runs
    message = {"type": "set", "name": LENGTH, "value": 1.1}
    local = f"http://127.0.0.1:{port}"
    # the WebSocket: DNS rebinding (foreign Host) and cross-site pages (foreign Origin)
    assert (
        _request(port, "GET", "/ws", host=f"evil.example:{port}", origin=local, upgrade=True) == 403
    )
    assert _request(port, "GET", "/ws", origin="http://evil.example", upgrade=True) == 403
    assert _request(port, "GET", "/ws", origin=local, upgrade=True) == 101
    # POST /control: the same checks, and the token
    assert _request(port, "POST", "/control", body=message) == 403
    assert _request(port, "POST", "/control", body={**message, "token": token[:-1]}) == 403
    assert (
        _request(
            port, "POST", "/control", host=f"evil.example:{port}", body={**message, "token": token}
        )
        == 403
    )
    assert (
        _request(
            port, "POST", "/control", origin="http://evil.example", body={**message, "token": token}
        )
        == 403
    )
    assert (
        _request(port, "POST", "/control", body={**message, "value": 99.0, "token": token}) == 400
    )
    assert _request(port, "GET", "/control") == 405
    time.sleep(0.2)
    assert server.worker.runs == runs
    # with the token, from the page's origin: accepted and simulated
    assert _request(port, "POST", "/control", origin=local, body={**message, "token": token}) == 202
    assert wait_until(lambda: server.worker.runs == runs + 1, 30)
    assert wait_idle(server)
    assert server.accepted.values["length"] == 1.1


# ---- the command's lifecycle --------------------------------------------------------------


def _children(pid: int) -> list[int]:
    children = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as stat:
                    if int(stat.read().rsplit(")", 1)[1].split()[1]) == pid:
                        children.append(int(entry))
            except (FileNotFoundError, ProcessLookupError, IndexError):
                pass
    return children


def _refused(port: int) -> bool:
    try:
        _request(port, "GET", "/")
    except (ConnectionRefusedError, OSError):
        return True
    return False


def test_stopping_the_command_leaves_no_process_and_no_open_port():
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "labs.cli",
            "view",
            "simple_pendulum",
            "--interactive",
            "--no-browser",
            "--set",
            "periods=1",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
    )
    port = None
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and port is None:
            line = process.stdout.readline()
            if not line:
                break
            if "http://127.0.0.1:" in line:
                port = int(line.split("http://127.0.0.1:")[1].split("/")[0])
        assert port is not None, process.stderr.read()
        assert _request(port, "GET", "/") == 200
        assert (
            _request(port, "POST", "/control", body={"type": "set", "name": LENGTH, "value": 1.2})
            == 403
        )
        assert _children(process.pid) == []  # one process: no child server
        process.send_signal(signal.SIGINT)
        assert process.wait(30) == 0
    finally:
        if process.poll() is None:
            process.kill()
            process.wait(10)
    assert wait_until(lambda: _refused(port), 5.0)


def test_a_move_is_timed_on_both_sides_and_held_until_answered(page, pendulum):
    """The page's marks for each new run (labs/view/benchmark.py reads them) are in order,
    the server's stages are carried in the batch, no frame is drawn while the answer is
    awaited (unless it took longer than the page's hold), and on this software
    rasterizer (headless Chromium's SwiftShader) the page draws without multisampling and
    still draws: the frame counter moves on after the new run."""
    system, server = pendulum
    software = page.evaluate("window.dynlab.software")
    assert "swiftshader" in software["renderer"].lower(), software
    assert software["multisampling"] is False
    assert page.evaluate("viewer.renderer.getContext().getContextAttributes().antialias") is False
    assert page.evaluate("document.querySelector('canvas') === viewer.renderer.domElement")
    move(page, server, LENGTH, 1.25)
    page.wait_for_function("window.dynlab.moves.length > 0 && window.dynlab.moves.at(-1).drawn")
    mark = page.evaluate("window.dynlab.moves.at(-1)")
    order = ["sent", "arrived", "handled", "applied", "shown", "frame", "drawn"]
    times = [mark[name] for name in order]
    assert times == sorted(times), dict(zip(order, times, strict=True))
    assert set(mark["server_ms"]) == {"queued", "simulate", "record", "diff"}
    assert all(v >= 0 for v in mark["server_ms"].values()) and mark["server_ms"]["simulate"] > 0
    assert mark["update"]["messages"] > 0 and mark["update"]["bytes"] > 1000
    if mark["arrived"] - mark["sent"] < page.evaluate("window.dynlab.maxHold"):
        assert mark["frames_while_waiting"] == 0, mark
    drawn = page.evaluate("viewer.renderer.info.render.frame")
    page.wait_for_function(f"viewer.renderer.info.render.frame > {drawn}")
    check_bob_against_fresh_run(page, system, {"periods": 2.0, "length": 1.25})
    check_lit_per_vertex_as_sent(page, server)


_MATERIALS = """(paths) => paths.map(path => {
  const node = viewer.scene_tree.find(path.split('/').filter(x => x.length));
  let mesh = null;
  node.object.traverse(o => { if (mesh === null && o.isMesh) { mesh = o; } });
  const m = mesh.material;
  return {type: m.type, color: m.color.getHex(), opacity: m.opacity,
          transparent: m.transparent, side: m.side};
})"""


def check_lit_per_vertex_as_sent(page, server) -> None:
    """On this software rasterizer every solid the current scene sent with a Phong material
    (meshcat's) is drawn with a Lambert one (lit per vertex: a third of the frame's CPU),
    with the colour, opacity, transparency and side the server sent."""
    assert page.evaluate("window.dynlab.software.lighting").startswith("per vertex")
    sent = {}
    for message in server.scene.scene.messages():
        command = msgpack.unpackb(message, raw=False, strict_map_key=False)
        if command.get("type") != "set_object":
            continue
        for material in command["object"].get("materials", []):
            if material["type"] == "MeshPhongMaterial":
                sent[command["path"]] = material
    assert len(sent) >= 10  # the pendulum's bodies, ghosts, arrow and floor
    drawn = page.evaluate(_MATERIALS, list(sent))
    for (path, material), shown in zip(sent.items(), drawn, strict=True):
        assert shown["type"] == "MeshLambertMaterial", (path, shown)
        expected = {
            "color": material["color"],
            "opacity": material.get("opacity", 1.0),
            "transparent": bool(material.get("transparent", False)),
            "side": material.get("side", 0),
        }
        assert {k: shown[k] for k in expected} == pytest.approx(expected), path


_READOUT_FIT = """() => {
  const box = document.getElementById('dynlab-readout');
  const outer = box.getBoundingClientRect();
  const rows = Array.from(document.querySelectorAll('#dynlab-quantities tr.dynlab-values'));
  return {scroll: box.scrollWidth, client: box.clientWidth, left: outer.left,
          right: outer.right, rows: rows.length,
          cells: rows.map(r => Array.from(r.children).map(c => {
            const b = c.getBoundingClientRect(); return [b.left, b.right, c.textContent]; }))};
}"""


@pytest.mark.parametrize("size", [(1280, 800), (390, 844)])
def test_the_readout_fits_its_panel_tolerance_column_included(browser, pendulum, size):
    """The readout's table (quantity, simulated, predicted, error, tolerance, verdict) is no
    wider than its box in the side panel (330 px wide at 1280x800; the page's width on a
    phone), so the last column is on screen without scrolling: every number cell of every
    quantity lies inside the box (its border is 1 px: a cell may touch it)."""
    system, _ = pendulum
    page = browser.new_page(viewport={"width": size[0], "height": size[1]})
    try:
        page.goto(pendulum[1].url)
        page.wait_for_function("window.dynlab && window.dynlab.drawn >= 1", timeout=20000)
        fit = page.evaluate(_READOUT_FIT)
    finally:
        page.close()
    assert fit["rows"] == len(system.quantities)
    assert fit["scroll"] <= fit["client"], fit
    for row in fit["cells"]:
        assert len(row) == 4  # simulated, predicted, error, tolerance
        for left, right, text in row:
            assert fit["left"] <= left and right <= fit["right"], (text, fit)


def test_an_update_leaves_the_camera_where_the_user_put_it(registry):
    """What a move sends (the update from one run's scene to the next) holds no command on
    the camera's paths: the page keeps the user's direction of view and frames the new
    run along it. The two runs differ (another length), so the scene's other commands are
    there to be sent."""
    from labs.view.interactive import _KeyedRecorder

    system = registry.get("simple_pendulum")
    shown, new = _KeyedRecorder(), _KeyedRecorder()
    record_run(system, compare.run(system, {"periods": 1.0}), shown)
    record_run(system, compare.run(system, {"periods": 1.0, "length": 1.2}), new)
    paths = [
        msgpack.unpackb(m, raw=False, strict_map_key=False).get("path", "")
        for m in new.update_messages(shown)
    ]
    assert any(path.endswith("/floor") for path in paths) and len(paths) > 10
    assert any(path.startswith("/Cameras") for path, _, _ in new.entries.values())
    assert not [path for path in paths if "Cameras" in path], paths
