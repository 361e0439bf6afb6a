"""ASGI middleware: request body size limit (413) and rate limits per session and on creating sessions (429)."""

from __future__ import annotations

import threading
import time

from starlette.responses import JSONResponse
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from server.errors import TooManyRequests, error_response


class BodyLimit:
    """Refuse bodies over ``max_bytes`` (413), by Content-Length or, for a body without one, by reading it first."""

    def __init__(self, app: ASGIApp, max_bytes: int) -> None:
        self.app = app
        self.max_bytes = max_bytes

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        for k, v in scope.get("headers", []):
            if k == b"content-length":
                try:
                    too_big = int(v) > self.max_bytes
                except ValueError:
                    break
                if too_big:
                    await self._refuse(scope, receive, send)
                else:  # the server reads no more than Content-Length
                    await self.app(scope, receive, send)
                return
        body, more = [], True
        seen = 0
        while more:  # no Content-Length (a chunked body): read it here, up to the limit, then hand it on
            msg = await receive()
            if msg["type"] != "http.request":
                await self.app(scope, _replay([msg], receive), send)
                return
            body.append(msg.get("body", b""))
            seen += len(body[-1])
            more = msg.get("more_body", False)
            if seen > self.max_bytes:
                await self._refuse(scope, receive, send)
                return
        await self.app(scope, _replay([{"type": "http.request", "body": b"".join(body), "more_body": False}], receive),
                       send)

    async def _refuse(self, scope: Scope, receive: Receive, send: Send) -> None:
        resp = error_response(413, "body_too_large", f"request body larger than {self.max_bytes} bytes",
                              {"max_body_bytes": self.max_bytes})
        await resp(scope, receive, send)


def _replay(messages: list[Message], receive: Receive) -> Receive:
    """A receive that gives ``messages`` first, then whatever ``receive`` gives."""
    async def replayed() -> Message:
        return messages.pop(0) if messages else await receive()

    return replayed


class Buckets:
    """Token buckets by key: ``per_minute`` requests a minute each, bursts up to that; 0 lets everything through."""

    def __init__(self, per_minute: int) -> None:
        self.per_minute = per_minute
        self._buckets: dict[object, tuple[float, float]] = {}
        self._lock = threading.Lock()

    def allow(self, key: object) -> float:
        """0 if allowed, else seconds until a token is available."""
        if self.per_minute <= 0:
            return 0.0
        rate = self.per_minute / 60.0
        now = time.monotonic()
        with self._lock:
            tokens, last = self._buckets.get(key, (float(self.per_minute), now))
            tokens = min(float(self.per_minute), tokens + (now - last) * rate)
            if tokens >= 1.0:
                self._buckets[key] = (tokens - 1.0, now)
                if len(self._buckets) > 100_000:
                    self._buckets.clear()
                return 0.0
            self._buckets[key] = (tokens, now)
            return (1.0 - tokens) / rate


def too_many(wait: float, message: str) -> JSONResponse:
    """The 429 reply, with Retry-After."""
    e = TooManyRequests(message, wait)
    return error_response(e.status, e.code, e.message, e.details, e.headers)


SESSIONS = "/api/v1/sessions"


class RateLimit:
    """Per-session and session-creation limits (docs/server.md).

    Requests on one session (``/api/v1/sessions/{id}/...``) share that session's bucket, so participants behind
    one address (a lab, a university's NAT) do not share a limit; only creating a session is limited by client
    IP. Other routes are not limited here (admin routes need the token).
    """

    def __init__(self, app: ASGIApp, per_session: int, sessions_per_ip: int) -> None:
        self.app = app
        self.sessions = Buckets(per_session)
        self.creations = Buckets(sessions_per_ip)

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        path = scope.get("path", "") if scope["type"] == "http" else ""
        wait = 0.0
        if path == SESSIONS and scope.get("method") == "POST":
            client = scope.get("client")
            wait = self.creations.allow(client[0] if client else "unknown")
            message = "too many new sessions from this address; try again shortly"
        elif path.startswith(SESSIONS + "/"):
            wait = self.sessions.allow(path[len(SESSIONS) + 1:].split("/", 1)[0])
            message = "too many requests on this session; slow down"
        if wait > 0:
            await too_many(wait, message)(scope, receive, send)
            return
        await self.app(scope, receive, send)
