"""Every SQL query of the server; services call these inside the transactions they own."""

from __future__ import annotations

from datetime import datetime
from typing import Any, Sequence

from sqlalchemy import Select, and_, case, delete, func, select, update
from sqlalchemy.orm import Session

from server.models import (Appraisal, Condition, ConsentRecord, DialogueSession, EndAnswer, Participant,
                           PolicySnapshot, PolicyUpdate, Trial, Turn)

# trials and conditions


def get_trial(s: Session, trial_id: str) -> Trial | None:
    return s.get(Trial, trial_id)


def list_trials(s: Session) -> Sequence[Trial]:
    return s.scalars(select(Trial).order_by(Trial.created_at)).all()


def add(s: Session, obj: Any) -> Any:
    s.add(obj)
    s.flush()
    return obj


def conditions_of(s: Session, trial_id: str | None = None) -> Sequence[Condition]:
    q = select(Condition).order_by(Condition.id)
    if trial_id is not None:
        q = q.where(Condition.trial_id == trial_id)
    return s.scalars(q).all()


def get_condition(s: Session, condition_id: int, lock: bool = False) -> Condition | None:
    q = select(Condition).where(Condition.id == condition_id)
    if lock:
        q = q.with_for_update().execution_options(populate_existing=True)
    return s.scalars(q).first()


def condition_head(s: Session, condition_id: int) -> int | None:
    return s.scalar(select(Condition.head_seq).where(Condition.id == condition_id))


def session_counts(s: Session, trial_id: str) -> dict[int, int]:
    rows = s.execute(select(DialogueSession.condition_id, func.count()).where(DialogueSession.trial_id == trial_id)
                     .group_by(DialogueSession.condition_id)).all()
    return {cid: n for cid, n in rows}


def scenario_counts(s: Session, condition_id: int) -> dict[str, int]:
    rows = s.execute(select(DialogueSession.scenario_id, func.count()).where(DialogueSession.condition_id == condition_id)
                     .group_by(DialogueSession.scenario_id)).all()
    return {sid: n for sid, n in rows if sid is not None}

# participants and consent


def get_or_add_participant(s: Session, trial_id: str, pseudonym: str) -> Participant:
    p = s.scalars(select(Participant).where(Participant.trial_id == trial_id, Participant.pseudonym == pseudonym)).first()
    return p if p is not None else add(s, Participant(trial_id=trial_id, pseudonym=pseudonym))


def add_consent(s: Session, **fields: Any) -> ConsentRecord:
    return add(s, ConsentRecord(**fields))

# sessions and turns


def get_session(s: Session, session_id: str, lock: bool = False) -> DialogueSession | None:
    q = select(DialogueSession).where(DialogueSession.id == session_id)
    if lock:
        q = q.with_for_update().execution_options(populate_existing=True)
    return s.scalars(q).first()


def session_condition_id(s: Session, session_id: str) -> int | None:
    return s.scalar(select(DialogueSession.condition_id).where(DialogueSession.id == session_id))


def pseudonym_of(s: Session, participant_id: int) -> str | None:
    return s.scalar(select(Participant.pseudonym).where(Participant.id == participant_id))


def turn_by_client_id(s: Session, session_id: str, turn_id: str) -> Turn | None:
    return s.scalars(select(Turn).where(Turn.session_id == session_id, Turn.turn_id == turn_id)).first()


def get_turn(s: Session, session_id: str, index: int) -> Turn | None:
    return s.scalars(select(Turn).where(Turn.session_id == session_id, Turn.index == index)).first()


def turns_of(s: Session, session_id: str) -> Sequence[Turn]:
    return s.scalars(select(Turn).where(Turn.session_id == session_id).order_by(Turn.index)).all()


def turn_history(s: Session, session_id: str, upto: int) -> Sequence[Any]:
    """Turns 0..upto of a session with only what a transition and the shaper need (no belief, no candidates)."""
    q = (select(Turn.index, Turn.features, Turn.action_index, Turn.reward, Turn.appraisal)
         .where(Turn.session_id == session_id, Turn.index <= upto).order_by(Turn.index))
    return s.execute(q).all()


def set_turn_outcome(s: Session, session_id: str, index: int, values: dict[str, Any]) -> None:
    """Store a completed transition's rewards, appraisal and log entry on its turn row."""
    s.execute(update(Turn).where(Turn.session_id == session_id, Turn.index == index).values(**values))


def expired_session_ids(s: Session, before: datetime, limit: int = 100) -> list[str]:
    q = (select(DialogueSession.id).where(DialogueSession.finalized.is_(False), DialogueSession.last_activity_at < before)
         .order_by(DialogueSession.last_activity_at).limit(limit))
    return list(s.scalars(q).all())

# appraisals and end answers


def appraisal_by_feedback_id(s: Session, session_id: str, feedback_id: str) -> Appraisal | None:
    return s.scalars(select(Appraisal).where(Appraisal.session_id == session_id, Appraisal.feedback_id == feedback_id)).first()


def counted_appraisal(s: Session, session_id: str, index: int) -> int | None:
    """The last on-time rating of system turn ``index`` (the one that counts), or None."""
    q = (select(Appraisal.value).where(Appraisal.session_id == session_id, Appraisal.turn_index == index,
                                       Appraisal.late.is_(False)).order_by(Appraisal.id.desc()).limit(1))
    return s.scalar(q)


def appraisals_of(s: Session, session_id: str) -> Sequence[Appraisal]:
    return s.scalars(select(Appraisal).where(Appraisal.session_id == session_id).order_by(Appraisal.id)).all()


def end_answer_of(s: Session, session_id: str) -> EndAnswer | None:
    return s.scalars(select(EndAnswer).where(EndAnswer.session_id == session_id)).first()

# the policy log


def log_entries(s: Session, condition_id: int, after: int, upto: int) -> Sequence[PolicyUpdate]:
    q = (select(PolicyUpdate).where(PolicyUpdate.condition_id == condition_id, PolicyUpdate.seq > after,
                                    PolicyUpdate.seq <= upto).order_by(PolicyUpdate.seq))
    return s.scalars(q).all()


def count_updates(s: Session, condition_id: int, accepted_only: bool = False) -> int:
    q = select(func.count()).select_from(PolicyUpdate).where(PolicyUpdate.condition_id == condition_id,
                                                              PolicyUpdate.kind == "update")
    if accepted_only:
        q = q.where(PolicyUpdate.accepted.is_(True))
    return int(s.scalar(q) or 0)


def latest_state(s: Session, condition_id: int, upto: int) -> PolicySnapshot | None:
    """The newest stored policy state (checkpoint or snapshot) at or before version ``upto``."""
    q = (select(PolicySnapshot).where(PolicySnapshot.condition_id == condition_id, PolicySnapshot.seq <= upto)
         .order_by(PolicySnapshot.seq.desc(), PolicySnapshot.id.desc()).limit(1))
    return s.scalars(q).first()


def prune_checkpoints(s: Session, condition_id: int, before: int) -> None:
    """Drop automatic checkpoints older than ``before`` (the version-0 one and admin snapshots stay)."""
    s.execute(delete(PolicySnapshot).where(PolicySnapshot.condition_id == condition_id,
                                           PolicySnapshot.kind == "checkpoint", PolicySnapshot.seq > 0,
                                           PolicySnapshot.seq < before))


def get_snapshot(s: Session, snapshot_id: int) -> PolicySnapshot | None:
    return s.get(PolicySnapshot, snapshot_id)


def snapshots_of(s: Session, condition_id: int) -> Sequence[PolicySnapshot]:
    q = (select(PolicySnapshot).where(PolicySnapshot.condition_id == condition_id, PolicySnapshot.kind == "snapshot")
         .order_by(PolicySnapshot.id))
    return s.scalars(q).all()


def set_head(s: Session, condition_id: int, seq: int) -> None:
    s.execute(update(Condition).where(Condition.id == condition_id).values(head_seq=seq))

# admin views


def condition_stats(s: Session, condition_id: int) -> dict[str, Any]:
    sess = s.execute(select(
        func.count(), func.sum(case((DialogueSession.finalized.is_(True), 1), else_=0)),
        func.sum(case((and_(DialogueSession.finalized.is_(True), DialogueSession.success.is_(True)), 1), else_=0)),
        func.avg(case((DialogueSession.finalized.is_(True), DialogueSession.task_return), else_=None)),
    ).where(DialogueSession.condition_id == condition_id)).one()
    turns = s.scalar(select(func.count()).select_from(Turn).join(DialogueSession, Turn.session_id == DialogueSession.id)
                     .where(DialogueSession.condition_id == condition_id)) or 0
    rated = s.scalar(select(func.count()).select_from(Turn).join(DialogueSession, Turn.session_id == DialogueSession.id)
                     .where(DialogueSession.condition_id == condition_id, Turn.appraisal.is_not(None))) or 0
    return {"sessions": int(sess[0] or 0), "ended_sessions": int(sess[1] or 0), "successes": int(sess[2] or 0),
            "avg_return": None if sess[3] is None else float(sess[3]), "turns": int(turns), "rated_turns": int(rated)}


def appraisal_counts(s: Session, session_ids: Sequence[str]) -> dict[str, tuple[int, int]]:
    """(positive, negative) counted ratings per session."""
    if not session_ids:
        return {}
    rows = s.execute(select(Turn.session_id, func.sum(case((Turn.appraisal == 1, 1), else_=0)),
                            func.sum(case((Turn.appraisal == -1, 1), else_=0)))
                     .where(Turn.session_id.in_(list(session_ids))).group_by(Turn.session_id)).all()
    return {sid: (int(p or 0), int(n or 0)) for sid, p, n in rows}


def last_policy_version(s: Session, session_id: str) -> int | None:
    return s.scalar(select(func.max(Turn.policy_version)).where(Turn.session_id == session_id))


def ended_sessions(s: Session, condition_id: int) -> Sequence[DialogueSession]:
    q = (select(DialogueSession).where(DialogueSession.condition_id == condition_id, DialogueSession.finalized.is_(True))
         .order_by(DialogueSession.ended_at, DialogueSession.id))
    return s.scalars(q).all()


def filter_sessions(*, trial_id: str | None = None, condition_id: int | None = None, outcome: str | None = None,
                    since: datetime | None = None, until: datetime | None = None) -> Select:
    q = select(DialogueSession)
    if trial_id is not None:
        q = q.where(DialogueSession.trial_id == trial_id)
    if condition_id is not None:
        q = q.where(DialogueSession.condition_id == condition_id)
    if outcome == "success":
        q = q.where(DialogueSession.finalized.is_(True), DialogueSession.success.is_(True))
    elif outcome == "failure":
        q = q.where(DialogueSession.finalized.is_(True), DialogueSession.success.is_not(True))
    elif outcome == "open":
        q = q.where(DialogueSession.finalized.is_(False))
    if since is not None:
        q = q.where(DialogueSession.started_at >= since)
    if until is not None:
        q = q.where(DialogueSession.started_at < until)
    return q


def list_sessions(s: Session, limit: int, offset: int, **filters: Any) -> Sequence[DialogueSession]:
    q = filter_sessions(**filters).order_by(DialogueSession.started_at, DialogueSession.id).limit(limit).offset(offset)
    return s.scalars(q).all()


def condition_names(s: Session) -> dict[int, str]:
    return {cid: name for cid, name in s.execute(select(Condition.id, Condition.name)).all()}


def pseudonyms(s: Session, participant_ids: Sequence[int]) -> dict[int, str]:
    if not participant_ids:
        return {}
    rows = s.execute(select(Participant.id, Participant.pseudonym).where(Participant.id.in_(list(participant_ids)))).all()
    return dict(rows)


def count_export(s: Session, **filters: Any) -> tuple[int, int]:
    """(turn rows, sessions) an export with these filters holds."""
    sub = filter_sessions(**filters).with_only_columns(DialogueSession.id).subquery()
    sessions = s.scalar(select(func.count()).select_from(sub)) or 0
    rows = s.scalar(select(func.count()).select_from(Turn).where(Turn.session_id.in_(select(sub.c.id)))) or 0
    return int(rows), int(sessions)


def export_batch(s: Session, batch: int, offset: int, **filters: Any) -> list[tuple[DialogueSession, Turn]]:
    """One batch of (session, turn) pairs of the filtered sessions, in session then turn order."""
    sub = filter_sessions(**filters).with_only_columns(DialogueSession.id).subquery()
    q = (select(DialogueSession, Turn).join(Turn, Turn.session_id == DialogueSession.id)
         .where(DialogueSession.id.in_(select(sub.c.id)))
         .order_by(DialogueSession.started_at, DialogueSession.id, Turn.index).limit(batch).offset(offset))
    return [(r[0], r[1]) for r in s.execute(q).all()]
