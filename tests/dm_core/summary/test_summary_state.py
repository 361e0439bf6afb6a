import pytest

from dm_core.belief import HISBelief
from dm_core.summary import H_STATUSES, P_STATUSES, UACT_TYPES, SummaryState, summarise, uact_type

SOUTH_CHINESE = [
    ("hello()", [("inform(type=restaurant)", 0.9)]),
    ("request(food)", [("inform(food=chinese)", 0.9)]),
    ("confreq(food=chinese,area)", [("inform(area=south)", 0.9)]),
    ("request(pricerange)", [("inform(pricerange=cheap)", 0.9)]),
]
OFFER = "inform(name=the little wok,type=restaurant,area=south,food=chinese,pricerange=cheap)"


@pytest.mark.parametrize("text, expected", [
    ("", "none"), ("inform(food=chinese)", "inform"), ("hello()|inform(area=north)", "inform"),
    ("thankyou()|bye()", "bye"), ("inform(area=north)|request(phone)", "request"), ("ack()", "affirm"),
    ("negate(food=indian)", "negate"), ("reqalts()", "reqalts"), ("null()", "null"), ("garbage((", "null"),
])
def test_last_uact_vocabulary(text, expected):
    assert uact_type(text) == expected
    assert expected in UACT_TYPES


def test_initial_belief(towninfo):
    s = summarise(HISBelief(towninfo), towninfo)
    assert (s.p_status, s.h_status, s.last_uact, s.turn, s.requests_pending) == ("initial", "initial", "none", 0, False)
    assert s.top == pytest.approx(1.0) and s.second == pytest.approx(0.0)


def test_fields_along_a_dialogue(towninfo, driven):
    b = driven(towninfo, SOUTH_CHINESE[:1])
    s = summarise(b, towninfo)
    assert (s.p_status, s.h_status, s.last_uact, s.turn) == ("group", "supported", "inform", 1)
    assert s.top > 0.5 > s.second >= 0

    b = driven(towninfo, SOUTH_CHINESE)
    s = summarise(b, towninfo)
    assert towninfo.db.count(b.hypotheses(1)[0].goal) == 1
    assert (s.p_status, s.h_status) == ("unique", "supported")

    b.observe_system_act(OFFER)
    b.update(None, [("request(phone)", 0.9)])
    s = summarise(b, towninfo)
    assert (s.h_status, s.requests_pending, s.last_uact) == ("accepted", True, "request")

    b.observe_system_act("inform(name=the little wok,phone=891-42-35)")
    b.update(None, [("thankyou()", 0.9)])
    s = summarise(b, towninfo)
    assert (s.h_status, s.requests_pending, s.last_uact) == ("completed", False, "thankyou")


def test_offered_then_rejected(towninfo, driven):
    b = driven(towninfo, SOUTH_CHINESE)
    b.observe_system_act(OFFER)
    b.update(None, [("reqalts()", 0.9)])
    assert summarise(b, towninfo).h_status == "rejected"

    b = driven(towninfo, SOUTH_CHINESE)
    b.observe_system_act(OFFER)
    b.update(None, [("deny(food=chinese)", 0.9)])
    assert summarise(b, towninfo).h_status == "rejected"

    b = driven(towninfo, SOUTH_CHINESE)
    b.observe_system_act(OFFER)
    b.update(None, [("affirm()", 0.9)])
    assert summarise(b, towninfo).h_status == "accepted"


def test_notfound_when_nothing_matches(towninfo, driven):
    turns = [("hello()", [("inform(type=hotel)", 0.9)]), ("request(stars)", [("inform(stars=5)", 0.9)]),
             ("request(pricerange)", [("inform(pricerange=free)", 0.9)])]
    b = driven(towninfo, turns)
    goal = b.hypotheses(1)[0].goal
    assert towninfo.db.count(goal) == 0
    s = summarise(b, towninfo)
    assert (s.p_status, s.h_status) == ("none", "notfound")


def test_camrestaurants_has_no_entity_slot(camrest, driven):
    b = driven(camrest, [("hello()", [("inform(food=chinese)", 0.9)])])
    s = summarise(b, camrest)
    assert s.p_status == "group" and s.h_status == "supported"


def test_state_values_are_in_the_vocabularies(towninfo, driven):
    b = driven(towninfo, SOUTH_CHINESE)
    s = summarise(b, towninfo)
    assert s.p_status in P_STATUSES and s.h_status in H_STATUSES and s.last_uact in UACT_TYPES
    assert SummaryState.from_dict(s.to_dict()) == s


def test_offers_count_the_distinct_venues_offered(towninfo, driven):
    b = driven(towninfo, SOUTH_CHINESE[:2])
    assert summarise(b, towninfo).offers == 0
    names = [v["name"] for v in towninfo.db.query({"type": "restaurant", "food": "chinese"})][:2]
    for name in names + names[:1]:
        b.observe_system_act(f"inform(name={name},type=restaurant,food=chinese)")
        b.update(None, [("reqalts()", 0.9)])
    assert summarise(b, towninfo).offers == 2
    s = summarise(b, towninfo)
    assert SummaryState.from_dict(s.to_dict()) == s


def test_a_deny_right_after_an_offer_rejects_it_even_when_the_belief_keeps_the_denied_value(towninfo, driven):
    """Issue 11: with DSTC2-like confidences a misheard value can be held at 1.0, and a later "not expensive,
    free" then leaves it on top. The offer that stated it was still "offered", so the expert asked for more and
    gave the details of a venue the user had just turned down; a user that takes what it is told failed (a traced
    `act-checker` dialogue, `dstc2` errors). A deny right after an offer is a rejection of it, as a negate is."""
    offer = ("inform(type=restaurant,name=the maple bombay grill,area=north,food=indian,near=main square,"
             "pricerange=expensive)")
    b = driven(towninfo, [
        ("hello()", [("inform(type=restaurant)", 0.73), ("inform(type=bar)", 0.08)]),
        ("request(food)", [("inform(food=dontcare)", 0.95), ("inform(food=indian)", 0.02)]),
        ("request(near)", [("inform(near=main square,pricerange=expensive)", 1.0)]),
        ("request(area)", [("inform(area=dontcare)", 0.92)]),
        (offer, [("deny(pricerange=expensive,pricerange=free)", 0.91), ("deny(area=south,pricerange=free)", 0.09)]),
    ])
    assert b.hypotheses(1)[0].goal["pricerange"] == "expensive"
    s = summarise(b, towninfo)
    assert (s.last_uact, s.h_status) == ("deny", "rejected")
