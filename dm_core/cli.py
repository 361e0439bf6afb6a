"""The dialogue-manager subcommands of ``socialdm`` (parse, chat, track, simulate, train, experiment).

Each handler lives next to what it runs and is imported only when its command is used.
"""

from __future__ import annotations

import argparse
import importlib
from typing import Callable


def _lazy(target: str) -> Callable[[argparse.Namespace], int]:
    module, _, func = target.partition(":")

    def run(args: argparse.Namespace) -> int:
        return getattr(importlib.import_module(module), func)(args) or 0

    return run


def _add_appraisal_noise(p: argparse.ArgumentParser) -> None:
    """The simulated user's appraisal noise forms (docs/simulation.md); left out, the ratings are noiseless."""
    g = p.add_argument_group("appraisal noise (each a probability in [0, 1]; docs/simulation.md)")
    g.add_argument("--p-flip", type=float, default=None, help="flip a rating's polarity (default 0)")
    g.add_argument("--coverage", type=float, default=None, help="share of replies rated: missing ratings (default 1)")
    g.add_argument("--coverage-neg", type=float, default=None,
                   help="share of replies the user judges bad that are rated (default: --coverage)")
    g.add_argument("--delay", type=float, default=None,
                   help="a rating comes one turn late, credited to the next system turn (default 0)")
    g.add_argument("--disagree", type=float, default=None,
                   help="share of ratings that judge the system's style (the user's taste), not the task (default 0)")


def add_commands(sub: argparse._SubParsersAction) -> None:
    """Register the dm_core commands on a subparsers object."""
    p = sub.add_parser("parse", help="parse utterances into dialogue acts (JSON lines)")
    p.add_argument("--domain", default="towninfo")
    p.add_argument("text", nargs="*", help="an utterance; without it, one utterance per line from stdin")
    p.set_defaults(func=_lazy("dm_core.nlu.cli:run_parse"))

    p = sub.add_parser("chat", help="talk to the dialogue manager in the terminal")
    p.add_argument("--domain", default="towninfo")
    p.add_argument("--policy", default="expert", help="'expert' or a policy file")
    p.add_argument("--verbose", action="store_true", help="show partitions and the summary action each turn")
    p.add_argument("--seed", type=int, default=0)
    p.set_defaults(func=_lazy("dm_core.chat:run_chat"))

    p = sub.add_parser("track", help="replay DSTC2-format calls through the NLU and belief and score them")
    p.add_argument("data", help="folder of calls with one .flist file (DSTC2's layout)")
    p.add_argument("--flist", help="the list of calls (default: the .flist file in the folder)")
    p.add_argument("--domain", default="camrestaurants")
    p.add_argument("--source", default="asr", choices=("asr", "transcription", "slu"),
                   help="the user's words: live ASR N-best, transcription, or the call's own SLU N-best")
    p.add_argument("--tracker", default="his", choices=("his", "focus"),
                   help="our NLU and HIS belief, or DSTC2's focus baseline on the calls' own SLU")
    p.add_argument("--config", help="a fitted parameter file (--fit writes one; default: BeliefConfig())")
    p.add_argument("--limit", type=int, help="only the first N calls")
    p.add_argument("--folds", type=int, default=1, help="also report the scores of call i in fold i mod N")
    p.add_argument("--output", help="write the challenge's tracker-output JSON here")
    p.add_argument("--fit", metavar="OUT", help="cross-validate the fit over --folds folds of calls, then fit "
                                                "on all of them and write the parameters to OUT")
    p.add_argument("--sample", type=int, default=120, help="calls per fit on which the settings are searched")
    p.add_argument("--seed", type=int, default=0)
    p.set_defaults(func=_lazy("dm_core.tracking.cli:run_track"))

    p = sub.add_parser("simulate", help="run test dialogues against the simulated user")
    p.add_argument("--domain", default="towninfo")
    p.add_argument("--policy", default="expert", help="'expert', 'random' or a policy file")
    p.add_argument("--dialogues", type=int, default=500)
    p.add_argument("--error-rate", type=float, default=0.15)
    p.add_argument("--nbest", type=int, default=3)
    p.add_argument("--profile", default="average")
    p.add_argument("--user", default="socialdm", help="the simulated user by name (dm_core/simulation/data/users.json)")
    p.add_argument("--error-model", default="beta", help="the error model by name: beta (3-best) or dstc2")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json", action="store_true")
    _add_appraisal_noise(p)
    p.set_defaults(func=_lazy("dm_core.experiments.cli:run_simulate"))

    p = sub.add_parser("train", help="train a policy online against the simulated user")
    p.add_argument("--domain", default="towninfo")
    p.add_argument("--condition", default="baseline")
    p.add_argument("--dialogues", type=int, default=1000)
    p.add_argument("--error-rate", type=float, default=0.15)
    p.add_argument("--nbest", type=int, default=3)
    p.add_argument("--profile", default="average")
    p.add_argument("--user", default="socialdm", help="the simulated user by name (dm_core/simulation/data/users.json)")
    p.add_argument("--error-model", default="beta", help="the error model by name: beta (3-best) or dstc2")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", required=True, help="where to save the trained policy (JSON)")
    p.add_argument("--covariance", default="full", choices=["full", "per-action"],
                   help="KTD's covariance: full (default) or per-action, block-diagonal (docs/learning.md)")
    p.add_argument("--action-set", default=None, help="the summary actions by name: his (default) or pydial")
    p.add_argument("--scratch", action="store_true",
                   help="no masks beyond feasibility, bye open, an inapplicable choice wastes the turn")
    p.add_argument("--json", action="store_true")
    _add_appraisal_noise(p)
    p.set_defaults(func=_lazy("dm_core.experiments.cli:run_train"))

    p = sub.add_parser("experiment", help="run a study from a config file (TOML)")
    p.add_argument("config")
    p.add_argument("--out", default=None, help="output folder (default: runs/<study name>)")
    p.add_argument("--workers", type=int, default=None, help="local processes (default: one per CPU)")
    p.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                   help="run the units on this Dask scheduler's workers instead of a local process pool")
    p.add_argument("--seeds", type=int, default=None, help="override the number of seeds")
    p.add_argument("--dialogues", type=int, default=None, help="override the dialogues per run")
    p.add_argument("--action-set", default=None, help="override every condition's action set (his, pydial)")
    p.add_argument("--scratch", action="store_true", help="run every condition from scratch (see train --scratch)")
    p.set_defaults(func=_lazy("dm_core.experiments.cli:run_experiment"))


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="socialdm", description=__doc__.splitlines()[0])
    add_commands(parser.add_subparsers(dest="command", required=True))
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return int(args.func(args))
