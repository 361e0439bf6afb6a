"""A bare ``negate()`` right after an answer about the venue in focus (its phone, its address) says nothing about
the goal: DSTC2's callers never say one there (0 of 2,422 answers), so it is a misrecognition (a "thank you"
heard as "no"), and reading it as the user turning the venue down sent the system off to offer another."""

import numpy as np
import pytest

from dm_core import acts
from dm_core.belief import HISBelief
from dm_core.dialogue import Dialogue
from dm_core.policy import ExpertPolicy
from dm_core.summary import summarise

OFFER = "inform(name=cocum,area=west,food=indian,pricerange=expensive)"
ANSWER = "inform(name=cocum,postcode=c.b 3 0 a.h)"
GOAL = {"food": "indian", "pricerange": "expensive", "area": "west"}


def _offered(camrest):
    b = HISBelief(camrest)
    b.update("request(food)", [("inform(area=west,food=indian,pricerange=expensive)", 0.7),
                               ("inform(area=north,food=indian,pricerange=expensive)", 0.3)])
    b.update(OFFER, [("request(postcode)", 1.0)])
    return b


def test_an_answer_is_told_from_an_offer(camrest):
    assert acts.is_answer(acts.parse(ANSWER), camrest.informable)
    assert acts.is_answer(acts.parse("inform(name=cocum,phone=01223 366668)|reqmore()"), camrest.informable)
    for act in (OFFER, "inform(name=cocum,food=indian)", "inform(name=cocum)", "inform(name=none,food=indian)",
                "inform(name=cocum,food=indian,phone=01223 366668)", "request(food)", "reqmore()"):
        assert not acts.is_answer(acts.parse(act), camrest.informable), act


def test_a_bare_negate_after_an_answer_leaves_the_belief_where_it_was(camrest):
    b = _offered(camrest)
    before = b.probability(GOAL)
    b.update(ANSWER, [("negate()", 1.0)])
    assert b.probability(GOAL) == pytest.approx(before, abs=0.02)
    assert b.hypotheses(1)[0].goal == GOAL
    state = summarise(b, camrest)
    assert state.h_status != "rejected" and state.last_uact == "null"


def test_what_else_the_turn_says_after_an_answer_still_counts(camrest):
    b = _offered(camrest)
    b.update(ANSWER, [("negate()|request(phone)", 1.0)])
    state = summarise(b, camrest)
    assert state.last_uact == "request" and state.requests_pending and state.h_status == "accepted"


def test_a_bare_negate_after_an_offer_still_turns_it_down(camrest):
    b = HISBelief(camrest)
    b.update("request(food)", [("inform(area=west,food=indian,pricerange=expensive)", 0.7),
                               ("inform(area=north,food=indian,pricerange=expensive)", 0.3)])
    before = b.probability(GOAL)
    b.update(OFFER, [("negate()", 1.0)])
    assert b.probability(GOAL) < before - 0.2
    assert summarise(b, camrest).h_status == "rejected"


def test_the_expert_does_not_offer_another_venue_after_a_thank_you_heard_as_no(camrest):
    """Nor does it close: the user may have asked for more, misheard; "anything else?" costs one turn, and a
    "no" to that closes."""
    dlg = Dialogue(camrest, ExpertPolicy(), rng=np.random.default_rng(0))
    dlg.start()
    offer = dlg.step(acts=[("inform(area=west,food=indian,pricerange=expensive)", 0.7),
                           ("inform(area=north,food=indian,pricerange=expensive)", 0.3)])
    name = acts.parse(offer.act)[0].value_of("name")
    assert name and camrest.db.by_name(name)["area"] == "west"
    answer = dlg.step(acts=[("request(postcode)", 1.0)])
    assert acts.is_answer(acts.parse(answer.act), camrest.informable)
    turn = dlg.step(acts=[("negate()", 1.0)])
    assert turn.action == "reqmore", turn.act
    assert dlg.step(acts=[("negate()", 1.0)]).action == "bye"
