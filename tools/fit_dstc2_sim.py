"""Fit the DSTC2 statistics the simulated users and the DSTC2-like error model are built on.

Reads the DSTC2 training calls (``log.json`` + ``label.json`` per call, the challenge's layout) and writes
``dm_core/simulation/data/dstc2_fit.json``: the live SLU N-best's length, its top score when right and when
wrong (Beta fits by moments, overall and per list length), the mass left outside the first five
hypotheses, and how often the callers
thank mid-call, over-answer, correct with deny/negate, ask confirm questions, ask for alternatives, change
their goal, hang up, and go on talking after their first bye. Usage::

    python tools/fit_dstc2_sim.py /work/shared/data/dstc2
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter
from pathlib import Path

OUT = Path(__file__).resolve().parents[1] / "dm_core" / "simulation" / "data" / "dstc2_fit.json"


def _items(acts: list[dict]) -> frozenset:
    return frozenset((a["act"], s[0], s[1]) if len(s) > 1 else (a["act"], s[0], None)
                     for a in acts for s in (a["slots"] or [[None]]))


def _beta(xs: list[float]) -> dict[str, float]:
    """Beta(a, b) with the sample's mean and variance (method of moments)."""
    n = len(xs)
    m = sum(xs) / n
    v = sum((x - m) ** 2 for x in xs) / (n - 1)
    k = m * (1 - m) / v - 1
    return {"a": round(m * k, 3), "b": round((1 - m) * k, 3), "mean": round(m, 4), "sd": round(v ** 0.5, 4), "n": n}


def fit(root: Path) -> dict:
    calls = (root / "dstc2_train.flist").read_text().split()
    length = Counter()
    top_right, top_wrong, leftover = [], [], []
    top_by_length: dict[tuple[int, bool], list[float]] = {}
    leftover_by_length: dict[int, list[float]] = {}
    true_lower = wrong_turns = turns = 0
    items_per_turn = Counter()
    thank_mid = confirm_calls = reqalts_after_offer = goal_change = goal_change_after_offer = hangup = 0
    answers = overanswers = bye_calls = on_after_bye = 0
    corrections = Counter()
    for call in calls:
        log = json.loads((root / call / "log.json").read_text())
        lab = json.loads((root / call / "label.json").read_text())
        offered = changed = changed_after_offer = thanked = confirmed = alts = canthelp = False
        last_goal: dict = {}
        pairs = list(zip(log["turns"], lab["turns"]))
        for i, (t, lt) in enumerate(pairs):
            sem = lt["semantics"]["json"]
            true = _items(sem)
            sys_acts = t["output"]["dialog-acts"]  # the system turn the user's turn i answers
            offered |= any(a["act"] == "offer" for a in sys_acts)
            canthelp |= any(a["act"].startswith("canthelp") for a in sys_acts)
            hyps = [h for h in t["input"]["live"]["slu-hyps"]]
            if hyps:
                turns += 1
                length[min(len(hyps), 5)] += 1
                top = hyps[0]
                score = min(max(top["score"], 1e-4), 1 - 1e-4)
                right = _items(top["slu-hyp"]) == true
                (top_right if right else top_wrong).append(score)
                top_by_length.setdefault((min(len(hyps), 5), right), []).append(score)
                rest = min(max(1.0 - sum(h["score"] for h in hyps[:5]), 1e-4), 1 - 1e-4)
                leftover.append(rest)
                leftover_by_length.setdefault(min(len(hyps), 5), []).append(rest)
                if _items(top["slu-hyp"]) != true:
                    wrong_turns += 1
                    true_lower += any(_items(h["slu-hyp"]) == true for h in hyps[1:5])
            types = [a["act"] for a in sem]
            items_per_turn[min(len(true), 3)] += bool(true)
            if i < len(pairs) - 1 and ("thankyou" in types or "ack" in types) and "bye" not in types:
                thanked = True
            confirmed |= "confirm" in types
            alts |= offered and "reqalts" in types
            asked = {s[1] for a in sys_acts if a["act"] == "request" for s in a["slots"] if s[0] == "slot"}
            informed = {s[0] for a in sem if a["act"] == "inform" for s in a["slots"]}
            if asked and asked & informed:
                answers += 1
                overanswers += bool(informed - asked)
            if "deny" in types:
                corrections["deny"] += 1
            elif "negate" in types:
                corrections["negate+inform" if "inform" in types else "negate"] += 1
            goal = lt["goal-labels"]
            change = any(s in last_goal and last_goal[s] != v for s, v in goal.items())
            changed |= change
            changed_after_offer |= change and offered and not canthelp
            last_goal = goal
        byes = [i for i, (_, lt) in enumerate(pairs) if any(a["act"] == "bye" for a in lt["semantics"]["json"])]
        bye_calls += bool(byes)
        on_after_bye += bool(byes) and byes[0] < len(pairs) - 1
        final = [a["act"] for a in pairs[-1][1]["semantics"]["json"]] if pairs else []
        thank_mid += thanked
        confirm_calls += confirmed
        reqalts_after_offer += alts
        goal_change += changed
        goal_change_after_offer += changed_after_offer
        hangup += not ({"bye", "thankyou"} & set(final))
    n = len(calls)
    total_items = sum(items_per_turn.values())
    return {
        "command": "python tools/fit_dstc2_sim.py /work/shared/data/dstc2",
        "calls": n,
        "slu_turns": turns,
        "nbest_length": {str(k): round(length[k] / turns, 4) for k in range(1, 6)},
        "top_wrong_rate": round(wrong_turns / turns, 4),
        "true_lower_given_top_wrong": round(true_lower / wrong_turns, 4),
        "top_score_right": _beta(top_right),
        "top_score_wrong": _beta(top_wrong),
        "leftover_mass": _beta(leftover),
        "top_score_by_length": {f"{n}_{'right' if r else 'wrong'}": _beta(xs) if n > 1 else
                                {"mean": round(sum(xs) / len(xs), 4), "n": len(xs)}
                                for (n, r), xs in sorted(top_by_length.items())},
        "leftover_by_length": {str(n): _beta(xs) if n == 5 else {"mean": round(sum(xs) / len(xs), 4), "n": len(xs)}
                               for n, xs in sorted(leftover_by_length.items())},
        "items_per_turn": {str(k): round(items_per_turn[k] / total_items, 4) for k in range(1, 4)},
        "p_thank_mid_call": round(thank_mid / n, 4),
        "p_overanswer": round(overanswers / answers, 4),
        "corrections": dict(corrections),
        "p_confirm_call": round(confirm_calls / n, 4),
        "p_reqalts_after_offer_call": round(reqalts_after_offer / n, 4),
        "p_goal_change_call": round(goal_change / n, 4),
        "p_goal_change_after_offer_call": round(goal_change_after_offer / n, 4),
        "p_hangup_call": round(hangup / n, 4),
        "calls_with_bye": bye_calls,
        "p_goes_on_after_bye_call": round(on_after_bye / bye_calls, 4),
    }


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("root", type=Path, help="the DSTC2 folder (dstc2_train.flist and the call folders)")
    p.add_argument("--out", type=Path, default=OUT)
    args = p.parse_args(argv)
    stats = fit(args.root)
    args.out.write_text(json.dumps(stats, indent=1) + "\n")
    json.dump(stats, sys.stdout, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
