"""User goals (constraints, requests, a negotiation plan) and objective task success from system acts."""

from __future__ import annotations

import weakref
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from dm_core.acts import ActParseError, make_value_safe, parse
from dm_core.domain import DONTCARE, Domain, VenueDB

NONE_VENUE = "none"


def norm(value: str) -> str:
    """A value as it can appear in an act string: lower case, reserved characters and extra spaces gone."""
    return " ".join(make_value_safe(str(value)).split())


def attr(venue: Mapping[str, str] | None, slot: str) -> str | None:
    """A venue's normalised value for ``slot``, None if it has none (absent or empty)."""
    value = norm(venue.get(slot, "")) if venue is not None else ""
    return value or None


_NAME_INDEX: "weakref.WeakKeyDictionary[VenueDB, dict[str, dict[str, str]]]" = weakref.WeakKeyDictionary()


def venue_named(domain: Domain, name: str) -> dict[str, str] | None:
    """The venue whose (normalised) name is ``name``, or None."""
    index = _NAME_INDEX.get(domain.db)
    if index is None:
        index = {norm(v["name"]): v for v in domain.db.venues if "name" in v}
        _NAME_INDEX[domain.db] = index
    return index.get(norm(name))


@dataclass
class GoalConfig:
    """Options of ``sample_goal``.

    ``min/max_constraints`` bound the constrained slots (entity type not counted), each dontcare with
    ``p_dontcare``; ``min/max_requests`` bound the requests, an informable slot being ``informable_request_weight``
    times as likely as an attribute such as phone; with ``p_nomatch`` the goal has no venue and a plan of one
    relaxation (two with ``p_two_step`` when possible) that leads to one; a relaxation is "any value" with
    ``p_relax_dontcare``, else the value that matches.
    """

    min_constraints: int = 1
    max_constraints: int = 4
    p_dontcare: float = 0.15
    min_requests: int = 1
    max_requests: int = 3
    informable_request_weight: float = 0.3
    p_nomatch: float = 0.2
    p_relax_dontcare: float = 0.5
    p_two_step: float = 0.3


@dataclass
class Goal:
    """What the user wants: ``constraints`` (slot -> value or dontcare), ``requests`` (slots to be told) and
    ``alternatives``, the ordered relaxations (slot -> new value or dontcare) applied one by one, cumulatively,
    each time the user is told nothing matches."""

    constraints: dict[str, str]
    requests: list[str] = field(default_factory=list)
    alternatives: list[dict[str, str]] = field(default_factory=list)

    def constraint_sets(self) -> list[dict[str, str]]:
        """The original constraints, then the constraints after each relaxation step."""
        out = [dict(self.constraints)]
        for step in self.alternatives:
            out.append({**out[-1], **step})
        return out

    def matched(self, domain: Domain) -> bool:
        """Whether some venue meets the original constraints."""
        return domain.db.count(self.constraints) > 0

    def to_dict(self) -> dict[str, Any]:
        return {"constraints": dict(self.constraints), "requests": list(self.requests),
                "alternatives": [dict(a) for a in self.alternatives]}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "Goal":
        return cls(constraints=dict(d["constraints"]), requests=list(d.get("requests", [])),
                   alternatives=[dict(a) for a in d.get("alternatives", [])])


def _requests(domain: Domain, constraints: Mapping[str, str], rng: np.random.Generator, cfg: GoalConfig) -> list[str]:
    matching = domain.db.query(constraints)
    skip = {"name", domain.entity_slot}
    cands = [s for s in domain.requestable if s not in skip and all(attr(v, s) for v in matching)
             and constraints.get(s, DONTCARE) == DONTCARE]
    if not cands:
        return []
    w = np.array([cfg.informable_request_weight if s in domain.informable else 1.0 for s in cands])
    hi = min(cfg.max_requests, len(cands))
    n = int(rng.integers(min(cfg.min_requests, hi), hi + 1))
    pick = rng.choice(len(cands), size=n, replace=False, p=w / w.sum())
    return [cands[i] for i in sorted(pick)]


def _unmatch(domain: Domain, constraints: dict[str, str], rng: np.random.Generator,
             cfg: GoalConfig) -> tuple[dict[str, str], list[dict[str, str]]] | None:
    """Change one value so that nothing matches, with a relaxation plan back to a match (None if impossible)."""
    db = domain.db
    concrete = [s for s, v in constraints.items() if s != domain.entity_slot and v != DONTCARE]
    for i in rng.permutation(len(concrete)):
        slot = concrete[i]
        values = [v for v in domain.values(slot) if v != constraints[slot]]
        for j in rng.permutation(len(values)):
            bad = {**constraints, slot: values[j]}
            if db.count(bad):
                continue
            fix = DONTCARE if rng.random() < cfg.p_relax_dontcare else constraints[slot]
            plan = [{slot: fix}]
            others = [s for s in concrete if s != slot]
            if others and rng.random() < cfg.p_two_step:
                other = others[int(rng.integers(len(others)))]
                if not db.count({**bad, other: DONTCARE}):
                    plan.insert(0, {other: DONTCARE})
            return bad, plan
    return None


def sample_goal(domain: Domain, rng: np.random.Generator, config: GoalConfig | None = None) -> Goal:
    """Draw a goal from a database venue, so that it has a match, or (with ``p_nomatch``) none but a way to one."""
    cfg = config or GoalConfig()
    venues = domain.db.venues
    want_nomatch = rng.random() < cfg.p_nomatch
    goal = None
    for _ in range(50):
        target = venues[int(rng.integers(len(venues)))]
        etype = target.get(domain.entity_slot) if domain.entity_slot else domain.entity_types[0]
        slots = [s for s in domain.slots_for(etype) if s in target and s in domain.informable]
        if not slots:
            continue
        hi = min(cfg.max_constraints, len(slots))
        k = int(rng.integers(min(cfg.min_constraints, hi), hi + 1))
        chosen = {slots[i] for i in rng.permutation(len(slots))[:k]}
        constraints: dict[str, str] = {}
        if domain.entity_slot:
            constraints[domain.entity_slot] = target[domain.entity_slot]
        for s in slots:
            if s in chosen:
                constraints[s] = DONTCARE if rng.random() < cfg.p_dontcare else target[s]
        if all(constraints[s] == DONTCARE for s in chosen):
            first = min(chosen, key=slots.index)
            constraints[first] = target[first]
        if not want_nomatch:
            return Goal(constraints, _requests(domain, constraints, rng, cfg))
        made = _unmatch(domain, constraints, rng, cfg)
        if made is None:
            goal = goal or Goal(constraints, _requests(domain, constraints, rng, cfg))
            continue
        bad, plan = made
        final = {**bad}
        for step in plan:
            final.update(step)
        return Goal(bad, _requests(domain, final, rng, cfg), plan)
    if goal is None:
        raise ValueError(f"domain {domain.name}: no venue gives a goal")
    return goal


def _acts(s: str):
    try:
        return parse(s)
    except ActParseError:
        return ()


def task_success(goal: Goal, domain: Domain, system_acts: Sequence[str]) -> bool:
    """Objective success from the system's act strings alone.

    The last venue offered (``inform(name=X, ...)``) must meet the goal's constraints, or, when the original
    constraints have no match, those after some relaxation step once the system has said nothing matches
    (``inform(name=none, ...)``); and every requested slot must have been given for that venue with its
    database value (a slot the venue lacks or has empty counts as given if it was mentioned at all). An inform without
    a name is about the venue in focus.
    """
    focus: str | None = None
    last_offer: str | None = None
    said_none = none_before_offer = False
    told: dict[str, dict[str, str]] = {}
    for s in system_acts:
        for act in _acts(s):
            if act.type != "inform":
                continue
            name = act.value_of("name")
            if name is not None:
                if norm(name) == NONE_VENUE:
                    said_none, focus = True, None
                    continue
                focus = last_offer = norm(name)
                none_before_offer = said_none
            if focus is None:
                continue
            for slot, value in act.pairs():
                if slot != "name":
                    told.setdefault(focus, {})[slot] = norm(value)
    if last_offer is None:
        return False
    venue = venue_named(domain, last_offer)
    if venue is None:
        return False
    sets = goal.constraint_sets()
    if domain.db.count(sets[0]):
        ok = VenueDB.matches(venue, sets[0])
    else:
        ok = none_before_offer and any(VenueDB.matches(venue, c) for c in sets[1:])
    if not ok:
        return False
    given = told.get(last_offer, {})
    for slot in goal.requests:
        if slot == "name":
            continue
        if slot not in given:
            return False
        true = attr(venue, slot)
        if true is not None and given[slot] != true:
            return False
    return True
