"""The error model: the top hypothesis is wrong at the error rate, and scores carry information."""

from __future__ import annotations

import numpy as np
import pytest

from dm_core.acts import canonical, parse
from dm_core.simulation import ErrorModel

ACTS = ["inform(type=restaurant,food=chinese)", "request(phone)|request(addr)", "affirm()",
        "negate(area=north)", "inform(area=dontcare,pricerange=cheap)", "bye()"]


def _stats(domain, e, n, trials=3000, seed=0):
    em = ErrorModel(domain, e, n, np.random.default_rng(seed))
    wrong, right_scores, wrong_scores, top_right, top_wrong = 0, [], [], [], []
    for i in range(trials):
        true = ACTS[i % len(ACTS)]
        nbest = em.corrupt(true)
        assert [s for _, s in nbest] == sorted((s for _, s in nbest), reverse=True)
        assert 0 < sum(s for _, s in nbest) <= 1 + 1e-9
        assert len({h for h, _ in nbest}) == len(nbest) <= n
        top, score = nbest[0]
        wrong += top != true
        (top_right if top == true else top_wrong).append(score)
        for h, s in nbest:
            (right_scores if h == true else wrong_scores).append(s)
    return wrong / trials, right_scores, wrong_scores, top_right, top_wrong


def test_no_errors_gives_the_true_act_with_score_one(towninfo):
    em = ErrorModel(towninfo, 0.0, 3, np.random.default_rng(0))
    assert em.corrupt("inform(food=chinese,type=restaurant)") == [("inform(type=restaurant,food=chinese)", 1.0)]


@pytest.mark.parametrize("n", [1, 3])
def test_the_top_hypothesis_error_rate_tracks_e(towninfo, n):
    rates = [_stats(towninfo, e, n)[0] for e in (0.15, 0.3, 0.45)]
    for e, r in zip((0.15, 0.3, 0.45), rates):
        assert abs(r - e) < 0.04
    assert rates[0] < rates[1] < rates[2]


def test_correct_hypotheses_score_higher(towninfo):
    _, right, wrong, top_right, top_wrong = _stats(towninfo, 0.3, 3)
    assert np.mean(right) > np.mean(wrong) + 0.2
    assert np.mean(top_right) > np.mean(top_wrong) + 0.2


def test_a_longer_list_more_often_holds_the_true_act(towninfo):
    def held(n):
        em = ErrorModel(towninfo, 0.45, n, np.random.default_rng(1))
        return np.mean([ACTS[0] in dict(em.corrupt(ACTS[0])) for _ in range(1000)])
    assert held(3) > held(1) + 0.2


def test_confusions_are_well_formed_and_differ_from_the_true_act(towninfo, camrest):
    for domain in (towninfo, camrest):
        em = ErrorModel(domain, 1.0, 1, np.random.default_rng(2))
        for i in range(600):
            true = ACTS[i % len(ACTS)] if domain is towninfo else "inform(food=italian,area=centre)"
            hyp = em.confuse(true)
            assert hyp != true and canonical(hyp) == hyp
            for act in parse(hyp):
                for slot, value in act.pairs():
                    assert domain.is_value(slot, value), hyp


def test_confusions_change_type_slot_and_value_in_roughly_the_stated_proportions(towninfo):
    em = ErrorModel(towninfo, 1.0, 1, np.random.default_rng(3))
    true = parse("inform(food=chinese)")[0]
    kinds = {"type": 0, "slot": 0, "value": 0}
    for _ in range(2000):
        hyp = parse(em.confuse(str(true)))[0]
        if hyp.type != true.type:
            kinds["type"] += 1
        elif hyp.slots() != true.slots():
            kinds["slot"] += 1
        else:
            kinds["value"] += 1
    assert abs(kinds["type"] / 2000 - 0.2) < 0.04
    assert abs(kinds["slot"] / 2000 - 0.3) < 0.04
    assert abs(kinds["value"] / 2000 - 0.5) < 0.04


def test_the_error_model_is_deterministic_per_seed(towninfo):
    a = [ErrorModel(towninfo, 0.3, 3, np.random.default_rng(9)).corrupt(x) for x in ACTS]
    b = [ErrorModel(towninfo, 0.3, 3, np.random.default_rng(9)).corrupt(x) for x in ACTS]
    assert a == b


def test_bad_settings_are_refused(towninfo, rng):
    with pytest.raises(ValueError):
        ErrorModel(towninfo, 1.5, 3, rng)
    with pytest.raises(ValueError):
        ErrorModel(towninfo, 0.1, 0, rng)
