"""Copy finished studies' summaries and curves from runs/ into docs/results/<study>/ (run after `socialdm experiment`).

Usage: python tools/publish_results.py [STUDY ...]   (default: every folder under runs/ with a summary.md)
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def publish(study_dir: Path) -> Path:
    dest = ROOT / "docs" / "results" / study_dir.name
    dest.mkdir(parents=True, exist_ok=True)
    for png in study_dir.glob("curves_*.png"):
        shutil.copy2(png, dest / png.name)
    shutil.copy2(study_dir / "summary.md", dest / "summary.md")
    shutil.copy2(study_dir / "study.json", dest / "study.json")
    if (study_dir / "transfer.md").exists():
        shutil.copy2(study_dir / "transfer.md", dest / "transfer.md")
    return dest


def main(argv: list[str]) -> int:
    runs = ROOT / "runs"
    dirs = [runs / name for name in argv] or sorted(p for p in runs.iterdir() if (p / "summary.md").exists())
    for d in dirs:
        print(f"{d.name}: {publish(d)}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
