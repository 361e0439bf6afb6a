"""HIS believes a confident, consistent observation: every value of every slot of both shipped domains."""

import pytest

from dm_core.belief import HISBelief
from dm_core.domain import load_domain


def _cases():
    for name in ("towninfo", "camrestaurants"):
        domain = load_domain(name)
        for slot in domain.informable:
            for value in domain.values(slot):
                yield name, slot, value


CASES = list(_cases())


def _after_one_inform(domain_name, slot, value, confidence):
    b = HISBelief(load_domain(domain_name))
    b.observe_system_act(f"request({slot})")
    b.update(None, [(f"inform({slot}={value})", confidence)])
    return b


def test_the_cases_cover_both_domains():
    assert len(CASES) == 147


@pytest.mark.parametrize("domain_name,slot,value", CASES)
def test_a_perfect_inform_is_believed(domain_name, slot, value):
    b = _after_one_inform(domain_name, slot, value, 1.0)
    assert b.probability({slot: value}) >= 0.8


@pytest.mark.parametrize("confidence", [0.6, 0.8])
@pytest.mark.parametrize("domain_name,slot,value", CASES)
def test_a_confident_inform_is_the_top_hypothesis(domain_name, slot, value, confidence):
    b = _after_one_inform(domain_name, slot, value, confidence)
    assert b.hypotheses(1)[0].goal.get(slot) == value



@pytest.mark.parametrize("domain_name,offer", [("towninfo", "inform(name=the little wok,type=restaurant,food=chinese)"),
                                                ("camrestaurants", "inform(name=golden house,food=chinese)")])
def test_a_change_of_mind_after_an_offer_moves_the_belief(domain_name, offer):
    b = HISBelief(load_domain(domain_name))
    b.update("request(food)", [("inform(food=chinese)", 1.0)])
    b.update(offer, [("inform(food=italian)", 1.0)])
    assert b.probability({"food": "italian"}) >= 0.8
    assert b.hypotheses(1)[0].goal["food"] == "italian"
