"""Concurrent requests: one session's turns are serialised and gap-free, across threads and app instances."""

from __future__ import annotations

import threading
import time
from concurrent.futures import ThreadPoolExecutor

import pytest

from server_helpers import ADMIN, make_settings, rate, say, start

UTTERANCES = ["inform(type=restaurant)", "inform(food=chinese)", "inform(area=north)", "inform(pricerange=cheap)",
              "request(phone)", "request(addr)", "inform(food=italian)", "inform(area=south)"]


def test_concurrent_turns_of_one_session_are_gap_free(client):
    sid = start(client)["session_id"]
    with ThreadPoolExecutor(max_workers=6) as pool:
        replies = list(pool.map(lambda i: say(client, sid, f"t{i}", acts=UTTERANCES[i]), range(len(UTTERANCES))))
    ok = [r.json() for r in replies if r.status_code == 200]
    assert all(r.status_code in (200, 409) for r in replies)
    indices = sorted(r["index"] for r in ok)
    assert indices == list(range(1, len(ok) + 1))
    log = client.get(f"/api/v1/admin/sessions/{sid}", headers=ADMIN).json()
    assert [t["index"] for t in log["turns"]] == list(range(len(ok) + 1))


def test_concurrent_retries_write_once(client):
    sid = start(client)["session_id"]
    with ThreadPoolExecutor(max_workers=4) as pool:
        replies = list(pool.map(lambda _: say(client, sid, "same", acts="inform(type=bar)"), range(8)))
        clicks = list(pool.map(lambda _: rate(client, sid, 1, "fb", -1), range(8)))
    assert len({str(r.json()) for r in replies}) == 1 and replies[0].status_code == 200
    assert all(c.status_code == 200 for c in clicks)
    log = client.get(f"/api/v1/admin/sessions/{sid}", headers=ADMIN).json()
    assert len(log["turns"]) == 2 and len(log["turns"][1]["appraisals"]) == 1


def test_two_app_instances_on_one_database_share_sessions_and_policy(make_client):
    a, b = make_client(), make_client()
    sids = [start(a, condition="social")["session_id"] for _ in range(3)]

    def talk(k: int):
        c = (a, b)[k % 2]
        sid = sids[k % 3]
        return say(c, sid, f"w{k}", acts=UTTERANCES[k % len(UTTERANCES)])

    with ThreadPoolExecutor(max_workers=4) as pool:
        replies = list(pool.map(talk, range(12)))
    assert all(r.status_code in (200, 409) for r in replies)
    conds = a.get("/api/v1/admin/conditions", headers=ADMIN).json()
    social = next(c for c in conds if c["name"] == "social")
    learned = 0
    for sid in sids:
        log = a.get(f"/api/v1/admin/sessions/{sid}", headers=ADMIN).json()
        assert [t["index"] for t in log["turns"]] == list(range(len(log["turns"])))
        learned += sum(t["update_seq"] is not None for t in log["turns"])
    assert social["updates"] == social["policy_version"] == learned


@pytest.mark.parametrize("threads", [2, 8])
def test_participant_requests_run_on_the_configured_service_threads(make_client, threads):
    c = make_client(service_threads=threads)
    sid = start(c)["session_id"]
    trials = c.app.state.trials
    seen, real = set(), trials.transcript

    def recording(session_id):
        seen.add(threading.current_thread().name)
        time.sleep(0.05)
        return real(session_id)

    trials.transcript = recording
    with ThreadPoolExecutor(max_workers=8) as pool:
        assert all(r.status_code == 200 for r in pool.map(lambda _: c.get(f"/api/v1/sessions/{sid}"), range(16)))
    assert all(name.startswith("socialdm-service") for name in seen)
    assert len(seen) == 2 if threads == 2 else len(seen) > 2


def test_service_threads_must_be_positive():
    with pytest.raises(ValueError):
        make_settings("sqlite://", service_threads=0)
