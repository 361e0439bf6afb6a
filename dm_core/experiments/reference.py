"""Reference policies for the study's floor: uniformly random over the allowed summary actions."""

from __future__ import annotations

import numpy as np

from dm_core.policy import Decision, Policy, Transition
from dm_core.summary import SUMMARY_ACTIONS


class RandomPolicy(Policy):
    """Picks uniformly among the unmasked summary actions; never learns."""

    name = "random"

    def choose(self, state, mask, rng: np.random.Generator, explore: bool = True) -> Decision:
        allowed = np.flatnonzero(mask)
        idx = int(rng.choice(allowed))
        cands = [{"action": a, "q": None, "sigma": None, "score": None, "allowed": bool(mask[i])}
                 for i, a in enumerate(SUMMARY_ACTIONS)]
        return Decision(action=SUMMARY_ACTIONS[idx], index=idx, candidates=cands, explored=True)

    def update(self, t: Transition) -> bool:
        return False

    def to_dict(self) -> dict:
        return {"kind": "random"}
