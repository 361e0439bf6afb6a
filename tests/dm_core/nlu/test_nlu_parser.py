"""Behaviour of the parser, one act type or tricky case at a time (TownInfo unless named)."""

import pytest

from dm_core.acts import canonical, parse as parse_acts
from dm_core.nlu import ACT_ORDER, Parser


@pytest.fixture(scope="module")
def p(towninfo):
    return Parser(towninfo)


@pytest.fixture(scope="module")
def cam(camrest):
    return Parser(camrest)


def top(parser, text, context=None):
    return parser.parse(text, context=context)[0][0]


@pytest.mark.parametrize("text, acts", [
    ("I want a cheap chinese restaurant in the north",
     "inform(type=restaurant,area=north,food=chinese,pricerange=cheap)"),
    ("somewhere central", "inform(area=central)"),
    ("by the river", "inform(area=riverside)"),
    ("something pricey", "inform(pricerange=expensive)"),
    ("a pub", "inform(type=bar)"),
    ("a place to stay", "inform(type=hotel)"),
    ("a four star hotel", "inform(type=hotel,stars=4)"),
    ("4 stars", "inform(stars=4)"),
    ("a 4-star place", "inform(stars=4)"),
    ("with parking", "inform(hasparking=yes)"),
    ("no parking", "inform(hasparking=no)"),
    ("near the station", "inform(near=railway station)"),
    ("a wine bar playing jazz", "inform(type=bar,drinks=wine,music=jazz)"),
    ("soft drinks", "inform(drinks=soft drinks)"),
])
def test_informs_with_synonyms_and_paraphrases(p, text, acts):
    assert top(p, text) == canonical(acts)


def test_case_punctuation_and_fillers_do_not_matter(p):
    base = top(p, "a chinese restaurant in the north")
    assert top(p, "Uh, a CHINESE restaurant... um in the the North!") == base


@pytest.mark.parametrize("text, acts", [
    ("any area", "inform(area=dontcare)"),
    ("I don't mind the price", "inform(pricerange=dontcare)"),
    ("price doesn't matter", "inform(pricerange=dontcare)"),
    ("any kind of food", "inform(food=dontcare)"),
    ("a cheap bar anywhere", "inform(type=bar,area=dontcare,pricerange=cheap)"),
])
def test_dontcare_with_a_slot_word(p, text, acts):
    assert top(p, text) == canonical(acts)


def test_any_before_a_value_is_a_determiner(p):
    assert top(p, "do you have any chinese restaurants") == "inform(type=restaurant,food=chinese)"


def test_bare_dontcare_needs_the_context(p):
    assert top(p, "I don't care") == "null()"
    assert top(p, "doesn't matter", context="request(area)") == "inform(area=dontcare)"
    assert top(p, "any", context="confreq(food=chinese,pricerange)") == "inform(pricerange=dontcare)"
    assert top(p, "either", context="select(area=north,area=south)") == "inform(area=dontcare)"


def test_context_keeps_affirm_and_bare_values(p):
    assert top(p, "yes", context="confirm(area=north)") == "affirm()"
    assert top(p, "north", context="request(area)") == "inform(area=north)"
    assert top(p, "four", context="request(stars)") == "inform(stars=4)"
    assert top(p, "four") == "null()"
    assert top(p, "yes please", context="request(hasparking)") == "inform(hasparking=yes)"


def test_unparseable_context_is_ignored(p):
    assert top(p, "north", context="not an act") == "inform(area=north)"


@pytest.mark.parametrize("text, slots", [
    ("what's the number", ["phone"]),
    ("where is it", ["addr"]),
    ("how much is it", ["price"]),
    ("what's the postcode", ["postcode"]),
    ("what kind of food do they serve", ["food"]),
    ("what part of town is it in", ["area"]),
    ("what's it called", ["name"]),
    ("address and phone number please", ["addr", "phone"]),
])
def test_requests(p, text, slots):
    assert top(p, text) == "|".join(f"request({s})" for s in slots)


def test_slot_word_without_a_question_is_not_a_request(p):
    assert top(p, "my cat is called fluffy") == "null()"
    assert top(p, "what have you got near the cinema") == "inform(near=cinema)"


@pytest.mark.parametrize("text, acts", [
    ("is it in the centre?", "confirm(area=central)"),
    ("does it serve beer?", "confirm(drinks=beer)"),
    ("is it a chinese restaurant", "confirm(type=restaurant,food=chinese)"),
    ("is kings shilling near the castle", "confirm(name=kings shilling,near=castle)"),
])
def test_confirm_questions(p, text, acts):
    assert top(p, text) == canonical(acts)


def test_is_there_asks_for_a_venue_not_a_confirmation(p):
    assert top(p, "is there a bar in the east") == "inform(type=bar,area=east)"


def test_affirm_negate_and_corrections(p):
    assert top(p, "yeah") == "affirm()"
    assert top(p, "yes, in the north") == "inform(area=north)|affirm()"
    assert top(p, "nope") == "negate()"
    assert top(p, "no, Indian") == "negate(food=indian)"
    assert top(p, "no, a hotel near the castle") == "negate(type=hotel,near=castle)"


def test_deny(p):
    assert top(p, "not Indian") == "deny(food=indian)"
    assert top(p, "I don't want indian food") == "deny(food=indian)"
    assert top(p, "not a hotel, a bar") == "inform(type=bar)|deny(type=hotel)"


def test_reqalts_with_and_without_a_value(p):
    assert top(p, "anything else?") == "reqalts()"
    assert top(p, "another one") == "reqalts()"
    assert top(p, "anything cheaper?") == "inform(pricerange=cheap)|reqalts()"
    assert top(p, "how about italian") == "inform(food=italian)|reqalts()"
    assert top(p, "what about the number") == "request(phone)"
    assert top(p, "anything in the south") == "inform(area=south)"


@pytest.mark.parametrize("text, acts", [
    ("hello", "hello()"), ("hi there", "hello()"), ("bye", "bye()"), ("thank you", "thankyou()"),
    ("sorry, what?", "repeat()"), ("say that again", "repeat()"), ("tell me more", "reqmore()"),
    ("okay", "ack()"), ("asdfgh", "null()"), ("what's the weather like", "null()"), ("", "null()"),
])
def test_discourse_acts_and_null(p, text, acts):
    assert top(p, text) == acts


def test_several_acts_come_in_the_documented_order(p):
    out = top(p, "hi, thanks, no not chinese, is it cheap, what's the address, anything else, bye")
    types = [a.type for a in parse_acts(out)]
    assert types == sorted(types, key=ACT_ORDER.index)
    assert set(types) == {"hello", "negate", "deny", "confirm", "request", "reqalts", "thankyou", "bye"}


def test_longest_match_wins(p, cam):
    assert top(cam, "north american food in the north") == "inform(area=north,food=north american)"
    assert top(cam, "south indian") == "inform(food=south indian)"
    assert top(cam, "modern european") == "inform(food=modern european)"
    assert top(p, "free parking") == "inform(hasparking=yes)"
    assert top(p, "somewhere free") == "inform(pricerange=free)"
    assert top(p, "near the shopping centre") == "inform(near=shopping area)"


def test_cheap_inside_cheaper(p):
    assert top(p, "cheap") == "inform(pricerange=cheap)"
    assert top(p, "cheaper") == "inform(pricerange=cheap)|reqalts()"


def test_venue_names_are_not_read_as_values(p):
    assert top(p, "what's the phone number of the old pasta bar") == "request(phone)"


def test_misspellings_match_with_lower_confidence(p):
    clear = p.parse("a cheap restaurant")
    typo = p.parse("a cheep restuarant")
    assert clear == [("inform(type=restaurant,pricerange=cheap)", 1.0)]
    assert typo[0][0] == clear[0][0] and typo[0][1] < 1.0


def test_typed_text_gives_one_best_unless_ambiguous(p):
    assert len(p.parse("a cheap chinese restaurant")) == 1
    amb = p.parse("chinese or indian")
    assert {a for a, _ in amb} == {"inform(food=chinese)", "inform(food=indian)"}
    assert sum(s for _, s in amb) <= 1.0 + 1e-9


def test_output_is_canonical(p, cam):
    for parser, text in [(p, "yes, a bar near the castle with jazz, and the phone"), (cam, "cheap thai in the east")]:
        for acts, score in parser.parse(text):
            assert canonical(acts) == acts and 0 < score <= 1


def test_camrestaurants_values_come_from_its_ontology(cam):
    assert top(cam, "cheap vietnamese food in the centre") == "inform(area=centre,food=vietnamese,pricerange=cheap)"
    assert top(cam, "is it in the centre") == "confirm(area=centre)"
    assert top(cam, "a restaurant") == "null()"


# readings met by people trying the page (issues 11 and 12)

@pytest.mark.parametrize("text", ["alert(1)", "<script>alert(1)</script>", "room101 please", "x=1", "hotel 1"])
def test_digits_that_are_not_a_rating_give_no_stars(p, text):
    assert all("stars" not in acts for acts, _ in p.parse(text))


@pytest.mark.parametrize("text, stars", [("a 1 star hotel", "1"), ("one star", "1"), ("4-star", "4"),
                                         ("five stars please", "5")])
def test_a_number_standing_as_a_rating_gives_stars(p, text, stars):
    assert f"stars={stars}" in p.parse(text)[0][0]


def test_a_bare_number_answers_a_question_about_stars(p):
    assert p.parse("3", context="request(stars)")[0][0] == "inform(stars=3)"


def test_is_venue_value_asks_about_that_venue(cam):
    assert cam.parse("is saigon city vietnamese?")[0][0] == "confirm(name=saigon city,food=vietnamese)"


@pytest.mark.parametrize("base", ["cheap chinese ", "cheep chinees ", "i want it cheap, and chinese. "])
def test_a_long_repeat_is_as_certain_as_saying_it_once(cam, base):
    once = cam.parse(base)
    long = cam.parse((base * 60)[:499])
    assert long[0][0] == once[0][0] == "inform(food=chinese,pricerange=cheap)"
    assert long[0][1] == pytest.approx(once[0][1])


@pytest.mark.parametrize("text, acts", [
    ("price range", "request(pricerange)"),
    ("and the area", "request(area)"),
    ("type of food", "request(food)"),
    ("okay and the price range", "request(pricerange)"),
    ("address phone number and area", "request(addr)|request(area)|request(phone)"),
])
def test_a_bare_slot_name_asks_for_it(cam, text, acts):
    """Real callers ask for a venue's attributes by naming them, without a question word (DSTC2's transcriptions)."""
    assert top(cam, text, context="inform(name=prezzo,food=italian)") == acts


def test_a_slot_name_beside_a_value_a_dontcare_or_other_words_asks_nothing(cam, p):
    assert top(cam, "cheap price range") == "inform(pricerange=cheap)"
    assert top(cam, "the area doesn't matter") == "inform(area=dontcare)"
    assert top(p, "my cat is called fluffy") == "null()"


@pytest.mark.parametrize("text, acts", [
    ("a moderate priced restaurant", "inform(pricerange=moderate)"),
    ("medium", "inform(pricerange=moderate)"),
    ("english food", "inform(food=english)"),
    ("british food", "inform(food=british)"),
    ("belgium food", "inform(food=belgian)"),
    ("american", "inform(food=north american)"),
    ("food from south africa", "inform(food=south african)"),
])
def test_camrestaurants_paraphrases_of_real_callers(cam, text, acts):
    assert top(cam, text) == acts


def test_a_dontcare_beside_another_value_answers_the_slot_asked(cam):
    assert top(cam, "don't care, expensive", context="request(area)") == "inform(area=dontcare,pricerange=expensive)"
    assert top(cam, "doesn't matter as long as it is moderately priced", context="request(food)") == \
        "inform(food=dontcare,pricerange=moderate)"
    assert top(cam, "i don't care about the price", context="request(area)") == "inform(pricerange=dontcare)"
    assert top(cam, "any part", context="request(area)") == "inform(area=dontcare)"


def test_a_one_word_venue_name_is_a_name_unless_a_common_word_could_be_it(cam):
    """"is prezzo cheap" asks about Prezzo; it was read as the user wanting a cheap venue. "ask" (a CamRestaurants
    venue too) stays a word."""
    assert top(cam, "is prezzo cheap") == "confirm(name=prezzo,pricerange=cheap)"
    assert top(cam, "is nandos in the centre") == "confirm(name=nandos,area=centre)"
    assert top(cam, "does ask serve italian food") == "inform(food=italian)"
