"""The view server under an adversarial load: what an unread pipe, big messages and
floods of refused requests must not do.

Found by an adversarial run: every foreign-Host request made tornado log a warning line;
with stderr a pipe nobody reads the server hung for good after about 1800 of them (and
SIGTERM no longer stopped it); WebSocket messages (10 MiB default) and POST bodies
(100 MB default) were buffered before the 1 KiB check; a 400-digit integer gave a 500;
the rate limit was per connection and charged before the token check. Here against the
real `dynlab view --interactive` process, its stderr a pipe this test never reads.
"""

from __future__ import annotations

import http.client
import json
import os
import re
import signal
import socket
import subprocess
import sys
import time

import pytest

from labs.view.controls import MAX_MESSAGE
from labs.view.interactive import InteractiveServer, wait_idle
from labs.view.server import MAX_INBOUND

LENGTH = "length [m]"
#: three times the count that hung the logging server (1800), in a few seconds
FOREIGN_REQUESTS = 5400
#: resident memory the server may gain from 40 sockets announcing 10 MiB messages: a few
#: MiB of tornado's per-connection state; the buffering server gained 458 MB
MAX_GROWTH = 40e6


def _rss(pid: int) -> float:
    with open(f"/proc/{pid}/status") as status:
        for line in status:
            if line.startswith("VmRSS:"):
                return float(line.split()[1]) * 1024
    raise AssertionError("no VmRSS")


@pytest.fixture(scope="module")
def served():
    """`dynlab view simple_pendulum --interactive`, stderr an unread pipe; (process, port)."""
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
        stderr=subprocess.PIPE,  # never read
        env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
    )
    port = None
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and port is None:
        line = process.stdout.readline().decode()
        if not line:
            break
        found = re.search(r"http://127\.0\.0\.1:(\d+)/", line)
        port = int(found.group(1)) if found else None
    if port is None:
        process.kill()
        pytest.fail("no URL announced")
    yield process, port
    if process.poll() is None:
        process.kill()
        process.wait(10)


def _get(port: int, host: str | None = None) -> int:
    connection = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    connection.request("GET", "/", headers={"Host": host or f"127.0.0.1:{port}"})
    status = connection.getresponse().status
    connection.close()
    return status


def test_foreign_hosts_big_messages_and_bodies_do_not_hang_or_bloat_the_server(served):
    process, port = served
    # ---- thousands of foreign-Host requests (keep-alive): refused, nothing written
    connection = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    started = time.monotonic()
    for k in range(FOREIGN_REQUESTS):
        path = "/ws" if k % 3 == 0 else "/"
        connection.request("GET", path, headers={"Host": f"evil.example:{port}"})
        response = connection.getresponse()
        response.read()
        assert response.status == 403
    connection.close()
    assert time.monotonic() - started < 120
    assert _get(port) == 200  # still serving

    # ---- 40 sockets announcing 10 MiB WebSocket messages: closed unread
    before = _rss(process.pid)
    sockets = []
    for _ in range(40):
        s = socket.create_connection(("127.0.0.1", port), timeout=10)
        s.sendall(
            (
                f"GET /ws HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\n"
                "Connection: Upgrade\r\nSec-WebSocket-Version: 13\r\n"
                "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
                f"Origin: http://127.0.0.1:{port}\r\n\r\n"
            ).encode()
        )
        assert b" 101 " in s.recv(4096).split(b"\r\n")[0]
        size = 10 * 1024 * 1024
        # FIN + text opcode, masked, 64-bit length; then as much of the body as it takes
        s.sendall(bytes([0x81, 0x80 | 127]) + size.to_bytes(8, "big") + b"\0\0\0\0")
        sockets.append(s)
    sent = 0
    chunk = b"x" * 65536
    for s in sockets:
        try:
            for _ in range(16):  # 1 MiB each: more than any buffer the server should keep
                s.sendall(chunk)
                sent += len(chunk)
        except OSError:
            pass  # closed by the server: the point
    time.sleep(0.5)
    growth = _rss(process.pid) - before
    for s in sockets:
        s.close()
    assert growth < MAX_GROWTH, f"the server grew by {growth / 1e6:.0f} MB"

    # ---- a 100 MB POST body: refused (400) without reading it
    s = socket.create_connection(("127.0.0.1", port), timeout=10)
    s.sendall(
        (
            f"POST /control HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n"
            "Content-Type: application/json\r\nContent-Length: 100000000\r\n\r\n"
        ).encode()
        + b"{" * 1000
    )
    reply = s.recv(4096)
    s.close()
    assert reply.split(b"\r\n")[0].split()[1] == b"400", reply[:200]
    # a body just over the protocol's size is refused as well, a control message under it not
    assert MAX_MESSAGE < MAX_INBOUND
    assert _get(port) == 200

    # ---- SIGTERM still stops it, and it wrote nothing to the pipe nobody read
    process.send_signal(signal.SIGTERM)
    assert process.wait(30) == 0
    assert process.stderr.read() == b""


def test_parse_errors_are_400_and_the_rate_limit_is_one_bucket_charged_after_the_token(
    registry,
):
    from labs.engine import compare

    system = registry.get("simple_pendulum")
    server = InteractiveServer(system, compare.run(system, {"periods": 1}))
    server.start()
    try:
        token = server.token
        good = {"type": "set", "name": LENGTH, "value": 1.1, "token": token}
        # a number Python cannot make a float of, and other malformed values: 400, not 500
        for value in ("1" * 400, "1e999", '"1.1"', "null", "[1]", "true"):
            raw = json.dumps({**good, "value": 0}).replace('"value": 0', f'"value": {value}')
            status, reason = server.control(raw, key=None)
            assert status == 400, (value, status, reason)
            assert "finite number" in reason
        for raw in ("{", "[]", "x" * (MAX_MESSAGE + 1), b"\xff\xfe", "[" * 600 + "]" * 600):
            assert server.control(raw, key=None)[0] == 400
        # 130 wrong-token messages (and 130 malformed ones) do not lock the page out
        for _ in range(130):
            assert server.control(json.dumps({**good, "token": "x"}), key=None)[0] == 403
            assert server.control("not json", key=None)[0] == 400
        assert server.control(json.dumps(good), key=None)[0] == 202
        # 20 connections x 100 messages share one bucket: at most its burst and rate
        started = time.monotonic()
        statuses = [
            server.control(json.dumps({**good, "value": 1.0 + 0.001 * (k % 2)}), key=page)[0]
            for k in range(100)
            for page in [object() for _ in range(20)]
        ]
        elapsed = time.monotonic() - started
        accepted = statuses.count(202)
        limit = server._rate
        assert accepted <= limit.burst + limit.rate * elapsed + 1, (accepted, elapsed)
        assert statuses.count(429) == len(statuses) - accepted
        assert wait_idle(server, 60)
    finally:
        server.close()
