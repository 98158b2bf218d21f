"""A meshcat server of our own: tornado, in-process, 127.0.0.1 only.

Why not ``meshcat.Visualizer()``: it starts a child server bound to all interfaces that
never reads its piped output (it hangs after about 500 page loads), cannot be closed, and
is orphaned if the parent is killed (FIDELITY.md). This server:

* runs in a daemon thread of the calling process, on its own asyncio loop: no child
  process, so nothing can be orphaned; when the process dies the OS closes the socket;
* listens on 127.0.0.1 only, on a port the OS picks (``bind_sockets(0, "127.0.0.1")``);
* answers only requests whose Host header names 127.0.0.1 or localhost (a DNS-rebinding
  page carries its own name), and tornado refuses cross-origin WebSockets;
* writes no output per request, so nothing can fill a pipe nobody reads (a server that
  logged a line per foreign-Host request hung for good after about 1800 of them with
  stderr an unread pipe): the access log is off (``log_function``) and a refusal is a
  status, never an ``HTTPError`` with a message (tornado logs those as warnings); it
  forgets a WebSocket as soon as it closes;
* buffers no more than the protocol needs: a WebSocket message or a request body of
  more than :data:`MAX_INBOUND` bytes (a control message is at most 1 KiB) closes the
  connection or gets 400 before it is read into memory (tornado's defaults, 10 MiB and
  100 MB, took the server from 127 MB to 585 MB with 40 sockets);
* serves the page, meshcat's ``main.min.js`` (from the meshcat package, held in memory)
  and a WebSocket at ``/ws`` that sends the recorded scene to each new page (msgpack, as
  meshcat's own bridge does) and broadcasts later commands to every page.

Extension points for interactive pages: ``handlers`` (more tornado routes, each given
``server=``), ``on_message`` (text messages from pages) and ``token`` (a per-run secret
embedded in the page, to be required on any state-changing request).
"""

from __future__ import annotations

import asyncio
import ctypes
import secrets
import signal
import socket
import sys
import threading
import time
import webbrowser
from collections.abc import Callable, Sequence
from typing import Any

import tornado.httpserver
import tornado.netutil
import tornado.web
import tornado.websocket

from labs.engine.errors import DynlabError, SimulationFailed
from labs.view._meshcat import Delete, Path
from labs.view.page import served_page, viewer_script
from labs.view.recording import Caption, Recording, record_run
from labs.view.scene import SceneRecorder, pack

ALLOWED_HOSTS = ("127.0.0.1", "localhost")
#: the largest WebSocket message or request body read (bytes): a control message is at
#: most 1 KiB (``controls.MAX_MESSAGE``), the page sends nothing larger
MAX_INBOUND = 4096
#: the most bytes tornado reads into memory for one request (headers included)
MAX_BUFFER = 256 * 1024


def host_allowed(host_header: str) -> bool:
    """True if the Host header names 127.0.0.1 or localhost (any port)."""
    name = host_header.strip().lower()
    if name.startswith("["):
        return False  # IPv6 literals: the server listens on IPv4 only
    name = name.rsplit(":", 1)[0] if ":" in name else name
    return name in ALLOWED_HOSTS


class GuardedHandler(tornado.web.RequestHandler):
    """Base of every route: refuses a foreign Host header (403); ``self.server`` is the
    :class:`ViewServer`. Routes added through ``handlers=`` should derive from it."""

    def initialize(self, server: ViewServer) -> None:
        self.server = server

    def prepare(self) -> None:
        if not host_allowed(self.request.host):
            refuse_quietly(self, 403, "foreign Host")

    def set_default_headers(self) -> None:
        self.set_header("X-Content-Type-Options", "nosniff")
        self.set_header("Cache-Control", "no-store")


def refuse_quietly(handler: tornado.web.RequestHandler, status: int, reason: str) -> None:
    """Finish the request with ``status`` and ``reason`` as text, logging nothing (an
    ``HTTPError`` with a message is a warning line on stderr per request)."""
    handler.set_status(status)
    handler.set_header("Content-Type", "text/plain; charset=utf-8")
    handler.finish(reason)


class _PageHandler(GuardedHandler):
    def get(self) -> None:
        self.set_header("Content-Type", "text/html; charset=utf-8")
        self.write(self.server.page())


class _ScriptHandler(GuardedHandler):
    def get(self) -> None:
        self.set_header("Content-Type", "application/javascript")
        self.write(viewer_script())


class _NoContent(GuardedHandler):
    def get(self) -> None:
        self.set_status(204)


def _no_log(handler: tornado.web.RequestHandler) -> None:
    """No line per request: a server that prints per request can fill a pipe and hang."""


class _SocketHandler(tornado.websocket.WebSocketHandler):
    def initialize(self, server: ViewServer) -> None:
        self.server = server

    def prepare(self) -> None:
        if not host_allowed(self.request.host):
            refuse_quietly(self, 403, "foreign Host")

    def open(self) -> None:
        self.server._sockets.add(self)
        for message in self.server.recorder.messages():
            self.write_message(message, binary=True)

    def on_message(self, message: str | bytes) -> None:
        if self.server.on_message is not None:
            self.server.on_message(self, message)

    def on_close(self) -> None:
        self.server._sockets.discard(self)


class ViewServer:
    """The recorded (or live) scene on http://127.0.0.1:<port>/.

    ``start()`` binds and serves in a daemon thread; ``close()`` stops it and waits for the
    thread; ``broadcast()`` (from any thread) records commands and sends them to every page.
    """

    def __init__(
        self,
        recorder: SceneRecorder,
        caption: Caption,
        system_path: str,
        *,
        handlers: Sequence[tuple[str, type]] = (),
        on_message: Callable[[Any, str | bytes], None] | None = None,
    ) -> None:
        self.recorder = recorder
        self.caption = caption
        self.system_path = system_path
        self.token = secrets.token_urlsafe(24)
        self.on_message = on_message
        self.recording: Recording | None = None
        self.live: Any = None
        self.port = 0
        self._handlers = list(handlers)
        self._sockets: set[_SocketHandler] = set()
        self._loop: asyncio.AbstractEventLoop | None = None
        self._http: tornado.httpserver.HTTPServer | None = None
        self._thread: threading.Thread | None = None
        self._ready = threading.Event()
        self._error: BaseException | None = None
        self._closed = False

    @classmethod
    def for_run(
        cls, system: Any, result: Any, *, live: bool = False, case: int | None = None
    ) -> ViewServer:
        """A server of ``result``'s recording, or with ``live`` of a real-time simulation."""
        recorder = SceneRecorder()
        if live:
            from labs.view.live import LiveSimulation

            simulation = LiveSimulation(system, result, recorder, case=case)
            server = cls(recorder, simulation.caption, simulation.system_path)
            server.live = simulation
            simulation.publish = server.broadcast
            return server
        recording = record_run(system, result, recorder, case=case)
        server = cls(recorder, recording.caption, recording.system_path)
        server.recording = recording
        return server

    # ---- lifecycle -----------------------------------------------------------------------
    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}/"

    @property
    def connections(self) -> int:
        """Pages connected now (WebSockets open)."""
        return len(self._sockets)

    def show(self, system: Any, result: Any, *, case: int | None = None) -> Recording:
        """Replace the recorded scene by ``result``'s (a re-simulated run) and push it to
        every page: the system's subtree is deleted and drawn again, the new animation
        loaded, the caption's parameters updated. Thread-safe; returns the recording."""
        recorder = SceneRecorder()
        recording = record_run(system, result, recorder, case=case)
        self.recorder, self.recording, self.caption = recorder, recording, recording.caption
        delete = pack(Delete(Path(tuple(recording.system_path.strip("/").split("/")))))
        self.broadcast([delete] + recorder.messages())
        return recording

    def page(self) -> str:
        return served_page(self.caption, self.system_path, self.token)

    def start(self, timeout: float = 10.0) -> ViewServer:
        """Bind 127.0.0.1:<free port> and serve in a daemon thread; raise if that fails."""
        self._thread = threading.Thread(target=self._run, name="dynlab-view-server", daemon=True)
        self._thread.start()
        if not self._ready.wait(timeout):
            raise DynlabError(f"the view server did not start within {timeout:g} s")
        if self._error is not None:
            raise DynlabError(f"the view server failed to start: {self._error}") from self._error
        if self.live is not None:
            self.live.start()
        return self

    def _run(self) -> None:
        loop = asyncio.new_event_loop()
        asyncio.set_event_loop(loop)
        self._loop = loop
        try:
            routes = [
                (r"/", _PageHandler),
                (r"/static/main\.min\.js", _ScriptHandler),
                (r"/ws", _SocketHandler),
                (r"/favicon\.ico", _NoContent),
            ] + self._handlers
            app = tornado.web.Application(
                [(pattern, handler, {"server": self}) for pattern, handler in routes],
                websocket_ping_interval=None,
                compress_response=False,
                log_function=_no_log,
                websocket_max_message_size=MAX_INBOUND,
            )
            sockets = tornado.netutil.bind_sockets(0, "127.0.0.1", family=socket.AF_INET)
            self._http = tornado.httpserver.HTTPServer(
                app, xheaders=False, max_body_size=MAX_INBOUND, max_buffer_size=MAX_BUFFER
            )
            self._http.add_sockets(sockets)
            self.port = sockets[0].getsockname()[1]
        except BaseException as error:  # reported to start()'s caller
            self._error = error
            self._ready.set()
            loop.close()
            return
        self._ready.set()
        try:
            loop.run_forever()
        finally:
            loop.run_until_complete(loop.shutdown_asyncgens())
            loop.close()

    def close(self, timeout: float = 10.0) -> None:
        """Stop the live simulation, close every page's socket, stop listening, join."""
        if self._closed:
            return
        self._closed = True
        if self.live is not None:
            self.live.stop()
        loop = self._loop
        if loop is not None and self._thread is not None and self._thread.is_alive():

            def shutdown() -> None:
                if self._http is not None:
                    self._http.stop()
                for handler in list(self._sockets):
                    handler.close()
                self._sockets.clear()
                # let the close frames go out, then stop the loop
                loop.call_later(0.05, loop.stop)

            loop.call_soon_threadsafe(shutdown)
            self._thread.join(timeout)

    def __enter__(self) -> ViewServer:
        return self if self._thread else self.start()

    def __exit__(self, *exc: object) -> None:
        self.close()

    def broadcast(self, messages: Sequence[bytes]) -> None:
        """Send packed ``messages`` to every page; thread-safe (runs on the server's loop)."""
        loop = self._loop
        if loop is None or self._closed:
            return

        def send() -> None:
            for handler in list(self._sockets):
                for message in messages:
                    try:
                        handler.write_message(message, binary=True)
                    except tornado.websocket.WebSocketClosedError:
                        self._sockets.discard(handler)
                        break

        try:
            loop.call_soon_threadsafe(send)
        except RuntimeError:  # the loop closed meanwhile
            pass

    def open_browser(self) -> bool:
        """Open the URL in a graphical browser where one is available; say so where none is.

        Without a display (no DISPLAY or WAYLAND_DISPLAY on Linux) nothing is tried:
        Python's webbrowser would fall back to a console browser (lynx, w3m) and take
        over the terminal that Ctrl-C must reach.
        """
        import os

        headless = sys.platform.startswith("linux") and not (
            os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
        )
        try:
            opened = False if headless else webbrowser.open(self.url, new=2)
        except Exception:  # webbrowser raises various errors without a display
            opened = False
        if not opened:
            print(
                "dynlab view: no browser available here; open the URL above yourself",
                file=sys.stderr,
                flush=True,
            )
        return bool(opened)

    def serve_until_interrupted(self, on_ready: Callable[[], None] | None = None) -> None:
        """Start (if not started), call ``on_ready``, and serve until Ctrl-C, SIGTERM or
        the parent process's death; then close. A live simulation that MuJoCo flagged
        stops the server and raises :class:`SimulationFailed` (the CLI's exit 3).

        The SIGTERM handler and the parent-death signal are in place before the server
        starts, so a signal sent as soon as the URL is announced still stops it cleanly.
        """
        die_with_parent()
        parent = _parent_pid()
        previous = None
        if threading.current_thread() is threading.main_thread():
            previous = signal.signal(signal.SIGTERM, _raise_interrupt)
        try:
            if self._thread is None:
                self.start()
            if on_ready is not None:
                on_ready()
            while self._thread is not None and self._thread.is_alive():
                self._thread.join(0.5)
                if _parent_pid() != parent:  # re-parented: the parent is gone
                    break
                if self.live is not None and self.live.error is not None:
                    break
        except KeyboardInterrupt:
            pass
        finally:
            try:
                self.close()
            finally:
                if previous is not None:
                    signal.signal(signal.SIGTERM, previous)
        if self.live is not None and self.live.error is not None:
            raise SimulationFailed(self.live.error)


def _raise_interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def _parent_pid() -> int:
    import os

    return os.getppid()


def die_with_parent() -> None:
    """Ask Linux to send this process SIGTERM when its parent dies (prctl PDEATHSIG).

    A no-op elsewhere; the serve loop also polls the parent's pid as a fallback.
    """
    if not sys.platform.startswith("linux"):
        return
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        PR_SET_PDEATHSIG = 1
        libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0)
    except (OSError, AttributeError):
        pass


def wait_until(predicate: Callable[[], bool], timeout: float = 5.0) -> bool:
    """Poll ``predicate`` every 10 ms for at most ``timeout`` s."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.01)
    return predicate()
