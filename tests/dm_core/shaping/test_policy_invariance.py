"""The point of potential-based shaping (paper §2.12): biased, noisy appraisals that favour a suboptimal
action change the learned policy when added to the reward (D), but not when they enter as a potential
(A with the score in the learner's state, B, C)."""

import numpy as np
import pytest

from dm_core.policy.exploration import argmax_allowed
from dm_core.policy.ktd import KTDQ, KTDSARSA, KTDConfig
from dm_core.shaping import make_shaper

# Four dialogue stages; from each, "advance" (0) costs one turn and "confirm" (1) two; both move on, and
# the last stage ends the dialogue with +20. Users like confirmations (+1 w.p. 0.9, the rest flipped) and
# dislike being rushed (-1 w.p. 0.8 on advance), more so late in the dialogue; 20 % of turns go unrated.
N_STAGES, ADVANCE, CONFIRM = 4, 0, 1
LAM, GAMMA = 2.0, 1.0


def task_reward(s, a, rng):
    cost = 1.0 if a == ADVANCE else 2.0
    return -cost + (20.0 if s == N_STAGES - 1 else 0.0) + rng.normal(scale=0.5)


def appraisal(s, a, rng):
    if rng.random() < 0.2:
        return 0
    p_plus = (0.9 if a == CONFIRM else 0.2) - 0.05 * s
    return 1 if rng.random() < p_plus else -1


def stage(s):
    x = np.zeros(N_STAGES)
    x[s] = 1.0
    return x


def train(variant, seed, episodes=600, score_feature=False):
    rng = np.random.default_rng(seed)
    cfg = KTDConfig(gamma=GAMMA, alpha=0.5)
    k = N_STAGES + (1 if score_feature else 0)
    learner = (KTDSARSA if variant == "advice" else KTDQ)(2, k, cfg)
    shaper = make_shaper(variant, lam=LAM, gamma=GAMMA, **({"n_actions": 2} if variant == "advice" else {}))
    score = (lambda: [shaper.score]) if score_feature else (lambda: [])

    def feats(s):
        return np.concatenate([stage(s), score()])

    def advised_greedy(x, mask=np.ones(2, bool)):
        return argmax_allowed(learner.q_values(x)[0] + shaper.advice(x[:N_STAGES]), mask, rng)

    for _ in range(episodes):
        shaper.reset()
        for s in range(N_STAGES):
            a = int(rng.integers(2))
            x = feats(s)
            r, psi = task_reward(s, a, rng), appraisal(s, a, rng)
            terminal = s == N_STAGES - 1
            if variant == "advice":
                xn = None if terminal else stage(s + 1)
                an = None if terminal else advised_greedy(xn)
                shaped = shaper.shape(r, psi, x, xn, terminal, a, an)
                assert learner.update(x, a, shaped, xn, None, terminal, next_action=an)
            else:
                shaped = shaper.shape(r, psi, x[:N_STAGES], None if terminal else stage(s + 1), terminal, a, None)
                xn = None if terminal else feats(s + 1)
                assert learner.update(x, a, shaped, xn, None, terminal)

    def greedy(s):
        x = np.concatenate([stage(s), [0.0] if score_feature else []])
        q = learner.q_values(x)[0]
        if variant == "advice":
            q = q + shaper.advice(stage(s))
        return int(np.argmax(q))

    return [greedy(s) for s in range(N_STAGES)]


TASK_OPTIMAL = [ADVANCE] * N_STAGES


@pytest.mark.parametrize("seed", [0, 1])
def test_potential_based_shaping_keeps_the_task_optimal_policy(seed):
    assert train("none", seed) == TASK_OPTIMAL
    assert train("cumulative", seed, score_feature=True) == TASK_OPTIMAL
    assert train("learned", seed) == TASK_OPTIMAL
    assert train("advice", seed) == TASK_OPTIMAL


@pytest.mark.parametrize("seed", [0, 1])
def test_naive_additive_appraisals_change_the_policy(seed):
    policy = train("naive", seed)
    assert policy[:N_STAGES - 1] == [CONFIRM] * (N_STAGES - 1)


def test_cumulative_potential_needs_the_score_in_the_learners_state():
    # Without the score, the terminal step's "−λ·score" is history-dependent noise to a Markov learner and
    # the interim appraisals act like D's: the policy turns to confirmations before the last stage.
    assert train("cumulative", 0, score_feature=False)[:N_STAGES - 1] == [CONFIRM] * (N_STAGES - 1)


def advised_q_of_an_off_policy_learner(seed, bootstrap_advice, episodes=300):
    """KTD-Q under C with uniformly random actions (a' is rarely the advised-greedy one): Q + Φ̂ per stage."""
    rng = np.random.default_rng(seed)
    learner = KTDQ(2, N_STAGES, KTDConfig(gamma=GAMMA, alpha=0.5))
    shaper = make_shaper("advice", lam=LAM, gamma=GAMMA, n_actions=2)
    for _ in range(episodes):
        shaper.reset()
        a = int(rng.integers(2))
        for s in range(N_STAGES):
            terminal = s == N_STAGES - 1
            xn = None if terminal else stage(s + 1)
            an = None if terminal else int(rng.integers(2))
            shaped = shaper.shape(task_reward(s, a, rng), appraisal(s, a, rng), stage(s), xn, terminal, a, an)
            advice = shaper.bootstrap_advice(xn, an) if bootstrap_advice and not terminal else None
            assert learner.update(stage(s), a, shaped, xn, None, terminal, next_advice=advice)
            a = an
    return np.array([learner.q_values(stage(s))[0] + shaper.advice(stage(s)) for s in range(N_STAGES)])


# Q*(s, advance) = 20 − (stages left), confirm one less.
Q_STAR = np.array([[20.0 - (N_STAGES - s), 19.0 - (N_STAGES - s)] for s in range(N_STAGES)])


@pytest.mark.parametrize("seed", [0, 1])
def test_off_policy_advice_bootstraps_on_q_plus_advice(seed):
    # Wiewiora 2003: with look-ahead advice the learner estimates Q* − Φ̂, and its bootstrap must maximise
    # Q + Φ̂ at s' as the advised policy does. Bootstrapping on max Q alone (no next_advice) is biased.
    assert np.abs(advised_q_of_an_off_policy_learner(seed, True) - Q_STAR).max() < 1.0
    assert np.abs(advised_q_of_an_off_policy_learner(seed, False) - Q_STAR).max() > 2.0
