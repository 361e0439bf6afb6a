"""``socialdm simulate`` and ``train`` take the simulated user and the error model by name."""

from __future__ import annotations

import json

import pytest

from dm_core.cli import main


def test_simulate_with_a_named_user_and_error_model(capsys):
    assert main(["simulate", "--dialogues", "3", "--user", "act-checker", "--error-model", "dstc2", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["user"] == "act-checker" and out["error_model"] == "dstc2" and out["dialogues"] == 3


def test_train_records_the_user_and_error_model(tmp_path, capsys):
    path = tmp_path / "p.json"
    assert main(["train", "--dialogues", "2", "--user", "dstc2-caller", "--error-model", "dstc2",
                 "--out", str(path), "--json"]) == 0
    meta = json.loads(path.read_text())["meta"]
    assert meta["user"] == "dstc2-caller" and meta["error_model"] == "dstc2"
    assert "--user dstc2-caller --error-model dstc2" in meta["command"]


def test_train_with_the_per_action_covariance_saves_a_policy_that_keeps_it(tmp_path, capsys):
    from dm_core.domain import load_domain
    from dm_core.policy import load_policy

    path = tmp_path / "p.json"
    assert main(["train", "--dialogues", "2", "--covariance", "per-action", "--out", str(path), "--json"]) == 0
    meta = json.loads(path.read_text())["meta"]
    assert meta["condition"]["ktd"] == {"covariance": "per-action"} and "--covariance per-action" in meta["command"]
    learner = load_policy(path, load_domain("towninfo")).learner
    assert learner.config.per_action and learner.chol.ndim == 3 and learner.n_updates > 0


def test_an_unknown_user_is_refused():
    with pytest.raises(KeyError, match="unknown simulated user"):
        main(["simulate", "--dialogues", "1", "--user", "nobody"])


def test_train_and_simulate_take_the_appraisal_noise_forms(tmp_path, capsys):
    path = tmp_path / "p.json"
    assert main(["train", "--condition", "social", "--dialogues", "2", "--delay", "1", "--disagree", "0.5",
                 "--coverage-neg", "0.9", "--out", str(path), "--json"]) == 0
    meta = json.loads(path.read_text())["meta"]
    assert meta["appraisal_noise"] == {"coverage_neg": 0.9, "delay": 1.0, "disagree": 0.5}
    assert "--coverage-neg 0.9 --delay 1.0 --disagree 0.5" in meta["command"]
    capsys.readouterr()

    def simulate(*extra):
        assert main(["simulate", "--dialogues", "5", "--json", *extra]) == 0
        return json.loads(capsys.readouterr().out)
    assert "delay" not in simulate()
    silent = simulate("--coverage", "0")
    assert silent["coverage"] == 0.0 and silent["appraisals_pos_per_dialogue"] == silent["appraisals_neg_per_dialogue"] == 0
    with pytest.raises(ValueError, match=r"appraisal delay must be a number in \[0, 1\]"):
        main(["simulate", "--dialogues", "1", "--delay", "2"])
