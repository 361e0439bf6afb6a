"""Participant / front-end routes (docs/api.md).

Async handlers that run the service call in the service thread pool: one thread hop per request (a sync
handler costs three: its dependency, its body and the validation of its reply). The hot routes take the
service from the request instead of a dependency.
"""

from __future__ import annotations

from fastapi import APIRouter, Path, Request

from server.api.deps import Trials, in_thread, trials_of
from server.errors import TooManyRequests
from server.schemas import AppraisalCreate, EndCreate, SessionCreate, TurnCreate, errors

router = APIRouter(prefix="/api/v1", tags=["participant"])
SessionId = Path(min_length=1, max_length=64)


@router.get("/trial")
async def get_trial(trials: Trials) -> dict:
    return trials.public()


@router.post("/sessions", status_code=201, responses=errors(413, 422, 429))
async def create_session(body: SessionCreate, request: Request) -> dict:
    if body.participant_id is not None:
        wait = request.app.state.participant_starts.allow(body.participant_id)
        if wait > 0:
            raise TooManyRequests("too many new sessions for this participant; try again shortly", wait)
    return await in_thread(request, trials_of(request).create_session, body)


@router.post("/sessions/{session_id}/turns", responses=errors(404, 409, 410, 413, 422, 429))
async def take_turn(body: TurnCreate, request: Request, session_id: str = SessionId) -> dict:
    return await in_thread(request, trials_of(request).take_turn, session_id, body)


@router.post("/sessions/{session_id}/turns/{index}/appraisal", responses=errors(404, 413, 422, 429))
async def appraise(body: AppraisalCreate, request: Request, index: int = Path(ge=0, le=100000),
                   session_id: str = SessionId) -> dict:
    return await in_thread(request, trials_of(request).appraise, session_id, index, body)


@router.post("/sessions/{session_id}/end", responses=errors(404, 409, 413, 422, 429))
async def end_session(request: Request, body: EndCreate | None = None, session_id: str = SessionId) -> dict:
    return await in_thread(request, trials_of(request).end, session_id, body or EndCreate())


@router.get("/sessions/{session_id}", responses=errors(404, 422, 429))
async def get_session(request: Request, session_id: str = SessionId) -> dict:
    return await in_thread(request, trials_of(request).transcript, session_id)
