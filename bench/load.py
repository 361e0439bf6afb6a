"""Load test of a running trial server: N concurrent simulated participants talk, rate and finish dialogues.

Run: ``.venv/bin/python bench/load.py --url http://127.0.0.1:8000 --clients 8 --dialogues 80``
Prints turns/s, latency percentiles, error counts and the machine it ran on.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import random
import threading
import time

import httpx
import numpy as np

SCRIPTS = [
    ["I want a cheap chinese restaurant", "what is the phone number", "thank you goodbye"],
    ["a four star hotel with parking", "how much are the rooms", "bye"],
    ["I'm looking for a bar in the east that plays jazz", "cheap please", "what's the phone number", "goodbye"],
    ["expensive french food", "the address please", "and the phone number", "thanks bye"],
]


def participant(base: str, n: int, seed: int, lat: list, errors: dict, lock: threading.Lock) -> None:
    rnd = random.Random(seed)
    with httpx.Client(base_url=base, timeout=30) as c:
        for d in range(n):
            try:
                sid = c.post("/api/v1/sessions", json={"consent_version": "1", "participant_id": f"load-{seed}-{d}"}).json()["session_id"]
                index = 0
                for i, text in enumerate(rnd.choice(SCRIPTS)):
                    c.post(f"/api/v1/sessions/{sid}/turns/{index}/appraisal",
                           json={"feedback_id": f"f{i}", "value": rnd.choice((1, -1))})
                    t0 = time.perf_counter()
                    r = c.post(f"/api/v1/sessions/{sid}/turns", json={"turn_id": f"t{i}", "text": text})
                    with lock:
                        lat.append(time.perf_counter() - t0)
                    if r.status_code != 200:
                        with lock:
                            errors[r.status_code] = errors.get(r.status_code, 0) + 1
                        break
                    index = r.json()["index"]
                    if r.json()["ended"]:
                        break
                c.post(f"/api/v1/sessions/{sid}/end", json={"task_success": True})
            except httpx.HTTPError as e:
                with lock:
                    errors[type(e).__name__] = errors.get(type(e).__name__, 0) + 1


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--url", default="http://127.0.0.1:8000")
    ap.add_argument("--clients", type=int, default=8)
    ap.add_argument("--dialogues", type=int, default=80, help="in total, split over the clients")
    args = ap.parse_args()
    lat: list[float] = []
    errors: dict = {}
    lock = threading.Lock()
    per = max(1, args.dialogues // args.clients)
    t0 = time.perf_counter()
    threads = [threading.Thread(target=participant, args=(args.url, per, k, lat, errors, lock)) for k in range(args.clients)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    wall = time.perf_counter() - t0
    a = np.asarray(lat) * 1000
    print(json.dumps({
        "clients": args.clients, "dialogues": per * args.clients, "turns": len(lat), "seconds": round(wall, 2),
        "turns_per_s": round(len(lat) / wall, 1) if wall else None,
        "latency_ms": {p: round(float(np.percentile(a, q)), 1) for p, q in (("p50", 50), ("p95", 95), ("p99", 99))} if len(a) else None,
        "errors": errors, "machine": {"python": platform.python_version(), "platform": platform.platform(),
                                      "cpus": os.cpu_count()}}))


if __name__ == "__main__":
    main()
