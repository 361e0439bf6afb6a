"""Read e3-noise-forms by its protocol (docs/protocols/e3-appraisal-noise-forms.md, sections 7-11) from its units.

The study's own report (`socialdm experiment`) Holm-corrects within each noise point; the protocol's primary
family is all 120 tests together (4 shaping conditions x 15 points x {AUC 0-400, test success at 400}), its
stuck-seed family the 60 (condition, point) pairs, and its answers to Q1 and Q2 follow from the categories of
section 11. This computes those with the same tests (dm_core.experiments.stats) and prints markdown.

    python tools/e3_read.py e3-noise-forms docs/results/e3-noise-forms > docs/results/e3-noise-forms/reading.md
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from dm_core.experiments.config import load_study
from dm_core.experiments.report import load_runs, values_at, window_mean
from dm_core.experiments.stats import bootstrap_diff_ci, cohens_d, fisher_exact, holm, welch

MARGIN = 2.0  # points: "no benefit" when the interval's upper end is below it (E1's margin)
VARIANTS = {"social": "A", "social-learned": "B", "social-advice": "C", "social-naive": "D"}
INVARIANT = ("social", "social-learned", "social-advice")
# each form's levels from the weakest noise to the strongest
FORMS = {"p_flip": [0.1, 0.3, 0.5], "coverage": [0.5, 0.25, 0.1], "delay": [0.25, 0.5, 1.0],
         "disagree": [0.25, 0.5, 1.0]}
STUCK = 0.5


def point_name(values: dict) -> str:
    """The noise point a setting stands for, as the protocol's section 2.1 names it."""
    noise = {k: v for k, v in values.items() if k != "beta"}
    if not noise:
        return "noiseless"
    if set(noise) == {"coverage", "coverage_neg"} or set(noise) == {"coverage_neg"}:
        return f"mnar coverage={noise.get('coverage', 1.0)} coverage_neg={noise['coverage_neg']}"
    (k, v), = noise.items()
    return f"{k}={v}"


def category(diff: float, hi: float, p_joint: float) -> str:
    """Section 11's reading of one comparison (differences in points)."""
    if p_joint < 0.05:
        return "benefit" if diff > 0 else "harm"
    return "no benefit" if hi < MARGIN else "undetermined"


def fmt(diff: float, lo: float, hi: float) -> str:
    return f"{diff:+.1f} [{lo:+.1f}, {hi:+.1f}]"


def main(argv: list[str]) -> int:
    config, run_dir = argv[0], Path(argv[1])
    study = load_study(config)
    runs = load_runs(study, run_dir)
    base = study.compare_to
    points = [(s.key, point_name(s.as_dict())) for s in study.settings()]
    labels = [lab for lab in study.labels if lab != base]
    missing = [(key, lab) for key, _ in points for lab in study.labels
               if (key, lab) not in runs or len(runs[(key, lab)].seeds) < study.seeds]
    if missing:
        print(f"{len(missing)} (point, condition) groups are incomplete, e.g. {missing[:3]}: not read.")
        return 1

    def auc(key: str, lab: str) -> np.ndarray:
        return window_mean(runs[(key, lab)].learn["success"], 400, 400)

    def test(key: str, lab: str, at: int = 400) -> np.ndarray:
        return values_at(runs[(key, lab)], at, "test_success")

    rows = []  # (point key, point name, label, outcome, diff, lo, hi, t, p, d)
    for key, name in points:
        for lab in labels:
            for outcome, fn in (("AUC 0–400", auc), ("test at 400", test)):
                a, b = fn(key, lab), fn(key, base)
                diff, lo, hi = bootstrap_diff_ci(a, b)
                t, p = welch(a, b)
                rows.append((key, name, lab, outcome, 100 * diff, 100 * lo, 100 * hi, t, p, cohens_d(a, b)))
    joint = holm([r[8] for r in rows])
    cat = {(r[0], r[2], r[3]): (category(r[4], r[6], pj), r) for r, pj in zip(rows, joint)}

    out = [f"# {study.name}: read by its protocol (sections 7–11)", "",
           f"{len(rows)} primary tests, Holm-corrected together; each shaping condition against `{base}`, difference "
           "in points [95% BCa bootstrap interval over seeds], Welch's t-test over the 20 per-seed values, Cohen's d. "
           f"Category (section 11): benefit / harm at joint-Holm p < 0.05, no benefit when the interval's upper end "
           f"is below +{MARGIN:g} points, otherwise undetermined.", "",
           "## Primary family", "",
           "| point | condition | outcome | Δ (pts) [95% interval] | t | p | p (joint Holm) | d | category |",
           "|---|---|---|---|---|---|---|---|---|"]
    for r, pj in zip(rows, joint):
        out.append(f"| {r[1]} | {VARIANTS[r[2]]} (`{r[2]}`) | {r[3]} | {fmt(*r[4:7])} | {r[7]:.2f} | {r[8]:.3g} | "
                   f"{pj:.3g} | {r[9]:.2f} | {cat[(r[0], r[2], r[3])][0]} |")
    base_auc = {name: 100 * auc(key, base).mean() for key, name in points}
    base_test = {name: 100 * test(key, base).mean() for key, name in points}
    out += ["", "The baseline's own means (AUC 0–400 / test success at 400, %): "
            + "; ".join(f"{name} {base_auc[name]:.1f} / {base_test[name]:.1f}" for _, name in points) + ".", ""]

    out += ["## Stuck seeds (section 9)", "",
            f"Seeds whose greedy test success at 400 is below {100 * STUCK:.0f}%, against `{base}`'s, Fisher's exact "
            "test, Holm over the (condition, point) pairs:", "",
            "| point | condition | stuck | baseline stuck | p | p (Holm) |", "|---|---|---|---|---|---|"]
    stuck_rows = []
    for key, name in points:
        kb = int((test(key, base) < STUCK).sum())
        for lab in labels:
            v = test(key, lab)
            k = int((v < STUCK).sum())
            stuck_rows.append((name, lab, k, kb, fisher_exact(k, v.size, kb, v.size)))
    for r, ph in zip(stuck_rows, holm([r[4] for r in stuck_rows])):
        out.append(f"| {r[0]} | {VARIANTS[r[1]]} | {r[2]} | {r[3]} | {r[4]:.3g} | {ph:.3g} |")

    out += ["", "## Q1: where the benefit vanishes (section 11)", ""]
    noiseless = points[0][0]
    with_benefit = [lab for lab in labels if cat[(noiseless, lab, "AUC 0–400")][0] == "benefit"]
    if not with_benefit:
        out.append("No variant has a benefit in AUC at the noiseless point: Q1 has no answer here (section 11).")
    by_name = {name: key for key, name in points}
    for lab in with_benefit:
        out.append(f"- {VARIANTS[lab]} (`{lab}`), benefit at the noiseless point:")
        for form, levels in FORMS.items():
            cats = [(lv, cat[(by_name[f"{form}={lv}"], lab, "AUC 0–400")][0]) for lv in levels]
            text = ", ".join(f"{lv}: {c}" for lv, c in cats)
            cut = next((i for i, (_, c) in enumerate(cats) if c == "no benefit"), None)
            if cut is None:
                verdict = ("none within the grid: a benefit at its strongest level" if cats[-1][1] == "benefit" else
                           "not reached within the grid: no level is 'no benefit'")
            else:
                still = [lv for lv, c in cats[:cut] if c == "benefit"]
                last = f"level {still[-1]}" if still else "the noiseless point"
                between = [lv for lv, c in cats[:cut] if c == "undetermined" and (not still or levels.index(lv) >
                                                                                 levels.index(still[-1]))]
                verdict = (f"bracketed: a benefit at {last}, no benefit at {cats[cut][0]}, undetermined at "
                           f"{', '.join(map(str, between))} between" if between else
                           f"vanishing level {cats[cut][0]} (a benefit still at {last})")
            out.append(f"  - {form}: {verdict} ({text})")
    out += ["", "Missing not at random against missing at random (secondary, not tested): the variant's AUC "
            "difference to the baseline at each MNAR point minus that at the `coverage` point named, in points "
            "[95% BCa interval]:", ""]
    refs = {"coverage=0.25": by_name["coverage=0.25"], "coverage=1.0 (noiseless)": noiseless}
    for _, name in points:
        if not name.startswith("mnar"):
            continue
        for lab in labels:
            d_mnar = 100 * (auc(by_name[name], lab) - auc(by_name[name], base))
            parts = []
            for ref, rkey in refs.items():
                d_ref = 100 * (auc(rkey, lab) - auc(rkey, base))
                parts.append(f"vs {ref} {fmt(*bootstrap_diff_ci(d_mnar, d_ref))}")
            out.append(f"- {name}, {VARIANTS[lab]}: " + "; ".join(parts))

    out += ["", "## Q2: who copes (section 11)", ""]
    inv_harm = [f"{VARIANTS[lab]} at {r[1]}" for (_, lab, o), (c, r) in cat.items()
                if lab in INVARIANT and o == "test at 400" and c == "harm"]
    d_harm = [f"{r[1]} ({o})" for (_, lab, o), (c, r) in cat.items() if lab == "social-naive" and c == "harm"]
    d_strong = {name: cat[(by_name[name], "social-naive", "AUC 0–400")][1] for name in ("p_flip=0.5", "disagree=1.0")}
    d_unhurt = all(r[5] > -MARGIN for r in d_strong.values())
    if not inv_harm and d_harm:
        verdict = "**supported**"
    elif inv_harm or (not d_harm and d_unhurt):
        verdict = "**refuted**"
    else:
        verdict = "**inconclusive**"
    out += [f"- policy-invariant variants in harm in test success at 400: {', '.join(inv_harm) or 'none'}",
            f"- D (`social-naive`) in harm (either outcome): {', '.join(d_harm) or 'none'}",
            "- D's AUC difference at the strongest flip and disagreement points: "
            + "; ".join(f"{n} {fmt(*r[4:7])}" for n, r in d_strong.items()),
            "", f"Q2 by the rule: {verdict}.", ""]

    out += ["## Secondary outcomes (section 8; not tested)", "",
            "Greedy test success at 100 and 200, difference to the baseline in points [95% interval]; test return "
            "and turns at 400 (means); thumbs up / down received per learning dialogue (means):", "",
            "| point | condition | test @100 | test @200 | return @400 | turns @400 | up / down a dialogue |",
            "|---|---|---|---|---|---|---|"]
    for key, name in points:
        for lab in [base, *labels]:
            r = runs[(key, lab)]
            cells = []
            for at in (100, 200):
                a = test(key, lab, at)
                cells.append("–" if lab == base else fmt(*(100 * np.array(bootstrap_diff_ci(a, test(key, base, at))))))
            ret, turns = values_at(r, 400, "test_return").mean(), values_at(r, 400, "test_turns").mean()
            up, down = r.learn["appraisals_pos"].mean(), r.learn["appraisals_neg"].mean()
            out.append(f"| {name} | {VARIANTS.get(lab, lab)} | {cells[0]} | {cells[1]} | {ret:.2f} | {turns:.2f} | "
                       f"{up:.2f} / {down:.2f} |")
    out += ["", "A, B and C against D: the difference in AUC 0–400, in points [95% interval]:", ""]
    for key, name in points:
        parts = [f"{VARIANTS[lab]} − D {fmt(*(100 * np.array(bootstrap_diff_ci(auc(key, lab), auc(key, 'social-naive')))))}"
                 for lab in INVARIANT]
        out.append(f"- {name}: " + "; ".join(parts))
    out += ["", "`disagree`: the spread (standard deviation over seeds) of the per-seed AUC difference to the "
            "baseline (the same seed meets the same users and taste in both), in points:", ""]
    for _, name in points:
        if name.startswith("disagree") or name == "noiseless":
            key = by_name[name]
            out.append(f"- {name}: " + "; ".join(
                f"{VARIANTS[lab]} {100 * np.std(auc(key, lab) - auc(key, base), ddof=1):.1f}" for lab in labels))
    codes = sorted({c for r in runs.values() for c in r.code})
    out += ["", f"Units: {sum(len(r.seeds) for r in runs.values())}; code versions: {', '.join(codes)}.", ""]
    print("\n".join(out))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
