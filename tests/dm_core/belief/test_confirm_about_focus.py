"""A user's nameless ``confirm(s=v)`` ("does it have parking?") right after the system has told about a venue is a
question about that venue, not a new constraint: DSTC2's labelled goals never take the value from such a turn
(0 of 81 confirms after an inform about a venue; 59 of them repeat a value the goal had already)."""

import numpy as np

from dm_core import acts
from dm_core.belief import HISBelief
from dm_core.dialogue import Dialogue
from dm_core.policy import ExpertPolicy

OFFER = "inform(type=hotel,name=castle view hostel,area=south,hasparking=no,near=museum,pricerange=cheap,stars=1)"


def _offered(towninfo):
    b = HISBelief(towninfo)
    b.update("request(area)", [("inform(type=hotel,area=south,pricerange=cheap)", 1.0)])
    return b


def test_a_confirm_after_an_offer_asks_about_the_venue_and_leaves_the_goal(towninfo):
    b = _offered(towninfo)
    before = b.hypotheses(1)[0].goal
    b.update(OFFER, [("confirm(hasparking=yes)", 1.0)])
    h1 = b.hypotheses(1)[0]
    assert "hasparking" not in h1.goal and h1.goal == before
    assert h1.last_user_act == "confirm(name=castle view hostel,hasparking=yes)"
    assert b.requested.get("hasparking", 0.0) > 0.9


def test_a_confirm_before_any_venue_still_states_the_goal(towninfo):
    b = HISBelief(towninfo)
    b.update("request(pricerange)", [("inform(type=hotel)", 1.0)])
    b.update("request(area)", [("confirm(pricerange=cheap)", 1.0)])
    assert b.hypotheses(1)[0].goal.get("pricerange") == "cheap"


def test_the_expert_answers_whether_the_offered_venue_has_parking(towninfo):
    dlg = Dialogue(towninfo, ExpertPolicy(), rng=np.random.default_rng(0), explore=False)
    dlg.start()
    dlg.step(acts=[("inform(type=hotel,pricerange=cheap)", 1.0)])
    offer = dlg.step(acts=[("inform(area=south)", 1.0)])
    assert offer.act == OFFER
    turn = dlg.step(text="does it have parking?")
    assert turn.act == "inform(name=castle view hostel,hasparking=no)"
    assert "parking" in turn.text and not turn.text.startswith(("How about", "I can recommend")), turn.text
    address = dlg.step(text="what is the address?")
    assert acts.parse(address.act)[0].value_of("name") == "castle view hostel"
    assert acts.parse(address.act)[0].value_of("addr") == towninfo.db.by_name("castle view hostel")["addr"]
