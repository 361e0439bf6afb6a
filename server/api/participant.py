"""Participant / front-end routes (docs/api.md). Sync handlers: the numeric work runs in the threadpool."""

from __future__ import annotations

from fastapi import APIRouter, Path

from server.api.deps import Trials
from server.schemas import AppraisalCreate, EndCreate, SessionCreate, TurnCreate

router = APIRouter(prefix="/api/v1", tags=["participant"])
SessionId = Path(min_length=1, max_length=64)


@router.get("/trial")
def get_trial(trials: Trials) -> dict:
    return trials.public()


@router.post("/sessions", status_code=201)
def create_session(body: SessionCreate, trials: Trials) -> dict:
    return trials.create_session(body)


@router.post("/sessions/{session_id}/turns")
def take_turn(body: TurnCreate, trials: Trials, session_id: str = SessionId) -> dict:
    return trials.take_turn(session_id, body)


@router.post("/sessions/{session_id}/turns/{index}/appraisal")
def appraise(body: AppraisalCreate, trials: Trials, index: int = Path(ge=0, le=100000),
             session_id: str = SessionId) -> dict:
    return trials.appraise(session_id, index, body)


@router.post("/sessions/{session_id}/end")
def end_session(trials: Trials, body: EndCreate | None = None, session_id: str = SessionId) -> dict:
    return trials.end(session_id, body or EndCreate())


@router.get("/sessions/{session_id}")
def get_session(trials: Trials, session_id: str = SessionId) -> dict:
    return trials.transcript(session_id)
