"""``dynlab view SYSTEM --interactive``: move a slider, watch the physics answer.

The page is the served view (``labs.view.server.ViewServer``, composed here, not
changed) plus meshcat's own controls (``labs.view.controls``: a slider per parameter,
the duration, a button per integrator, reset) and a readout of every quantity, simulated
against predicted with its error and tolerance.

What happens when a slider moves:

1. The page script sends ``{"type": "set", "name", "value", "token"}`` over the viewer's
   WebSocket (or a script POSTs the same JSON to ``/control``). On the server's event loop
   the message is checked (token, rate, control, range: ``controls.parse_request``) and
   merged into the latest requested settings; a refused message is answered to that page
   alone, with its reason.
2. :class:`Resimulator`, one worker thread, simulates the latest settings with the
   engine's ``compare.run`` (never on the event loop). Settings that arrive while it
   works replace each other: a burst of moves costs one run for the move being simulated
   and one for the last (coalescing).
3. The new run is recorded (``recording.record_run``) into a fresh scene, which becomes
   what a newly opened page receives, and is pushed to every page as ONE message (what
   changed in the scene, the new animation, the readout), so no page ever draws half of
   it. The camera is left where the user put it.
4. A refused setting (``InputError``: out of range, a combination the system's ``check``
   refuses, such as a top that cannot precess steadily there; or ``SimulationFailed``)
   leaves the previous run on screen; every page shows the reason and its sliders return
   to the run shown. The server keeps serving.

Security (one process, no child process, 127.0.0.1, Host restricted, by ViewServer):
every state-changing request carries the run's token; messages are bounded in size and
rate (``controls.RateLimit``); values are range-checked; the callback strings are
constants; the page writes every text with ``textContent``, never as markup.
"""

from __future__ import annotations

import json
import math
import re
import threading
import time
import urllib.parse
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import tornado.web

from labs.engine import compare
from labs.engine.build import check_integrator
from labs.engine.errors import InputError, MeasurementFailed, SimulationFailed
from labs.engine.system import System
from labs.view.controls import (
    RESET,
    ControlTable,
    MalformedMessage,
    RateLimit,
    Request,
    TokenRefused,
    parse_request,
)
from labs.view.page import served_page
from labs.view.recording import Recording, record_run
from labs.view.scene import SceneRecorder, packb
from labs.view.server import ViewServer, host_allowed

#: the most steps one re-simulation may take (a few seconds of RK4 on the dearest model)
MAX_STEPS = 2_000_000
#: what the camera's paths start with: not re-sent on an update (the user's view stays).
#: meshcat's camera is at the scene's root, ``/Cameras/default`` (labs/view/scene.py's
#: set_camera); "/meshcat/Cameras" alone matched none of them, and every move sent the
#: camera back to its default direction before the page framed the new run
CAMERA_PREFIXES = ("/Cameras", "/meshcat/Cameras")


@dataclass(frozen=True)
class Settings:
    """What a run is made from: every parameter's value, the integrator, the duration
    (None: the system's own ``duration(p)``) and the timestep (None: ``timestep(p)``)."""

    values: dict[str, float]
    integrator: str
    duration: float | None = None
    timestep: float | None = None

    def to_json(self) -> dict[str, Any]:
        return {
            "values": dict(self.values),
            "integrator": self.integrator,
            "duration": self.duration,
            "timestep": self.timestep,
        }


def apply_request(
    system: System, settings: Settings, request: Request, defaults: Settings
) -> Settings:
    """``settings`` with ``request`` applied (a checked control message)."""
    control = request.control
    if control.target == "reset":
        return defaults
    if control.target == "integrator":
        return replace(settings, integrator=check_integrator(control.choice))
    if control.target == "duration":
        return replace(settings, duration=float(request.value))
    return replace(settings, values={**settings.values, control.target: float(request.value)})


class Resimulator:
    """One worker thread that runs ``work(settings)`` for the latest submitted settings.

    ``submit`` replaces whatever is waiting (a burst coalesces into its last value) and
    returns at once; the worker takes the waiting settings when it is free. ``pending``
    tells whether newer settings wait behind the run in progress.
    """

    def __init__(self, work: Callable[[Settings], None]) -> None:
        self._work = work
        self._condition = threading.Condition()
        self._waiting: Settings | None = None
        self._stopping = False
        self.busy = False
        self.runs = 0
        self._thread = threading.Thread(target=self._loop, name="dynlab-resimulate", daemon=True)

    def start(self) -> None:
        self._thread.start()

    def submit(self, settings: Settings) -> None:
        with self._condition:
            self._waiting = settings
            self._condition.notify()

    @property
    def pending(self) -> bool:
        with self._condition:
            return self._waiting is not None

    def idle(self) -> bool:
        """Nothing running, nothing waiting."""
        with self._condition:
            return self._waiting is None and not self.busy

    def _loop(self) -> None:
        while True:
            with self._condition:
                while self._waiting is None and not self._stopping:
                    self._condition.wait()
                if self._stopping:
                    return
                settings, self._waiting = self._waiting, None
                self.busy = True
            try:
                self._work(settings)
            finally:
                with self._condition:
                    self.busy = False
                    self.runs += 1

    def stop(self, timeout: float = 30.0) -> None:
        with self._condition:
            self._stopping = True
            self._waiting = None
            self._condition.notify()
        if self._thread.is_alive():
            self._thread.join(timeout)


_UUID = re.compile(rb"[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}")


def _signature(message: bytes) -> bytes:
    """``message`` with its three.js uuids numbered in order of appearance: two objects
    built alike (meshcat gives every geometry and material a fresh uuid) sign alike."""
    seen: dict[bytes, bytes] = {}
    return _UUID.sub(lambda m: seen.setdefault(m.group(0), b"#%d" % len(seen)), message)


class _KeyedRecorder(SceneRecorder):
    """A scene recorder that also keeps each command's path and signature, so that an
    update sends only what changed (:meth:`update_messages`)."""

    def __init__(self) -> None:
        super().__init__()
        self.entries: dict[tuple, tuple[str, bytes, bytes]] = {}

    def record(self, key: tuple, command: object) -> bytes:
        message = super().record(key, command)
        if key[0] == "animation":
            self.entries.pop(key, None)  # last, as in SceneRecorder
            # always sent (update_messages): never compared, so not signed (the largest
            # message, its keyframes, was most of the uuid search's 3 ms a move)
            self.entries[key] = (str(key[1]), b"", message)
            return message
        self.entries[key] = (str(key[1]), _signature(message), message)
        return message

    def update_messages(self, shown: _KeyedRecorder | None) -> list[bytes]:
        """The commands that turn a page showing ``shown``'s scene into this one: a delete
        for each object path no longer drawn, then every command whose signature changed
        (the new animation always), never the camera's (the user's view stays).

        Objects drawn alike are not sent again: meshcat disposes a replaced object, and
        disposing every user of a shader (a whole subtree) makes three.js compile it again
        on the next frame, which costs SwiftShader hundreds of milliseconds.
        """
        before = shown.entries if shown is not None else {}
        gone = sorted(
            {
                path
                for key, (path, _, _) in before.items()
                if key[0] == "object" and key not in self.entries
            }
        )
        messages = [_pack({"type": "delete", "path": path}) for path in gone]
        for key, (path, signature, message) in self.entries.items():
            if path.startswith(CAMERA_PREFIXES):
                continue
            if key[0] != "animation" and key in before and before[key][1] == signature:
                continue
            messages.append(message)
        return messages


def _pack(message: dict) -> bytes:
    """A dynlab message for the page: msgpack, full double precision (the readout's
    numbers and the sliders' values are shown as computed)."""
    return packb(message)


class InteractiveScene:
    """What a newly opened page receives (the server reads ``messages()``): the current
    run's scene, the controls, and the current state for the readout."""

    def __init__(self, scene: SceneRecorder, controls: list[bytes], state: bytes) -> None:
        self.scene, self.controls, self.state = scene, controls, state
        self._lock = threading.Lock()

    def replace(self, scene: SceneRecorder | None = None, state: bytes | None = None) -> None:
        with self._lock:
            self.scene = scene or self.scene
            self.state = state or self.state

    def messages(self) -> list[bytes]:
        with self._lock:
            return self.scene.messages() + self.controls + [self.state]


# ---- the page script (a constant) --------------------------------------------------------

INTERACTIVE_SCRIPT = r"""
(function () {
  var config = JSON.parse(document.getElementById("dynlab-config").textContent);
  var sliders = {};
  config.controls.forEach(function (c) { if (c.kind === "slider") { sliders[c.label] = c; } });
  var style = document.createElement("style");
  // in the page's side panel, under the caption: never over the scene
  style.textContent = "#dynlab-readout { margin: 6px 0; padding: 6px 8px; " +
    "background: #fff; border: 1px solid #ccd; border-radius: 4px; " +
    "color: #222; font: 12px/1.35 system-ui, sans-serif; overflow-x: auto; } " +
    // the table fits the side panel (330 px at 1280x800; the page's width on a phone):
    // each quantity takes two rows, its name and verdict over its four numbers, under
    // abbreviated headers (spelled out in their titles); a name wraps rather than widen
    // the table, and a table still too wide scrolls inside the readout's box
    "#dynlab-quantities { width: 100%; border-collapse: collapse; } " +
    "#dynlab-readout td, #dynlab-readout th { padding: 0 3px; text-align: right; " +
    "white-space: nowrap; } " +
    "#dynlab-readout td.dynlab-name { text-align: left; white-space: normal; " +
    "overflow-wrap: anywhere; padding-top: 3px; } " +
    "#dynlab-readout tr.dynlab-values td { border-bottom: 1px solid #eef; } " +
    "#dynlab-status.dynlab-refused, #dynlab-readout .dynlab-fail { color: #b00; } " +
    "#dynlab-readout .dynlab-pass { color: #070; } " +
    "#dynlab-readout .dynlab-info { color: #666; font-style: italic; }";
  document.head.appendChild(style);
  var panel = document.createElement("div");
  panel.id = "dynlab-readout";
  var status = document.createElement("div");
  status.id = "dynlab-status";
  var run = document.createElement("div");
  run.id = "dynlab-run";
  var table = document.createElement("table");
  table.id = "dynlab-quantities";
  panel.appendChild(status);
  panel.appendChild(run);
  panel.appendChild(table);
  var caption = document.getElementById("dynlab-caption");
  if (caption && caption.parentNode) {
    caption.parentNode.insertBefore(panel, caption.nextSibling);
    if (viewer.gui && viewer.gui.domElement) {  // the sliders next, above the playback bar
      caption.parentNode.insertBefore(viewer.gui.domElement, panel.nextSibling);
    }
  } else {
    document.body.appendChild(panel);
  }
  if (viewer.gui && viewer.gui.closed) { viewer.gui.open(); }  // the controls in sight
  var folders = (viewer.gui && viewer.gui.__folders) || {};
  if (folders.Scene) { folders.Scene.close(); }  // the tree folded: the sliders fit above
  var pending = {};
  var software = drawWithoutMultisampling();
  var dynlab = {state: null, received: 0, drawn: 0, drawnAt: 0, refused: "", sent: 0,
                busy: false, refusals: [], moves: [], sentAt: 0, framesAtSend: 0};
  // each new run's times on this page (performance.now(), ms), for the benchmark
  // (labs/view/benchmark.py): the last message sent, the batch's arrival on the socket,
  // the start and end of applying it, and the two animation frames after it
  viewer.connection.addEventListener("message", function (event) {
    var last = dynlab.moves[dynlab.moves.length - 1];
    if (last && last.arrived === undefined) { last.arrived = event.timeStamp; }
  });
  window.dynlab = dynlab;
  dynlab.software = software;
  // On a software rasterizer (SwiftShader, llvmpipe: a machine or a VM without a GPU
  // driver, headless Chromium) every pixel of every frame is computed on the CPU, and
  // meshcat's renderer multisamples (antialias: true), which multiplies that work: the
  // pendulum's frame at 640x480 took 230-270 ms with it and 123 ms without (SwiftShader,
  // load average 11), and a slider's new view waits for about two frames. There the page
  // swaps in the same renderer without multisampling (the scene, camera and controls
  // stay; three.js uploads the buffers again on the next frame); a GPU keeps meshcat's.
  function drawWithoutMultisampling() {
    var old = viewer.renderer, gl = old.getContext();
    var info = gl.getExtension("WEBGL_debug_renderer_info");
    var name = String(gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER));
    var soft = /swiftshader|llvmpipe|softpipe|software/i.test(name);
    if (!soft || !gl.getContextAttributes().antialias) {
      return {renderer: name, software: soft,
              multisampling: gl.getContextAttributes().antialias};
    }
    var renderer = new old.constructor({antialias: false, alpha: true});
    renderer.shadowMap.enabled = old.shadowMap.enabled;
    renderer.shadowMap.type = old.shadowMap.type;
    renderer.setPixelRatio(old.getPixelRatio());
    var size = {x: 0, y: 0, set: function (x, y) { this.x = x; this.y = y; return this; }};
    old.getSize(size);
    renderer.setSize(size.x, size.y);
    old.domElement.replaceWith(renderer.domElement);
    viewer.renderer = renderer;
    old.dispose();
    viewer.set_dirty();
    return {renderer: name, software: true, multisampling: false};
  }
  // The same machines light each pixel again for every light: meshcat draws every solid
  // with MeshPhongMaterial (lit per pixel by its two point lights, its fill and ambient
  // light), and the pendulum's frame (640x269 canvas, 16 meshes, the floor across most
  // of it) cost 102-126 ms of the browser's CPU so, 37-53 ms with the same colours lit
  // per vertex (MeshLambertMaterial, three.js r132: Gouraud), measured three times each
  // in turn (SwiftShader, load average 20). The picture hardly changes: meshcat keeps
  // three.js's default specular colour (0x111111, a highlight of 7% at most) and the
  // spheres have 441 vertices; the floor's shading and the faint highlights go (a mean
  // difference of 11/255 a channel in the pendulum's view). So on a software rasterizer
  // only, every Phong material the scene receives is drawn as a Lambert copy (colour,
  // opacity, side, emissive: Material.copy), found before the next frame; a GPU keeps
  // meshcat's materials. No light casts a shadow in meshcat's scene (its spot light, the
  // only one that could, is hidden), so there is no shadow pass to cut.
  var perVertex = software.software && MeshCat.THREE && MeshCat.THREE.MeshLambertMaterial;
  software.lighting = perVertex ? "per vertex (MeshLambertMaterial)" : "meshcat's";
  dynlab.relight = Boolean(perVertex);
  function lightPerVertex() {
    dynlab.relight = false;
    viewer.scene.traverse(function (object) {
      var phong = object.material;
      if (!object.isMesh || !phong || !phong.isMeshPhongMaterial) { return; }
      object.material = new perVertex().copy(phong);
      phong.dispose();
    });
  }
  function send(message) {
    message.token = config.token;
    if (viewer.connection && viewer.connection.readyState === 1) {
      viewer.connection.send(JSON.stringify(message));
      dynlab.sent++;
      dynlab.sentAt = performance.now();
      dynlab.framesAtSend = viewer.renderer.info.render.frame;
      dynlab.awaiting = dynlab.sentAt;
    }
  }
  // From a control message sent until the server answers (a new run, a refusal, or
  // MAX_HOLD ms at most), the page draws no frame: the run on screen is the old one, and
  // a software rasterizer's frame (about 150 ms of CPU at load average 10) would both
  // compete with the server's re-simulation for the cores and hold up the new run's
  // batch behind it on the page's one thread. The animation's clock runs on; the first
  // frame after the answer shows the new run, and is drawn even if the next message of
  // a drag has gone out meanwhile (so a drag shows every run that arrives).
  var MAX_HOLD = 1500;
  dynlab.maxHold = MAX_HOLD;
  dynlab.awaiting = 0;
  dynlab.mustDraw = false;
  var render = viewer.render.bind(viewer);
  viewer.render = function () {
    if (!dynlab.mustDraw && dynlab.awaiting &&
        performance.now() - dynlab.awaiting < MAX_HOLD) { return; }
    if (!dynlab.awaiting || performance.now() - dynlab.awaiting >= MAX_HOLD) {
      dynlab.awaiting = 0;
    }
    dynlab.mustDraw = false;
    if (dynlab.relight) { lightPerVertex(); }
    render();
  };
  // a drag fires on every mouse move: send at most one message per MIN_INTERVAL ms, the
  // first at once, the latest value of each slider always (the server's rate bound is
  // twice this page's rate, so a long drag is never refused)
  var MIN_INTERVAL = 34;
  var latest = {};
  var lastSent = -1e9;
  var timer = null;
  function flush() {
    timer = null;
    lastSent = performance.now();
    var values = latest;
    latest = {};
    Object.keys(values).forEach(function (label) {
      send({type: "set", name: label, value: values[label]});
    });
  }
  dynlab.changed = function (label, value) {
    var c = sliders[label];
    if (c === undefined) { return; }
    // dat.GUI rounds to a multiple of the step: bring the value back into the range
    value = Math.min(c.max, Math.max(c.min, Number(value)));
    pending[label] = value;
    latest[label] = value;
    if (timer !== null) { return; }
    var wait = lastSent + MIN_INTERVAL - performance.now();
    if (wait <= 0) { flush(); } else { timer = setTimeout(flush, wait); }
  };
  dynlab.pressed = function (label) {
    if (timer !== null) { clearTimeout(timer); timer = null; }
    if (label === config.reset_label) { latest = {}; pending = {}; } else { flush(); }
    send({type: "press", name: label});
  };
  function showStatus(text, refused) {
    status.textContent = text;
    status.className = refused ? "dynlab-refused" : "";
  }
  function cells(row, texts, tag, classes) {
    texts.forEach(function (text, i) {
      var cell = document.createElement(tag);
      cell.textContent = text;
      if (classes && classes[i]) { cell.className = classes[i]; }
      row.appendChild(cell);
    });
  }
  function number(x) {
    if (x === null || x === undefined) { return "-"; }
    var a = Math.abs(x);
    if (a === 0) { return "0"; }
    return (a !== 0 && (a < 1e-3 || a >= 1e5)) ? x.toExponential(4) : x.toPrecision(6);
  }
  function showRun(state) {
    var s = state.settings;
    run.textContent = "run " + state.run + ": " + s.integrator + ", dt = " +
      number(state.timestep) + " s, " + number(state.duration) + " s simulated in " +
      (1000 * state.wall_time).toFixed(0) + " ms";
    while (table.firstChild) { table.removeChild(table.firstChild); }
    var head = document.createElement("tr");
    cells(head, ["sim.", "pred.", "error", "tol."], "th");
    ["simulated", "predicted", "error (rel: relative)", "tolerance"].forEach(
      function (title, i) { head.children[i].title = title; });
    table.appendChild(head);
    state.quantities.forEach(function (q) {
      var named = document.createElement("tr");
      var unit = q.unit && q.unit !== "1" ? " [" + q.unit + "]" : "";
      var verdict = q.graded === false ? "info" : (q.passed ? "pass" : "FAIL");
      cells(named, [q.name + unit, verdict], "td", ["dynlab-name", q.graded === false ?
            "dynlab-info" : (q.passed ? "dynlab-pass" : "dynlab-fail")]);
      named.firstChild.colSpan = 3;  // the verdict above the tolerance it was judged by
      named.setAttribute("data-quantity", q.name);
      table.appendChild(named);
      var row = document.createElement("tr");
      row.className = "dynlab-values";
      cells(row, [number(q.simulated), number(q.predicted),
                  (q.error === null ? "-" : q.error.toExponential(2)) +
                  (q.error_kind === "relative" ? " rel" : ""),
                  q.tolerance === null ? "-" : q.tolerance.toExponential(2)], "td");
      table.appendChild(row);
    });
    var caption = document.getElementById("dynlab-parameters") ||
      document.querySelector("#dynlab-caption > div:nth-child(2)");
    if (caption && typeof state.parameter_text === "string") {
      caption.textContent = state.parameter_text;
    }
  }
  function showSliders(state, revert) {
    Object.keys(state.sliders).forEach(function (label) {
      var value = state.sliders[label];
      if (!revert && pending[label] !== undefined) {
        if (Math.abs(pending[label] - value) > 1e-12 * Math.max(1, Math.abs(value))) {
          return;  // a newer value of this slider is on its way: leave the user's drag alone
        }
        delete pending[label];
      }
      viewer.set_control_value(label, value, false);
    });
    if (revert) { pending = {}; }
  }
  function applyState(state, drawn, move) {
    dynlab.state = state;
    dynlab.busy = state.busy;
    if (state.refused) {
      dynlab.refused = state.refused;
      showStatus("refused: " + state.refused + " (the run shown is unchanged)", true);
      showSliders(state, !state.more);
      return;
    }
    dynlab.refused = "";
    showStatus(state.busy ? "simulating..." : "", false);
    showRun(state);
    showSliders(state, false);
    if (drawn) {
      dynlab.received = state.run;
      if (move) { move.shown = performance.now(); }
      requestAnimationFrame(function () {
        if (move) { move.frame = performance.now(); }
        requestAnimationFrame(function () {  // the frame with the new run has been painted
          dynlab.drawn = state.run;
          dynlab.drawnAt = performance.now();
          if (move) { move.drawn = dynlab.drawnAt; }
          // a waiting caller (labs/view/benchmark.py), told once: it returns true when done
          if (dynlab.whenDrawn && dynlab.whenDrawn()) { dynlab.whenDrawn = null; }
        });
      });
    }
  }
  var handle = viewer.handle_command.bind(viewer);
  viewer.handle_command = function (cmd) {
    if (cmd.type === "dynlab_batch" || cmd.type === "dynlab_refused" ||
        (cmd.type === "dynlab_state" && !cmd.more)) {
      dynlab.awaiting = 0;  // answered: draw again
      dynlab.mustDraw = true;
    }
    if (cmd.type === "dynlab_batch") {
      var move = {run: cmd.state.run, sent: dynlab.sentAt, handled: performance.now(),
                  server_ms: cmd.state.server_ms, server_cpu_ms: cmd.state.server_cpu_ms,
                  update: cmd.state.update,
                  frames_while_waiting: viewer.renderer.info.render.frame - dynlab.framesAtSend};
      dynlab.moves.push(move);
      if (dynlab.moves.length > 100) { dynlab.moves.shift(); }
      for (var i = 0; i < cmd.messages.length; i++) {
        viewer.handle_command_bytearray(cmd.messages[i]);
      }
      move.applied = performance.now();
      applyState(cmd.state, true, move);
      viewer.set_dirty();
    } else if (cmd.type === "dynlab_state") {
      applyState(cmd, cmd.run > dynlab.received);
    } else if (cmd.type === "dynlab_busy") {
      dynlab.busy = true;
      if (!dynlab.refused) { showStatus("simulating...", false); }
    } else if (cmd.type === "dynlab_refused") {
      dynlab.refused = cmd.reason;
      dynlab.refusals.push(cmd.reason);
      showStatus("refused: " + cmd.reason, true);
    } else {
      handle(cmd);
      if (perVertex && cmd.type === "set_object") { dynlab.relight = true; }
    }
  };
})();
"""


# ---- the server -----------------------------------------------------------------------------


class _ControlPost(tornado.web.RequestHandler):
    """POST /control: the same JSON as a WebSocket control message (for scripts)."""

    def initialize(self, server: InteractiveServer) -> None:
        self.server = server

    def prepare(self) -> None:
        # refused with a status, not an HTTPError: tornado logs an HTTPError's message (a
        # line per request on stderr), and a page can send many
        origin = self.request.headers.get("Origin")
        if not host_allowed(self.request.host):
            self._refuse(403, "foreign Host")
        elif (
            origin is not None
            and urllib.parse.urlsplit(origin).netloc.lower() != self.request.host.lower()
        ):
            self._refuse(403, "foreign Origin")

    def _refuse(self, status: int, reason: str) -> None:
        self.set_status(status)
        self.set_header("Content-Type", "application/json")
        self.finish(json.dumps({"accepted": False, "reason": reason}))

    def set_default_headers(self) -> None:
        self.set_header("X-Content-Type-Options", "nosniff")
        self.set_header("Cache-Control", "no-store")

    def post(self) -> None:
        status, reason = self.server.control(self.request.body, key=None)
        self.set_status(status)
        self.set_header("Content-Type", "application/json")
        self.write(json.dumps({"accepted": status == 202, "reason": reason}))

    def get(self) -> None:
        self._refuse(405, "POST a control message")


class InteractiveServer(ViewServer):
    """The served view of ``system`` with controls that re-simulate it.

    Built from a first run (``result``, a RunResult); ``timestep`` and ``duration`` are
    the command line's (None: the system's own, recomputed for every parameter point).
    ``start()``, ``close()`` and ``serve_until_interrupted()`` are ViewServer's; close
    also stops the worker thread.
    """

    def __init__(
        self,
        system: System,
        result: Any,
        *,
        timestep: float | None = None,
        duration: float | None = None,
    ) -> None:
        self.system = system
        self.defaults = Settings(
            {p.name: float(p.default) for p in system.parameters()},
            system.integrator,
            None,
            timestep,
        )
        settings = Settings(dict(result.parameters), result.integrator, duration, timestep)
        self.table = ControlTable(
            system, settings.values, result.duration, system.duration(system.params())
        )
        self.accepted = settings
        self.requested = settings
        self.run_count = 1
        self.last_result = result
        self._lock = threading.Lock()
        # one bucket for the server (not per connection: 20 sockets were 20 buckets),
        # charged after the token check
        self._rate = RateLimit()
        self._requested_at = time.perf_counter()
        recorder = _KeyedRecorder()
        recording = record_run(system, result, recorder)
        self.scene = InteractiveScene(
            recorder,
            [_pack(c) for c in self.table.commands()],
            _pack(self._state(result, settings)),
        )
        super().__init__(
            self.scene,
            recording.caption,
            recording.system_path,
            handlers=[(r"/control", _ControlPost)],
            on_message=self._socket_message,
        )
        self.recording: Recording = recording
        self.worker = Resimulator(self._simulate)

    # ---- lifecycle
    def start(self, timeout: float = 10.0) -> InteractiveServer:
        # BLAS on one thread for the server's life (compare.one_blas_thread: a re-run's
        # recording is small arrays, which two threads only hand over)
        self._blas = compare.one_blas_thread()
        super().start(timeout)
        self.worker.start()
        return self

    def close(self, timeout: float = 10.0) -> None:
        """Stop the worker (a run in progress gets a moment to finish; the thread is a
        daemon, and a closed server broadcasts nothing), then the server; the BLAS
        threads this process had are given back."""
        self.worker.stop(timeout=min(timeout, 2.0))
        super().close(timeout)
        blas, self._blas = getattr(self, "_blas", None), None
        if blas is not None:
            blas.restore_original_limits()

    def page(self) -> str:
        return served_page(
            self.caption,
            self.system_path,
            self.token,
            extra_script=INTERACTIVE_SCRIPT,
            extra_config={"controls": self.table.to_json(), "reset_label": RESET},
        )

    # ---- requests (on the server's event loop)
    def _socket_message(self, handler: Any, message: str | bytes) -> None:
        status, reason = self.control(message, key=handler)
        if status != 202:
            try:
                handler.write_message(
                    _pack({"type": "dynlab_refused", "reason": reason, "status": status}),
                    binary=True,
                )
            except Exception:  # the page closed meanwhile
                pass

    def control(self, message: str | bytes, *, key: Any) -> tuple[int, str]:
        """Check one control message (from page ``key``, or a POST when None) and hand it
        to the worker: (202, "") when accepted, else an HTTP status and the reason."""
        try:
            request = parse_request(message, self.token, self.table)
        except TokenRefused as error:  # not charged: a foreign page cannot lock the real one out
            return 403, str(error)
        except MalformedMessage as error:  # nor before its token could be read
            return 400, str(error)
        except InputError as error:
            request, refusal = None, str(error)
        except Exception as error:  # every parse error is the sender's: a 400, never a 500
            request, refusal = None, f"malformed control message ({type(error).__name__})"
        limit = self._rate
        if not limit.allow():
            return 429, (
                f"too many control messages: at most {limit.rate:g} a second "
                f"(bursts of {limit.burst:g}) for this server"
            )
        if request is None:
            return 400, refusal
        with self._lock:
            self.requested = apply_request(self.system, self.requested, request, self.defaults)
            self._requested_at = time.perf_counter()
            self.worker.submit(self.requested)
        return 202, ""

    # ---- the worker thread
    def _simulate(self, settings: Settings) -> None:
        marks = {"requested": self._requested_at, "started": time.perf_counter()}
        # and the worker thread's CPU time, which the machine's load does not scale
        cpu = {"started": time.thread_time()}
        self.broadcast([_pack({"type": "dynlab_busy"})])
        try:
            result = run_settings(self.system, settings)
            marks["simulated"] = time.perf_counter()
            cpu["simulated"] = time.thread_time()
            recorder = _KeyedRecorder()
            recording = record_run(self.system, result, recorder)
            marks["recorded"] = time.perf_counter()
            cpu["recorded"] = time.thread_time()
        except (InputError, SimulationFailed, MeasurementFailed) as error:
            self._refuse(str(error))
            return
        except Exception as error:
            self._refuse(f"could not simulate this: {type(error).__name__}: {error}")
            return
        with self._lock:
            self.accepted = settings
            self.run_count += 1
            self.last_result = result
            state = self._state(result, settings)
        packed_state = _pack(state)
        messages = recorder.update_messages(self.scene.scene)
        self.scene.replace(recorder, packed_state)
        self.recording, self.caption = recording, recording.caption
        marks["compared"] = time.perf_counter()
        cpu["compared"] = time.thread_time()
        state["server_ms"] = server_times(marks)
        state["server_cpu_ms"] = {
            stage: 1e3 * (cpu[end] - cpu[start])
            for stage, start, end in (
                ("simulate", "started", "simulated"),
                ("record", "simulated", "recorded"),
                ("diff", "recorded", "compared"),
            )
        }
        state["update"] = {"messages": len(messages), "bytes": sum(map(len, messages))}
        self.broadcast([_pack({"type": "dynlab_batch", "messages": messages, "state": state})])

    def _refuse(self, reason: str) -> None:
        with self._lock:
            more = self.worker.pending
            if not more:
                self.requested = self.accepted
            state = {
                **self._state(self.last_result, self.accepted),
                "refused": reason,
                "more": more,
            }
        self.broadcast([_pack(state)])

    def _state(self, result: Any, settings: Settings) -> dict[str, Any]:
        sliders = {
            self.table.by_target[name].label: float(value)
            for name, value in result.parameters.items()
            if name in self.table.by_target
        }
        sliders[self.table.by_target["duration"].label] = float(result.duration)
        from labs.view.recording import caption_of

        return {
            "type": "dynlab_state",
            "run": self.run_count,
            "busy": False,
            "refused": "",
            "more": False,
            "settings": settings.to_json(),
            "timestep": float(result.timestep),
            "duration": float(result.duration),
            "wall_time": float(result.wall_time),
            "passed": bool(result.passed),
            "quantities": [q.to_json() for q in result.quantities],
            "parameter_text": caption_of(self.system, result.parameters).parameter_text(),
            "sliders": sliders,
        }


def server_times(marks: dict[str, float]) -> dict[str, float]:
    """A move's stages on the server in milliseconds (wall, ``time.perf_counter``): waiting
    for the worker, simulating (``compare.run``), recording the scene, and finding what
    changed and packing it."""
    return {
        "queued": 1e3 * (marks["started"] - marks["requested"]),
        "simulate": 1e3 * (marks["simulated"] - marks["started"]),
        "record": 1e3 * (marks["recorded"] - marks["simulated"]),
        "diff": 1e3 * (marks["compared"] - marks["recorded"]),
    }


def run_settings(system: System, settings: Settings) -> Any:
    """``compare.run`` at ``settings``; refuses (InputError) a run of more than MAX_STEPS."""
    p = system.params(settings.values)
    timestep = settings.timestep if settings.timestep is not None else system.timestep(p)
    duration = settings.duration if settings.duration is not None else system.duration(p)
    if not (math.isfinite(duration / timestep) and duration / timestep <= MAX_STEPS):
        raise InputError(
            f"duration {duration:g} s at timestep {timestep:g} s is "
            f"{duration / timestep:.3g} steps; at most {MAX_STEPS} here"
        )
    return compare.run(
        system,
        settings.values,
        integrator=settings.integrator,
        timestep=settings.timestep,
        duration=settings.duration,
    )


def serve_interactive(
    system: System,
    result: Any,
    *,
    timestep: float | None = None,
    duration: float | None = None,
    open_browser: bool = True,
    block: bool = True,
    announce: bool = True,
    on_ready: Callable[[Any], None] | None = None,
) -> InteractiveServer:
    """Serve ``result``'s view with controls on http://127.0.0.1:<free port>/.

    ``block`` (the CLI's way): serve until Ctrl-C, SIGTERM or the parent's death, then stop
    (worker and server) and return the stopped server; ``block=False`` returns it running:
    call ``close()`` when done. ``on_ready(server)`` is called once it listens.
    """
    server = InteractiveServer(system, result, timestep=timestep, duration=duration)

    def ready() -> None:
        if announce:
            print(f"dynlab view: {server.url}  (interactive; Ctrl-C stops)", flush=True)
        if on_ready is not None:
            on_ready(server)
        if open_browser:
            server.open_browser()

    if block:
        server.serve_until_interrupted(ready)
    else:
        server.start()
        ready()
    return server


def wait_idle(server: InteractiveServer, timeout: float = 30.0) -> bool:
    """Wait until the worker has nothing running or waiting (tests, benchmarks)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if server.worker.idle():
            return True
        time.sleep(0.005)
    return server.worker.idle()


__all__ = [
    "INTERACTIVE_SCRIPT",
    "InteractiveServer",
    "Resimulator",
    "Settings",
    "apply_request",
    "run_settings",
    "serve_interactive",
    "wait_idle",
]
