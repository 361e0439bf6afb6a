"""Aggregate a study's unit CSVs into curves (PNG), a per-dialogue CSV and a markdown summary with tests."""

from __future__ import annotations

import csv
import json
import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from dm_core.experiments.config import Setting, Study
from dm_core.experiments.stats import (MIN_SEEDS, block_means, bootstrap_ci, bootstrap_diff_ci, cohens_d, fisher_exact,
                                      holm, welch)

STUCK = 0.5  # a seed is stuck at a checkpoint when its greedy test success is below this


@dataclass
class Runs:
    """Per-seed arrays of one condition under one setting."""

    seeds: list[int]
    learn: dict[str, np.ndarray]     # field -> [seeds, dialogues]
    test_at: np.ndarray              # checkpoint dialogue indices
    test: dict[str, np.ndarray]      # field -> [seeds, checkpoints]
    speed: list[float]
    code: list[str]                  # each unit's code version ("" for units run before units recorded it)


def read_rows(path: Path) -> list[dict[str, str]]:
    """The rows of a unit CSV (learning or test), as dicts of strings."""
    with path.open() as f:
        return list(csv.DictReader(f))


def load_runs(study: Study, out_dir: Path) -> dict[tuple[str, str], Runs]:
    """(setting key, label) -> Runs, from every finished unit."""
    groups: dict[tuple[str, str], list] = {}
    for unit in study.units():
        meta_p = out_dir / "units" / f"{unit.id}.json"
        if not meta_p.exists():
            continue
        meta = json.loads(meta_p.read_text())
        learn = read_rows(out_dir / "units" / f"{unit.id}.csv")
        test = read_rows(out_dir / "units" / f"{unit.id}.test.csv")
        groups.setdefault((unit.setting.key, unit.label), []).append((unit.seed, learn, test, meta))
    runs = {}
    for key, items in groups.items():
        items.sort(key=lambda x: x[0])
        n = min(len(x[1]) for x in items)
        learn = {f: np.array([[float(r[f]) for r in x[1][:n]] for x in items])
                 for f in ("success", "task_return", "turns", "appraisals_pos", "appraisals_neg", "shaped_return")}
        learn["bye_at_once"] = np.array([[float(float(r["turns"]) <= 1 and r.get("ended_by") == "system")
                                          for r in x[1][:n]] for x in items])
        learn["wasted"] = np.array([[float(r.get("wasted") or "nan") for r in x[1][:n]] for x in items])
        m = min(len(x[2]) for x in items)
        test_at = np.array([int(r["dialogue"]) for r in items[0][2][:m]])
        test = {f: np.array([[float(r[f]) for r in x[2][:m]] for x in items])
                for f in ("test_success", "test_return", "test_turns")}
        speed = [x[3].get("train_dialogues_per_s") or float("nan") for x in items]
        runs[key] = Runs([x[0] for x in items], learn, test_at, test, speed,
                         [x[3].get("code_version", "") for x in items])
    return runs


def format_mean(values: np.ndarray, pct: bool = False) -> str:
    """Mean over seeds with its 95% bootstrap interval, or the mean alone with fewer than MIN_SEEDS seeds."""
    a = np.asarray(values, dtype=float)
    a = a[np.isfinite(a)]
    if a.size == 0:
        return "–"
    scale, d = (100.0, 1) if pct else (1.0, 2)
    if a.size < MIN_SEEDS:
        return f"{scale * a.mean():.{d}f}"
    mean, lo, hi = (scale * float(x) for x in bootstrap_ci(a))
    return f"{mean:.{d}f} [{lo:.{d}f}, {hi:.{d}f}]"


def _enough(*groups: Runs | None) -> bool:
    """Whether every group has the seeds an interval or a test needs."""
    return all(g is not None and len(g.seeds) >= MIN_SEEDS for g in groups)


def _p(a: np.ndarray, b: np.ndarray) -> str:
    return f"{welch(a, b)[1]:.3g}" if min(len(a), len(b)) >= MIN_SEEDS else ""


def window_mean(arr: np.ndarray, end: int, width: int) -> np.ndarray:
    """Per-seed mean over dialogues (end − width, end]."""
    end = min(end, arr.shape[1])
    return arr[:, max(0, end - width):end].mean(axis=1)


def values_at(r: Runs, c: int, field: str) -> np.ndarray | None:
    """The per-seed values of a test field at checkpoint ``c`` (None if the runs have no test there)."""
    hit = np.flatnonzero(r.test_at == c)
    return r.test[field][:, hit[0]] if hit.size else None


def _plot(study: Study, setting: Setting, runs: dict[tuple[str, str], Runs], path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = [("learning context: success", "success", True), ("learning context: task return", "task_return", False)]
    if study.switch:
        panels[1] = (f"learning context: task return + {_lam_text(study.objective_lam)}appraisals", "objective", False)
    has_test = any(r.test_at.size for (k, _), r in runs.items() if k == setting.key)
    fig, axes = plt.subplots(1, 3 if has_test else 2, figsize=(15 if has_test else 10, 4.2))
    for label in study.labels:
        r = runs.get((setting.key, label))
        if r is None:
            continue
        for ax, (title, field, pct) in zip(axes, panels):
            blocks = block_means(objective(r, study.objective_lam) if field == "objective" else r.learn[field], study.block)
            x = (np.arange(blocks.shape[1]) + 1) * study.block
            _curve(ax, x, blocks, 100 if pct else 1, label)
            ax.set_title(title)
            ax.set_xlabel("training dialogues")
        if has_test and r.test_at.size:
            ax = axes[2]
            _curve(ax, r.test_at, r.test["test_success"], 100, label, marker="o")
            ax.set_title("test context: success (greedy)")
            ax.set_xlabel("training dialogues")
    for ax in axes:
        ax.grid(alpha=0.3)
    n = len(next(iter(runs.values())).seeds)
    axes[0].set_ylabel("% (mean, 95% bootstrap CI over seeds)" if n >= MIN_SEEDS else "% (mean; too few seeds for a CI)")
    axes[0].legend(fontsize=8)
    fig.suptitle(f"{study.name} — {setting.key} ({n} seeds)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def band(values: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per column of a [seeds, points] array: the mean and its 95% bootstrap band over seeds (NaN with fewer
    than MIN_SEEDS seeds): what the curves draw."""
    if values.shape[0] < MIN_SEEDS:
        mean = values.mean(axis=0)
        return mean, np.full_like(mean, np.nan), np.full_like(mean, np.nan)
    return bootstrap_ci(values)


def _curve(ax: Any, x: np.ndarray, values: np.ndarray, scale: float, label: str, **style: Any) -> None:
    mean, lo, hi = band(values)
    ax.plot(x, scale * mean, label=label, **style)
    if np.isfinite(lo).any():
        ax.fill_between(x, scale * lo, scale * hi, alpha=0.2)


def objective(r: Runs, lam: float = 1.0) -> np.ndarray:
    """Per-dialogue task return plus λ times the user's appraisal score: what a learner that keeps the social
    score in its objective (the adaptation setting) maximises; a study sets λ with ``objective_lam``."""
    return r.learn["task_return"] + lam * (r.learn["appraisals_pos"] - r.learn["appraisals_neg"])


def _final_test_table(runs: dict[tuple[str, str], Runs], setting: Setting, present: list[str],
                      base: str | None) -> list[str]:
    """Greedy task return and turns at the last test checkpoint, with Welch's p of the return against ``base``:
    what a condition ends up with in task terms, whatever reward it learnt from."""
    rb = runs.get((setting.key, base)) if base else None
    tested = rb is not None and _enough(rb, *(runs[(setting.key, lab)] for lab in present))
    rows = []
    for lab in present:
        r = runs[(setting.key, lab)]
        if not r.test_at.size:
            continue
        c = int(r.test_at[-1])
        ret, turns = values_at(r, c, "test_return"), values_at(r, c, "test_turns")
        ref = values_at(rb, c, "test_return") if tested and lab != base else None
        p = f" {'' if ref is None else _p(ret, ref)} |" if tested else ""
        rows.append(f"| {lab} | {c} | {format_mean(ret)} | {format_mean(turns)} |{p}")
    if not rows:
        return []
    if not tested:
        return ["Test context at the last checkpoint (greedy, task reward only):", "",
                "| condition | dialogues | task return | turns |", "|---|---|---|---|", *rows, ""]
    return [f"Test context at the last checkpoint (greedy, task reward only; p: Welch's test of the return against "
            f"`{base}`):", "", "| condition | dialogues | task return | turns | p (return) |", "|---|---|---|---|---|",
            *rows, ""]


def _dialogues(times: np.ndarray) -> str:
    """Mean of per-seed dialogue counts with its bootstrap interval (with enough seeds), to the dialogue."""
    if len(times) < MIN_SEEDS:
        return f"{np.mean(times):.0f}"
    mean, lo, hi = (float(x) for x in bootstrap_ci(times))
    return f"{mean:.0f} [{lo:.0f}, {hi:.0f}]"


def _lam_text(lam: float) -> str:
    return "" if lam == 1 else f"{lam:g} × "


def _recovery(study: Study, values: np.ndarray, level: float | None = None) -> tuple[np.ndarray, int]:
    """Per seed, dialogues after the profile switch until the block mean is back within 10% of the pre-switch
    level (each seed's mean over the 100 dialogues before the switch, or one ``level`` for all), all the
    dialogues after it if never; and how many seeds never got back."""
    after = int(study.switch["after"])
    pre = window_mean(values, after, 100) if level is None else np.full(values.shape[0], level)
    post = values[:, after:]
    times, never = [], 0
    for s in range(post.shape[0]):
        blocks = block_means(post[s:s + 1], study.block)[0]
        hit = np.flatnonzero(blocks >= pre[s] - 0.1 * abs(pre[s]))
        times.append((hit[0] + 1) * study.block if hit.size else post.shape[1])
        never += not hit.size
    return np.asarray(times, dtype=float), never


def _main_table(study: Study, runs: dict[tuple[str, str], Runs], setting: Setting, present: list[str]) -> list[str]:
    """Success at every checkpoint, and the windows the run is long enough for: the last 100 dialogues (from 100
    dialogues on) and the success AUC over dialogues 0–400 (from 400 on)."""
    cps = [c for c in study.checkpoints if c <= study.dialogues]
    last100, auc = study.dialogues >= 100, study.dialogues >= 400
    header = "| condition | seeds | " + " | ".join(f"test success @{c}" for c in cps) + \
        (" | learning success (last 100) | task return (last 100)" if last100 else "") + \
        (" | AUC success 0–400" if auc else "") + " | train dialogues/s |"
    lines = [header, "|" + "---|" * (header.count("|") - 1)]
    learning_cells = False
    for lab in present:
        r = runs[(setting.key, lab)]
        cells = []
        for c in cps:
            t = values_at(r, c, "test_success")
            if t is None:
                learning_cells = True
                cells.append(format_mean(window_mean(r.learn["success"], c, 100), pct=True) + "ᴸ")
            else:
                cells.append(format_mean(t, pct=True))
        if last100:
            cells += [format_mean(window_mean(r.learn["success"], study.dialogues, 100), pct=True),
                      format_mean(window_mean(r.learn["task_return"], study.dialogues, 100))]
        if auc:
            cells.append(format_mean(window_mean(r.learn["success"], 400, 400), pct=True))
        lines.append(f"| {lab} | {len(r.seeds)} | " + " | ".join(cells) + f" | {np.nanmean(r.speed):.0f} |")
    lines.append("")
    if learning_cells:
        lines += ["ᴸ: learning-context success over the 100 dialogues before the checkpoint (no test run there).", ""]
    few = sorted({len(runs[(setting.key, lab)].seeds) for lab in present if len(runs[(setting.key, lab)].seeds) < MIN_SEEDS})
    if few:
        lines += [f"n is too small for intervals and tests: {' or '.join(map(str, few))} seeds per condition, where "
                  f"they need at least {MIN_SEEDS}. The means above are descriptive only.", ""]
    else:
        lines += ["Intervals: 95% BCa bootstrap over seeds (scipy.stats.bootstrap, seeded); a rate's stays within "
                  "[0, 100%].", ""]
    return lines


def _difference_tables(study: Study, runs: dict[tuple[str, str], Runs], setting: Setting, present: list[str],
                       base: str) -> list[str]:
    """Each condition against ``base``: Welch's test of success per checkpoint (with the stuck-seed counts and
    Fisher's exact test beside it), of the success AUC over dialogues 0–400, and the dialogues to reach
    ``base``'s success at 400. Holm-corrected within each test's column."""
    rb = runs[(setting.key, base)]
    others = [lab for lab in present if lab != base]
    if not others or not _enough(rb, *(runs[(setting.key, lab)] for lab in others)):
        return []
    cps = [c for c in study.checkpoints if c <= study.dialogues]
    rows = []
    for lab in others:
        r = runs[(setting.key, lab)]
        for c in cps:
            a, b = values_at(r, c, "test_success"), values_at(rb, c, "test_success")
            kind, stuck = "test", None
            if a is None or b is None:
                a, b, kind = window_mean(r.learn["success"], c, 100), window_mean(rb.learn["success"], c, 100), "learning"
            else:
                k_a, k_b = int((a < STUCK).sum()), int((b < STUCK).sum())
                stuck = (k_a, a.size, k_b, b.size, fisher_exact(k_a, a.size, k_b, b.size))
            t, p = welch(a, b)
            rows.append((lab, c, kind, a.mean() - b.mean(), t, p, cohens_d(a, b), stuck))
    adj = holm([row[5] for row in rows])
    fisher = [row[7][4] if row[7] else float("nan") for row in rows]
    adj_f = holm(fisher)
    lines = [f"Difference to `{base}` in success (Welch's t-test per checkpoint; stuck: seeds below "
             f"{100 * STUCK:.0f}% greedy test success, with Fisher's exact test; each test's p Holm-corrected over "
             "this table):", "",
             "| condition | dialogues | context | Δ success (pts) | t | p | p (Holm) | Cohen's d "
             "| stuck (this / base) | Fisher p | Fisher p (Holm) |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for (lab, c, kind, diff, t, p, d, stuck), pa, pf in zip(rows, adj, adj_f):
        fisher_cells = (f"{stuck[0]}/{stuck[1]} / {stuck[2]}/{stuck[3]} | {stuck[4]:.3g} | {pf:.3g}" if stuck
                        else "– | – | –")
        lines.append(f"| {lab} | {c} | {kind} | {100 * diff:+.1f} | {t:.2f} | {p:.3g} | {pa:.3g} | {d:.2f} | "
                     f"{fisher_cells} |")
    lines.append("")
    if study.dialogues >= 400:
        auc_b = window_mean(rb.learn["success"], 400, 400)
        tests = [(lab, window_mean(runs[(setting.key, lab)].learn["success"], 400, 400)) for lab in others]
        pv = [welch(a, auc_b)[1] for _, a in tests]
        lines += [f"Difference to `{base}` in learning-context success AUC over dialogues 0–400 (Welch's t-test, "
                  "Holm-corrected over the conditions):", "",
                  "| condition | Δ AUC (pts) | t | p | p (Holm) | Cohen's d |", "|---|---|---|---|---|---|"]
        for (lab, a), pa in zip(tests, holm(pv)):
            t, p = welch(a, auc_b)
            lines.append(f"| {lab} | {100 * (a.mean() - auc_b.mean()):+.1f} | {t:.2f} | {p:.3g} | {pa:.3g} | "
                         f"{cohens_d(a, auc_b):.2f} |")
        lines.append("")
    at400 = np.flatnonzero(rb.test_at == 400)
    if at400.size:
        target = rb.test["test_success"].mean(axis=0)[at400[0]]  # summed as the means below are
        lines += [f"Dialogues needed to reach `{base}`'s mean test success at 400 ({100 * target:.1f}%):", ""]
        for lab in present:
            r = runs[(setting.key, lab)]
            means = r.test["test_success"].mean(axis=0)
            hit = [int(c) for c, m in zip(r.test_at, means) if c > 0 and m >= target]
            lines.append(f"- {lab}: {hit[0] if hit else 'not reached'}")
        lines.append("")
    return lines


def _verdict(study: Study, runs: dict[tuple[str, str], Runs], setting: Setting, present: list[str],
             base: str) -> list[str]:
    """The protocol's primary family (each condition's success AUC over 0–400 and greedy test success at the
    primary checkpoints, against ``base``), Holm-corrected together, and its support/refute rule (``[verdict]``;
    docs/protocols/e1-his-scratch.md §11)."""
    rule = study.verdict
    rb = runs[(setting.key, base)]
    others = [lab for lab in present if lab != base]
    if not others or not _enough(rb, *(runs[(setting.key, lab)] for lab in others)):
        return []
    invariant = {lab: cond.policy_invariant for lab, cond in zip(study.labels, study.conditions)}
    rows = []
    for lab in others:
        r = runs[(setting.key, lab)]
        outcomes = [("AUC 0–400", window_mean(r.learn["success"], 400, 400), window_mean(rb.learn["success"], 400, 400))]
        outcomes += [(f"test at {c}", values_at(r, c, "test_success"), values_at(rb, c, "test_success"))
                     for c in rule["primary"]]
        for name, a, b in outcomes:
            if a is None or b is None:
                return [f"The protocol's primary family needs the greedy test at {rule['primary']}; a unit lacks it.", ""]
            diff, lo, hi = bootstrap_diff_ci(a, b)
            rows.append((lab, name, diff, lo, hi, *welch(a, b)))
    joint = holm([row[6] for row in rows])
    m, margin, last = len(rows), rule["margin"], f"test at {max(rule['primary'])}"
    lines = [f"The protocol's primary family: each condition against `{base}` in the learning-context success AUC "
             f"over dialogues 0–400 and the greedy test success at {', '.join(map(str, rule['primary']))}; Welch's "
             f"t-test, Holm-corrected over all {m} tests together; the difference's interval is a 95% BCa bootstrap "
             "over the seeds of each group:", "",
             "| condition | policy-invariant | outcome | Δ (pts) [95% interval] | t | p | p (joint Holm) |",
             "|---|---|---|---|---|---|---|"]
    for (lab, name, diff, lo, hi, t, p), pj in zip(rows, joint):
        lines.append(f"| {lab} | {'yes' if invariant[lab] else 'no'} | {name} | {100 * diff:+.1f} "
                     f"[{100 * lo:+.1f}, {100 * hi:+.1f}] | {t:.2f} | {p:.3g} | {pj:.3g} |")
    inv = [(row, pj) for row, pj in zip(rows, joint) if invariant[row[0]]]
    faster = [row[0] for row, pj in inv if row[1] == "AUC 0–400" and row[2] > 0 and pj < 0.05]
    worse = [row[0] for row, pj in inv if row[1] == last and row[2] < 0 and pj < 0.05]
    below = [row[0] for row, _ in inv if row[1] == "AUC 0–400" and row[4] < margin / 100]
    n_inv = len({row[0] for row, _ in inv})
    if faster and not worse:
        verdict = (f"**supported**: a higher AUC than `{base}` at joint-Holm p < 0.05 for {', '.join(faster)}, and no "
                   f"policy-invariant variant below it in the {last}")
    elif n_inv and len(below) == n_inv:
        verdict = (f"**refuted**: every policy-invariant variant's AUC interval lies below {margin:+g} points "
                   f"({', '.join(below)})")
    else:
        verdict = ("**inconclusive**: " + (f"higher AUC for {', '.join(faster)}, but " if faster else "no policy-invariant "
                   "variant has a higher AUC at joint-Holm p < 0.05, ")
                   + (f"{', '.join(worse)} below `{base}` in the {last} at joint-Holm p < 0.05" if worse else
                      f"and {n_inv - len(below)} of {n_inv} AUC intervals reach {margin:+g} points or above"))
    lines += ["", f"Verdict by the protocol's rule (supported: some policy-invariant variant's AUC above `{base}`'s at "
              f"joint-Holm p < 0.05 and none below it in the {last}; refuted: every policy-invariant variant's AUC "
              f"interval below {margin:+g} points; the others count for neither): {verdict}.", "",
              "Share of learning-context dialogues the system ends at its first turn (bye at once), mean over seeds "
              "[95% interval]:", ""]
    lines += [f"- {lab}: {format_mean(runs[(setting.key, lab)].learn['bye_at_once'].mean(axis=1), pct=True)}%"
              for lab in present]
    lines += ["", "Share of learning-context system turns wasted (`repeat()`: under scratch, an action its rule did not "
              "allow), mean over seeds [95% interval]:", ""]
    for lab in present:
        r = runs[(setting.key, lab)]
        share = r.learn["wasted"].sum(axis=1) / r.learn["turns"].sum(axis=1)
        lines.append(f"- {lab}: " + (f"{format_mean(share, pct=True)}%" if np.isfinite(share).all()
                                     else "not recorded (units run before the runner counted wasted turns)"))
    return lines + [""]


def _unit_codes(runs: dict[tuple[str, str], Runs]) -> str:
    """Which code versions the units ran on, with their counts (each unit's ``.json`` records it)."""
    counts = Counter(c or "not recorded" for r in runs.values() for c in r.code)
    return "units run on " + ", ".join(f"{c} ({n})" for c, n in sorted(counts.items()))


def write_report(study: Study, out_dir: Path) -> Path:
    """Write curves, dialogues.csv and summary.md for what has finished; returns the summary path."""
    runs = load_runs(study, out_dir)
    manifest = json.loads((out_dir / "study.json").read_text())
    lines = [f"# {study.name}", "", study.description, "",
             f"- domain `{study.domain}`, {study.dialogues} training dialogues per run, seeds "
             f"{study.seed_base}…{study.seed_base + study.seeds - 1} ({study.seeds}), user {study.user}",
             f"- test context: every {study.test_every} dialogues, {study.test_dialogues} greedy dialogues "
             f"(no learning, no exploration) with their own seeded users",
             f"- config `{Path(study.source).name}`, report written by code version {manifest.get('code_version')} "
             f"on {time.strftime('%Y-%m-%d %H:%M:%S')}; {_unit_codes(runs)}", ""]
    with (out_dir / "dialogues.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["setting", "condition", "seed", "dialogue", "success", "task_return", "turns",
                    "appraisals_pos", "appraisals_neg"])
        for (skey, label), r in sorted(runs.items()):
            for si, seed in enumerate(r.seeds):
                for d in range(r.learn["success"].shape[1]):
                    w.writerow([skey, label, seed, d + 1, int(r.learn["success"][si, d]), r.learn["task_return"][si, d],
                                int(r.learn["turns"][si, d]), int(r.learn["appraisals_pos"][si, d]),
                                int(r.learn["appraisals_neg"][si, d])])
    for setting in study.settings():
        present = [lab for lab in study.labels if (setting.key, lab) in runs]
        if not present:
            continue
        png = out_dir / f"curves_{setting.key.replace('=', '').replace(',', '_').replace('.', 'p') or 'default'}.png"
        _plot(study, setting, runs, png)
        lines += [f"## Setting: {setting.key}", "", f"![curves]({png.name})", ""]
        lines += _main_table(study, runs, setting, present)
        base = study.compare_to
        if base and (setting.key, base) in runs:
            lines += _difference_tables(study, runs, setting, present, base)
            if study.verdict:
                lines += _verdict(study, runs, setting, present, base)
        lines += _final_test_table(runs, setting, present, base)
        if study.switch:
            after = int(study.switch["after"])
            lines += [f"After the switch to profile `{study.switch['profile']}` at dialogue {after}: dialogues until "
                      f"the {study.block}-dialogue block mean is back within 10% of its level over the 100 dialogues "
                      "before the switch (a seed that never gets back counts every dialogue after it), and the mean "
                      "over the last 200 dialogues (objective = task return + "
                      f"{_lam_text(study.objective_lam)}appraisal score); the objective over the 200 dialogues right "
                      f"after the switch measures how fast a learner adapts (p: Welch's test against `{base}`):", "",
                      f"| condition | objective, 100 before the switch | recovery (objective; p; seeds not back) "
                      f"| recovery to `{base}`'s pre-switch level (p; seeds not back) | recovery (success) "
                      "| objective, 200 after the switch (p) | objective, last 200 (p) | success, last 200 |",
                      "|---|---|---|---|---|---|---|---|"]
            ref = runs.get((setting.key, base)) if base else None
            if ref is not None:
                ref_obj = objective(ref, study.objective_lam)
                ref_level = float(window_mean(ref_obj, after, 100).mean())
                ref_own, ref_common = _recovery(study, ref_obj)[0], _recovery(study, ref_obj, ref_level)[0]
            for lab in present:
                r = runs[(setting.key, lab)]
                obj = objective(r, study.objective_lam)
                (ro, never), (rs, _) = _recovery(study, obj), _recovery(study, r.learn["success"])
                adapt, last = window_mean(obj, after + 200, 200), window_mean(obj, study.dialogues, 200)
                p_ro = p_common = p_adapt = p_last = ""
                common = "–"
                if ref is not None:
                    rc, never_c = _recovery(study, obj, ref_level)
                    if lab != base and _enough(r, ref):
                        p_ro = f" ({_p(ro, ref_own)})"
                        p_common = f" ({_p(rc, ref_common)})"
                        p_adapt = f" ({_p(adapt, window_mean(ref_obj, after + 200, 200))})"
                        p_last = f" ({_p(last, window_mean(ref_obj, study.dialogues, 200))})"
                    common = f"{_dialogues(rc)}{p_common}, {never_c} never"
                lines.append(f"| {lab} | {format_mean(window_mean(obj, after, 100))} | "
                             f"{_dialogues(ro)}{p_ro}, {never} never | {common} | "
                             f"{_dialogues(rs)} | {format_mean(adapt)}{p_adapt} | "
                             f"{format_mean(last)}{p_last} | "
                             f"{format_mean(window_mean(r.learn['success'], study.dialogues, 200), pct=True)} |")
            lines.append("")
    summary = out_dir / "summary.md"
    summary.write_text("\n".join(lines) + "\n")
    return summary
