"""The two shapers without a potential: ``none`` (task reward only) and ``naive`` (D, r + λψ)."""

from __future__ import annotations

from typing import Any

from dm_core.shaping.base import Shaper, check_appraisal


class NoShaper(Shaper):
    """The task reward, unchanged (the BASELINE condition)."""

    variant = "none"

    def __init__(self, gamma: float = 1.0, lam: float = 1.0) -> None:
        self.gamma, self.lam = float(gamma), float(lam)

    def shape(self, reward, appraisal, features=None, next_features=None, terminal=False, action=None,
              next_action=None, learn=True) -> float:
        check_appraisal(appraisal)
        return float(reward)

    def to_dict(self) -> dict[str, Any]:
        return {"variant": self.variant, "gamma": self.gamma, "lam": self.lam}


class NaiveShaper(Shaper):
    """D: r + λψ. Not potential-based, so biased appraisals change the optimal policy (the ablation)."""

    variant = "naive"
    potential_based = False

    def __init__(self, lam: float = 1.0, gamma: float = 1.0) -> None:
        self.lam, self.gamma = float(lam), float(gamma)

    def shape(self, reward, appraisal, features=None, next_features=None, terminal=False, action=None,
              next_action=None, learn=True) -> float:
        return float(reward) + self.lam * check_appraisal(appraisal)

    def to_dict(self) -> dict[str, Any]:
        return {"variant": self.variant, "lam": self.lam, "gamma": self.gamma}
