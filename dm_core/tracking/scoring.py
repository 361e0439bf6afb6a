"""Score tracker outputs as DSTC2 did: joint goal and per-slot accuracy and L2, schedules 1 and 2, requests.

Schedule 1 scores every turn. Schedule 2 scores a slot from the first turn where some hypothesis of the
call's own SLU mentions it or its label is set (the joint goal: any tracked slot). "No value yet" is a
value; the joint goal's label is the labelled values of the tracked slots. L2 of a distribution against
the label is the Euclidean distance to the label's one-hot vector, the unlisted mass counting as one
more value that is not the label. Requested slots: accuracy of the set with probability > 0.5 against
the labelled set, L2 over the requestable slots.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from dm_core.acts import parse as parse_acts
from dm_core.tracking.dstc2 import Call
from dm_core.tracking.tracker import TRACKED, TurnOutput

REQUESTABLE = ("addr", "area", "food", "phone", "pricerange", "postcode", "signature", "name")


def _l2(dist: dict, label) -> float:
    total = sum(dist.values())
    sq = sum((p - (1.0 if k == label else 0.0)) ** 2 for k, p in dist.items())
    rest = max(0.0, 1.0 - total)
    return math.sqrt(sq + (rest - (0.0 if label in dist else 1.0)) ** 2)


def _mentioned(call: Call) -> list[set[str]]:
    """Per turn, the tracked slots mentioned so far by the call's SLU or set in its labels."""
    seen: set[str] = set()
    out = []
    for turn in call.turns:
        for text, _ in turn.slu:
            for a in parse_acts(text):
                seen.update(s for s, _ in a.pairs() if s in TRACKED)
        seen.update(s for s in turn.goal if s in TRACKED)
        out.append(set(seen))
    return out


@dataclass
class Score:
    """Running sums of one measure (accuracy and L2) under one schedule."""

    n: int = 0
    correct: int = 0
    l2: float = 0.0

    def add(self, ok: bool, l2: float) -> None:
        self.n += 1
        self.correct += int(ok)
        self.l2 += l2

    def as_dict(self) -> dict[str, float]:
        return {"n": self.n, "acc": self.correct / self.n if self.n else float("nan"),
                "l2": self.l2 / self.n if self.n else float("nan")}


@dataclass
class Scorer:
    """Accumulates the DSTC2 measures over calls."""

    scores: dict[str, Score] = field(default_factory=dict)

    def _add(self, key: str, ok: bool, l2: float) -> None:
        self.scores.setdefault(key, Score()).add(ok, l2)

    def add_call(self, call: Call, outputs: list[TurnOutput]) -> None:
        mentioned = _mentioned(call)
        for turn, out, seen in zip(call.turns, outputs, mentioned):
            label = {s: turn.goal[s] for s in TRACKED if s in turn.goal}
            joint = {tuple(sorted(g.items())): p for g, p in out.joint}
            top = max(joint, key=joint.__getitem__) if joint else ()
            ok, l2 = top == tuple(sorted(label.items())), _l2(joint, tuple(sorted(label.items())))
            self._add("joint/1", ok, l2)
            if seen:
                self._add("joint/2", ok, l2)
            for s in TRACKED:
                dist = dict(out.slots.get(s, {}))
                dist[None] = max(0.0, 1.0 - sum(dist.values()))
                best = max(dist, key=dist.__getitem__)
                ok, l2 = best == label.get(s), _l2(dist, label.get(s))
                self._add(f"{s}/1", ok, l2)
                if s in seen:
                    self._add(f"{s}/2", ok, l2)
            asked = {s for s, p in out.requested.items() if p > 0.5}
            l2 = math.sqrt(sum((out.requested.get(s, 0.0) - (1.0 if s in turn.requested else 0.0)) ** 2
                               for s in REQUESTABLE))
            self._add("requested/1", asked == set(turn.requested), l2)

    def report(self) -> dict[str, dict[str, float]]:
        return {k: v.as_dict() for k, v in sorted(self.scores.items())}
