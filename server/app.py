"""The FastAPI application: routers, error handlers, limits, static pages, the idle-session sweep."""

from __future__ import annotations

import asyncio
import logging
from concurrent.futures import ThreadPoolExecutor
from contextlib import asynccontextmanager
from pathlib import Path
from typing import AsyncIterator, Callable

from fastapi import FastAPI
from fastapi.responses import FileResponse, RedirectResponse
from fastapi.staticfiles import StaticFiles
from fastapi_offline import FastAPIOffline
from starlette.concurrency import run_in_threadpool

from server.admin import AdminService
from server.api import admin as admin_routes, openapi, ops, participant
from server.errors import install_error_handlers
from server.limits import BodyLimit, Buckets, RateLimit
from server.service import TrialService
from server.settings import Settings
from server.trial import load_trial

log = logging.getLogger("socialdm.server")
WEB_DIR = Path(__file__).resolve().parent.parent / "web"


def _web_dir() -> Path | None:
    try:
        import web

        return Path(list(web.__path__)[0])
    except ImportError:
        return WEB_DIR if WEB_DIR.is_dir() else None


def build_service(settings: Settings) -> TrialService:
    config, base = load_trial(settings.trial)
    trials = TrialService(settings, config, base)
    trials.register()
    return trials


def create_app(settings: Settings, trials: TrialService | None = None, sweep: bool = True) -> FastAPI:
    """The app for ``settings``; the database must already be migrated (``server.migrate.upgrade``)."""
    settings.check()
    trials = trials or build_service(settings)

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        task = asyncio.create_task(_sweeper(trials, settings.sweep_interval_s)) if sweep else None
        try:
            yield
        finally:
            if task:
                task.cancel()

    # FastAPIOffline: /docs and /redoc load their scripts from the package, not from a CDN (offline labs).
    app = FastAPIOffline(title="socialdm trial server", version="0.1.0", lifespan=lifespan,
                         description="Live trials of a HIS + KTD-Q dialogue manager learning from users' appraisals.",
                         telemetry={"tracing": False, "metrics": False, "logs": False})
    app.state.settings = settings
    app.state.pool = ThreadPoolExecutor(settings.service_threads, thread_name_prefix="socialdm-service")
    app.state.trials = trials
    app.state.admin = AdminService(trials)
    install_error_handlers(app)
    app.include_router(participant.router)
    app.include_router(admin_routes.router)
    app.include_router(ops.router)
    openapi.install(app, trials)
    web = _web_dir()
    if web is not None:
        if (web / "admin").is_dir():
            app.add_route("/admin", _to_admin, methods=["GET"], include_in_schema=False)
            app.mount("/admin", StaticFiles(directory=web / "admin", html=True), name="admin")
        if (web / "participant").is_dir():
            for path, endpoint in _page_routes(web / "participant"):
                app.add_route(path, endpoint, methods=["GET"], include_in_schema=False)
    off = settings.rate_limit_per_minute == 0
    app.add_middleware(RateLimit, per_session=settings.rate_limit_per_minute,
                       sessions_per_ip=0 if off else settings.sessions_per_ip_per_minute)
    app.state.participant_starts = Buckets(0 if off else settings.sessions_per_participant_per_minute)
    app.add_middleware(openapi.KnownQuery, api=app)
    app.add_middleware(BodyLimit, max_bytes=settings.max_body_bytes)
    return app


async def _to_admin(_: object) -> RedirectResponse:
    """``/admin``, the address the docs give, is the dashboard at ``/admin/``."""
    return RedirectResponse("/admin/", status_code=308)


def _page_routes(folder: Path) -> list[tuple[str, Callable]]:
    """A route per file of the participant page, ``/`` for its index.

    Not a static mount at ``/``: a catch-all would answer every path and method (a wrong method on an API
    route would get the mount's 405 or 404 instead of the route's 405 with its own Allow header).
    """
    def serve(path: Path):
        async def endpoint(_: object) -> FileResponse:
            return FileResponse(path)
        return endpoint

    files = sorted(p for p in folder.iterdir() if p.is_file() and p.suffix in {".html", ".js", ".css", ".svg", ".png"})
    routes = [(f"/{p.name}", serve(p)) for p in files]
    if (folder / "index.html").is_file():
        routes.append(("/", serve(folder / "index.html")))
    return routes


async def _sweeper(trials: TrialService, every: float) -> None:
    while True:
        await asyncio.sleep(every)
        try:
            n = await run_in_threadpool(trials.sweep)
            if n:
                log.info("expired %d idle sessions", n)
        except Exception:
            log.exception("idle-session sweep failed; retrying at the next interval")
