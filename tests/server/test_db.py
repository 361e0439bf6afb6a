"""server.db on SQLite: the group commit and its commit delay."""

from __future__ import annotations

import sqlite3
import threading
import time

from server_helpers import trace_sql
from sqlalchemy import text

from server.db import Database


def _concurrent_writes(db: Database, n: int) -> None:
    start = threading.Barrier(n)

    def write(i: int) -> None:
        start.wait()
        with db.writing() as s:  # returns once the row is committed
            s.execute(text("INSERT INTO t (x) VALUES (:x)"), {"x": i})
            time.sleep(0.003)  # a request's work inside its unit

    threads = [threading.Thread(target=write, args=(i,)) for i in range(n)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()


def test_with_a_commit_delay_concurrent_writes_are_all_stored_in_one_or_two_commits(tmp_path):
    path = tmp_path / "g.sqlite3"
    sqlite3.connect(path).execute("CREATE TABLE t (x INTEGER)").connection.commit()
    db = Database(f"sqlite:///{path}", commit_delay_ms=200)  # far longer than the eight units take
    seen = trace_sql(db.engine)
    try:
        _concurrent_writes(db, 8)
        commits = sum(1 for q in seen if q.strip().upper() == "COMMIT")
        assert 1 <= commits <= 2, seen
        assert sorted(x for (x,) in sqlite3.connect(path).execute("SELECT x FROM t")) == list(range(8))
    finally:
        db.dispose()


def test_without_a_delay_every_write_is_stored_too(tmp_path):
    path = tmp_path / "g.sqlite3"
    sqlite3.connect(path).execute("CREATE TABLE t (x INTEGER)").connection.commit()
    db = Database(f"sqlite:///{path}")
    try:
        _concurrent_writes(db, 8)
        assert sorted(x for (x,) in sqlite3.connect(path).execute("SELECT x FROM t")) == list(range(8))
    finally:
        db.dispose()
