"""A short seeded KTD-Q training run on every action set, masked and from scratch: it completes, learns over the
set's actions and is reproducible."""

import numpy as np
import pytest

from dm_core.agent import build_agent
from dm_core.experiments.conditions import get_condition
from dm_core.experiments.runner import train

USER = {"error_rate": 0.15, "nbest": 3}


def _run(domain, cond, dialogues=4):
    agent = build_agent(cond, domain)
    results = train(agent, domain, cond, USER, dialogues, [3], max_turns=15)
    return agent.policy, [(r.row(), tuple(r.actions)) for r in results]


@pytest.mark.parametrize("action_set, scratch", [("his", False), ("his", True), ("pydial", False), ("pydial", True)])
def test_a_short_ktdq_run_completes_and_is_reproducible(camrest, action_set, scratch):
    cond = get_condition("baseline", action_set=action_set, scratch=scratch)
    policy, rows = _run(camrest, cond)
    again, rows_again = _run(camrest, cond)
    assert rows == rows_again and np.array_equal(policy.learner.theta, again.learner.theta)
    actions = policy.action_set
    assert (actions.name, actions.scratch) == (action_set, scratch)
    assert policy.learner.n_actions == len(actions) and policy.version > 0
    assert all(a in actions.names for _, acts in rows for a in acts)
    assert sum(r["updates"] for r, _ in rows) == policy.version


def test_the_runs_count_the_turns_scratch_wastes_and_masked_runs_waste_none(camrest):
    wasted = {}
    for scratch in (False, True):
        cond = get_condition("baseline", action_set="his", scratch=scratch)
        _, rows = _run(camrest, cond, dialogues=12)
        wasted[scratch] = sum(r["wasted"] for r, _ in rows)
        assert all(0 <= r["wasted"] <= r["turns"] for r, _ in rows)
    assert wasted[False] == 0 and wasted[True] > 0  # untrained, from scratch, some choices do not apply
