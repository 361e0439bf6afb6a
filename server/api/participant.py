"""Participant / front-end routes (docs/api.md).

Async handlers that run the service call in the threadpool: one thread hop per request (a sync handler
costs three: its dependency, its body and the validation of its reply).
"""

from __future__ import annotations

from fastapi import APIRouter, Path
from starlette.concurrency import run_in_threadpool

from server.api.deps import Trials
from server.schemas import AppraisalCreate, EndCreate, SessionCreate, TurnCreate

router = APIRouter(prefix="/api/v1", tags=["participant"])
SessionId = Path(min_length=1, max_length=64)


@router.get("/trial")
async def get_trial(trials: Trials) -> dict:
    return trials.public()


@router.post("/sessions", status_code=201)
async def create_session(body: SessionCreate, trials: Trials) -> dict:
    return await run_in_threadpool(trials.create_session, body)


@router.post("/sessions/{session_id}/turns")
async def take_turn(body: TurnCreate, trials: Trials, session_id: str = SessionId) -> dict:
    return await run_in_threadpool(trials.take_turn, session_id, body)


@router.post("/sessions/{session_id}/turns/{index}/appraisal")
async def appraise(body: AppraisalCreate, trials: Trials, index: int = Path(ge=0, le=100000),
                   session_id: str = SessionId) -> dict:
    return await run_in_threadpool(trials.appraise, session_id, index, body)


@router.post("/sessions/{session_id}/end")
async def end_session(trials: Trials, body: EndCreate | None = None, session_id: str = SessionId) -> dict:
    return await run_in_threadpool(trials.end, session_id, body or EndCreate())


@router.get("/sessions/{session_id}")
async def get_session(trials: Trials, session_id: str = SessionId) -> dict:
    return await run_in_threadpool(trials.transcript, session_id)
