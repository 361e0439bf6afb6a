"""Trace a policy's failed dialogues against a simulated user and classify each by a first cause.

    python tools/expert_failures.py --domain towninfo --user act-checker --error-model dstc2 --seeds 4
    python tools/expert_failures.py ... --out failures.jsonl   # also write every failed dialogue, turn by turn
    python tools/expert_failures.py ... --policy trained.json  # a saved policy (greedy) instead of the expert

Seeds s = 0..N-1, 50 dialogues each (the user and the dialogue take the seeded streams [s, 7, 1] and
[s, 7, 2], not the study's; the goals come from a stream of their own, so every policy and user of a seed
gets the same goals), 15% error, profile average, 30 turns, bye rule strict; each dialogue is the studies'
``run_episode`` (without learning), traced by its observer: the user's bye ends it whether or not the system
heard it, and success is judged on the acts the user heard.
The classes (first that applies; read against the user's final goal): the turn limit; no venue offered; the
last venue offered misses the goal, because the user changed its goal, the offer stated a wrong value, it
left out a constraint the user had said (the belief lost it), or one the user had never said; the user gave
up (after a no-match or otherwise); the requests were answered for another venue than the last one offered;
the requests were left unanswered or answered wrongly. docs/dialogue-manager.md has the counts before and
after issue 11's fixes. Also printed: the mean number of user turns, the task return (−1 a turn, +20 on
success, as the learner is rewarded) and the summary action each dialogue opened with after the greeting.
"""

from __future__ import annotations

import argparse
import collections
import json

import numpy as np

from dm_core.acts import parse
from dm_core.dialogue import Dialogue
from dm_core.domain import VenueDB, load_domain
from dm_core.experiments.episode import run_episode
from dm_core.policy import Policy, load_policy
from dm_core.simulation import UserSimulator
from dm_core.simulation.goal import Goal, norm, venue_named


class _TracedUser(UserSimulator):
    """The simulated user, keeping each dialogue's goal as it was drawn (a goal change replaces it)."""

    def reset(self, goal=None) -> Goal:
        drawn = super().reset(goal)
        self.goal0 = drawn.to_dict()
        return drawn


def run(domain, user: str, error_model: str, seeds: int, dialogues: int,
        policy: Policy | None = None) -> tuple[list[dict], list[dict]]:
    """Run ``policy`` (the expert by default) greedily through ``run_episode``, as the studies test it. Returns every
    dialogue's outcome (success, the user's turns, the action after the greeting) and the failed dialogues (goal,
    turns: system act, the user's true act and N-best, the summary action and state, h1)."""
    policy = policy or load_policy("expert", domain)
    failed, outcomes = [], []
    for seed in range(seeds):
        sim = _TracedUser(domain, profile="average", error_rate=0.15, nbest=3,
                          rng=np.random.default_rng([seed, 7, 1]), user=user, error_model=error_model)
        drng = np.random.default_rng([seed, 7, 2])
        for k in range(dialogues):
            log: list[dict] = []
            replies: list[str] = []

            def trace(turn, reply, nxt) -> None:
                log.append({"sys": turn.act, "usr": reply.true_act, "nbest": reply.nbest, "action": nxt.action,
                            "state": nxt.state.to_dict(), "h1": nxt.belief[0] if nxt.belief else None})
                replies.append(nxt.act)

            dlg = Dialogue(domain, policy, rng=drng, explore=False, max_turns=30, bye_rule="strict")
            res = run_episode(dlg, sim, policy, learn=False, observe=trace)
            if replies and res.ended_by in ("user", "limit"):
                log.append({"sys": replies[-1]})
            outcomes.append({"success": res.success, "turns": res.turns, "task_return": res.task_return,
                             "opening": log[0]["action"] if log else None})
            if not res.success:
                failed.append({"seed": seed, "k": k, "goal0": sim.goal0, "goal": sim.goal.to_dict(),
                               "ended_by": res.ended_by, "gave_up": sim.user.gave_up, "log": log})
    return outcomes, failed


def classify(d: dict, domain) -> str:
    """The first cause of one failed dialogue (see the module docstring)."""
    if d["ended_by"] == "limit":
        return "turn limit"
    goal = Goal.from_dict(d["goal"])
    offers = [(norm(a.value_of("name")), a) for t in d["log"] for a in parse(t["sys"])
              if a.type == "inform" and a.value_of("name")]
    real = [o for o in offers if o[0] != "none"]
    if not real:
        return "no venue offered"
    last = venue_named(domain, real[-1][0])
    if not any(VenueDB.matches(last, c) for c in goal.constraint_sets()):
        missed = [s for s, v in goal.constraints.items() if v != "dontcare" and last.get(s) != v]
        if d["goal"] != d["goal0"]:
            return "offer misses the goal: the user changed it"
        if any(s in real[-1][1].slots() for s in missed):
            return "offer misses the goal: states a wrong value"
        if any(f"{s}=" in t.get("usr", "") for s in missed for t in d["log"]):
            return "offer misses the goal: leaves out a constraint the user said"
        return "offer misses the goal: leaves out a constraint never said"
    if d["gave_up"]:
        return "user gave up" + (" after a no-match" if offers[-1][0] == "none" else "")
    if len({o[0] for o in real}) > 1:
        return "requests answered for another venue"
    return "requests unanswered or wrong"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--domain", default="towninfo")
    ap.add_argument("--user", default="act-checker")
    ap.add_argument("--error-model", default="beta")
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--dialogues", type=int, default=50)
    ap.add_argument("--out", help="write the failed dialogues here (JSON lines)")
    ap.add_argument("--policy", default="expert", help="expert (default) or a saved policy file, run greedily")
    args = ap.parse_args()
    domain = load_domain(args.domain)
    outcomes, failed = run(domain, args.user, args.error_model, args.seeds, args.dialogues,
                           load_policy(args.policy, domain))
    total = len(outcomes)
    if args.out:
        with open(args.out, "w") as f:
            f.writelines(json.dumps(d) + "\n" for d in failed)
    causes = collections.Counter(classify(d, domain) for d in failed)
    print(json.dumps({"domain": args.domain, "policy": args.policy, "user": args.user, "error_model": args.error_model,
                      "dialogues": total, "success": round(1 - len(failed) / total, 4),
                      "turns": round(float(np.mean([o["turns"] for o in outcomes])), 2),
                      "task_return": round(float(np.mean([o["task_return"] for o in outcomes])), 2),
                      "opening": dict(collections.Counter(o["opening"] for o in outcomes).most_common()),
                      "causes": dict(causes.most_common())}))


if __name__ == "__main__":
    main()
