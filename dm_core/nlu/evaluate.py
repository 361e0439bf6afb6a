"""Scoring a parser against a labelled set: top-1 exact match and item-level micro F1.

Items are (act type, slot, value) triples (a bare act is (type, None, None), a requested slot
(request, slot, None)); a turn's items are compared as multisets, so act order does not matter.
"""

from __future__ import annotations

import json
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

from dm_core import acts as act_strings
from dm_core.nlu.parser import Parser


def items(act_string: str) -> Counter:
    """The multiset of (type, slot, value) triples of an act string."""
    out: Counter = Counter()
    for act in act_strings.parse(act_string):
        if not act.items:
            out[(act.type, None, None)] += 1
        for it in act.items:
            out[(act.type, it.slot, it.value)] += 1
    return out


@dataclass
class Report:
    """Evaluation totals and the mismatches."""

    n: int = 0
    exact: int = 0
    tp: int = 0
    fp: int = 0
    fn: int = 0
    errors: list[dict] = field(default_factory=list)

    @property
    def exact_match(self) -> float:
        return self.exact / self.n if self.n else 0.0

    @property
    def precision(self) -> float:
        return self.tp / (self.tp + self.fp) if self.tp + self.fp else 0.0

    @property
    def recall(self) -> float:
        return self.tp / (self.tp + self.fn) if self.tp + self.fn else 0.0

    @property
    def f1(self) -> float:
        p, r = self.precision, self.recall
        return 2 * p * r / (p + r) if p + r else 0.0


def load_labelled(path: str | Path) -> list[dict]:
    """Records ``{"text", "acts", "context"?}`` of a JSONL file."""
    return [json.loads(line) for line in Path(path).read_text().splitlines() if line.strip()]


def evaluate(parser: Parser, records: list[dict]) -> Report:
    """Score the parser's top hypothesis on each record."""
    return score(records, [parser.parse(rec["text"], context=rec.get("context"))[0][0] for rec in records])


def score(records: list[dict], parsed: list[str]) -> Report:
    """Score one act string per record (``parsed[i]`` for ``records[i]``) against the record's ``acts``."""
    rep = Report()
    for rec, got in zip(records, parsed, strict=True):
        want, have = items(rec["acts"]), items(got)
        rep.n += 1
        tp = sum((want & have).values())
        rep.tp += tp
        rep.fp += sum(have.values()) - tp
        rep.fn += sum(want.values()) - tp
        if want == have:
            rep.exact += 1
        else:
            rep.errors.append({"text": rec["text"], "context": rec.get("context"), "want": rec["acts"], "got": got})
    return rep
