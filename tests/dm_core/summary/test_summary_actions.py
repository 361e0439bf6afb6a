import numpy as np
import pytest

from dm_core.belief import HISBelief
from dm_core.summary import SUMMARY_ACTIONS, action_index, action_mask, summarise

from test_summary_state import OFFER, SOUTH_CHINESE


def _allowed(belief, domain):
    mask = action_mask(summarise(belief, domain), belief, domain)
    assert mask.dtype == bool and mask.shape == (len(SUMMARY_ACTIONS),) and mask.any()
    return {a for a, ok in zip(SUMMARY_ACTIONS, mask) if ok}


def test_start_allows_greet_only_then_never(towninfo, driven):
    assert _allowed(HISBelief(towninfo), towninfo) == {"greet", "request"}
    assert "greet" not in _allowed(driven(towninfo, SOUTH_CHINESE[:1]), towninfo)


def test_confirm_needs_an_ungrounded_value(towninfo, driven):
    b = driven(towninfo, [("hello()", [("null()", 0.9)])])
    assert not {"confirm", "confreq", "offer"} & _allowed(b, towninfo)
    b = driven(towninfo, SOUTH_CHINESE[:1])
    assert {"confirm", "confreq", "offer", "request"} <= _allowed(b, towninfo)


def test_request_and_confreq_need_an_unfilled_slot(towninfo, driven):
    b = driven(towninfo, SOUTH_CHINESE + [("request(near)", [("inform(near=dontcare)", 0.9)])])
    allowed = _allowed(b, towninfo)
    assert "request" not in allowed and "confreq" not in allowed
    assert "confirm" in allowed


def test_select_needs_two_values_of_one_slot(towninfo, driven):
    b = driven(towninfo, SOUTH_CHINESE[:1])
    assert "select" not in _allowed(b, towninfo)
    b.observe_system_act("request(area)")
    b.update(None, [("inform(area=north)", 0.45), ("inform(area=south)", 0.45)])
    assert "select" in _allowed(b, towninfo)


def test_offer_related_actions_follow_the_offer(towninfo, driven):
    b = driven(towninfo, SOUTH_CHINESE)
    allowed = _allowed(b, towninfo)
    assert "offer" in allowed and not {"offeralt", "inform", "reqmore"} & allowed
    b.observe_system_act(OFFER)
    b.update(None, [("reqalts()", 0.9)])
    allowed = _allowed(b, towninfo)
    assert "offeralt" in allowed and not {"inform", "reqmore"} & allowed
    b.observe_system_act(OFFER)
    b.update(None, [("affirm()", 0.9)])
    b.observe_system_act("reqmore()")
    b.update(None, [("request(phone)", 0.9)])
    assert "inform" in _allowed(b, towninfo)


@pytest.mark.parametrize("reply", ["affirm()", "thankyou()", "ack()", "null()", "request(phone)"])
def test_no_other_venue_is_offered_while_the_one_in_focus_suits_the_user(towninfo, driven, reply):
    """Issue 11's trace: a policy trained with a user who never thanks mid-dialogue answered a thank-you (or an
    ok) after the requests with another venue, and a user who takes each new venue as the one to ask about
    started over, until the turn limit. Another venue comes only once the user asked for one or objected."""
    b = driven(towninfo, SOUTH_CHINESE)
    b.observe_system_act(OFFER)
    b.update(None, [(reply, 0.9)])
    allowed = _allowed(b, towninfo)
    assert not {"offer", "offeralt"} & allowed and "reqmore" in allowed
    for objection in ("reqalts()", "negate()", "inform(pricerange=expensive)"):
        c = driven(towninfo, SOUTH_CHINESE + [(OFFER, [(objection, 0.9)])])
        assert "offeralt" in _allowed(c, towninfo), objection
    c = driven(towninfo, SOUTH_CHINESE + [(OFFER, [(reply, 0.9)]), ("reqmore()", [("reqalts()", 0.9)])])
    assert "offeralt" in _allowed(c, towninfo)


@pytest.mark.parametrize("objection", ["reqalts()", "inform(pricerange=expensive)|reqalts()", "negate()",
                                       "inform(pricerange=expensive)", "deny(food=chinese,food=indian)"])
def test_anything_else_is_not_an_answer_to_an_objection(towninfo, driven, objection):
    """Issue 11's TownInfo/dstc2 traces: a policy trained with a user who keeps its goal answered "something
    else, in the expensive range" with reqmore ("anything else?"), and the act-checker user then asked its
    questions about the venue it had turned down. After the user asked for another venue, objected to the one
    offered, or changed its goal so that the venue no longer suits it, reqmore is not useful; offering is."""
    b = driven(towninfo, SOUTH_CHINESE + [(OFFER, [(objection, 0.9)])])
    allowed = _allowed(b, towninfo)
    assert "reqmore" not in allowed and "offeralt" in allowed
    ok = driven(towninfo, SOUTH_CHINESE + [(OFFER, [("thankyou()", 0.9)])])
    assert "reqmore" in _allowed(ok, towninfo)


def test_no_match_offer_allows_offeralt_but_not_inform(towninfo, driven):
    b = driven(towninfo, [("hello()", [("inform(type=hotel)", 0.9)]), ("request(pricerange)", [("inform(pricerange=free)", 0.9)])])
    b.observe_system_act("inform(name=none,type=hotel,pricerange=free)")
    b.update(None, [("request(phone)", 0.9)])
    allowed = _allowed(b, towninfo)
    assert "offeralt" in allowed and "inform" not in allowed and "reqmore" not in allowed


def test_some_action_is_always_allowed(towninfo, camrest, driven):
    rng = np.random.default_rng(3)
    for domain in (towninfo, camrest):
        b = HISBelief(domain)
        for _ in range(8):
            slot = str(rng.choice(list(domain.informable)))
            value = str(rng.choice(domain.values(slot)))
            b.observe_system_act("request(area)")
            b.update(None, [(f"inform({slot}={value})", float(rng.uniform(0.2, 0.9)))])
            assert _allowed(b, domain)


def test_bye_waits_for_a_taken_offer_a_goodbye_or_no_match(towninfo, driven):
    b = driven(towninfo, SOUTH_CHINESE[:1])
    assert "bye" not in _allowed(b, towninfo)
    b.observe_system_act("request(area)")
    b.update(None, [("thankyou()|bye()", 0.9)])
    assert "bye" in _allowed(b, towninfo)
    b = driven(towninfo, SOUTH_CHINESE[:1])
    b.observe_system_act(OFFER)
    b.update(None, [("null()", 0.9)])
    assert "bye" not in _allowed(b, towninfo)  # offered, but the user has not taken it up
    b = driven(towninfo, SOUTH_CHINESE)
    b.observe_system_act(OFFER)
    b.update(None, [("affirm()", 0.9)])
    assert "bye" not in _allowed(b, towninfo)  # taken up, but a yes is not the end: anything else?
    b.observe_system_act("reqmore()")
    b.update(None, [("thankyou()|bye()", 0.9)])
    assert "bye" in _allowed(b, towninfo)


@pytest.mark.parametrize("thanks", ["thankyou()", "ack()", "affirm()"])
def test_a_thank_you_or_an_ok_after_an_answer_does_not_open_bye(towninfo, driven, thanks):
    """Issue 11's trace: KTD-Q trained with a user who thanks only when done closed on the act-checker user's
    thank-you (or ok) after the first answer, with its other requests still to come (67 of 80 failed test
    dialogues). The user has not said it is done; it is asked (reqmore) instead, and bye opens on its answer."""
    b = driven(towninfo, SOUTH_CHINESE + [(OFFER, [("request(phone)", 0.9)])])
    phone = towninfo.db.by_name("the little wok")["phone"]
    b.observe_system_act(f"inform(name=the little wok,phone={phone})")
    b.update(None, [(thanks, 0.9)])
    assert "bye" not in _allowed(b, towninfo) and "reqmore" in _allowed(b, towninfo)
    for reply in ("negate()", "bye()", "thankyou()|bye()"):
        c = driven(towninfo, SOUTH_CHINESE + [(OFFER, [("request(phone)", 0.9)]),
                                              (f"inform(name=the little wok,phone={phone})", [(thanks, 0.9)]),
                                              ("reqmore()", [(reply, 0.9)])])
        assert "bye" in _allowed(c, towninfo), reply


def test_bye_waits_for_the_requests_to_be_answered(towninfo, driven):
    b = driven(towninfo, SOUTH_CHINESE)
    b.observe_system_act(OFFER)
    b.update(None, [("request(phone)", 0.9)])
    assert "bye" not in _allowed(b, towninfo)
    b.observe_system_act("inform(name=the little wok,addr=somewhere)")
    b.update(None, [("thankyou()", 0.9)])
    assert "bye" not in _allowed(b, towninfo)  # the phone is still owed
    b.observe_system_act(f"inform(name=the little wok,phone={towninfo.db.by_name('the little wok')['phone']})")
    b.update(None, [("thankyou()|bye()", 0.9)])
    assert "bye" in _allowed(b, towninfo)


def test_thanks_before_any_offer_does_not_allow_bye(towninfo, driven):
    b = driven(towninfo, SOUTH_CHINESE[:2] + [("request(area)", [("thankyou()", 0.9)])])
    assert "bye" not in _allowed(b, towninfo)


def test_looser_bye_rules_allow_closing_earlier(towninfo, driven):
    def bye_ok(b, rule):
        return bool(action_mask(summarise(b, towninfo), b, towninfo, rule)[action_index("bye")])

    b = driven(towninfo, SOUTH_CHINESE[:1])
    assert [bye_ok(b, r) for r in ("strict", "offered", "always")] == [False, False, True]
    b.observe_system_act(OFFER)
    b.update(None, [("null()", 0.9)])
    assert [bye_ok(b, r) for r in ("strict", "offered", "always")] == [False, True, True]


def test_an_unknown_bye_rule_is_refused(towninfo):
    b = HISBelief(towninfo)
    with pytest.raises(ValueError, match="bye rule"):
        action_mask(summarise(b, towninfo), b, towninfo, "never")

