import json
import logging

import numpy as np
import pytest

from dm_core.policy.ktd_dense import dense_ktd_step
from dm_core.policy.ktd import KTDQ, KTDSARSA, KalmanTD, KTDConfig, chol_downdate, learner_from_dict

# A 5-state chain, actions left / right / stay; "right" from the last state ends the episode with +10.
# Deterministic moves, noisy rewards (-1 + N(0, 1) per step).
N_STATES, N_ACTIONS = 5, 3


def chain_next(s, a):
    if a == 1 and s == N_STATES - 1:
        return None
    return max(s - 1, 0) if a == 0 else (s + 1 if a == 1 else s)


def chain_mean_reward(s, a):
    return -1.0 + (10.0 if chain_next(s, a) is None else 0.0)


def value_iteration(gamma, policy=None):
    """Q* (or Q^π for a deterministic π given as an array of actions) by iterating the Bellman operator."""
    q = np.zeros((N_STATES, N_ACTIONS))
    for _ in range(3000):
        nxt = np.zeros_like(q)
        for s in range(N_STATES):
            for a in range(N_ACTIONS):
                s2 = chain_next(s, a)
                boot = 0.0 if s2 is None else (q[s2].max() if policy is None else q[s2, policy[s2]])
                nxt[s, a] = chain_mean_reward(s, a) + gamma * boot
        q = nxt
    return q


def onehot(s, n=N_STATES):
    x = np.zeros(n)
    x[s] = 1.0
    return x


def q_table(learner, n=N_STATES):
    return np.array([learner.q_values(onehot(s, n))[0] for s in range(n)])


def run_chain(learner, rng, episodes, next_action=None, choose=None, mask=None):
    for _ in range(episodes):
        s = int(rng.integers(N_STATES))
        a = choose(learner, s) if choose else int(rng.integers(N_ACTIONS))
        for _ in range(30):
            s2 = chain_next(s, a)
            r = chain_mean_reward(s, a) + rng.normal()
            if s2 is None:
                assert learner.update(onehot(s), a, r, None, None, True)
                break
            a2 = choose(learner, s2) if choose else int(rng.integers(N_ACTIONS))
            na = next_action(learner, s2, a2) if next_action else None
            assert learner.update(onehot(s), a, r, onehot(s2), mask, False, next_action=na)
            s, a = s2, a2


# ---- the square-root filter against a straightforward dense implementation -------------------------------

def block(x, a, n_actions):
    out = np.zeros(n_actions * len(x))
    out[a * len(x):(a + 1) * len(x)] = x
    return out


@pytest.mark.parametrize("eta", [0.0, 1e-3])
def test_square_root_ktdq_matches_the_dense_reference(rng, eta):
    n_actions, k = 3, 4
    cfg = KTDConfig(gamma=0.9, eta=eta)
    learner = KTDQ(n_actions, k, cfg)
    theta, cov = np.zeros(n_actions * k), cfg.prior_var * np.eye(n_actions * k)
    for _ in range(300):
        x, xn = rng.normal(size=k), rng.normal(size=k)
        a = int(rng.integers(n_actions))
        mask = rng.random(n_actions) < 0.6
        mask[rng.integers(n_actions)] = True
        terminal = rng.random() < 0.2
        r = x[0] - 2 * x[1] + rng.normal()
        assert learner.update(x, a, r, xn, mask, terminal)
        h_next = None if terminal else np.stack([block(xn, b, n_actions) for b in np.flatnonzero(mask)], axis=1)
        theta, cov = dense_ktd_step(theta, cov, block(x, a, n_actions), h_next, r, cfg)
    assert learner.n_updates == 300
    np.testing.assert_allclose(learner.theta, theta, atol=1e-9)
    np.testing.assert_allclose(learner.cov, cov, atol=1e-9)
    assert np.allclose(learner.chol, np.tril(learner.chol)) and (np.diag(learner.chol) > 0).all()


@pytest.mark.parametrize("conditioning", ["well", "ill"])
def test_1000_ktdq_updates_over_several_column_blocks_match_the_dense_reference(conditioning):
    """p = 80 spans three column blocks of the downdate (16 + 2 × 32); ill-conditioned: feature scales 1e-3..1e2
    and η > 0, so P's condition number grows to ~1e7. θ and P stay within 1e-9 of the textbook step (relative to
    their largest entry) after 1000 updates with masks and terminals."""
    rng = np.random.default_rng(11)
    n_actions, k = 4, 20
    ill = conditioning == "ill"
    scales = np.logspace(-3, 2, k) if ill else np.ones(k)
    cfg = KTDConfig(gamma=0.95, eta=1e-3 if ill else 0.0)
    learner = KTDQ(n_actions, k, cfg)
    theta, cov = np.zeros(n_actions * k), cfg.prior_var * np.eye(n_actions * k)
    for _ in range(1000):
        x = (rng.random(k) < 0.3) * rng.standard_normal(k) * scales
        xn = (rng.random(k) < 0.3) * rng.standard_normal(k) * scales
        x[0] = xn[0] = 1.0
        a = int(rng.integers(n_actions))
        mask = rng.random(n_actions) < 0.5
        mask[rng.integers(n_actions)] = True
        terminal = rng.random() < 0.1
        r = x[1] - x[2] + rng.normal()
        assert learner.update(x, a, r, xn, mask, terminal)
        h_next = None if terminal else np.stack([block(xn, b, n_actions) for b in np.flatnonzero(mask)], axis=1)
        theta, cov = dense_ktd_step(theta, cov, block(x, a, n_actions), h_next, r, cfg)
    if ill:
        assert np.linalg.cond(cov) > 1e6
    assert np.abs(learner.theta - theta).max() <= 1e-9 * np.abs(theta).max()
    assert np.abs(learner.cov - cov).max() <= 1e-9 * np.abs(cov).max()
    assert np.array_equal(learner.chol, np.tril(learner.chol)) and (np.diag(learner.chol) > 0).all()


def test_the_downdate_writes_into_the_array_the_previous_update_replaced_and_no_other():
    """Two buffers in turn: the factor an update replaced is the next update's output, and a factor set from outside
    (a restored state) is never written into."""
    rng = np.random.default_rng(12)
    learner = KTDSARSA(2, 3)
    given = learner.chol
    seen = []
    for _ in range(4):
        assert learner.update(rng.normal(size=3), 0, 1.0, terminal=True)
        seen.append(learner.chol)
    assert not any(c is given for c in seen) and seen[2] is seen[0] and seen[3] is seen[1]
    np.testing.assert_array_equal(given, np.sqrt(learner.config.prior_var) * np.eye(6))
    restored = KalmanTD.from_bytes(learner.to_bytes())
    kept = restored.chol.copy()
    own = restored.chol
    for _ in range(3):
        restored.update(rng.normal(size=3), 1, 0.0, terminal=True)
    np.testing.assert_array_equal(own, kept)


def test_ktdsarsa_matches_the_dense_reference(rng):
    n_actions, k = 2, 3
    cfg = KTDConfig(gamma=0.8, eta=1e-2)
    learner = KTDSARSA(n_actions, k, cfg)
    theta, cov = np.zeros(n_actions * k), cfg.prior_var * np.eye(n_actions * k)
    for _ in range(200):
        x, xn = rng.normal(size=k), rng.normal(size=k)
        a, a2 = (int(v) for v in rng.integers(n_actions, size=2))
        r = rng.normal()
        assert learner.update(x, a, r, xn, None, False, next_action=a2)
        theta, cov = dense_ktd_step(theta, cov, block(x, a, n_actions) - cfg.gamma * block(xn, a2, n_actions),
                                    None, r, cfg)
    np.testing.assert_allclose(learner.theta, theta, atol=1e-9)
    np.testing.assert_allclose(learner.cov, cov, atol=1e-9)


def test_cholesky_downdate_is_the_factor_of_the_downdated_matrix(rng):
    p = 12
    m = rng.normal(size=(p, p))
    chol = np.linalg.cholesky(m @ m.T + p * np.eye(p))
    w = rng.normal(size=p)
    w *= 0.9 / np.linalg.norm(w)
    v = chol @ w
    got = chol_downdate(chol, w, 1.0 - w @ w)
    np.testing.assert_allclose(got, np.linalg.cholesky(chol @ chol.T - np.outer(v, v)), atol=1e-12)



@pytest.mark.parametrize("p, col_block", [(75, 32), (64, 32), (40, 7), (5, 32)])
def test_blocked_cholesky_downdate_agrees_with_a_fresh_factorisation(rng, p, col_block):
    m = rng.normal(size=(p, p))
    chol = np.linalg.cholesky(m @ m.T / p + np.eye(p))
    w = rng.normal(size=p)
    w *= 0.95 / np.linalg.norm(w)
    v = chol @ w
    got = chol_downdate(chol, w, 1.0 - w @ w, col_block=col_block)
    np.testing.assert_array_equal(np.triu(got, 1), 0.0)
    np.testing.assert_allclose(got, np.linalg.cholesky(chol @ chol.T - np.outer(v, v)), atol=1e-10)

# ---- known answers ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("n_actions,n_features", [(10, 49), (16, 49), (33, 67), (3, 5)])
def test_images_block_by_block_equal_the_full_product(rng, n_actions, n_features):
    """Skipping the products over L's zeros leaves every image as the full product makes it, up to rounding: the
    two are products of different shapes, and which BLAS kernel sums them (and in what order) depends on the CPU
    (equal bit for bit on one Xeon host, not on another's OpenBLAS kernel). Past the triangle both are exactly 0."""
    learner = KTDQ(n_actions, n_features)
    p = learner.dim
    for _ in range(12):
        chol = np.tril(rng.standard_normal((p, p)))
        psi = rng.standard_normal(n_features) * (rng.random(n_features) < 0.6)
        full = psi @ chol.reshape(n_actions, n_features, p)
        some = np.flatnonzero(rng.random(n_actions) < 0.4)
        for images in (learner._images, learner._block_images):  # the path the size takes, and the blockwise one
            got = images(chol, psi)
            np.testing.assert_allclose(got, full, rtol=1e-12, atol=1e-12)
            assert not any(got[a, (a + 1) * n_features:].any() for a in range(n_actions))
            np.testing.assert_allclose(images(chol, psi, some), full[some], rtol=1e-12, atol=1e-12)


def test_ktdsarsa_is_exact_bayesian_least_squares(rng):
    n_actions, k, gamma, prior_var, noise = 2, 3, 0.7, 4.0, 0.5
    learner = KTDSARSA(n_actions, k, KTDConfig(gamma=gamma, prior_var=prior_var, obs_noise=noise))
    rows, rewards = [], []
    for _ in range(150):
        x, xn = rng.normal(size=k), rng.normal(size=k)
        a, a2 = (int(v) for v in rng.integers(n_actions, size=2))
        terminal = rng.random() < 0.3
        r = 2.0 * x[0] - x[2] + rng.normal(scale=np.sqrt(noise))
        assert learner.update(x, a, r, xn, None, terminal, next_action=a2)
        h = block(x, a, n_actions) - (0.0 if terminal else gamma * block(xn, a2, n_actions))
        rows.append(h)
        rewards.append(r)
    h, r = np.array(rows), np.array(rewards)
    precision = h.T @ h / noise + np.eye(n_actions * k) / prior_var
    cov = np.linalg.inv(precision)
    np.testing.assert_allclose(learner.theta, cov @ h.T @ r / noise, atol=1e-8)
    np.testing.assert_allclose(learner.cov, cov, atol=1e-8)


@pytest.mark.parametrize("covariance", ["full", "per-action"])
def test_ktdq_converges_to_q_star_on_a_chain(covariance):
    gamma = 0.9
    q_star = value_iteration(gamma)
    learner = KTDQ(N_ACTIONS, N_STATES, KTDConfig(gamma=gamma, alpha=0.5, covariance=covariance))
    rng = np.random.default_rng(3)
    run_chain(learner, rng, 100)
    early = np.abs(q_table(learner) - q_star).max()
    run_chain(learner, rng, 300)
    err = np.abs(q_table(learner) - q_star).max()
    assert err < 0.35 and err < early
    assert (q_table(learner).argmax(axis=1) == q_star.argmax(axis=1)).all()


def test_ktdsarsa_under_a_fixed_policy_converges_to_q_pi():
    gamma = 0.7
    pi = np.array([2, 0, 1, 2, 1])
    q_pi = value_iteration(gamma, policy=pi)
    # π loops (stay / left), where a residual sees only (1-γ)·Q: a weak prior keeps its pull small.
    learner = KTDSARSA(N_ACTIONS, N_STATES, KTDConfig(gamma=gamma, prior_var=100.0))
    run_chain(learner, np.random.default_rng(4), 400, next_action=lambda lr, s2, a2: int(pi[s2]))
    # Deterministic moves and a' make the residual noise the reward noise (variance obs_noise = 1), so the
    # posterior is calibrated: Q^π lies within a few posterior standard deviations, and those are small.
    sd = np.sqrt([learner.q_values(onehot(s))[1] for s in range(N_STATES)])
    assert sd.max() < 0.2
    assert (np.abs(q_table(learner) - q_pi) < 4 * sd).all()
    assert not np.allclose(q_pi, value_iteration(gamma), atol=0.5)


def test_ktdsarsa_greedy_on_policy_converges_to_q_star():
    from dm_core.policy.exploration import BonusGreedy

    gamma = 0.9
    q_star = value_iteration(gamma)
    rule, rng = BonusGreedy(beta=2.0, beta0=1.0), np.random.default_rng(5)
    learner = KTDSARSA(N_ACTIONS, N_STATES, KTDConfig(gamma=gamma, eta=1e-3))

    def choose(lr, s):
        mean, var = lr.q_values(onehot(s))
        return rule.select(mean, var, np.ones(N_ACTIONS, bool), rng)

    run_chain(learner, rng, 600, next_action=lambda lr, s2, a2: a2, choose=choose)
    q = q_table(learner)
    assert (q.argmax(axis=1) == q_star.argmax(axis=1)).all()
    greedy = q_star.argmax(axis=1)
    np.testing.assert_allclose(q[np.arange(N_STATES), greedy], q_star.max(axis=1), atol=0.4)


@pytest.mark.parametrize("covariance", ["full", "per-action"])
def test_variance_shrinks_for_visited_pairs_only(covariance):
    learner = KTDQ(N_ACTIONS, N_STATES, KTDConfig(gamma=0.9, alpha=0.5, covariance=covariance))
    mask = np.array([True, True, False])
    rng = np.random.default_rng(6)
    for _ in range(200):
        s = int(rng.integers(N_STATES))
        a = int(rng.integers(2))
        s2 = chain_next(s, a)
        learner.update(onehot(s), a, chain_mean_reward(s, a) + rng.normal(), None if s2 is None else onehot(s2),
                       mask, s2 is None)
    var = np.array([learner.q_values(onehot(s))[1] for s in range(N_STATES)])
    assert (var[:, :2] < 0.1 * learner.config.prior_var).all()
    np.testing.assert_allclose(var[:, 2], learner.config.prior_var, rtol=1e-12)


def test_process_noise_tracks_a_switched_reward_faster():
    def final_error(eta):
        learner = KTDQ(2, 1, KTDConfig(eta=eta))
        rng = np.random.default_rng(7)
        for t in range(700):
            a = int(rng.integers(2))
            mean = (1.0 if t < 500 else -1.0) if a == 0 else 0.0
            learner.update(np.ones(1), a, mean + rng.normal(), terminal=True)
        return abs(learner.q_values(np.ones(1))[0][0] + 1.0)

    slow, fast = final_error(0.0), final_error(1e-2)
    assert fast < 0.5 < slow


@pytest.mark.parametrize("covariance", ["full", "per-action"])
def test_sample_q_draws_from_the_posterior(rng, covariance):
    learner = KTDSARSA(2, 3, KTDConfig(covariance=covariance))
    for _ in range(20):
        learner.update(rng.normal(size=3), int(rng.integers(2)), rng.normal(), terminal=True)
    x = rng.normal(size=3)
    mean, var = learner.q_values(x)
    draws = np.array([learner.sample_q(x, rng) for _ in range(4000)])
    np.testing.assert_allclose(draws.mean(axis=0), mean, atol=4 * np.sqrt(var / 4000).max())
    np.testing.assert_allclose(draws.var(axis=0), var, rtol=0.1)


# ---- refusal, validation, serialisation ------------------------------------------------------------------

def snapshot(learner):
    return learner.theta.copy(), learner.chol.copy(), learner.n_updates


@pytest.mark.parametrize("cls", [KTDQ, KTDSARSA])
@pytest.mark.parametrize("bad", ["nan_reward", "inf_reward", "inf_features", "overflow", "lost_definiteness"])
def test_a_bad_update_is_refused_and_changes_nothing(cls, bad, caplog, rng):
    cfg = KTDConfig(eta=1e-3, jitter=0.5 if bad == "lost_definiteness" else 1e-12)
    learner = cls(3, 4, cfg)
    for _ in range(5):
        learner.update(rng.normal(size=4), 1, 1.0, rng.normal(size=4), None, False, next_action=2)
    before = snapshot(learner)
    x, xn, r = rng.normal(size=4), rng.normal(size=4), 1.0
    if bad == "nan_reward":
        r = float("nan")
    elif bad == "inf_reward":
        r = float("inf")
    elif bad == "inf_features":
        xn[1] = np.inf
    elif bad == "overflow":
        x, r = x * 1e200, 1e300
    with caplog.at_level(logging.WARNING, logger="dm_core.policy.ktd"):
        assert learner.update(x, 0, r, xn, None, False, next_action=1) is False
    assert any("refused" in rec.message for rec in caplog.records)
    after = snapshot(learner)
    assert np.array_equal(before[0], after[0]) and np.array_equal(before[1], after[1]) and before[2] == after[2]


def test_bad_arguments_raise():
    learner = KTDSARSA(2, 3)
    with pytest.raises(ValueError):
        learner.update(np.ones(4), 0, 1.0, terminal=True)
    with pytest.raises(ValueError):
        learner.update(np.ones(3), 2, 1.0, terminal=True)
    with pytest.raises(ValueError):
        learner.update(np.ones(3), 0, 1.0, np.ones(3), None, False)
    with pytest.raises(ValueError):
        KTDQ(2, 3).update(np.ones(3), 0, 1.0, np.ones(3), np.zeros(2, bool), False)
    with pytest.raises(ValueError):
        KTDConfig(gamma=1.5)
    with pytest.raises(ValueError):
        KTDConfig.from_dict({"gama": 0.9})
    assert KTDConfig.from_dict(KTDConfig(eta=0.01).to_dict()) == KTDConfig(eta=0.01)


@pytest.mark.parametrize("covariance", ["full", "per-action"])
@pytest.mark.parametrize("cls", [KTDQ, KTDSARSA])
def test_dict_and_bytes_round_trips_are_exact(cls, covariance, rng):
    learner = cls(3, 4, KTDConfig(gamma=0.9, eta=1e-3, covariance=covariance))
    for _ in range(40):
        learner.update(rng.normal(size=4), int(rng.integers(3)), rng.normal(), rng.normal(size=4), None,
                       bool(rng.random() < 0.3), next_action=int(rng.integers(3)))
    from_json = cls.from_dict(json.loads(json.dumps(learner.to_dict())))
    from_bin = KalmanTD.from_bytes(learner.to_bytes())
    assert len(learner.to_bytes()) < len(json.dumps(learner.to_dict()))
    for copy in (from_json, from_bin, learner_from_dict(learner.to_dict())):
        assert type(copy) is cls and copy.config == learner.config and copy.n_updates == learner.n_updates
        assert np.array_equal(copy.theta, learner.theta) and np.array_equal(copy.chol, learner.chol)
    x, xn = rng.normal(size=4), rng.normal(size=4)
    for lr in (learner, from_bin):
        lr.update(x, 1, 0.5, xn, None, False, next_action=0)
    assert np.array_equal(from_bin.theta, learner.theta) and np.array_equal(from_bin.chol, learner.chol)
    other = KTDSARSA if cls is KTDQ else KTDQ
    with pytest.raises(ValueError):
        other.from_dict(learner.to_dict())
    with pytest.raises(ValueError):
        KalmanTD.from_bytes(b"nope" + learner.to_bytes()[4:])


@pytest.mark.parametrize("cls", [KTDQ, KTDSARSA])
def test_process_noise_tracks_a_reward_that_changes_and_a_stationary_learner_does_not(cls, rng):
    """A two-armed bandit whose better arm swaps after 400 pulls of each: 100 pulls later only η > 0 has swapped."""
    psi = np.ones(1)
    learners = {eta: cls(2, 1, KTDConfig(eta=eta)) for eta in (0.0, 1e-2)}
    for phase, best in ((400, 0), (100, 1)):
        for _ in range(phase):
            for a in (0, 1):
                r = (1.0 if a == best else 0.0) + 0.3 * rng.standard_normal()
                for learner in learners.values():
                    assert learner.update(psi, a, r, terminal=True)
    q_still, var_still = learners[0.0].q_values(psi)
    q_noisy, var_noisy = learners[1e-2].q_values(psi)
    assert q_still[0] > q_still[1] + 0.4  # still believes in the old arm (0.8 against 0.2)
    assert q_noisy[1] > q_noisy[0] + 0.4  # has followed the change (memory ≈ 1/η updates)
    assert (var_noisy > 5 * var_still).all()  # because it never lets its variance collapse


# ---- the per-action (block-diagonal, decoupled) covariance -----------------------------------------------------

@pytest.mark.parametrize("eta", [0.0, 1e-3])
@pytest.mark.parametrize("cls", [KTDQ, KTDSARSA])
def test_per_action_covariance_is_the_dense_step_correcting_the_taken_actions_block(cls, eta, rng):
    """Each update is the textbook step on a block-diagonal P whose correction is kept to θ_a and P's block a."""
    n_actions, k = 4, 5
    cfg = KTDConfig(gamma=0.9, eta=eta, covariance="per-action")
    learner = cls(n_actions, k, cfg)
    theta, cov = np.zeros(n_actions * k), cfg.prior_var * np.eye(n_actions * k)
    for _ in range(300):
        x, xn = rng.normal(size=k), rng.normal(size=k)
        a, an = int(rng.integers(n_actions)), int(rng.integers(n_actions))
        mask = rng.random(n_actions) < 0.6
        mask[rng.integers(n_actions)] = True
        terminal = rng.random() < 0.2
        r = x[0] - 2 * x[1] + rng.normal()
        assert learner.update(x, a, r, xn, mask, terminal, next_action=an)
        if terminal:
            h_next = None
        elif cls is KTDQ:
            h_next = np.stack([block(xn, b, n_actions) for b in np.flatnonzero(mask)], axis=1)
        else:
            h_next = block(xn, an, n_actions)[:, None]
        theta, cov = dense_ktd_step(theta, cov, block(x, a, n_actions), h_next, r, cfg, only=slice(a * k, (a + 1) * k))
    np.testing.assert_allclose(learner.theta, theta, atol=1e-9)
    np.testing.assert_allclose(learner.cov, cov, atol=1e-9)
    assert learner.chol.shape == (n_actions, k, k)
    assert all(np.array_equal(c, np.tril(c)) and (np.diag(c) > 0).all() for c in learner.chol)


def test_per_action_covariance_equals_the_full_one_while_each_update_touches_one_action():
    """Terminal steps, and steps whose only allowed next action is the one taken, keep a full P block-diagonal,
    so there the decoupled filter is exact."""
    rng = np.random.default_rng(5)
    n_actions, k = 3, 6
    full = KTDQ(n_actions, k, KTDConfig(gamma=0.9))
    blocks = KTDQ(n_actions, k, KTDConfig(gamma=0.9, covariance="per-action"))
    for _ in range(200):
        x, xn = rng.normal(size=k), rng.normal(size=k)
        a = int(rng.integers(n_actions))
        mask = np.arange(n_actions) == a
        terminal = bool(rng.random() < 0.5)
        r = rng.normal()
        for lr in (full, blocks):
            assert lr.update(x, a, r, xn, mask, terminal)
    np.testing.assert_allclose(blocks.theta, full.theta, atol=1e-10)
    np.testing.assert_allclose(blocks.cov, full.cov, atol=1e-10)
    for lr in (full, blocks):
        mean, var = lr.q_values(x)
        np.testing.assert_allclose(mean, full.q_values(x)[0], atol=1e-10)
        np.testing.assert_allclose(var, full.q_values(x)[1], atol=1e-10)


def test_the_covariance_structure_is_checked_and_cannot_change_under_a_learner():
    with pytest.raises(ValueError, match="covariance"):
        KTDConfig(covariance="diagonal")
    assert KTDConfig.from_dict({"covariance": "per-action"}).per_action
    assert KTDConfig.from_dict({}).covariance == "full"
    learner = KTDQ(2, 3)
    learner.config = KTDConfig(gamma=0.5)
    assert learner.config.gamma == 0.5
    with pytest.raises(ValueError, match="full covariance"):
        learner.config = KTDConfig(covariance="per-action")
    state = learner.to_dict()
    state["config"]["covariance"] = "per-action"
    with pytest.raises(ValueError, match="wrong size"):
        KalmanTD.from_dict(state)
