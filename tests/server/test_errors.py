"""Every error status of docs/api.md, each with the JSON error body."""

from __future__ import annotations

import json
from datetime import timedelta

import pytest

from server_helpers import ADMIN, say, start
from server.models import DialogueSession


def error(r, status: int) -> dict:
    assert r.status_code == status, r.text
    body = r.json()["error"]
    assert body["code"] and body["message"]
    return body


def test_unknown_session_and_turn_are_404(client):
    error(say(client, "nope", "t1", acts="inform(type=bar)"), 404)
    error(client.get("/api/v1/sessions/nope"), 404)
    sid = start(client)["session_id"]
    error(client.post(f"/api/v1/sessions/{sid}/turns/5/appraisal", json={"feedback_id": "f", "value": 1}), 404)
    error(client.get("/api/v1/no-such-route"), 404)


@pytest.mark.parametrize("body", [
    {"text": "hello"},
    {"turn_id": "t", "text": "hi", "acts": [{"acts": "hello()", "score": 1.0}]},
    {"turn_id": "t"},
    {"turn_id": "t", "nbest": []},
    {"turn_id": "t", "nbest": [{"transcript": "hi", "confidence": 2.0}]},
    {"turn_id": "t", "nbest": [{"transcript": "hi", "confidence": -0.1}]},
    {"turn_id": "t", "nbest": [{"transcript": "hi", "confidence": True}]},
    {"turn_id": "t", "acts": [{"acts": "hello()", "score": True}]},
    {"turn_id": "t", "acts": [{"acts": "hello()", "score": 1.5}]},
    {"turn_id": "t", "acts": [{"acts": "inform(food=", "score": 0.5}]},
    {"turn_id": "t", "acts": [{"acts": "hello()", "score": 0.7}, {"acts": "bye()", "score": 0.7}]},
    {"turn_id": "", "text": "hi"},
    {"turn_id": "t", "text": 5},
    {"turn_id": "t", "text": "hi", "extra": 1},
])
def test_malformed_turns_are_422_and_change_nothing(client, body):
    sid = start(client)["session_id"]
    error(client.post(f"/api/v1/sessions/{sid}/turns", json=body), 422)
    assert say(client, sid, "ok", acts="inform(type=bar)").json()["index"] == 1


def test_non_json_body_is_422(client):
    sid = start(client)["session_id"]
    r = client.post(f"/api/v1/sessions/{sid}/turns", content=b"{not json", headers={"content-type": "application/json"})
    error(r, 422)


@pytest.mark.parametrize("text", ["", " ", "\n\t ", "\u00a0\u3000", "\ufeff"])
def test_blank_text_is_422_and_uses_no_turn(client, text):
    sid = start(client)["session_id"]
    r = client.post(f"/api/v1/sessions/{sid}/turns", json={"turn_id": "blank", "text": text})
    assert "text" in error(r, 422)["message"]
    assert say(client, sid, "blank", acts="inform(type=bar)").json()["index"] == 1


@pytest.mark.parametrize("acts,code,slot", [
    ("inform(colour=red)", "unknown_slot", "colour"), ("request(colour)", "unknown_slot", "colour"),
    ("inform(type=bar)|inform(food=klingon)", "unknown_value", "food"),
    ("inform(name=no such place)", "unknown_value", "name"),
])
def test_acts_with_an_unknown_slot_or_value_are_422_naming_it(client, acts, code, slot):
    sid = start(client)["session_id"]
    r = client.post(f"/api/v1/sessions/{sid}/turns",
                    json={"turn_id": "t", "acts": [{"acts": "inform(type=bar)", "score": 0.5}, {"acts": acts, "score": 0.4}]})
    body = error(r, 422)
    assert body["code"] == code and body["details"]["slot"] == slot and body["details"]["index"] == 1
    assert slot in body["message"]
    assert say(client, sid, "t", acts="inform(food=dontcare)").json()["index"] == 1


def test_an_unknown_session_is_404_whatever_the_body(client):
    error(say(client, "nope", "t1", acts="inform(colour=red)"), 404)
    error(say(client, "nope", "t1", text="x" * 5000), 404)


def test_non_finite_confidences_are_422(client):
    sid = start(client)["session_id"]
    for value in ("NaN", "Infinity", "-Infinity"):
        body = '{"turn_id": "t", "nbest": [{"transcript": "hi", "confidence": %s}]}' % value
        r = client.post(f"/api/v1/sessions/{sid}/turns", content=body, headers={"content-type": "application/json"})
        error(r, 422)
    assert say(client, sid, "ok", acts="inform(type=bar)").json()["index"] == 1


def test_invalid_utf8_is_422(client):
    r = client.post("/api/v1/sessions", content=b'{"consent_version": "\xff1"}',
                    headers={"content-type": "application/json"})
    assert error(r, 422)["code"] == "invalid_utf8"


@pytest.mark.parametrize("method,path,allow", [
    ("DELETE", "/api/v1/sessions", {"POST"}),
    ("GET", "/api/v1/sessions", {"POST"}),
    ("PUT", "/api/v1/trial", {"GET"}),
    ("GET", "/api/v1/sessions/abc/turns", {"POST"}),
    ("DELETE", "/api/v1/admin/trials", {"GET"}),
    ("POST", "/", {"GET", "HEAD"}),
])
def test_a_wrong_method_is_405_with_the_routes_allow_header(client, method, path, allow):
    r = client.request(method, path, headers=ADMIN)
    error(r, 405)
    assert {m.strip() for m in r.headers["allow"].split(",")} == allow


def test_the_participant_page_is_served_and_only_its_files(client):
    assert client.get("/").headers["content-type"].startswith("text/html")
    assert client.get("/app.js").status_code == 200
    error(client.get("/__init__.py"), 404)
    error(client.get("/api/v1/unknown"), 404)


def test_bad_appraisal_values_are_422(client):
    sid = start(client)["session_id"]
    for v in (0, 2, "up", None, True, 1.0, "1", -1.0):
        error(client.post(f"/api/v1/sessions/{sid}/turns/0/appraisal", json={"feedback_id": "f", "value": v}), 422)


def test_consent_is_required(client):
    error(client.post("/api/v1/sessions", json={}), 422)
    error(client.post("/api/v1/sessions", json={"consent_version": "0"}), 422)
    error(client.post("/api/v1/sessions", json={"consent_version": "1", "condition": "nope"}), 422)
    error(client.post("/api/v1/sessions", json={"consent_version": "1", "scenario_id": "nope"}), 422)


def test_too_long_text_and_nbest_are_413(client):
    sid = start(client)["session_id"]
    limit = client.get("/api/v1/trial").json()["limits"]
    error(say(client, sid, "t1", text="a" * (limit["max_text_chars"] + 1)), 413)
    many = [{"transcript": "hi", "confidence": 0.05} for _ in range(limit["max_nbest"] + 1)]
    error(client.post(f"/api/v1/sessions/{sid}/turns", json={"turn_id": "t2", "nbest": many}), 413)


def test_body_over_the_limit_is_413(make_client):
    c = make_client(max_body_bytes=2000)
    sid = start(c)["session_id"]
    body = error(c.post(f"/api/v1/sessions/{sid}/turns", json={"turn_id": "t", "text": "x" * 5000}), 413)
    assert body["code"] == "body_too_large"


def test_a_streamed_body_without_length_over_the_limit_is_413(make_client):
    c = make_client(max_body_bytes=2000)
    sid = start(c)["session_id"]
    chunks = (b'{"turn_id": "t", "text": "' + b"x" * 1000 + b'"}' if i == 0 else b" " * 1000 for i in range(3))
    r = c.post(f"/api/v1/sessions/{sid}/turns", content=chunks, headers={"content-type": "application/json"})
    assert "content-length" not in {k.lower() for k in r.request.headers}
    assert error(r, 413)["code"] == "body_too_large"
    small = (part for part in (b'{"turn_id": "t", ', b'"text": "hello"}'))
    r = c.post(f"/api/v1/sessions/{sid}/turns", content=small, headers={"content-type": "application/json"})
    assert r.status_code == 200, r.text


def test_turn_after_the_end_is_409_and_answering_twice_is_409(client):
    sid = start(client)["session_id"]
    assert client.post(f"/api/v1/sessions/{sid}/end", json={}).status_code == 200
    error(say(client, sid, "t1", acts="inform(type=bar)"), 409)
    error(client.post(f"/api/v1/sessions/{sid}/end", json={"rating": 3}), 409)


def test_turn_after_system_bye_is_409_but_its_retry_is_not(client):
    sid = start(client)["session_id"]
    r = say(client, sid, "bye", acts="bye()")
    assert r.json()["ended"] is True
    error(say(client, sid, "after", acts="hello()"), 409)
    assert say(client, sid, "bye", acts="bye()").json() == r.json()


def test_idle_session_is_410_and_counted_as_failure(client):
    svc = client.app.state.trials
    sid = start(client)["session_id"]
    with svc.db.write.begin() as s:
        sess = s.get(DialogueSession, sid)
        sess.last_activity_at = sess.last_activity_at - timedelta(seconds=svc.idle_timeout_s + 5)
    error(say(client, sid, "t1", acts="inform(type=bar)"), 410)
    error(say(client, sid, "t2", acts="inform(type=bar)"), 410)
    t = client.get(f"/api/v1/sessions/{sid}").json()
    assert t["expired"] is True and t["ended_by"] == "timeout"
    row = client.get(f"/api/v1/admin/sessions/{sid}", headers=ADMIN).json()
    assert row["success"] is False


def test_the_rate_limit_is_per_session_not_per_address(make_client):
    c = make_client(rate_limit_per_minute=3, sessions_per_ip_per_minute=100)
    a, b = start(c)["session_id"], start(c)["session_id"]
    codes = [c.get(f"/api/v1/sessions/{a}").status_code for _ in range(4)]
    assert codes[:3] == [200, 200, 200] and codes[3] == 429
    r = say(c, a, "t1", acts="inform(type=bar)")
    assert error(r, 429)["details"]["retry_after_s"] > 0 and int(r.headers["retry-after"]) >= 1
    assert [c.get(f"/api/v1/sessions/{b}").status_code for _ in range(3)] == [200, 200, 200]
    assert [c.get("/api/v1/trial").status_code for _ in range(10)] == [200] * 10


def test_a_lab_of_200_behind_one_address_is_not_rate_limited_at_the_defaults(make_client):
    """Each starts a session, says two things and reloads: 800 requests from one address."""
    from server.settings import Settings

    d = Settings.model_fields
    c = make_client(rate_limit_per_minute=d["rate_limit_per_minute"].default,
                    sessions_per_ip_per_minute=d["sessions_per_ip_per_minute"].default,
                    sessions_per_participant_per_minute=d["sessions_per_participant_per_minute"].default)
    sids = [start(c, participant_id=f"lab-{k}")["session_id"] for k in range(200)]
    for sid in sids:
        assert say(c, sid, "t1", acts="inform(type=bar)").status_code == 200
        assert say(c, sid, "t2", acts="inform(area=north)").status_code == 200
        assert c.get(f"/api/v1/sessions/{sid}").status_code == 200


def test_only_starting_sessions_is_limited_by_address(make_client):
    c = make_client(rate_limit_per_minute=100, sessions_per_ip_per_minute=2)
    start(c), start(c)
    r = c.post("/api/v1/sessions", json={"consent_version": "1"})
    assert error(r, 429)["code"] == "rate_limited" and "retry-after" in r.headers


def test_one_participant_id_cannot_start_sessions_without_limit(make_client):
    c = make_client(rate_limit_per_minute=100, sessions_per_ip_per_minute=100, sessions_per_participant_per_minute=2)
    start(c, participant_id="P1"), start(c, participant_id="P1")
    error(c.post("/api/v1/sessions", json={"consent_version": "1", "participant_id": "P1"}), 429)
    start(c, participant_id="P2")


def test_no_rate_limit_at_all_with_zero(make_client):
    c = make_client(rate_limit_per_minute=0, sessions_per_ip_per_minute=1, sessions_per_participant_per_minute=1)
    for _ in range(3):
        start(c, participant_id="P1")


@pytest.mark.parametrize("path", ["/api/v1/admin/trials", "/api/v1/admin/conditions", "/api/v1/admin/sessions",
                                  "/api/v1/admin/export", "/api/v1/admin/export/manifest"])
def test_admin_needs_the_token(client, path):
    assert error(client.get(path), 401)["code"] == "missing_token"
    assert error(client.get(path, headers={"Authorization": "Bearer wrong"}), 403)["code"] == "wrong_token"
    assert error(client.get(path, headers={"Authorization": "Basic abc"}), 401)
    assert client.get(path, headers=ADMIN).status_code == 200


def test_admin_unknowns_are_404(client):
    error(client.get("/api/v1/admin/conditions/999/metrics", headers=ADMIN), 404)
    error(client.get("/api/v1/admin/sessions/nope", headers=ADMIN), 404)
    error(client.post("/api/v1/admin/conditions/1/rollback", json={"snapshot_id": 999}, headers=ADMIN), 404)
    error(client.get("/api/v1/admin/export?format=xls", headers=ADMIN), 422)


@pytest.mark.parametrize("field", ["text", "participant_id", "comment"])
def test_lone_surrogates_are_refused_not_a_server_error(client, field):
    sid = start(client)["session_id"]
    bodies = {"text": (f"/api/v1/sessions/{sid}/turns", {"turn_id": "t", "text": "x\ud800y"}),
              "participant_id": ("/api/v1/sessions", {"consent_version": "1", "participant_id": "p\udc00"}),
              "comment": (f"/api/v1/sessions/{sid}/end", {"comment": "c\udc00"})}
    path, body = bodies[field]
    r = client.post(path, content=json.dumps(body), headers={"content-type": "application/json"})
    assert r.status_code == 422 and field in r.json()["error"]["message"]


@pytest.mark.parametrize("value", ["0.5", "1700000000", "tomorrow"])
def test_a_date_filter_is_iso_text(client, value):
    for path in ("/api/v1/admin/sessions", "/api/v1/admin/export", "/api/v1/admin/export/manifest"):
        error(client.get(path, params={"until": value}, headers=ADMIN), 422)


def test_a_date_filter_at_the_calendars_ends_is_that_bound(client):
    start(client)
    for until, n in (("0001-01-01T00:01:00+02:03", 0), ("9999-12-31T23:59:00-05:00", 1), ("2999-01-01T00:00:00Z", 1)):
        r = client.get("/api/v1/admin/sessions", params={"until": until}, headers=ADMIN)
        assert r.status_code == 200 and len(r.json()) == n, (until, r.text)


@pytest.mark.parametrize("path", ["/api/v1/admin/export/manifest?conditon_id=2", "/api/v1/admin/sessions?limit=2&x=1",
                                  "/api/v1/trial?debug=1", "/api/v1/admin/trials?=", "/api/v1/sessions/abc?x=1"])
def test_an_unknown_query_parameter_is_422(client, path):
    body = error(client.get(path, headers=ADMIN), 422)
    assert body["code"] == "unknown_query_parameter"
    assert client.get("/?PROLIFIC_PID=abc&STUDY_ID=x").status_code == 200
