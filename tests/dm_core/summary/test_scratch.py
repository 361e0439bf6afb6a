"""``scratch``: no masks beyond feasibility, bye open, and an inapplicable choice wastes the turn (``repeat()``)."""

import numpy as np
import pytest

from dm_core.acts import parse
from dm_core.dialogue import Dialogue
from dm_core.policy import ExpertPolicy
from dm_core.summary import get_action_set


@pytest.mark.parametrize("name", ["his", "pydial"])
def test_scratch_opens_every_action_and_an_inapplicable_one_wastes_the_turn(towninfo, name):
    actions = get_action_set(name, towninfo, scratch=True)
    dlg = Dialogue(towninfo, ExpertPolicy(action_set=actions), rng=np.random.default_rng(0))
    dlg.start()
    state, mask = dlg.observe(acts=[("inform(type=restaurant)", 0.9)])
    assert mask.all() and len(mask) == len(actions)
    offer_alt = "offeralt" if name == "his" else "inform_alternatives"  # nothing was offered yet
    turn = dlg.respond(offer_alt)
    assert turn.act == "repeat()" and turn.action == offer_alt and not turn.ended
    dlg.observe(acts=[("repeat()", 0.9)])
    assert dlg.respond("bye").ended_by == "system"  # bye is open at any turn


def test_without_scratch_the_same_choice_is_refused(towninfo):
    dlg = Dialogue(towninfo, ExpertPolicy(), rng=np.random.default_rng(0))
    dlg.start()
    _, mask = dlg.observe(acts=[("inform(type=restaurant)", 0.9)])
    his = get_action_set("his")
    assert not mask[his.index("offeralt")] and not mask[his.index("bye")]
    with pytest.raises(ValueError, match="not allowed"):
        dlg.respond("offeralt")


def test_scratch_realises_an_applicable_action_as_the_set_does(towninfo):
    scratch, his = get_action_set("his", towninfo, scratch=True), get_action_set("his", towninfo)
    a = Dialogue(towninfo, ExpertPolicy(action_set=scratch), rng=np.random.default_rng(0))
    b = Dialogue(towninfo, ExpertPolicy(action_set=his), rng=np.random.default_rng(0))
    for dlg in (a, b):
        dlg.start()
        dlg.observe(acts=[("inform(type=restaurant)", 0.9)])
    act = a.respond("request").act
    assert act == b.respond("request").act and act.startswith("request(")


def test_scratch_keeps_what_the_mask_calls_not_useful(towninfo):
    """An action that applies but that the mask leaves out as never needed (``useful``: another venue while the
    one in focus suits the user) is the same act under scratch as before that rule, not a wasted turn."""
    dlg = Dialogue(towninfo, ExpertPolicy(action_set=get_action_set("his", towninfo, scratch=True)),
                   rng=np.random.default_rng(0))
    dlg.start()
    dlg.observe(acts=[("inform(type=restaurant,food=chinese)", 0.9)])
    first = parse(dlg.respond("offer").act)[0].value_of("name")
    _, mask = dlg.observe(acts=[("thankyou()", 0.9)])
    assert mask.all()
    his = Dialogue(towninfo, ExpertPolicy(), rng=np.random.default_rng(0))  # the same turns without scratch
    his.start()
    his.observe(acts=[("inform(type=restaurant,food=chinese)", 0.9)])
    his.respond("offer")
    _, his_mask = his.observe(acts=[("thankyou()", 0.9)])
    assert not his_mask[get_action_set("his").index("offeralt")]
    other = parse(dlg.respond("offeralt").act)[0].value_of("name")
    assert other not in (None, "none", first)
