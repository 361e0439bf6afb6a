"""Helpers of the server tests: the admin token and headers, settings, the PostgreSQL URL, and API calls.

A module of its own (not conftest), so that `from server_helpers import ...` names one file whichever test
folders a pytest run collects.
"""

from __future__ import annotations

import os
from typing import Any

import pytest
from fastapi.testclient import TestClient

from server.settings import Settings

TOKEN = "test-admin-token-3f9c"
ADMIN = {"Authorization": f"Bearer {TOKEN}"}


def make_settings(url: str, **overrides: Any) -> Settings:
    fields = {"database_url": url, "admin_token": TOKEN, "dev": False, "trial": None,
              "rate_limit_per_minute": 0, "checkpoint_every": 5, **overrides}
    return Settings(**fields)


def pg_url_or_skip() -> str:
    """TEST_DATABASE_URL if it is reachable; otherwise skip, or fail when CI=true."""
    url = os.environ.get("TEST_DATABASE_URL")
    ci = os.environ.get("CI", "").lower() == "true"
    why = None
    if not url:
        why = "TEST_DATABASE_URL is not set (e.g. postgresql+psycopg://user:pw@localhost/socialdm_test)"
    else:
        from sqlalchemy import text

        from server.db import make_engine

        try:
            eng = make_engine(url)
            with eng.connect() as c:
                c.execute(text("SELECT 1"))
            eng.dispose()
        except Exception as e:  # unreachable server, bad credentials, ...
            why = f"TEST_DATABASE_URL is unreachable: {type(e).__name__}: {e}"
    if why:
        if ci:
            pytest.fail(f"PostgreSQL tests cannot run under CI=true: {why}")
        pytest.skip(f"PostgreSQL tests skipped: {why}")
    return url


def start(client: TestClient, **body: Any) -> dict:
    r = client.post("/api/v1/sessions", json={"consent_version": "1", **body})
    assert r.status_code == 201, r.text
    return r.json()


def say(client: TestClient, sid: str, turn_id: str, acts: str | None = None, text: str | None = None,
        score: float = 0.9):
    body = {"turn_id": turn_id}
    if acts is not None:
        body["acts"] = [{"acts": acts, "score": score}]
    else:
        body["text"] = text
    return client.post(f"/api/v1/sessions/{sid}/turns", json=body)


def rate(client: TestClient, sid: str, index: int, feedback_id: str, value: int = 1):
    return client.post(f"/api/v1/sessions/{sid}/turns/{index}/appraisal",
                       json={"feedback_id": feedback_id, "value": value})


def trace_sql(engine: Any) -> list[str]:
    """Every statement SQLite runs on connections ``engine`` opens from now on (SQLite's own trace callback)."""
    from sqlalchemy import event

    seen: list[str] = []

    @event.listens_for(engine, "connect")
    def _trace(dbapi_conn, _record) -> None:
        dbapi_conn.set_trace_callback(seen.append)

    return seen
