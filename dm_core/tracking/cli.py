"""``socialdm track``: replay DSTC2-format calls through our NLU and belief, score them, write tracker output."""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from dm_core.belief import BeliefConfig
from dm_core.domain import load_domain
from dm_core.nlu import Parser
from dm_core.tracking.dstc2 import read_calls
from dm_core.tracking.fit import cross_validate, load_fitted
from dm_core.tracking.scoring import Scorer
from dm_core.tracking.tracker import TurnOutput, track_call, track_focus


def _challenge_turn(out: TurnOutput) -> dict:
    """One turn in the challenge's tracker-output format."""
    return {"goal-labels": out.slots,
            "goal-labels-joint": [{"slots": g, "score": p} for g, p in out.joint],
            "requested-slots": out.requested,
            "method-label": {}}


def run_track(args: argparse.Namespace) -> int:
    """Track every listed call (or the first --limit), print the scores as JSON, optionally the output file."""
    domain = load_domain(args.domain)
    parser = Parser(domain)
    calls = read_calls(Path(args.data), Path(args.flist) if args.flist else None, args.limit)
    if getattr(args, "fit", None):
        report = cross_validate(calls, domain, parser, Path(args.fit), max(args.folds, 2), args.sample, args.seed)
        print(json.dumps(report, indent=1))
        return 0
    config, asr_power = load_fitted(Path(args.config)) if args.config else (None, 1.0)
    folds = args.folds if args.folds > 1 else 1
    scorers = [Scorer() for _ in range(folds)]
    total = Scorer()
    sessions = []
    start = time.perf_counter()
    for i, call in enumerate(calls):
        if getattr(args, "tracker", "his") == "focus":
            outputs = track_focus(call)
        else:
            outputs = track_call(call, domain, parser, args.source, config, asr_power)
        scorers[i % folds].add_call(call, outputs)
        total.add_call(call, outputs)
        if args.output:
            sessions.append({"session-id": call.session_id, "turns": [_challenge_turn(o) for o in outputs]})
    report = {"calls": len(calls), "tracker": getattr(args, "tracker", "his"), "source": args.source, "seconds": round(time.perf_counter() - start, 1),
              "config": (config or BeliefConfig()).to_dict(), "asr_power": asr_power, "all": total.report()}
    if folds > 1:
        report["folds"] = [s.report() for s in scorers]
    if args.output:
        Path(args.output).write_text(json.dumps({"dataset": Path(args.data).name, "sessions": sessions,
                                                 "wall-time": report["seconds"]}))
    print(json.dumps(report, indent=1))
    return 0
