"""Greedy test success of every condition of a study at one test checkpoint, mean [95% BCa interval] over seeds.

The report's tables show the study's primary checkpoints; this reads any other test checkpoint from the same
units (e.g. a protocol's secondary outcome). Usage: python tools/test_success_at.py CONFIG RUN_DIR DIALOGUES
(e.g. ``e1-his-scratch docs/results/e1-his-scratch 300``).
"""

from __future__ import annotations

import sys
from pathlib import Path

from dm_core.experiments.config import load_study
from dm_core.experiments.report import format_mean, load_runs, values_at


def main(argv: list[str]) -> int:
    config, run_dir, at = argv[0], Path(argv[1]), int(argv[2])
    study = load_study(config)
    for (setting, label), r in load_runs(study, run_dir).items():
        values = values_at(r, at, "test_success")
        print(f"{setting} {label}: " + (f"no greedy test at {at}" if values is None
                                        else format_mean(values, pct=True)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
