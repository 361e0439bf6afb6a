"""Dependency aliases of the routers."""

from __future__ import annotations

from typing import Annotated

from fastapi import Depends, Request

from server.admin import AdminService
from server.service import TrialService


async def _trials(request: Request) -> TrialService:
    """Async, so FastAPI resolves it on the event loop instead of a threadpool hop per request."""
    return request.app.state.trials


async def _admin(request: Request) -> AdminService:
    return request.app.state.admin


Trials = Annotated[TrialService, Depends(_trials)]
Admin = Annotated[AdminService, Depends(_admin)]
