import numpy as np
import pytest

from dm_core.policy.exploration import BonusGreedy, EpsilonGreedy, Greedy, Thompson, make_exploration

RULES = [Greedy(), BonusGreedy(5.0, 1.0), EpsilonGreedy(0.5), Thompson()]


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
    assert BonusGreedy(beta=2.0, beta0=1.0).select(mean, var, mask, rng) == 0
    assert BonusGreedy(beta=0.5, beta0=1.0).select(mean, var, mask, rng) == 1
    _, scores = BonusGreedy(beta=2.0, beta0=1.0).choose(mean, var, mask, rng)
    np.testing.assert_allclose(scores, [2.0 * 100 / 101, 1.0])
    huge = BonusGreedy(beta=3.0, beta0=0.1).choose(np.zeros(1), np.array([1e12]), np.ones(1, bool), rng)[1]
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
    for spec in ({"kind": "bonus", "beta": 20.0, "beta0": 0.1}, {"kind": "epsilon", "eps": 0.2},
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
