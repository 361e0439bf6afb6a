"""The appraisal noise forms reach the learner through the runner: user keys, config checks, the shaped turns."""

from __future__ import annotations

import numpy as np
import pytest

from dm_core.agent import build_agent
from dm_core.dialogue import Dialogue
from dm_core.domain import load_domain
from dm_core.experiments.conditions import get_condition
from dm_core.experiments.config import USER_KEYS, load_study
from dm_core.experiments.episode import run_episode
from dm_core.experiments.runner import make_user, train
from dm_core.simulation.appraisal import NOISE_KEYS


class Recorder:
    """A shaper that changes nothing and notes the appraisal each transition is shaped with."""

    def __init__(self) -> None:
        self.seen: list[list[int]] = []

    def reset(self) -> None:
        self.seen.append([])

    def shape(self, reward, appraisal, *args, **kw):
        self.seen[-1].append(int(appraisal))
        return reward

    def bootstrap_advice(self, *args):
        return None


def _shaped_appraisals(params: dict, n: int = 25) -> tuple[list[list[int]], list[list[str]]]:
    """The appraisal each transition of ``n`` greedy dialogues of one fixed policy is shaped with, and the actions."""
    domain = load_domain("towninfo")
    policy = build_agent(get_condition("expert"), domain).policy
    user = make_user(domain, params, "all", np.random.default_rng([3, 1]))
    drng = np.random.default_rng([3, 2])
    rec, actions = Recorder(), []
    for _ in range(n):
        res = run_episode(Dialogue(domain, policy, rng=drng, explore=False), user, policy, rec, learn=False)
        actions.append(res.actions)
    return rec.seen, actions


def test_noise_keys_are_user_keys():
    assert set(NOISE_KEYS) <= set(USER_KEYS)


def test_a_delay_of_one_shapes_every_transition_with_the_previous_act_s_rating():
    on_time, acts = _shaped_appraisals({})
    late, late_acts = _shaped_appraisals({"delay": 1.0})
    assert acts == late_acts  # the same dialogues
    assert sum(a != 0 for d in on_time for a in d) > 40
    for base, d in zip(on_time, late):
        # the dialogue ends with the user's bye: the rating it held back for the last act is lost
        assert d == [0] + base[:-1]
    assert any(d[-1] == base[-2] != 0 for base, d in zip(on_time, late))
    assert any(base[-1] != 0 for base in on_time)


def test_training_with_the_knobs_at_their_defaults_is_the_default_run():
    domain = load_domain("towninfo")

    def rows(params):
        cond = get_condition("social")
        return [r.row() for r in train(build_agent(cond, domain), domain, cond, params, 12, [0, 11])]

    base = rows({"p_flip": 0.1})
    assert rows({"p_flip": 0.1, "delay": 0.0, "disagree": 0.0, "coverage_neg": None}) == base
    assert rows({"p_flip": 0.1, "disagree": 1.0}) != base


def _study(tmp_path, text):
    cfg = tmp_path / "s.toml"
    cfg.write_text('name = "t"\ndialogues = 4\nseeds = 1\n' + text + '\n[[conditions]]\nname = "baseline"\n')
    return load_study(str(cfg))


def test_points_are_run_one_after_another_and_crossed_with_the_grid(tmp_path):
    study = _study(tmp_path, '[user]\ncoverage = 0.5\n[grid]\nbeta = [3.0, 30.0]\n'
                             '[[points]]\n[[points]]\ndelay = 1.0\n[[points]]\ndisagree = 0.5\ncoverage_neg = 1.0\n')
    assert [s.key for s in study.settings()] == [
        "beta=3.0", "beta=3.0,delay=1.0", "beta=3.0,disagree=0.5,coverage_neg=1.0",
        "beta=30.0", "beta=30.0,delay=1.0", "beta=30.0,disagree=0.5,coverage_neg=1.0"]
    unit = study.units()[2]
    assert unit.user_params() == {**study.user, "disagree": 0.5, "coverage_neg": 1.0}
    assert unit.resolved_condition().exploration["beta"] == 3.0
    assert study.to_dict()["points"] == [{}, {"delay": 1.0}, {"disagree": 0.5, "coverage_neg": 1.0}]
    assert "points" not in _study(tmp_path, "").to_dict()  # as before: old run folders still resume


@pytest.mark.parametrize("text, match", [
    ("[user]\ndealy = 0.5", r"unknown \[user\] keys \['dealy'\]"),
    ("[grid]\ndisagre = [0.5]", r"unknown grid keys \['disagre'\]"),
    ("[[points]]\ndelay = 0.5\n[[points]]\ndelay = 0.5", "two points are the same"),
    ("[grid]\ndelay = [0.5]\n[[points]]\ndelay = 1.0", "both grid keys and point keys"),
    ("[user]\ndelay = 2.0", r"setting default: appraisal delay must be a number in \[0, 1\]"),
    ("[grid]\ndisagree = [0.0, -0.5]", r"setting disagree=-0.5: appraisal disagree must be"),
    ('[[points]]\ncoverage_neg = "most"', "appraisal coverage_neg must be"),
])
def test_noise_settings_are_checked_when_the_config_is_read(tmp_path, text, match):
    with pytest.raises(ValueError, match=match):
        _study(tmp_path, text)
