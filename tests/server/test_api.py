"""The participant API of docs/api.md: happy paths, idempotent retries, the transcript."""

from __future__ import annotations

from server_helpers import ADMIN, rate, say, start


def test_trial_public_face(client):
    r = client.get("/api/v1/trial")
    assert r.status_code == 200
    t = r.json()
    assert t["trial_id"] == "towninfo-demo" and t["domain"] == "towninfo"
    assert t["title"] == "TownInfo: find a place in town" and "name" not in t
    assert t["crowd"] == {"id_params": ["PROLIFIC_PID", "participant_id"], "completion_url": None}
    assert set(t["conditions"]) == {"baseline", "social"}
    assert t["consent"]["version"] == "1" and t["consent"]["text"]
    assert t["limits"]["max_text_chars"] > 0 and t["limits"]["idle_timeout_s"] > 0


def test_session_starts_with_a_greeting_and_a_scenario(client):
    s = start(client, participant_id="worker-42")
    assert s["condition"] in ("baseline", "social")
    assert s["participant_id"].startswith("p-") and "worker-42" not in s["participant_id"]
    assert s["turn"]["index"] == 0 and s["turn"]["text"] and s["turn"]["act"].startswith("hello")
    assert s["scenario"]["id"] and s["scenario"]["constraints"]["type"] in ("restaurant", "bar", "hotel")
    assert s["ended"] is False


def test_same_participant_gets_the_same_pseudonym(client):
    a = start(client, participant_id="worker-7")
    b = start(client, participant_id="worker-7")
    c = start(client, participant_id="worker-8")
    assert a["participant_id"] == b["participant_id"] != c["participant_id"]


def test_named_condition_and_scenario_are_used(client):
    s = start(client, condition="baseline", scenario_id="s4")
    assert s["condition"] == "baseline" and s["scenario"]["id"] == "s4"


def test_balanced_randomisation(client):
    names = [start(client)["condition"] for _ in range(6)]
    assert names.count("baseline") == names.count("social") == 3


def test_dialogue_with_acts_text_and_nbest(client):
    sid = start(client, scenario_id="s1")["session_id"]
    bodies = [{"acts": [{"acts": "inform(type=restaurant,food=chinese,pricerange=cheap)", "score": 0.9}]},
              {"text": "what is the phone number"},
              {"nbest": [{"transcript": "thank you", "confidence": 0.7},
                         {"transcript": "thank you goodbye", "confidence": 0.2}]}]
    for i, body in enumerate(bodies, 1):
        r = client.post(f"/api/v1/sessions/{sid}/turns", json={"turn_id": f"t{i}", **body})
        assert r.status_code == 200, r.text
        reply = r.json()
        assert reply["index"] == i and reply["text"] and reply["act"]
        if reply["ended"]:
            break
    log = client.get(f"/api/v1/admin/sessions/{sid}", headers=ADMIN).json()
    kinds = [t["input_kind"] for t in log["turns"][1:]]
    assert kinds == ["acts", "text", "nbest"][:len(kinds)]
    assert all(t["parsed_acts"] for t in log["turns"][1:])


def test_retried_turn_returns_the_stored_reply_and_writes_nothing(client):
    sid = start(client)["session_id"]
    first = say(client, sid, "same", acts="inform(type=bar)")
    again = say(client, sid, "same", acts="inform(type=bar)")
    typed = say(client, sid, "typed", text="somewhere cheap")
    assert first.status_code == again.status_code == typed.status_code == 200
    assert first.json() == again.json()
    assert say(client, sid, "typed", text="somewhere cheap").json() == typed.json()
    log = client.get(f"/api/v1/admin/sessions/{sid}", headers=ADMIN).json()
    assert [t["index"] for t in log["turns"]] == [0, 1, 2]
    assert log["turns"][1]["user_nbest"][0]["acts"] == "inform(type=bar)"


def test_a_turn_id_reused_for_another_input_is_409(client):
    sid = start(client)["session_id"]
    say(client, sid, "same", acts="inform(type=bar)")
    for other in ({"acts": [{"acts": "inform(type=hotel)", "score": 0.9}]},
                  {"acts": [{"acts": "inform(type=bar)", "score": 0.5}]}, {"text": "inform(type=bar)"},
                  {"nbest": [{"transcript": "a bar", "confidence": 0.9}]}):
        r = client.post(f"/api/v1/sessions/{sid}/turns", json={"turn_id": "same", **other})
        assert r.status_code == 409 and r.json()["error"]["code"] == "turn_id_reused", r.text
        assert r.json()["error"]["details"] == {"turn_id": "same", "index": 1}
    log = client.get(f"/api/v1/admin/sessions/{sid}", headers=ADMIN).json()
    assert [t["index"] for t in log["turns"]] == [0, 1]


def test_appraisal_on_time_late_and_retried(client):
    sid = start(client)["session_id"]
    r = rate(client, sid, 0, "f1", 1)
    assert r.status_code == 200 and r.json() == {"index": 0, "value": 1, "late": False}
    assert rate(client, sid, 0, "f2", -1).json()["late"] is False
    say(client, sid, "t1", acts="inform(type=restaurant)")
    assert rate(client, sid, 0, "f3", 1).json()["late"] is True
    again = rate(client, sid, 0, "f1", -1)
    assert again.json() == {"index": 0, "value": 1, "late": False}
    log = client.get(f"/api/v1/admin/sessions/{sid}", headers=ADMIN).json()
    clicks = log["turns"][0]["appraisals"]
    assert [(c["feedback_id"], c["value"], c["late"]) for c in clicks] == [("f1", 1, False), ("f2", -1, False),
                                                                          ("f3", 1, True)]
    assert log["turns"][0]["appraisal"] == -1


def test_end_returns_a_completion_code_and_the_transcript_shows_it(client):
    sid = start(client, scenario_id="s1")["session_id"]
    say(client, sid, "t1", acts="inform(type=restaurant,food=chinese,pricerange=cheap)")
    rate(client, sid, 1, "f1", 1)
    r = client.post(f"/api/v1/sessions/{sid}/end", json={"task_success": True, "rating": 4, "comment": "ok"})
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["ended"] is True and body["success"] in (True, False)
    assert body["completion_code"].startswith("SDM-")
    t = client.get(f"/api/v1/sessions/{sid}").json()
    assert t["ended"] is True and t["answered"] is True and t["completion_code"] == body["completion_code"]
    assert [x["index"] for x in t["turns"]] == [0, 1]
    assert t["turns"][0]["user"] is None and t["turns"][1]["user"]["text"] is None
    assert t["turns"][1]["appraisal"] == 1


def test_objective_success_on_a_scenario(client):
    sid = start(client, scenario_id="s1", condition="baseline")["session_id"]
    for i, acts in enumerate(["inform(type=restaurant,food=chinese,pricerange=cheap)", "request(phone)",
                              "request(phone)", "request(phone)"]):
        if say(client, sid, f"t{i}", acts=acts).json()["ended"]:
            break
    log = client.get(f"/api/v1/admin/sessions/{sid}", headers=ADMIN).json()
    acts = [t["system_act"] for t in log["turns"]]
    from dm_core.domain import load_domain
    from dm_core.simulation import Goal, task_success

    expected = task_success(Goal({"type": "restaurant", "food": "chinese", "pricerange": "cheap"}, ["phone"]),
                            load_domain("towninfo"), acts)
    end = client.post(f"/api/v1/sessions/{sid}/end", json={"task_success": not expected}).json()
    assert end["success"] is expected


def test_health_and_metrics(client):
    assert client.get("/healthz").json() == {"status": "ok", "database": "ok"}
    sid = start(client)["session_id"]
    say(client, sid, "t1", acts="inform(type=bar)")
    assert client.get("/metrics").status_code == 401
    assert client.get("/metrics", headers={"Authorization": "Bearer wrong"}).status_code == 403
    m = client.get("/metrics", headers=ADMIN)
    assert m.status_code == 200 and m.headers["content-type"].startswith("text/plain")
    assert "socialdm_turns_total" in m.text and "socialdm_turn_latency_seconds_bucket" in m.text


def test_metrics_are_public_only_when_configured(make_client):
    assert make_client(metrics_public=True).get("/metrics").status_code == 200


def test_openapi_is_served(client):
    spec = client.get("/openapi.json").json()
    assert "/api/v1/sessions/{session_id}/turns" in spec["paths"]


def test_the_api_docs_load_their_scripts_from_the_server(client):
    import re

    for page in ("/docs", "/redoc"):
        html = client.get(page).text
        assets = re.findall(r'(?:src|href)=["\']([^"\']+)', html) + re.findall(r"url: ?['\"]([^'\"]+)", html)
        assert assets and not [a for a in assets if "//" in a], (page, assets)
        for a in assets:
            assert client.get(a).status_code == 200, a
