"""``socialdm chat``: talk to the dialogue manager in the terminal (typed text, one line per turn)."""

from __future__ import annotations

import argparse

import numpy as np

from dm_core.dialogue import Dialogue, SystemTurn
from dm_core.domain import load_domain
from dm_core.policy import load_policy

TOP_PARTITIONS = 3


def _describe(turn: SystemTurn, dialogue: Dialogue) -> list[str]:
    lines = [f"  user acts: {', '.join(f'{a} ({p:.2f})' for a, p in turn.user_nbest) or '-'}"]
    for goal, excluded, prob in sorted(dialogue.belief.partitions(), key=lambda t: -t[2])[:TOP_PARTITIONS]:
        cons = ", ".join(f"{s}={v}" for s, v in goal.items()) or "(no constraint)"
        nots = ", ".join(f"{s}!={v}" for s, vals in excluded.items() for v in sorted(vals))
        lines.append(f"  {prob:.3f}  {cons}{'; ' + nots if nots else ''}")
    s = turn.state
    lines.append(f"  summary: b1={s.top:.2f} b2={s.second:.2f} uact={s.last_uact} p={s.p_status} "
                 f"h={s.h_status} requests={'yes' if s.requests_pending else 'no'} -> {turn.action}: {turn.act}")
    return lines


def run_chat(args: argparse.Namespace) -> int:
    """Read the user's lines from input(), print the system's words; ends on bye or end of input."""
    domain = load_domain(args.domain)
    policy = load_policy(args.policy, domain)
    dialogue = Dialogue(domain, policy, rng=np.random.default_rng(args.seed), explore=False)
    turn = dialogue.start()
    print(f"System: {turn.text.strip()}")
    while not turn.ended:
        try:
            line = input("You: ")
        except EOFError:
            print()
            break
        if not line.strip():
            continue
        turn = dialogue.step(text=line)
        if args.verbose:
            print("\n".join(_describe(turn, dialogue)))
        print(f"System: {turn.text.strip()}")
    return 0
