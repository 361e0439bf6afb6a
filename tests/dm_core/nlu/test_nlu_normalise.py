from dm_core.nlu.normalise import clauses, tokens


def test_case_punctuation_and_contractions():
    assert clauses("What's the PHONE number?!") == [["what", "is", "the", "phone", "number"]]
    assert tokens("I don't mind, it doesn't matter") == ("i", "do", "not", "mind", "it", "does", "not", "matter")
    assert tokens("can't won't isn't") == ("can", "not", "will", "not", "is", "not")


def test_punctuation_splits_clauses():
    assert clauses("no, indian. thanks") == [["no"], ["indian"], ["thanks"]]


def test_fillers_stutters_and_colloquial_spellings_are_removed():
    assert tokens("uh i want um a restaurant in the the north") == ("i", "want", "a", "restaurant", "in", "the", "north")
    assert tokens("wot's the number pls") == ("what", "is", "the", "number", "please")
    assert tokens("a 4-star hotel") == ("a", "4", "star", "hotel")


def test_uh_huh_survives_filler_removal():
    assert tokens("uh huh") == ("uhhuh",)


def test_empty_and_symbol_only_text():
    assert clauses("") == [] and clauses("...?!") == []
