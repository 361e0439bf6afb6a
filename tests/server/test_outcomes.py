"""A transition without a replaying shaper reads its turn alone, and learns what it learnt from the whole history."""

from __future__ import annotations

from server_helpers import rate, say, start, trace_sql
from server import repository as repo, sessions

SCRIPT = ["inform(type=restaurant,food=chinese,pricerange=cheap)", "inform(area=north)", "request(phone)",
          "request(addr)"]


def _dialogue(client, condition: str, tag: str) -> str:
    sid = start(client, condition=condition, scenario_id="s1")["session_id"]
    index = 0
    for i, acts in enumerate(SCRIPT):
        rate(client, sid, index, f"{tag}f{i}", 1 if i % 2 == 0 else -1)
        r = say(client, sid, f"{tag}t{i}", acts=acts).json()
        assert "index" in r, r
        index = r["index"]
        if r["ended"]:
            break
    client.post(f"/api/v1/sessions/{sid}/end", json={"task_success": True})
    return sid


def _logged(svc, sid: str) -> list[dict]:
    with svc.db.read.begin() as s:
        cid = repo.session_condition_id(s, sid)
        return [e.payload for e in repo.log_entries(s, cid, 0, 10 ** 9) if e.session_id == sid]


def test_turn_step_is_the_last_row_of_the_history(client):
    sid = _dialogue(client, "baseline", "a")
    svc = client.app.state.trials
    with svc.db.read.begin() as s:
        n = len(repo.turn_outcomes(s, sid))
        for k in range(n):
            assert tuple(repo.turn_step(s, sid, k)) == tuple(repo.turn_history(s, sid, k)[k])
        assert repo.turn_step(s, sid, n) is None


def test_baseline_reads_one_turn_and_learns_as_with_the_whole_history(make_client, tmp_path, monkeypatch):
    monkeypatch.setattr(sessions.secrets, "randbits", lambda bits: 12345)  # the same dialogue in both databases
    fast_client = make_client(database_url=f"sqlite:///{tmp_path / 'fast.sqlite3'}")
    db = fast_client.app.state.trials.db
    db.engine.pool.dispose()
    seen = trace_sql(db.engine)
    fast = [_dialogue(fast_client, "baseline", f"b{n}") for n in range(3)]
    history_reads = [q for q in seen if "FROM turns" in q and "<=" in q]
    assert not history_reads, history_reads  # no shaper replays the history: each transition reads its turn only
    # the same dialogues on a fresh database, each transition reading the whole history as before
    monkeypatch.setattr(repo, "turn_step", lambda s, sid, k: (lambda rows: rows[k] if len(rows) > k else None)(
        repo.turn_history(s, sid, k)))
    slow_client = make_client(database_url=f"sqlite:///{tmp_path / 'slow.sqlite3'}")
    slow = [_dialogue(slow_client, "baseline", f"b{n}") for n in range(3)]
    a = [p for sid in fast for p in _logged(fast_client.app.state.trials, sid)]
    b = [p for sid in slow for p in _logged(slow_client.app.state.trials, sid)]
    assert len(a) == len(b) > 3
    assert a == b


def test_a_replaying_shaper_still_reads_the_history(client):
    db = client.app.state.trials.db
    db.engine.pool.dispose()
    seen = trace_sql(db.engine)
    _dialogue(client, "social", "d")
    assert any("FROM turns" in q and "<=" in q for q in seen)
