"""Summary space: the summary state of a belief, the action sets (summary actions with their masks and their
mapping to master acts), the feature map ψ(s) / φ(s,a) (paper §2.2, §2.3, §2.7)."""

from dm_core.summary.action_set import (
    ACTION_SETS, DEFAULT_ACTION_SET, ActionContext, ActionSet, SummaryAction, action_set_from_spec, action_set_names,
    check_action_set, get_action_set,
)
from dm_core.summary.belief_state import BeliefState, GoalHypothesis
from dm_core.summary.actions import ACTION_INDEX, BYE_RULES, SUMMARY_ACTIONS, action_index, action_mask, check_bye_rule
from dm_core.summary.features import FeatureMap
from dm_core.summary.mapping import master_act, next_slot
from dm_core.summary.state import FOCUS_STATUSES, H_STATUSES, P_STATUSES, UACT_TYPES, SummaryState, summarise, uact_type

__all__ = [
    "ACTION_INDEX", "ACTION_SETS", "ActionContext", "ActionSet", "BYE_RULES", "BeliefState", "GoalHypothesis", "DEFAULT_ACTION_SET", "FeatureMap",
    "FOCUS_STATUSES", "H_STATUSES", "P_STATUSES", "SUMMARY_ACTIONS", "SummaryAction", "SummaryState", "UACT_TYPES",
    "action_index", "action_mask", "action_set_from_spec", "action_set_names", "check_action_set", "check_bye_rule",
    "get_action_set", "master_act", "next_slot", "summarise", "uact_type",
]
