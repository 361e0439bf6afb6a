import json

import numpy as np
import pytest

from dm_core.policy import (
    Decision, ExpertPolicy, Policy, RandomPolicy, load_policy, policy_from_dict, save_policy,
)
from dm_core.summary import SUMMARY_ACTIONS, SummaryState

STATE = SummaryState(0.9, 0.05, "inform", "group", "supported", False, 2)


def test_load_by_name_and_unknowns(towninfo):
    assert isinstance(load_policy("expert", towninfo), ExpertPolicy)
    assert isinstance(load_policy("random", towninfo), RandomPolicy)
    with pytest.raises(ValueError):
        load_policy("no-such-policy", towninfo)
    with pytest.raises(ValueError):
        policy_from_dict({"kind": "alien"}, towninfo)


def test_save_and_load_round_trip(tmp_path, towninfo):
    p = ExpertPolicy(confident=0.8, tentative=0.4)
    path = tmp_path / "sub" / "expert.json"
    save_policy(p, path)
    assert json.loads(path.read_text())["kind"] == "expert"
    q = load_policy(str(path), towninfo)
    assert isinstance(q, ExpertPolicy) and q.to_dict() == p.to_dict()
    assert list(path.parent.iterdir()) == [path]


def test_random_policy_respects_the_mask(rng):
    p = RandomPolicy()
    mask = np.zeros(len(SUMMARY_ACTIONS), dtype=bool)
    mask[[1, 5, 9]] = True
    seen = {p.choose(STATE, mask, rng).index for _ in range(200)}
    assert seen == {1, 5, 9}


def test_bad_masks_are_refused(rng):
    for p in (RandomPolicy(), ExpertPolicy()):
        with pytest.raises(ValueError):
            p.choose(STATE, np.zeros(len(SUMMARY_ACTIONS), dtype=bool), rng)
        with pytest.raises(ValueError):
            p.choose(STATE, np.ones(3, dtype=bool), rng)


def test_decision_is_json_safe(rng):
    d = ExpertPolicy().choose(STATE, np.ones(len(SUMMARY_ACTIONS), dtype=bool), rng)
    assert isinstance(d, Decision)
    out = json.loads(json.dumps(d.to_dict()))
    assert out["action"] == d.action == SUMMARY_ACTIONS[d.index]
    assert [c["action"] for c in out["candidates"]] == list(SUMMARY_ACTIONS)
    assert all(c["q"] is None and c["allowed"] for c in out["candidates"])


def test_non_learners_refuse_updates():
    from dm_core.policy import Transition

    t = Transition(np.zeros(3), 0, -1.0, None, None, True)
    assert ExpertPolicy().update(t) is False
    assert isinstance(ExpertPolicy(), Policy)


def test_learned_policies_load_lazily_through_the_same_entry_points(tmp_path, towninfo, rng):
    from dm_core.policy.learned import make_learned_policy

    path = tmp_path / "learned.json"
    save_policy(make_learned_policy(towninfo), path)
    p = load_policy(path, towninfo)
    assert json.loads(path.read_text())["kind"] == "learned" and p.to_dict()["kind"] == "learned"
    mask = np.zeros(len(SUMMARY_ACTIONS), dtype=bool)
    mask[[1, 9]] = True
    assert p.choose(STATE, mask, rng).index in (1, 9)
