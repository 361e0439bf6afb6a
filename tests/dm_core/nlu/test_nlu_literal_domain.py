"""A domain with no synonyms file: values and slot names are matched literally."""

import json

import pytest

from dm_core.domain import load_domain
from dm_core.nlu import Parser


@pytest.fixture(scope="module")
def shops(tmp_path_factory):
    folder = tmp_path_factory.mktemp("shops")
    onto = {
        "name": "Shops", "informable": {"goods": ["books", "garden tools", "toys"], "district": ["old town", "harbour"],
                                        "floors": ["1", "2", "3"]},
        "requestable": ["name", "phone", "goods", "district", "floors"],
    }
    venues = [{"name": "page turner", "goods": "books", "district": "old town", "floors": "2", "phone": "1"}]
    (folder / "ontology.json").write_text(json.dumps(onto))
    (folder / "venues.json").write_text(json.dumps(venues))
    domain = load_domain(str(folder))
    assert domain.synonyms == {}
    return Parser(domain)


def test_literal_values_and_multiword_values(shops):
    assert shops.parse("garden tools in the old town")[0][0] == "inform(district=old town,goods=garden tools)"
    assert shops.parse("2 floors")[0][0] == "inform(floors=2)"


def test_literal_slot_names_for_requests_and_dontcare(shops):
    assert shops.parse("what is the phone")[0][0] == "request(phone)"
    assert shops.parse("which district")[0][0] == "request(district)"
    assert shops.parse("any district")[0][0] == "inform(district=dontcare)"
    assert shops.parse("not toys")[0][0] == "deny(goods=toys)"


def test_misspelt_literal_value(shops):
    acts, score = shops.parse("harbor")[0]
    assert acts == "inform(district=harbour)" and score < 1.0
