"""Alembic: upgrade head, check (models == migrations), downgrade base, upgrade again; SQLite and PostgreSQL."""

from __future__ import annotations

from sqlalchemy import inspect

from server_helpers import pg_url_or_skip  # noqa: F401
from server import migrate
from server.db import make_engine
from server.models import Base


def cycle(url: str) -> None:
    migrate.upgrade(url)
    migrate.check(url)
    eng = make_engine(url)
    assert set(Base.metadata.tables) <= set(inspect(eng).get_table_names())
    eng.dispose()
    migrate.downgrade(url, "base")
    eng = make_engine(url)
    assert not set(Base.metadata.tables) & set(inspect(eng).get_table_names())
    eng.dispose()
    migrate.upgrade(url)
    migrate.check(url)


def test_sqlite_migration_cycle(db_url):
    cycle(db_url)


def test_sqlite_pragmas(db_url):
    migrate.upgrade(db_url)
    eng = make_engine(db_url)
    with eng.connect() as c:
        assert c.exec_driver_sql("PRAGMA journal_mode").scalar() == "wal"
        assert c.exec_driver_sql("PRAGMA synchronous").scalar() == 2
        assert c.exec_driver_sql("PRAGMA busy_timeout").scalar() > 0
    eng.dispose()


def test_postgresql_migration_cycle(pg_url):
    cycle(pg_url)
