"""NLU on real users' words: the CamRestaurants parser on DSTC2's calls against the calls' labelled acts.

Each user turn of the calls in DSTC2's format (``dm_core.tracking.dstc2``) is parsed from its human transcription
(``--source transcription``, the default) or from the live ASR N-best (``asr``), with the system act it answered as
context, the way ``socialdm track`` reads it (``dm_core.tracking.tracker.user_nbest``); ``slu`` takes the calls' own
SLU N-best instead of our parser, the challenge system's figure on the same speech. The most probable act is scored
against the turn's ``semantics`` label (our act strings; ``this=dontcare`` given to the slot just asked) as
``bench/nlu_eval.py`` scores the written sets: top-1 exact match and item micro P/R/F1, and the same per act type.
Our ``negate(s=v)`` is by definition a negate and an inform of v (``dm_core.belief.acts_info``), which is how DSTC2
labels "no, v", so both sides are read that way. ``--half`` takes every other call (``even``: the calls looked at
while developing; ``odd``: the ones kept out of sight), ``--errors N`` prints the N most frequent (wanted, got)
pairs of act types and an example of each.

    .venv/bin/python bench/nlu_dstc2.py [--data ../shared/data/dstc2] [--source transcription|asr|slu]
        [--half even|odd|all] [--errors N]
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from dm_core import acts  # noqa: E402
from dm_core.domain import load_domain  # noqa: E402
from dm_core.nlu import Parser  # noqa: E402
from dm_core.nlu.evaluate import items, score  # noqa: E402
from dm_core.tracking.dstc2 import read_calls  # noqa: E402
from dm_core.tracking.tracker import SOURCES, user_nbest  # noqa: E402


def split_negate(act_string: str) -> str:
    """``negate(s=v)`` as ``negate()|inform(s=v)``: the form DSTC2's labels give "no, v", the same act to the belief."""
    out: list[acts.Act] = []
    for a in acts.parse(act_string):
        if a.type == "negate" and a.items:
            out += [acts.Act("negate"), acts.Act("inform", a.items)]
        else:
            out.append(a)
    return acts.format(out)


def records(data: Path, half: str) -> list[dict]:
    """One labelled record per user turn of the chosen calls (turns with no transcription left out)."""
    calls = read_calls(data)
    if half != "all":
        calls = calls[0 if half == "even" else 1::2]
    return [{"text": t.transcription, "acts": split_negate(t.user_label), "context": t.system_act, "turn": t}
            for c in calls for t in c.turns if t.transcription.strip()]


def _types(act_string: str) -> str:
    return "|".join(sorted(a.type for a in acts.parse(act_string))) or "null"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=Path, default=ROOT.parent / "shared" / "data" / "dstc2")
    ap.add_argument("--source", choices=SOURCES, default="transcription")
    ap.add_argument("--half", choices=["even", "odd", "all"], default="all")
    ap.add_argument("--errors", type=int, default=0, metavar="N")
    args = ap.parse_args(argv)
    recs = records(args.data, args.half)
    parser = Parser(load_domain("camrestaurants"))
    parsed = [split_negate(max(user_nbest(r["turn"], args.source, parser), key=lambda h: h[1])[0]) for r in recs]
    rep = score(recs, parsed)
    print(f"DSTC2 {args.source}, calls={args.half} turns={rep.n} exact_match={rep.exact_match:.3f} "
          f"precision={rep.precision:.3f} recall={rep.recall:.3f} f1={rep.f1:.3f}")
    tp: Counter = Counter()
    want_n: Counter = Counter()
    have_n: Counter = Counter()
    for rec, got in zip(recs, parsed):
        want, have = items(rec["acts"]), items(got)
        for key, n in (want & have).items():
            tp[key[0]] += n
        for key, n in want.items():
            want_n[key[0]] += n
        for key, n in have.items():
            have_n[key[0]] += n
    print(f"{'act type':10} {'labelled':>8} {'parsed':>7} {'P':>6} {'R':>6} {'F1':>6}")
    for t in sorted(want_n | have_n, key=lambda k: -want_n[k]):
        p = tp[t] / have_n[t] if have_n[t] else 0.0
        r = tp[t] / want_n[t] if want_n[t] else 0.0
        f = 2 * p * r / (p + r) if p + r else 0.0
        print(f"{t:10} {want_n[t]:8d} {have_n[t]:7d} {p:6.3f} {r:6.3f} {f:6.3f}")
    if args.errors:
        pairs: Counter = Counter()
        example: dict = {}
        for e in rep.errors:
            key = (_types(e["want"]), _types(e["got"]))
            pairs[key] += 1
            example.setdefault(key, e)
        print(f"most frequent mismatches (of {len(rep.errors)}), wanted types -> parsed types:")
        for (want, got), n in pairs.most_common(args.errors):
            e = example[(want, got)]
            print(f"  {n:5d}  {want} -> {got}: {e['text']!r} [{e['context']}] want {e['want']} got {e['got']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
