"""build_agent: every shipped condition builds the agent docs/learning.md names, and C acts on Q + Φ̂."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from dm_core.agent import LEARNERS, build_agent
from dm_core.experiments.conditions import CONDITIONS, get_condition
from dm_core.experiments.runner import train
from dm_core.policy import ExpertPolicy, RandomPolicy
from dm_core.policy.ktd import KTDQ, KTDSARSA
from dm_core.shaping import AdviceShaper

DOC = Path(__file__).resolve().parents[2] / "docs" / "learning.md"
LEARNER_CLASS = {"ktdq": KTDQ, "ktdsarsa": KTDSARSA}


def documented_conditions() -> dict[str, dict[str, str]]:
    """The rows of docs/learning.md's table of shipped conditions."""
    text = DOC.read_text()
    table = text[text.index("| condition | learner | shaping |"):].split("\n\n")[0].splitlines()
    cols = [c.strip() for c in table[0].strip("|").split("|")]
    return {r["condition"]: r for r in (dict(zip(cols, (c.strip() for c in line.strip("|").split("|"))))
                                        for line in table[2:])}


def test_the_docs_list_every_shipped_condition():
    assert sorted(documented_conditions()) == sorted(CONDITIONS)


@pytest.mark.parametrize("name", sorted(CONDITIONS))
def test_every_shipped_condition_builds_the_agent_its_docs_name(towninfo, name):
    doc = documented_conditions()[name]
    cond = get_condition(name)
    agent = build_agent(cond, towninfo)
    policy, shaper = agent.policy, agent.shaper
    if doc["learner"] in LEARNER_CLASS:
        assert type(policy.learner) is LEARNER_CLASS[doc["learner"]]
        assert agent.learns
        assert policy.feature_map.score_feature == (doc["appraisal score in the state"] == "yes")
        assert (policy.advisor is not None) == (doc["advisor"] == "yes")
        if policy.advisor is not None:
            assert policy.advisor is shaper
    else:
        assert type(policy) is {"expert": ExpertPolicy, "random": RandomPolicy}[doc["learner"]]
        assert not agent.learns and doc["appraisal score in the state"] == "no" and doc["advisor"] == "no"
    variant = re.match(r"\w+", doc["shaping"]).group(0)
    if variant == "none":
        assert shaper is None
    else:
        assert shaper.variant == variant
        if type(shaper).needs_gamma:
            assert shaper.gamma == policy.learner.config.gamma
        assert getattr(shaper, "keep_terminal", False) == ("terminal potential kept" in doc["shaping"])
    assert cond.cues == doc["cues"]
    assert cond.learns == LEARNERS[cond.learner].learns


def test_the_advice_condition_acts_and_bootstraps_on_q_plus_the_fitted_advice(towninfo):
    cond = get_condition("social-advice")
    agent = build_agent(cond, towninfo)
    assert isinstance(agent.shaper, AdviceShaper) and agent.policy.advisor is agent.shaper
    train(agent, towninfo, cond, {"error_rate": 0.15, "nbest": 3}, 5, [3])
    assert np.abs(agent.shaper.regressor.theta).max() > 0  # the advice was fitted to the appraisals
    from dm_core.dialogue import Dialogue

    dlg = Dialogue(towninfo, agent.policy, rng=np.random.default_rng(0), explore=False)
    dlg.start()
    state, mask = dlg.observe(acts=[("inform(food=chinese)", 1.0)])
    psi = agent.policy.feature_map.features(state)
    q = agent.policy.learner.q_values(psi)[0] + agent.shaper.advice(psi)
    decision = agent.policy.choose(state, mask, np.random.default_rng(0), explore=False)
    assert [c["q"] for c in decision.candidates] == pytest.approx(q.tolist())
    assert decision.index == int(np.flatnonzero(mask)[np.argmax(q[mask])])


def test_an_unknown_learner_or_shaping_is_refused_by_name(towninfo):
    with pytest.raises(ValueError, match="unknown learner 'dqn'"):
        build_agent(get_condition("baseline", learner="dqn"), towninfo)
    with pytest.raises(ValueError, match="unknown shaping variant 'magic'"):
        build_agent(get_condition("baseline", shaping="magic"), towninfo)


def test_a_saved_advised_policy_chooses_as_it_did(towninfo, tmp_path):
    from dm_core.dialogue import Dialogue
    from dm_core.policy import load_policy, save_policy

    cond = get_condition("social-advice")
    agent = build_agent(cond, towninfo)
    train(agent, towninfo, cond, {"error_rate": 0.15, "nbest": 3}, 5, [4])
    save_policy(agent.policy, tmp_path / "c.json")
    loaded = load_policy(str(tmp_path / "c.json"), towninfo)
    dlg = Dialogue(towninfo, agent.policy, rng=np.random.default_rng(0), explore=False)
    dlg.start()
    state, mask = dlg.observe(acts=[("inform(food=chinese)", 1.0)])
    a, b = (p.choose(state, mask, np.random.default_rng(0), explore=False) for p in (agent.policy, loaded))
    assert a.to_dict() == b.to_dict() and loaded.advisor.to_dict() == agent.shaper.to_dict()
