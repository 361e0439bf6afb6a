"""The shaper interface and the variant registry.

A shaper turns the task reward of transition t and the appraisal ψ_t ∈ {−1, 0, +1} of system act a_t
(0 = none given) into the reward the learner sees. ``reset()`` starts a dialogue; state that should
outlive a dialogue (a fitted potential) survives it.

Each variant declares what it needs from the agent it shapes (``dm_core.agent.build_agent`` reads these):
``score_feature``, the dialogue's appraisal score in the learner's state; ``advises``, the policy acts on
Q + ``advice(ψ)`` and the learner bootstraps on it (``bootstrap_advice``); ``needs_gamma``, γ = the learner's;
``fitted``, a potential fitted across dialogues; ``policy_invariant(params)``, whether the shaped rewards leave the
optimal policy of the task reward unchanged (potential-based, Ng et al. 1999; Wiewiora 2003 for advice).

A fitted potential is the agent's learning state, like the policy's, so it can be kept where the policy's
history is kept (the trial server's policy log): ``observe`` applies one transition's fit, exactly as ``shape``
does it; ``entered``/``resume`` carry the one per-dialogue value (the potential of the dialogue's current state
as computed when it was entered), so that dialogues that interleave share the fit and keep their own telescoping
sums; ``shape(..., learn=False)`` shapes without fitting (a frozen policy).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any, ClassVar

import numpy as np


class Shaper(ABC):
    """Maps (task reward, appraisal, transition) to a shaped reward."""

    variant: ClassVar[str] = ""
    registry: ClassVar[dict[str, type["Shaper"]]] = {}
    score_feature: ClassVar[bool] = False
    advises: ClassVar[bool] = False
    needs_gamma: ClassVar[bool] = False
    fitted: ClassVar[bool] = False
    potential_based: ClassVar[bool] = True

    def __init_subclass__(cls, **kw: Any) -> None:
        super().__init_subclass__(**kw)
        if cls.variant:
            Shaper.registry[cls.variant] = cls

    @classmethod
    def policy_invariant(cls, params: dict[str, Any]) -> bool:
        """Whether this variant with these parameters keeps the task's optimal policy (a study's claim rests on it)."""
        return cls.potential_based

    def reset(self) -> None:
        """Start of a dialogue."""

    @abstractmethod
    def shape(self, reward: float, appraisal: float, features: np.ndarray | None = None,
              next_features: np.ndarray | None = None, terminal: bool = False, action: int | None = None,
              next_action: int | None = None, learn: bool = True) -> float:
        """The reward the learner sees for transition t; ``learn=False`` leaves a fitted potential as it is."""

    def observe(self, appraisal: float, features: Any = None, action: int | None = None) -> None:
        """Fit the potential kept across dialogues to one transition's appraisal, as ``shape`` does before it computes
        the reward (what a replay of the transitions applies); nothing for a variant without a fitted potential."""
        if self.fitted:
            raise NotImplementedError(f"{type(self).__name__} declares a fitted potential but no observe()")

    @property
    def entered(self) -> float | None:
        """The potential of the dialogue's current state as computed when it was entered (None before the first
        transition, after a terminal one, and for variants without a fitted potential)."""
        return None

    def resume(self, entered: float | None, action: int | None = None) -> None:
        """Continue a dialogue whose current state (where ``action`` was taken) was entered with potential
        ``entered`` (None: as at a dialogue's start); the fitted potential is kept. Only variants with a fitted
        potential have such a value (the others' per-dialogue state is their own)."""
        raise NotImplementedError(f"{type(self).__name__} has no entered potential to resume from")

    def current(self, features: Any, action: int | None = None) -> float | None:
        """Φ̂ of the dialogue's current state (at ψ(s) = ``features``, action ``action``): the entered value, else the
        fit's value now; None for variants without a fitted potential."""
        return None

    def bootstrap_advice(self, next_features: np.ndarray, next_action: int) -> np.ndarray | None:
        """For an advising variant, what the learner adds to Q(s',·) when it bootstraps on the transition just
        shaped (``Transition.next_advice``); None for the others."""
        return None

    @abstractmethod
    def to_dict(self) -> dict[str, Any]:
        """JSON-safe state with ``variant``; ``shaper_from_dict`` rebuilds it."""

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "Shaper":
        params = {k: v for k, v in d.items() if k != "variant"}
        return cls(**params)


def check_appraisal(appraisal: float) -> float:
    """The appraisal as a finite float (ValueError otherwise)."""
    a = float(appraisal)
    if not np.isfinite(a):
        raise ValueError(f"appraisal must be finite, got {appraisal!r}")
    return a


def shaper_class(variant: str) -> type[Shaper]:
    """The registered class of a variant name (ValueError naming the known ones otherwise)."""
    import dm_core.shaping  # noqa: F401  (registers the variants)

    cls = Shaper.registry.get(variant)
    if cls is None:
        raise ValueError(f"unknown shaping variant {variant!r} (expected one of {sorted(Shaper.registry)})")
    return cls


def make_shaper(variant: str, **params: Any) -> Shaper:
    """A shaper by variant name: none, cumulative (A), learned (B), advice (C), naive (D)."""
    cls = shaper_class(variant)
    try:
        return cls(**params)
    except TypeError as e:
        raise ValueError(f"bad parameters for {variant!r} shaping: {e}") from None


def shaper_from_dict(d: dict[str, Any]) -> Shaper:
    """Rebuild a shaper from its ``to_dict``."""
    return shaper_class(d.get("variant", "")).from_dict(d)
