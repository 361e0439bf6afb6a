"""``socialdm parse``: utterances to act N-best lists, one JSON object per utterance."""

from __future__ import annotations

import argparse
import json
import math
import sys

from dm_core.domain import load_domain
from dm_core.nlu.parser import Parser


def _record(parser: Parser, text: str) -> str:
    nbest = [{"acts": a, "score": math.floor(s * 1e4) / 1e4} for a, s in parser.parse(text)]
    return json.dumps({"text": text, "nbest": nbest})


def run_parse(args: argparse.Namespace) -> int:
    """Parse ``args.text`` (words of one utterance) or, without it, each line of stdin."""
    parser = Parser(load_domain(args.domain))
    if args.text:
        print(_record(parser, " ".join(args.text)))
        return 0
    for line in sys.stdin:
        print(_record(parser, line.rstrip("\n")), flush=True)
    return 0
