"""How DSTC2's callers reply to a system inform about a venue: an offer (it states constraint values) against an
answer (only attributes asked about: phone, address, ...; ``dm_core.acts.is_answer``), counted by the labelled
user act types.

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
    """Per kind of system inform ('offer', 'answer'), the counts of the labelled user turns' act-type sets."""
    informable = load_domain("camrestaurants").informable
    flist = root / "dstc2_train.flist"
    out = {"offer": collections.Counter(), "answer": collections.Counter()}
    for call in read_calls(root, flist if flist.exists() else None):
        for turn in call.turns:
            parsed = acts.parse(turn.system_act) if turn.system_act else ()
            if not any(a.type == "inform" and a.value_of("name") not in (None, "none") for a in parsed):
                continue
            kind = "answer" if acts.is_answer(parsed, informable) else "offer"
            out[kind]["|".join(sorted({a.type for a in acts.parse(turn.user_label)}))] += 1
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("root", type=Path, help="the DSTC2 data folder (its README gives the format)")
    args = ap.parse_args()
    for kind, counts in count_replies(args.root).items():
        total = sum(counts.values())
        negate = sum(n for types, n in counts.items() if "negate" in types.split("|"))
        print(f"after an {kind}: {total} user turns, {negate} with a negate")
        for types, n in counts.most_common(8):
            print(f"  {n:5d}  {types}")


if __name__ == "__main__":
    main()
