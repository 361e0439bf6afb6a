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
    assert 30 <= fm.n_features <= 40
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
