"""The summary actions and which of them make sense in a belief state (PyDial-like masks, paper §2.3).

Mask rules (True = allowed):
- greet: only at turn 0, before the user has spoken;
- request: an applicable slot (entity slot, then the kind's slots) is unfilled in h1;
- confreq: h1 holds an ungrounded value to confirm *and* an applicable slot is unfilled;
- confirm: h1 holds an ungrounded value (anything not ``dontcare`` whose grounding is not "grounded");
- select: h1 and h2 (with mass > 0) hold different values for exactly one slot;
- offer: h1 has at least one constraint (p-status is not initial);
- offeralt: something has been offered already (a venue or a no-match);
- inform: a real venue is in focus and the user's requests are pending;
- reqmore: a real venue is in focus;
- bye: when the user says bye; otherwise only with no request pending, and once the user has taken up an
  offer (h-status accepted or completed) or nothing matches (notfound), or from turn ``BYE_ANYWAY_TURN`` on.
  Closing an information dialogue before that makes no sense, and without the rule an untrained learner can
  settle on hanging up (an early −1 beats a long failure): with bye allowed right after any offer, 2 of 20
  TownInfo baseline seeds were still stuck on offer-then-bye at 200 dialogues; with this rule none were
  (20 seeds, 15% error). A "thank you" or "ok" is not a goodbye: users say it mid-dialogue (PyDial's
  simulated user after most answers) and then ask for more.
  This is ``bye_rule="strict"``; ``"offered"`` allows bye once anything has been offered, and ``"always"``
  at every turn (looser action sets, under which a learner must find out for itself when to close).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from dm_core.domain import DONTCARE, Domain
from dm_core.summary.goal import (
    goal_of, has_constraint, pending_requests, spoken, top_two, unconfirmed, unfilled_slots, venue_in_focus,
)

SUMMARY_ACTIONS = ("greet", "request", "confreq", "confirm", "select", "offer", "offeralt", "inform", "reqmore", "bye")
ACTION_INDEX = {a: i for i, a in enumerate(SUMMARY_ACTIONS)}


def action_index(action: str | int) -> int:
    """The index of a summary action given by name or index; ValueError if unknown."""
    if isinstance(action, (int, np.integer)):
        if not 0 <= int(action) < len(SUMMARY_ACTIONS):
            raise ValueError(f"summary action index {action} out of range")
        return int(action)
    if action not in ACTION_INDEX:
        raise ValueError(f"unknown summary action {action!r}; expected one of {SUMMARY_ACTIONS}")
    return ACTION_INDEX[action]


def select_slot(h1: Any, h2: Any) -> str | None:
    """The one slot the user spoke about whose (non-dontcare) values differ between h1 and h2, or None."""
    if h1 is None or h2 is None or h2.prob <= 0:
        return None
    diff = [s for s, v in h1.goal.items()
            if s in h2.goal and v != h2.goal[s] and DONTCARE not in (v, h2.goal[s]) and (spoken(h1, s) or spoken(h2, s))]
    return diff[0] if len(diff) == 1 else None


BYE_ANYWAY_TURN = 12
BYE_RULES = ("strict", "offered", "always")


def check_bye_rule(rule: str) -> str:
    """``rule`` if it is one of BYE_RULES, else ValueError."""
    if rule not in BYE_RULES:
        raise ValueError(f"unknown bye rule {rule!r}; expected one of {BYE_RULES}")
    return rule


def _bye_allowed(state: Any, belief: Any, rule: str) -> bool:
    if rule == "always":
        return True
    strict = state.last_uact == "bye" or (not state.requests_pending and (
        state.h_status in ("accepted", "completed", "notfound") or state.turn >= BYE_ANYWAY_TURN))
    if rule == "offered":
        return strict or bool(belief.offered) or bool(belief.offered_history)
    check_bye_rule(rule)
    return strict


def action_mask(state: Any, belief: Any, domain: Domain, bye_rule: str = "strict") -> np.ndarray:
    """Boolean mask over SUMMARY_ACTIONS (see the module docstring for the rules)."""
    h1, h2 = top_two(belief)
    unfilled = bool(unfilled_slots(goal_of(h1, domain), domain))
    to_confirm = bool(unconfirmed(h1))
    focus = venue_in_focus(belief, domain) is not None
    allowed = {
        "greet": state.turn == 0,
        "request": unfilled,
        "confreq": unfilled and to_confirm,
        "confirm": to_confirm,
        "select": select_slot(h1, h2) is not None,
        "offer": has_constraint(h1, domain),
        "offeralt": bool(belief.offered) or bool(belief.offered_history),
        "inform": focus and bool(pending_requests(belief)),
        "reqmore": focus,
        "bye": _bye_allowed(state, belief, bye_rule),
    }
    mask = np.array([allowed[a] for a in SUMMARY_ACTIONS], dtype=bool)
    if not mask.any():
        mask[SUMMARY_ACTIONS.index("bye")] = True
    return mask
