"""``HISBelief.slot_masses`` (vectorised, cached per belief state) against the per-hypothesis sum it replaces."""

import pytest

from dm_core.belief import HISBelief, grounding
from dm_core.policy import ExpertPolicy, RandomPolicy
from dm_core.summary import get_action_set
from dm_core.summary.goal import SPOKEN, hypothesis_slot_beliefs, slot_beliefs


def as_items(masses):
    """The masses with each slot's value order, so that equality also checks insertion order."""
    return {s: list(m.items()) for s, m in masses.items()}


@pytest.mark.parametrize("name", ["towninfo", "camrest"])
@pytest.mark.parametrize("policy", ["expert", "pydial"])
def test_slot_masses_equal_the_sum_over_hypotheses_bit_for_bit(name, policy, request, noisy_dialogues):
    domain = request.getfixturevalue(name)
    pol = ExpertPolicy() if policy == "expert" else RandomPolicy(get_action_set("pydial", domain))
    slots = tuple(domain.informable)
    seen = 0
    for dlg in noisy_dialogues(domain, n=4, policy=pol):
        b = dlg.belief
        want = hypothesis_slot_beliefs(b, slots)
        assert as_items(b.slot_masses()) == as_items(want)  # floats compared with ==: the same additions in order
        assert as_items(slot_beliefs(b, slots)) == as_items(want)
        seen += any(len(m) > 1 for m in want.values())
    assert seen > 5  # the dialogues reached beliefs with several values on a slot


def test_slot_masses_follow_every_change_of_the_belief(towninfo):
    b = HISBelief(towninfo)
    assert b.slot_masses() == {s: {} for s in towninfo.informable}
    b.observe_system_act("request(food)")
    b.update(None, [("inform(food=chinese)", 0.6), ("inform(food=thai)", 0.3)])
    after_update = b.slot_masses()
    assert set(after_update["food"]) == {"chinese", "thai"}
    assert as_items(after_update) == as_items(hypothesis_slot_beliefs(b, towninfo.informable))
    b.observe_system_act("confirm(food=thai)")  # a split before the user's turn
    assert as_items(b.slot_masses()) == as_items(hypothesis_slot_beliefs(b, towninfo.informable))
    b.update(None, [("affirm()", 0.9)])
    assert as_items(b.slot_masses()) == as_items(hypothesis_slot_beliefs(b, towninfo.informable))
    assert b.slot_masses()["food"]["thai"] > after_update["food"]["thai"]


def test_slot_masses_are_a_fresh_copy_each_call(towninfo):
    b = HISBelief(towninfo)
    b.update("request(food)", [("inform(food=chinese)", 0.8)])
    first = b.slot_masses()
    first["food"]["chinese"] = -1.0
    first["area"] = {"x": 1.0}
    assert b.slot_masses()["food"]["chinese"] > 0 and b.slot_masses()["area"] == {}


def test_slot_beliefs_keeps_only_the_slots_asked_for(towninfo):
    b = HISBelief(towninfo)
    b.update("request(food)", [("inform(food=chinese)", 0.8)])
    got = slot_beliefs(b, ("food", "phone"))
    assert list(got) == ["food", "phone"] and got["phone"] == {} and set(got["food"]) == {"chinese"}


def test_the_spoken_states_are_the_summarys():
    assert {grounding.STATES[i] for i in grounding.SPOKEN_STATES} == set(SPOKEN)
