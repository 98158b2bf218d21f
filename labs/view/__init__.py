"""3-D views of the labs in the browser, with meshcat's viewer and a server of our own.

* :func:`static_html`: one self-contained page that plays the recorded run offline.
* :func:`serve`: the same scene from an in-process tornado server on 127.0.0.1 (free
  port from the OS, Host header restricted to localhost names, no child process), or
  with ``live=True`` an open-ended simulation streamed in real time.
* :func:`notebook`: the offline page for display in a Jupyter cell.

The viewer reads a ``RunResult``'s trajectories (``labs.engine.compare.run``) and the
system's declarations (``overlays``, ``analytic_qpos``); it never steps the physics,
except in live mode, which steps the engine's own compiled model in a background thread.
meshcat, tornado, umsgpack and msgpack are imported only inside this package.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from labs.engine.system import System


def record(
    system: System, result: Any, *, case: int | None = None, play: bool = True
) -> tuple[Any, Any]:
    """The scene recorder and the :class:`~labs.view.recording.Recording` of a run."""
    from labs.view.recording import record_run
    from labs.view.scene import SceneRecorder

    recorder = SceneRecorder()
    return recorder, record_run(system, result, recorder, case=case, play=play)


def static_html(system: System, result: Any, *, case: int | None = None) -> str:
    """A self-contained HTML page that plays ``result`` (a RunResult) offline, looping.

    Inlines meshcat's viewer script (about 0.85 MB) and the scene (float32 msgpack,
    base64): a few seconds of a pendulum come to about 0.9 MB.

    With ``case`` None and a system that declares ``view_cases``, every case is inlined
    and the page offers them in a menu (``view_case`` first); otherwise it shows ``case``
    (0-based; None: the system's ``view_case``) alone.
    """
    from labs.view.page import CaseChoice, offline_page
    from labs.view.recording import offered_cases, resolve_case

    offered = offered_cases(system, result) if case is None else []
    if not offered:
        recorder, recording = record(system, result, case=case)
        return offline_page(recording.caption, recording.system_path, recorder.messages())
    chosen = resolve_case(system, result, None)
    choices, recordings = [], []
    for index, label in enumerate(offered):
        recorder, recording = record(system, result, case=index)
        choices.append(CaseChoice(label, recording.caption.note, recorder.messages()))
        recordings.append(recording)
    first = recordings[chosen]
    return offline_page(first.caption, first.system_path, [], choices=choices, chosen=chosen)


def serve(
    system: System,
    result: Any,
    *,
    open_browser: bool = True,
    live: bool = False,
    block: bool = True,
    case: int | None = None,
    announce: bool = True,
    on_ready: Callable[[Any], None] | None = None,
) -> Any:
    """Serve the view of ``result`` on http://127.0.0.1:<free port>/ and print the URL.

    ``live``: instead of the recording, simulate the system at the run's parameters in
    real time, open-ended, and stream the poses. ``on_ready(server)`` is called once the
    server listens (the CLI's ``--json`` prints its document there). ``block`` (the CLI's
    way): serve until Ctrl-C (or SIGTERM, or the parent process dying), then stop and return
    the stopped
    :class:`~labs.view.server.ViewServer`; ``block=False`` returns it running (tests,
    notebooks): call ``close()`` when done.
    """
    from labs.view.server import ViewServer

    server = ViewServer.for_run(system, result, live=live, case=case)

    def ready() -> None:
        if announce:
            print(f"dynlab view: {server.url}  (Ctrl-C stops)", flush=True)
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


class NotebookView:
    """A view for a Jupyter cell: displays as the offline page in an iframe (no server).

    Jupyter calls ``_repr_html_``; ``data`` holds the same HTML.
    """

    def __init__(self, page: str, height: int) -> None:
        import html

        self.data = (
            f'<iframe srcdoc="{html.escape(page, quote=True)}" '
            f'style="width: 100%; height: {int(height)}px; border: none"></iframe>'
        )

    def _repr_html_(self) -> str:
        return self.data


def notebook(
    system: System, result: Any, *, height: int = 480, case: int | None = None
) -> NotebookView:
    """The view of ``result`` for a Jupyter cell: make it the cell's last expression,
    ``notebook(system, result)``. It plays offline, like :func:`static_html`."""
    return NotebookView(static_html(system, result, case=case), height)


__all__ = ["NotebookView", "notebook", "record", "serve", "static_html"]
