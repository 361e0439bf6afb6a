"""Load test of a running trial server: concurrent simulated participants talk, rate and finish dialogues.

Each participant is the project's simulated user (``dm_core.simulation.UserSimulator``) given the session's
scenario as its goal; it types what ``dm_core.nlg.UserNLG`` renders for its act, so the server runs the whole
text pipeline, and it posts its thumbs up/down when it has one. The same clients then hit a trivial endpoint
(``GET /api/v1/trial``) as many times, as the floor of the HTTP stack. Bounded by ``--dialogues`` and
``--max-seconds``; only a server on this machine (127.0.0.1 / localhost) is accepted.

Run: ``.venv/bin/python bench/load.py --url http://127.0.0.1:8000 --clients 8 --dialogues 160``
(``--pause 1`` for participants who think about a second between turns; ``--server-pid PID`` adds the server
process's CPU time per turn, from ``/proc/PID/stat``, which other load on the machine barely moves). Start the
server with ``SOCIALDM_RATE_LIMIT_PER_MINUTE=0``. Prints one JSON object: turns/s and p50/p95/p99 of the turn
requests, the same for the floor, error counts, and the machine.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import threading
import time
from urllib.parse import urlparse

import httpx
import numpy as np

LOCAL_HOSTS = ("127.0.0.1", "localhost", "::1")


class Tally:
    """Latencies and errors shared by the client threads."""

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.latency: list[float] = []
        self.errors: dict[str, int] = {}
        self.dialogues = 0

    def seen(self, seconds: float) -> None:
        with self.lock:
            self.latency.append(seconds)

    def error(self, kind: str) -> None:
        with self.lock:
            self.errors[kind] = self.errors.get(kind, 0) + 1


def participant(base: str, dialogues: int, seed: int, pause: float, deadline: float, tally: Tally) -> int:
    """One simulated participant doing up to ``dialogues`` dialogues; returns how many turns it took."""
    from dm_core.domain import load_domain
    from dm_core.nlg import UserNLG
    from dm_core.simulation import Goal, UserSimulator

    rng = np.random.default_rng([seed, 7])
    turns = 0
    with httpx.Client(base_url=base, timeout=30) as c:
        domain = load_domain(c.get("/api/v1/trial").json()["domain"])
        user = UserSimulator(domain, rng=rng.spawn(1)[0])
        words = UserNLG(domain, rng=rng.spawn(1)[0])
        for d in range(dialogues):
            if time.monotonic() > deadline:
                break
            try:
                r = c.post("/api/v1/sessions", json={"consent_version": "1", "participant_id": f"load-{seed}-{d}"})
                if r.status_code != 201:
                    tally.error(f"session {r.status_code}")
                    continue
                s = r.json()
                sc = s.get("scenario")
                user.reset(Goal(dict(sc["constraints"]), list(sc.get("requests", []))) if sc else None)
                sid, turn = s["session_id"], s["turn"]
                for i in range(60):
                    reply = user.reply(turn["act"])
                    if reply.appraisal:
                        c.post(f"/api/v1/sessions/{sid}/turns/{turn['index']}/appraisal",
                               json={"feedback_id": f"f{i}", "value": int(reply.appraisal)})
                    if pause:
                        time.sleep(pause * rng.uniform(0.5, 1.5))
                    t0 = time.perf_counter()
                    r = c.post(f"/api/v1/sessions/{sid}/turns", json={"turn_id": f"t{i}", "text": words.render(reply.true_act)})
                    tally.seen(time.perf_counter() - t0)
                    turns += 1
                    if r.status_code != 200:
                        tally.error(f"turn {r.status_code}")
                        break
                    turn = r.json()
                    if turn["ended"] or time.monotonic() > deadline:
                        break
                c.post(f"/api/v1/sessions/{sid}/end", json={"task_success": user.success()})
                with tally.lock:
                    tally.dialogues += 1
            except httpx.HTTPError as e:
                tally.error(type(e).__name__)
    return turns


def floor(base: str, n: int, pause: float, seed: int, tally: Tally) -> None:
    """``n`` requests to a trivial endpoint with the same client and pauses."""
    rng = np.random.default_rng([seed, 8])
    with httpx.Client(base_url=base, timeout=30) as c:
        for _ in range(n):
            if pause:
                time.sleep(pause * rng.uniform(0.5, 1.5))
            t0 = time.perf_counter()
            try:
                r = c.get("/api/v1/trial")
                tally.seen(time.perf_counter() - t0)
                if r.status_code != 200:
                    tally.error(f"floor {r.status_code}")
            except httpx.HTTPError as e:
                tally.error(type(e).__name__)


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of process ``pid`` so far (all its threads), from /proc."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def run(threads: list[threading.Thread]) -> float:
    t0 = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return time.perf_counter() - t0


def summary(tally: Tally, wall: float) -> dict:
    a = np.asarray(tally.latency) * 1000
    return {"requests": len(a), "seconds": round(wall, 2), "per_s": round(len(a) / wall, 1) if wall else None,
            "latency_ms": {p: round(float(np.percentile(a, q)), 1) for p, q in (("p50", 50), ("p95", 95), ("p99", 99))}
            if len(a) else None, "errors": tally.errors}


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--url", default="http://127.0.0.1:8000")
    ap.add_argument("--clients", type=int, default=8)
    ap.add_argument("--dialogues", type=int, default=160, help="at most this many in total, split over the clients")
    ap.add_argument("--pause", type=float, default=0.0, help="mean think time before each turn, seconds")
    ap.add_argument("--max-seconds", type=float, default=120.0, help="no new dialogue or turn after this")
    ap.add_argument("--no-floor", action="store_true", help="skip the trivial-endpoint run")
    ap.add_argument("--server-pid", type=int, default=None, help="report this server process's CPU ms per turn")
    args = ap.parse_args(argv)
    if urlparse(args.url).hostname not in LOCAL_HOSTS:
        ap.error("--url must point at this machine (127.0.0.1 or localhost)")
    if not (1 <= args.clients <= 200 and 1 <= args.dialogues <= 5000):
        ap.error("--clients must be in 1..200 and --dialogues in 1..5000")
    per = max(1, args.dialogues // args.clients)
    deadline = time.monotonic() + args.max_seconds
    tally = Tally()
    counts = [0] * args.clients

    def client(k: int) -> None:
        counts[k] = participant(args.url, per, k, args.pause, deadline, tally)

    cpu0 = cpu_seconds(args.server_pid) if args.server_pid else None
    wall = run([threading.Thread(target=client, args=(k,)) for k in range(args.clients)])
    out = {"clients": args.clients, "pause_s": args.pause, "dialogues": tally.dialogues,
           "turns": summary(tally, wall)}
    out["turns_per_s"] = out["turns"]["per_s"]
    if cpu0 is not None and tally.latency:
        cpu = cpu_seconds(args.server_pid) - cpu0
        out["server_cpu"] = {"seconds": round(cpu, 2), "ms_per_turn": round(1000 * cpu / len(tally.latency), 2),
                             "turns_per_cpu_s": round(len(tally.latency) / cpu, 1) if cpu else None}
    if not args.no_floor:
        ft = Tally()
        fwall = run([threading.Thread(target=floor, args=(args.url, counts[k], args.pause, k, ft))
                     for k in range(args.clients)])
        out["floor"] = summary(ft, fwall)
    out["machine"] = {"python": platform.python_version(), "platform": platform.platform(), "cpus": os.cpu_count(),
                      "load_avg": [round(x, 2) for x in os.getloadavg()]}
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
