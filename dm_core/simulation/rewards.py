"""The task reward of the simulation study: −1 per system turn, +20 for a successful dialogue."""

from __future__ import annotations

TASK_REWARD = {"turn": -1, "success": 20}


def task_reward(turns: int, success: bool) -> int:
    """The return of one dialogue of ``turns`` system turns under ``TASK_REWARD``."""
    return TASK_REWARD["turn"] * int(turns) + TASK_REWARD["success"] * int(bool(success))
