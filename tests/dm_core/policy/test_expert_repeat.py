""""Could you repeat that?" about a venue gets it again, not "Is there anything else I can help you with?"."""

import numpy as np

from dm_core import acts
from dm_core.dialogue import Dialogue
from dm_core.policy import ExpertPolicy


def _offered(camrest):
    dlg = Dialogue(camrest, ExpertPolicy(), rng=np.random.default_rng(0), explore=False)
    dlg.start()
    offer = dlg.step(text="I want a cheap chinese restaurant in the centre")
    assert acts.parse(offer.act)[0].value_of("name") == "golden house"
    return dlg, offer


def test_a_repeat_after_an_offer_tells_the_venue_again(camrest):
    dlg, offer = _offered(camrest)
    again = dlg.step(text="could you repeat that please")
    assert again.state.last_uact == "repeat"
    assert again.act == "inform(name=golden house,area=centre,food=chinese,pricerange=cheap)"
    assert "Golden House" in again.text and "cheap Chinese" in again.text


def test_a_repeat_after_an_answer_gives_the_answer_again(camrest):
    dlg, _ = _offered(camrest)
    phone = dlg.step(text="what is the phone number?")
    assert phone.act == f"inform(name=golden house,phone={camrest.db.by_name('golden house')['phone']})"
    again = dlg.step(text="sorry, could you repeat that?")
    assert again.act == phone.act
    assert dlg.step(text="thank you").action == "reqmore"
