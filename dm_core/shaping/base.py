"""The shaper interface and the variant registry.

A shaper turns the task reward of transition t and the appraisal ψ_t ∈ {−1, 0, +1} of system act a_t
(0 = none given) into the reward the learner sees. ``reset()`` starts a dialogue; state that should
outlive a dialogue (a fitted potential) survives it. ``gamma`` must be the learner's γ.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any, ClassVar

import numpy as np


class Shaper(ABC):
    """Maps (task reward, appraisal, transition) to a shaped reward."""

    variant: ClassVar[str] = ""
    registry: ClassVar[dict[str, type["Shaper"]]] = {}

    def __init_subclass__(cls, **kw: Any) -> None:
        super().__init_subclass__(**kw)
        if cls.variant:
            Shaper.registry[cls.variant] = cls

    def reset(self) -> None:
        """Start of a dialogue."""

    @abstractmethod
    def shape(self, reward: float, appraisal: float, features: np.ndarray | None = None,
              next_features: np.ndarray | None = None, terminal: bool = False, action: int | None = None,
              next_action: int | None = None) -> float:
        """The reward the learner sees for transition t."""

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


def make_shaper(variant: str, **params: Any) -> Shaper:
    """A shaper by variant name: none, cumulative (A), learned (B), advice (C), naive (D)."""
    import dm_core.shaping  # noqa: F401  (registers the variants)

    cls = Shaper.registry.get(variant)
    if cls is None:
        raise ValueError(f"unknown shaping variant {variant!r} (expected one of {sorted(Shaper.registry)})")
    try:
        return cls(**params)
    except TypeError as e:
        raise ValueError(f"bad parameters for {variant!r} shaping: {e}") from None


def shaper_from_dict(d: dict[str, Any]) -> Shaper:
    """Rebuild a shaper from its ``to_dict``."""
    import dm_core.shaping  # noqa: F401

    cls = Shaper.registry.get(d.get("variant", ""))
    if cls is None:
        raise ValueError(f"unknown shaping variant {d.get('variant')!r}")
    return cls.from_dict(d)
