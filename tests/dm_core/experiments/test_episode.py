"""When a simulated dialogue ends and what it is judged on: a user who says bye has left, heard or not."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from dm_core.dialogue import Dialogue
from dm_core.experiments.episode import run_episode
from dm_core.policy import ExpertPolicy
from dm_core.simulation import UserSimulator


class ClosingMisheard:
    """A simulated user behind a clean channel, except that its closing bye is heard as ``heard_as``."""

    def __init__(self, domain, heard_as: str, seed: int) -> None:
        self.inner = UserSimulator(domain, error_rate=0.0, rng=seed)
        self.heard_as = heard_as
        self.heard: list[str] = []

    def __getattr__(self, name):
        return getattr(self.inner, name)

    def reset(self, goal=None):
        self.heard = []
        return self.inner.reset(goal)

    def reply(self, system_act: str):
        self.heard.append(system_act)
        r = self.inner.reply(system_act)
        return replace(r, nbest=[(self.heard_as, 0.9)]) if r.finished else r


@pytest.mark.parametrize("heard_as", ["reqalts()", "negate()", "null()"])
def test_a_misheard_closing_bye_still_ends_the_dialogue_and_it_is_judged_on_what_the_user_heard(towninfo, heard_as):
    for seed in range(6):
        user = ClosingMisheard(towninfo, heard_as, seed)
        dlg = Dialogue(towninfo, ExpertPolicy(), rng=np.random.default_rng(seed), explore=False)
        res = run_episode(dlg, user, dlg.policy, learn=False)
        assert user.finished and res.ended_by == "user"
        assert len(user.heard) == res.turns  # the system's reply to the bye reached no one
        assert res.success == user.success()
        assert res.task_return == -res.turns + 20.0 * res.success


def test_the_expert_on_a_clean_channel_succeeds_and_a_misheard_bye_changes_nothing_it_was_judged_on(towninfo):
    """The same goals, with and without the closing bye misheard: the same outcome and length."""
    for seed in range(6):
        clean = UserSimulator(towninfo, error_rate=0.0, rng=seed)
        a = run_episode(Dialogue(towninfo, ExpertPolicy(), rng=np.random.default_rng(seed), explore=False),
                        clean, ExpertPolicy(), learn=False)
        misheard = ClosingMisheard(towninfo, "reqalts()", seed)
        b = run_episode(Dialogue(towninfo, ExpertPolicy(), rng=np.random.default_rng(seed), explore=False),
                        misheard, ExpertPolicy(), learn=False)
        assert (a.success, a.turns, a.task_return) == (b.success, b.turns, b.task_return)
        assert a.ended_by == b.ended_by == "user" and a.success


def test_an_observer_sees_every_answered_turn_and_changes_nothing(towninfo):
    """``observe`` gets (system turn, the user's reply to it, the system's next turn) for each step, in order."""
    for seed in range(4):
        seen = []
        runs = []
        for observe in (None, lambda t, r, n: seen.append((t.act, r.true_act, n.act))):
            user = UserSimulator(towninfo, error_rate=0.15, rng=seed)
            dlg = Dialogue(towninfo, ExpertPolicy(), rng=np.random.default_rng(seed), explore=False)
            runs.append(run_episode(dlg, user, dlg.policy, learn=False, observe=observe))
        plain, traced = runs
        assert plain.row() == traced.row() and plain.actions == traced.actions
        assert len(seen) == traced.turns
        assert seen[0][0] == "hello()"
        assert all(nxt == sys_next for (_, _, nxt), (sys_next, _, _) in zip(seen, seen[1:]))
