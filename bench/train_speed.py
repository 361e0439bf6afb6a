"""Simulated dialogues per second: KTD-Q training and greedy simulation at 15% semantic error, 3-best.

For TownInfo and CamRestaurants, trains a fresh baseline KTD-Q policy (bonus-greedy) on ``--dialogues``
simulated dialogues through ``dm_core.experiments.runner.train``, then runs ``--dialogues`` greedy test
dialogues with the trained policy (``runner.evaluate``). Prints the median rate over ``--repeats`` runs (the
training rate also on process CPU time, steadier on a shared machine), the machine, and a fingerprint of
every dialogue's result row and action sequence, so a speed-up can be checked to leave the dialogues
unchanged. ``--action-set`` trains on another registered set of summary actions (``pydial``; default ``his``), and
``--covariance per-action`` with KTD-Q's block-diagonal covariance (dm_core.policy.ktd; default ``full``).
Target (issue 3): ≥ 50 training dialogues/s on one core.

    OMP_NUM_THREADS=1 .venv/bin/python bench/train_speed.py [--dialogues 150] [--repeats 3] [--seed 0] [--action-set S]
        [--covariance full|per-action]
"""

from __future__ import annotations

import argparse
import hashlib
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from dm_core.agent import build_agent  # noqa: E402
from dm_core.domain import load_domain  # noqa: E402
from dm_core.experiments.conditions import get_condition  # noqa: E402
from dm_core.experiments.runner import evaluate, train  # noqa: E402
from machine import describe  # noqa: E402

USER = {"error_rate": 0.15, "nbest": 3}


def run_once(domain_name: str, dialogues: int, seed: int, action_set: str = "his",
             covariance: str = "full") -> tuple[float, float, float, int, str]:
    """(training dialogues/s wall, the same on CPU time, greedy dialogues/s, training turns, fingerprint)."""
    domain = load_domain(domain_name)
    cond = get_condition("baseline", action_set=action_set)
    if covariance != "full":
        cond = cond.with_overrides(ktd={"covariance": covariance})
    agent = build_agent(cond, domain)
    policy = agent.policy
    t0, c0 = time.perf_counter(), time.process_time()
    learned = train(agent, domain, cond, USER, dialogues, [seed])
    t_train, c_train = time.perf_counter() - t0, time.process_time() - c0
    t0 = time.perf_counter()
    tested = evaluate(policy, domain, USER, dialogues, [seed, 99])
    t_test = time.perf_counter() - t0
    h = hashlib.sha256()
    for r in learned + tested:
        h.update(repr((r.row(), r.actions)).encode())
    return (dialogues / t_train, dialogues / c_train, dialogues / t_test, sum(r.turns for r in learned),
            h.hexdigest()[:16])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dialogues", type=int, default=150)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--domains", nargs="+", default=["towninfo", "camrestaurants"])
    ap.add_argument("--action-set", default="his", help="the registered summary action set (his, pydial)")
    ap.add_argument("--covariance", default="full", choices=["full", "per-action"], help="KTD-Q's covariance")
    args = ap.parse_args()
    print(f"machine: {describe()}")
    print(f"KTD-Q baseline ({args.covariance} covariance), action set {args.action_set}, error 15%, 3-best, "
          f"{args.dialogues} dialogues, "
          f"median of {args.repeats}")
    print(f"{'domain':15} {'train dlg/s':>11} {'(cpu)':>6} {'ms/turn':>8} {'greedy dlg/s':>12}  fingerprint")
    for name in args.domains:
        runs = [run_once(name, args.dialogues, args.seed, args.action_set, args.covariance)
                for _ in range(args.repeats)]
        train_rate, cpu_rate, test_rate = (float(np.median([r[i] for r in runs])) for i in range(3))
        turns = runs[0][3]
        prints = sorted({r[4] for r in runs})
        ms_turn = 1e3 * args.dialogues / train_rate / turns
        print(f"{name:15} {train_rate:11.1f} {cpu_rate:6.1f} {ms_turn:8.2f} {test_rate:12.1f}  {','.join(prints)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
