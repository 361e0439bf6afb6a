"""Schemathesis fuzzing from the OpenAPI schema: no input gives a 5xx, and every error has the JSON body."""

from __future__ import annotations

import pytest
import schemathesis
from schemathesis import GenerationMode
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, given, settings, strategies as st

from server_helpers import ADMIN, TOKEN, make_settings, start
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


@pytest.mark.parametrize("mode", ["positive", "negative"])
def test_the_api_conforms_to_its_openapi_schema_under_every_check(app, mode):
    """Schemathesis with all its checks: no 5xx, every status and content type documented, replies match their
    schemas, schema-valid requests accepted and schema-invalid ones refused, wrong methods 405 with Allow."""
    config = schemathesis.Config.from_dict({"auth": {"openapi": {"adminToken": {"bearer": TOKEN}}}})
    schema = schemathesis.openapi.from_asgi("/openapi.json", app, config=config)
    operations = [r.ok() for r in schema.get_all_operations()]
    assert len(operations) >= 20
    strategy = st.one_of([op.as_strategy(generation_mode=GenerationMode(mode)) for op in operations])

    @given(case=strategy)
    @settings(max_examples=250, deadline=None, suppress_health_check=list(HealthCheck), database=None)
    def check(case) -> None:
        response = case.call_and_validate()
        if response.status_code >= 400 and response.status_code != 503:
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
