import pytest

from dm_core.acts import Act, ActParseError, canonical, format, make_value_safe, parse

CANONICAL = [
    "hello()",
    "inform(type=restaurant,food=chinese)",
    "request(phone)|request(addr)",
    "confirm(area=north)",
    "affirm()",
    "negate(food=indian)",
    "deny(food=indian)",
    "reqalts()",
    "repeat()",
    "thankyou()",
    "bye()",
    "null()",
    "inform(near=main square)",
    "inform(area=dontcare)",
    "confreq(food=chinese,area)",
    "inform(name=the express,pricerange=cheap)",
    "select(area=north,area=south)",
]


@pytest.mark.parametrize("s", CANONICAL)
def test_round_trip(s):
    assert format(parse(s)) == s


def test_items_are_put_in_canonical_order():
    assert canonical("inform(food=chinese, type=restaurant)") == "inform(type=restaurant,food=chinese)"
    assert canonical("confreq(area,food=chinese)") == "confreq(food=chinese,area)"
    assert str(Act.make("inform", pricerange="cheap", name="x")) == "inform(name=x,pricerange=cheap)"


def test_accessors():
    (a,) = parse("confreq(food=chinese,area)")
    assert a.pairs() == (("food", "chinese"),)
    assert a.bare_slots() == ("area",)
    assert a.value_of("food") == "chinese" and a.value_of("area") is None


@pytest.mark.parametrize(
    "bad, pos, words",
    [
        ("inform(food=chinese", 19, "missing ')'"),
        ("inform food=chinese)", 19, "unbalanced"),
        ("shout(food=chinese)", 0, "unknown act type"),
        ("inform(food=)", 12, "no value"),
        ("inform(,food=x)", 7, "empty item"),
        ("inform(Food=x)", 7, "not a lower-case identifier"),
        ("", 0, "empty act string"),
        ("hello()|", 8, "empty act"),
    ],
)
def test_malformed_strings_say_where_and_why(bad, pos, words):
    with pytest.raises(ActParseError) as e:
        parse(bad)
    assert e.value.position == pos
    assert words in str(e.value)


def test_a_malformed_string_fails_every_time_it_is_parsed():
    for _ in range(2):
        with pytest.raises(ActParseError) as e:
            parse("inform(food=")
        assert e.value.position == 12
    with pytest.raises(TypeError):
        parse(None)


def test_canonical_reorders_and_rejects_what_parse_rejects():
    assert canonical("inform(area=north, food=thai,type=restaurant)") == "inform(type=restaurant,area=north,food=thai)"
    with pytest.raises(ActParseError):
        canonical("inform(food=)")
    with pytest.raises(TypeError):
        canonical(3)


def test_make_value_safe_blanks_reserved_characters_and_lowers():
    assert make_value_safe("  Pizza (Hut)|Fen, Ditton=1 ") == "pizza  hut  fen  ditton 1"
    assert make_value_safe("()") == ""
