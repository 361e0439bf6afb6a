"""``socialdm serve``: check settings, migrate the database, register the trial, run uvicorn."""

from __future__ import annotations

import argparse
import logging
import os

from fastapi import FastAPI

from server import migrate
from server.settings import Settings, SettingsError

log = logging.getLogger("socialdm.server")


def app_factory() -> FastAPI:
    """The app for the settings in the environment (used by uvicorn workers)."""
    from server.app import create_app

    return create_app(Settings())


def run_serve(args: argparse.Namespace) -> int:
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    if getattr(args, "trial", None):
        os.environ["SOCIALDM_TRIAL"] = str(args.trial)
    settings = Settings()
    if settings.dev and not settings.admin_token:
        settings = settings.with_dev_token()
        os.environ["SOCIALDM_ADMIN_TOKEN"] = settings.admin_token
        print(f"dev mode: admin token {settings.admin_token}", flush=True)
    try:
        settings.check()
    except SettingsError as e:
        print(f"socialdm serve: {e}", flush=True)
        return 2
    migrate.upgrade(settings.database_url)
    from server.app import build_service

    build_service(settings).db.dispose()
    import uvicorn

    print(f"socialdm: serving on http://{args.host}:{args.port}/ (admin at /admin)", flush=True)
    uvicorn.run("server.main:app_factory", factory=True, host=args.host, port=int(args.port),
                workers=max(1, int(args.workers)), proxy_headers=True, log_level="info",
                timeout_keep_alive=settings.keep_alive_s,
                access_log=bool(getattr(args, "access_log", False)))
    return 0
