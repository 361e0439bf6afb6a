"""The expert's outcome and length on each of N simulated dialogues, each with its own seeds (JSON on stdout).

Every dialogue gets a fresh user and channel seeded by its index, so two code versions (e.g. before and after
a change of the simulation loop) meet the same goals and recognition errors dialogue by dialogue, and their
outputs can be compared one to one. Usage, from a checkout of each version::

    PYTHONPATH=. python tools/per_dialogue_outcomes.py towninfo dstc2 act-checker 1000 > outcomes.json
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from dm_core.dialogue import Dialogue
from dm_core.domain import load_domain
from dm_core.experiments.episode import run_episode
from dm_core.policy import ExpertPolicy
from dm_core.simulation import UserSimulator


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("domain")
    p.add_argument("error_model")
    p.add_argument("user")
    p.add_argument("dialogues", type=int)
    p.add_argument("--error-rate", type=float, default=0.15)
    args = p.parse_args(argv)
    domain = load_domain(args.domain)
    out = []
    for i in range(args.dialogues):
        user = UserSimulator(domain, error_rate=args.error_rate, nbest=3, rng=np.random.default_rng([i, 7]),
                             user=args.user, error_model=args.error_model)
        dlg = Dialogue(domain, ExpertPolicy(), rng=np.random.default_rng([i, 8]), explore=False)
        res = run_episode(dlg, user, dlg.policy, learn=False)
        out.append({"success": int(res.success), "turns": res.turns})
    json.dump(out, sys.stdout)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
