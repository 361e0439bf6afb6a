"""server.db on SQLite: concurrent writers of one process."""

from __future__ import annotations

import sqlite3
import threading
import time

from sqlalchemy import text

from server.db import Database


def _concurrent_writes(db: Database, n: int) -> None:
    start = threading.Barrier(n)

    def write(i: int) -> None:
        start.wait()
        with db.writing() as s:  # returns once the row is committed
            s.execute(text("INSERT INTO t (x) VALUES (:x)"), {"x": i})
            time.sleep(0.003)  # a request's work inside its transaction

    threads = [threading.Thread(target=write, args=(i,)) for i in range(n)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()


def test_concurrent_writes_are_all_stored(tmp_path):
    path = tmp_path / "g.sqlite3"
    sqlite3.connect(path).execute("CREATE TABLE t (x INTEGER)").connection.commit()
    db = Database(f"sqlite:///{path}")
    try:
        _concurrent_writes(db, 8)
        assert sorted(x for (x,) in sqlite3.connect(path).execute("SELECT x FROM t")) == list(range(8))
    finally:
        db.dispose()
