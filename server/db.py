"""Engine and session factories: SQLite with WAL/FULL/busy_timeout and BEGIN IMMEDIATE, or PostgreSQL (psycopg 3)."""

from __future__ import annotations

import threading
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Callable, Iterator

from sqlalchemy import Engine, create_engine, event
from sqlalchemy.engine import make_url
from sqlalchemy.orm import Session, sessionmaker

from server import jsonsafe

READONLY = "socialdm_readonly"
DBAPI = "socialdm_dbapi"  # Session.info key: (dialect, DBAPI connection) of the SQLite group transaction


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


class CommitFailed(RuntimeError):
    """The group commit holding this thread's writes failed; nothing of them is stored."""


class Database:
    """One engine with a writing session factory and a reading one.

    On SQLite every write of the process goes through one connection with group commit: each ``writing()``
    block runs in a savepoint of a shared ``BEGIN IMMEDIATE`` transaction, and a committer thread commits
    (one fsync) whatever blocks finished while the previous commit was on disk. ``durable()`` waits for the
    commit of the calling thread's last block, so a reply sent after it survives kill -9. On PostgreSQL each
    block is its own transaction, committed on leaving it. With ``commit_delay_ms``, a commit that other requests'
    blocks are about to join waits that long for them (as PostgreSQL's ``commit_delay``), so that more of them
    share one fsync.
    """

    def __init__(self, url: str, busy_timeout_ms: int = 30000, commit_delay_ms: float = 0.0) -> None:
        self.engine = make_engine(url, busy_timeout_ms)
        self.write: sessionmaker[Session] = sessionmaker(self.engine, expire_on_commit=False)
        self.read: sessionmaker[Session] = sessionmaker(
            self.engine.execution_options(**{READONLY: True}), expire_on_commit=False)
        self.on_failed_commit: list[Callable[[], None]] = []
        self._local = threading.local()
        self._group: _GroupCommit | None = _GroupCommit(self, commit_delay_ms / 1000.0) if self.sqlite else None

    @contextmanager
    def writing(self, wait: bool = True) -> Iterator[Session]:
        """One unit of writes, rolled back alone on an exception; with ``wait=False`` on SQLite it is durable only
        after ``durable()`` returns (call that once the caller's own locks are released, so commits group)."""
        if self._group is None:
            with self.write.begin() as s:
                yield s
            return
        with self._group.unit() as (s, epoch):
            self._local.epoch = epoch
            yield s
        if wait:
            self.durable()

    def durable(self) -> None:
        """Block until this thread's last ``writing()`` block is committed; raise CommitFailed if it was not."""
        epoch = getattr(self._local, "epoch", None)
        if self._group is not None and epoch is not None:
            self._local.epoch = None
            self._group.wait(epoch)

    @property
    def sqlite(self) -> bool:
        return is_sqlite(self.engine)

    def dispose(self) -> None:
        if self._group is not None:
            self._group.stop()
        self.engine.dispose()


class _GroupCommit:
    """The shared SQLite write transaction and the thread that commits it."""

    def __init__(self, db: Database, delay_s: float = 0.0) -> None:
        self.db = db
        self.delay_s = max(0.0, float(delay_s))
        self.lock = threading.Lock()
        self.mutex = threading.Lock()  # guards the counters below
        self.work = threading.Condition(self.mutex)  # the committer waits here for finished units
        self.done = threading.Condition(self.mutex)  # durable() waits here for commits
        self.session: Session | None = None
        self.epoch = 1
        self.committed = 0
        self.pending = 0
        self.active = 0  # units started (or waiting for the lock) and not finished
        self.failed: dict[int, str] = {}
        self.stopping = False
        self.thread = threading.Thread(target=self._run, name="sqlite-group-commit", daemon=True)
        self.thread.start()

    @contextmanager
    def unit(self) -> Iterator[tuple[Session, int]]:
        """One request's writes: a savepoint of the group transaction, on the DBAPI connection.

        The savepoint is plain SQL (SQLAlchemy's nested transaction costs ~30 times more); ORM changes of the
        unit are flushed before its release, and a failed unit also forgets the ORM objects of the group
        (their rows may be gone).
        """
        with self.mutex:
            self.active += 1
        done = False
        try:
            with self.lock:
                if self.session is None:
                    s = self.db.write()
                    try:
                        conn = s.connection()  # BEGIN IMMEDIATE
                        s.info[DBAPI] = (conn.dialect, conn.connection.dbapi_connection)
                    except BaseException:
                        s.rollback()
                        s.close()
                        raise
                    self.session = s
                s = self.session
                raw = s.info[DBAPI][1]
                raw.execute("SAVEPOINT unit")
                try:
                    yield s, self.epoch
                    s.flush()
                    raw.execute("RELEASE unit")
                except BaseException:
                    try:
                        raw.execute("ROLLBACK TO unit")
                        raw.execute("RELEASE unit")
                    except Exception:
                        pass
                    s.expunge_all()
                    raise
                finally:
                    with self.mutex:
                        self.active -= 1
                        done = True
                        self.pending += 1
                        self.work.notify()
        finally:
            if not done:
                with self.mutex:
                    self.active -= 1

    def wait(self, epoch: int) -> None:
        with self.mutex:
            while self.committed < epoch:
                self.done.wait()
            why = self.failed.get(epoch)
        if why is not None:
            raise CommitFailed(f"the write transaction could not be committed: {why}")

    def _run(self) -> None:
        while True:
            with self.mutex:
                while not self.pending and not self.stopping:
                    self.work.wait()
                if self.stopping and not self.pending:
                    return
                join = self.delay_s > 0 and self.active > 0 and not self.stopping
            if join:
                time.sleep(self.delay_s)  # outside the lock: the units in flight finish and join this commit
            with self.lock:
                epoch, why = self.epoch, None
                s, self.session = self.session, None
                try:
                    if s is not None:
                        s.commit()
                except Exception as e:  # every unit of the group fails with it
                    why = f"{type(e).__name__}: {e}"
                    s.rollback()
                    for hook in list(self.db.on_failed_commit):
                        hook()
                finally:
                    if s is not None:
                        s.close()
                with self.mutex:
                    if why is not None:
                        self.failed[epoch] = why
                        if len(self.failed) > 1000:
                            self.failed.pop(min(self.failed))
                    self.pending = 0
                    self.committed = epoch
                    self.epoch = epoch + 1
                    self.done.notify_all()

    def stop(self) -> None:
        with self.mutex:
            self.stopping = True
            self.work.notify_all()
        self.thread.join(timeout=5)
