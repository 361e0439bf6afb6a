"""Helpers of the simulation tests: offer and no-match acts, goals built from a venue, an oracle system.

A module of its own (not conftest), so that its name is unique whichever test folders a pytest run collects.
"""

from __future__ import annotations

from dm_core.acts import Act, Item, format as format_acts
from dm_core.domain import DONTCARE
from dm_core.simulation import AgendaUser, Goal
from dm_core.simulation.goal import norm


def offer_act(venue: dict, slots) -> str:
    items = [Item("name", norm(venue["name"]))] + [Item(s, norm(venue[s])) for s in slots if norm(venue.get(s, ""))]
    return format_acts([Act("inform", tuple(items))])


def none_act(constraints: dict, ruled_out: dict | None = None) -> str:
    """``inform(name=none, <constraints>, <slot!=value for each ruled-out value>)``."""
    items = [Item("name", "none")] + [Item(s, v) for s, v in constraints.items() if v != DONTCARE]
    items += [Item(s, v, negated=True) for s, v in (ruled_out or {}).items()]
    return format_acts([Act("inform", tuple(items))])


def goal_from_venue(domain, venue: dict, slots, requests) -> Goal:
    constraints = {}
    if domain.entity_slot:
        constraints[domain.entity_slot] = venue[domain.entity_slot]
    constraints.update({s: venue[s] for s in slots})
    return Goal(constraints, list(requests))


def oracle_dialogue(user: AgendaUser, goal: Goal | None = None, max_turns: int = 12) -> tuple[Goal, list[str], list[str]]:
    """A perfect system that reads the goal: says nothing matches until the plan reaches a match, then offers
    a matching venue with every requested slot, then bye."""
    goal = user.reset(goal)
    sets = goal.constraint_sets()
    step = 0
    system, said = [], []
    act = "hello()"
    for _ in range(max_turns):
        system.append(act)
        reply = user.respond(act)
        said.append(reply)
        if user.finished:
            break
        if "thankyou" in reply:
            act = "bye()"
            continue
        venues = user.domain.db.query(sets[min(step, len(sets) - 1)])
        if venues:
            act = offer_act(venues[0], goal.requests)
        else:
            act = none_act(sets[step])
            step += 1
    return goal, system, said
