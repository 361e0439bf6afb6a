"""Summary space: the summary state of a HIS belief, the summary actions and their masks, the feature map
ψ(s) / φ(s,a), and the heuristic mapping of summary actions to master acts (paper §2.2, §2.3, §2.7)."""

from dm_core.summary.actions import ACTION_INDEX, BYE_RULES, SUMMARY_ACTIONS, action_index, action_mask, check_bye_rule
from dm_core.summary.features import FeatureMap
from dm_core.summary.mapping import master_act, next_slot
from dm_core.summary.state import H_STATUSES, P_STATUSES, UACT_TYPES, SummaryState, summarise, uact_type

__all__ = [
    "ACTION_INDEX", "BYE_RULES", "FeatureMap", "H_STATUSES", "P_STATUSES", "SUMMARY_ACTIONS", "SummaryState", "UACT_TYPES",
    "action_index", "action_mask", "check_bye_rule", "master_act", "next_slot", "summarise", "uact_type",
]
