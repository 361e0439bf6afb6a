"""A study trains on one simulated user and tests on others; the transfer table reads the per-user tests."""

from __future__ import annotations

import csv

import pytest

from dm_core.experiments.config import load_study
from dm_core.experiments.runner import run_study
from dm_core.experiments.transfer import transfer_markdown

CONFIG = """
name = "tiny-transfer"
dialogues = 4
seeds = 2
block = 2
checkpoints = [4]
[user]
error_rate = 0.15
error_model = "dstc2"
[grid]
user = ["socialdm", "act-checker"]
[test]
every = 4
dialogues = 2
users = ["socialdm", "act-checker", "dstc2-caller"]
[[conditions]]
name = "expert"
"""


def test_train_on_one_user_test_on_others(tmp_path):
    cfg = tmp_path / "t.toml"
    cfg.write_text(CONFIG)
    study = load_study(str(cfg))
    assert study.test_users == ["socialdm", "act-checker", "dstc2-caller"]
    assert study.units()[0].user_params()["error_model"] == "dstc2"
    out = tmp_path / "out"
    run_study(study, out, workers=1, progress=False)
    units = out / "units"
    for trained in ("socialdm", "act-checker"):
        for tested in study.test_users:
            with (units / f"expert__user{trained}__s0.test.{tested}.csv").open() as f:
                assert [int(r["dialogue"]) for r in csv.DictReader(f)] == [4]  # the reported checkpoint only
    same = units / "expert__useract-checker__s1"
    assert same.with_suffix(".test.act-checker.csv").read_text().splitlines()[1] == \
        same.with_suffix(".test.csv").read_text().splitlines()[-1]  # the trained-on user: its own test rows
    table = transfer_markdown(study, out)
    assert "| trained with \\ tested on | socialdm | act-checker | dstc2-caller |" in table
    assert table.count("\n| socialdm |") == 1 and table.count("\n| act-checker |") == 1


@pytest.mark.parametrize("line, match", [('user = "nobody"', "unknown simulated user"),
                                         ('error_model = "telepathy"', "unknown error model")])
def test_unknown_user_or_error_model_is_refused(tmp_path, line, match):
    cfg = tmp_path / "t.toml"
    cfg.write_text(CONFIG.replace('error_model = "dstc2"', line))
    with pytest.raises((KeyError, ValueError), match=match):
        load_study(str(cfg))
