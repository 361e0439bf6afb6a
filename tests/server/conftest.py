"""Server fixtures: a migrated SQLite file per test, an app on it, and the PostgreSQL URL (skip or fail)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Callable

import pytest
from fastapi.testclient import TestClient

from server import migrate
from server.app import create_app
from server.settings import Settings

TOKEN = "test-admin-token-3f9c"
ADMIN = {"Authorization": f"Bearer {TOKEN}"}


def make_settings(url: str, **overrides: Any) -> Settings:
    fields = {"database_url": url, "admin_token": TOKEN, "dev": False, "trial": None,
              "rate_limit_per_minute": 0, "checkpoint_every": 5, **overrides}
    return Settings(**fields)


@pytest.fixture
def db_url(tmp_path: Path) -> str:
    return f"sqlite:///{tmp_path / 'trial.sqlite3'}"


@pytest.fixture
def make_client(db_url: str) -> Callable[..., TestClient]:
    """Build (and migrate for) an app on the test's database; several calls share the file, like a restart."""
    made: list = []

    def build(**overrides: Any) -> TestClient:
        settings = make_settings(overrides.pop("database_url", db_url), **overrides)
        migrate.upgrade(settings.database_url)
        app = create_app(settings, sweep=False)
        made.append(app)
        return TestClient(app)

    yield build
    for app in made:
        app.state.trials.db.dispose()


@pytest.fixture
def client(make_client) -> TestClient:
    return make_client()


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


@pytest.fixture
def pg_url() -> str:
    url = pg_url_or_skip()
    migrate.downgrade(url, "base")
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
