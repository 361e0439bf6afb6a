""""I want a cheap chinese restaurant in the centre" said again while a venue that meets it is in focus gets that
venue again (what it is, against the goal), not "Is there anything else I can help you with?": the user may not
have heard the offer. Before, a user who kept restating its goal after "anything else?" got it until it gave up."""

import numpy as np

from dm_core import acts
from dm_core.dialogue import Dialogue
from dm_core.policy import ExpertPolicy
from dm_core.summary import get_action_set

GOAL = "I want a cheap chinese restaurant in the centre"


def _offered(camrest):
    dlg = Dialogue(camrest, ExpertPolicy(), rng=np.random.default_rng(0), explore=False)
    dlg.start()
    offer = dlg.step(text=GOAL)
    assert acts.parse(offer.act)[0].value_of("name") == "golden house"
    return dlg, offer


def test_the_goal_restated_after_anything_else_gets_the_venue_again(camrest):
    dlg, offer = _offered(camrest)
    assert dlg.step(acts=[("null()", 1.0)]).action == "reqmore"
    again = dlg.step(text=GOAL)
    assert again.state.last_uact == "inform" and again.state.h_status == "offered"
    assert again.action == "inform"
    assert again.act == "inform(name=golden house,area=centre,food=chinese,pricerange=cheap)"
    assert dlg.step(text="what is the phone number?").act == \
        f"inform(name=golden house,phone={camrest.db.by_name('golden house')['phone']})"


def test_a_constraint_the_venue_meets_added_after_the_offer_is_answered_about_it(camrest):
    dlg, offer = _offered(camrest)
    turn = dlg.step(text="it should be cheap")
    assert turn.action == "inform"
    assert acts.parse(turn.act)[0].value_of("name") == "golden house"
    assert acts.parse(turn.act)[0].value_of("pricerange") == "cheap"


def test_inform_is_allowed_on_an_inform_only_with_a_venue_in_focus(camrest):
    dlg = Dialogue(camrest, ExpertPolicy(), rng=np.random.default_rng(0), explore=False)
    dlg.start()
    asked = dlg.step(text="I want chinese food")
    names = get_action_set("his", camrest).names
    assert asked.state.last_uact == "inform" and asked.state.h_status != "offered"
    assert not asked.mask[names.index("inform")]


def test_the_goal_restated_after_an_answer_gets_the_venue_against_the_goal_not_the_answer_again(camrest):
    dlg, _ = _offered(camrest)
    dlg.step(text="what is the phone number?")
    again = dlg.step(text=GOAL)
    assert again.act == "inform(name=golden house,area=centre,food=chinese,pricerange=cheap)"
