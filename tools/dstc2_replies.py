"""How DSTC2's callers reply to a system inform about a venue: an offer (it states constraint values) against an
answer (only attributes asked about: phone, address, ...; ``dm_core.acts.is_answer``), counted by the labelled
user act types; and whether a nameless ``confirm(s=v)`` after either ("is it cheap?") puts v into the turn's
labelled goal.

    python tools/dstc2_replies.py ../shared/data/dstc2        # the 1,612 training calls (dstc2_train.flist)
"""

from __future__ import annotations

import argparse
import collections
from pathlib import Path

from dm_core import acts
from dm_core.domain import load_domain
from dm_core.tracking.dstc2 import read_calls


def count_replies(root: Path) -> dict[str, collections.Counter]:
    """Per kind of system inform ('offer', 'answer'), the counts of the labelled user turns' act-type sets; and
    under 'confirm', the nameless confirm items after either, by what the labelled goal did with the value."""
    informable = load_domain("camrestaurants").informable
    flist = root / "dstc2_train.flist"
    out = {"offer": collections.Counter(), "answer": collections.Counter(), "confirm": collections.Counter()}
    for call in read_calls(root, flist if flist.exists() else None):
        before: dict[str, str] = {}
        for turn in call.turns:
            parsed = acts.parse(turn.system_act) if turn.system_act else ()
            if any(a.type == "inform" and a.value_of("name") not in (None, "none") for a in parsed):
                kind = "answer" if acts.is_answer(parsed, informable) else "offer"
                user = acts.parse(turn.user_label)
                out[kind]["|".join(sorted({a.type for a in user}))] += 1
                for a in user:
                    if a.type == "confirm" and a.value_of("name") is None:
                        for s, v in a.pairs():
                            out["confirm"]["the goal had it already" if before.get(s) == v else
                                           "the goal takes it" if turn.goal.get(s) == v else "the goal does not take it"] += 1
            before = dict(turn.goal)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("root", type=Path, help="the DSTC2 data folder (its README gives the format)")
    args = ap.parse_args()
    counts_by_kind = count_replies(args.root)
    confirms = counts_by_kind.pop("confirm")
    for kind, counts in counts_by_kind.items():
        total = sum(counts.values())
        negate = sum(n for types, n in counts.items() if "negate" in types.split("|"))
        print(f"after an {kind}: {total} user turns, {negate} with a negate")
        for types, n in counts.most_common(8):
            print(f"  {n:5d}  {types}")
    print(f"nameless confirm items after an offer or an answer: {sum(confirms.values())}")
    for what, n in confirms.most_common():
        print(f"  {n:5d}  {what}")


if __name__ == "__main__":
    main()
