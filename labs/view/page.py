"""The HTML page around meshcat's viewer: offline (everything inlined) or served.

Both pages are one template (:func:`_page`): a stage with meshcat's canvas (``window.viewer``)
beside a side panel that holds the caption (system, parameters, time, playback speed), a
playback bar (play/pause, one frame back and on, speed, scrub, "fit"; Space and the arrow
keys), the legend (one line per overlay in its colour; arrows are also labelled in the
scene), the plot of the system's main quantity against time with a cursor that follows
the animation (a click seeks), and meshcat's own controls, folded. On a narrow screen
(720 px and less) the panel goes under the stage, so nothing covers the scene; on a
phone's (480 px and less) the caption folds to one line (title, time, speed) with a
"more" toggle for the parameters.

The camera is fitted by the page's script to the run's framing points (the moving bodies,
trails, arrows and ghosts over the whole run, ``labs.view.presentation``) at the canvas's
aspect ratio, with a 30-degree field of view: on load, on every resize, after every
re-simulated run, and on "fit". The animation's clock is the simulated time; the default
playback speed (mixer time scale) comes with the run.

The offline page carries meshcat's ``main.min.js`` and the scene's commands (msgpack,
base64) inline and replays them at load; the served page loads the script from the server
and connects to its WebSocket, which sends the same commands. The caption's time is the
animation's (the largest action time, plus the run's start time) or, in live mode, the
``sim_time`` property the server sets on ``<system path>/clock``; that node's
``parameters`` (text), ``start_time`` and ``view`` (JSON) properties, when set, replace
the caption's parameters, start time, framing, legend and plot (a re-simulated run).
Every string put into the page is HTML-escaped, JSON-encoded or set as text; no script
is built from input.
"""

from __future__ import annotations

import base64
import html
import json
import re
import struct
import zlib
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path as _FilePath

from labs.view._meshcat import VIEWER_SCRIPT
from labs.view.recording import Caption


@lru_cache(maxsize=1)
def viewer_script() -> bytes:
    """meshcat's bundled viewer (three.js and the command handler), about 0.85 MB."""
    return VIEWER_SCRIPT.read_bytes()


_STYLE = """
html, body { margin: 0; height: 100%; overflow: hidden; }
#dynlab-app { display: flex; flex-direction: row; width: 100vw; height: 100vh;
  font: 13px/1.4 system-ui, sans-serif; color: #222; }
#dynlab-stage { position: relative; flex: 1 1 auto; min-width: 0; height: 100%; }
#meshcat-pane { width: 100%; height: 100%; overflow: hidden; }
#dynlab-labels { position: absolute; left: 0; top: 0; width: 100%; height: 100%;
  pointer-events: none; overflow: hidden; }
.dynlab-label { position: absolute; padding: 0 4px; border-radius: 3px; color: #fff;
  font: 600 12px/1.4 system-ui, sans-serif; white-space: nowrap;
  transform: translate(6px, -50%); }
#dynlab-side { flex: 0 0 340px; height: 100%; overflow-y: auto; box-sizing: border-box;
  padding: 8px 10px; background: #f4f5f7; border-left: 1px solid #ccd; }
#dynlab-caption .dynlab-title { font-weight: 600; }
#dynlab-caption .dynlab-note { color: #a33; }
#dynlab-speed-text { color: #145; font-weight: 600; }
#dynlab-fold { display: none; font: 12px system-ui, sans-serif; height: 26px; }
#dynlab-cases { margin: 6px 0 0; }
#dynlab-case { max-width: 100%; }
#dynlab-playback { display: flex; flex-wrap: wrap; gap: 4px; align-items: center;
  margin: 8px 0; }
#dynlab-playback button { font: 13px system-ui, sans-serif; min-width: 34px; height: 28px; }
#dynlab-scrub { flex: 1 1 100%; margin: 2px 0; }
#dynlab-legend { margin: 6px 0; padding: 0; list-style: none; }
#dynlab-legend li { margin: 3px 0; display: flex; gap: 6px; align-items: baseline; }
.dynlab-swatch { flex: 0 0 22px; width: 22px; height: 10px; border-radius: 2px;
  display: inline-block; }
.dynlab-swatch-trail { height: 3px; margin-bottom: 3px; }
.dynlab-swatch-ghost { opacity: 0.45; border: 1px solid #888; }
.dynlab-swatch-ellipsoid { opacity: 0.6; border-radius: 50%; border: 1px solid #888; }
.dynlab-swatch-bodies { background: #889; }
#dynlab-plot svg { width: 100%; height: auto; background: #fff; border: 1px solid #ccd;
  cursor: crosshair; }
#dynlab-plot .dynlab-plot-title { font-weight: 600; margin-top: 6px; }
#dynlab-plot .dynlab-plot-key { font-size: 12px; }
#dynlab-side .dg.main { position: static !important; width: 100% !important; }
@media (max-width: 720px) {
  #dynlab-app { flex-direction: column; }
  #dynlab-stage { flex: 0 0 56vh; height: 56vh; width: 100%; }
  #dynlab-side { flex: 1 1 auto; height: auto; border-left: none; border-top: 1px solid #ccd;
    padding: 4px 8px; font-size: 12px; }
  #dynlab-playback button { height: 32px; min-width: 40px; }
}
@media (max-width: 480px) {
  #dynlab-fold { display: inline-block; }
  /* folded (the default on a phone): the caption is one line, title, time and a toggle */
  #dynlab-side:not(.dynlab-open) #dynlab-caption { display: flex; align-items: center;
    gap: 6px; white-space: nowrap; }
  #dynlab-side:not(.dynlab-open) .dynlab-title { flex: 1 1 auto; min-width: 0;
    overflow: hidden; text-overflow: ellipsis; }
  #dynlab-side:not(.dynlab-open) #dynlab-parameters,
  #dynlab-side:not(.dynlab-open) .dynlab-note,
  #dynlab-side:not(.dynlab-open) .dynlab-title small { display: none; }
  #dynlab-side:not(.dynlab-open) #dynlab-clock-line { flex: 0 0 auto; }
}
"""

#: the page's own script: caption, framing, playback bar, legend, arrow labels, plot. It
#: reads the scene's clock node (``<system>/clock``): ``sim_time`` (live mode),
#: ``parameters``, ``start_time`` and ``view`` (JSON: default speed, framing points, legend,
#: plot; see ``labs.view.presentation``), so a re-simulated run brings its own.
_VIEW_SCRIPT = r"""
(function () {
  var config = JSON.parse(document.getElementById("dynlab-config").textContent);
  var clockPath = config.clock_path.split("/").filter(function (x) { return x.length; });
  var $ = function (id) { return document.getElementById(id); };
  var span = $("dynlab-time"), params = $("dynlab-parameters"), pane = $("meshcat-pane");
  var side = $("dynlab-side"), labels = $("dynlab-labels");
  var THREE = MeshCat.THREE;
  var FOV = 30;  // degrees, vertical: a long lens, little stretching at the edges
  var MARGIN = 0.9;  // the motion fills at most 90 % of the canvas each way
  var dynlab = window.dynlab_view = {view: null, viewText: null, speed: 1, fits: 0,
                                     defaultSpeed: 1, mixer: null};
  // meshcat sizes its canvas to the window; here the canvas is the stage's
  var baseSize = viewer.set_3d_pane_size.bind(viewer);
  viewer.set_3d_pane_size = function () {
    baseSize(Math.max(1, pane.clientWidth), Math.max(1, pane.clientHeight));
    fit();
  };
  if (window.ResizeObserver) {
    new ResizeObserver(function () { viewer.set_3d_pane_size(); }).observe(pane);
  }
  if (viewer.gui && viewer.gui.domElement) {  // meshcat's own controls, folded, in the side
    side.appendChild(viewer.gui.domElement);
    viewer.gui.domElement.style.position = "static";
  }
  function clockNode() {
    var node = viewer.scene_tree;
    for (var i = 0; i < clockPath.length && node; i++) { node = node.children[clockPath[i]]; }
    return node;
  }
  // ---- framing: the camera takes in every framing point, at the canvas's aspect ratio
  function fit() {
    var v = dynlab.view;
    if (!v || !v.frame_points || !v.frame_points.length || !viewer.camera) { return false; }
    var cam = viewer.camera;
    var w = Math.max(1, pane.clientWidth), h = Math.max(1, pane.clientHeight);
    cam.fov = FOV;
    cam.aspect = w / h;
    var tanV = Math.tan(FOV * Math.PI / 360) * MARGIN, tanH = tanV * w / h;
    // the camera's direction (world, z up) from what it looks at: kept, so a user's orbit
    // stays. OrbitControls looks at its target in three.js's world frame, whose (a, b, c)
    // is MuJoCo's (a, -c, b): the camera's parent goes to the origin and the target moves.
    var parent = viewer.scene_tree.find(["Cameras", "default"]).object;
    var eye = new THREE.Vector3(), look = new THREE.Vector3();
    cam.getWorldPosition(eye);
    if (dynlab.fits > 0 && viewer.controls) { look.copy(viewer.controls.target); }
    else { parent.getWorldPosition(look); }
    var d = [eye.x - look.x, -(eye.z - look.z), eye.y - look.y];
    var n = Math.hypot(d[0], d[1], d[2]);
    d = n > 1e-12 ? [d[0] / n, d[1] / n, d[2] / n] : [0.3, -0.86, 0.4];
    var up = Math.abs(d[2]) > 0.999 ? [0, 1, 0] : [0, 0, 1];
    var r = [up[1] * d[2] - up[2] * d[1], up[2] * d[0] - up[0] * d[2], up[0] * d[1] - up[1] * d[0]];
    n = Math.hypot(r[0], r[1], r[2]);
    r = [r[0] / n, r[1] / n, r[2] / n];
    var u = [d[1] * r[2] - d[2] * r[1], d[2] * r[0] - d[0] * r[2], d[0] * r[1] - d[1] * r[0]];
    var pts = v.frame_points;
    var c = [0, 0, 0];
    pts.forEach(function (q) { c[0] += q[0]; c[1] += q[1]; c[2] += q[2]; });
    c = [c[0] / pts.length, c[1] / pts.length, c[2] / pts.length];
    var D = 0;
    for (var iter = 0; iter < 6; iter++) {
      var xs = [], ys = [], zs = [];
      pts.forEach(function (q) {
        var e = [q[0] - c[0], q[1] - c[1], q[2] - c[2]];
        xs.push(e[0] * r[0] + e[1] * r[1] + e[2] * r[2]);
        ys.push(e[0] * u[0] + e[1] * u[1] + e[2] * u[2]);
        zs.push(e[0] * d[0] + e[1] * d[1] + e[2] * d[2]);
      });
      D = 1e-3;
      for (var k = 0; k < xs.length; k++) {
        D = Math.max(D, zs[k] + Math.abs(xs[k]) / tanH, zs[k] + Math.abs(ys[k]) / tanV);
      }
      // centre the projected extent: shift the target across the line of sight
      var lo = [Infinity, Infinity], hi = [-Infinity, -Infinity];
      for (k = 0; k < xs.length; k++) {
        var px = xs[k] / ((D - zs[k]) * tanH), py = ys[k] / ((D - zs[k]) * tanV);
        lo = [Math.min(lo[0], px), Math.min(lo[1], py)];
        hi = [Math.max(hi[0], px), Math.max(hi[1], py)];
      }
      var sx = (lo[0] + hi[0]) / 2 * tanH * D, sy = (lo[1] + hi[1]) / 2 * tanV * D;
      if (Math.abs(sx) + Math.abs(sy) < 1e-9 * D) { break; }
      for (var a = 0; a < 3; a++) { c[a] += sx * r[a] + sy * u[a]; }
    }
    parent.position.set(0, 0, 0);
    parent.updateMatrixWorld(true);
    var e = [c[0] + D * d[0], c[1] + D * d[1], c[2] + D * d[2]];
    cam.position.set(e[0], e[2], -e[1]);  // MuJoCo's (x, y, z) is (x, z, -y) there
    if (viewer.controls) { viewer.controls.target.set(c[0], c[2], -c[1]); }
    cam.near = Math.max(1e-5, D / 200);
    cam.far = D * 200;
    cam.updateProjectionMatrix();
    if (viewer.controls) { viewer.controls.update(); }
    viewer.set_dirty();
    dynlab.fits++;
    return true;
  }
  dynlab.fit = fit;
  // ---- playback
  var animator = viewer.animator;
  var playButton = $("dynlab-play"), scrub = $("dynlab-scrub"), speedSelect = $("dynlab-speed");
  var speedText = $("dynlab-speed-text");
  function animationTime() {
    var actions = animator.actions;
    return actions.length ? Math.max.apply(null, actions.map(function (x) { return x.time; })) : 0;
  }
  function frameStep() { return dynlab.view && dynlab.view.fps ? 1 / dynlab.view.fps : 1 / 30; }
  function speedLabel(s) {
    return Math.abs(s - 1) < 1e-12 ? "true speed" :
      "x" + Number(s.toPrecision(3)) + (s < 1 ? " slow motion" : " fast motion");
  }
  function speeds(base) {  // 1-2-5 ladder around the default, true speed included
    var out = [];
    for (var e = -5; e <= 1; e++) {
      [1, 2, 5].forEach(function (m) {
        var s = Number((m * Math.pow(10, e)).toPrecision(3));
        if (s >= base / 60 && s <= Math.max(2, base * 20)) { out.push(s); }
      });
    }
    if (out.indexOf(base) < 0) { out.push(base); }
    return out.sort(function (x, y) { return x - y; });
  }
  function setSpeed(s) {
    dynlab.speed = s;
    if (animator.mixer) { animator.mixer.timeScale = s; }
    speedSelect.value = String(s);
    speedText.textContent = speedLabel(s);
  }
  dynlab.setSpeed = setSpeed;
  function fillSpeeds(base) {
    while (speedSelect.firstChild) { speedSelect.removeChild(speedSelect.firstChild); }
    speeds(base).forEach(function (s) {
      var o = document.createElement("option");
      o.value = String(s);
      o.textContent = "x" + s + (Math.abs(s - 1) < 1e-12 ? " (true speed)" : "");
      speedSelect.appendChild(o);
    });
  }
  function play() { if (!animator.playing && animator.actions.length) { animator.play(); } }
  function pause() { if (animator.playing) { animator.pause(); } }
  function seek(t) {
    var duration = animator.duration || 0;
    animator.seek(Math.max(0, Math.min(duration, t)));
    animator.display_progress(animationTime());
  }
  function step(frames) { pause(); seek(animationTime() + frames * frameStep()); }
  dynlab.play = play; dynlab.pause = pause; dynlab.seek = seek; dynlab.step = step;
  playButton.addEventListener("click", function () { animator.playing ? pause() : play(); });
  $("dynlab-back").addEventListener("click", function () { step(-1); });
  $("dynlab-forward").addEventListener("click", function () { step(1); });
  $("dynlab-fit").addEventListener("click", function () { fit(); });
  // a phone's folded caption: one line (title, time, speed) until "more" opens it
  var fold = $("dynlab-fold");
  fold.addEventListener("click", function () {
    var open = side.classList.toggle("dynlab-open");
    fold.textContent = open ? "less" : "more";
    fold.setAttribute("aria-expanded", open ? "true" : "false");
  });
  scrub.addEventListener("input", function () { pause(); seek(Number(scrub.value)); });
  speedSelect.addEventListener("change", function () { setSpeed(Number(speedSelect.value)); });
  document.addEventListener("keydown", function (event) {
    var tag = event.target && event.target.tagName;
    if (tag === "INPUT" || tag === "SELECT" || tag === "TEXTAREA") { return; }
    var list = speeds(dynlab.defaultSpeed), i = list.indexOf(dynlab.speed);
    if (event.key === " " || event.code === "Space") {
      animator.playing ? pause() : play();
    } else if (event.key === "ArrowRight") { step(1); }
    else if (event.key === "ArrowLeft") { step(-1); }
    else if (event.key === "ArrowUp" && i >= 0 && i + 1 < list.length) { setSpeed(list[i + 1]); }
    else if (event.key === "ArrowDown" && i > 0) { setSpeed(list[i - 1]); }
    else { return; }
    event.preventDefault();
  });
  // ---- legend and arrow labels
  function showLegend(v) {
    var list = $("dynlab-legend");
    while (list.firstChild) { list.removeChild(list.firstChild); }
    while (labels.firstChild) { labels.removeChild(labels.firstChild); }
    var bodies = document.createElement("li");
    bodies.className = "dynlab-legend-bodies";
    bodies.innerHTML = '<span class="dynlab-swatch dynlab-swatch-bodies"></span>';
    bodies.appendChild(document.createTextNode("solid bodies: the MuJoCo simulation"));
    list.appendChild(bodies);
    dynlab.labels = [];
    (v.legend || []).forEach(function (entry) {
      var li = document.createElement("li");
      li.setAttribute("data-overlay", entry.name);
      var swatch = document.createElement("span");
      swatch.className = "dynlab-swatch dynlab-swatch-" + entry.kind;
      swatch.style.background = entry.colour;
      li.appendChild(swatch);
      li.appendChild(document.createTextNode(entry.text));
      list.appendChild(li);
      if (entry.kind === "arrow") {
        var label = document.createElement("div");
        label.className = "dynlab-label";
        label.setAttribute("data-overlay", entry.name);
        label.style.background = entry.colour;
        label.textContent = entry.name.replace(/_/g, " ");
        labels.appendChild(label);
        dynlab.labels.push({entry: entry, div: label,
                            path: entry.path.split("/").filter(function (x) { return x.length; })});
      }
    });
  }
  var tip = new THREE.Vector3();
  function placeLabels() {
    var w = pane.clientWidth, h = pane.clientHeight;
    (dynlab.labels || []).forEach(function (l) {
      var node = viewer.scene_tree;
      for (var i = 0; i < l.path.length && node; i++) { node = node.children[l.path[i]]; }
      var shown = node && node.object.visible && node.object.scale.z > 1e-5;
      if (shown) {
        node.object.updateWorldMatrix(true, false);
        tip.set(0, 0, 1).applyMatrix4(node.object.matrixWorld).project(viewer.camera);
        shown = tip.z < 1 && Math.abs(tip.x) <= 1 && Math.abs(tip.y) <= 1;
      }
      l.div.style.display = shown ? "block" : "none";
      if (shown) {  // beside the arrow's head, kept inside the canvas
        var x = Math.min((tip.x + 1) / 2 * w, w - l.div.offsetWidth - 8);
        l.div.style.left = Math.max(0, x).toFixed(1) + "px";
        l.div.style.top = ((1 - tip.y) / 2 * h).toFixed(1) + "px";
      }
    });
  }
  // ---- the plot: the system's main quantity against time, a cursor, click to seek
  var SVG = "http://www.w3.org/2000/svg";
  var plotGeometry = null;
  function svg(tag, attributes, parent) {
    var e = document.createElementNS(SVG, tag);
    Object.keys(attributes).forEach(function (k) { e.setAttribute(k, attributes[k]); });
    if (parent) { parent.appendChild(e); }
    return e;
  }
  function niceTicks(lo, hi, count) {  // multiples of 1, 2 or 5 x 10^k inside [lo, hi]
    var raw = (hi - lo) / count, mag = Math.pow(10, Math.floor(Math.log10(raw)));
    var step = [1, 2, 5, 10].map(function (m) { return m * mag; })
      .filter(function (s) { return s >= raw; })[0];
    var ticks = [];
    for (var v = Math.ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step) {
      ticks.push(Math.abs(v) < 1e-9 * step ? 0 : v);
    }
    return {ticks: ticks, step: step};
  }
  function tickText(x, step) {
    var a = Math.max(Math.abs(x), step);
    if (x !== 0 && (a < 1e-3 || a >= 1e5)) { return x.toExponential(1); }
    return x.toFixed(Math.max(0, -Math.floor(Math.log10(step) + 1e-9)));
  }
  function showPlot(v) {
    var box = $("dynlab-plot");
    while (box.firstChild) { box.removeChild(box.firstChild); }
    plotGeometry = null;
    var plot = v.plot;
    if (!plot || !plot.time || plot.time.length < 2) { box.style.display = "none"; return; }
    box.style.display = "block";
    var title = document.createElement("div");
    title.className = "dynlab-plot-title";
    title.textContent = plot.label + (plot.unit ? " [" + plot.unit + "]" : "") +
      " against time t [s]";
    box.appendChild(title);
    var W = 320, H = 170, L = 46, R = 8, T = 8, B = 22;
    var root = svg("svg", {viewBox: "0 0 " + W + " " + H, id: "dynlab-plot-svg"}, box);
    var t = plot.time, t0 = t[0], t1 = t[t.length - 1];
    var lo = Infinity, hi = -Infinity;
    plot.series.forEach(function (s) {
      s.values.forEach(function (y) {
        if (y !== null) { lo = Math.min(lo, y); hi = Math.max(hi, y); }
      });
    });
    if (!(hi > lo)) {  // a constant: a band around it
      var m = isFinite(lo) ? lo : 0;
      lo = m - 1e-9 - Math.abs(m) * 0.05;
      hi = 2 * m - lo;
    }
    var pad = (hi - lo) * 0.06;
    lo -= pad; hi += pad;
    var X = function (x) { return L + (x - t0) / (t1 - t0) * (W - L - R); };
    var Y = function (y) { return T + (hi - y) / (hi - lo) * (H - T - B); };
    svg("rect", {x: L, y: T, width: W - L - R, height: H - T - B, fill: "none",
                 stroke: "#bbb"}, root);
    var yTicks = niceTicks(lo, hi, 4);
    yTicks.ticks.forEach(function (y) {
      svg("line", {x1: L, x2: W - R, y1: Y(y), y2: Y(y), stroke: "#eee"}, root);
      var text = svg("text", {x: L - 3, y: Y(y) + 4, "text-anchor": "end", "font-size": 10}, root);
      text.textContent = tickText(y, yTicks.step);
    });
    var xTicks = niceTicks(t0, t1, 4);
    xTicks.ticks.forEach(function (x) {
      svg("line", {x1: X(x), x2: X(x), y1: H - B, y2: H - B + 3, stroke: "#888"}, root);
      var text = svg("text", {x: X(x), y: H - 6, "font-size": 10, "text-anchor": "middle"}, root);
      text.textContent = tickText(x, xTicks.step);
    });

    plot.series.forEach(function (s) {
      var d = "", pen = false;
      for (var k = 0; k < t.length; k++) {
        var y = s.values[k];
        if (y === null) { pen = false; continue; }
        d += (pen ? "L" : "M") + X(t[k]).toFixed(2) + " " + Y(y).toFixed(2);
        pen = true;
      }
      var attrs = {d: d, fill: "none", stroke: s.colour, "stroke-width": 1.6,
                   "data-series": s.name};
      if (s.dashed) { attrs["stroke-dasharray"] = "5 3"; }
      svg("path", attrs, root);
    });
    var cursor = svg("line", {id: "dynlab-cursor", x1: L, x2: L, y1: T, y2: H - B,
                              stroke: "#111", "stroke-width": 1.2}, root);
    var key = document.createElement("div");
    key.className = "dynlab-plot-key";
    plot.series.forEach(function (s) {
      var item = document.createElement("span");
      item.style.marginRight = "10px";
      item.innerHTML = '<span class="dynlab-swatch dynlab-swatch-trail"></span> ';
      item.firstChild.style.background = s.colour;
      item.appendChild(document.createTextNode(s.name + (s.dashed ? " (dashed)" : "")));
      key.appendChild(item);
    });
    box.appendChild(key);
    plotGeometry = {root: root, cursor: cursor, X: X, t0: t0, t1: t1, L: L, R: R, W: W};
    root.addEventListener("click", function (event) {
      var rect = root.getBoundingClientRect();
      var x = (event.clientX - rect.left) / rect.width * W;
      var time = t0 + (x - L) / (W - L - R) * (t1 - t0);
      pause();
      seek(time - config.start_time);
    });
  }
  function moveCursor(t) {
    if (!plotGeometry) { return; }
    var g = plotGeometry, x = g.X(Math.max(g.t0, Math.min(g.t1, t)));
    g.cursor.setAttribute("x1", x.toFixed(2));
    g.cursor.setAttribute("x2", x.toFixed(2));
    dynlab.cursorTime = Math.max(g.t0, Math.min(g.t1, t));
  }
  // ---- a new view (the page's first, or a re-simulated run's)
  function showView(text) {
    var v;
    try { v = JSON.parse(text); } catch (error) { return; }
    var first = dynlab.view === null;
    dynlab.view = v;
    dynlab.viewText = text;
    if (first || v.time_scale !== dynlab.defaultSpeed) {
      dynlab.defaultSpeed = v.time_scale;
      fillSpeeds(v.time_scale);
      setSpeed(v.time_scale);
    }
    scrub.max = String(v.duration);
    scrub.step = String(1 / v.fps);
    showLegend(v);
    showPlot(v);
    fit();
  }
  function tick() {
    var node = clockNode();
    var live = node && typeof node.object.sim_time === "number" ? node.object.sim_time : null;
    if (node && typeof node.object.parameters === "string"
        && params.textContent !== node.object.parameters) {
      params.textContent = node.object.parameters;  // text, never markup
    }
    if (node && typeof node.object.start_time === "number") {
      config.start_time = node.object.start_time;
    }
    if (node && typeof node.object.view === "string" && node.object.view !== dynlab.viewText) {
      showView(node.object.view);
    }
    if (animator.mixer !== dynlab.mixer) {  // meshcat makes a new mixer for each animation
      dynlab.mixer = animator.mixer;
      animator.mixer.timeScale = dynlab.speed;
    }
    var t = live !== null ? live : config.start_time + animationTime();
    span.textContent = t.toFixed(3);
    playButton.textContent = animator.playing ? "\u275a\u275a" : "\u25b6";
    playButton.title = animator.playing ? "pause (Space)" : "play (Space)";
    if (document.activeElement !== scrub) { scrub.value = String(animationTime()); }
    moveCursor(t);
    placeLabels();
    requestAnimationFrame(tick);
  }
  requestAnimationFrame(tick);
})();
"""


def _caption_html(caption: Caption) -> str:
    note = f'<div class="dynlab-note" id="dynlab-note">{html.escape(caption.note)}</div>'
    if not caption.note:
        note = '<div class="dynlab-note" id="dynlab-note"></div>'

    return (
        f'<div id="dynlab-caption"><div class="dynlab-title">{html.escape(caption.title)}'
        f" <small>({html.escape(caption.system)}, section {html.escape(caption.section)})"
        f'</small></div><div id="dynlab-parameters">'
        f"{html.escape(caption.parameter_text())}</div>"
        f'<div id="dynlab-clock-line">t = <span id="dynlab-time">0.000</span> s, '
        f'<span id="dynlab-speed-text">true speed</span></div>{note}'
        '<button id="dynlab-fold" aria-expanded="false" aria-controls="dynlab-parameters" '
        'title="show or hide the parameters">more</button></div>'
    )


_SIDE_HTML = """<div id="dynlab-playback">
<button id="dynlab-back" title="one frame back (Left arrow)">&#9664;&#9646;</button>
<button id="dynlab-play" title="play / pause (Space)">&#9654;</button>
<button id="dynlab-forward" title="one frame on (Right arrow)">&#9646;&#9654;</button>
<label>speed <select id="dynlab-speed" title="playback speed (Up / Down arrows)"></select></label>
<button id="dynlab-fit" title="frame the whole motion">fit</button>
<input id="dynlab-scrub" type="range" min="0" max="1" step="0.001" value="0"
  aria-label="animation time">
</div>
<ul id="dynlab-legend"></ul>
<div id="dynlab-plot"></div>"""


def _config_json(caption: Caption, system_path: str, extra: dict | None = None) -> str:
    config = {
        "system": caption.system,
        "start_time": caption.start_time,
        "clock_path": f"{system_path}/clock",
    }
    config.update(extra or {})
    # JSON inside <script type="application/json">: "<" escaped so no tag can close it
    return json.dumps(config).replace("<", "\\u003c")


def _page(
    caption: Caption,
    system_path: str,
    viewer_tag: str,
    start_script: str,
    extra_config: dict | None = None,
    assets: dict[str, str] | None = None,
) -> str:
    """The one page template: the stage (meshcat's canvas and the arrow labels) beside a
    side panel (caption, playback bar, legend, plot, meshcat's folded controls), which
    moves under the stage on a narrow screen; ``viewer_tag`` brings meshcat's script.

    The page's own style and script are inlined, or with ``assets`` (role -> escaped URL,
    :data:`SHARED_ASSETS`' roles) linked from shared copies; the linked script runs where
    the inline one stood: after the viewer is made, before ``start_script``."""
    if assets:
        style = f'<link rel="stylesheet" href="{assets["style"]}">'
        own_script = f'</script>\n<script src="{assets["script"]}"></script>\n<script>'
    else:
        style, own_script = f"<style>{_STYLE}</style>", _VIEW_SCRIPT
    menu = ""
    cases = (extra_config or {}).get("cases")
    if cases:
        chosen = int((extra_config or {}).get("chosen", 0))
        options = "".join(
            f'<option value="{i}"{" selected" if i == chosen else ""}>'
            f"{i + 1}: {html.escape(c['label'])}</option>"
            for i, c in enumerate(cases)
        )
        menu = (
            '<div id="dynlab-cases"><label>case <select id="dynlab-case" '
            f'title="which case of the run the scene shows">{options}</select></label></div>'
        )
    return f"""<!DOCTYPE html>
<html>
<head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{html.escape(caption.title)} - dynlab</title>
{style}</head>
<body>
<div id="dynlab-app">
<div id="dynlab-stage"><div id="meshcat-pane"></div><div id="dynlab-labels"></div></div>
<div id="dynlab-side">
{_caption_html(caption)}
{menu}
{_SIDE_HTML}
</div>
</div>
<script type="application/json" id="dynlab-config">{
        _config_json(caption, system_path, extra_config)
    }</script>
{viewer_tag}
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
window.viewer = viewer;
{own_script}
{start_script}
</script>
</body>
</html>
"""


_UUID = re.compile(rb"[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}")


def numbered_uuids(messages: list[bytes]) -> list[bytes]:
    """``messages`` with meshcat's time-based uuid1s replaced by ``00000000-...-<n>`` in
    order of first appearance, the same uuid getting the same number in every message.

    meshcat gives each geometry and material a fresh uuid1 (from the clock), which made
    two pages of the same run differ; a uuid is a msgpack string of fixed length, so the
    substitution keeps every message valid. The same run now writes the same page.
    """
    seen: dict[bytes, bytes] = {}

    def number(match: re.Match) -> bytes:
        return seen.setdefault(match.group(0), b"00000000-0000-4000-8000-%012x" % len(seen))

    return [_UUID.sub(number, message) for message in messages]


@dataclass(frozen=True)
class CaseChoice:
    """One case the offline page offers: its label, its caption's note and its scene."""

    label: str
    note: str
    messages: list[bytes]


def offline_page(
    caption: Caption,
    system_path: str,
    messages: list[bytes],
    *,
    viewer_src: str | None = None,
    choices: list[CaseChoice] | None = None,
    chosen: int = 0,
) -> str:
    """A self-contained page: viewer script and scene commands inline, no server needed.

    ``viewer_src``: instead of inlining meshcat's script (0.85 MB), load it from this
    relative URL (the report's pages share one copy of it beside them).

    ``choices``: the cases the page offers in a "case" menu (each case's whole scene
    inline, so the page grows by each case's scene); ``chosen`` (0-based) is shown first
    and ``messages`` is then ignored. Choosing another case deletes the system's scene
    tree and replays that case's commands: its own framing, legend and plot come with it.
    """
    if choices:
        if not 0 <= chosen < len(choices):
            raise ValueError(f"chosen = {chosen}: the page offers {len(choices)} cases")
        every = numbered_uuids([m for c in choices for m in c.messages])
        cases, start = [], 0
        for choice in choices:
            cases.append(every[start : start + len(choice.messages)])
            start += len(choice.messages)
        messages = cases[chosen]
    else:
        messages = numbered_uuids(messages)
        cases = [messages]
    if viewer_src is not None:
        viewer_tag = f'<script src="{html.escape(viewer_src, quote=True)}"></script>'
    else:
        script = viewer_script().decode("utf-8")
        if "</script" in script.lower():  # pragma: no cover - meshcat's bundle has none
            raise ValueError("meshcat's viewer script cannot be inlined")
        viewer_tag = f"<script>{script}</script>"
    encoded = json.dumps([[base64.b64encode(m).decode("ascii") for m in c] for c in cases])
    start = f"""(function () {{
  var cases = {encoded};
  var config = JSON.parse(document.getElementById("dynlab-config").textContent);
  function replay(commands) {{
    for (var i = 0; i < commands.length; i++) {{
      var raw = atob(commands[i]);
      var bytes = new Uint8Array(raw.length);
      for (var k = 0; k < raw.length; k++) {{ bytes[k] = raw.charCodeAt(k); }}
      viewer.handle_command_bytearray(bytes);
    }}
  }}
  var choose = document.getElementById("dynlab-case");
  if (choose && config.cases) {{
    choose.addEventListener("change", function () {{
      var i = Number(choose.value);
      viewer.handle_command({{type: "delete", path: config.clock_path.slice(0, -"/clock".length)}});
      replay(cases[i]);
      var note = document.getElementById("dynlab-note");
      if (note) {{ note.textContent = config.cases[i].note; }}
      window.dynlab_case = i;
    }});
  }}
  replay(cases[config.cases ? config.chosen : 0]);
  window.dynlab_case = config.cases ? config.chosen : 0;
  window.dynlab_loaded = true;
}})();"""
    extra = None
    if choices:
        extra = {
            "cases": [{"label": c.label, "note": c.note} for c in choices],
            "chosen": chosen,
        }
    return _page(caption, system_path, viewer_tag, start, extra)


def served_page(
    caption: Caption,
    system_path: str,
    token: str,
    *,
    extra_script: str = "",
    extra_config: dict | None = None,
) -> str:
    """The page a server sends: the viewer script by URL, the scene over its WebSocket.

    ``token`` is the run's secret for state-changing requests (none yet; controls will
    send it back); it is random, URL-safe, and JSON-encoded into the page.

    Hook for interactive pages (``labs.view.interactive``): ``extra_script`` (a constant
    script, never built from input) runs after the viewer connects; ``extra_config`` is
    JSON-encoded into the page's config beside the token.
    """
    start = """(function () {
  var ws = "ws://" + location.host + "/ws";
  viewer.connect(ws);
  viewer.connection.addEventListener("open", function () { window.dynlab_connected = true; });
})();"""
    return _page(
        caption,
        system_path,
        '<script src="/static/main.min.js"></script>',
        start + extra_script,
        {**(extra_config or {}), "token": token},
    )


# ---- a folder of pages (the validation report): shared assets, the scene deflated --------

#: the files :func:`write_shared_assets` writes, by role (names inside the assets folder)
SHARED_ASSETS = {
    "viewer": "meshcat-viewer.min.js",
    "script": "dynlab-view.js",
    "style": "dynlab-view.css",
}


def write_shared_assets(folder: _FilePath) -> None:
    """Write meshcat's viewer script (0.85 MB), this page's own script and its style sheet
    into ``folder``, once, for every :func:`shared_assets_page` that links them."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / SHARED_ASSETS["viewer"]).write_bytes(viewer_script())
    (folder / SHARED_ASSETS["script"]).write_text(_VIEW_SCRIPT, encoding="utf-8")
    (folder / SHARED_ASSETS["style"]).write_text(_STYLE, encoding="utf-8")


def _packed(messages: list[bytes]) -> str:
    """The commands as one zlib stream (each a 4-byte little-endian length and its
    msgpack), base64: meshcat's commands repeat their structure (a hoop's 37 capsules are
    37 near-identical objects), so the scene deflates to a fifth of its msgpack."""
    blob = b"".join(struct.pack("<I", len(m)) + m for m in numbered_uuids(messages))
    return base64.b64encode(zlib.compress(blob, 9)).decode("ascii")


def shared_assets_page(
    caption: Caption, system_path: str, messages: list[bytes], *, assets: str
) -> str:
    """The offline page for a folder of pages: the same page as :func:`offline_page`, but
    meshcat's script, the page's script and its style come from the shared copies at the
    relative URL ``assets`` (:func:`write_shared_assets`), and the scene is inlined
    deflated (:func:`_packed`), inflated at load by the browser's DecompressionStream
    (Chromium 80, Firefox 113, Safari 16.4) before it is replayed; ``window.dynlab_loaded``
    is set once every command is handled."""
    base = assets.rstrip("/") + "/"
    links = {role: html.escape(base + name, quote=True) for role, name in SHARED_ASSETS.items()}
    start = f"""(function () {{
  var packed = "{_packed(messages)}";
  if (typeof DecompressionStream === "undefined") {{
    document.getElementById("dynlab-caption").textContent = "This browser cannot " +
      "inflate the scene (no DecompressionStream): open the page in a recent one.";
    return;
  }}
  var raw = atob(packed), bytes = new Uint8Array(raw.length);
  for (var k = 0; k < raw.length; k++) {{ bytes[k] = raw.charCodeAt(k); }}
  var inflated = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("deflate"));
  new Response(inflated).arrayBuffer().then(function (buffer) {{
    var data = new Uint8Array(buffer), lengths = new DataView(buffer), at = 0;
    while (at + 4 <= data.length) {{
      var size = lengths.getUint32(at, true);
      viewer.handle_command_bytearray(data.slice(at + 4, at + 4 + size));
      at += 4 + size;
    }}
    window.dynlab_loaded = true;
  }});
}})();"""
    viewer_tag = f'<script src="{links["viewer"]}"></script>'
    return _page(caption, system_path, viewer_tag, start, assets=links)
