"""Time one HIS belief update (median and p99) at 1-best and 5-best on TownInfo and CamRestaurants.

Dialogues are scripted from a random venue of the database (ask each slot, confirm one, offer, answer a
request), and each true user act is turned into an N-best list with confusions of the same slot's values
drawn from a seeded Generator. Run: ``.venv/bin/python bench/belief.py [--dialogues 60] [--seed 0]``.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np

from dm_core.belief import BeliefConfig, HISBelief
from dm_core.domain import DONTCARE, Domain, load_domain


def _corrupt(act: str, pairs: list[tuple[str, str]], domain: Domain, rng: np.random.Generator) -> str:
    if not pairs:
        return str(rng.choice(["null()", "repeat()", "affirm()", "negate()"]))
    slot, _ = pairs[int(rng.integers(len(pairs)))]
    values = domain.values(slot)
    wrong = str(values[int(rng.integers(len(values)))])
    items = ",".join(f"{s}={wrong if s == slot else v}" for s, v in pairs)
    return f"inform({items})"


def nbest(act: str, pairs: list[tuple[str, str]], n: int, domain: Domain, rng: np.random.Generator) -> list[tuple[str, float]]:
    """The true act plus n-1 confusions, with confidences that sum to 0.6-0.95, best first."""
    total = rng.uniform(0.6, 0.95)
    scores = np.sort(rng.dirichlet(np.r_[3.0, np.ones(n - 1)]))[::-1] * total
    hyps = [act] + [_corrupt(act, pairs, domain, rng) for _ in range(n - 1)]
    if rng.random() < 0.2 and n > 1:
        hyps[0], hyps[1] = hyps[1], hyps[0]
    return list(zip(hyps, scores.tolist()))


def dialogue(domain: Domain, n: int, rng: np.random.Generator, timings: list[float]) -> int:
    """One scripted dialogue; appends the time of every update; returns the largest partition count."""
    venue = domain.db.venues[int(rng.integers(len(domain.db)))]
    entity = domain.entity_type_of(venue)
    slots = ([domain.entity_slot] if domain.entity_slot else []) + list(domain.slots_for(entity))
    goal = {s: (venue[s] if rng.random() > 0.1 else DONTCARE) for s in slots if s in venue}
    b = HISBelief(domain, BeliefConfig())
    most = 1

    def turn(system_act: str, user_act: str, pairs: list[tuple[str, str]]) -> None:
        nonlocal most
        b.observe_system_act(system_act)
        hyps = nbest(user_act, pairs, n, domain, rng)
        t0 = time.perf_counter()
        b.update(None, hyps)
        timings.append(time.perf_counter() - t0)
        most = max(most, len(b.parts))

    first = list(goal.items())[:2]
    turn("hello()", "inform(" + ",".join(f"{s}={v}" for s, v in first) + ")", first)
    for slot, value in list(goal.items())[2:]:
        turn(f"request({slot})", f"inform({slot}={value})", [(slot, value)])
    top = b.hypotheses(1)[0]
    for slot, value in top.goal.items():
        if value != DONTCARE:
            if goal.get(slot) == value:
                turn(f"confirm({slot}={value})", "affirm()", [])
            else:
                turn(f"confirm({slot}={value})", f"negate({slot}={goal.get(slot, DONTCARE)})", [(slot, goal.get(slot, DONTCARE))])
            break
    top = b.hypotheses(1)[0]
    match = domain.db.query({k: v for k, v in top.goal.items()}, top.excluded)
    name = match[0]["name"] if match else "none"
    items = ",".join(f"{s}={v}" for s, v in top.goal.items() if v != DONTCARE)
    turn(f"inform(name={name}{',' + items if items else ''})", "request(phone)", [])
    turn(f"inform(name={name},phone=123)", "reqalts()", [])
    turn(f"inform(name={name}{',' + items if items else ''})", "thankyou()|bye()", [])
    return most


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dialogues", type=int, default=60)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f}, Python {platform.python_version()}, "
          f"numpy {np.__version__}")
    print(f"{args.dialogues} scripted dialogues per case, seed {args.seed}, max_partitions {BeliefConfig().max_partitions}")
    for name in ("towninfo", "camrestaurants"):
        domain = load_domain(name)
        for n in (1, 5):
            rng = np.random.default_rng(args.seed)
            timings: list[float] = []
            most = max(dialogue(domain, n, rng, timings) for _ in range(args.dialogues))
            t = np.array(timings) * 1e6
            print(f"{name:15s} {n}-best: median {np.median(t):7.0f} us, p99 {np.percentile(t, 99):7.0f} us "
                  f"over {t.size} updates (most partitions seen after an update: {most})")


if __name__ == "__main__":
    main()
