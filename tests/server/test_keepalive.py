"""An idle keep-alive connection outlives a participant's pause between turns.

uvicorn closes an idle connection after 5 s by default; a client that pauses about that long between turns (the
load benchmark's 200 participants pause 2-6 s) then sends its next request on a connection the server is
closing, and gets no response (one httpx RemoteProtocolError in 1,901 turns on d44a9eb). The server keeps idle
connections for ``SOCIALDM_KEEP_ALIVE_S`` seconds (75 by default).
"""

from __future__ import annotations

import http.client
import os
import socket
import time

import pytest

from server_helpers import TOKEN
from serving import free_port, start_server, stop_server

pytestmark = pytest.mark.slow


def _serve(tmp_path, **extra: str):
    port = free_port()
    env = {**os.environ, "SOCIALDM_DATABASE_URL": f"sqlite:///{tmp_path / 'k.sqlite3'}", "SOCIALDM_ADMIN_TOKEN": TOKEN,
           "SOCIALDM_DEV": "0", **extra}
    env.pop("SOCIALDM_TRIAL", None)
    return port, start_server(port, env)


def _answered(conn: http.client.HTTPConnection, sock: socket.socket) -> bool:
    """One GET /healthz on ``sock``, the connection already open; True if it comes back 200 on that same socket,
    False if the server had closed it."""
    try:
        conn.request("GET", "/healthz", headers={"Connection": "keep-alive"})
        response = conn.getresponse()
        response.read()
    except (http.client.HTTPException, OSError):
        return False
    return response.status == 200 and conn.sock is sock


def _open_then_idle(port: int, idle: float) -> bool:
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=5)
    try:
        conn.connect()
        sock = conn.sock
        assert _answered(conn, sock)
        time.sleep(idle)
        return _answered(conn, sock)
    finally:
        conn.close()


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
