import numpy as np
import pytest

from nlg_helpers import assert_clean
from dm_core.acts import USER_ACT_TYPES
from dm_core.nlg import UserNLG


@pytest.mark.parametrize("fixture", ["towninfo", "camrest"])
def test_every_user_act_type_renders_clean(fixture, request, user_acts):
    domain = request.getfixturevalue(fixture)
    acts = user_acts(domain, np.random.default_rng(4), 400)
    acts += [f"{t}()" for t in USER_ACT_TYPES if t not in ("inform", "request", "confirm", "deny")]
    assert {a.split("(")[0] for a in acts} >= set(USER_ACT_TYPES)
    for seed in (None, 1, 2):
        nlg = UserNLG(domain, None if seed is None else np.random.default_rng(seed))
        for act in acts:
            assert_clean(nlg.render(act), act)


def test_informs_mention_their_values(towninfo):
    for seed in range(8):
        u = UserNLG(towninfo, np.random.default_rng(seed))
        text = u.render("inform(type=restaurant,pricerange=cheap)")
        assert "cheap restaurant" in text
        assert "north" in u.render("inform(area=north)")
        assert "Chinese" in u.render("inform(food=chinese)")
        assert "4 stars" in u.render("inform(stars=4)")
        text = u.render("inform(area=dontcare)")
        assert "area" in text and ("mind" in text or "any" in text.lower() or "care" in text)


def test_questions_and_answers(towninfo):
    u = UserNLG(towninfo)
    assert u.render("request(phone)").endswith("?") and "phone" in u.render("request(phone)")
    both = u.render("request(addr)|request(phone)")
    assert "address" in both and "phone" in both and both.count("?") == 1
    assert u.render("confirm(area=north)") == "Is it in the north?"
    assert "Chinese" in u.render("confirm(food=chinese)") and u.render("confirm(food=chinese)").endswith("?")
    assert u.render("affirm()").startswith("Yes")
    assert u.render("negate()").startswith("No")


def test_negate_with_a_correction_and_deny(towninfo):
    for seed in range(6):
        u = UserNLG(towninfo, np.random.default_rng(seed))
        text = u.render("negate(food=indian)")
        assert text.startswith("No,") and "Indian" in text and "not" not in text
        text = u.render("deny(food=indian)")
        assert "Indian" in text and ("not" in text.lower() or "don't" in text)
        assert "south" in u.render("reqalts(area=south)")


def test_multi_act_turns_keep_every_act(towninfo):
    u = UserNLG(towninfo)
    text = u.render("inform(food=chinese)|request(phone)")
    assert "Chinese" in text and "phone" in text
    text = u.render("thankyou()|bye()")
    assert text != u.render("bye()") and text.endswith(u.render("bye()"))


def test_user_words_are_deterministic_per_seed(towninfo, user_acts):
    acts = user_acts(towninfo, np.random.default_rng(9), 80)
    a = [UserNLG(towninfo, np.random.default_rng(3)).render(x) for x in acts]
    b = [UserNLG(towninfo, np.random.default_rng(3)).render(x) for x in acts]
    c = [UserNLG(towninfo, np.random.default_rng(4)).render(x) for x in acts]
    assert a == b and a != c
