"""Benchmark of the interactive page: slider moved -> new view drawn, in a real browser.

``python -m labs.view.benchmark [SYSTEM] [--moves N]`` (or :func:`slider_latency` from
``dynlab bench``). Serves ``SYSTEM`` (default the simple pendulum) interactively in this
process, opens it in Debian's headless Chromium (Playwright, ``executable_path``), and
moves one slider N times (default 20), one move at a time: set the slider's number box
and dispatch its ``change`` event, as a user's edit does. Each latency is measured in the
page, from just before the move to the second animation frame after the new run's
message was applied (the frame that shows it has been painted). A benchmark, not a test:
the figure depends on the machine and its load. It needs Playwright and /usr/bin/chromium.

Where the time goes (:data:`STAGES`): the server times its stages (waiting for the worker,
simulating, recording, finding what changed) and sends them in the new run's batch; the
page marks the message sent, the batch's arrival, its application and the two frames
after it. Each side is timed on its own clock, and the median of each stage is reported,
with the CPU time a move costs this process (the server) and the browser's processes, from
/proc: that figure the machine's load does not scale. The server's stages also carry the
worker thread's CPU time (``server_cpu_ms``), and after the moves one frame of the page is
drawn alone, back to back and finished (:func:`frame_cost`: its wall and the browser's CPU
time): the rendering's share, which on a GPU is about a millisecond and on a software
rasterizer (headless Chromium's SwiftShader) is computed pixel by pixel on the CPU.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from typing import Any

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]

#: one move, timed in the page: the returned figure is milliseconds to the painted frame
_MOVE = """async (args) => {
  const controller = viewer.gui_controllers[args.label];
  const input = controller.domElement.parentElement.querySelector('input');
  const before = window.dynlab.drawn;
  const start = performance.now();
  input.value = String(args.value);
  input.dispatchEvent(new Event('change'));
  // called back by the page when the new run's frame is painted: no polling, which
  // would wake the page's thread every few milliseconds and compete with the drawing
  await new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error('no new view drawn')), args.timeout_ms);
    window.dynlab.whenDrawn = () => {
      if (window.dynlab.drawn > before) { clearTimeout(timer); resolve(); return true; }
      return false;
    };
  });
  return {ms: window.dynlab.drawnAt - start, run: window.dynlab.drawn,
          refused: window.dynlab.refused};
}"""


def slider_latency(
    system_name: str = "simple_pendulum",
    *,
    moves: int = 20,
    parameter: str | None = None,
    values: list[float] | None = None,
    timeout: float = 30.0,
) -> dict[str, Any]:
    """Milliseconds from a slider move to the new view drawn, over ``moves`` moves.

    ``parameter`` (default the system's first) takes ``values`` in turn (default: its
    default times 0.8, 0.9, 1.1 and 1.2, kept in range). Returns the median, the worst,
    every latency, and the simulation's own wall time per run (``compare.run``).
    """
    from playwright.sync_api import sync_playwright

    from labs.catalog import registry
    from labs.engine import compare
    from labs.view.interactive import serve_interactive, wait_idle

    system = registry().get(system_name)
    declared = {p.name: p for p in system.parameters()}
    parameter = parameter or next(iter(declared))
    spec = declared[parameter]
    if values is None:
        values = [min(spec.max, max(spec.min, spec.default * f)) for f in (0.8, 0.9, 1.1, 1.2)]
    server = serve_interactive(
        system, compare.run(system), open_browser=False, block=False, announce=False
    )
    label = server.table.by_target[parameter].label
    latencies, simulated = [], []
    try:
        with sync_playwright() as playwright:
            browser = playwright.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
            try:
                page = browser.new_page(viewport={"width": 640, "height": 480})
                page.goto(server.url)
                page.wait_for_function(
                    "window.dynlab && window.dynlab.state !== null", timeout=timeout * 1000
                )
                # the browser's CPU while it only plays the animation, for comparison
                playing = descendants_cpu()
                page.wait_for_timeout(2000)
                playing = (descendants_cpu() - playing) / 2.0
                own, browser_cpu = time.process_time(), descendants_cpu()
                for i in range(moves):
                    out = page.evaluate(
                        _MOVE,
                        {
                            "label": label,
                            "value": values[i % len(values)],
                            "timeout_ms": timeout * 1000,
                        },
                    )
                    if out["refused"]:
                        raise RuntimeError(f"move {i} refused: {out['refused']}")
                    latencies.append(float(out["ms"]))
                    wait_idle(server, timeout)
                    simulated.append(1e3 * float(server.last_result.wall_time))
                own, browser_cpu = time.process_time() - own, descendants_cpu() - browser_cpu
                breakdown = page.evaluate(f"window.dynlab.moves.slice(-{moves})")
                frame = frame_cost(page)
            finally:
                browser.close()
    finally:
        server.close()
    return {
        "system": system.name,
        "parameter": parameter,
        "moves": moves,
        "median_ms": statistics.median(latencies),
        "worst_ms": max(latencies),
        "latencies_ms": latencies,
        "simulation_median_ms": statistics.median(simulated),
        "target_ms": 250.0,
        "stages_median_ms": stages(breakdown),
        # the worker thread's CPU time in each server stage (time.thread_time)
        "server_cpu_median_ms": {
            key: statistics.median(m["server_cpu_ms"][key] for m in breakdown)
            for key in ("simulate", "record", "diff")
        },
        "frame_cost": frame,
        # CPU time per move, which the machine's load does not scale: this process (the
        # server's threads, and Playwright's client) and the browser's processes (with
        # Playwright's driver), over the moves and the waits between them
        "cpu_per_move_ms": {"server": 1e3 * own / moves, "browser": 1e3 * browser_cpu / moves},
        "browser_cpu_playing_ms_per_s": 1e3 * playing,
        "load_average": os.getloadavg()[0],
        "update_median": {
            key: statistics.median(m["update"][key] for m in breakdown)
            for key in ("messages", "bytes")
        },
    }


#: draws the page's scene ``n`` times, each finished (a one-pixel read waits for it)
_FRAMES = """(n) => {
  const renderer = viewer.renderer, gl = renderer.getContext(), pixel = new Uint8Array(4);
  const draw = () => {
    renderer.render(viewer.scene, viewer.camera);
    gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
  };
  draw();
  const start = performance.now();
  for (let i = 0; i < n; i++) { draw(); }
  return (performance.now() - start) / n;
}"""


def frame_cost(page: Any, frames: int = 10) -> dict[str, Any]:
    """What one frame of the page's scene costs to draw, apart from everything else a move
    does: the wall time in the page and the browser's CPU time (from /proc) per frame over
    ``frames`` frames drawn back to back, the animation paused; with the rasterizer's name
    and the page's lighting (a GPU draws this scene in about a millisecond; a software
    rasterizer computes every pixel on the CPU)."""
    page.evaluate("viewer.animator.pause()")
    cpu = descendants_cpu()
    wall = page.evaluate(_FRAMES, frames)
    cpu = descendants_cpu() - cpu
    software = page.evaluate("window.dynlab.software")
    size = page.evaluate("[viewer.renderer.domElement.width, viewer.renderer.domElement.height]")
    return {
        "wall_ms": wall,
        "cpu_ms": 1e3 * cpu / (frames + 1),
        "renderer": software["renderer"],
        "lighting": software.get("lighting", ""),
        "canvas": size,
    }


def descendants_cpu() -> float:
    """CPU seconds (user + system) used so far by this process's descendants that are
    still running (the browser's processes), from Linux's /proc; 0 elsewhere."""
    if not os.path.isdir("/proc"):
        return 0.0
    parents: dict[int, int] = {}
    times: dict[int, float] = {}
    tick = os.sysconf("SC_CLK_TCK")
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as stream:
                fields = stream.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        # after the command: state, ppid, ..., utime (14th field) and stime (15th)
        parents[int(entry)] = int(fields[1])
        times[int(entry)] = (int(fields[11]) + int(fields[12])) / tick
    mine, found = {os.getpid()}, True
    while found:
        found = False
        for pid, parent in parents.items():
            if parent in mine and pid not in mine:
                mine.add(pid)
                found = True
    return sum(times[pid] for pid in mine if pid != os.getpid())


#: a move's stages, in order: (name, what it is)
STAGES = (
    ("queued", "server: the message received, waiting for the worker"),
    ("simulate", "server: compare.run at the new settings"),
    ("record", "server: the run recorded into a scene (keyframes, overlays, plot)"),
    ("diff", "server: what changed found and packed"),
    ("transfer", "the request, the event loop and the batch on the socket"),
    ("decode", "page: waiting for the main thread, and the batch's msgpack decoded"),
    ("apply", "page: the changed commands applied (three.js objects, the animation)"),
    ("readout", "page: the readout and sliders"),
    ("next_frame", "page: until the next animation frame starts"),
    ("frame", "page: that frame drawn (the new run's first)"),
)


def stages(moves: list[dict[str, Any]]) -> dict[str, float]:
    """The median of each of :data:`STAGES` over ``moves`` (the page's marks and the
    server's times each move's batch carried), in ms. The page's and the server's clocks
    are not compared: ``transfer`` is the page's round trip (sent to arrived) less the
    server's total."""
    rows = []
    for m in moves:
        server = m["server_ms"]
        row = dict(server)
        row["transfer"] = (m["arrived"] - m["sent"]) - sum(server.values())
        row["decode"] = m["handled"] - m["arrived"]
        row["apply"] = m["applied"] - m["handled"]
        row["readout"] = m["shown"] - m["applied"]
        row["next_frame"] = m["frame"] - m["shown"]
        row["frame"] = m["drawn"] - m["frame"]
        rows.append(row)
    return {name: statistics.median(r[name] for r in rows) for name, _ in STAGES}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m labs.view.benchmark", description=__doc__.splitlines()[0]
    )
    parser.add_argument("system", nargs="?", default="simple_pendulum")
    parser.add_argument("--moves", type=int, default=20)
    parser.add_argument("--parameter")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    out = slider_latency(args.system, moves=args.moves, parameter=args.parameter)
    if args.json:
        print(json.dumps(out))
    else:
        print(
            f"{out['system']}: slider ({out['parameter']}) moved -> new view drawn, "
            f"{out['moves']} moves: median {out['median_ms']:.0f} ms, worst "
            f"{out['worst_ms']:.0f} ms (target {out['target_ms']:.0f} ms); the simulation "
            f"itself {out['simulation_median_ms']:.0f} ms median"
        )
        print("where a move's time goes (median ms):")
        for name, meaning in STAGES:
            print(f"  {name:>10} {out['stages_median_ms'][name]:7.1f}  {meaning}")
        cpu = out["cpu_per_move_ms"]
        print(
            f"  CPU per move: {cpu['server']:.0f} ms this process (the server), "
            f"{cpu['browser']:.0f} ms the browser (which, only playing, takes "
            f"{out['browser_cpu_playing_ms_per_s']:.0f} ms a second); load average "
            f"{out['load_average']:.1f}"
        )
        server = out["server_cpu_median_ms"]
        print(
            "  server CPU (the worker thread): simulate {simulate:.1f} ms, record "
            "{record:.1f} ms, diff {diff:.1f} ms".format(**server)
        )
        frame = out["frame_cost"]
        print(
            f"  one frame alone ({frame['canvas'][0]}x{frame['canvas'][1]}, "
            f"{frame['renderer']}, lighting {frame['lighting']}): {frame['wall_ms']:.0f} ms "
            f"wall, {frame['cpu_ms']:.0f} ms of the browser's CPU"
        )
        update = out["update_median"]
        print(f"  the update: {update['messages']:g} messages, {update['bytes']:g} bytes")
    return 0


if __name__ == "__main__":
    sys.exit(main())
