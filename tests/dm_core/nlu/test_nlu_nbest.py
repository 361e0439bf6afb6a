import pytest

from dm_core.nlu import Parser


@pytest.fixture(scope="module")
def p(towninfo):
    return Parser(towninfo)


def test_same_acts_from_several_transcripts_add_up(p):
    out = dict(p.parse_nbest([("i want chinese food", 0.5), ("i want a chinese food", 0.3), ("i want cheap food", 0.2)]))
    assert out["inform(food=chinese)"] == pytest.approx(0.8)
    assert out["inform(pricerange=cheap)"] == pytest.approx(0.2)


def test_best_first_and_scores_sum_to_at_most_one(p):
    out = p.parse_nbest([("cheap", 0.2), ("chinese or indian", 0.5), ("cheep", 0.3)])
    scores = [s for _, s in out]
    assert scores == sorted(scores, reverse=True)
    assert 0 < sum(scores) <= 1.0 + 1e-9
    assert out[0][0] == "inform(pricerange=cheap)"


def test_confidences_summing_above_one_are_renormalised(p):
    out = p.parse_nbest([("north", 0.9), ("the north", 0.9)])
    assert out == [("inform(area=north)", pytest.approx(1.0))]


def test_context_is_applied_to_every_hypothesis(p):
    out = p.parse_nbest([("doesn't matter", 0.6), ("it doesn't matter", 0.4)], context="request(food)")
    assert out == [("inform(food=dontcare)", pytest.approx(1.0))]


def test_empty_or_zero_confidence_list_is_null(p):
    assert p.parse_nbest([]) == [("null()", 1.0)]
    assert p.parse_nbest([("north", 0.0)]) == [("null()", 1.0)]
