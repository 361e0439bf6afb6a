"""Exports parse back with the manifest's row counts and carry pseudonyms only."""

from __future__ import annotations

import csv
import io
import json

import pyarrow.parquet as pq

from server_helpers import ADMIN, rate, say, start

RAW_IDS = ["prolific-AAA111", "prolific-BBB222", "prolific-CCC333"]


def populate(client) -> list[str]:
    sids = []
    for k, pid in enumerate(RAW_IDS):
        sid = start(client, participant_id=pid)["session_id"]
        rate(client, sid, 0, f"f{k}", 1)
        say(client, sid, "t1", acts="inform(type=restaurant,food=indian)")
        if k < 2:
            say(client, sid, "t2", acts="request(phone)")
            client.post(f"/api/v1/sessions/{sid}/end", json={"task_success": True})
        sids.append(sid)
    return sids


def turn_count(client, sids) -> int:
    return sum(len(client.get(f"/api/v1/admin/sessions/{sid}", headers=ADMIN).json()["turns"]) for sid in sids)


def test_formats_parse_back_with_the_manifest_counts(client):
    sids = populate(client)
    manifest = client.get("/api/v1/admin/export/manifest", headers=ADMIN).json()
    assert manifest["sessions"] == 3 and manifest["rows"] == turn_count(client, sids) >= 6
    names = [c["name"] for c in manifest["columns"]]

    r = client.get("/api/v1/admin/export?format=jsonl", headers=ADMIN)
    assert r.status_code == 200 and r.headers["content-type"].startswith("application/x-ndjson")
    rows = [json.loads(line) for line in r.text.splitlines()]
    assert len(rows) == manifest["rows"] and list(rows[0]) == names

    r = client.get("/api/v1/admin/export?format=csv", headers=ADMIN)
    rows_csv = list(csv.DictReader(io.StringIO(r.text)))
    assert len(rows_csv) == manifest["rows"]

    r = client.get("/api/v1/admin/export?format=parquet", headers=ADMIN)
    table = pq.read_table(io.BytesIO(r.content))
    assert table.num_rows == manifest["rows"] and table.column_names == names

    for text in (r.content.decode("latin-1"), json.dumps(rows), json.dumps(rows_csv)):
        assert not any(pid in text for pid in RAW_IDS)
    assert {x["participant"] for x in rows} == {x["participant"] for x in rows_csv}
    assert all(x["participant"].startswith("p-") for x in rows)


def test_filters_apply_to_export_and_manifest(client):
    sids = populate(client)
    conds = client.get("/api/v1/admin/conditions", headers=ADMIN).json()
    total = 0
    for c in conds:
        q = f"condition_id={c['condition_id']}"
        m = client.get(f"/api/v1/admin/export/manifest?{q}", headers=ADMIN).json()
        rows = client.get(f"/api/v1/admin/export?format=jsonl&{q}", headers=ADMIN).text.splitlines()
        assert len(rows) == m["rows"] and m["filters"] == {"condition_id": c["condition_id"]}
        assert all(json.loads(x)["condition"] == c["name"] for x in rows)
        total += m["rows"]
    assert total == turn_count(client, sids)
    m = client.get("/api/v1/admin/export/manifest?since=2999-01-01T00:00:00Z", headers=ADMIN).json()
    assert m["rows"] == 0 and client.get("/api/v1/admin/export?since=2999-01-01T00:00:00Z", headers=ADMIN).text == ""


def test_session_list_filters(client):
    populate(client)
    all_ = client.get("/api/v1/admin/sessions", headers=ADMIN).json()
    open_ = client.get("/api/v1/admin/sessions?outcome=open", headers=ADMIN).json()
    assert len(all_) == 3 and len(open_) == 1 and open_[0]["ended_at"] is None
    assert not any(pid in json.dumps(all_) for pid in RAW_IDS)
    assert len(client.get("/api/v1/admin/sessions?limit=2", headers=ADMIN).json()) == 2
    assert len(client.get("/api/v1/admin/sessions?limit=2&offset=2", headers=ADMIN).json()) == 1
