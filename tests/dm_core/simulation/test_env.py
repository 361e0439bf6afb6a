"""The gym environment passes gymnasium's checker and runs masked rollouts with the task reward."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402

from dm_core.policy import ExpertPolicy  # noqa: E402
from dm_core.simulation.env import DialogueEnv  # noqa: E402


def test_the_env_passes_the_gymnasium_checker():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        check_env(DialogueEnv(seed=0), skip_render_check=True)


def _rollout(env, seed, choose):
    obs, info = env.reset(seed=seed)
    total, steps = 0.0, 0
    while True:
        mask = info["action_mask"]
        assert mask.dtype == np.int8 and mask.any()
        assert env.observation_space.contains(obs)
        obs, reward, terminated, truncated, info = env.step(choose(env, mask))
        total += reward
        steps += 1
        if terminated or truncated:
            return total, steps, info


def test_random_masked_rollouts_pay_the_task_reward():
    env = DialogueEnv("towninfo", error_rate=0.3, seed=1, max_turns=30)
    for ep in range(10):
        total, steps, info = _rollout(env, ep, lambda e, m: e.action_space.sample(mask=m))
        assert steps <= 31
        assert total == pytest.approx(-steps + 20 * bool(info["success"]))


def test_an_expert_agent_does_better_than_random_through_the_env():
    env = DialogueEnv("towninfo", error_rate=0.15, seed=2)
    expert = ExpertPolicy()
    rng = np.random.default_rng(0)
    pick = lambda e, m: expert.choose(e.summary_state, m.astype(bool), rng, explore=False).index  # noqa: E731
    expert_returns = [_rollout(env, 100 + i, pick)[0] for i in range(30)]
    env.action_space.seed(0)  # gymnasium leaves the action space unseeded by reset(seed=...)
    masked = [_rollout(env, 100 + i, lambda e, m: e.action_space.sample(mask=m))[0] for i in range(30)]
    unmasked = [_rollout(env, 100 + i, lambda e, m: e.action_space.sample())[0] for i in range(30)]
    # the masks alone make a random choice useful (about 10 against the expert's 14), so the expert is
    # checked against both: ahead of a random choice among the allowed actions, far ahead of any action
    assert np.mean(expert_returns) > np.mean(masked) + 2
    assert np.mean(expert_returns) > np.mean(unmasked) + 10


def test_a_masked_out_action_costs_a_turn_and_changes_nothing():
    env = DialogueEnv("camrestaurants", seed=3)
    obs, info = env.reset(seed=3)
    banned = int(np.flatnonzero(info["action_mask"] == 0)[0])
    obs2, reward, terminated, truncated, info2 = env.step(banned)
    assert reward == -1 and info2["invalid_action"] and not terminated
    assert np.array_equal(obs, obs2)


def test_reset_with_a_seed_is_reproducible():
    env = DialogueEnv(seed=4)
    a = env.reset(seed=9)
    b = env.reset(seed=9)
    assert np.array_equal(a[0], b[0]) and a[1]["goal"] == b[1]["goal"]
