"""Policies over summary states: the interface, the expert HDC rules and (lazily) the KTD learners."""

from typing import Any

from dm_core.policy.base import (
    Decision, Policy, RandomPolicy, Transition, check_mask, load_policy, policy_from_dict, rule_candidates,
    save_policy,
)
from dm_core.policy.expert import ExpertPolicy

__all__ = [
    "Decision", "ExpertPolicy", "LearnedPolicy", "Policy", "RandomPolicy", "Transition", "check_mask",
    "load_policy", "policy_from_dict", "rule_candidates", "save_policy",
]


def __getattr__(name: str) -> Any:
    if name == "LearnedPolicy":
        from dm_core.policy.learned import LearnedPolicy

        return LearnedPolicy
    raise AttributeError(f"module 'dm_core.policy' has no attribute {name!r}")
