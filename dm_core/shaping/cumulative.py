"""A: the running appraisal score as potential, Φ(x_t) = λ·Σ_{k<t} ψ_k (paper §2.12 A).

F_t = γΦ(x_{t+1}) − Φ(x_t) with Φ(terminal) = 0, so each appraisal arrives as an interim reward and, with
γ = 1, a dialogue's shaping sums to −Φ(x_0) = 0. ``keep_terminal=True`` keeps Φ at the terminal state, so
that λ·Σψ stays in the objective (the user-adaptation setting; no longer policy-invariant).

x_t is the summary state *augmented with the score*: the potential is a function of x, not of s. A TD
learner whose features omit the score sees a reward that depends on the dialogue's history and is not
protected by Ng's theorem; ``score`` (Σ_{k<t} ψ_k before ``shape``, Σ_{k≤t} after) is exposed so that the
learner's state can carry it (see docs/learning.md).
"""

from __future__ import annotations

from typing import Any

from dm_core.shaping.base import Shaper, check_appraisal


class CumulativeShaper(Shaper):
    """Potential λ × (sum of this dialogue's appraisals so far); reset per dialogue."""

    variant = "cumulative"
    score_feature = True
    needs_gamma = True

    @classmethod
    def policy_invariant(cls, params: dict[str, Any]) -> bool:
        return not params.get("keep_terminal", False)

    def __init__(self, lam: float = 1.0, gamma: float = 1.0, keep_terminal: bool = False, score: float = 0.0) -> None:
        self.lam, self.gamma, self.keep_terminal = float(lam), float(gamma), bool(keep_terminal)
        self.score = float(score)

    def reset(self) -> None:
        self.score = 0.0

    def potential(self, score: float | None = None) -> float:
        """Φ(x) = λ·score (the current score by default)."""
        return self.lam * (self.score if score is None else float(score))

    def shape(self, reward, appraisal, features=None, next_features=None, terminal=False, action=None,
              next_action=None, learn=True) -> float:
        psi = check_appraisal(appraisal)
        phi_now = self.potential()
        self.score += psi
        phi_next = self.potential() if (self.keep_terminal or not terminal) else 0.0
        return float(reward) + self.gamma * phi_next - phi_now

    def to_dict(self) -> dict[str, Any]:
        return {"variant": self.variant, "lam": self.lam, "gamma": self.gamma, "keep_terminal": self.keep_terminal,
                "score": self.score}
