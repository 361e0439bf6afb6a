"""Server fixtures: a migrated SQLite file per test, an app on it, and the PostgreSQL URL (skip or fail)."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Callable

import pytest
from fastapi.testclient import TestClient

from server import migrate
from server.app import create_app
from server_helpers import make_settings, pg_url_or_skip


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


@pytest.fixture
def pg_url() -> str:
    url = pg_url_or_skip()
    migrate.downgrade(url, "base")
    return url
