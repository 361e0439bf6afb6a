import json

import numpy as np
import pytest

from dm_core.policy import Transition, load_policy, policy_from_dict, save_policy
from dm_core.policy.learned import LearnedPolicy, make_learned_policy
from dm_core.policy.ktd import KTDQ
from dm_core.summary import SUMMARY_ACTIONS, FeatureMap, SummaryState

STATE = SummaryState(0.8, 0.1, "inform", "group", "supported", False, 2)
NEXT = SummaryState(0.9, 0.05, "affirm", "unique", "supported", False, 3)


def mask_of(*allowed):
    m = np.zeros(len(SUMMARY_ACTIONS), bool)
    m[[SUMMARY_ACTIONS.index(a) for a in allowed]] = True
    return m


def train(policy, rng, n=30, terminal=False):
    fm = policy.feature_map
    for _ in range(n):
        a = int(rng.integers(len(SUMMARY_ACTIONS)))
        policy.update(Transition(fm.features(STATE), a, -1.0 + 3.0 * (a == 5), fm.features(NEXT),
                                 np.ones(len(SUMMARY_ACTIONS), bool), terminal, int(rng.integers(10))))


@pytest.mark.parametrize("learner", ["ktdq", "ktdsarsa"])
def test_choose_reports_candidates_and_respects_the_mask(towninfo, rng, learner):
    policy = make_learned_policy(towninfo, learner=learner)
    train(policy, rng, 60, terminal=True)
    mask = mask_of("request", "confreq", "offer")
    for _ in range(50):
        d = policy.choose(STATE, mask, rng)
        assert mask[d.index] and d.action == SUMMARY_ACTIONS[d.index]
    d = policy.choose(STATE, mask, rng, explore=False)
    assert d.action == "offer" and not d.explored
    assert [c["action"] for c in d.candidates] == list(SUMMARY_ACTIONS)
    for c in d.candidates:
        assert c["allowed"] == (c["action"] in ("request", "confreq", "offer"))
        assert (c["score"] is None) != c["allowed"] and c["sigma"] > 0
    mean, var = policy.learner.q_values(policy.feature_map.features(STATE))
    np.testing.assert_allclose([c["q"] for c in d.candidates], mean)
    np.testing.assert_allclose([c["sigma"] for c in d.candidates], np.sqrt(var))
    json.dumps(d.to_dict())


def test_bonus_exploration_prefers_the_unvisited_action(towninfo, rng):
    policy = make_learned_policy(towninfo, exploration={"kind": "bonus", "beta": 10.0, "beta0": 1.0})
    fm = policy.feature_map
    for _ in range(40):
        policy.update(Transition(fm.features(STATE), 1, 1.0, terminal=True))
    d = policy.choose(STATE, mask_of("request", "confirm"), rng)
    assert d.action == "confirm" and d.explored


def test_update_version_and_frozen(towninfo, rng):
    policy = make_learned_policy(towninfo)
    assert policy.version == 0 and not policy.frozen
    train(policy, rng, 5)
    assert policy.version == 5
    policy.frozen = True
    t = Transition(policy.feature_map.features(STATE), 0, 1.0, terminal=True)
    assert policy.update(t) is False and policy.version == 5
    policy.frozen = False
    assert policy.update(Transition(t.features, 0, float("nan"), terminal=True)) is False and policy.version == 5


def test_serialisation_round_trip_through_the_policy_registry(towninfo, rng, tmp_path):
    policy = make_learned_policy(towninfo, learner="ktdsarsa", exploration={"kind": "epsilon", "eps": 0.2},
                                 ktd={"gamma": 0.9, "eta": 1e-3})
    train(policy, rng)
    d = json.loads(json.dumps(policy.to_dict()))
    assert d["kind"] == "learned"
    copy = policy_from_dict(d, towninfo)
    assert isinstance(copy, LearnedPolicy) and copy.name == policy.name == "ktdsarsa+epsilon"
    assert copy.version == policy.version and copy.learner.config == policy.learner.config
    assert np.array_equal(copy.learner.theta, policy.learner.theta)
    path = tmp_path / "p.json"
    save_policy(policy, path)
    loaded = load_policy(str(path), towninfo)
    a = [policy.choose(STATE, mask_of("request", "offer", "bye"), np.random.default_rng(1)).index for _ in range(5)]
    b = [loaded.choose(STATE, mask_of("request", "offer", "bye"), np.random.default_rng(1)).index for _ in range(5)]
    assert a == b


def test_advice_is_added_before_choosing(towninfo, rng):
    class Advisor:
        def advice(self, psi):
            out = np.zeros(len(SUMMARY_ACTIONS))
            out[SUMMARY_ACTIONS.index("confirm")] = 50.0
            return out

    policy = make_learned_policy(towninfo)
    policy.advisor = Advisor()
    d = policy.choose(STATE, mask_of("request", "confirm"), rng, explore=False)
    assert d.action == "confirm"
    assert policy.greedy_index(STATE, mask_of("request", "confirm"), rng) == SUMMARY_ACTIONS.index("confirm")


def test_bad_construction(towninfo):
    with pytest.raises(ValueError):
        make_learned_policy(towninfo, learner="dqn")
    fm = FeatureMap()
    with pytest.raises(ValueError):
        from dm_core.policy.exploration import Greedy
        LearnedPolicy(towninfo, fm, KTDQ(fm.n_actions, fm.n_features + 1), Greedy())
