"""The handcrafted expert policy HDC (paper §2.10), completed into rules that finish dialogues.

Rules over the summary state, first allowed match wins:
 1. turn 0 → greet;
 2. the user says bye, or the task is completed and the user declines more → bye (a thank-you or an ack
    is not a goodbye: users say it mid-dialogue and go on asking; rule 7 asks whether they want more);
 3. h-status rejected or last-uact reqalts → offeralt (offer if nothing was offered yet); (HDC row 1)
    then, a venue in focus and the user asking to hear it again (repeat) → inform: what was last told about it;
    then, a venue in focus that meets the goal and the user stating constraints (restating its goal, or adding
    one the venue meets) → inform: the venue against the goal (the user may not have heard the offer);
 4. requests pending → inform about the venue in focus (offer one first if there is none);
 5. h-status notfound → offer (tells the user nothing matches), unless b(h1) ≤ ``tentative`` → confirm;
 6. h-status supported and (p-status unique, or nothing left to ask) → offer;      (HDC row 2)
 7. a venue in focus and nothing pending (offered / accepted / completed) → reqmore;
 8. b(h1) > ``confident`` → request;                                                (HDC row 3)
 9. b(h1) > ``tentative`` → confreq;                                                (HDC row 4)
10. b(h2) ≥ ``select_min`` and select allowed → select;
11. otherwise confirm;                                                              (HDC default)
then request, offer, bye as fallbacks. A supported goal that still matches a group of venues is refined
(rules 8–11) before offering, so that offers are specific enough; with nothing left to confirm and b(h1)
low (mass split over values the user never said), the next question comes before an offer (issue 11:
before, such offers named a venue the user had said almost nothing about, and a user who checks only
what an offer states took it). The rules are the table ``RULES``; each row proposes action kinds
(``SummaryAction.kind``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from dm_core.policy.base import Decision, Policy, action_set_entry, check_mask, rule_candidates
from dm_core.summary import FOCUS_STATUSES, ActionSet, SummaryState, action_set_from_spec

Condition = Callable[["ExpertPolicy", SummaryState, "set[str]"], bool]


@dataclass(frozen=True)
class Rule:
    """One row of the rule table: when ``when(policy, state, allowed kinds)`` holds, propose ``kinds`` in order."""

    name: str
    when: Condition
    kinds: tuple[str, ...]


RULES: tuple[Rule, ...] = (
    Rule("start", lambda p, s, ok: s.turn == 0, ("greet",)),
    Rule("the user closes", lambda p, s, ok: s.last_uact == "bye" or (s.h_status == "completed" and s.last_uact == "negate"),
         ("bye",)),
    Rule("rejected (HDC row 1)", lambda p, s, ok: s.h_status == "rejected" or s.last_uact == "reqalts",
         ("offeralt", "offer")),
    Rule("the user asks to hear it again", lambda p, s, ok: s.last_uact == "repeat" and s.h_status in FOCUS_STATUSES,
         ("inform",)),
    Rule("the user states what the venue in focus meets", lambda p, s, ok: s.last_uact == "inform"
         and s.h_status in FOCUS_STATUSES and not s.requests_pending, ("inform",)),
    Rule("requests pending", lambda p, s, ok: s.requests_pending, ("inform", "offer")),
    Rule("notfound, doubtful", lambda p, s, ok: s.h_status == "notfound" and s.top <= p.tentative, ("confirm", "offer")),
    Rule("notfound", lambda p, s, ok: s.h_status == "notfound" and s.top > p.tentative, ("offer",)),
    Rule("supported (HDC row 2)", lambda p, s, ok: s.h_status == "supported" and (s.p_status == "unique" or "request" not in ok),
         ("offer",)),
    Rule("a venue in focus", lambda p, s, ok: s.h_status in FOCUS_STATUSES, ("reqmore",)),
    Rule("confident (HDC row 3)", lambda p, s, ok: s.top > p.confident, ("request",)),
    Rule("tentative (HDC row 4)", lambda p, s, ok: p.tentative < s.top <= p.confident, ("confreq", "request")),
    Rule("two close hypotheses", lambda p, s, ok: s.second >= p.select_min, ("select",)),
    Rule("default (HDC default) and fallbacks", lambda p, s, ok: True, ("confirm", "request", "offer", "bye")),
)


class ExpertPolicy(Policy):
    """HDC: thresholds on b(h1), b(h2) plus rules on h-status, p-status and last-uact; never learns.

    The rules propose action kinds; the policy takes the first allowed action of the first allowed kind (in the
    set's order), so it runs on any action set whose actions have these kinds (``his``: each action is its kind).
    """

    name = "expert"

    def __init__(self, confident: float = 0.7, tentative: float = 0.5, select_min: float = 0.2,
                 action_set: ActionSet | None = None) -> None:
        self.confident = float(confident)
        self.tentative = float(tentative)
        self.select_min = float(select_min)
        self._action_set = action_set

    def preferences(self, s: SummaryState, allowed: set[str]) -> list[str]:
        """The action kinds the rules propose for state s (``allowed``: the allowed kinds), most preferred first."""
        return [k for rule in RULES if rule.when(self, s, allowed) for k in rule.kinds]

    def choose(self, state: SummaryState, mask: np.ndarray, rng: np.random.Generator,
               explore: bool = True) -> Decision:
        actions = self.action_set
        m = check_mask(mask, actions)
        first: dict[str, int] = {}
        for i in np.flatnonzero(m).tolist():
            first.setdefault(actions.actions[i].kind, i)
        kind = next((k for k in self.preferences(state, set(first)) if k in first), None)
        i = first[kind] if kind is not None else int(np.flatnonzero(m)[0])
        return Decision(actions.names[i], i, rule_candidates(i, m, actions), explored=False)

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "expert", "confident": self.confident, "tentative": self.tentative,
                "select_min": self.select_min, **action_set_entry(self.action_set)}

    @classmethod
    def from_dict(cls, d: dict[str, Any], domain: Any = None) -> "ExpertPolicy":
        return cls(confident=d.get("confident", 0.7), tentative=d.get("tentative", 0.5),
                   select_min=d.get("select_min", 0.2), action_set=action_set_from_spec(d.get("action_set"), domain))
