"""The HTML page around meshcat's viewer: offline (everything inlined) or served.

Both pages create ``window.viewer`` (meshcat's Viewer) and a caption (system, parameters,
time). The offline page carries meshcat's ``main.min.js`` and the scene's commands
(msgpack, base64) inline and replays them at load; the served page loads the script
from the server and connects to its WebSocket, which sends the same commands.

The caption's time is the animation's (the largest action time, plus the run's start
time) or, in live mode, the ``sim_time`` property the server sets on
``<system path>/clock``; that node's ``parameters`` (text) and ``start_time`` properties,
when set, replace the caption's parameters and start time (a re-simulated run). Every
string put into the page is HTML-escaped or JSON-encoded; no script is built from input.
"""

from __future__ import annotations

import base64
import html
import json
import re
from functools import lru_cache

from labs.view._meshcat import VIEWER_SCRIPT
from labs.view.recording import Caption


@lru_cache(maxsize=1)
def viewer_script() -> bytes:
    """meshcat's bundled viewer (three.js and the command handler), about 0.85 MB."""
    return VIEWER_SCRIPT.read_bytes()


_STYLE = """
body { margin: 0; }
#meshcat-pane { width: 100vw; height: 100vh; overflow: hidden; }
#dynlab-caption { position: absolute; left: 10px; top: 10px; padding: 6px 10px;
  background: rgba(255, 255, 255, 0.82); border-radius: 4px; color: #222;
  font: 13px/1.4 system-ui, sans-serif; max-width: 55vw; pointer-events: none; }
#dynlab-caption .dynlab-title { font-weight: 600; }
#dynlab-caption .dynlab-note { color: #a33; }
"""

_CAPTION_SCRIPT = """
(function () {
  var config = JSON.parse(document.getElementById("dynlab-config").textContent);
  var clockPath = config.clock_path.split("/").filter(function (x) { return x.length; });
  var span = document.getElementById("dynlab-time");
  var params = document.getElementById("dynlab-parameters");
  function clockNode() {
    var node = viewer.scene_tree;
    for (var i = 0; i < clockPath.length && node; i++) { node = node.children[clockPath[i]]; }
    return node;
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
    var t;
    if (live !== null) {
      t = live;
    } else {
      var actions = viewer.animator.actions;
      t = config.start_time;
      if (actions.length) {
        t += Math.max.apply(null, actions.map(function (a) { return a.time; }));
      }
    }
    span.textContent = t.toFixed(3);
    requestAnimationFrame(tick);
  }
  requestAnimationFrame(tick);
})();
"""


def _caption_html(caption: Caption) -> str:
    note = f'<div class="dynlab-note">{html.escape(caption.note)}</div>' if caption.note else ""
    return (
        f'<div id="dynlab-caption"><div class="dynlab-title">{html.escape(caption.title)}'
        f" <small>({html.escape(caption.system)}, section {html.escape(caption.section)})"
        f'</small></div><div id="dynlab-parameters">'
        f"{html.escape(caption.parameter_text())}</div>"
        f'<div>t = <span id="dynlab-time">0.000</span> s</div>{note}</div>'
    )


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
) -> str:
    return f"""<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>{html.escape(caption.title)} - dynlab</title>
<style>{_STYLE}</style></head>
<body>
<div id="meshcat-pane"></div>
{_caption_html(caption)}
<script type="application/json" id="dynlab-config">{
        _config_json(caption, system_path, extra_config)
    }</script>
{viewer_tag}
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
window.viewer = viewer;
{start_script}
{_CAPTION_SCRIPT}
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


def offline_page(
    caption: Caption, system_path: str, messages: list[bytes], *, viewer_src: str | None = None
) -> str:
    """A self-contained page: viewer script and scene commands inline, no server needed.

    ``viewer_src``: instead of inlining meshcat's script (0.85 MB), load it from this
    relative URL (the report's pages share one copy of it beside them).
    """
    messages = numbered_uuids(messages)
    if viewer_src is not None:
        viewer_tag = f'<script src="{html.escape(viewer_src, quote=True)}"></script>'
    else:
        script = viewer_script().decode("utf-8")
        if "</script" in script.lower():  # pragma: no cover - meshcat's bundle has none
            raise ValueError("meshcat's viewer script cannot be inlined")
        viewer_tag = f"<script>{script}</script>"
    encoded = json.dumps([base64.b64encode(m).decode("ascii") for m in messages])
    start = f"""(function () {{
  var commands = {encoded};
  for (var i = 0; i < commands.length; i++) {{
    var raw = atob(commands[i]);
    var bytes = new Uint8Array(raw.length);
    for (var k = 0; k < raw.length; k++) {{ bytes[k] = raw.charCodeAt(k); }}
    viewer.handle_command_bytearray(bytes);
  }}
  window.dynlab_loaded = true;
}})();"""
    return _page(caption, system_path, viewer_tag, start)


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
