import json

import numpy as np
import pytest

from dm_core.shaping import make_shaper, shaper_from_dict


def episode(rng, k=4, n=6, n_actions=3):
    feats = [rng.normal(size=k) for _ in range(n)]
    acts = [int(a) for a in rng.integers(n_actions, size=n)]
    psis = [int(p) for p in rng.choice([-1, 0, 1], size=n)]
    rewards = [-1.0] * (n - 1) + [19.0]
    return feats, acts, psis, rewards


def run(shaper, ep):
    feats, acts, psis, rewards = ep
    n = len(feats)
    out = []
    for t in range(n):
        terminal = t == n - 1
        out.append(shaper.shape(rewards[t], psis[t], feats[t], None if terminal else feats[t + 1], terminal,
                                acts[t], None if terminal else acts[t + 1]))
    return np.array(out)


def test_none_and_naive(rng):
    assert make_shaper("none").shape(-1.0, 1, None, None, False, 0, 1) == -1.0
    naive = make_shaper("naive", lam=0.5)
    assert naive.shape(-1.0, 1) == -0.5 and naive.shape(-1.0, -1) == -1.5 and naive.shape(-1.0, 0) == -1.0
    with pytest.raises(ValueError):
        naive.shape(-1.0, float("nan"))


def test_cumulative_sums_to_zero_with_gamma_one(rng):
    shaper = make_shaper("cumulative", lam=1.5, gamma=1.0)
    for _ in range(5):
        ep = episode(rng)
        shaper.reset()
        shaped = run(shaper, ep)
        assert abs((shaped - np.array(ep[3])).sum()) < 1e-12
        # each non-terminal step brings the appraisal in as an interim reward
        np.testing.assert_allclose((shaped - np.array(ep[3]))[:-1], 1.5 * np.array(ep[2][:-1]))


def test_cumulative_keep_terminal_leaves_the_social_score_in_the_return(rng):
    shaper = make_shaper("cumulative", lam=2.0, gamma=1.0, keep_terminal=True)
    ep = episode(rng)
    shaped = run(shaper, ep)
    assert shaper.score == sum(ep[2])
    assert abs((shaped - np.array(ep[3])).sum() - 2.0 * sum(ep[2])) < 1e-12


def test_cumulative_with_discount_follows_the_potential_formula():
    shaper = make_shaper("cumulative", lam=1.0, gamma=0.9)
    assert shaper.shape(-1.0, 1) == pytest.approx(-1.0 + 0.9 * 1.0 - 0.0)
    assert shaper.shape(-1.0, 1) == pytest.approx(-1.0 + 0.9 * 2.0 - 1.0)
    assert shaper.shape(19.0, -1, terminal=True) == pytest.approx(19.0 + 0.0 - 2.0)
    shaper.reset()
    assert shaper.score == 0.0


def test_learned_potential_telescopes_and_fits_the_appraisals(rng):
    shaper = make_shaper("learned", lam=2.0, gamma=1.0, prior_var=1.0, obs_noise=1.0)
    rows, targets = [], []
    for _ in range(4):
        ep = episode(rng)
        shaper.reset()
        phi0 = shaper.potential(ep[0][0]) if shaper.regressor is not None else 0.0
        shaped = run(shaper, ep)
        assert abs((shaped - np.array(ep[3])).sum() + phi0) < 1e-12
        for x, p in zip(ep[0], ep[2]):
            if p != 0:
                rows.append(x)
                targets.append(p)
    h, y = np.array(rows), np.array(targets)
    w = np.linalg.solve(h.T @ h + np.eye(h.shape[1]), h.T @ y)
    x = rng.normal(size=4)
    assert shaper.potential(x) == pytest.approx(2.0 * w @ x, abs=1e-9)
    assert shaper.n_features == 4


def test_learned_potential_is_zero_at_the_end_and_survives_reset(rng):
    shaper = make_shaper("learned", lam=1.0, gamma=0.95, n_features=3)
    x = np.array([1.0, 0.0, 0.0])
    for _ in range(30):
        shaper.reset()
        shaper.shape(-1.0, 1, x, x, False, 0, 0)
    phi = shaper.potential(x)
    assert phi > 0.9
    shaper.reset()
    assert shaper.potential(x) == phi
    assert shaper.shape(-1.0, 0, x, None, True, 0, None) == pytest.approx(-1.0 - phi)


def test_advice_uses_state_action_potentials(rng):
    shaper = make_shaper("advice", lam=1.0, gamma=1.0, n_actions=3, n_features=2, prior_var=100.0)
    x = np.array([1.0, 0.0])
    for _ in range(200):
        shaper.reset()
        shaper.shape(-1.0, 1, x, None, True, 2, None)
        shaper.shape(-1.0, -1, x, None, True, 0, None)
    adv = shaper.advice(x)
    np.testing.assert_allclose(adv, [-1.0, 0.0, 1.0], atol=0.02)
    shaper.reset()
    assert shaper.shape(0.0, 0, x, x, False, 1, 2) == pytest.approx(adv[2] - adv[1])
    with pytest.raises(ValueError):
        shaper.shape(0.0, 0, x, x, False, 1, None)
    ep = episode(rng, k=2)
    shaper.reset()
    first = shaper.advice(ep[0][0])[ep[1][0]]
    shaped = run(shaper, ep)
    assert abs((shaped - np.array(ep[3])).sum() + first) < 1e-12


@pytest.mark.parametrize("variant,params", [
    ("none", {}), ("naive", {"lam": 0.5}), ("cumulative", {"lam": 1.0, "keep_terminal": True}),
    ("learned", {"lam": 1.0, "eta": 1e-3}), ("advice", {"lam": 1.0, "n_actions": 3}),
])
def test_dict_round_trip_continues_identically(variant, params, rng):
    shaper = make_shaper(variant, **params)
    feats, acts, psis, rewards = episode(rng)
    for t in range(3):
        shaper.shape(rewards[t], psis[t], feats[t], feats[t + 1], False, acts[t], acts[t + 1])
    copy = shaper_from_dict(json.loads(json.dumps(shaper.to_dict())))
    assert copy.to_dict() == shaper.to_dict()
    a, b = (s.shape(rewards[3], psis[3], feats[3], feats[4], False, acts[3], acts[4]) for s in (shaper, copy))
    assert isinstance(a, float) and a == b
    assert copy.to_dict() == shaper.to_dict()


def test_unknown_variant_or_parameter():
    with pytest.raises(ValueError):
        make_shaper("magic")
    with pytest.raises(ValueError):
        make_shaper("naive", lambda_=1.0)
    with pytest.raises(ValueError):
        shaper_from_dict({"variant": "magic"})


def test_only_the_potential_based_conditions_are_policy_invariant():
    from dm_core.experiments.conditions import CONDITIONS

    invariant = {name for name, c in CONDITIONS.items() if c.policy_invariant}
    assert {"baseline", "social", "social-pos", "social-neg", "social-learned", "social-advice"} <= invariant
    assert "social-naive" not in invariant and "social-keep" not in invariant  # r + λψ; Φ kept at the end
