"""ASGI middleware: request body size limit (413) and a per-client-IP rate limit (429)."""

from __future__ import annotations

import threading
import time

from starlette.types import ASGIApp, Message, Receive, Scope, Send

from server.errors import error_response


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


class RateLimit:
    """A token bucket per client IP over ``/api/``: ``per_minute`` requests a minute, bursts up to that."""

    def __init__(self, app: ASGIApp, per_minute: int) -> None:
        self.app = app
        self.per_minute = per_minute
        self._buckets: dict[str, tuple[float, float]] = {}
        self._lock = threading.Lock()

    def allow(self, key: str) -> float:
        """0 if allowed, else seconds until a token is available."""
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

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http" or self.per_minute <= 0 or not scope.get("path", "").startswith("/api/"):
            await self.app(scope, receive, send)
            return
        client = scope.get("client")
        wait = self.allow(client[0] if client else "unknown")
        if wait > 0:
            resp = error_response(429, "rate_limited", "too many requests from this address; slow down",
                                  {"retry_after_s": round(wait, 3)}, headers={"Retry-After": str(max(1, round(wait)))})
            await resp(scope, receive, send)
            return
        await self.app(scope, receive, send)
