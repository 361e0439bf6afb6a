"""Exports parse back with the manifest's row counts and carry pseudonyms only."""

from __future__ import annotations

import csv
import io
import json

import pandas as pd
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
            client.post(f"/api/v1/sessions/{sid}/end", json={"task_success": k == 0, "rating": 4 + k,
                                                             "comment": f"comment {k}, with a comma"})
        sids.append(sid)
    return sids


def turn_count(client, sids) -> int:
    return sum(len(client.get(f"/api/v1/admin/sessions/{sid}", headers=ADMIN).json()["turns"]) for sid in sids)


def test_formats_parse_back_with_the_manifest_counts(client):
    sids = populate(client)
    manifest = client.get("/api/v1/admin/export/manifest", headers=ADMIN).json()
    assert manifest["sessions"] == 3 and manifest["rows"] == turn_count(client, sids) >= 6
    names = [c["name"] for c in manifest["tables"]["turns"]["columns"]]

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


def test_the_sessions_table_holds_each_sessions_end_answers_and_code(client):
    sids = populate(client)
    logs = {sid: client.get(f"/api/v1/admin/sessions/{sid}", headers=ADMIN).json() for sid in sids}
    manifest = client.get("/api/v1/admin/export/manifest", headers=ADMIN).json()
    names = [c["name"] for c in manifest["tables"]["sessions"]["columns"]]
    assert {"participant", "condition", "scenario_id", "started_at", "ended_at", "ended_by", "success",
            "answer_task_success", "answer_rating", "answer_comment", "completion_code", "turns",
            "appraisals_pos", "appraisals_neg", "task_return"} <= set(names)

    r = client.get("/api/v1/admin/export?table=sessions&format=parquet", headers=ADMIN)
    assert r.status_code == 200 and 'filename="socialdm-sessions.parquet"' in r.headers["content-disposition"]
    table = pq.read_table(io.BytesIO(r.content))
    frame = pd.read_parquet(io.BytesIO(r.content))
    csv_frame = pd.read_csv(io.StringIO(client.get("/api/v1/admin/export?table=sessions&format=csv",
                                                   headers=ADMIN).text))
    jsonl = [json.loads(x) for x in client.get("/api/v1/admin/export?table=sessions", headers=ADMIN).text.splitlines()]
    assert table.num_rows == len(frame) == len(csv_frame) == len(jsonl) == manifest["sessions"] == 3
    assert table.column_names == list(frame.columns) == list(csv_frame.columns) == list(jsonl[0]) == names

    by_id = frame.set_index("session_id")
    for k, sid in enumerate(sids):
        log, row = logs[sid], by_id.loc[sid]
        assert row["participant"] == log["participant"] and row["condition"] == log["condition"]
        assert row["scenario_id"] == log["scenario_id"] and row["turns"] == len(log["turns"])
        assert (row["appraisals_pos"], row["appraisals_neg"]) == (log["appraisals_pos"], log["appraisals_neg"])
        if k < 2:
            assert row["completion_code"] == log["completion_code"] and row["completion_code"].startswith("SDM-")
            assert bool(row["answer_task_success"]) == (k == 0) and row["answer_rating"] == 4 + k
            assert row["answer_comment"] == f"comment {k}, with a comma"
            assert row["ended_by"] == log["ended_by"] and bool(row["success"]) == log["success"]
            assert row["task_return"] == log["task_return"]
        else:
            assert pd.isna(row["completion_code"]) and pd.isna(row["answer_rating"]) and pd.isna(row["ended_at"])
    assert set(csv_frame["completion_code"].dropna()) == {logs[sid]["completion_code"] for sid in sids[:2]}
    assert not any(pid in r.content.decode("latin-1") + json.dumps(jsonl) for pid in RAW_IDS)


def test_the_sessions_table_takes_the_same_filters(client):
    populate(client)
    for c in client.get("/api/v1/admin/conditions", headers=ADMIN).json():
        q = f"table=sessions&format=jsonl&condition_id={c['condition_id']}"
        rows = [json.loads(x) for x in client.get(f"/api/v1/admin/export?{q}", headers=ADMIN).text.splitlines()]
        m = client.get(f"/api/v1/admin/export/manifest?condition_id={c['condition_id']}", headers=ADMIN).json()
        assert len(rows) == m["sessions"] and all(x["condition"] == c["name"] for x in rows)


def test_the_session_list_is_newest_first(client):
    populate(client)
    started = [x["started_at"] for x in client.get("/api/v1/admin/sessions", headers=ADMIN).json()]
    assert started == sorted(started, reverse=True) and len(set(started)) == 3
