"""Questions about the top hypotheses' goal that the summary, the masks and the mapping all ask."""

from __future__ import annotations

import math
from typing import Mapping, Sequence

from dm_core.domain import DONTCARE, Domain, VenueDB
from dm_core.summary.belief_state import BeliefState, GoalHypothesis

REQUEST_THRESHOLD = 0.4
SPOKEN = ("informed", "grounded", "denied")


def top_two(belief: BeliefState) -> tuple[GoalHypothesis | None, GoalHypothesis | None]:
    """The best and second-best hypotheses of a belief (None where absent)."""
    hyps = belief.hypotheses(2)
    return (hyps[0] if hyps else None, hyps[1] if len(hyps) > 1 else None)


def spoken(h: GoalHypothesis, slot: str) -> bool:
    """Whether the user has spoken about the slot in this hypothesis (informed, grounded or denied)."""
    return h.grounding.get(slot, "informed") in SPOKEN


def goal_of(h: GoalHypothesis | None, domain: Domain) -> dict[str, str]:
    """The user's side of h's goal: values the user gave, plus the entity type if the partition fixes it.

    Values a partition holds only because a system act split on them (an offer, a select) are not the
    user's constraints and are left out.
    """
    if h is None:
        return {}
    return {s: v for s, v in h.goal.items() if s == domain.entity_slot or spoken(h, s)}


def select_slot(h1: GoalHypothesis | None, h2: GoalHypothesis | None) -> str | None:
    """The one slot the user spoke about whose (non-dontcare) values differ between h1 and h2, or None."""
    if h1 is None or h2 is None or h2.prob <= 0:
        return None
    diff = [s for s, v in h1.goal.items()
            if s in h2.goal and v != h2.goal[s] and DONTCARE not in (v, h2.goal[s]) and (spoken(h1, s) or spoken(h2, s))]
    return diff[0] if len(diff) == 1 else None


def excluded_of(h: GoalHypothesis | None, domain: Domain) -> dict[str, frozenset[str]]:
    """The values the user ruled out in h (excluded values from system splits left out)."""
    if h is None:
        return {}
    return {s: frozenset(v) for s, v in h.excluded.items() if v and spoken(h, s)}


def has_constraint(h: GoalHypothesis | None, domain: Domain) -> bool:
    """Whether the user has fixed or ruled out any value yet in h."""
    return bool(goal_of(h, domain)) or bool(excluded_of(h, domain))


def applicable_slots(goal: Mapping[str, str], domain: Domain) -> tuple[str, ...]:
    """Slots the system may ask about for this goal: the entity slot first, then the kind's slots."""
    askable = set(domain.system_requestable)
    slots = [domain.entity_slot] if domain.entity_slot else []
    slots += [s for s in domain.slots_for(domain.entity_type_of(goal)) if s != domain.entity_slot]
    return tuple(s for s in slots if s in askable)


def unfilled_slots(goal: Mapping[str, str], domain: Domain) -> tuple[str, ...]:
    """Applicable slots with no value (``dontcare`` counts as filled)."""
    return tuple(s for s in applicable_slots(goal, domain) if s not in goal)


def unconfirmed(h: GoalHypothesis | None) -> tuple[str, ...]:
    """Slots whose value the user informed in h and has not yet grounded."""
    if h is None:
        return ()
    return tuple(s for s, v in h.goal.items() if v != DONTCARE and h.grounding.get(s, "informed") == "informed")


def matching_mask(h: GoalHypothesis | None, domain: Domain) -> int:
    """Bitset of the venues that meet the user's goal in h and avoid the values the user ruled out."""
    return domain.db.mask(goal_of(h, domain), excluded_of(h, domain))


def venue_matches(venue: Mapping[str, str] | None, h: GoalHypothesis | None, domain: Domain) -> bool:
    """Whether a venue meets the user's goal in h and has none of the values the user ruled out."""
    if venue is None:
        return False
    if not VenueDB.matches(venue, goal_of(h, domain)):
        return False
    return not any(venue.get(s) in vals for s, vals in excluded_of(h, domain).items())


def slot_beliefs(belief: BeliefState, slots: Sequence[str]) -> dict[str, dict[str, float]]:
    """Each slot's belief: the mass of each of its values (``dontcare`` included) over the hypotheses in which the
    user spoke about the slot; what is missing to 1 is "no value yet" (PyDial's ``**NONE**``).

    A tracker that offers ``slot_masses()`` (the same sums for its slots, e.g. ``HISBelief``'s, computed once per
    belief state) is read through it; otherwise the hypotheses are summed here (``hypothesis_slot_beliefs``)."""
    own = getattr(belief, "slot_masses", None)
    if own is None:
        return hypothesis_slot_beliefs(belief, slots)
    masses = own()
    return {s: masses.get(s, {}) for s in slots}


def hypothesis_slot_beliefs(belief: BeliefState, slots: Sequence[str]) -> dict[str, dict[str, float]]:
    """``slot_beliefs`` by definition: every hypothesis' mass added to its values, one by one, best first."""
    out: dict[str, dict[str, float]] = {s: {} for s in slots}
    for h in belief.hypotheses():
        for s, v in h.goal.items():
            if s in out and spoken(h, s):
                out[s][v] = out[s].get(v, 0.0) + float(h.prob)
    return out


def top_values(masses: Mapping[str, float]) -> list[tuple[str, float]]:
    """A slot's values by mass, highest first (by name on ties)."""
    if len(masses) < 2:
        return list(masses.items())
    return sorted(masses.items(), key=lambda kv: (-kv[1], kv[0]))


def pending_requests(belief: BeliefState) -> list[str]:
    """Requested slots above the threshold, most probable first (slot order on ties)."""
    req = belief.requested or {}
    return [s for s, p in sorted(req.items(), key=lambda kv: (-kv[1], kv[0])) if p >= REQUEST_THRESHOLD]


def venue_in_focus(belief: BeliefState, domain: Domain) -> dict[str, str] | None:
    """The venue last offered, if it is a real venue of the database."""
    name = belief.offered
    if not name or name == "none":
        return None
    return domain.db.by_name(name)


def split_entropy(slot: str, mask: int, domain: Domain) -> float:
    """Entropy of a slot's values among the venues in mask: how much asking it narrows the search."""
    counts = domain.db.value_counts(slot, mask)
    total = sum(counts.values())
    if total == 0:
        return 0.0
    return -sum(c / total * math.log(c / total) for c in counts.values())
