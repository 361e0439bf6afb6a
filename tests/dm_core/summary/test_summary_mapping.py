import math

import pytest

from dm_core import acts
from dm_core.belief import HISBelief
from dm_core.summary import SUMMARY_ACTIONS, master_act

from test_summary_state import OFFER, SOUTH_CHINESE


def _entropy(domain, slot, constraints):
    counts = domain.db.value_counts(slot, domain.db.mask(constraints))
    n = sum(counts.values())
    return -sum(c / n * math.log(c / n) for c in counts.values())


def _act(text):
    (a,) = acts.parse(text)
    return a


def test_fixed_acts(towninfo):
    b = HISBelief(towninfo)
    assert master_act("greet", b, towninfo) == "hello()"
    assert master_act("bye", b, towninfo) == "bye()"
    assert master_act("reqmore", b, towninfo) == "reqmore()"
    with pytest.raises(ValueError):
        master_act("dance", b, towninfo)


def test_request_asks_the_entity_type_first_then_the_best_split(towninfo, camrest, driven):
    assert master_act("request", HISBelief(towninfo), towninfo) == "request(type)"
    b = driven(towninfo, SOUTH_CHINESE[:1])
    slot = _act(master_act("request", b, towninfo)).bare_slots()[0]
    options = towninfo.slots_for("restaurant")
    assert slot in options
    assert _entropy(towninfo, slot, {"type": "restaurant"}) == max(
        _entropy(towninfo, s, {"type": "restaurant"}) for s in options)
    slot = _act(master_act("request", HISBelief(camrest), camrest)).bare_slots()[0]
    assert _entropy(camrest, slot, {}) == max(_entropy(camrest, s, {}) for s in camrest.informable)


def test_confreq_confirms_new_values_and_asks_an_unfilled_slot(towninfo, driven):
    b = driven(towninfo, SOUTH_CHINESE[:1] + [("request(food)", [("inform(food=chinese)", 0.9)])])
    a = _act(master_act("confreq", b, towninfo))
    assert a.type == "confreq"
    assert dict(a.pairs()) == {"type": "restaurant", "food": "chinese"}
    (slot,) = a.bare_slots()
    assert slot in towninfo.slots_for("restaurant") and slot != "food"


def test_confirm_picks_the_least_certain_value(towninfo, driven):
    b = driven(towninfo, SOUTH_CHINESE[:2] + [("request(area)", [("inform(area=south)", 0.5)])])
    a = _act(master_act("confirm", b, towninfo))
    assert a.type == "confirm" and len(a.pairs()) == 1
    slot, value = a.pairs()[0]

    def marginal(s, v):
        return sum(p for g, _, p in b.partitions() if g.get(s) == v)

    goal = b.hypotheses(1)[0].goal
    assert goal[slot] == value
    assert all(marginal(slot, value) <= marginal(s, v) for s, v in goal.items() if s in ("food", "area"))


def test_select_offers_the_two_values(towninfo, driven):
    b = driven(towninfo, SOUTH_CHINESE[:1] + [("request(area)", [("inform(area=north)", 0.45), ("inform(area=south)", 0.45)])])
    assert master_act("select", b, towninfo) == "select(area=north,area=south)"


def test_offer_names_the_first_matching_venue_with_the_constraints(towninfo, driven):
    b = driven(towninfo, SOUTH_CHINESE)
    a = _act(master_act("offer", b, towninfo))
    said = dict(a.pairs())
    name = said.pop("name")
    constraints = {"type": "restaurant", "area": "south", "food": "chinese", "pricerange": "cheap"}
    assert {s: said[s] for s in constraints} == constraints
    assert name == towninfo.db.query(constraints)[0]["name"]
    assert said == {**constraints, "near": towninfo.db.by_name(name)["near"]}  # and what the venue is
    assert master_act("offer", b, towninfo) == str(a)


def test_an_offer_states_the_venues_value_of_a_slot_the_user_does_not_mind(towninfo, driven):
    """Issue 11: an offer stated nothing of a slot the belief held as ``dontcare``, so a user whose wish there
    was misheard as "don't care" could not tell that the venue broke it."""
    b = driven(towninfo, SOUTH_CHINESE[:2] + [("request(area)", [("inform(area=dontcare)", 0.9)])])
    assert b.hypotheses(1)[0].goal.get("area") == "dontcare"
    said = dict(_act(master_act("offer", b, towninfo)).pairs())
    venue = towninfo.db.by_name(said["name"])
    assert said["area"] == venue["area"] != "dontcare"
    assert said["food"] == "chinese" and venue["food"] == "chinese"


def test_offeralt_moves_on_to_a_venue_not_offered_yet(towninfo, driven):
    b = driven(towninfo, SOUTH_CHINESE[:2])
    matching = [v["name"] for v in towninfo.db.query({"type": "restaurant", "food": "chinese"})]
    offered = []
    for action in ["offer"] + ["offeralt"] * (len(matching) - 1):
        act = master_act(action, b, towninfo)
        name = _act(act).value_of("name")
        assert name in matching and name not in offered
        offered.append(name)
        b.observe_system_act(act)
        b.update(None, [("reqalts()", 0.9)])
    # every match offered: the last one again ("the only one left"), not "none", which says nothing matches
    assert _act(master_act("offeralt", b, towninfo)).value_of("name") == offered[-1]


def test_offer_without_a_match_says_none(towninfo, driven):
    b = driven(towninfo, [("hello()", [("inform(type=hotel)", 0.9)]), ("request(stars)", [("inform(stars=5)", 0.9)]),
                          ("request(pricerange)", [("inform(pricerange=free)", 0.9)])])
    assert towninfo.db.count({"type": "hotel", "stars": "5", "pricerange": "free"}) == 0
    assert master_act("offer", b, towninfo) == "inform(type=hotel,name=none,pricerange=free,stars=5)"


def test_a_no_match_states_the_values_the_user_ruled_out(towninfo, driven):
    """Issue 11: a no-match that said only the constraints hid what its search left out. A misheard "not
    moderate" then made "no Chinese restaurant in the east" a claim the user, who wanted a moderate one there,
    could only believe and give up on. It states each value ruled out (never ``dontcare``), so the user can
    object."""
    b = driven(towninfo, [("hello()", [("inform(type=restaurant,area=east,food=chinese)", 0.9)]),
                          ("request(pricerange)", [("deny(pricerange=moderate)", 0.9)])])
    constraints = {"type": "restaurant", "area": "east", "food": "chinese"}
    assert towninfo.db.count(constraints) and all(v["pricerange"] == "moderate" for v in towninfo.db.query(constraints))
    a = _act(master_act("offer", b, towninfo))
    assert a.value_of("name") == "none"
    assert dict(a.pairs()) == {"name": "none", **constraints}
    assert a.negated_pairs() == (("pricerange", "moderate"),)
    assert acts.canonical(str(a)) == str(a)
    b = driven(towninfo, [("hello()", [("inform(type=hotel)", 0.9)]), ("request(stars)", [("inform(stars=5)", 0.9)]),
                          ("request(pricerange)", [("inform(pricerange=free)", 0.9)])])
    assert not _act(master_act("offer", b, towninfo)).negated_pairs()


def test_inform_gives_the_requested_attributes_of_the_venue_in_focus(towninfo, camrest, driven):
    b = driven(towninfo, SOUTH_CHINESE)
    b.observe_system_act(OFFER)
    b.update(None, [("request(phone)|request(addr)", 0.9)])
    venue = towninfo.db.by_name("the little wok")
    a = _act(master_act("inform", b, towninfo))
    assert dict(a.pairs()) == {"name": "the little wok", "phone": venue["phone"], "addr": venue["addr"]}

    b = driven(camrest, [("hello()", [("inform(food=chinese,area=centre,pricerange=cheap)", 0.9)])])
    name = camrest.db.query({"food": "chinese", "area": "centre", "pricerange": "cheap"})[0]["name"]
    b.observe_system_act(f"inform(name={name},food=chinese)")
    b.update(None, [("request(postcode)", 0.9)])
    a = _act(master_act("inform", b, camrest))
    assert a.value_of("name") == name and a.value_of("postcode")
    assert acts.canonical(str(a)) == str(a)


def test_every_action_maps_to_a_canonical_system_act(towninfo, camrest, driven):
    for domain, turns in ((towninfo, SOUTH_CHINESE), (camrest, [("hello()", [("inform(food=indian)", 0.8)])])):
        b = driven(domain, turns)
        for action in SUMMARY_ACTIONS:
            text = master_act(action, b, domain)
            assert acts.canonical(text) == text
            assert all(a.type in acts.SYSTEM_ACT_TYPES for a in acts.parse(text))


def _only_match(domain, driven):
    """A belief where the user's goal matches exactly one venue, which the system has just offered."""
    b = driven(domain, SOUTH_CHINESE)
    (venue,) = domain.db.query({"type": "restaurant", "area": "south", "food": "chinese", "pricerange": "cheap"})
    b.observe_system_act(master_act("offer", b, domain))
    return b, venue["name"]


def test_asking_for_something_else_after_the_only_match_offers_it_as_the_only_one(towninfo, driven):
    """Issue 11: ``inform(name=none, <the constraints>)`` says that nothing matches, which is false when the
    venue just offered does; a user who reads the act (not the words) gave up. The act names the venue
    again, and the words say it is the only one (tests/dm_core/test_dialogue.py)."""
    b, only = _only_match(towninfo, driven)
    b.update(None, [("reqalts()", 0.9)])
    for action in ("offer", "offeralt"):
        a = _act(master_act(action, b, towninfo))
        assert a.value_of("name") == only
        assert dict(a.pairs())["food"] == "chinese"


def test_asking_for_something_else_after_a_rejected_only_match_says_none(towninfo, driven):
    b, only = _only_match(towninfo, driven)
    b.update(None, [("inform(pricerange=expensive)|reqalts()", 0.9)])
    assert towninfo.db.count({"type": "restaurant", "area": "south", "food": "chinese", "pricerange": "expensive"}) == 0
    assert _act(master_act("offeralt", b, towninfo)).value_of("name") == "none"


def test_a_request_is_not_asked_twice_in_a_row_when_the_answer_is_in_the_belief(towninfo, driven):
    b = driven(towninfo, SOUTH_CHINESE[:1])
    slot = _act(master_act("request", b, towninfo)).bare_slots()[0]
    value, other = towninfo.values(slot)[:2]
    b.observe_system_act(f"request({slot})")
    # the recogniser mostly heard nothing (an explicit null), with a little mass on two values
    b.update(None, [(f"inform({slot}={value})", 0.05), (f"inform({slot}={other})", 0.02), ("null()", 0.9)])
    assert slot not in b.hypotheses(1)[0].goal
    again = _act(master_act("request", b, towninfo))
    assert again.type == "confirm" and again.pairs() == ((slot, value),)


def test_an_offer_says_what_the_venue_is_beyond_the_users_constraints(towninfo, camrest, driven):
    """Issue 11: an offer that states only what the user said lets a user who checks the offer's words take
    a venue that breaks a constraint it was never asked about; it now states the venue's other attributes."""
    b = driven(towninfo, SOUTH_CHINESE[:2])
    a = _act(master_act("offer", b, towninfo))
    venue = towninfo.db.by_name(a.value_of("name"))
    said = dict(a.pairs())
    assert said["food"] == "chinese" and said["type"] == "restaurant"
    assert all(said[s] == venue[s] for s in ("area", "pricerange", "near"))
    assert "drinks" not in said and "stars" not in said
    b = driven(camrest, [("hello()", [("inform(food=indian)", 0.9)])])
    a = _act(master_act("offer", b, camrest))
    venue = camrest.db.by_name(a.value_of("name"))
    assert dict(a.pairs())["area"] == venue["area"] and dict(a.pairs())["pricerange"] == venue["pricerange"]


def test_inform_about_a_venue_that_no_longer_meets_the_goal_offers_one_that_does(towninfo, driven):
    """Issue 11: after the user moved its goal away from the venue in focus ("an expensive one, and the phone?"),
    ``inform`` gave the phone of the venue just ruled out, and a user that takes what it is told was left with it.
    Answering is for a venue that meets h1; otherwise inform offers one that does (or says none does)."""
    b = driven(towninfo, SOUTH_CHINESE + [(OFFER, [("inform(pricerange=expensive)|request(phone)", 0.9)])])
    h1 = b.hypotheses(1)[0]
    assert h1.goal.get("pricerange") == "expensive" and "phone" in b.requested
    assert towninfo.db.count({"type": "restaurant", "food": "chinese", "area": "south", "pricerange": "expensive"}) == 0
    said = dict(_act(master_act("inform", b, towninfo)).pairs())
    assert said["name"] == "none"
    assert (said["food"], said["area"], said["pricerange"]) == ("chinese", "south", "expensive")


def test_inform_answers_about_the_venue_in_focus_while_it_meets_the_goal(towninfo, driven):
    b = driven(towninfo, SOUTH_CHINESE + [(OFFER, [("request(phone)", 0.9)])])
    venue = towninfo.db.by_name("the little wok")
    assert master_act("inform", b, towninfo) == f"inform(name=the little wok,phone={venue['phone']})"
