import numpy as np
import pytest

from dm_core.policy.exploration import BonusGreedy, EpsilonGreedy, Greedy, Thompson, make_exploration

RULES = [Greedy(), BonusGreedy(5.0, 1.0), EpsilonGreedy(0.5), Thompson()]
PURE_BONUS = {"min_tries": 0}


@pytest.mark.parametrize("rule", RULES, ids=lambda r: r.kind)
def test_masked_actions_are_never_picked(rule, rng):
    mask = np.array([False, True, False, True, True, False])
    for _ in range(300):
        mean = rng.normal(size=6)
        var = rng.exponential(size=6)
        mean[~mask] += 100.0
        var[~mask] += 100.0
        idx, scores = rule.choose(mean, var, mask, rng)
        assert mask[idx]
        assert np.isneginf(scores[~mask]).all() and np.isfinite(scores[mask]).all()


def test_bonus_greedy_adds_a_bounded_variance_bonus(rng):
    mean, var, mask = np.array([0.0, 1.0]), np.array([100.0, 0.0]), np.ones(2, bool)
    assert BonusGreedy(beta=2.0, beta0=1.0, **PURE_BONUS).select(mean, var, mask, rng) == 0
    assert BonusGreedy(beta=0.5, beta0=1.0, **PURE_BONUS).select(mean, var, mask, rng) == 1
    _, scores = BonusGreedy(beta=2.0, beta0=1.0, **PURE_BONUS).choose(mean, var, mask, rng)
    np.testing.assert_allclose(scores, [2.0 * 100 / 101, 1.0])
    huge = BonusGreedy(beta=3.0, beta0=0.1, **PURE_BONUS).choose(np.zeros(1), np.array([1e12]), np.ones(1, bool), rng)[1]
    assert huge[0] <= 3.0


def test_epsilon_greedy_explores_uniformly_at_rate_eps(rng):
    mean, var = np.array([0.0, 5.0, 1.0, 2.0]), np.zeros(4)
    mask = np.array([True, True, True, False])
    assert all(EpsilonGreedy(0.0).select(mean, var, mask, rng) == 1 for _ in range(100))
    picks = np.array([EpsilonGreedy(1.0).select(mean, var, mask, rng) for _ in range(3000)])
    counts = np.bincount(picks, minlength=4)
    assert counts[3] == 0 and np.all(np.abs(counts[:3] - 1000) < 120)
    picks = np.array([EpsilonGreedy(0.3).select(mean, var, mask, rng) for _ in range(4000)])
    assert abs((picks != 1).mean() - 0.3 * 2 / 3) < 0.03


def test_thompson_uses_the_posterior_sampler(rng):
    mask = np.ones(3, bool)
    calls = []

    def sampler(g):
        calls.append(1)
        return np.array([0.0, 0.0, 1.0])

    assert Thompson().select(np.array([5.0, 0.0, 0.0]), np.zeros(3), mask, rng, sampler) == 2
    assert calls
    picks = np.array([Thompson().select(np.array([0.0, 0.3]), np.ones(2), np.ones(2, bool), rng)
                      for _ in range(2000)])
    share = picks.mean()
    assert 0.5 < share < 0.75
    assert all(Thompson().select(np.array([0.0, 0.3]), np.zeros(2), np.ones(2, bool), rng) == 1 for _ in range(50))


def test_ties_are_broken_at_random(rng):
    picks = {Greedy().select(np.zeros(4), np.zeros(4), np.array([True, False, True, True]), rng) for _ in range(200)}
    assert picks == {0, 2, 3}


def test_make_exploration_kinds_and_round_trip():
    for spec in ({"kind": "bonus", "beta": 20.0, "beta0": 0.1, "min_tries": 2, "tries": [0, 3]},
                 {"kind": "epsilon", "eps": 0.2},
                 {"kind": "thompson"}, {"kind": "greedy"}):
        rule = make_exploration(spec)
        assert rule.to_dict() == spec and make_exploration(rule.to_dict()).to_dict() == spec
    assert isinstance(make_exploration(None), BonusGreedy)
    assert isinstance(make_exploration({"kind": "eps-greedy", "eps": 0.1}), EpsilonGreedy)
    with pytest.raises(ValueError):
        make_exploration({"kind": "softmax"})
    with pytest.raises(ValueError):
        make_exploration({"kind": "bonus", "temperature": 1.0})
    with pytest.raises(ValueError):
        BonusGreedy(beta=1.0, beta0=0.0)
    with pytest.raises(ValueError):
        EpsilonGreedy(1.5)


def test_bonus_greedy_tries_every_allowed_action_before_trusting_the_means(rng):
    rule = BonusGreedy(beta=10.0, beta0=1.0, min_tries=2)
    mean, var = np.array([50.0, 0.0, -20.0, -30.0]), np.full(4, 80.0)
    mask = np.array([True, True, False, True])
    picks = [rule.select(mean, var, mask, rng) for _ in range(6)]
    assert sorted(picks) == [0, 0, 1, 1, 3, 3]
    assert all(rule.select(mean, var, mask, rng) == 0 for _ in range(20))
    back = make_exploration(rule.to_dict())
    assert back.select(mean, var, np.array([False, False, True, True]), rng) == 2  # 2 was never tried


@pytest.mark.parametrize("domain_name", ["towninfo", "camrestaurants"])
def test_a_fresh_learner_tries_every_allowed_action_early(domain_name):
    """Over seeds, within the first dialogues, KTD-Q with bonus-greedy chooses every action it was offered."""
    from dm_core.domain import load_domain
    from dm_core.experiments.conditions import get_condition
    from dm_core.agent import build_agent
    from dm_core.experiments.runner import train
    from dm_core.summary import SUMMARY_ACTIONS

    domain, cond = load_domain(domain_name), get_condition("baseline")
    for seed in range(4):
        agent = build_agent(cond, domain)
        policy = agent.policy
        allowed, chosen = np.zeros(len(SUMMARY_ACTIONS), int), set()
        choose = policy.choose

        def record(state, mask, rng, explore=True):
            d = choose(state, mask, rng, explore)
            allowed[:] += mask
            chosen.add(d.action)
            return d

        policy.choose = record
        train(agent, domain, cond, {"error_rate": 0.15, "nbest": 3}, 8, [seed, 11])
        offered = {a for a, n in zip(SUMMARY_ACTIONS, allowed) if n >= 3}
        assert offered <= chosen, (seed, offered - chosen)
