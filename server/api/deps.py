"""Dependency aliases of the routers."""

from __future__ import annotations

import asyncio
from typing import Annotated, Any, Callable, TypeVar

from fastapi import Depends, Request

from server.admin import AdminService
from server.service import TrialService


async def _trials(request: Request) -> TrialService:
    """Async, so FastAPI resolves it on the event loop instead of a threadpool hop per request."""
    return request.app.state.trials


async def _admin(request: Request) -> AdminService:
    return request.app.state.admin


Trials = Annotated[TrialService, Depends(_trials)]
T = TypeVar("T")


async def in_thread(request: Request, fn: Callable[..., T], *args: Any) -> T:
    """Run a blocking service call (locks, SQL, the commit) in the app's service threads.

    asyncio's executor hop costs ~45 µs less CPU a request than anyio's worker threads (run_in_threadpool).
    """
    return await asyncio.get_running_loop().run_in_executor(request.app.state.pool, fn, *args)


def trials_of(request: Request) -> TrialService:
    """The running trial's service (a plain parameter: ~25 µs less a request than a dependency)."""
    return request.app.state.trials
Admin = Annotated[AdminService, Depends(_admin)]
