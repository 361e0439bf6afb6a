"""A user's confirm question about a venue ("is meghna indian?") is answered about that venue."""

import numpy as np

from dm_core.belief import HISBelief
from dm_core.dialogue import Dialogue
from dm_core.policy import ExpertPolicy
from dm_core.summary.mapping import master_act


def test_inform_answers_the_venue_the_user_asked_about(camrest):
    b = HISBelief(camrest)
    b.update("request(food)", [("inform(food=european)", 1.0)])
    b.update("inform(name=galleria,food=european)", [("confirm(name=meghna,food=indian)", 1.0)])
    assert master_act("inform", b, camrest) == "inform(name=meghna,food=indian)"
    assert b.hypotheses(1)[0].goal["food"] == "european"


def test_the_expert_answers_a_question_about_a_venue_that_does_not_meet_the_goal(camrest):
    """Issue 11 item 4: "is meghna indian?" from a user who wants European food is answered ("Meghna is Indian"),
    not met with the offer of another venue as if the user had turned one down; the goal stays European."""
    dlg = Dialogue(camrest, ExpertPolicy(), rng=np.random.default_rng(0))
    dlg.start()
    offer = dlg.step(acts=[("inform(food=european)", 1.0)])
    assert "name=meghna" not in offer.act
    turn = dlg.step(acts=[("confirm(name=meghna,food=indian)", 1.0)])
    assert turn.act == "inform(name=meghna,food=indian)"
    assert turn.state.h_status == "accepted"
    assert dlg.belief.hypotheses(1)[0].goal["food"] == "european"
