import numpy as np
import pytest

from dm_core.summary import H_STATUSES, P_STATUSES, SUMMARY_ACTIONS, UACT_TYPES, FeatureMap, SummaryState


def _state(**kw):
    base = dict(top=0.8, second=0.1, last_uact="inform", p_status="group", h_status="supported",
                requests_pending=False, turn=2)
    base.update(kw)
    return SummaryState(**base)


def test_dimensions_follow_the_action_set():
    fm = FeatureMap()
    assert fm.n_actions == len(SUMMARY_ACTIONS)
    assert 40 <= fm.n_features <= 60
    assert fm.dim == fm.n_actions * fm.n_features
    assert len(fm.feature_names) == fm.n_features
    assert fm.features(_state()).shape == (fm.n_features,)


def test_one_hot_blocks_have_exactly_one_active_entry():
    fm = FeatureMap()
    names = fm.feature_names
    for uact in UACT_TYPES:
        for p in P_STATUSES:
            for h in H_STATUSES:
                psi = fm.features(_state(last_uact=uact, p_status=p, h_status=h))
                for prefix, value in (("uact=", uact), ("p=", p), ("h=", h)):
                    idx = [i for i, n in enumerate(names) if n.startswith(prefix)]
                    assert psi[idx].sum() == 1.0
                    assert psi[names.index(prefix + value)] == 1.0


def test_rbf_peaks_at_the_nearest_centre():
    fm = FeatureMap()
    names = fm.feature_names
    psi = fm.features(_state(top=1.0, second=0.0))
    rbf = [i for i, n in enumerate(names) if n.startswith("rbf")]
    assert names[rbf[int(np.argmax(psi[rbf]))]] == "rbf(1,0)"
    assert psi[names.index("rbf(1,0)")] == pytest.approx(1.0)


def test_turn_buckets_and_requests():
    fm = FeatureMap(turn_edges=(3, 8))
    names = fm.feature_names
    assert fm.features(_state(turn=0))[names.index("turn>=0")] == 1.0
    assert fm.features(_state(turn=3))[names.index("turn>=3")] == 1.0
    assert fm.features(_state(turn=25))[names.index("turn>=8")] == 1.0
    assert fm.features(_state(requests_pending=True))[names.index("requests_pending")] == 1.0
    assert fm.features(_state(requests_pending=False))[names.index("requests_pending")] == 0.0


def test_phi_is_the_action_block_of_psi():
    fm = FeatureMap()
    s = _state()
    psi = fm.features(s)
    theta = np.arange(fm.dim, dtype=float)
    q = theta.reshape(fm.n_actions, fm.n_features) @ psi
    for a, name in enumerate(SUMMARY_ACTIONS):
        phi = fm.phi(s, name)
        assert np.array_equal(phi.reshape(fm.n_actions, fm.n_features)[a], psi)
        assert np.count_nonzero(phi) == np.count_nonzero(psi)
        assert theta @ phi == pytest.approx(q[a])


def test_round_trip():
    fm = FeatureMap(rbf_sigma=0.25, turn_edges=(2, 5, 10))
    fm2 = FeatureMap.from_dict(fm.to_dict())
    s = _state(turn=6)
    assert np.array_equal(fm.features(s), fm2.features(s))
    assert SummaryState.from_dict(s.to_dict()) == s


def test_repeated_states_give_fresh_equal_vectors_and_a_new_state_its_own():
    fm = FeatureMap()
    first = fm.features(_state())
    first[:] = -7.0
    again = fm.features(_state())
    assert again is not first and again[0] == 1.0 and np.all(again >= 0)
    other = fm.features(_state(top=0.3, turn=9))
    assert not np.array_equal(other, again)
    np.testing.assert_array_equal(fm.features(_state()), FeatureMap().features(_state()))


def test_offers_and_repeats_are_seen():
    fm = FeatureMap()
    names = fm.feature_names
    for n, name in [(0, "offers>=0"), (1, "offers>=1"), (2, "offers>=2"), (7, "offers>=3")]:
        psi = fm.features(_state(offers=n))
        assert psi[names.index(name)] == 1.0 and sum(psi[i] for i, x in enumerate(names) if x.startswith("offers")) == 1
    for n, name in [(0, "repeats>=0"), (1, "repeats>=1"), (4, "repeats>=2")]:
        assert fm.features(_state(repeats=n))[names.index(name)] == 1.0
    assert not np.array_equal(fm.features(_state(offers=1)), fm.features(_state(offers=3)))


def test_turns_are_bucketed_finely():
    fm = FeatureMap()
    buckets = {tuple(fm.features(_state(turn=t))) for t in range(16)}
    assert len(buckets) >= 6


def test_a_policy_file_from_before_the_history_features_keeps_its_layout():
    old = {"actions": list(SUMMARY_ACTIONS), "rbf_centres": [0.0, 0.5, 1.0], "rbf_sigma": 0.3,
           "turn_edges": [3, 8], "score_feature": False, "score_scale": 0.2}
    fm = FeatureMap.from_dict(old)
    assert fm.n_features == 39 and not any(n.startswith(("offers", "repeats")) for n in fm.feature_names)
    assert fm.features(_state(offers=3, repeats=2)).shape == (39,)
    new = FeatureMap()
    assert FeatureMap.from_dict(new.to_dict()).feature_names == new.feature_names


def test_an_unknown_feature_map_version_is_refused():
    with pytest.raises(ValueError, match="feature map"):
        FeatureMap.from_dict({**FeatureMap().to_dict(), "version": 99})


@pytest.mark.parametrize("group", ["turn_edges", "offer_edges", "repeat_edges"])
def test_bucket_edges_must_increase(group):
    with pytest.raises(ValueError, match=group):
        FeatureMap(**{group: (4, 2)})
    with pytest.raises(ValueError, match=group):
        FeatureMap(**{group: (2, 2)})
