"""Readings met by people trying the page (issues 11 and 12): ratings, venue questions, long repeats."""

import pytest

from dm_core.nlu import Parser


@pytest.fixture(scope="module")
def p(towninfo):
    return Parser(towninfo)


@pytest.fixture(scope="module")
def cam(camrest):
    return Parser(camrest)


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
