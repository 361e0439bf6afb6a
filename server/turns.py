"""A participant's turn: the input checked, the belief updated, an action chosen and said, the transition the
turn completes learnt, all in one transaction committed before the reply."""

from __future__ import annotations

import time
from datetime import datetime
from typing import TYPE_CHECKING, Any

from sqlalchemy.orm import Session

from server import engine, repository as repo
from server.errors import Conflict, Gone, Invalid, TooLarge
from server.expiry import is_idle
from server.jsonsafe import clean
from server.learning import Runtime
from server.models import utcnow
from server.outcomes import finalize, learn
from server.repository import SessionRecord
from server.schemas import TurnCreate

if TYPE_CHECKING:
    from server.service import ConditionInfo, TrialService


def take_turn(svc: TrialService, session_id: str, body: TurnCreate) -> dict:
    """Process one user utterance: belief update, action, reply; learn the transition it completes."""
    received = utcnow()
    t0 = time.perf_counter()
    cid = svc.condition_of(session_id)  # an unknown session is 404 whatever the body
    check_input(svc, body)
    info = svc.condition_info(cid)
    rt = svc.runtime(cid)
    expired = False
    with svc.locked_write(rt, session_id) as (s, after):
        sess = svc.load(s, session_id, body.turn_id)
        if sess.done_index is not None:
            done = repo.turn_reply_by_client_id(s, session_id, body.turn_id)
            if not _same_input(done, body):
                raise Conflict(f"turn_id {body.turn_id!r} was already used for another input (turn {done.index})",
                               {"turn_id": body.turn_id, "index": done.index}, code="turn_id_reused")
            return reply_of(done)
        if sess.expired:
            raise Gone("the session expired after being idle", {"idle_timeout_s": svc.idle_timeout_s})
        if sess.ended or sess.finalized:
            raise Conflict("the session has ended", code="session_ended")
        if is_idle(svc, sess, received):
            finalize(svc, s, sess, info, rt, None, "timeout")
            expired = True
        else:
            reply, dialogue = _step(svc, s, sess, info, rt, body, t0, received)
            turns = sess.turns
            after.append(lambda: svc.live.keep_dialogue(session_id, turns, dialogue))
    if expired:
        raise Gone("the session expired after being idle", {"idle_timeout_s": svc.idle_timeout_s})
    svc.metrics.turns.labels(info.config.name).inc()
    svc.metrics.latency.labels(info.config.name).observe(time.perf_counter() - t0)
    return reply


def _same_input(done: Any, body: TurnCreate) -> bool:
    """Whether a retry carries the input its turn_id was first sent with (then it gets the stored reply)."""
    if done.input_kind != body.kind:
        return False
    return done.user_text == body.text if body.text is not None else done.user_nbest == stored_nbest(body)


def stored_nbest(body: TurnCreate | None) -> list[dict] | None:
    """The N-best list (ASR or acts) as a turn row stores it."""
    hyps = None if body is None else (body.nbest if body.nbest is not None else body.acts)
    return None if hyps is None else clean([h.model_dump() for h in hyps])


def check_input(svc: TrialService, body: TurnCreate) -> None:
    """Refuse a turn whose text or N-best list is over the trial's limits, or whose acts do not parse or name a
    slot or value the domain does not have."""
    limit = svc.max_text_chars
    texts = [body.text] if body.text is not None else [h.transcript for h in body.nbest or []]
    if any(len(t) > limit for t in texts):
        raise TooLarge(f"text longer than {limit} characters", {"max_text_chars": limit}, code="text_too_long")
    n = len(body.nbest or body.acts or [])
    if n > svc.max_nbest:
        raise TooLarge(f"N-best list longer than {svc.max_nbest}", {"max_nbest": svc.max_nbest},
                       code="nbest_too_long")
    if body.acts is not None:
        from dm_core.acts import ActParseError, parse

        for i, h in enumerate(body.acts):
            try:
                acts = parse(h.acts)
            except ActParseError as e:
                raise Invalid(f"acts[{i}]: {e}", {"index": i, "position": getattr(e, "position", None),
                                                   "reason": getattr(e, "reason", None)}, code="bad_acts")
            _check_in_domain(svc.domain, i, acts)


def _check_in_domain(domain: Any, i: int, acts: Any) -> None:
    """422 naming the first slot (or slot=value) of ``acts`` that the domain does not know."""
    slots = set(domain.informable) | set(domain.requestable)
    for act in acts:
        for item in act.items:
            if item.slot not in slots:
                raise Invalid(f"acts[{i}]: unknown slot {item.slot!r} in {act}", {"index": i, "slot": item.slot},
                              code="unknown_slot")
            v = item.value
            known = (v is None or (domain.is_value(item.slot, v) if item.slot in domain.informable
                                   else item.slot == "name" and domain.db.by_name(v) is not None))
            if not known:
                raise Invalid(f"acts[{i}]: {item.slot} has no value {v!r} in {act}",
                              {"index": i, "slot": item.slot, "value": v}, code="unknown_value")


def _step(svc: TrialService, s: Session, sess: SessionRecord, info: ConditionInfo, rt: Runtime, body: TurnCreate,
          t0: float, received: datetime) -> tuple[dict, Any]:
    """One turn inside the caller's transaction: the closed appraisal window, observe, choose, respond, learn."""
    index = sess.turns
    cfg = info.config
    cond = None
    if svc.db.sqlite and cfg.learns:
        # One locked condition read serves both the catch-up and the update (on SQLite the write
        # transaction already excludes other writers, so taking it before the dialogue work costs nothing).
        cond = repo.lock_condition(s, info.id)
        svc.learning.sync(s, rt, cond.head_seq)
    else:
        svc.learning.sync(s, rt)
    dialogue = svc.live.take_dialogue(s, sess, rt)
    appraisal = sess.last_appraisal  # read with the session row, under its lock
    if appraisal:
        dialogue.appraise(appraisal)
    try:
        if body.text is not None:
            state, mask = dialogue.observe(text=body.text)
        elif body.nbest is not None:
            state, mask = dialogue.observe(asr=[(h.transcript, h.confidence) for h in body.nbest])
        else:
            state, mask = dialogue.observe(acts=[(h.acts, h.score) for h in body.acts])
    except ValueError as e:
        raise Invalid(f"the input could not be understood: {e}", code="bad_input") from e
    decision = rt.policy.choose(state, mask, engine.turn_rng(sess.seed, index, 1), explore=cfg.explore)
    version = rt.seq
    st = dialogue.respond(decision)
    saved = dialogue.to_dict()
    row = turn_row(sess.id, index, body, decision, st, version, t0, received, saved)
    if not (st.ended and st.ended_by in ("user", "limit")):
        learn(svc, s, sess, info, rt, index - 1, terminal=False, success=False, nxt=row, appraisal=appraisal,
              cond=cond)
    repo.insert_turn(s, row)
    now = utcnow()
    values: dict[str, Any] = {"dialogue_state": saved, "turns": index + 1, "last_activity_at": now}
    if st.ended:
        values.update(ended=True, ended_by=st.ended_by or "system", ended_at=now)
    repo.update_session(s, sess, **values)
    return reply_of(row), dialogue


def turn_row(session_id: str, index: int, body: TurnCreate | None, decision: Any, st: Any, version: int,
             t0: float, received: datetime, saved: dict) -> dict[str, Any]:
    """The values of a new turn row; its JSON columns come from ``saved``, the dialogue state (plain values, as
    dm_core's states are; ``jsonsafe.dumps`` stores non-finite floats as null), whose ``last_turn`` is this
    system turn."""
    last = saved["last_turn"]
    explored = decision.explored if decision is not None else None
    return dict(
        session_id=session_id, index=index, turn_id=body.turn_id if body else None,
        input_kind=body.kind if body else None, user_text=body.text if body else None,
        user_nbest=stored_nbest(body), parsed_acts=last["user_nbest"], belief=last["belief"],
        summary_state=last["state"], features=last["features"], mask=last["mask"],
        action=getattr(st, "action", None), action_index=getattr(st, "action_index", None),
        explored=explored, candidates=last["candidates"], system_act=st.act, system_text=st.text,
        ended=bool(st.ended), policy_version=int(version), latency_ms=(time.perf_counter() - t0) * 1000.0,
        received_at=received, created_at=utcnow())


def reply_of(t: Any) -> dict:
    """The reply to a turn, from a stored row (or a row's values)."""
    if type(t) is dict:
        return {"index": t["index"], "text": t["system_text"], "act": t["system_act"], "ended": bool(t["ended"])}
    return {"index": t.index, "text": t.system_text, "act": t.system_act, "ended": bool(t.ended)}
