"""NLU evaluation on the labelled sets: top-1 exact match, item micro F1 and parse time per utterance.

    .venv/bin/python bench/nlu_eval.py [--domain towninfo|camrestaurants] [--heldout] [--errors]

``--heldout`` scores the smaller set written after the rules (a less optimistic figure).
"""

from __future__ import annotations

import argparse
import platform
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from dm_core.domain import load_domain  # noqa: E402
from dm_core.nlu import Parser  # noqa: E402
from dm_core.nlu.evaluate import evaluate, load_labelled  # noqa: E402

DATA = ROOT / "tests" / "dm_core" / "data" / "nlu"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--domain", default="towninfo")
    ap.add_argument("--heldout", action="store_true", help="use <domain>_heldout.jsonl")
    ap.add_argument("--errors", action="store_true", help="list the utterances whose top parse is wrong")
    args = ap.parse_args(argv)
    domain = load_domain(args.domain)
    records = load_labelled(DATA / f"{domain.key}{'_heldout' if args.heldout else ''}.jsonl")
    t0 = time.perf_counter()
    parser = Parser(domain)
    build = time.perf_counter() - t0
    rep = evaluate(parser, records)
    t0 = time.perf_counter()
    reps = 5
    for _ in range(reps):
        for rec in records:
            parser.parse(rec["text"], context=rec.get("context"))
    per = (time.perf_counter() - t0) / (reps * len(records))
    print(f"domain={domain.key} set={'heldout' if args.heldout else 'main'} n={rep.n} exact_match={rep.exact_match:.3f} "
          f"precision={rep.precision:.3f} recall={rep.recall:.3f} f1={rep.f1:.3f}")
    print(f"parse_ms={per * 1e3:.3f} lexicon_build_ms={build * 1e3:.1f} "
          f"machine={platform.machine()} python={platform.python_version()} {platform.processor() or ''}".rstrip())
    if args.errors:
        for e in rep.errors:
            ctx = f" [{e['context']}]" if e["context"] else ""
            print(f"  {e['text']!r}{ctx}\n      want {e['want']}\n      got  {e['got']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
