"""Goals are consistent with the database; task success is judged from the system acts alone."""

from __future__ import annotations

import numpy as np
import pytest
from sim_helpers import goal_from_venue, none_act, offer_act

from dm_core.domain import DONTCARE
from dm_core.simulation import Goal, GoalConfig, sample_goal, task_success


@pytest.mark.parametrize("domain_name", ["towninfo", "camrest"])
def test_sampled_goals_are_consistent_with_the_database(domain_name, request, rng):
    domain = request.getfixturevalue(domain_name)
    unmatched = 0
    for _ in range(300):
        g = sample_goal(domain, rng)
        etype = domain.entity_type_of(g.constraints)
        assert etype is not None
        slots = [s for s in g.constraints if s != domain.entity_slot]
        assert 1 <= len(slots) <= 4
        assert set(slots) <= set(domain.slots_for(etype))
        assert any(g.constraints[s] != DONTCARE for s in slots)
        assert all(domain.is_value(s, v) for s, v in g.constraints.items())
        assert 1 <= len(g.requests) <= 3 and "name" not in g.requests
        assert set(g.requests) <= set(domain.requestable)
        final = g.constraint_sets()[-1]
        assert domain.db.count(final) > 0
        if g.matched(domain):
            assert g.alternatives == []
        else:
            unmatched += 1
            assert g.alternatives
            assert all(domain.db.count(c) == 0 for c in g.constraint_sets()[:-1])
        for v in domain.db.query(final):
            assert all(v.get(r) for r in g.requests)
    assert 0.1 < unmatched / 300 < 0.3


def test_p_nomatch_zero_and_one(towninfo, rng):
    always = [sample_goal(towninfo, rng, GoalConfig(p_nomatch=1.0)) for _ in range(50)]
    never = [sample_goal(towninfo, rng, GoalConfig(p_nomatch=0.0)) for _ in range(50)]
    assert sum(not g.matched(towninfo) for g in always) >= 45
    assert all(g.matched(towninfo) for g in never)


def test_goal_round_trips_through_a_dict(towninfo, rng):
    for _ in range(20):
        g = sample_goal(towninfo, rng, GoalConfig(p_nomatch=0.5))
        assert Goal.from_dict(g.to_dict()) == g


def test_sampling_is_deterministic_per_seed(camrest):
    a = [sample_goal(camrest, np.random.default_rng(7)).to_dict() for _ in range(3)]
    b = [sample_goal(camrest, np.random.default_rng(7)).to_dict() for _ in range(3)]
    assert a == b


def _venue_and_goal(domain):
    venue = domain.db.venues[0]
    slots = [s for s in domain.slots_for(domain.entity_type_of(venue)) if s in venue][:2]
    return venue, goal_from_venue(domain, venue, slots, ["phone", "addr"])


@pytest.mark.parametrize("domain_name", ["towninfo", "camrest"])
def test_offer_with_requests_succeeds_and_missing_or_wrong_ones_fail(domain_name, request):
    domain = request.getfixturevalue(domain_name)
    venue, goal = _venue_and_goal(domain)
    assert task_success(goal, domain, ["hello()", offer_act(venue, ["phone", "addr"]), "bye()"])
    assert task_success(goal, domain, ["hello()", offer_act(venue, ["phone"]), offer_act(venue, ["addr"])])
    assert not task_success(goal, domain, ["hello()", offer_act(venue, ["phone"])])
    wrong_phone = offer_act({**venue, "phone": "000"}, ["phone", "addr"])
    assert not task_success(goal, domain, ["hello()", wrong_phone])
    assert not task_success(goal, domain, ["hello()", "request(area)", "bye()"])


def test_an_inform_without_name_is_about_the_venue_in_focus(towninfo):
    venue, goal = _venue_and_goal(towninfo)
    acts = ["hello()", offer_act(venue, []), f"inform(phone={venue['phone']})|inform(addr={venue['addr']})"]
    assert task_success(goal, towninfo, acts)


def test_the_last_offered_venue_is_the_one_judged(towninfo):
    venue, goal = _venue_and_goal(towninfo)
    other = next(v for v in towninfo.db.venues if not towninfo.db.matches(v, goal.constraints))
    good = offer_act(venue, ["phone", "addr"])
    bad = offer_act(other, ["phone", "addr"])
    assert not task_success(goal, towninfo, ["hello()", bad])
    assert not task_success(goal, towninfo, ["hello()", good, bad])
    assert task_success(goal, towninfo, ["hello()", bad, good])


def test_a_relaxed_goal_counts_only_after_the_system_said_nothing_matches(towninfo, rng):
    goal = next(g for g in (sample_goal(towninfo, rng, GoalConfig(p_nomatch=1.0)) for _ in range(50))
                if not g.matched(towninfo))
    final = goal.constraint_sets()[-1]
    offer = offer_act(towninfo.db.query(final)[0], goal.requests)
    assert not task_success(goal, towninfo, ["hello()", offer])
    assert task_success(goal, towninfo, ["hello()", none_act(goal.constraints), offer])
    without_plan = Goal(goal.constraints, goal.requests)
    assert not task_success(without_plan, towninfo, ["hello()", none_act(goal.constraints), offer])


def test_values_with_reserved_characters_are_compared_normalised(camrest):
    venue = next(v for v in camrest.db.venues if "," in v.get("postcode", ""))
    goal = goal_from_venue(camrest, venue, ["food"], ["postcode"])
    act = offer_act(venue, ["postcode"])
    assert "," not in act.split("postcode=")[1]
    assert task_success(goal, camrest, [act])


def test_malformed_system_acts_are_ignored(towninfo):
    venue, goal = _venue_and_goal(towninfo)
    assert task_success(goal, towninfo, ["hello(", offer_act(venue, ["phone", "addr"]), "bye()"])
