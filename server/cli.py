"""``socialdm``: the dialogue-manager commands plus ``serve`` (the trial server)."""

from __future__ import annotations

import argparse
import importlib
import sys

from dm_core.cli import add_commands


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="socialdm", description="socialdm: a learning dialogue manager for live trials")
    sub = parser.add_subparsers(dest="command", required=True)
    add_commands(sub)
    p = sub.add_parser("serve", help="run the trial server (web pages + REST API)")
    p.add_argument("--host", default="127.0.0.1")
    p.add_argument("--port", type=int, default=8000)
    p.add_argument("--workers", type=int, default=1)
    p.add_argument("--trial", default=None, help="trial config (TOML or YAML); default: the TownInfo demo trial, "
                   "server/trials/default.toml, which a new trial config starts from")
    p.add_argument("--access-log", action="store_true",
                   help="log every request (uvicorn's access log; off by default, it costs ~0.3 ms of CPU a request)")
    p.set_defaults(func=lambda a: importlib.import_module("server.main").run_serve(a))
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return int(args.func(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
