"""A user's confirm question about a venue ("is meghna indian?") is answered about that venue."""

from dm_core.belief import HISBelief
from dm_core.summary.mapping import master_act


def test_inform_answers_the_venue_the_user_asked_about(camrest):
    b = HISBelief(camrest)
    b.update("request(food)", [("inform(food=european)", 1.0)])
    b.update("inform(name=galleria,food=european)", [("confirm(name=meghna,food=indian)", 1.0)])
    assert master_act("inform", b, camrest) == "inform(name=meghna,food=indian)"
    assert b.hypotheses(1)[0].goal["food"] == "european"
