"""The API on PostgreSQL (TEST_DATABASE_URL): a dialogue, concurrency on one session, restart replay."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

from server_helpers import ADMIN, say, start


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


def test_two_instances_learning_one_condition_concurrently_on_postgresql(make_client, pg_url):
    a, b = make_client(database_url=pg_url), make_client(database_url=pg_url)
    sids = [start(a, condition="social")["session_id"] for _ in range(4)]

    def talk(k: int):
        return say((a, b)[k % 2], sids[k % 4], f"t{k}", acts=("inform(type=hotel)", "inform(area=north)")[k // 4 % 2])

    with ThreadPoolExecutor(max_workers=4) as pool:
        replies = list(pool.map(talk, range(16)))
    assert all(r.status_code in (200, 409) for r in replies), [r.text for r in replies if r.status_code >= 500]
    social = next(c for c in a.get("/api/v1/admin/conditions", headers=ADMIN).json() if c["name"] == "social")
    learned = sum(t["update_seq"] is not None for sid in sids
                  for t in a.get(f"/api/v1/admin/sessions/{sid}", headers=ADMIN).json()["turns"])
    assert social["updates"] == social["policy_version"] == learned > 0
