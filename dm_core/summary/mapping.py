"""The heuristic summary → master mapping of the ``his`` set: fill a summary action from h1, the partitions and
the database (the actions themselves are in ``dm_core.summary.his_actions``).

- request: the unfilled applicable slot whose values split the matching venues most (largest entropy);
  the entity slot (TownInfo's ``type``) always first; when that slot was the system's last question and
  the user's answer left some mass on a value, ``confirm(slot=v)`` of the likeliest value instead of the
  same question again;
- confreq: ``confreq(<h1's ungrounded values>, <next slot>)`` (implicit confirmation plus a request);
- confirm: ``confirm(slot=v)`` for h1's ungrounded value with the lowest marginal over the partitions;
- select: ``select(slot=v1,slot=v2)`` with the values of h1 and h2 for the one slot they differ on;
- offer: ``inform(name=X, <h1's constraints>, <X's values of the other slots that apply to it>)`` (other: no value
  in h1, or ``dontcare``), X the
  first matching venue not offered yet (the first
  matching one if all were), or ``inform(name=none, <constraints>, <slot!=value for each value the user ruled
  out>)`` when nothing matches; right after
  the user asked for something else (reqalts) it is offeralt, so the venue just rejected is not offered again;
- offeralt: the same with a matching venue not offered yet; when every match was offered, the one offered
  last again (the NLG says it is the only one); ``inform(name=none, ...)`` only when nothing matches;
- inform: ``inform(name=X, <requested slot>=<value>, ...)`` about the venue in focus (``none`` when the
  venue lacks the attribute); when that venue is the system's last offer and no longer meets h1 (the user moved
  its goal away from it), the offer of one that does instead; a venue the user asked about by name is answered
  about whatever the goal;
- reqmore, bye, greet: ``reqmore()``, ``bye()``, ``hello()``.
When a summary action does not apply (it was masked), the mapping falls back to the nearest act that does.
"""

from __future__ import annotations

from typing import Any

from dm_core import acts
from dm_core.acts import Act, Item
from dm_core.domain import DONTCARE, Domain
from dm_core.summary.belief_state import BeliefState, GoalHypothesis
from dm_core.summary.goal import (
    applicable_slots, excluded_of, goal_of, matching_mask, pending_requests, select_slot, split_entropy, unconfirmed, unfilled_slots,
    venue_in_focus, venue_matches,
)


def _safe(value: Any) -> str:
    text = " ".join(acts.make_value_safe(str(value)).split())
    return text or "none"


def next_slot(h: GoalHypothesis | None, domain: Domain) -> str | None:
    """The slot to ask next: the entity slot if unfilled, else the one that splits the matches most."""
    goal = goal_of(h, domain)
    slots = unfilled_slots(goal, domain)
    if not slots:
        return None
    if domain.entity_slot in slots:
        return domain.entity_slot
    mask = matching_mask(h, domain) or domain.db.mask({k: v for k, v in goal.items() if k == domain.entity_slot})
    best = max(range(len(slots)), key=lambda i: (split_entropy(slots[i], mask, domain), -i))
    return slots[best]


def _constraints(goal: dict[str, str], domain: Domain) -> list[Item]:
    return [Item(s, goal[s]) for s in domain.informable if s in goal and goal[s] != DONTCARE]


def _exclusions(h: GoalHypothesis | None, goal: dict[str, str], domain: Domain) -> list[Item]:
    """``slot!=value`` for each value the user ruled out in h on a slot with no value of its own: a no-match states
    everything its search left out, so that a user whose "not that" was misheard can object."""
    excluded = excluded_of(h, domain)
    return [Item(s, _safe(v), negated=True) for s in domain.informable if s in excluded and s not in goal
            for v in sorted(excluded[s]) if v != DONTCARE]


def _marginal(partitions: list, slot: str, value: str) -> float:
    """The mass of the partitions (``belief.partitions()``) that fix slot to value."""
    return sum(p for g, _, p in partitions if g.get(slot) == value)


def _request(h: GoalHypothesis | None, domain: Domain, belief: BeliefState | None = None) -> str:
    slot = next_slot(h, domain)
    if slot is None:
        return "reqmore()"
    heard = _heard_value(belief, slot) if belief is not None and _just_asked(belief, slot) else None
    if heard is not None:
        return str(Act("confirm", (Item(slot, heard),)))
    return str(Act("request", (Item(slot),)))


def _just_asked(belief: BeliefState, slot: str) -> bool:
    try:
        return any(a.type == "request" and slot in a.bare_slots() for a in acts.parse(belief.last_system_act or ""))
    except acts.ActParseError:
        return False


def _heard_value(belief: BeliefState, slot: str) -> str | None:
    """The most probable value of a slot over the partitions (``dontcare`` aside), if any has mass."""
    mass: dict[str, float] = {}
    for g, _, p in belief.partitions():
        v = g.get(slot)
        if v is not None and v != DONTCARE:
            mass[v] = mass.get(v, 0.0) + p
    return max(sorted(mass), key=mass.__getitem__) if mass else None


def _confirm(h: GoalHypothesis | None, belief: BeliefState, domain: Domain) -> str:
    slots = unconfirmed(h)
    if not slots:
        return _request(h, domain)
    order = {s: i for i, s in enumerate(domain.informable)}
    parts = belief.partitions()
    slot = min(slots, key=lambda s: (_marginal(parts, s, h.goal[s]), order.get(s, len(order)), s))
    return str(Act("confirm", (Item(slot, h.goal[slot]),)))


def _confreq(h: GoalHypothesis | None, belief: BeliefState, domain: Domain) -> str:
    slot = next_slot(h, domain)
    slots = unconfirmed(h)
    if not slots:
        return _request(h, domain)
    if slot is None:
        return _confirm(h, belief, domain)
    return str(Act("confreq", tuple(Item(s, h.goal[s]) for s in slots) + (Item(slot),)))


def _offer(h: GoalHypothesis | None, belief: BeliefState, domain: Domain, alternative: bool) -> str:
    goal = goal_of(h, domain)
    matches = domain.db.indices(matching_mask(h, domain))
    seen = set(belief.offered_history or ())
    if belief.offered:
        seen.add(belief.offered)
    fresh = [i for i in matches if _safe(domain.db.venues[i].get("name", "")) not in seen]
    pick = fresh[0] if fresh else (matches[0] if matches and not alternative else _offered_match(matches, belief, domain))
    if pick is None:
        return str(Act("inform", (Item("name", "none"),) + tuple(_constraints(goal, domain))
                       + tuple(_exclusions(h, goal, domain))))
    venue = domain.db.venues[pick]
    return str(Act("inform", (Item("name", _safe(venue["name"])),) + tuple(_constraints(goal, domain))
                   + tuple(_described(venue, goal, domain))))


def _described(venue: dict[str, str], goal: dict[str, str], domain: Domain) -> list[Item]:
    """The venue's values of the slots that apply to it and the user has not constrained (no value, or
    ``dontcare``): an offer says what the venue is, so that a user who wants something else there can say so
    (issue 11: users who check only what the offer states took venues that broke a constraint they had not
    yet been asked about, or whose "don't care" was misheard)."""
    etype = {domain.entity_slot: venue[domain.entity_slot]} if domain.entity_slot and venue.get(domain.entity_slot) else {}
    return [Item(s, _safe(venue[s])) for s in applicable_slots({**goal, **etype}, domain)
            if goal.get(s, DONTCARE) == DONTCARE and s in domain.informable and venue.get(s)]


def _offered_match(matches: list[int], belief: BeliefState, domain: Domain) -> int | None:
    """The venue offered most recently (the one in focus first) that still meets the goal, if any: asked for
    something else when no other venue matches, the system names it again as the only one; saying
    ``name=none`` would tell the user that nothing matches."""
    by_name = {_safe(domain.db.venues[i].get("name", "")): i for i in matches}
    for name in [belief.offered, *reversed(belief.offered_history or ())]:
        if name in by_name:
            return by_name[name]
    return None


def _offered_last(belief: BeliefState) -> bool:
    """The venue in focus is the one the system offered last, not one the user asked about by name."""
    return bool(belief.offered_history) and belief.offered_history[-1] == belief.offered


def _inform(h: GoalHypothesis | None, belief: BeliefState, domain: Domain, answer: bool = True) -> str:
    """About the venue in focus: the slots requested of it (``answer``; none requested, or not ``answer``: its
    values of the goal's slots)."""
    venue = venue_in_focus(belief, domain)
    if venue is None or (_offered_last(belief) and not venue_matches(venue, h, domain)):
        return _offer(h, belief, domain, alternative=False)
    slots = (pending_requests(belief) or sorted(belief.requested or {})) if answer else []
    items = [Item("name", _safe(venue["name"]))]
    items += [Item(s, _safe(venue.get(s, "none"))) for s in dict.fromkeys(slots) if s != "name"]
    if len(items) == 1:
        items += [Item(s, _safe(venue[s])) for s in domain.informable if s in venue and s in goal_of(h, domain)]
    return str(Act("inform", tuple(items)))


def _select(h1: GoalHypothesis | None, h2: GoalHypothesis | None, belief: BeliefState, domain: Domain) -> str:
    slot = select_slot(h1, h2)
    if slot is None:
        return _confirm(h1, belief, domain)
    return str(Act("select", (Item(slot, h1.goal[slot]), Item(slot, h2.goal[slot]))))


def master_act(action: str, belief: BeliefState, domain: Domain) -> str:
    """The canonical system act for a summary action of the ``his`` set in this belief (deterministic)."""
    from dm_core.summary.action_set import ActionContext, get_action_set

    return get_action_set("his").realise(action, ActionContext(belief, domain))
