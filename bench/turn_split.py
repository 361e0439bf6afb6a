"""Where a training turn's CPU goes: the dialogue step, the policy's choice and its update, in ms a turn.

Trains a fresh baseline KTD-Q policy as ``bench/train_speed.py`` does (15% error, 3-best, seed 0) and times, with
``time.process_time`` wrappers (no profiler overhead), ``Dialogue.observe`` (belief update, summary state, mask)
and ``Dialogue.respond`` (the summary action's system act, NLG, the system act into the belief) together as the
dialogue step, ``LearnedPolicy.choose`` and ``LearnedPolicy.update`` (KTD-Q). ``--tree`` runs another checkout's
``dm_core`` (e.g. an exported main) with this script.

    OMP_NUM_THREADS=1 .venv/bin/python bench/turn_split.py [--dialogues 8] [--domain towninfo] [--action-set pydial] [--tree DIR]
        [--covariance full|per-action]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any, Callable


def _timed(cls: type, name: str, acc: dict[str, float]) -> None:
    """Replace ``cls.name`` by a wrapper adding its process CPU time to ``acc[name]``."""
    fn: Callable[..., Any] = getattr(cls, name)

    def wrapper(*args: Any, **kwargs: Any) -> Any:
        t0 = time.process_time()
        try:
            return fn(*args, **kwargs)
        finally:
            acc[name] = acc.get(name, 0.0) + time.process_time() - t0

    setattr(cls, name, wrapper)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dialogues", type=int, default=8)
    ap.add_argument("--domain", default="towninfo")
    ap.add_argument("--action-set", default="pydial")
    ap.add_argument("--covariance", default="full", choices=["full", "per-action"], help="KTD-Q's covariance")
    ap.add_argument("--tree", default=str(Path(__file__).resolve().parents[1]), help="the checkout whose dm_core runs")
    args = ap.parse_args()
    sys.path.insert(0, args.tree)
    from dm_core.agent import build_agent
    from dm_core.dialogue import Dialogue
    from dm_core.domain import load_domain
    from dm_core.experiments.conditions import get_condition
    from dm_core.experiments.runner import train
    from dm_core.policy.learned import LearnedPolicy

    acc: dict[str, float] = {}
    for cls, name in ((Dialogue, "observe"), (Dialogue, "respond"), (LearnedPolicy, "choose"), (LearnedPolicy, "update")):
        _timed(cls, name, acc)
    domain = load_domain(args.domain)
    cond = get_condition("baseline", action_set=args.action_set)
    if args.covariance != "full":
        cond = cond.with_overrides(ktd={"covariance": args.covariance})
    agent = build_agent(cond, domain)
    c0 = time.process_time()
    learned = train(agent, domain, cond, {"error_rate": 0.15, "nbest": 3}, args.dialogues, [0])
    total = time.process_time() - c0
    turns = sum(r.turns for r in learned)
    ms = {k: 1e3 * v / turns for k, v in acc.items()}
    print(f"{args.tree}: {args.action_set} {args.domain} ({args.covariance} covariance), {args.dialogues} training dialogues, {turns} turns; "
          f"CPU ms a turn: total {1e3 * total / turns:.2f}, dialogue step {ms['observe'] + ms['respond']:.2f} "
          f"(observe {ms['observe']:.2f}, respond {ms['respond']:.2f}), choose {ms['choose']:.2f}, "
          f"update {ms['update']:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
