"""The simulated ASR/SLU channel: a CUED-style error model that turns the true user act into a scored N-best list.

Each of the N entries (ranks 1..N) is the true act with probability 1 − e or a confusion (act type 0.2,
slot 0.3, value 0.5; values drawn from the ontology). Every entry draws a confidence c from a Beta that
depends on whether it is right (``correct_beta``, mean ≈ 0.71, versus ``confused_beta``, mean ≈ 0.29), so
scores carry information: rank 1 scores c₁, rank i scores c₁·cᵢ·decay^(i−1), so the recogniser's best guess
stays on top and the top hypothesis is wrong with probability e exactly, while the true act often shows
up lower down. Identical entries are merged (an act keeps its best rank), the list is rescaled to sum
to at most 1 (the rest is "none of these") and given best first. e = 0 is a perfect channel:
``[(true act, 1.0)]``. That is the ``beta`` error model; ``dstc2`` (``DSTC2ErrorModel``) draws the list's
length, scores and left-over mass from statistics of DSTC2's live SLU (``data/dstc2_fit.json``).
"""

from __future__ import annotations

import json
from functools import lru_cache
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from dm_core.acts import Act, ActParseError, Item, canonical, format as format_acts, parse
from dm_core.domain import DONTCARE, Domain

FIT_FILE = Path(__file__).resolve().parent / "data" / "dstc2_fit.json"
VALUED_TYPES = ("inform", "negate", "deny", "confirm", "reqalts")
PLAIN_TYPES = ("affirm", "negate", "reqalts", "repeat", "thankyou", "null")


class ErrorModel:
    """Corrupts true user acts into N-best lists of ``(act string, score)``."""

    def __init__(self, domain: Domain, error_rate: float, nbest_size: int, rng: np.random.Generator,
                 confusion: Sequence[float] = (0.2, 0.3, 0.5), correct_beta: tuple[float, float] = (5.0, 2.0),
                 confused_beta: tuple[float, float] = (2.0, 5.0), decay: float = 0.8) -> None:
        if not 0.0 <= error_rate <= 1.0:
            raise ValueError("error_rate must be in [0, 1]")
        if nbest_size < 1:
            raise ValueError("nbest_size must be >= 1")
        self.domain = domain
        self.error_rate = float(error_rate)
        self.nbest_size = int(nbest_size)
        self.rng = rng
        p = np.asarray(confusion, dtype=float)
        self.confusion = p / p.sum()
        self.correct_beta = correct_beta
        self.confused_beta = confused_beta
        self.decay = float(decay)
        self._slots = tuple(s for s in domain.informable if domain.values(s))
        self._requestable = tuple(s for s in domain.requestable if s != "name")

    def corrupt(self, user_act: str) -> list[tuple[str, float]]:
        """The N-best list for one true user act string, best first."""
        true = canonical(user_act)
        if self.error_rate <= 0.0:
            return [(true, 1.0)]
        scores: dict[str, float] = {}
        top = 1.0
        for rank in range(self.nbest_size):
            if self.rng.random() < self.error_rate:
                hyp, conf = self.confuse(true), self.rng.beta(*self.confused_beta)
            else:
                hyp, conf = true, self.rng.beta(*self.correct_beta)
            conf = max(float(conf), 1e-6)
            score = conf if rank == 0 else top * conf * self.decay ** rank
            top = score if rank == 0 else top
            scores.setdefault(hyp, score)
        total = sum(scores.values())
        scale = 1.0 / total if total > 1.0 else 1.0
        return sorted(((h, s * scale) for h, s in scores.items()), key=lambda kv: -kv[1])

    def confuse(self, user_act: str) -> str:
        """One confusion of an act string: one of its acts gets its type, a slot or a value changed."""
        try:
            acts = list(parse(user_act))
        except ActParseError:
            return "null()"
        for _ in range(10):
            i = int(self.rng.integers(len(acts)))
            out = format_acts(acts[:i] + [self._confuse_act(acts[i])] + acts[i + 1:])
            if out != user_act:
                return out
        return "null()" if user_act != "null()" else "repeat()"

    def _choice(self, options: Sequence[str], avoid: object = None) -> str | None:
        opts = [o for o in options if o != avoid]
        return opts[int(self.rng.integers(len(opts)))] if opts else None

    def _confuse_act(self, act: Act) -> Act:
        kind = int(self.rng.choice(3, p=self.confusion))
        valued = [i for i in act.items if i.value is not None and i.slot in self.domain.informable]
        if kind == 2 and valued:
            return self._confuse_value(act, valued)
        if kind >= 1 and act.items:
            confused = self._confuse_slot(act)
            if confused is not None:
                return confused
        return self._confuse_type(act)

    def _confuse_type(self, act: Act) -> Act:
        if act.pairs():
            return Act(self._choice(VALUED_TYPES, act.type), act.items)
        return Act(self._choice(PLAIN_TYPES, act.type))

    def _confuse_value(self, act: Act, valued: Sequence[Item]) -> Act:
        item = valued[int(self.rng.integers(len(valued)))]
        value = self._choice(self.domain.values(item.slot) + (DONTCARE,), item.value)
        if value is None:
            return self._confuse_type(act)
        return Act(act.type, tuple(Item(i.slot, value) if i is item else i for i in act.items))

    def _confuse_slot(self, act: Act) -> Act | None:
        item = act.items[int(self.rng.integers(len(act.items)))]
        used = set(act.slots())
        if item.value is None:
            slot = self._choice([s for s in self._requestable if s not in used])
            new = None if slot is None else Item(slot)
        else:
            slot = self._choice([s for s in self._slots if s not in used])
            new = None if slot is None else Item(slot, self._choice(self.domain.values(slot)))
        if new is None:
            return None
        return Act(act.type, tuple(new if i is item else i for i in act.items))


@lru_cache(maxsize=1)
def load_dstc2_fit() -> dict[str, Any]:
    """The shipped DSTC2 statistics (``python tools/fit_dstc2_sim.py <dstc2 folder>`` wrote them)."""
    return json.loads(FIT_FILE.read_text())


class DSTC2ErrorModel(ErrorModel):
    """A DSTC2-like N-best, from the live SLU of the DSTC2 training calls: 1–5 hypotheses with that length
    distribution; the top one is wrong with probability e, and then the true act is further down with the
    fitted probability. Scores follow the data's, which say little about being right: a one-entry list
    scores 1.0 right or wrong; longer lists draw the top score from the Beta fitted for that length and for
    a right or a wrong top (e.g. means 0.67 / 0.58 for five entries), five-entry lists (cut from longer ones)
    leave the fitted mass outside, and the rest is shared at random among the lower hypotheses (none above
    the top). ``nbest_size`` is unused: the length is drawn."""

    def __init__(self, domain: Domain, error_rate: float, nbest_size: int, rng: np.random.Generator,
                 fit: Mapping[str, Any] | None = None) -> None:
        super().__init__(domain, error_rate, nbest_size, rng)
        fit = fit or load_dstc2_fit()
        lengths = np.array([fit["nbest_length"][str(k)] for k in range(1, 6)], dtype=float)
        self.lengths = lengths / lengths.sum()
        by_length = fit["top_score_by_length"]
        self.top_beta = {(n, right): (by_length[f"{n}_{'right' if right else 'wrong'}"]["a"],
                                      by_length[f"{n}_{'right' if right else 'wrong'}"]["b"])
                         for n in range(2, 6) for right in (True, False)}
        self.leftover_beta = (fit["leftover_by_length"]["5"]["a"], fit["leftover_by_length"]["5"]["b"])
        self.p_true_lower = float(fit["true_lower_given_top_wrong"])

    def corrupt(self, user_act: str) -> list[tuple[str, float]]:
        true = canonical(user_act)
        if self.error_rate <= 0.0:
            return [(true, 1.0)]
        n = 1 + int(self.rng.choice(len(self.lengths), p=self.lengths))
        right = self.rng.random() >= self.error_rate
        hyps = [true if right else self.confuse(true)]
        lower: list[str] = [true] if not right and n > 1 and self.rng.random() < self.p_true_lower else []
        for _ in range(4 * n):
            if len(hyps) + len(lower) >= n:
                break
            h = self.confuse(true)
            if h not in hyps and h not in lower and h != true:
                lower.append(h)
        if not lower:
            return [(hyps[0], 1.0)]
        lower = [lower[i] for i in self.rng.permutation(len(lower))]
        n = 1 + len(lower)
        left = float(self.rng.beta(*self.leftover_beta)) if n == 5 else 0.0
        top = min(max(float(self.rng.beta(*self.top_beta[(n, right)])), 1e-6), 1.0 - left)
        share = self.rng.dirichlet(np.ones(len(lower))) * max(0.0, 1.0 - top - left)
        return [(hyps[0], top)] + list(zip(lower, sorted((min(float(x), top) for x in share), reverse=True)))


ERROR_MODELS = {"beta": ErrorModel, "dstc2": DSTC2ErrorModel}
DEFAULT_ERROR_MODEL = "beta"


def make_error_model(name: str | None, domain: Domain, error_rate: float, nbest_size: int,
                     rng: np.random.Generator) -> ErrorModel:
    """The error model named ``name`` (None: ``beta``, today's informative 3-best channel)."""
    key = name or DEFAULT_ERROR_MODEL
    if key not in ERROR_MODELS:
        raise KeyError(f"unknown error model {key!r}; known: {sorted(ERROR_MODELS)}")
    return ERROR_MODELS[key](domain, error_rate, nbest_size, rng)
