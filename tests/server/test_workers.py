"""Four uvicorn worker processes on one PostgreSQL database serve one trial: any worker serves any session,
turns stay in order, and no policy update is lost (updates applied == transitions completed)."""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor

import httpx
import pytest

from server_helpers import ADMIN, TOKEN
from serving import free_port, start_server, stop_server

pytestmark = pytest.mark.slow
SCRIPT = ["inform(type=restaurant)", "inform(food=chinese)", "inform(area=north)", "inform(pricerange=cheap)",
          "request(phone)", "inform(food=italian)", "request(addr)", "thankyou()|bye()"]


def test_four_workers_share_sessions_and_lose_no_update(pg_url):
    port = free_port()
    env = {**os.environ, "SOCIALDM_DATABASE_URL": pg_url, "SOCIALDM_ADMIN_TOKEN": TOKEN, "SOCIALDM_DEV": "0",
           "SOCIALDM_RATE_LIMIT_PER_MINUTE": "0"}
    env.pop("SOCIALDM_TRIAL", None)
    proc = start_server(port, env, "--workers", "4", timeout=90)
    base = f"http://127.0.0.1:{port}"
    try:
        def dialogue(k: int) -> str:
            # a fresh connection per request, so the kernel spreads them over the workers
            r = httpx.post(f"{base}/api/v1/sessions", json={"consent_version": "1"}, timeout=30)
            assert r.status_code == 201, r.text
            sid = r.json()["session_id"]
            for i, acts in enumerate(SCRIPT):
                r = httpx.post(f"{base}/api/v1/sessions/{sid}/turns",
                               json={"turn_id": f"{k}-{i}", "acts": [{"acts": acts, "score": 0.9}]}, timeout=30)
                if r.status_code == 409:  # the dialogue has ended
                    break
                assert r.status_code == 200, r.text
                if i % 2 == 0:
                    httpx.post(f"{base}/api/v1/sessions/{sid}/turns/{r.json()['index']}/appraisal",
                               json={"feedback_id": f"{k}-{i}", "value": 1 if k % 2 else -1}, timeout=30)
                if r.json()["ended"]:
                    break
            r = httpx.post(f"{base}/api/v1/sessions/{sid}/end", json={"task_success": True, "rating": 4}, timeout=30)
            assert r.status_code == 200, r.text
            return sid

        with ThreadPoolExecutor(max_workers=8) as pool:
            sids = list(pool.map(dialogue, range(16)))
        conditions = httpx.get(f"{base}/api/v1/admin/conditions", headers=ADMIN, timeout=30).json()
        learned: dict[str, int] = {}
        for sid in sids:
            log = httpx.get(f"{base}/api/v1/admin/sessions/{sid}", headers=ADMIN, timeout=30).json()
            assert [t["index"] for t in log["turns"]] == list(range(len(log["turns"])))
            learned[log["condition"]] = learned.get(log["condition"], 0) + sum(t["update_seq"] is not None for t in log["turns"])
        for c in conditions:
            if c["learner"] != "expert" and c["name"] in learned:
                assert c["updates"] == c["policy_version"] == learned[c["name"]] > 0, c
        assert set(learned) == {"baseline", "social"}  # balanced randomisation reached both conditions
    finally:
        stop_server(proc)
