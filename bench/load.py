"""Load test of a running trial server: concurrent simulated participants talk, rate and finish dialogues.

Each participant is the project's simulated user (``dm_core.simulation.UserSimulator``) given the session's
scenario as its goal; it types what ``dm_core.nlg.UserNLG`` renders for its act, so the server runs the whole
text pipeline, and it posts its thumbs up/down when it has one. The same clients then hit a trivial endpoint
(``GET /healthz``, ``--floor-path``) as many times, as the floor of the HTTP stack. Bounded by ``--dialogues`` and
``--max-seconds``; only a server on this machine (127.0.0.1 / localhost) is accepted.

``--in-process sqlite:////tmp/x.sqlite3`` (a fresh database) runs the same participants against a
``TrialService`` in this process, with no HTTP: the latencies are of ``take_turn`` itself and ``service_cpu`` is
the CPU time of the calling threads in the service's calls per turn, to set against ``--server-pid``'s figure;
``process_cpu`` is this process's CPU time per turn over the run (the simulated participants included).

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

from dm_core.domain import load_domain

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


class OverHttp:
    """The participant calls as HTTP requests to the server at ``base``: (status, JSON body)."""

    def __init__(self, base: str) -> None:
        self.base = base

    def __enter__(self) -> "OverHttp":
        self.c = httpx.Client(base_url=self.base, timeout=30)
        return self

    def __exit__(self, *exc: object) -> None:
        self.c.close()

    def call(self, method: str, path: str, body: dict | None = None) -> tuple[int, dict]:
        r = self.c.request(method, path, json=body)
        return r.status_code, r.json() if r.headers.get("content-type", "").startswith("application/json") else {}


class InProcess:
    """The same calls made on a ``TrialService`` directly (no HTTP); adds the calling thread's CPU to ``cpu``."""

    def __init__(self, service: object, cpu: list[float]) -> None:
        from server.schemas import AppraisalCreate, EndCreate, SessionCreate, TurnCreate

        self.service, self.cpu = service, cpu
        self.calls = {"sessions": (service.create_session, SessionCreate), "turns": (service.take_turn, TurnCreate),
                      "appraisal": (service.appraise, AppraisalCreate), "end": (service.end, EndCreate)}

    def __enter__(self) -> "InProcess":
        return self

    def __exit__(self, *exc: object) -> None:
        pass

    def call(self, method: str, path: str, body: dict | None = None) -> tuple[int, dict]:
        from server.errors import AppError

        if path == "/api/v1/trial":
            return 200, self.service.public()
        parts = path.split("/")[3:]  # sessions, SID, turns, INDEX, appraisal
        fn, schema = self.calls[parts[-1] if len(parts) > 1 else "sessions"]
        args = [parts[1]] if len(parts) > 1 else []
        if parts[-1] == "appraisal":
            args.append(int(parts[3]))
        t0 = time.thread_time()
        try:
            return 200 if len(parts) > 1 else 201, fn(*args, schema(**body))
        except AppError as e:
            return e.status, {"error": e.code}
        finally:
            self.cpu.append(time.thread_time() - t0)


def participant(transport: OverHttp | InProcess, domain: object, dialogues: int, seed: int, pause: float,
                deadline: float, tally: Tally) -> int:
    """One simulated participant doing up to ``dialogues`` dialogues; returns how many turns it took.

    With pauses, the participant arrives after a random wait of up to one and a half pauses, so that the clients'
    first sessions are spread out as people's arrivals are, not all sent at once.
    """
    from dm_core.nlg import UserNLG
    from dm_core.simulation import Goal, UserSimulator

    rng = np.random.default_rng([seed, 7])
    turns = 0
    with transport as c:
        if pause:
            time.sleep(pause * rng.uniform(0.0, 1.5))
        user = UserSimulator(domain, rng=rng.spawn(1)[0])
        words = UserNLG(domain, rng=rng.spawn(1)[0])
        for d in range(dialogues):
            if time.monotonic() > deadline:
                break
            try:
                status, s = c.call("POST", "/api/v1/sessions", {"consent_version": "1",
                                                                 "participant_id": f"load-{seed}-{d}"})
                if status != 201:
                    tally.error(f"session {status}")
                    continue
                sc = s.get("scenario")
                user.reset(Goal(dict(sc["constraints"]), list(sc.get("requests", []))) if sc else None)
                sid, turn = s["session_id"], s["turn"]
                for i in range(60):
                    reply = user.reply(turn["act"])
                    if reply.appraisal:
                        c.call("POST", f"/api/v1/sessions/{sid}/turns/{turn['index']}/appraisal",
                               {"feedback_id": f"f{i}", "value": int(reply.appraisal)})
                    if pause:
                        time.sleep(pause * rng.uniform(0.5, 1.5))
                    t0 = time.perf_counter()
                    status, turn = c.call("POST", f"/api/v1/sessions/{sid}/turns",
                                          {"turn_id": f"t{i}", "text": words.render(reply.true_act)})
                    tally.seen(time.perf_counter() - t0)
                    turns += 1
                    if status != 200:
                        tally.error(f"turn {status}")
                        break
                    if turn["ended"] or time.monotonic() > deadline:
                        break
                c.call("POST", f"/api/v1/sessions/{sid}/end", {"task_success": user.success()})
                with tally.lock:
                    tally.dialogues += 1
            except httpx.HTTPError as e:
                tally.error(type(e).__name__)
    return turns


def floor(base: str, path: str, n: int, pause: float, seed: int, tally: Tally) -> None:
    """``n`` requests to a trivial endpoint with the same client and pauses."""
    rng = np.random.default_rng([seed, 8])
    with httpx.Client(base_url=base, timeout=30) as c:
        for _ in range(n):
            if pause:
                time.sleep(pause * rng.uniform(0.5, 1.5))
            t0 = time.perf_counter()
            try:
                r = c.get(path)
                tally.seen(time.perf_counter() - t0)
                if r.status_code != 200:
                    tally.error(f"floor {r.status_code}")
            except httpx.HTTPError as e:
                tally.error(type(e).__name__)


def in_process(database_url: str) -> object:
    """A migrated, registered ``TrialService`` for the demo trial on ``database_url``."""
    from server import migrate
    from server.app import build_service
    from server.settings import Settings

    settings = Settings(database_url=database_url, dev=True, rate_limit_per_minute=0)
    migrate.upgrade(settings.database_url)
    return build_service(settings)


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
    ap.add_argument("--floor-path", default="/healthz", help="the trivial endpoint")
    ap.add_argument("--in-process", metavar="DATABASE_URL", default=None,
                    help="no server: a TrialService in this process on this (fresh) database")
    ap.add_argument("--server-pid", type=int, default=None, help="report this server process's CPU ms per turn")
    args = ap.parse_args(argv)
    if args.in_process is None and urlparse(args.url).hostname not in LOCAL_HOSTS:
        ap.error("--url must point at this machine (127.0.0.1 or localhost)")
    if not (1 <= args.clients <= 200 and 1 <= args.dialogues <= 5000):
        ap.error("--clients must be in 1..200 and --dialogues in 1..5000")
    per = max(1, args.dialogues // args.clients)
    deadline = time.monotonic() + args.max_seconds
    tally = Tally()
    counts = [0] * args.clients
    service, service_cpu = (in_process(args.in_process) if args.in_process else None), []

    def transport() -> OverHttp | InProcess:
        return OverHttp(args.url) if service is None else InProcess(service, service_cpu)

    with transport() as t:
        domain = load_domain(t.call("GET", "/api/v1/trial")[1]["domain"])  # one for every client (read-only)

    def client(k: int) -> None:
        counts[k] = participant(transport(), domain, per, k, args.pause, deadline, tally)

    cpu0 = cpu_seconds(args.server_pid) if args.server_pid else None
    proc0 = time.process_time()
    wall = run([threading.Thread(target=client, args=(k,)) for k in range(args.clients)])
    proc = time.process_time() - proc0
    out = {"clients": args.clients, "pause_s": args.pause, "dialogues": tally.dialogues,
           "turns": summary(tally, wall), "in_process": service is not None}
    out["turns_per_s"] = out["turns"]["per_s"]
    if service is not None and tally.latency:
        out["service_cpu"] = {"seconds": round(sum(service_cpu), 2),
                              "ms_per_turn": round(1000 * sum(service_cpu) / len(tally.latency), 2)}
        out["process_cpu"] = {"seconds": round(proc, 2), "ms_per_turn": round(1000 * proc / len(tally.latency), 2)}
        service.db.dispose()
    if cpu0 is not None and tally.latency:
        cpu = cpu_seconds(args.server_pid) - cpu0
        out["server_cpu"] = {"seconds": round(cpu, 2), "ms_per_turn": round(1000 * cpu / len(tally.latency), 2),
                             "turns_per_cpu_s": round(len(tally.latency) / cpu, 1) if cpu else None}
    if not args.no_floor and service is None:
        ft = Tally()
        fwall = run([threading.Thread(target=floor, args=(args.url, args.floor_path, counts[k], args.pause, k, ft))
                     for k in range(args.clients)])
        out["floor"] = summary(ft, fwall)
    out["machine"] = {"python": platform.python_version(), "platform": platform.platform(), "cpus": os.cpu_count(),
                      "load_avg": [round(x, 2) for x in os.getloadavg()]}
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
