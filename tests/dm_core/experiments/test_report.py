"""The study report: bootstrap intervals that stay inside [0, 100%], columns only where the run is long enough,
no interval or test from too few seeds, stuck seeds with Fisher's exact test."""

from __future__ import annotations

import csv
import json
import re

import numpy as np
import pytest

from dm_core.experiments.config import load_study
from dm_core.experiments.report import band, write_report
from dm_core.experiments.runner import LEARN_FIELDS, TEST_FIELDS
from dm_core.experiments.stats import MIN_SEEDS, holm

CONFIG = """
name = "synthetic"
dialogues = {dialogues}
seeds = {seeds}
block = 10
checkpoints = {checkpoints}
compare_to = "baseline"
[test]
every = {every}
dialogues = 20
{extra}
"""


def write_units(tmp_path, rates, *, dialogues, seeds, every, checkpoints, stuck_seeds=0, extra=""):
    """Unit files as the runner writes them, one condition per key of ``rates`` with per-dialogue success drawn
    at ``rates[label]`` (the first ``stuck_seeds`` seeds of ``social`` at 0% in the test context); ``extra`` is
    added to the config."""
    cfg = tmp_path / "synthetic.toml"
    conditions = "".join(f'[[conditions]]\nname = "{label}"\n' for label in rates)
    cfg.write_text(CONFIG.format(dialogues=dialogues, seeds=seeds, every=every, checkpoints=checkpoints,
                                 extra=extra + "\n" + conditions))
    study = load_study(str(cfg))
    out = tmp_path / "out"
    (out / "units").mkdir(parents=True)
    (out / "study.json").write_text(json.dumps({"study": {}, "code_version": "test"}))
    rng = np.random.default_rng(0)
    for unit in study.units():
        rate = rates[unit.label]
        with (out / "units" / f"{unit.id}.csv").open("w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=LEARN_FIELDS)
            w.writeheader()
            for d in range(1, dialogues + 1):
                ok = int(rng.random() < rate)
                bye = not ok and d % 4 == 0  # every fourth dialogue that fails ends with the system's bye at once
                w.writerow({"dialogue": d, "success": ok, "task_return": 14.0 if ok else -10.0, "turns": 1 if bye else 6,
                            "shaped_return": 0.0, "appraisals_pos": 1, "appraisals_neg": 0, "updates": 6,
                            "ended_by": "system" if bye else "user", "wasted": 0 if ok else 3})
        stuck = unit.label == "social" and unit.seed < stuck_seeds
        with (out / "units" / f"{unit.id}.test.csv").open("w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=TEST_FIELDS)
            w.writeheader()
            for c in range(0, dialogues + 1, every):
                s = 0.0 if stuck else float(np.mean(rng.random(20) < rate))
                w.writerow({"dialogue": c, "test_success": s, "test_return": 14 * s, "test_turns": 6.0})
        (out / "units" / f"{unit.id}.json").write_text(json.dumps({"train_dialogues_per_s": 50.0}))
    return study, out


def percentages(text):
    """Every interval bound of a percentage cell ("97.3 [96.1, 98.2]") in a summary."""
    return [float(x) for lo_hi in re.findall(r"\d+\.\d \[(\d+\.\d), (\d+\.\d)\]", text) for x in lo_hi]


def test_bands_of_a_rate_near_100_percent_stay_at_or_below_it():
    rng = np.random.default_rng(1)
    success = (rng.random((30, 40)) < 0.99).astype(float)  # [seeds, points], many columns all 1.0
    mean, lo, hi = band(success)
    assert (hi <= 1.0).all() and (lo >= 0.0).all() and (lo <= mean).all() and (mean <= hi).all()
    assert (hi[mean == 1.0] == 1.0).all()
    assert np.isnan(band(success[:MIN_SEEDS - 1])[1]).all()  # too few seeds: no band


def test_the_report_tables_keep_rates_inside_0_to_100_percent(tmp_path):
    study, out = write_units(tmp_path, {"baseline": 0.995, "social": 0.99}, dialogues=400, seeds=12, every=100,
                             checkpoints=[100, 200, 400])
    text = write_report(study, out).read_text()
    bounds = percentages(text)
    assert bounds and max(bounds) <= 100.0 and min(bounds) >= 0.0
    assert "bootstrap" in text and "n is too small" not in text
    assert "| AUC success 0–400 |" in text and "learning success (last 100)" in text
    assert "success AUC over dialogues 0–400" in text  # the primary outcome is tested


def test_a_short_two_seed_run_shows_no_window_it_lacks_and_no_interval(tmp_path):
    study, out = write_units(tmp_path, {"baseline": 0.8, "social": 0.7}, dialogues=60, seeds=2, every=20,
                             checkpoints=[20, 40, 60])  # the shape of `socialdm experiment smoke`
    text = write_report(study, out).read_text()
    assert "last 100" not in text and "AUC" not in text and "0–400" not in text
    assert "[" not in text.split("![curves]")[1] and "Welch" not in text and "p (return)" not in text
    assert "n is too small for intervals and tests: 2 seeds per condition" in text


def test_stuck_seeds_are_counted_and_tested_with_fishers_exact_test(tmp_path):
    study, out = write_units(tmp_path, {"baseline": 0.9, "social": 0.9}, dialogues=100, seeds=12, every=50,
                             checkpoints=[50, 100], stuck_seeds=5)
    text = write_report(study, out).read_text()
    row = next(line for line in text.splitlines() if line.startswith("| social | 100 | test |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[8] == "5/12 / 0/12"
    assert float(cells[9]) == pytest.approx(0.0373, abs=1e-4)  # Fisher's exact test of 5/12 against 0/12
    assert float(cells[10]) == pytest.approx(min(1.0, 2 * 0.0373), abs=2e-4)  # Holm over the two checkpoints


VERDICT = """
[verdict]
primary = [100, 200, 400]
margin = 2.0
"""


def verdict_of(text):
    return re.search(r"\*\*(supported|refuted|inconclusive)\*\*", text).group(1)


def test_the_verdict_tests_the_primary_family_together_and_applies_the_protocols_rule(tmp_path):
    study, out = write_units(tmp_path, {"baseline": 0.5, "social": 0.8, "social-naive": 0.5}, dialogues=400,
                             seeds=12, every=100, checkpoints=[100, 200, 400], extra=VERDICT)
    text = write_report(study, out).read_text()
    assert verdict_of(text) == "supported"
    rows = [line for line in text.splitlines() if line.startswith(("| social |", "| social-naive |"))
            and ("| AUC 0–400 |" in line or "| test at " in line)]
    assert len(rows) == 8  # 2 conditions x (AUC + 3 checkpoints): one family
    auc = next(r for r in rows if r.startswith("| social |") and "AUC" in r)
    cells = [c.strip() for c in auc.strip("|").split("|")]
    assert cells[1] == "yes" and float(cells[3].split()[0]) == pytest.approx(30, abs=4)
    lo, hi = (float(x) for x in re.findall(r"[-+]\d+\.\d", cells[3].split("[")[1]))
    assert lo < float(cells[3].split()[0]) < hi
    ps = [float(r.strip("|").split("|")[5]) for r in rows]
    joint = [float(r.strip("|").split("|")[6]) for r in rows]
    assert joint == pytest.approx(holm(ps), rel=2e-2)  # Holm over all 8 tests at once, not per table
    naive = next(r for r in rows if r.startswith("| social-naive |") and "AUC" in r)
    assert [c.strip() for c in naive.strip("|").split("|")][1] == "no"
    assert "bye at once" in text and "- baseline: " in text
    byes = re.findall(r"^- (\S+): (\d+\.\d) \[", text.split("bye at once")[1].split("wasted")[0], re.M)
    assert float(dict(byes)["baseline"]) > float(dict(byes)["social"])  # the baseline fails more, so ends at once more
    wasted = dict(re.findall(r"^- (\S+): (\d+\.\d) \[", text.split("wasted (`repeat()`")[1], re.M))
    assert float(wasted["baseline"]) == pytest.approx(100 * 0.5 * 3 / 6, abs=5)  # 3 of 6 turns in a failed dialogue


def test_a_variant_worse_everywhere_refutes_and_the_non_invariant_one_counts_for_neither(tmp_path):
    study, out = write_units(tmp_path, {"baseline": 0.8, "social": 0.4, "social-naive": 0.99}, dialogues=400,
                             seeds=12, every=100, checkpoints=[100, 200, 400], extra=VERDICT)
    assert verdict_of(write_report(study, out).read_text()) == "refuted"


def test_without_a_verdict_rule_the_report_has_no_verdict(tmp_path):
    study, out = write_units(tmp_path, {"baseline": 0.5, "social": 0.8}, dialogues=400, seeds=12, every=100,
                             checkpoints=[100, 200, 400])
    assert "Verdict" not in write_report(study, out).read_text()


def test_a_verdict_rule_outside_the_checkpoints_is_refused(tmp_path):
    with pytest.raises(ValueError, match="primary"):
        write_units(tmp_path, {"baseline": 0.5, "social": 0.8}, dialogues=400, seeds=2, every=100,
                    checkpoints=[100, 400], extra=VERDICT)


def test_the_baseline_reaches_its_own_mean_test_success_at_400(tmp_path):
    study, out = write_units(tmp_path, {"baseline": 0.9, "social": 0.9}, dialogues=400, seeds=50, every=100,
                             checkpoints=[100, 200, 400])
    at400 = next(v for k in range(100) if (v := np.random.default_rng(k).integers(80, 101, 50) / 100)
                 is not None and np.array([[0.5] * 4 + [x] for x in v]).mean(axis=0)[4] != v.mean())
    for seed in range(50):  # hundredths: their mean depends on the order they are summed in, as in real runs
        path = out / "units" / f"baseline__default__s{seed}.test.csv"
        rows = list(csv.DictReader(path.open()))
        for row in rows:
            row["test_success"] = at400[seed] if row["dialogue"] == "400" else 0.5
        with path.open("w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=TEST_FIELDS)
            w.writeheader()
            w.writerows(rows)
    text = write_report(study, out).read_text()
    assert "- baseline: 400" in text.split("Dialogues needed")[1]
