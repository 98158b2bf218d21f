"""Benchmark of the interactive page: slider moved -> new view drawn, in a real browser.

``python -m labs.view.benchmark [SYSTEM] [--moves N]`` (or :func:`slider_latency` from
``dynlab bench``). Serves ``SYSTEM`` (default the simple pendulum) interactively in this
process, opens it in Debian's headless Chromium (Playwright, ``executable_path``), and
moves one slider N times (default 20), one move at a time: set the slider's number box
and dispatch its ``change`` event, as a user's edit does. Each latency is measured in the
page, from just before the move to the second animation frame after the new run's
message was applied (the frame that shows it has been painted). A benchmark, not a test:
the figure depends on the machine and its load. It needs Playwright and /usr/bin/chromium.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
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
  await new Promise((resolve, reject) => {
    const until = start + args.timeout_ms;
    (function poll() {
      if (window.dynlab.drawn > before) { resolve(); }
      else if (performance.now() > until) { reject(new Error('no new view drawn')); }
      else { setTimeout(poll, 1); }
    })();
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
    }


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
    return 0


if __name__ == "__main__":
    sys.exit(main())
