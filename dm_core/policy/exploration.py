"""Action-selection rules over a learner's Q mean and variance (paper §2.6); only allowed actions are picked.

- ``BonusGreedy(beta, beta0, min_tries)``: argmax Q + β·σ²/(β₀ + σ²), a bonus bounded by β that fades as σ²
  shrinks; an allowed action it has chosen fewer than ``min_tries`` times goes first (least tried first).
  Without that floor the bonus does not reach every action early: a fresh learner's σ² is ≈ 60–90 for
  every action, far above β₀, so the bonus is ≈ β for all of them and the choice is greedy on the means,
  while KTD-Q's max over next actions pulls the means of untried actions down (its sigma points overrate
  the max). One seed never chose ``inform`` in 400 dialogues (issue 11);
- ``EpsilonGreedy(eps)``: uniform over the allowed actions with probability ε, else greedy;
- ``Thompson()``: greedy on Q under one posterior draw θ ~ N(θ̂, P) (the learner's ``sample_q``); without a
  sampler, independent draws N(mean, var) per action;
- ``Greedy()``: argmax Q.
Ties are broken uniformly at random. ``choose`` also returns each action's score (−inf where masked).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any, Callable

import numpy as np

Sampler = Callable[[np.random.Generator], np.ndarray]


def argmax_allowed(scores: np.ndarray, mask: np.ndarray, rng: np.random.Generator) -> int:
    """Index of the best allowed score, ties (within 1e-12 relative) broken uniformly at random."""
    m = np.asarray(mask, dtype=bool)
    if not m.any():
        raise ValueError("mask allows no action")
    s = np.where(m, scores, -np.inf)
    best = s.max()
    ties = np.flatnonzero(m & (s >= best - 1e-12 * max(1.0, abs(best))))
    return int(ties[0]) if len(ties) == 1 else int(rng.choice(ties))


class Exploration(ABC):
    """A rule that picks an allowed action from Q means and variances."""

    kind: str = ""

    @abstractmethod
    def scores(self, mean: np.ndarray, var: np.ndarray, rng: np.random.Generator,
               sample: Sampler | None = None) -> np.ndarray:
        """Per-action scores the rule maximises (before masking)."""

    def choose(self, mean: np.ndarray, var: np.ndarray, mask: np.ndarray, rng: np.random.Generator,
               sample: Sampler | None = None) -> tuple[int, np.ndarray]:
        """The chosen index and the scores (−inf where masked)."""
        m = np.asarray(mask, dtype=bool)
        s = np.asarray(self.scores(np.asarray(mean, float), np.asarray(var, float), rng, sample), float)
        return argmax_allowed(s, m, rng), np.where(m, s, -np.inf)

    def select(self, mean: np.ndarray, var: np.ndarray, mask: np.ndarray, rng: np.random.Generator,
               sample: Sampler | None = None) -> int:
        """The chosen index only."""
        return self.choose(mean, var, mask, rng, sample)[0]

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind}


class Greedy(Exploration):
    """argmax of the mean."""

    kind = "greedy"

    def scores(self, mean, var, rng, sample=None):
        return mean


class BonusGreedy(Exploration):
    """argmax Q + β·σ²/(β₀ + σ²) (Geist & Pietquin's bonus-greedy rule), after ``min_tries`` of each action."""

    kind = "bonus"

    def __init__(self, beta: float = 10.0, beta0: float = 1.0, min_tries: int = 3,
                 tries: list[int] | None = None) -> None:
        if not (beta >= 0 and beta0 > 0 and min_tries >= 0):
            raise ValueError("bonus-greedy needs beta >= 0, beta0 > 0 and min_tries >= 0")
        self.beta, self.beta0 = float(beta), float(beta0)
        self.min_tries = int(min_tries)
        self.tries = [int(n) for n in tries or ()]

    def scores(self, mean, var, rng, sample=None):
        return mean + self.beta * var / (self.beta0 + var)

    def choose(self, mean, var, mask, rng, sample=None):
        idx, s = super().choose(mean, var, mask, rng, sample)
        if self.min_tries:
            if len(self.tries) < len(s):
                self.tries += [0] * (len(s) - len(self.tries))
            counts = np.array(self.tries[:len(s)])
            m = np.asarray(mask, dtype=bool)
            if counts[m].min() < self.min_tries:
                least = m & (counts == counts[m].min())
                idx = argmax_allowed(s, least, rng)
            self.tries[idx] += 1
        return idx, s

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "beta": self.beta, "beta0": self.beta0, "min_tries": self.min_tries,
                "tries": list(self.tries)}


class EpsilonGreedy(Exploration):
    """Uniform over the allowed actions with probability ε, else greedy on the mean."""

    kind = "epsilon"

    def __init__(self, eps: float = 0.1) -> None:
        if not 0.0 <= eps <= 1.0:
            raise ValueError("eps must be in [0, 1]")
        self.eps = float(eps)

    def scores(self, mean, var, rng, sample=None):
        return mean

    def choose(self, mean, var, mask, rng, sample=None):
        m = np.asarray(mask, dtype=bool)
        s = np.where(m, np.asarray(mean, float), -np.inf)
        if rng.random() < self.eps:
            return int(rng.choice(np.flatnonzero(m))), s
        return argmax_allowed(s, m, rng), s

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "eps": self.eps}


class Thompson(Exploration):
    """Greedy on Q(s,·) under a single posterior draw of θ."""

    kind = "thompson"

    def scores(self, mean, var, rng, sample=None):
        if sample is not None:
            return sample(rng)
        return mean + np.sqrt(np.maximum(var, 0.0)) * rng.standard_normal(len(mean))


_ALIASES = {"bonus": BonusGreedy, "bonus-greedy": BonusGreedy, "bonus_greedy": BonusGreedy,
            "epsilon": EpsilonGreedy, "eps": EpsilonGreedy, "epsilon-greedy": EpsilonGreedy,
            "eps-greedy": EpsilonGreedy, "thompson": Thompson, "greedy": Greedy}


def make_exploration(spec: dict[str, Any] | None) -> Exploration:
    """A rule from ``{"kind": ..., params}`` (kinds: bonus, epsilon, thompson, greedy); None → bonus-greedy."""
    spec = dict(spec or {"kind": "bonus"})
    kind = spec.pop("kind", "bonus")
    cls = _ALIASES.get(str(kind).lower())
    if cls is None:
        raise ValueError(f"unknown exploration kind {kind!r}")
    try:
        return cls(**spec)
    except TypeError as e:
        raise ValueError(f"bad parameters for {kind!r} exploration: {e}") from None
