"""Dependency aliases of the routers."""

from __future__ import annotations

from typing import Annotated

from fastapi import Depends, Request

from server.admin import AdminService
from server.service import TrialService


def _trials(request: Request) -> TrialService:
    return request.app.state.trials


def _admin(request: Request) -> AdminService:
    return request.app.state.admin


Trials = Annotated[TrialService, Depends(_trials)]
Admin = Annotated[AdminService, Depends(_admin)]
