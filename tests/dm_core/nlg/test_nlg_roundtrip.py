"""UserNLG -> Parser round trip on TownInfo: the parser reads back the act the words were made from.

``reqalts(slot=v)`` is left out of the sample: the parser reads "what about X?" as
``inform(slot=v)|reqalts()``, a different act string for the same meaning.
"""

from collections import Counter

import numpy as np

from dm_core import acts
from dm_core.nlg import UserNLG
from dm_core.nlu import Parser


def _multiset(act: str) -> Counter:
    return Counter(str(a) for a in acts.parse(act))


def test_parser_reads_back_user_words(towninfo, user_acts):
    sample = user_acts(towninfo, np.random.default_rng(2024), 400, valued_reqalts=False)
    parser = Parser(towninfo)
    nlg = UserNLG(towninfo, np.random.default_rng(0))
    misses = []
    for act in sample:
        text = nlg.render(act)
        got = parser.parse(text)[0][0]
        if _multiset(got) != _multiset(act):
            misses.append((act, text, got))
    assert len(sample) - len(misses) >= 0.95 * len(sample), misses[:10]
    assert {a.split("(")[0] for a in sample} >= {"inform", "request", "confirm", "negate", "deny", "affirm",
                                                 "reqalts", "hello", "bye", "thankyou", "repeat"}
