"""Cost of one full dialogue turn (NLU + belief update + summary/policy + mapping/NLG), per component.

Runs scripted, realistic dialogues with the expert policy on TownInfo and CamRestaurants, with typed
(1-best) input and with a seeded 5-best ASR list built from each utterance, and prints the median and
p99 per turn, the component breakdown and the machine. Target: median ≤ 2 ms, p99 ≤ 10 ms on one core.

    .venv/bin/python bench/turn.py [--dialogues 40] [--seed 0]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from dm_core.dialogue import Dialogue  # noqa: E402
from dm_core.domain import load_domain  # noqa: E402
from dm_core.policy import ExpertPolicy  # noqa: E402
from machine import describe  # noqa: E402

SCRIPTS = {
    "towninfo": [
        ["I'm looking for a cheap chinese restaurant in the south", "what is the phone number",
         "and the address please", "thank you goodbye"],
        ["hello", "I want a bar", "in the west, I'd like beer", "I don't mind", "what's the phone number",
         "thanks, bye"],
        ["I need a hotel in the north", "something expensive", "it doesn't matter", "is there anything else",
         "what is the address", "goodbye"],
    ],
    "camrestaurants": [
        ["I want a cheap restaurant in the centre serving chinese food", "what's the phone number",
         "thank you bye"],
        ["moderately priced italian food", "any area", "what is the address and postcode", "goodbye"],
        ["I'm looking for an expensive restaurant in the north", "indian food", "something else",
         "phone number please", "thanks bye"],
    ],
}
FILLERS = ("uh", "um", "the", "a", "please", "and")


def asr_nbest(text: str, n: int, rng: np.random.Generator) -> list[tuple[str, float]]:
    """The utterance plus n-1 noisy variants (a word dropped, swapped for a filler, or a filler added)."""
    words = text.split()
    hyps = [text]
    while len(hyps) < n:
        w = list(words)
        k = int(rng.integers(len(w)))
        op = int(rng.integers(3))
        if op == 0 and len(w) > 1:
            del w[k]
        elif op == 1:
            w[k] = str(rng.choice(FILLERS))
        else:
            w.insert(k, str(rng.choice(FILLERS)))
        hyps.append(" ".join(w))
    conf = np.sort(rng.dirichlet(np.ones(n) * 2.0))[::-1] * 0.95
    return [(h, float(c)) for h, c in zip(hyps, conf)]


def _timed(obj: object, name: str, sink: dict[str, float], key: str) -> None:
    fn = getattr(obj, name)

    def wrapper(*a, **k):
        t0 = time.perf_counter()
        try:
            return fn(*a, **k)
        finally:
            sink[key] += time.perf_counter() - t0

    setattr(obj, name, wrapper)


def run(domain_name: str, nbest: int, dialogues: int, seed: int) -> dict[str, np.ndarray]:
    domain = load_domain(domain_name)
    rng = np.random.default_rng(seed)
    keys = ("nlu", "belief", "policy", "nlg")
    rows: list[list[float]] = []
    acc = dict.fromkeys(keys, 0.0)
    policy = ExpertPolicy()
    _timed(policy, "choose", acc, "policy")
    for d in range(dialogues):
        dlg = Dialogue(domain, policy, rng=np.random.default_rng(seed + d), explore=False)
        _timed(dlg.parser, "parse" if nbest == 1 else "parse_nbest", acc, "nlu")
        _timed(dlg.belief, "update", acc, "belief")
        _timed(dlg.belief, "observe_system_act", acc, "belief")
        _timed(dlg.nlg, "render", acc, "nlg")
        dlg.start()
        for line in SCRIPTS[domain_name][d % len(SCRIPTS[domain_name])]:
            hyps = None if nbest == 1 else asr_nbest(line, nbest, rng)
            acc.update(dict.fromkeys(keys, 0.0))
            t0 = time.perf_counter()
            turn = dlg.step(text=line) if hyps is None else dlg.step(asr=hyps)
            total = time.perf_counter() - t0
            rows.append([total] + [acc[k] for k in keys] + [total - sum(acc.values())])
            if turn.ended:
                break
    table = np.array(rows)
    return {name: table[:, i] for i, name in enumerate(("turn",) + keys + ("summary+mapping",))}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dialogues", type=int, default=40)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    print(f"machine: {describe()}")
    print(f"{'domain':15} {'input':7} {'turns':>5} {'median ms':>10} {'p99 ms':>8}   median ms per component")
    for domain_name in SCRIPTS:
        for nbest in (1, 5):
            res = run(domain_name, nbest, args.dialogues, args.seed)
            t = res["turn"] * 1e3
            comp = "  ".join(f"{k}={np.median(v) * 1e3:.3f}" for k, v in res.items() if k != "turn")
            label = "text" if nbest == 1 else f"asr-{nbest}"
            print(f"{domain_name:15} {label:7} {len(t):5d} {np.median(t):10.3f} {np.percentile(t, 99):8.3f}   {comp}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
