"""The social condition: a closed appraisal window enters the dialogue's state (shaping A's score feature)."""

from __future__ import annotations

import pytest

from server_helpers import ADMIN, rate, say, start
from server import engine, repository as repo
from server.trial import ConditionConfig

SCRIPT = ["inform(type=restaurant,food=chinese,pricerange=cheap)", "inform(area=north)", "request(phone)",
          "request(addr)"]


def session_log(client, sid):
    return client.get(f"/api/v1/admin/sessions/{sid}", headers=ADMIN).json()


def features(client, sid):
    svc = client.app.state.trials
    with svc.db.read.begin() as s:
        return [t.features for t in repo.turns_of(s, sid)]


def scores(log):
    return [t["summary_state"]["appraisal_sum"] if t["summary_state"] else None for t in log["turns"]]


def test_the_counted_rating_of_each_turn_enters_the_next_state(client):
    sid = start(client, condition="social")["session_id"]
    ratings = [[1], [-1, 1], [], [-1]]
    for i, (acts, rs) in enumerate(zip(SCRIPT, ratings)):
        for j, v in enumerate(rs):
            assert rate(client, sid, i, f"f{i}.{j}", v).json()["late"] is False
        r = say(client, sid, f"t{i}", acts=acts).json()
        assert r["index"] == i + 1
    rate(client, sid, 1, "late", -1)
    expected, total = [], 0.0
    for rs in ratings:
        total += rs[-1] if rs else 0
        expected.append(total)
    log = session_log(client, sid)
    assert scores(log)[1:] == expected
    svc = client.app.state.trials
    scale = svc.runtime(svc.conditions["social"].id).policy.feature_map.score_scale  # the feature is sum * scale
    for f, score in zip(features(client, sid)[1:], expected):
        assert f[-1] == pytest.approx(score * scale)


def test_baseline_states_have_no_score_feature(client):
    social = start(client, condition="social")["session_id"]
    base = start(client, condition="baseline")["session_id"]
    for sid in (social, base):
        rate(client, sid, 0, "f", 1)
        say(client, sid, "t0", acts=SCRIPT[0])
    f_social = features(client, social)[1]
    f_base = features(client, base)[1]
    assert len(f_social) == len(f_base) + 1


def test_a_session_alternating_between_workers_keeps_its_score(make_client):
    w1, w2 = make_client(), make_client()
    sid = start(w1, condition="social")["session_id"]
    for i, acts in enumerate(SCRIPT):
        w = (w1, w2)[i % 2]
        rate(w, sid, i, f"f{i}", 1)
        r = say(w, sid, f"t{i}", acts=acts)
        assert r.status_code == 200 and r.json()["index"] == i + 1
    log = session_log(w1, sid)
    assert scores(log)[1:] == [1.0, 2.0, 3.0, 4.0]
    assert [t["summary_state"]["turn"] for t in log["turns"][1:]] == sorted(
        t["summary_state"]["turn"] for t in log["turns"][1:])


@pytest.mark.parametrize("shaping, extra", [("cumulative", 1), ("none", 0), ("learned", 0)])
def test_fresh_learners_carry_the_score_only_for_cumulative_shaping(towninfo, tmp_path, shaping, extra):
    plain = engine.start_policy(ConditionConfig(name="a", shaping="none"), towninfo, tmp_path)
    fresh = engine.start_policy(ConditionConfig(name="b", shaping=shaping), towninfo, tmp_path)
    assert fresh.feature_map.n_features == plain.feature_map.n_features + extra
