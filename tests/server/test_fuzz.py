"""Schemathesis fuzzing from the OpenAPI schema: no input gives a 5xx, and every error has the JSON body."""

from __future__ import annotations

import pytest
import schemathesis
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, given, settings, strategies as st

from server_helpers import ADMIN, make_settings, start
from server import migrate
from server.app import create_app

pytestmark = pytest.mark.slow


@pytest.fixture
def app(tmp_path):
    url = f"sqlite:///{tmp_path / 'fuzz.sqlite3'}"
    migrate.upgrade(url)
    app = create_app(make_settings(url), sweep=False)
    start(TestClient(app))
    yield app
    app.state.trials.db.dispose()


def test_no_server_errors(app):
    schema = schemathesis.openapi.from_asgi("/openapi.json", app)
    operations = [r.ok() for r in schema.get_all_operations()]
    assert len(operations) >= 15
    strategy = st.one_of([op.as_strategy() for op in operations])

    @given(case=strategy)
    @settings(max_examples=300, deadline=None, suppress_health_check=list(HealthCheck), database=None)
    def check(case) -> None:
        response = case.call(headers=ADMIN if case.path.startswith("/api/v1/admin") else None)
        assert response.status_code < 500, (case.method, case.formatted_path, case.body, response.text)
        if response.status_code >= 400:
            body = response.json()
            assert body["error"]["code"] and body["error"]["message"]

    check()


def test_any_turn_body_on_a_live_session_is_answered_without_5xx(app):
    client = TestClient(app)
    sid = start(client)["session_id"]
    text = st.text(max_size=80)
    hyp = st.fixed_dictionaries({"transcript": text, "confidence": st.floats(-1, 2)})
    act = st.fixed_dictionaries({"acts": st.one_of(text, st.sampled_from(["inform(food=chinese)", "bye()", "x(y=z"])),
                                 "score": st.floats(0, 1)})
    body = st.fixed_dictionaries({"turn_id": text}, optional={
        "text": st.one_of(text, st.integers(), st.none()), "nbest": st.lists(hyp, max_size=12),
        "acts": st.lists(act, max_size=3)})

    @given(b=body)
    @settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck), database=None)
    def check(b) -> None:
        r = client.post(f"/api/v1/sessions/{sid}/turns", json=b)
        assert r.status_code in (200, 409, 413, 422), (b, r.text)
        if r.status_code != 200:
            assert r.json()["error"]["code"]

    check()
    log = client.get(f"/api/v1/admin/sessions/{sid}", headers=ADMIN).json()
    assert [t["index"] for t in log["turns"]] == list(range(len(log["turns"])))
