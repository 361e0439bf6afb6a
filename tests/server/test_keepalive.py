"""An idle keep-alive connection outlives a participant's pause between turns.

uvicorn closes an idle connection after 5 s by default; a client that pauses about that long between turns (the
load benchmark's 200 participants pause 2-6 s) then sends its next request on a connection the server is
closing, and gets no response (one httpx RemoteProtocolError in 1,901 turns on d44a9eb). The server keeps idle
connections for ``SOCIALDM_KEEP_ALIVE_S`` seconds (75 by default).
"""

from __future__ import annotations

import os
import socket
import time

import pytest

from server_helpers import TOKEN
from serving import free_port, start_server, stop_server

pytestmark = pytest.mark.slow
REQUEST = b"GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: keep-alive\r\n\r\n"


def _serve(tmp_path, **extra: str):
    port = free_port()
    env = {**os.environ, "SOCIALDM_DATABASE_URL": f"sqlite:///{tmp_path / 'k.sqlite3'}", "SOCIALDM_ADMIN_TOKEN": TOKEN,
           "SOCIALDM_DEV": "0", **extra}
    env.pop("SOCIALDM_TRIAL", None)
    return port, start_server(port, env)


def _answered(sock: socket.socket) -> bool:
    """Send one request on the open connection and read its whole response; True if it is a 200, False if the
    server had closed the connection."""
    data = b""
    try:
        sock.sendall(REQUEST)
        while b"\r\n\r\n" not in data:
            chunk = sock.recv(4096)
            if not chunk:
                return False
            data += chunk
        head, body = data.split(b"\r\n\r\n", 1)
        length = next(int(line.split(b":", 1)[1]) for line in head.split(b"\r\n")
                      if line.lower().startswith(b"content-length:"))
        while len(body) < length:
            chunk = sock.recv(4096)
            if not chunk:
                return False
            body += chunk
        return head.startswith(b"HTTP/1.1 200")
    except OSError:
        return False


def _open_then_idle(port: int, idle: float) -> bool:
    with socket.create_connection(("127.0.0.1", port), timeout=5) as sock:
        assert _answered(sock)
        time.sleep(idle)
        return _answered(sock)


def test_an_idle_connection_stays_open_past_uvicorns_default(tmp_path):
    port, proc = _serve(tmp_path)
    try:
        assert _open_then_idle(port, 6.5)
    finally:
        stop_server(proc)


def test_the_keep_alive_is_a_setting(tmp_path):
    port, proc = _serve(tmp_path, SOCIALDM_KEEP_ALIVE_S="1")
    try:
        assert not _open_then_idle(port, 2.5)
    finally:
        stop_server(proc)
