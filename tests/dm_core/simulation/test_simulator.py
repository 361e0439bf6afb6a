"""UserSimulator bundles the user and the error model; rewards; profiles."""

from __future__ import annotations

import json

import numpy as np
import pytest
from sim_helpers import offer_act

from dm_core.acts import canonical
from dm_core.simulation import (
    TASK_REWARD, AppraisalConfig, SimReply, UserProfile, UserSimulator, load_profiles, task_reward,
)


def _dialogue(sim: UserSimulator) -> list[SimReply]:
    goal = sim.reset()
    venues = sim.domain.db.query(goal.constraint_sets()[-1])
    out = [sim.reply("hello()"), sim.reply("request(area)")]
    if venues:
        out.append(sim.reply(offer_act(venues[0], goal.requests)))
    out.append(sim.reply("bye()"))
    return out


def test_reply_carries_the_true_act_an_nbest_a_rating_and_the_end(towninfo):
    sim = UserSimulator(towninfo, error_rate=0.3, nbest=3, rng=np.random.default_rng(0))
    for _ in range(20):
        replies = _dialogue(sim)
        for r in replies:
            assert canonical(r.true_act) == r.true_act
            assert 1 <= len(r.nbest) <= 3 and sum(s for _, s in r.nbest) <= 1 + 1e-9
            assert r.appraisal in (-1, 0, 1)
        assert replies[-1].finished and replies[-1].true_act == "bye()"
        assert not replies[0].finished


def test_the_simulator_is_deterministic_per_seed_and_accepts_an_int_seed(camrest):
    def run(rng):
        sim = UserSimulator(camrest, profile="impatient", error_rate=0.2, rng=rng, p_flip=0.1)
        return [(r.true_act, r.nbest, r.appraisal) for _ in range(5) for r in _dialogue(sim)]
    assert run(np.random.default_rng(4)) == run(np.random.default_rng(4)) == run(4)
    assert run(4) != run(5)


def test_goals_do_not_depend_on_the_error_or_appraisal_settings(towninfo):
    def goals(**kw):
        sim = UserSimulator(towninfo, rng=np.random.default_rng(6), **kw)
        out = []
        for _ in range(10):
            _dialogue(sim)
            out.append(sim.goal.to_dict())
        return out
    assert goals(error_rate=0.0) == goals(error_rate=0.45, nbest=5) == goals(p_flip=0.3, coverage=0.5, cues="neg")


def test_appraisal_settings_reach_the_user(towninfo):
    sim = UserSimulator(towninfo, rng=1, appraisal=AppraisalConfig(coverage=0.0))
    assert all(r.appraisal == 0 for _ in range(10) for r in _dialogue(sim))
    sim = UserSimulator(towninfo, rng=1, appraisal={"cues": "pos"})
    assert all(r.appraisal >= 0 for _ in range(10) for r in _dialogue(sim))
    with pytest.raises(TypeError):
        UserSimulator(towninfo)


def test_set_profile_and_success(towninfo):
    sim = UserSimulator("towninfo", rng=2, error_rate=0.0)
    sim.set_profile("impatient")
    assert sim.profile.name == "impatient"
    goal = sim.reset()
    venues = towninfo.db.query(goal.constraint_sets()[-1])
    sim.reply("hello()")
    if not goal.matched(towninfo):
        sim.reply("inform(name=none)")
    sim.reply(offer_act(venues[0], goal.requests))
    assert sim.success()


def test_task_reward():
    assert TASK_REWARD == {"turn": -1, "success": 20}
    assert task_reward(7, True) == 13
    assert task_reward(7, False) == -7


def test_shipped_profiles_and_validation(tmp_path):
    profiles = load_profiles()
    assert {"average", "impatient"} <= set(profiles)
    avg, imp = profiles["average"], profiles["impatient"]
    assert imp.patience < avg.patience
    mean = lambda p: sum((i + 1) * w for i, w in enumerate(p.acts_per_turn))  # noqa: E731
    assert mean(imp) > mean(avg)
    assert imp.cue_weights.get("explicit_confirm", 0) > 0 and imp.cue_weights.get("long_dialogue", 0) > 0
    assert UserProfile.from_dict(imp.to_dict()) == imp
    with pytest.raises(ValueError):
        UserProfile("bad", acts_per_turn=(0.5, 0.2))
    f = tmp_path / "profiles.json"
    f.write_text(json.dumps({"chatty": {"patience": 9, "acts_per_turn": [0, 0, 1]}}))
    assert load_profiles(f)["chatty"].patience == 9
