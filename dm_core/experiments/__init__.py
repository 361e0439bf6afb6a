"""The paper's simulation study: conditions, training/test loops, parallel resumable runs, reports."""

from dm_core.experiments.conditions import CONDITIONS, Condition, get_condition

__all__ = ["CONDITIONS", "Condition", "get_condition"]
