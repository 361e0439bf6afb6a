"""A trial arm picks its summary action set and scratch mode by name, and its sessions run on them: the arm's
turns carry that set's mask and actions, and a starting policy trained on another set is refused."""

from __future__ import annotations

import pytest

from dm_core.agent import build_agent
from dm_core.domain import load_domain
from dm_core.experiments.conditions import Condition
from dm_core.policy import save_policy
from dm_core.summary import get_action_set
from server import engine
from server.trial import DEFAULT_TRIAL, TrialConfigError, load_trial
from server_helpers import ADMIN, say, start

TRIAL = """trial_id = "action-sets"
name = "action sets"
[[conditions]]
name = "masked"
[[conditions]]
name = "scratch"
scratch = true
[[scenarios]]
id = "s1"
goal_text = "Find a cheap Chinese restaurant and ask for its phone number."
constraints = { type = "restaurant", food = "chinese", pricerange = "cheap" }
requests = ["phone"]
"""


def test_a_scratch_arm_runs_its_sessions_without_masks_and_the_default_arm_with_them(make_client, tmp_path):
    path = tmp_path / "t.toml"
    path.write_text(TRIAL, encoding="utf-8")
    client = make_client(trial=str(path))
    masks = {}
    for name in ("masked", "scratch"):
        sid = start(client, condition=name)["session_id"]
        for i, acts in enumerate(["inform(type=restaurant,food=chinese)", "inform(pricerange=cheap)"]):
            reply = say(client, sid, f"{name}-{i}", acts=acts)
            if reply.status_code == 409 and name == "scratch":  # bye is open from scratch: a new session's random
                break                                             # seed may have the untrained policy close at once
            assert reply.status_code == 200
        log = client.get(f"/api/v1/admin/sessions/{sid}", headers=ADMIN).json()
        assert log["turns"][1:], "the arm answered no turn"
        if len(log["turns"]) < 3:
            assert log["turns"][-1]["system_act"] == "bye()"
        masks[name] = [[c["allowed"] for c in t["candidates"]] for t in log["turns"][1:]]
    assert all(all(m) for m in masks["scratch"])  # every action open, bye included
    assert not any(all(m) for m in masks["masked"])


def test_an_arm_on_the_pydial_set_builds_a_pydial_agent_and_a_starting_file_of_another_set_is_refused(tmp_path):
    path = tmp_path / "t.toml"
    path.write_text('trial_id = "p"\nname = "p"\n[[conditions]]\nname = "pd"\naction_set = "pydial"\n'
                    '[[conditions]]\nname = "bad"\naction_set = "pydial"\nstart_policy = "towninfo-baseline.json"\n',
                    encoding="utf-8")
    cfg, base = load_trial(path)
    domain = load_domain("towninfo")
    pd, bad = cfg.conditions
    assert engine.start_agent(pd, domain, base).policy.action_set == get_action_set("pydial", domain)
    with pytest.raises(ValueError, match="action set"):
        engine.start_policy(bad, domain, base)


def test_an_arm_can_learn_with_a_per_action_covariance_but_not_from_a_file_of_the_other_covariance(tmp_path):
    domain = load_domain("towninfo")
    for cov in ("full", "per-action"):
        save_policy(build_agent(Condition(name=cov, ktd={"covariance": cov}), domain).policy, tmp_path / f"{cov}.json")
    path = tmp_path / "t.toml"
    path.write_text('trial_id = "c"\nname = "c"\n[[conditions]]\nname = "blocks"\nktd = { covariance = "per-action" }\n'
                    '[[conditions]]\nname = "bad"\nstart_policy = "full.json"\nktd = { covariance = "per-action" }\n'
                    '[[conditions]]\nname = "worse"\nstart_policy = "per-action.json"\nktd = { covariance = "full" }\n'
                    '[[conditions]]\nname = "kept"\nstart_policy = "per-action.json"\n', encoding="utf-8")
    cfg, base = load_trial(path)
    blocks, bad, worse, kept = cfg.conditions
    learner = engine.start_agent(blocks, domain, base).policy.learner
    assert learner.config.per_action and learner.chol.shape == (learner.n_actions, learner.n_features,
                                                                 learner.n_features)
    with pytest.raises(ValueError, match="condition bad: .*full covariance"):
        engine.start_policy(bad, domain, base)
    with pytest.raises(ValueError, match="condition worse: .*per-action covariance"):
        engine.start_policy(worse, domain, base)
    assert engine.start_policy(kept, domain, base).learner.config.per_action


def test_the_shipped_starting_policies_keep_a_per_action_covariance_as_docs_server_says():
    cfg, base = load_trial(DEFAULT_TRIAL)
    domain = load_domain(cfg.domain)
    for cond in cfg.conditions:
        assert engine.start_policy(cond, domain, base).learner.config.per_action, cond.name


def test_an_unknown_action_set_is_refused_when_the_trial_is_read(tmp_path):
    path = tmp_path / "t.toml"
    path.write_text('trial_id = "u"\nname = "u"\n[[conditions]]\nname = "a"\naction_set = "nope"\n', encoding="utf-8")
    with pytest.raises(TrialConfigError, match="nope"):
        load_trial(path)
