"""How many SQL statements a turn and an appraisal send to SQLite (a guard against N+1 regressions)."""

from __future__ import annotations

from server_helpers import rate, say, start, trace_sql


def _traced(client) -> list[str]:
    """Every statement SQLite runs on the app's connections from now on (the pool is reopened to trace it)."""
    db = client.app.state.trials.db
    db.engine.pool.dispose()
    return trace_sql(db.engine)


def test_a_learning_turn_is_ten_statements_in_one_transaction(client):
    sid = start(client, condition="social")["session_id"]
    assert say(client, sid, "t0", acts="inform(type=restaurant,food=chinese,pricerange=cheap)").status_code == 200
    seen = _traced(client)
    assert rate(client, sid, 1, "f1", 1).status_code == 200
    n_appraisal = len(seen)
    assert say(client, sid, "t1", acts="inform(area=north)").status_code == 200
    turn = [s.split()[0].upper() for s in seen[n_appraisal:]]
    # BEGIN IMMEDIATE and COMMIT, one locked read of the session (with its replayed turn_id and counted rating), the
    # condition's head, the turn history, the log entry, the new head, the completed turn's outcome, the new turn,
    # the session
    assert turn.count("BEGIN") == 1 and turn.count("COMMIT") == 1 and turn.count("SAVEPOINT") == 0
    assert turn.count("SELECT") == 3 and turn.count("INSERT") == 2 and turn.count("UPDATE") == 3
    assert len(turn) == 10, turn
    assert len(seen[:n_appraisal]) <= 9, seen[:n_appraisal]
