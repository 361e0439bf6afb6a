"""Engine and session factories: SQLite with WAL/FULL/busy_timeout and BEGIN IMMEDIATE, or PostgreSQL (psycopg 3)."""

from __future__ import annotations

import threading
from contextlib import contextmanager, nullcontext
from pathlib import Path
from typing import Iterator

from sqlalchemy import Engine, create_engine, event
from sqlalchemy.engine import make_url
from sqlalchemy.orm import Session, sessionmaker

from server import jsonsafe

READONLY = "socialdm_readonly"


def normalise_url(url: str) -> str:
    """``postgresql://`` and ``postgres://`` mean psycopg 3."""
    for prefix in ("postgres://", "postgresql://"):
        if url.startswith(prefix):
            return "postgresql+psycopg://" + url[len(prefix):]
    return url


def is_sqlite(engine: Engine) -> bool:
    return engine.dialect.name == "sqlite"


def make_engine(url: str, busy_timeout_ms: int = 30000) -> Engine:
    """An engine for ``url``; a SQLite file's folder is created if missing."""
    url = normalise_url(url)
    u = make_url(url)
    if u.get_backend_name() != "sqlite":
        return create_engine(url, pool_pre_ping=True, pool_size=10, max_overflow=10, json_serializer=jsonsafe.dumps)
    if u.database and u.database != ":memory:":
        Path(u.database).expanduser().parent.mkdir(parents=True, exist_ok=True)
    engine = create_engine(url, connect_args={"check_same_thread": False, "timeout": busy_timeout_ms / 1000},
                           json_serializer=jsonsafe.dumps)

    @event.listens_for(engine, "connect")
    def _on_connect(dbapi_conn, _record) -> None:
        dbapi_conn.isolation_level = None
        cur = dbapi_conn.cursor()
        cur.execute("PRAGMA journal_mode=WAL")
        cur.execute("PRAGMA synchronous=FULL")
        cur.execute(f"PRAGMA busy_timeout={int(busy_timeout_ms)}")
        cur.execute("PRAGMA foreign_keys=ON")
        cur.close()

    @event.listens_for(engine, "begin")
    def _on_begin(conn) -> None:
        conn.exec_driver_sql("BEGIN" if conn.get_execution_options().get(READONLY) else "BEGIN IMMEDIATE")

    return engine


class Database:
    """One engine with a writing session factory and a reading one.

    Each ``writing()`` block is one short transaction (``BEGIN IMMEDIATE`` on SQLite), committed on leaving the
    block, so a reply sent after it survives kill -9. On SQLite the process's writers take turns on a lock
    before they begin, so they queue in Python instead of in SQLite's sleeping busy handler (other processes on
    the same file still wait in the busy handler).
    """

    def __init__(self, url: str, busy_timeout_ms: int = 30000) -> None:
        self.engine = make_engine(url, busy_timeout_ms)
        self.write: sessionmaker[Session] = sessionmaker(self.engine, expire_on_commit=False)
        self.read: sessionmaker[Session] = sessionmaker(
            self.engine.execution_options(**{READONLY: True}), expire_on_commit=False)
        self._writer = threading.Lock() if self.sqlite else nullcontext()

    @contextmanager
    def writing(self) -> Iterator[Session]:
        """One write transaction, committed when the block ends (rolled back on an exception)."""
        with self._writer, self.write.begin() as s:
            yield s

    @property
    def sqlite(self) -> bool:
        return is_sqlite(self.engine)

    def dispose(self) -> None:
        self.engine.dispose()
