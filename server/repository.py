"""Every SQL query of the server; services call these inside the transactions they own.

The statements of a turn, an appraisal and a session's end are Core statements built once at import, with
bound parameters, so SQLAlchemy's statement cache compiles each once; they run through ``Session.execute``.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime
from typing import Any, Sequence

from sqlalchemy import Select, and_, bindparam, case, delete, func, insert, select, update
from sqlalchemy.orm import Session
from sqlalchemy.orm.attributes import set_committed_value

from server.models import (Appraisal, Condition, ConsentRecord, DialogueSession, EndAnswer, Participant,
                           PolicySnapshot, PolicyUpdate, Trial, Turn)

_T = Turn.__table__.c
_A = Appraisal.__table__.c
_S = DialogueSession.__table__.c
_C = Condition.__table__.c
_SID, _IDX = bindparam("sid"), bindparam("idx")
_LOCKED = {"populate_existing": True}
_GET_CONDITION = select(Condition).where(Condition.id == bindparam("cid"))
_GET_CONDITION_LOCKED = _GET_CONDITION.with_for_update().execution_options(**_LOCKED)
_CONDITION_HEAD = select(_C.head_seq).where(_C.id == bindparam("cid"))
_LOCK_CONDITION = select(_C.id, _C.frozen, _C.head_seq).where(_C.id == bindparam("cid")).with_for_update()
_SET_HEAD = update(Condition.__table__).where(_C.id == bindparam("cid_"))
_GET_SESSION = select(DialogueSession).where(DialogueSession.id == _SID)
_SESSION_COLUMNS = (_S.id, _S.trial_id, _S.condition_id, _S.scenario, _S.seed, _S.turns, _S.ended, _S.ended_by,
                    _S.finalized, _S.expired, _S.success, _S.answered, _S.completion_code, _S.last_activity_at)
_LOCK_SESSION = select(*_SESSION_COLUMNS).where(_S.id == _SID).with_for_update()
# A turn's one read of its session: the row, the index of a turn already sent under this turn_id, and the counted
# rating of the last system turn (whose appraisal window the utterance closes).
_LOCK_SESSION_FOR_TURN = select(
    *_SESSION_COLUMNS,
    select(_T["index"]).where(_T.session_id == _S.id, _T.turn_id == bindparam("tid")).limit(1)
    .scalar_subquery().label("done_index"),
    select(_A.value).where(_A.session_id == _S.id, _A.turn_index == _S.turns - 1, _A.late.is_(False))
    .order_by(_A.id.desc()).limit(1).scalar_subquery().label("last_appraisal"),
).where(_S.id == _SID).with_for_update(of=DialogueSession.__table__)
_DIALOGUE_STATE = select(_S.dialogue_state).where(_S.id == _SID)
_SESSION_CONDITION = select(_S.condition_id).where(_S.id == _SID)
_UPDATE_SESSION = update(DialogueSession.__table__).where(_S.id == bindparam("sid_"))
_TURN_REPLY = select(_T["index"], _T.system_text, _T.system_act, _T.ended, _T.input_kind, _T.user_text,
                     _T.user_nbest).where(_T.session_id == _SID, _T.turn_id == bindparam("tid"))
_TURN_EXISTS = select(_T.id).where(_T.session_id == _SID, _T["index"] == _IDX)
_TURN_OUTCOMES = select(_T["index"], _T.system_act, _T.reward).where(_T.session_id == _SID).order_by(_T["index"])
_STEP_COLUMNS = (_T["index"], _T.features, _T.action_index, _T.reward, _T.appraisal, _T.potential)
_TURN_HISTORY = (select(*_STEP_COLUMNS).where(_T.session_id == _SID, _T["index"] <= _IDX).order_by(_T["index"]))
_TURN_STEP = select(*_STEP_COLUMNS).where(_T.session_id == _SID, _T["index"] == _IDX)
_INSERT_TURN = insert(Turn.__table__)
_SET_OUTCOME = update(Turn.__table__).where(_T.session_id == bindparam("sid_"), _T["index"] == bindparam("idx_"))
_APPRAISAL_BY_FEEDBACK = select(_A.turn_index, _A.value, _A.late).where(_A.session_id == _SID,
                                                                        _A.feedback_id == bindparam("fid"))
_COUNTED_APPRAISAL = (select(_A.value).where(_A.session_id == _SID, _A.turn_index == _IDX, _A.late.is_(False))
                      .order_by(_A.id.desc()).limit(1))
_INSERT_APPRAISAL = insert(Appraisal.__table__)
_INSERT_LOG_ENTRY = insert(PolicyUpdate.__table__)
_SESSION_COUNTS = (select(_S.condition_id, func.count().label("n")).where(_S.trial_id == bindparam("trial"))
                   .group_by(_S.condition_id))
_SCENARIO_COUNTS = (select(_S.scenario_id, func.count().label("n")).where(_S.condition_id == bindparam("cid"))
                    .group_by(_S.scenario_id))
_P = Participant.__table__.c
_PARTICIPANT_ID = select(_P.id).where(_P.trial_id == bindparam("trial"), _P.pseudonym == bindparam("pseudonym"))
_INSERT_PARTICIPANT = insert(Participant.__table__)
_INSERT_CONSENT = insert(ConsentRecord.__table__)
_INSERT_SESSION = insert(DialogueSession.__table__)
_TRIAL_SECRET = select(Trial.__table__.c.secret).where(Trial.__table__.c.id == bindparam("trial"))
_E = EndAnswer.__table__.c
_END_ANSWERED = select(_E.id).where(_E.session_id == _SID)
_INSERT_END_ANSWER = insert(EndAnswer.__table__)


@dataclass
class LockedCondition:
    """The columns of a locked condition row that a policy update reads and advances."""

    id: int
    frozen: bool
    head_seq: int


@dataclass
class StoredTurn:
    """A stored turn's reply and the input it was sent with (what a retried ``turn_id`` is checked against)."""

    index: int
    system_text: str
    system_act: str
    ended: bool
    input_kind: str | None
    user_text: str | None
    user_nbest: list | None


@dataclass
class SessionRecord:
    """A session row read for a write (its JSON dialogue state is read separately, only when needed).

    ``done_index`` and ``last_appraisal`` are filled by the turn's read only.
    """

    id: str
    trial_id: str
    condition_id: int
    scenario: dict | None
    seed: int
    turns: int
    ended: bool
    ended_by: str | None
    finalized: bool
    expired: bool
    success: bool | None
    answered: bool
    completion_code: str | None
    last_activity_at: datetime
    done_index: int | None = None
    last_appraisal: int | None = None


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
    return s.scalars(_GET_CONDITION_LOCKED if lock else _GET_CONDITION, {"cid": condition_id}).first()


def condition_head(s: Session, condition_id: int) -> int | None:
    return s.execute(_CONDITION_HEAD, {"cid": condition_id}).scalar()


def lock_condition(s: Session, condition_id: int) -> LockedCondition | None:
    """The condition's id, frozen flag and log head, its row locked (FOR UPDATE where the database has it)."""
    row = s.execute(_LOCK_CONDITION, {"cid": condition_id}).first()
    return None if row is None else LockedCondition(int(row.id), bool(row.frozen), int(row.head_seq))


def advance_head(s: Session, cond: Condition | LockedCondition, seq: int) -> None:
    """Set a locked condition's log head with one UPDATE, keeping the object in step without a flush."""
    s.execute(_SET_HEAD, {"cid_": cond.id, "head_seq": seq})
    if isinstance(cond, Condition):
        set_committed_value(cond, "head_seq", seq)
    else:
        cond.head_seq = seq


def trial_secret(s: Session, trial_id: str) -> str | None:
    return s.execute(_TRIAL_SECRET, {"trial": trial_id}).scalar()


def session_counts(s: Session, trial_id: str) -> dict[int, int]:
    return {cid: n for cid, n in s.execute(_SESSION_COUNTS, {"trial": trial_id}).all()}


def scenario_counts(s: Session, condition_id: int) -> dict[str, int]:
    return {sid: n for sid, n in s.execute(_SCENARIO_COUNTS, {"cid": condition_id}).all() if sid is not None}

# participants and consent


def participant_id_for(s: Session, trial_id: str, pseudonym: str) -> int:
    """The id of the trial's participant with this pseudonym, inserted if new (Core statements, no ORM objects)."""
    pid = s.execute(_PARTICIPANT_ID, {"trial": trial_id, "pseudonym": pseudonym}).scalar()
    if pid is None:
        pid = s.execute(_INSERT_PARTICIPANT, {"trial_id": trial_id, "pseudonym": pseudonym}).inserted_primary_key[0]
    return int(pid)


def insert_consent(s: Session, values: dict[str, Any]) -> None:
    s.execute(_INSERT_CONSENT, values)


def insert_session(s: Session, values: dict[str, Any]) -> None:
    """Insert a new session row with a Core INSERT (the turn that uses it next loads it)."""
    s.execute(_INSERT_SESSION, values)

# sessions and turns


def get_session(s: Session, session_id: str) -> DialogueSession | None:
    return s.scalars(_GET_SESSION, {"sid": session_id}).first()


def lock_session(s: Session, session_id: str, turn_id: str | None = None) -> SessionRecord | None:
    """The session row for a write, locked (FOR UPDATE where the database has it), as a plain record.

    With ``turn_id`` (a turn) the same statement also reads the index of a turn already sent under it and the
    counted rating of the session's last system turn.
    """
    if turn_id is None:
        row = s.execute(_LOCK_SESSION, {"sid": session_id}).first()
    else:
        row = s.execute(_LOCK_SESSION_FOR_TURN, {"sid": session_id, "tid": turn_id}).first()
    return None if row is None else SessionRecord(*row)


def dialogue_state(s: Session, session_id: str) -> dict | None:
    """A session's stored dialogue state (read only when this process has no live copy at that turn)."""
    return s.execute(_DIALOGUE_STATE, {"sid": session_id}).scalar()


def update_session(s: Session, sess: SessionRecord, **values: Any) -> None:
    """Store some columns of a locked session with one UPDATE and keep the record in step."""
    s.execute(_UPDATE_SESSION, {"sid_": sess.id, **values})
    for k, v in values.items():
        if hasattr(sess, k):
            setattr(sess, k, v)


def session_condition_id(s: Session, session_id: str) -> int | None:
    return s.execute(_SESSION_CONDITION, {"sid": session_id}).scalar()


def pseudonym_of(s: Session, participant_id: int) -> str | None:
    return s.scalar(select(Participant.pseudonym).where(Participant.id == participant_id))


def turn_reply_by_client_id(s: Session, session_id: str, turn_id: str) -> StoredTurn | None:
    """The turn a client already sent under ``turn_id``: its reply (index, system text and act, ended) and the
    input it was sent with (input kind, text, N-best), or None."""
    row = s.execute(_TURN_REPLY, {"sid": session_id, "tid": turn_id}).first()
    return None if row is None else StoredTurn(**row._mapping)


def turn_exists(s: Session, session_id: str, index: int) -> bool:
    return s.execute(_TURN_EXISTS, {"sid": session_id, "idx": index}).first() is not None


def turn_outcomes(s: Session, session_id: str) -> Sequence[Any]:
    """Every turn's index, system act and task reward, in order (what judging a dialogue's end needs)."""
    return s.execute(_TURN_OUTCOMES, {"sid": session_id}).all()


def insert_turn(s: Session, values: dict[str, Any]) -> None:
    """Append a turn row with a Core INSERT (turn rows are append-only; no ORM object is needed)."""
    s.execute(_INSERT_TURN, values)


def turns_of(s: Session, session_id: str) -> Sequence[Turn]:
    return s.scalars(select(Turn).where(Turn.session_id == session_id).order_by(Turn.index)).all()


def turn_history(s: Session, session_id: str, upto: int) -> Sequence[Any]:
    """Turns 0..upto of a session with only what a transition and the shaper need (no belief, no candidates): the
    state's features, action, task reward, counted appraisal and entered potential."""
    return s.execute(_TURN_HISTORY, {"sid": session_id, "idx": upto}).all()


def turn_step(s: Session, session_id: str, index: int) -> Any | None:
    """Turn ``index`` alone, with the columns of ``turn_history`` (all a transition needs without a replay), or None."""
    return s.execute(_TURN_STEP, {"sid": session_id, "idx": index}).first()


def set_turn_outcome(s: Session, session_id: str, index: int, values: dict[str, Any]) -> None:
    """Store a completed transition's rewards, appraisal and log entry on its turn row."""
    s.execute(_SET_OUTCOME, {"sid_": session_id, "idx_": index, **values})


def expired_session_ids(s: Session, before: datetime, limit: int = 100) -> list[str]:
    q = (select(DialogueSession.id).where(DialogueSession.finalized.is_(False), DialogueSession.last_activity_at < before)
         .order_by(DialogueSession.last_activity_at).limit(limit))
    return list(s.scalars(q).all())

# appraisals and end answers


def appraisal_by_feedback_id(s: Session, session_id: str, feedback_id: str) -> Any:
    """The stored click a client sent under ``feedback_id`` (turn_index, value, late), or None."""
    return s.execute(_APPRAISAL_BY_FEEDBACK, {"sid": session_id, "fid": feedback_id}).first()


def insert_appraisal(s: Session, values: dict[str, Any]) -> None:
    s.execute(_INSERT_APPRAISAL, values)


def counted_appraisal(s: Session, session_id: str, index: int) -> int | None:
    """The last on-time rating of system turn ``index`` (the one that counts), or None."""
    return s.execute(_COUNTED_APPRAISAL, {"sid": session_id, "idx": index}).scalar()


def appraisals_of(s: Session, session_id: str) -> Sequence[Appraisal]:
    return s.scalars(select(Appraisal).where(Appraisal.session_id == session_id).order_by(Appraisal.id)).all()


def end_answered(s: Session, session_id: str) -> bool:
    return s.execute(_END_ANSWERED, {"sid": session_id}).first() is not None


def insert_end_answer(s: Session, values: dict[str, Any]) -> None:
    s.execute(_INSERT_END_ANSWER, values)


def end_answer_of(s: Session, session_id: str) -> EndAnswer | None:
    return s.scalars(select(EndAnswer).where(EndAnswer.session_id == session_id)).first()

# the policy log


def insert_log_entry(s: Session, values: dict[str, Any]) -> None:
    """Append one policy-log entry with a Core INSERT (the log is append-only)."""
    s.execute(_INSERT_LOG_ENTRY, values)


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
    """The filtered sessions, newest first."""
    q = (filter_sessions(**filters).order_by(DialogueSession.started_at.desc(), DialogueSession.id.desc())
         .limit(limit).offset(offset))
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


def export_session_batch(s: Session, batch: int, offset: int,
                         **filters: Any) -> list[tuple[DialogueSession, EndAnswer | None]]:
    """One batch of the filtered sessions with their end answers (None if unanswered), oldest first."""
    sub = filter_sessions(**filters).with_only_columns(DialogueSession.id).subquery()
    q = (select(DialogueSession, EndAnswer).outerjoin(EndAnswer, EndAnswer.session_id == DialogueSession.id)
         .where(DialogueSession.id.in_(select(sub.c.id)))
         .order_by(DialogueSession.started_at, DialogueSession.id).limit(batch).offset(offset))
    return [(r[0], r[1]) for r in s.execute(q).all()]
