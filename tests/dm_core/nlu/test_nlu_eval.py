"""Accuracy targets on the labelled sets (tests/dm_core/data/nlu/*.jsonl)."""

from pathlib import Path

import pytest

from dm_core.nlu import Parser
from dm_core.nlu.evaluate import evaluate, items, load_labelled

DATA = Path(__file__).resolve().parents[1] / "data" / "nlu"


def test_items_are_a_multiset_of_triples():
    assert items("inform(food=chinese)|request(phone)|affirm()") == items("affirm()|request(phone)|inform(food=chinese)")
    assert sum(items("request(addr)|request(phone)").values()) == 2


def test_labelled_sets_are_big_enough_and_canonical(towninfo, camrest):
    for name, n, domain in [("towninfo", 200, towninfo), ("camrestaurants", 40, camrest)]:
        records = load_labelled(DATA / f"{name}.jsonl")
        assert len(records) >= n
        for r in records:
            for (_, slot, value) in items(r["acts"]):
                known = domain.db.by_name(value) is not None if slot == "name" else domain.is_value(slot, value)
                assert value is None or known, r


@pytest.mark.parametrize("name, fixture", [("towninfo", "towninfo"), ("towninfo_heldout", "towninfo")])
def test_towninfo_targets(name, fixture, request):
    rep = evaluate(Parser(request.getfixturevalue(fixture)), load_labelled(DATA / f"{name}.jsonl"))
    assert rep.f1 >= 0.95, rep.errors
    assert rep.exact_match >= 0.9, rep.errors


@pytest.mark.parametrize("name", ["camrestaurants", "camrestaurants_heldout"])
def test_camrestaurants_figures(name, camrest):
    rep = evaluate(Parser(camrest), load_labelled(DATA / f"{name}.jsonl"))
    assert rep.f1 >= 0.9 and rep.exact_match >= 0.85, rep.errors


def test_a_wrong_parser_fails_the_targets(towninfo):
    class Blind(Parser):
        def parse(self, text, context=None):
            return [("null()", 1.0)]
    rep = evaluate(Blind(towninfo), load_labelled(DATA / "towninfo.jsonl"))
    assert rep.f1 < 0.95 and rep.exact_match < 0.9
