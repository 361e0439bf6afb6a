import numpy as np
import pytest

from dm_core.dialogue import Dialogue
from dm_core.policy import ExpertPolicy
from dm_core.simulation import UserSimulator


def _noisy_dialogues(domain, n=6, seed=0, policy=None):
    """Yield the dialogue after every system turn of ``n`` simulated dialogues at 30% error, 3-best (the expert's
    unless another policy is given)."""
    user = UserSimulator(domain, error_rate=0.3, nbest=3, rng=seed)
    for k in range(n):
        user.reset()
        dlg = Dialogue(domain, policy if policy is not None else ExpertPolicy(), rng=np.random.default_rng([seed, k]))
        turn = dlg.start()
        yield dlg
        while not turn.ended:
            turn = dlg.step(acts=user.reply(turn.act).nbest)
            yield dlg


@pytest.fixture
def noisy_dialogues():
    """``noisy_dialogues(domain, n=6, seed=0, policy=None)``: the dialogues of beliefs reached in noisy simulation."""
    return _noisy_dialogues
