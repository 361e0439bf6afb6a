"""The handcrafted expert policy HDC (paper §2.10), completed into rules that finish dialogues.

Rules over the summary state, first allowed match wins:
 1. turn 0 → greet;
 2. the user says bye, or the task is completed and the user declines more → bye (a thank-you or an ack
    is not a goodbye: users say it mid-dialogue and go on asking; rule 7 asks whether they want more);
 3. h-status rejected or last-uact reqalts → offeralt (offer if nothing was offered yet); (HDC row 1)
 4. requests pending → inform about the venue in focus (offer one first if there is none);
 5. h-status notfound → offer (tells the user nothing matches), unless b(h1) ≤ ``tentative`` → confirm;
 6. h-status supported and (p-status unique, or nothing left to ask) → offer;      (HDC row 2)
 7. a venue in focus and nothing pending (offered / accepted / completed) → reqmore;
 8. b(h1) > ``confident`` → request;                                                (HDC row 3)
 9. b(h1) > ``tentative`` → confreq;                                                (HDC row 4)
10. b(h2) ≥ ``select_min`` and select allowed → select;
11. otherwise confirm;                                                              (HDC default)
then offer, request, bye as fallbacks. A supported goal that still matches a group of venues is refined
(rules 8–11) before offering, so that offers are specific enough.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from dm_core.policy.base import Decision, Policy, check_mask, rule_candidates
from dm_core.summary import ACTION_INDEX, SUMMARY_ACTIONS, SummaryState


class ExpertPolicy(Policy):
    """HDC: thresholds on b(h1), b(h2) plus rules on h-status, p-status and last-uact; never learns."""

    name = "expert"

    def __init__(self, confident: float = 0.7, tentative: float = 0.5, select_min: float = 0.2) -> None:
        self.confident = float(confident)
        self.tentative = float(tentative)
        self.select_min = float(select_min)

    def preferences(self, s: SummaryState, allowed: set[str]) -> list[str]:
        """The actions the rules propose for state s, most preferred first."""
        prefs: list[str] = ["greet"] if s.turn == 0 else []
        if s.last_uact == "bye" or (s.h_status == "completed" and s.last_uact == "negate"):
            prefs.append("bye")
        if s.h_status == "rejected" or s.last_uact == "reqalts":
            prefs += ["offeralt", "offer"]
        if s.requests_pending:
            prefs += ["inform", "offer"]
        if s.h_status == "notfound":
            prefs += ["confirm", "offer"] if s.top <= self.tentative else ["offer"]
        if s.h_status == "supported" and (s.p_status == "unique" or "request" not in allowed):
            prefs.append("offer")
        if s.h_status in ("offered", "accepted", "completed"):
            prefs.append("reqmore")
        if s.top > self.confident:
            prefs.append("request")
        elif s.top > self.tentative:
            prefs += ["confreq", "request"]
        if s.second >= self.select_min:
            prefs.append("select")
        prefs += ["confirm", "offer", "request", "bye"]
        return prefs

    def choose(self, state: SummaryState, mask: np.ndarray, rng: np.random.Generator,
               explore: bool = True) -> Decision:
        m = check_mask(mask)
        allowed = {a for a, ok in zip(SUMMARY_ACTIONS, m) if ok}
        action = next((a for a in self.preferences(state, allowed) if a in allowed), None)
        if action is None:
            action = SUMMARY_ACTIONS[int(np.flatnonzero(m)[0])]
        i = ACTION_INDEX[action]
        return Decision(action, i, rule_candidates(i, m), explored=False)

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "expert", "confident": self.confident, "tentative": self.tentative,
                "select_min": self.select_min}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "ExpertPolicy":
        return cls(confident=d.get("confident", 0.7), tentative=d.get("tentative", 0.5),
                   select_min=d.get("select_min", 0.2))
