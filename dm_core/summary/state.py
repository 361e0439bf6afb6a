"""The summary state: the few numbers and labels of a HIS belief that the policy decides from (paper §2.2)."""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any, Sequence

from dm_core import acts
from dm_core.domain import Domain
from dm_core.summary.belief_state import BeliefState, GoalHypothesis
from dm_core.summary.goal import (
    has_constraint, matching_mask, pending_requests, slot_beliefs, top_two, top_values, venue_in_focus, venue_matches,
)

# Fixed vocabulary of last-uact; "none" before the user has spoken.
UACT_TYPES = ("none", "hello", "inform", "request", "confirm", "affirm", "negate", "deny",
              "reqalts", "reqmore", "repeat", "thankyou", "bye", "null")
# A multi-act turn is summarised by its most informative act type, first in this list.
_UACT_PRIORITY = ("bye", "reqalts", "negate", "deny", "request", "confirm", "inform", "affirm",
                  "reqmore", "thankyou", "repeat", "hello", "null")
_UACT_ALIASES = {"ack": "affirm"}
P_STATUSES = ("initial", "none", "unique", "group")
H_STATUSES = ("initial", "supported", "offered", "accepted", "rejected", "notfound", "completed")
# a venue in focus that the user has neither rejected nor asked an alternative to, and that meets h1's goal
FOCUS_STATUSES = ("offered", "accepted", "completed")


@dataclass(frozen=True)
class SummaryState:
    """b(h1), b(h2), last user act type, p-status, h-status, whether requests are pending, the turn, the
    sum of the appraisals the user has given so far in this dialogue (the social score of paper §2.12 A),
    how many distinct venues the system has offered, how many times in a row its last act repeated the
    act before it (set by the dialogue, which sees the system's acts), and, for each slot a feature map asks
    about (``summarise(..., slots=...)``), the masses of its two top values (``slots``: top, second, ...)."""

    top: float
    second: float
    last_uact: str
    p_status: str
    h_status: str
    requests_pending: bool = False
    turn: int = 0
    appraisal_sum: float = 0.0
    offers: int = 0
    repeats: int = 0
    slots: tuple[float, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """The fields as a flat dict (cheaper than ``asdict``'s deep copy, twice a turn); ``slots`` as a list, and
        only when there are any."""
        d = {name: getattr(self, name) for name in _STATE_FIELDS}
        if self.slots:
            d["slots"] = list(self.slots)
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "SummaryState":
        return cls(top=float(d["top"]), second=float(d["second"]), last_uact=str(d["last_uact"]),
                   p_status=str(d["p_status"]), h_status=str(d["h_status"]),
                   requests_pending=bool(d.get("requests_pending", False)), turn=int(d.get("turn", 0)),
                   appraisal_sum=float(d.get("appraisal_sum", 0.0)), offers=int(d.get("offers", 0)),
                   repeats=int(d.get("repeats", 0)), slots=tuple(float(x) for x in d.get("slots", ())))


def uact_type(user_act: str | None, after_answer: bool = False) -> str:
    """The summary act type of a user act string: its most informative act, in the fixed vocabulary.

    ``after_answer``: the last system act only answered questions about a venue (``acts.is_answer``); a bare
    negate there negates nothing, so it does not count (a turn of nothing else is ``null``)."""
    if not user_act:
        return "none"
    try:
        types = {_UACT_ALIASES.get(a.type, a.type) for a in acts.parse(user_act)
                 if not (after_answer and a.type == "negate" and not a.items)}
    except acts.ActParseError:
        return "null"
    for t in _UACT_PRIORITY:
        if t in types:
            return t
    return "null"


def _p_status(h: GoalHypothesis | None, domain: Domain) -> str:
    if not has_constraint(h, domain):
        return "initial"
    n = bin(matching_mask(h, domain)).count("1")
    return "none" if n == 0 else "unique" if n == 1 else "group"


def _last_inform(belief: BeliefState, domain: Domain) -> str | None:
    """What the last system act did with a venue: ``offer`` it (a negate then turns it down), ``answer`` questions
    about it (``acts.is_answer``: a bare negate then says nothing), or neither (None)."""
    try:
        parsed = acts.parse(belief.last_system_act or "")
    except acts.ActParseError:
        return None
    if not any(a.type == "inform" and a.value_of("name") for a in parsed):
        return None
    return "answer" if acts.is_answer(parsed, domain.informable) else "offer"


def _asked_about_focus(h: GoalHypothesis | None, belief: BeliefState) -> bool:
    """Whether h's last user act asked about the venue in focus by name ("is prezzo cheap?"): a question about it."""
    try:
        parsed = acts.parse(h.last_user_act or "") if h is not None else ()
    except acts.ActParseError:
        return False
    asked = acts.asked_venue(parsed)
    return asked is not None and asked == acts.make_value_safe(belief.offered or "")


def _h_status(h: GoalHypothesis | None, belief: BeliefState, domain: Domain, p_status: str, uact: str, pending: bool,
              last_inform: str | None) -> str:
    if p_status == "initial":
        return "initial"
    if p_status == "none":
        return "notfound"
    if not belief.offered or belief.offered == "none":
        return "supported"
    venue = venue_in_focus(belief, domain)
    if (not venue_matches(venue, h, domain) and not _asked_about_focus(h, belief)) or uact == "reqalts" or (
            uact in ("negate", "deny") and last_inform == "offer"):
        return "rejected"
    if pending:
        return "accepted"
    if uact in ("thankyou", "bye") or belief.informed:
        return "completed"
    return "accepted" if uact == "affirm" else "offered"


def summarise(belief: BeliefState, domain: Domain, slots: Sequence[str] = ()) -> SummaryState:
    """Map a belief to its summary state (deterministic); ``slots``: the slots whose two top masses it holds."""
    h1, h2 = top_two(belief)
    last_inform = _last_inform(belief, domain)
    uact = uact_type(h1.last_user_act if h1 is not None and belief.turn > 0 else "", last_inform == "answer")
    pending = bool(pending_requests(belief))
    p_status = _p_status(h1, domain)
    return SummaryState(
        top=float(h1.prob) if h1 is not None else 1.0,
        second=float(h2.prob) if h2 is not None else 0.0,
        last_uact=uact, p_status=p_status,
        h_status=_h_status(h1, belief, domain, p_status, uact, pending, last_inform),
        requests_pending=pending, turn=int(belief.turn), offers=len(set(belief.offered_history)),
        slots=_slot_tops(belief, slots) if slots else (),
    )


def _slot_tops(belief: BeliefState, slots: Sequence[str]) -> tuple[float, ...]:
    out: list[float] = []
    for masses in slot_beliefs(belief, slots).values():
        top = [m for _, m in top_values(masses)[:2]]
        out += top + [0.0] * (2 - len(top))
    return tuple(out)


_STATE_FIELDS = tuple(f.name for f in fields(SummaryState) if f.name != "slots")
