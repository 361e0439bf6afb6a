import numpy as np
import pytest

from nlg_helpers import assert_clean
from dm_core.acts import Act, Item
from dm_core.domain import DONTCARE
from dm_core.nlg import NLG

# Words an offer must contain for a constraint whose value is not itself spelled out.
SHOWN_AS = {"central": "centre", "moderate": "moderately", "riverside": "river", "tourist info": "tourist information",
            "snacks": "snack", "yes": "with parking", "no": "without parking"}


def _seeds(n=12):
    return [None] + [np.random.default_rng(s) for s in range(n)]


@pytest.mark.parametrize("domain_name", ["towninfo", "camrestaurants"])
def test_every_system_act_renders_clean(domain_name, request, system_acts):
    domain = request.getfixturevalue({"towninfo": "towninfo", "camrestaurants": "camrest"}[domain_name])
    acts = system_acts(domain, np.random.default_rng(7), 400)
    assert {a.split("(")[0] for a in acts} >= {"hello", "request", "confreq", "confirm", "select", "inform",
                                              "reqmore", "bye", "repeat", "null"}
    for rng in _seeds(3):
        nlg = NLG(domain, rng)
        for act in acts:
            assert_clean(nlg.render(act), act)


@pytest.mark.parametrize("domain_name", ["towninfo", "camrestaurants"])
def test_offers_name_the_venue_and_every_constraint(domain_name, request):
    domain = request.getfixturevalue({"towninfo": "towninfo", "camrestaurants": "camrest"}[domain_name])
    nlg = NLG(domain, np.random.default_rng(3))
    for venue in domain.db.venues[::3]:
        cons = [(s, v) for s, v in venue.items() if s in domain.informable]
        act = str(Act("inform", (Item("name", venue["name"]),) + tuple(Item(s, v) for s, v in cons)))
        text = nlg.render(act)
        assert nlg.phrases.name(venue["name"]) in text
        for slot, value in cons:
            assert SHOWN_AS.get(value, value) in text.lower(), (act, text)


def test_offer_example_reads_naturally(towninfo):
    text = NLG(towninfo).render(
        "inform(name=the golden dragon,type=restaurant,area=central,food=chinese,near=main square,pricerange=moderate)")
    assert text.startswith("The Golden Dragon is a moderately priced Chinese restaurant in the centre")
    assert "near the main square" in text


def test_offer_with_dontcare_reads_the_venue_own_value(towninfo):
    venue = towninfo.db.by_name("the express")
    text = NLG(towninfo).render("inform(name=the express,area=dontcare,food=snacks)")
    assert venue["area"] == "central" and "centre" in text and "any" not in text


def test_venue_names_are_capitalised(towninfo, camrest):
    assert NLG(camrest).phrases.name("the cow pizza kitchen and bar") == "The Cow Pizza Kitchen and Bar"
    assert NLG(camrest).phrases.name("hotel du vin and bistro") == "Hotel du Vin and Bistro"
    text = NLG(towninfo).render("inform(name=kings shilling,phone=728-64-32)")
    assert text == "The phone number of Kings Shilling is 728-64-32."


def test_answers_format_each_attribute(towninfo):
    nlg = NLG(towninfo, np.random.default_rng(0))
    for _ in range(10):
        text = nlg.render("inform(name=kings shilling,addr=12 castle hill,phone=728-64-32,postcode=ti5 3ks)")
        assert "12 Castle Hill" in text and "728-64-32" in text and "TI5 3KS" in text
        assert text.count("Kings Shilling") == 1


def test_missing_attribute_is_said_not_printed(towninfo):
    text = NLG(towninfo).render("inform(name=kings shilling,food=none)")
    assert "Kings Shilling" in text and "food" in text
    assert_clean(text, "inform(name=kings shilling,food=none)")


def test_no_match_says_what_and_invites_a_change(towninfo):
    for rng in _seeds():
        text = NLG(towninfo, rng).render("inform(name=none,type=restaurant,food=chinese,area=north)")
        assert "Chinese restaurant" in text and "north" in text
        assert text.endswith("?") and ("food" in text or "area" in text)
    text = NLG(towninfo).render("inform(name=none,food=chinese,area=dontcare)")
    assert "any part of town" in text and "change the food" in text


def test_no_match_says_the_values_it_left_out(towninfo, camrest):
    for rng in _seeds():
        text = NLG(towninfo, rng).render("inform(name=none,type=restaurant,area=east,food=chinese,pricerange!=moderate)")
        assert "Chinese restaurant" in text and "east" in text and "moderately priced" in text
        assert text.endswith("?")
        assert_clean(text, "inform(name=none,type=restaurant,area=east,food=chinese,pricerange!=moderate)")
    text = NLG(camrest).render("inform(name=none,food=indian,area!=centre,area!=north)")
    assert "Indian" in text and "centre" in text and "north" in text


def test_dontcare_reads_as_any(towninfo, camrest):
    for rng in _seeds():
        for domain in (towninfo, camrest):
            text = NLG(domain, rng).render("confirm(area=dontcare)")
            assert "area" in text and ("any" in text.lower() or "mind" in text)
    assert "any part of town" in NLG(towninfo).render("inform(name=none,type=bar,area=dontcare,music=jazz)")


def test_requests_ask_per_slot_and_per_entity(towninfo):
    nlg = NLG(towninfo)
    questions = {s: nlg.render(f"request({s})") for s in towninfo.system_requestable}
    assert all(q.endswith("?") for q in questions.values())
    assert len(set(questions.values())) == len(questions)
    assert questions["food"] == "What kind of food would you like?"
    assert questions["hasparking"] == "Do you need parking?"
    for kind in ("restaurant", "bar", "hotel"):
        assert kind in questions["type"]
    assert "stay" in nlg.render("confreq(type=hotel,area)")
    assert nlg.render("confreq(type=hotel,area)") != nlg.render("confreq(type=bar,area)")


def test_confirm_and_select_mention_the_values(towninfo):
    nlg = NLG(towninfo)
    assert nlg.render("confirm(area=north)") == "You want somewhere in the north of town, is that right?"
    text = nlg.render("select(food=chinese,food=indian)")
    assert "Chinese" in text and "Indian" in text and text.endswith("?")
    text = nlg.render("confreq(food=chinese,area)")
    assert "Chinese" in text and text.endswith("?")


def test_same_seed_same_words_and_seeds_vary(towninfo, system_acts):
    acts = system_acts(towninfo, np.random.default_rng(1), 60)
    a = [NLG(towninfo, np.random.default_rng(5)).render(x) for x in acts]
    b = [NLG(towninfo, np.random.default_rng(5)).render(x) for x in acts]
    c = [NLG(towninfo, np.random.default_rng(6)).render(x) for x in acts]
    assert a == b
    assert a != c
    none1 = NLG(towninfo)
    assert [none1.render(x) for x in acts] == [NLG(towninfo).render(x) for x in acts]


def test_without_rng_the_first_variant_is_used(towninfo):
    custom = {"system": {"bye": ["First.", "Second."]}}
    assert {NLG(towninfo, templates=custom).render("bye()") for _ in range(5)} == {"First."}
    seen = {NLG(towninfo, np.random.default_rng(s), templates=custom).render("bye()") for s in range(20)}
    assert seen == {"First.", "Second."}


def test_generic_fallback_for_an_unknown_pydial_domain(tiny_pydial, system_acts):
    acts = system_acts(tiny_pydial, np.random.default_rng(2), 200)
    for rng in _seeds(3):
        nlg = NLG(tiny_pydial, rng)
        for act in acts:
            assert_clean(nlg.render(act), act)
    nlg = NLG(tiny_pydial)
    text = nlg.render("inform(name=the roxy,genre=horror,district=old town,haswheelchair=1)")
    assert text.startswith("The Roxy is a cinema") and "horror" in text and "old town" in text
    assert "wheelchair" in text and "1" not in text
    assert "genre" in nlg.render("request(genre)") and nlg.render("request(haswheelchair)").startswith("Do you need")
    assert "French" in nlg.render("confirm(genre=french)")


def test_domain_folder_templates_override(tiny_pydial, tmp_path):
    (tmp_path / "nlg.json").write_text('{"system": {"hello": ["Welcome to the cinema guide."]}}')
    assert NLG(tiny_pydial).render("hello()") == "Welcome to the cinema guide."


def test_multi_act_turns_render_each_act(towninfo):
    text = NLG(towninfo).render("inform(name=the express,food=snacks)|reqmore()")
    assert text.startswith("The Express") and text.endswith("?")


def test_dontcare_is_never_a_word(towninfo, camrest):
    for domain in (towninfo, camrest):
        nlg = NLG(domain, np.random.default_rng(0))
        for slot in domain.informable:
            for act in (f"confirm({slot}={DONTCARE})", f"inform(name=none,{slot}={DONTCARE})",
                        f"confreq({slot}={DONTCARE},{domain.system_requestable[-1]})"):
                assert_clean(nlg.render(act), act)


def test_no_other_match_after_an_offer_names_the_one_offered(towninfo):
    """Asked for something else after the only match, the system says there is no other, not that none exists."""
    act = "inform(name=none,type=restaurant,area=south,food=chinese,pricerange=cheap)"
    for rng in _seeds():
        text = NLG(towninfo, rng).render(act, offered=["the little wok"])
        assert "little wok" in text.lower() and ("other" in text or "only" in text)
        assert "couldn't find" not in text and "don't know of" not in text and "isn't" not in text
        assert_clean(text, act)
    assert "little wok" not in NLG(towninfo).render(act, offered=["the gardenia"]).lower()


def test_the_only_match_offered_again_is_said_to_be_the_only_one(towninfo):
    """After "something else?" the mapping names the only matching venue again (not name=none); the words
    must not read as a fresh recommendation."""
    act = "inform(type=restaurant,name=the little wok,area=south,food=chinese,pricerange=cheap)"
    for rng in _seeds(6):
        text = NLG(towninfo, rng).render(act, offered=["the little wok"])
        assert "little wok" in text.lower() and "only" in text.lower(), text
        assert_clean(text, act)
    assert "only" not in NLG(towninfo).render(act).lower()
    assert "only" not in NLG(towninfo).render(act, offered=["the gardenia"]).lower()


OFFER_WORDS = ("how about", "i can recommend", "would suit you")


@pytest.mark.parametrize("context", ["offered", "named"])
def test_an_inform_about_a_venue_already_in_the_dialogue_answers_rather_than_offers(camrest, context):
    """"What food does it serve?" after an offer, or "is Pizza Hut City Centre cheap?", gets what the venue is,
    not "How about Pizza Hut City Centre?"; a venue new to the dialogue is still offered."""
    act = "inform(name=pizza hut city centre,pricerange=cheap)"
    offered_words = set()
    for rng in _seeds():
        text = NLG(camrest, rng).render(act, **{context: ["pizza hut city centre"]})
        assert "Pizza Hut City Centre" in text and "cheap" in text, text
        assert not any(w in text.lower() for w in OFFER_WORDS), text
        assert_clean(text, act)
        offered_words.update(w for w in OFFER_WORDS if w in NLG(camrest, rng).render(act, **{context: ["prezzo"]}).lower())
    assert offered_words


def test_answering_about_a_venue_draws_from_the_rng_as_an_offer_does(camrest):
    """The dialogue's rng also drives exploration: wording an answer rather than an offer must not move the
    stream, or every seeded study would change with a template."""
    act = "inform(name=pizza hut city centre,food=italian,pricerange=cheap)"
    for seed in range(20):
        fresh, known = np.random.default_rng(seed), np.random.default_rng(seed)
        NLG(camrest, fresh).render(act)
        NLG(camrest, known).render(act, offered=["pizza hut city centre"])
        assert fresh.integers(1 << 30) == known.integers(1 << 30)
