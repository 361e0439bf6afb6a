"""The learned policy: a KTD learner over the summary feature map, with an exploration rule (paper §2.5–2.7).

An optional ``advisor`` (an object with ``advice(psi) -> array[A]``, e.g. the state–action shaper of
``dm_core.shaping``) is added to Q before selection: with look-ahead advice the learner estimates Q* − Φ,
so acting on Q + Φ is what keeps the policy invariant (Wiewiora et al. 2003). ``dm_core.agent.build_agent``
attaches it; ``to_dict`` keeps a shaper advisor's state, so a saved advised policy chooses as it did.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from dm_core.domain import Domain
from dm_core.policy.base import Decision, Policy, Transition, action_set_entry, check_mask
from dm_core.policy.exploration import Exploration, Greedy, argmax_allowed, make_exploration
from dm_core.policy.ktd import KalmanTD, KTDConfig, ktd_class, learner_from_dict
from dm_core.summary import ActionSet, FeatureMap, SummaryState, action_set_from_spec, get_action_set

DEFAULT_EXPLORATION = {"kind": "bonus", "beta": 10.0, "beta0": 1.0}


class LearnedPolicy(Policy):
    """Chooses on the learner's Q (mean, σ) through ``exploration``; ``update`` feeds the learner unless frozen."""

    def __init__(self, domain: Domain, feature_map: FeatureMap, learner: KalmanTD, exploration: Exploration,
                 frozen: bool = False, advisor: Any = None, action_set: ActionSet | None = None) -> None:
        if (learner.n_actions, learner.n_features) != (feature_map.n_actions, feature_map.n_features):
            raise ValueError("learner and feature map disagree on the number of actions or features")
        actions = action_set if action_set is not None else get_action_set()
        if actions.names != feature_map.actions:
            raise ValueError(f"the feature map's actions {feature_map.actions} are not those of the action set "
                             f"{actions.name!r} {actions.names}")
        self._action_set = actions
        self.domain = domain
        self.feature_map = feature_map
        self.learner = learner
        self.exploration = exploration
        self.frozen = bool(frozen)
        self.advisor = advisor

    @property
    def name(self) -> str:
        return f"{self.learner.kind}+{self.exploration.kind}"

    @property
    def version(self) -> int:
        return self.learner.n_updates

    def choose(self, state: SummaryState, mask: np.ndarray, rng: np.random.Generator,
               explore: bool = True) -> Decision:
        m = check_mask(mask, self.action_set)
        psi = self.feature_map.features(state)
        mean, var = self.learner.q_values(psi)
        adv = np.zeros_like(mean) if self.advisor is None else np.asarray(self.advisor.advice(psi), float)
        value = mean + adv

        def sample(g: np.random.Generator) -> np.ndarray:
            return self.learner.sample_q(psi, g) + adv

        rule = self.exploration if explore else Greedy()
        idx, scores = rule.choose(value, var, m, rng, sample)
        greedy = np.where(m, value, -np.inf)
        explored = bool(greedy[idx] < greedy.max() - 1e-12 * max(1.0, abs(greedy.max())))
        sigma = np.sqrt(np.maximum(var, 0.0))
        candidates = [{"action": a, "q": q, "sigma": sd, "score": sc if ok else None, "allowed": ok}
                      for a, q, sd, sc, ok in zip(self.feature_map.actions, value.tolist(), sigma.tolist(),
                                                  np.asarray(scores, dtype=float).tolist(), m.tolist())]
        return Decision(self.feature_map.actions[idx], idx, candidates, explored=explored)

    def greedy_index(self, state: SummaryState, mask: np.ndarray, rng: np.random.Generator) -> int:
        """The greedy allowed action on Q (+ advice), ties broken by ``rng``."""
        psi = self.feature_map.features(state)
        mean, _ = self.learner.q_values(psi)
        if self.advisor is not None:
            mean = mean + np.asarray(self.advisor.advice(psi), float)
        return argmax_allowed(mean, check_mask(mask, self.action_set), rng)

    def update(self, t: Transition) -> bool:
        """Pass the transition to the learner; False when frozen or refused."""
        if self.frozen:
            return False
        return self.learner.update(t.features, t.action, t.reward, t.next_features, t.next_mask, t.terminal,
                                   next_action=t.next_action, next_advice=t.next_advice)

    def to_dict(self) -> dict[str, Any]:
        """The learner, exploration, feature map and frozen flag; an advisor with ``to_dict`` (a C shaper) too, so
        that a saved advised policy chooses as it did."""
        d = {"kind": "learned", "learner": self.learner.to_dict(), "exploration": self.exploration.to_dict(),
             "features": self.feature_map.to_dict(), "frozen": self.frozen, **action_set_entry(self.action_set)}
        if self.advisor is not None and hasattr(self.advisor, "to_dict"):
            d["advisor"] = self.advisor.to_dict()
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any], domain: Domain) -> "LearnedPolicy":
        advisor = None
        if d.get("advisor") is not None:
            from dm_core.shaping import shaper_from_dict

            advisor = shaper_from_dict(d["advisor"])
        return cls(domain, FeatureMap.from_dict(d.get("features", {})), learner_from_dict(d["learner"]),
                   make_exploration(d.get("exploration")), frozen=bool(d.get("frozen", False)), advisor=advisor,
                   action_set=action_set_from_spec(d.get("action_set"), domain))


def make_learned_policy(domain: Domain, learner: str = "ktdq", exploration: dict[str, Any] | None = None,
                        ktd: dict[str, Any] | KTDConfig | None = None, frozen: bool = False,
                        score_feature: bool = False, score_scale: float = 0.2,
                        action_set: ActionSet | None = None) -> LearnedPolicy:
    """A fresh learner (θ = 0, P = prior_var·I) on the default summary feature map, over ``action_set``'s actions
    (``his`` by default; Q has one block of the map per action, and ψ(s) holds the top masses of each slot a
    slot-wise set's actions are about).

    ``score_feature`` adds the dialogue's appraisal sum to ψ(s): needed for the cumulative-potential shaping
    (variant A) to keep the optimal policy (see ``dm_core.summary.features``).
    """
    cls = ktd_class(learner)
    config = ktd if isinstance(ktd, KTDConfig) else KTDConfig.from_dict(ktd)
    actions = action_set if action_set is not None else get_action_set()
    fm = FeatureMap(actions=actions.names, score_feature=score_feature, score_scale=score_scale, slots=actions.slots)
    return LearnedPolicy(domain, fm, cls(fm.n_actions, fm.n_features, config),
                         make_exploration(exploration or DEFAULT_EXPLORATION), frozen=frozen, action_set=actions)
