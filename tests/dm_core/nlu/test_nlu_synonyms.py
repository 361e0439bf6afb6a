"""The shipped synonyms files against their ontologies."""

import json
from pathlib import Path

import pytest

from dm_core.domain import load_domain
from dm_core.nlu.normalise import clauses

DATA = Path(__file__).resolve().parents[3] / "dm_core" / "domain" / "data"


def _words(text):
    return " ".join(w for c in clauses(text) for w in c)


@pytest.mark.parametrize("name", ["towninfo", "camrestaurants"])
def test_no_synonym_names_another_value_of_its_slot(name):
    """A phrase listed for one value must not be another value of the slot, alone or with "food" ("english food"
    once read as british, though english is a CamRestaurants food of its own)."""
    domain = load_domain(name)
    synonyms = json.loads((DATA / name / "synonyms.json").read_text())
    clashes = []
    for part in ("values", "comparatives"):
        for slot, by_value in synonyms.get(part, {}).items():
            values = {_words(v): v for v in domain.values(slot)}
            for value, phrases in by_value.items():
                for phrase in phrases:
                    words = _words(phrase)
                    for form in (words, words.removesuffix(" food")):
                        if values.get(form, value) != value:
                            clashes.append((slot, phrase, value, values[form]))
    assert clashes == []
