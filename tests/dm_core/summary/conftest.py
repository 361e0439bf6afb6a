import pytest

from dm_core.belief import HISBelief


def drive(domain, turns):
    """A HIS belief driven by hand: each turn is (system act, user-act N-best)."""
    b = HISBelief(domain)
    for system_act, nbest in turns:
        b.observe_system_act(system_act)
        b.update(None, nbest)
    return b


@pytest.fixture
def driven():
    return drive
