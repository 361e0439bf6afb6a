"""Online learning bookkeeping: one log entry per completed transition, replay after restart, admin controls."""

from __future__ import annotations

import numpy as np

from server_helpers import ADMIN, rate, say, start
from server import repository as repo

SCRIPTS = [
    ["inform(type=restaurant,food=chinese,pricerange=cheap)", "request(phone)", "bye()"],
    ["inform(type=hotel,stars=4)", "inform(hasparking=yes)", "request(price)", "thankyou()"],
    ["inform(type=bar,music=jazz)", "inform(area=east)"],
]


def run_dialogue(client, script, condition="social", rate_every=True, end=True, tag=""):
    s = start(client, condition=condition)
    sid = s["session_id"]
    index = 0
    for i, acts in enumerate(script):
        if rate_every:
            rate(client, sid, index, f"{tag}f{i}", 1 if i % 2 == 0 else -1)
        r = say(client, sid, f"{tag}t{i}", acts=acts).json()
        index = r["index"]
        if r["ended"]:
            break
    if end:
        client.post(f"/api/v1/sessions/{sid}/end", json={"task_success": True})
    return sid


def expected_transitions(log: dict) -> int:
    """Transitions a finished session completes: one per system turn, except the last when the user ended it."""
    n = len(log["turns"])
    return n - 1 if log["ended_by"] in ("user", "limit") else n


def condition(client, name):
    return next(c for c in client.get("/api/v1/admin/conditions", headers=ADMIN).json() if c["name"] == name)


def theta(svc, name):
    rt = svc.runtime(svc.conditions[name].id)
    with svc.db.read.begin() as s:
        svc.learning.sync(s, rt)
    return np.asarray(rt.policy.learner.to_dict()["theta"], dtype=float), rt.seq


def test_updates_applied_equal_completed_transitions(client):
    sids = [run_dialogue(client, sc, tag=f"d{k}") for k, sc in enumerate(SCRIPTS)]
    logs = [client.get(f"/api/v1/admin/sessions/{sid}", headers=ADMIN).json() for sid in sids]
    expected = sum(expected_transitions(x) for x in logs)
    c = condition(client, "social")
    assert c["updates"] == expected == c["policy_version"]
    seqs = sorted(t["update_seq"] for x in logs for t in x["turns"] if t["update_seq"] is not None)
    assert seqs == list(range(1, expected + 1))
    for x in logs:
        chosen_versions = [t["policy_version"] for t in x["turns"]]
        assert chosen_versions == sorted(chosen_versions)


def test_rewards_are_task_rewards_and_shaping_uses_the_counted_appraisal(client):
    sid = run_dialogue(client, SCRIPTS[1], condition="social")
    log = client.get(f"/api/v1/admin/sessions/{sid}", headers=ADMIN).json()
    learned = [t for t in log["turns"] if t["update_seq"] is not None]
    assert all(t["reward"] in (-1.0, 19.0) for t in learned)
    assert [t["appraisal"] for t in learned] == [c[-1]["value"] if (c := [a for a in t["appraisals"] if not a["late"]])
                                                 else None for t in learned]
    assert any(t["shaped_reward"] != t["reward"] for t in learned)
    base = client.get(f"/api/v1/admin/sessions/{run_dialogue(client, SCRIPTS[1], condition='baseline', tag='b')}",
                      headers=ADMIN).json()
    assert all(t["shaped_reward"] == t["reward"] for t in base["turns"] if t["update_seq"] is not None)


def test_an_open_session_has_learned_all_but_the_last_transition(client):
    sid = run_dialogue(client, SCRIPTS[2][:2], end=False)
    log = client.get(f"/api/v1/admin/sessions/{sid}", headers=ADMIN).json()
    assert [t["update_seq"] is not None for t in log["turns"]] == [True, True, False]
    client.post(f"/api/v1/sessions/{sid}/end", json={})
    log = client.get(f"/api/v1/admin/sessions/{sid}", headers=ADMIN).json()
    assert all(t["update_seq"] is not None for t in log["turns"])
    assert log["turns"][-1]["reward"] in (-1.0, 19.0)


def test_restart_rebuilds_exactly_the_acknowledged_policy(make_client):
    c1 = make_client()
    for k, sc in enumerate(SCRIPTS):
        run_dialogue(c1, sc, tag=f"r{k}")
    before, seq = theta(c1.app.state.trials, "social")
    assert seq > 0 and np.any(before != 0)
    c2 = make_client()
    after, seq2 = theta(c2.app.state.trials, "social")
    assert seq2 == seq
    np.testing.assert_array_equal(after, before)


def test_a_second_worker_catches_up_from_the_log(make_client):
    w1, w2 = make_client(), make_client()
    run_dialogue(w1, SCRIPTS[0], tag="a")
    run_dialogue(w2, SCRIPTS[1], tag="b")
    run_dialogue(w1, SCRIPTS[2], tag="c")
    t1, s1 = theta(w1.app.state.trials, "social")
    t2, s2 = theta(w2.app.state.trials, "social")
    assert s1 == s2 == condition(w1, "social")["updates"]
    np.testing.assert_array_equal(t1, t2)


def test_freeze_stops_learning_and_unfreeze_resumes(client):
    cid = condition(client, "social")["condition_id"]
    assert client.post(f"/api/v1/admin/conditions/{cid}/freeze", headers=ADMIN).json()["frozen"] is True
    run_dialogue(client, SCRIPTS[0], tag="x")
    assert condition(client, "social")["updates"] == 0
    client.post(f"/api/v1/admin/conditions/{cid}/unfreeze", headers=ADMIN)
    run_dialogue(client, SCRIPTS[0], tag="y")
    assert condition(client, "social")["updates"] > 0


def test_snapshot_and_rollback(client):
    svc = client.app.state.trials
    cid = condition(client, "social")["condition_id"]
    run_dialogue(client, SCRIPTS[0], tag="s")
    snap = client.post(f"/api/v1/admin/conditions/{cid}/snapshot", json={"label": "after one"}, headers=ADMIN).json()
    at_snap, v = theta(svc, "social")
    assert snap["policy_version"] == v
    run_dialogue(client, SCRIPTS[1], tag="t")
    moved, _ = theta(svc, "social")
    assert np.any(moved != at_snap)
    r = client.post(f"/api/v1/admin/conditions/{cid}/rollback", json={"snapshot_id": snap["snapshot_id"]},
                    headers=ADMIN).json()
    back, seq = theta(svc, "social")
    np.testing.assert_array_equal(back, at_snap)
    assert r["policy_version"] == seq and seq > v
    listed = client.get(f"/api/v1/admin/conditions/{cid}/snapshots", headers=ADMIN).json()
    assert [x["snapshot_id"] for x in listed] == [snap["snapshot_id"]] and listed[0]["label"] == "after one"


def test_metrics_list_each_ended_dialogue(client):
    for k, sc in enumerate(SCRIPTS):
        run_dialogue(client, sc, condition="baseline", tag=f"m{k}")
    cid = condition(client, "baseline")["condition_id"]
    points = client.get(f"/api/v1/admin/conditions/{cid}/metrics", headers=ADMIN).json()["points"]
    assert [p["dialogue"] for p in points] == [1, 2, 3]
    for p in points:
        log = client.get(f"/api/v1/admin/sessions/{p['session_id']}", headers=ADMIN).json()
        rewards = [t["reward"] for t in log["turns"] if t["reward"] is not None]
        assert p["return"] == sum(rewards) == -len(rewards) + 20 * p["success"]


def test_checkpoints_are_written(client):
    svc = client.app.state.trials
    for k in range(3):
        run_dialogue(client, SCRIPTS[1], tag=f"c{k}")
    cid = svc.conditions["social"].id
    with svc.db.read.begin() as s:
        head = repo.condition_head(s, cid)
        newest = repo.latest_state(s, cid, head)
    assert head >= 5 and newest.seq == head - head % 5
