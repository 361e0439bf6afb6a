"""Engine and session factories: SQLite with WAL/FULL/busy_timeout and BEGIN IMMEDIATE, or PostgreSQL (psycopg 3)."""

from __future__ import annotations

import threading
from contextlib import contextmanager, nullcontext
from pathlib import Path
from typing import Iterator

from sqlalchemy import Engine, create_engine, event
from sqlalchemy.engine import make_url
from sqlalchemy.orm import Session, sessionmaker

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
        return create_engine(url, pool_pre_ping=True, pool_size=10, max_overflow=10)
    if u.database and u.database != ":memory:":
        Path(u.database).expanduser().parent.mkdir(parents=True, exist_ok=True)
    engine = create_engine(url, connect_args={"check_same_thread": False, "timeout": busy_timeout_ms / 1000})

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
    """One engine with a writing session factory (serialised on SQLite) and a reading one.

    On SQLite the writers of one process queue on a lock before ``BEGIN IMMEDIATE``: SQLite's own busy
    handler polls with growing sleeps, which turns contention into long tail latencies.
    """

    def __init__(self, url: str, busy_timeout_ms: int = 30000) -> None:
        self.engine = make_engine(url, busy_timeout_ms)
        self.write: sessionmaker[Session] = sessionmaker(self.engine, expire_on_commit=False)
        self.read: sessionmaker[Session] = sessionmaker(
            self.engine.execution_options(**{READONLY: True}), expire_on_commit=False)
        self._writer = threading.Lock() if self.sqlite else nullcontext()

    @contextmanager
    def writing(self) -> Iterator[Session]:
        """One write transaction, committed on leaving the block (rolled back on an exception)."""
        with self._writer, self.write.begin() as s:
            yield s

    @property
    def sqlite(self) -> bool:
        return is_sqlite(self.engine)

    def dispose(self) -> None:
        self.engine.dispose()
