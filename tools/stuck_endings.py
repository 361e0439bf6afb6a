"""How a study's stuck seeds end their dialogues (protocol aneg-stuck-covariance, section 3).

A seed is stuck when its greedy test success at the last checkpoint is below ``report.STUCK`` (50%), as in the
study reports. For each condition the
script prints the stuck seeds and how their last 100 training dialogues ended: closed by the system's bye
within 2 turns, left by the user after a failure, or otherwise. Fisher's exact test compares the stuck
counts of two conditions (``--compare A B``). Usage::

    python tools/stuck_endings.py runs/aneg-stuck-covariance/units --compare social-neg social-neg-full
"""

from __future__ import annotations

import argparse
import collections
import csv
import json
import re
from pathlib import Path

from dm_core.experiments.report import STUCK
from dm_core.experiments.stats import fisher_exact

UNIT = re.compile(r"^(?P<cond>.+?)__(?P<setting>.+)__s(?P<seed>\d+)\.csv$")


def ending(row: dict[str, str]) -> str:
    """The class of one training dialogue's ending."""
    if row["success"] == "1":
        return "success"
    if row["ended_by"] == "system" and int(row["turns"]) <= 2:
        return "closes at once"
    if row["ended_by"] == "user":
        return "the user leaves"
    return "other failure"


def read(units: Path) -> dict[str, list[dict]]:
    """Per condition label, one record per seed: its final test success and its last 100 training endings."""
    out: dict[str, list[dict]] = collections.defaultdict(list)
    for f in sorted(units.glob("*.csv")):
        m = UNIT.match(f.name)
        if m is None:
            continue
        tests = list(csv.DictReader(open(f.with_suffix(".test.csv"))))
        rows = list(csv.DictReader(open(f)))[-100:]
        out[m["cond"]].append({"seed": int(m["seed"]), "test": float(tests[-1]["test_success"]),
                               "endings": dict(collections.Counter(ending(r) for r in rows).most_common())})
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("units", type=Path)
    ap.add_argument("--compare", nargs=2, metavar=("A", "B"))
    args = ap.parse_args()
    data = read(args.units)
    report: dict = {}
    for cond, seeds in data.items():
        stuck = [s for s in seeds if s["test"] < STUCK]
        total = collections.Counter()
        for s in stuck:
            total.update(s["endings"])
        report[cond] = {"seeds": len(seeds), "stuck": len(stuck), "stuck_seeds": [s["seed"] for s in stuck],
                        "stuck_endings_last_100": dict(total.most_common())}
    if args.compare:
        a, b = (report[c] for c in args.compare)
        table = [[a["stuck"], a["seeds"] - a["stuck"]], [b["stuck"], b["seeds"] - b["stuck"]]]
        report["fisher"] = {"conditions": args.compare, "table": table,
                            "p": fisher_exact(a["stuck"], a["seeds"], b["stuck"], b["seeds"])}
    print(json.dumps(report, indent=1))


if __name__ == "__main__":
    main()
