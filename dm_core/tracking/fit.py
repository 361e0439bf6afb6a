"""Fit the belief's terms on DSTC2-format calls, with cross-validation over calls.

What is fitted on the training calls of a fold:
- the act-type table P(type(u) | type(a_m)), counted from the labelled user acts (add-one smoothed), and
  the goal-change probability per system act type, counted from the goal labels;
- by coordinate search on the joint goal accuracy (schedule 2) of a seeded sample of those calls, the
  inconsistency ε, the residual weight, the value-prior correction of the N-best scores and the power
  that calibrates the ASR scores, starting from the defaults, a few values each.
Held-out figures come from the fold's own calls only, which nothing was fitted on.
"""

from __future__ import annotations

import json
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from dm_core.acts import USER_ACT_TYPES
from dm_core.belief import BeliefConfig, HISBelief
from dm_core.belief.acts_info import read_system_act, read_user_act
from dm_core.domain import Domain
from dm_core.nlu import Parser
from dm_core.tracking.dstc2 import Call
from dm_core.tracking.scoring import Scorer
from dm_core.tracking.tracker import TurnOutput, describe

GRID: dict[str, tuple[float, ...]] = {
    "inconsistency": (0.005, 0.02, 0.05, 0.15),
    "residual_weight": (0.02, 0.1, 0.3, 1.0),
    "asr_power": (0.5, 1.0, 1.5),
    "value_prior_correction": (0.0, 0.5, 1.0),
}


@dataclass(frozen=True)
class Parsed:
    """A call with every ASR hypothesis of every turn parsed once: (system act, [(conf, parses)])."""

    call: Call
    turns: tuple[tuple[str, tuple[tuple[float, tuple[tuple[str, float], ...]], ...]], ...]


def parse_calls(calls: Sequence[Call], parser: Parser) -> list[Parsed]:
    """Parse each turn's ASR hypotheses in the context of the system act (done once, reused by the search)."""
    out = []
    for call in calls:
        turns = []
        for t in call.turns:
            ctx = t.system_act or None
            turns.append((t.system_act, tuple((c, tuple(parser.parse(text, context=ctx))) for text, c in t.asr)))
        out.append(Parsed(call, tuple(turns)))
    return out


def _nbest(hyps: tuple, power: float) -> list[tuple[str, float]]:
    confs = [c ** power for c, _ in hyps]
    norm = max(1.0, sum(confs))
    scores: dict[str, float] = {}
    for c, (_, parses) in zip(confs, hyps):
        for act, s in parses:
            scores[act] = scores.get(act, 0.0) + c / norm * s
    total = sum(scores.values())
    scale = 1.0 / total if total > 1.0 else 1.0
    return [(a, v * scale) for a, v in scores.items() if v > 0] or [("null()", 1.0)]


def replay(parsed: Parsed, domain: Domain, config: BeliefConfig, asr_power: float = 1.0) -> list[TurnOutput]:
    belief = HISBelief(domain, config)
    out = []
    for system_act, hyps in parsed.turns:
        belief.update(system_act or None, _nbest(hyps, asr_power))
        out.append(describe(belief))
    return out


def score(parsed: Sequence[Parsed], domain: Domain, config: BeliefConfig, asr_power: float = 1.0) -> dict:
    sc = Scorer()
    for p in parsed:
        sc.add_call(p.call, replay(p, domain, config, asr_power))
    return sc.report()


def act_type_table(calls: Sequence[Call]) -> dict[str, Any]:
    """P(type(u) | type(a_m)) counted from the labelled user acts, add-one smoothed, in act_types.json form."""
    counts: dict[str, Counter] = {}
    for call in calls:
        for turn in call.turns:
            user = read_user_act(turn.user_label)
            for key in read_system_act(turn.system_act).type_keys:
                row = counts.setdefault(key, Counter())
                for t in set(user.types):
                    row[t] += 1.0 / len(set(user.types))
    table = {k: {t: round((row.get(t, 0.0) + 1.0) / (sum(row.values()) + len(USER_ACT_TYPES)), 5)
                 for t in USER_ACT_TYPES} for k, row in sorted(counts.items())}
    return {"description": "P(type of the user act | type of the last system act), counted from the labelled "
                           "user acts of DSTC2 training calls (add-one smoothed) by dm_core.tracking.fit; "
                           "goal_change: P(the labelled value changes | the user informs a slot that had one), "
                           "per system act type, smoothed towards 0.1 with 10 pseudo-counts.",
            "floor": 0.005, "table": table, "goal_change": goal_changes(calls)}


def goal_changes(calls: Sequence[Call], prior: float = 0.1, weight: float = 10.0) -> dict[str, float]:
    """Per system act type: of the turns where the labelled user act informs a slot whose label was already
    set, the share where the label changed."""
    seen: dict[str, list[float]] = {}
    for call in calls:
        prev: dict[str, str] = {}
        for turn in call.turns:
            informed = {s for s, _ in read_user_act(turn.user_label).informs}
            for slot in informed & set(prev) & set(turn.goal):
                for key in read_system_act(turn.system_act).type_keys:
                    row = seen.setdefault(key, [0.0, 0.0])
                    row[0] += float(turn.goal[slot] != prev[slot])
                    row[1] += 1.0
            prev = dict(turn.goal)
    return {k: round((c + prior * weight) / (n + weight), 4) for k, (c, n) in sorted(seen.items())}


def search(parsed: Sequence[Parsed], domain: Domain, base: dict[str, Any], passes: int = 2) -> tuple[dict, float]:
    """Coordinate search of GRID on the joint goal accuracy (schedule 2), from ``base``; returns (best, jga)."""
    best = dict(base)

    def jga(params: dict) -> float:
        cfg = BeliefConfig.from_dict({k: v for k, v in params.items() if k != "asr_power"})
        return score(parsed, domain, cfg, params.get("asr_power", 1.0))["joint/2"]["acc"]

    best_jga = jga(best)
    for _ in range(passes):
        changed = False
        for name, values in GRID.items():
            for v in values:
                if v == best.get(name):
                    continue
                trial = dict(best, **{name: v})
                j = jga(trial)
                if j > best_jga + 1e-9:
                    best, best_jga, changed = trial, j, True
        if not changed:
            break
    return best, best_jga


def fit(parsed: Sequence[Parsed], domain: Domain, table_path: Path, sample: int,
        rng: np.random.Generator) -> dict[str, Any]:
    """Fit on these calls: write the act-type table to ``table_path``, search the rest on a sample."""
    table_path.write_text(json.dumps(act_type_table([p.call for p in parsed]), indent=1))
    base = {"inconsistency": 0.02, "residual_weight": 0.1, "goal_change": 0.1, "asr_power": 1.0,
            "value_prior_correction": 0.0, "act_types": str(table_path)}
    pick = rng.choice(len(parsed), size=min(sample, len(parsed)), replace=False)
    best, _ = search([parsed[i] for i in sorted(pick.tolist())], domain, base)
    return best


def cross_validate(calls: Sequence[Call], domain: Domain, parser: Parser, out: Path, folds: int = 5,
                   sample: int = 120, seed: int = 0) -> dict[str, Any]:
    """Fit on all folds but one, score the one left out, for each fold (call i is in fold i mod folds);
    then fit on every call and write the parameters to ``out`` (the act table beside it)."""
    rng = np.random.default_rng(seed)
    parsed = parse_calls(calls, parser)
    out = Path(out)
    table = out.with_name(out.stem + "_act_types.json")
    report: dict[str, Any] = {"folds": []}
    for k in range(folds):
        train = [p for i, p in enumerate(parsed) if i % folds != k]
        test = [p for i, p in enumerate(parsed) if i % folds == k]
        params = fit(train, domain, table, sample, rng)
        cfg = BeliefConfig.from_dict({n: v for n, v in params.items() if n != "asr_power"})
        held = score(test, domain, cfg, params["asr_power"])
        default = score(test, domain, BeliefConfig())
        report["folds"].append({"fold": k, "calls": len(test), "params": {n: v for n, v in params.items()
                                                                          if n != "act_types"},
                                "held_out": held, "defaults": default})
    params = fit(parsed, domain, table, sample, rng)
    params["act_types"] = table.name
    out.write_text(json.dumps({"description": "Belief settings fitted on DSTC2 training calls by "
                                              "dm_core.tracking.fit (see docs/belief.md).",
                               "asr_power": params.pop("asr_power"), "belief": params}, indent=1) + "\n")
    report["fitted"] = json.loads(out.read_text())
    return report


def load_fitted(path: Path) -> tuple[BeliefConfig, float]:
    """A fitted parameter file: the belief settings (act table path relative to the file) and the ASR power."""
    path = Path(path)
    d = json.loads(path.read_text())
    belief = dict(d["belief"])
    if belief.get("act_types"):
        belief["act_types"] = str(path.parent / belief["act_types"])
    return BeliefConfig.from_dict(belief), float(d.get("asr_power", 1.0))
