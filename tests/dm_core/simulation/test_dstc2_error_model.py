"""The DSTC2-like error model: 1–5 hypotheses, a left-over mass, top wrong at rate e; chosen by name."""

from __future__ import annotations

import numpy as np
import pytest

from dm_core.simulation import DSTC2ErrorModel, ErrorModel, UserSimulator, make_error_model

ACT = "inform(area=north,food=chinese)"


def test_lists_have_one_to_five_entries_best_first_and_five_leave_mass_over(towninfo):
    em = DSTC2ErrorModel(towninfo, 0.3, 3, np.random.default_rng(0))
    lists = [em.corrupt(ACT) for _ in range(3000)]
    lengths = {len(x) for x in lists}
    assert lengths <= set(range(1, 6)) and {1, 5} <= lengths
    for x in lists:
        scores = [s for _, s in x]
        assert scores == sorted(scores, reverse=True) and sum(scores) <= 1.0 + 1e-9
        assert len({h for h, _ in x}) == len(x)
    wrong_top = np.mean([x[0][0] != ACT for x in lists])
    assert abs(wrong_top - 0.3) < 0.03
    assert all(x[0][1] == 1.0 for x in lists if len(x) == 1)  # as DSTC2's SLU: one entry scores 1, right or wrong
    assert all(sum(s for _, s in x) < 1.0 for x in lists if len(x) == 5)  # cut from a longer list: mass left over


def test_its_scores_tell_right_from_wrong_less_than_the_beta_model(towninfo):
    def gap(em):
        lists = [em.corrupt(ACT) for _ in range(4000)]
        right = [x[0][1] for x in lists if x[0][0] == ACT]
        wrong = [x[0][1] for x in lists if x[0][0] != ACT]
        return np.mean(right) - np.mean(wrong)
    assert gap(DSTC2ErrorModel(towninfo, 0.3, 3, np.random.default_rng(1))) < \
        gap(ErrorModel(towninfo, 0.3, 3, np.random.default_rng(1))) / 2


def test_a_perfect_channel_and_selection_by_name(towninfo):
    assert DSTC2ErrorModel(towninfo, 0.0, 3, np.random.default_rng(0)).corrupt(ACT) == [(ACT, 1.0)]
    assert type(make_error_model(None, towninfo, 0.1, 3, np.random.default_rng(0))) is ErrorModel
    assert type(make_error_model("dstc2", towninfo, 0.1, 3, np.random.default_rng(0))) is DSTC2ErrorModel
    with pytest.raises(KeyError, match="unknown error model"):
        make_error_model("telepathy", towninfo, 0.1, 3, np.random.default_rng(0))
    sim = UserSimulator(towninfo, error_model="dstc2", user="dstc2-caller", rng=0)
    assert isinstance(sim.errors, DSTC2ErrorModel) and sim.user.behaviour.name == "dstc2-caller"
