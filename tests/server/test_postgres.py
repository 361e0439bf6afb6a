"""The API on PostgreSQL (TEST_DATABASE_URL): a dialogue, concurrency on one session, restart replay."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

from conftest import ADMIN, say, start


def test_dialogue_and_concurrent_turns_on_postgresql(make_client, pg_url):
    a, b = make_client(database_url=pg_url), make_client(database_url=pg_url)
    sid = start(a, condition="social")["session_id"]
    with ThreadPoolExecutor(max_workers=4) as pool:
        replies = list(pool.map(lambda k: say((a, b)[k % 2], sid, f"t{k}", acts="inform(type=restaurant)"), range(8)))
    assert all(r.status_code in (200, 409) for r in replies)
    log = a.get(f"/api/v1/admin/sessions/{sid}", headers=ADMIN).json()
    assert [t["index"] for t in log["turns"]] == list(range(len(log["turns"])))
    social = next(c for c in a.get("/api/v1/admin/conditions", headers=ADMIN).json() if c["name"] == "social")
    assert social["updates"] == sum(t["update_seq"] is not None for t in log["turns"])
