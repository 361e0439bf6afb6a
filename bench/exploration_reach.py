"""When a fresh KTD-Q learner first chooses each summary action, and its online success, per seed.

Trains the baseline condition (bonus-greedy) for ``--dialogues`` simulated dialogues at 15% semantic error,
3-best, once per seed, and prints the first dialogue in which each action was chosen (None: never) and the
online success over those dialogues. Issue 11 item 5: a seed that never tries ``inform`` cannot learn it.

    OMP_NUM_THREADS=1 .venv/bin/python bench/exploration_reach.py --domain camrestaurants --dialogues 60 --seeds 6
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from dm_core.agent import build_agent  # noqa: E402
from dm_core.domain import load_domain  # noqa: E402
from dm_core.experiments.conditions import get_condition  # noqa: E402
from dm_core.experiments.runner import train  # noqa: E402
from dm_core.summary import SUMMARY_ACTIONS  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--domain", default="camrestaurants")
    ap.add_argument("--dialogues", type=int, default=60)
    ap.add_argument("--seeds", type=int, default=6)
    args = ap.parse_args()
    domain = load_domain(args.domain)
    for seed in range(args.seeds):
        cond = get_condition("baseline")
        agent = build_agent(cond, domain)
        first: dict[str, int] = {}
        success: list[bool] = []

        def record(i: int, res) -> None:
            success.append(res.success)
            for a in res.actions:
                first.setdefault(a, i)

        train(agent, domain, cond, {"error_rate": 0.15, "nbest": 3}, args.dialogues, [seed, 7], on_dialogue=record)
        print(seed, {a: first.get(a) for a in SUMMARY_ACTIONS}, f"online success {np.mean(success):.2f}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
