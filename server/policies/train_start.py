"""Train the demo trial's starting policy in simulation and write ``towninfo-start.json`` beside this file.

Run: ``.venv/bin/python -m server.policies.train_start [dialogues]`` (default 1000; about 40 s on one core).
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

from dm_core.domain import load_domain
from dm_core.experiments.cli import get_condition
from dm_core.experiments.runner import make_policy, train
from dm_core.policy import save_policy

OUT = Path(__file__).resolve().parent / "towninfo-start.json"


def main(dialogues: int = 1000) -> dict:
    domain = load_domain("towninfo")
    cond = get_condition("baseline")
    policy = make_policy(cond, domain)
    t0 = time.perf_counter()
    results = train(policy, domain, cond, {"profile": "average", "error_rate": 0.15, "nbest": 3}, dialogues, [1, 11])
    save_policy(policy, OUT)
    last = results[-200:]
    return {"out": str(OUT), "dialogues": dialogues, "seconds": round(time.perf_counter() - t0, 1),
            "last200_success": sum(r.success for r in last) / len(last),
            "last200_return": sum(r.task_return for r in last) / len(last)}


if __name__ == "__main__":
    print(json.dumps(main(int(sys.argv[1]) if len(sys.argv) > 1 else 1000)))
