"""kill -9 mid-load: every acknowledged turn and appraisal survives, and the policy restarts at its log's head."""

from __future__ import annotations

import os
import signal
import subprocess
import threading
import time
from pathlib import Path

import httpx
import pytest

from server_helpers import ADMIN, TOKEN
from serving import free_port, start_server

pytestmark = pytest.mark.slow
UTTERANCES = ["inform(type=restaurant)", "inform(food=chinese)", "inform(area=north)", "inform(pricerange=cheap)",
              "request(phone)", "inform(food=italian)", "request(addr)", "inform(area=south)"]


def serve(db: Path, port: int) -> subprocess.Popen:
    env = {**os.environ, "SOCIALDM_DATABASE_URL": f"sqlite:///{db}", "SOCIALDM_ADMIN_TOKEN": TOKEN,
           "SOCIALDM_DEV": "0", "SOCIALDM_RATE_LIMIT_PER_MINUTE": "0", "SOCIALDM_CHECKPOINT_EVERY": "7"}
    env.pop("SOCIALDM_TRIAL", None)
    return start_server(port, env)


def test_sigkill_loses_nothing_acknowledged(tmp_path):
    db = tmp_path / "crash.sqlite3"
    port = free_port()
    base = f"http://127.0.0.1:{port}/api/v1"
    proc = serve(db, port)
    acked_turns: list[tuple[str, int]] = []
    acked_clicks: list[tuple[str, str]] = []
    stop = threading.Event()

    def participant(k: int) -> None:
        with httpx.Client(timeout=5) as c:
            try:
                sid = c.post(f"{base}/sessions", json={"consent_version": "1"}).json()["session_id"]
                for i in range(200):
                    if stop.is_set():
                        return
                    fid = f"f{k}-{i}"
                    if c.post(f"{base}/sessions/{sid}/turns/{i}/appraisal",
                               json={"feedback_id": fid, "value": 1}).status_code == 200:
                        acked_clicks.append((sid, fid))
                    r = c.post(f"{base}/sessions/{sid}/turns",
                               json={"turn_id": f"t{k}-{i}", "acts": [{"acts": UTTERANCES[i % 8], "score": 0.9}]})
                    if r.status_code != 200:
                        return
                    acked_turns.append((sid, r.json()["index"]))
                    if r.json()["ended"]:
                        sid = c.post(f"{base}/sessions", json={"consent_version": "1"}).json()["session_id"]
                        i = -1
            except httpx.HTTPError:
                return

    threads = [threading.Thread(target=participant, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    deadline = time.monotonic() + 30
    while len(acked_turns) < 25 and time.monotonic() < deadline:
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    stop.set()
    for t in threads:
        t.join()
    assert len(acked_turns) >= 10

    proc = serve(db, port)
    try:
        with httpx.Client(timeout=10, headers=ADMIN) as c:
            for sid in {s for s, _ in acked_turns}:
                log = c.get(f"{base}/admin/sessions/{sid}").json()
                indices = [t["index"] for t in log["turns"]]
                assert indices == list(range(len(indices)))
                assert {i for s, i in acked_turns if s == sid} <= set(indices)
                stored = {a["feedback_id"] for t in log["turns"] for a in t["appraisals"]}
                assert {f for s, f in acked_clicks if s == sid} <= stored
            conds = c.get(f"{base}/admin/conditions").json()
            total_learned = 0
            sessions = c.get(f"{base}/admin/sessions?limit=1000").json()
            for x in sessions:
                log = c.get(f"{base}/admin/sessions/{x['session_id']}").json()
                total_learned += sum(t["update_seq"] is not None for t in log["turns"])
            assert sum(cd["updates"] for cd in conds) == sum(cd["policy_version"] for cd in conds) == total_learned
            sid = c.post(f"{base}/sessions", json={"consent_version": "1"}).json()["session_id"]
            r = c.post(f"{base}/sessions/{sid}/turns", json={"turn_id": "after", "text": "a cheap hotel"})
            assert r.status_code == 200
    finally:
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=30)
