import csv
import json

import pytest

from dm_core.experiments.config import load_study
from dm_core.experiments.runner import run_study

CONFIG = """
name = "tiny"
dialogues = 8
seeds = 2
block = 4
checkpoints = [4, 8]
compare_to = "baseline"
[user]
error_rate = 0.15
nbest = 3
[test]
every = 4
dialogues = 3
[[conditions]]
name = "baseline"
[[conditions]]
name = "social"
"""


@pytest.fixture
def study(tmp_path):
    cfg = tmp_path / "tiny.toml"
    cfg.write_text(CONFIG)
    return load_study(str(cfg))


def _rows(path):
    with path.open() as f:
        return list(csv.DictReader(f))


def test_a_study_writes_its_outputs_and_resumes(study, tmp_path):
    out = tmp_path / "out"
    summary = run_study(study, out, workers=1, progress=False)
    text = summary.read_text()
    assert "| baseline | 2 |" in text and "| social | 2 |" in text and "n is too small" in text
    finals = [[float(r["test_return"]) for r in _rows(out / "units" / f"social__default__s{s}.test.csv")][-1]
              for s in (0, 1)]
    assert f"| social | 8 | {sum(finals) / 2:.2f} | " in text  # the greedy task return at the last checkpoint
    assert (out / "curves_default.png").stat().st_size > 1000
    rows = _rows(out / "dialogues.csv")
    assert len(rows) == 2 * 2 * 8
    record = json.loads((out / "study.json").read_text())
    assert record["study"]["seeds"] == 2 and record["code_version"]
    unit = out / "units" / "social__default__s1.csv"
    before = unit.read_text()
    stamp = (out / "units" / "baseline__default__s0.json").stat().st_mtime_ns
    (out / "units" / "social__default__s1.json").unlink()  # as if interrupted before this run finished
    run_study(study, out, workers=1, progress=False)
    assert (out / "units" / "baseline__default__s0.json").stat().st_mtime_ns == stamp  # finished runs are kept
    assert unit.read_text() == before  # the rerun is identical: every stream is seeded
    test_rows = _rows(out / "units" / "social__default__s1.test.csv")
    assert [int(r["dialogue"]) for r in test_rows] == [0, 4, 8]


def test_a_different_config_is_not_mixed_into_old_results(study, tmp_path):
    out = tmp_path / "out"
    run_study(study, out, workers=1, progress=False)
    study.dialogues = 6
    with pytest.raises(SystemExit, match="different config"):
        run_study(study, out, workers=1, progress=False)


def test_a_study_resumes_from_another_checkout_of_its_config(study, tmp_path):
    out = tmp_path / "out"
    run_study(study, out, workers=1, progress=False)
    (out / "units" / "social__default__s1.json").unlink()
    elsewhere = tmp_path / "clone" / "tiny.toml"  # the same config read from another clone or machine
    elsewhere.parent.mkdir()
    elsewhere.write_text(CONFIG)
    run_study(load_study(str(elsewhere)), out, workers=1, progress=False)
    assert (out / "units" / "social__default__s1.json").exists()
    meta = json.loads((out / "units" / "social__default__s1.json").read_text())
    assert meta["code_version"] == json.loads((out / "study.json").read_text())["code_version"]  # each unit says its code
    summary = (out / "summary.md").read_text()
    assert f"units run on {meta['code_version']} (4)" in summary  # the report says which code ran the units


def test_a_verdict_rule_added_to_a_finished_studys_config_reuses_its_runs(study, tmp_path):
    out = tmp_path / "out"
    run_study(study, out, workers=1, progress=False)
    before = {p.name: p.stat().st_mtime_ns for p in (out / "units").iterdir()}
    study.verdict = {"primary": [4, 8], "margin": 2.0}  # report-only: how the protocol reads the runs
    run_study(study, out, workers=1, progress=False)
    assert {p.name: p.stat().st_mtime_ns for p in (out / "units").iterdir()} == before


def test_a_switch_study_reports_its_objective_with_the_study_lambda(tmp_path):
    cfg = tmp_path / "sw.toml"
    cfg.write_text(CONFIG.replace('name = "tiny"', 'name = "sw"\nobjective_lam = 2.0').replace("seeds = 2", "seeds = 10")
                   + '[switch]\nafter = 4\nprofile = "impatient"\n')
    study = load_study(str(cfg))
    out = tmp_path / "out"
    text = run_study(study, out, workers=1, progress=False).read_text()
    assert "objective = task return + 2 × appraisal score" in text
    objective = [[float(r["task_return"]) + 2 * (int(r["appraisals_pos"]) - int(r["appraisals_neg"]))
                  for r in _rows(out / "units" / f"social__default__s{s}.csv")] for s in range(10)]
    last = sum(sum(o) / len(o) for o in objective) / 10  # "objective, last 200" spans all 8 dialogues here
    social_row = text.split("| social |")[-1].splitlines()[0]
    assert f"{last:.2f}" in social_row and " never | " in social_row and social_row.count("(") >= 4  # four p's
    assert "recovery to `baseline`'s pre-switch level" in text
    study.objective_lam = 1.0  # report-only: the finished runs are reused, not refused as another config
    assert "objective = task return + appraisal score" in run_study(study, out, workers=1, progress=False).read_text()


def test_a_study_on_a_dask_cluster_writes_the_local_runs_csvs_byte_for_byte(study, tmp_path, capsys):
    distributed = pytest.importorskip("distributed")
    local, remote = tmp_path / "local", tmp_path / "cluster"
    run_study(study, local, workers=1, progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None) as cluster:
        run_study(study, remote, progress=True, scheduler=cluster.scheduler_address)
    files = sorted(p.name for p in (local / "units").glob("*.csv"))
    assert len(files) == 2 * 2 * 2 and files == sorted(p.name for p in (remote / "units").glob("*.csv"))
    for name in files:
        assert (remote / "units" / name).read_bytes() == (local / "units" / name).read_bytes()
    assert (remote / "dialogues.csv").read_bytes() == (local / "dialogues.csv").read_bytes()
    bar = capsys.readouterr().err.replace("\r", "\n").splitlines()
    assert any("4/4" in line and "<00:00" in line for line in bar)  # units done, and the estimated time left


def test_the_experiment_command_prints_a_short_two_seed_study_without_meaningless_columns(study, tmp_path, capsys):
    from dm_core.cli import main

    assert main(["experiment", study.source, "--out", str(tmp_path / "out"), "--workers", "1"]) == 0
    printed = capsys.readouterr().out
    assert "| baseline | 2 |" in printed and "n is too small for intervals and tests: 2 seeds" in printed
    assert "last 100" not in printed and "AUC" not in printed and "Welch" not in printed
