"""A participant's session around its turns: opening it (condition and scenario assigned, consent kept),
appraisals, the end-of-dialogue answers, and the transcript for a reloaded page."""

from __future__ import annotations

import hashlib
import hmac
import secrets
import time
from typing import TYPE_CHECKING

from sqlalchemy.exc import IntegrityError

from server import engine, repository as repo
from server.errors import Conflict, Invalid, NotFound
from server.expiry import expire_if_idle, is_idle
from server.models import utcnow
from server.outcomes import finalize
from server.schemas import AppraisalCreate, EndCreate, SessionCreate
from server.turns import turn_row

if TYPE_CHECKING:
    from server.service import TrialService

CODE_ALPHABET = "ABCDEFGHJKLMNPQRSTUVWXYZ23456789"


def completion_code() -> str:
    pick = lambda n: "".join(secrets.choice(CODE_ALPHABET) for _ in range(n))  # noqa: E731
    return f"SDM-{pick(4)}-{pick(4)}"


def pseudonym(secret: str, participant_id: str) -> str:
    """The participant's stored id: a keyed hash of the id the crowd platform gave, under the trial's secret."""
    return "p-" + hmac.new(secret.encode(), participant_id.encode(), hashlib.sha256).hexdigest()[:20]


def create_session(svc: TrialService, body: SessionCreate) -> dict:
    """Open a session: check consent, assign the least-used condition and scenario, and say the first turn."""
    c = svc.config
    if c.consent.required and body.consent_version != c.consent.version:
        raise Invalid(f"consent to version {c.consent.version!r} of the consent text is required",
                      {"consent_version": body.consent_version, "current": c.consent.version}, code="consent_required")
    if body.condition is not None and body.condition not in svc.conditions:
        raise Invalid(f"unknown condition {body.condition!r}", {"conditions": list(svc.conditions)},
                      code="unknown_condition")
    if body.scenario_id is not None and c.scenario(body.scenario_id) is None:
        raise Invalid(f"unknown scenario {body.scenario_id!r}", {"scenarios": [x.id for x in c.scenarios]},
                      code="unknown_scenario")
    with svc.db.read.begin() as s:
        if body.condition is None:
            counts = repo.session_counts(s, svc.trial_id)
            least = min(counts.get(i.id, 0) for i in svc.conditions.values())
            name = svc.random.choice([n for n, i in svc.conditions.items() if counts.get(i.id, 0) == least])
        else:
            name = body.condition
        info = svc.conditions[name]
        scenario = None
        if body.scenario_id is not None:
            scenario = c.scenario(body.scenario_id)
        elif c.scenarios:
            sc = repo.scenario_counts(s, info.id)
            least = min(sc.get(x.id, 0) for x in c.scenarios)
            scenario = svc.random.choice([x for x in c.scenarios if sc.get(x.id, 0) == least])
    rt = svc.runtime(info.id)
    session_id = secrets.token_hex(16)
    seed = secrets.randbits(31)
    raw_pid = body.participant_id or ("anon-" + secrets.token_hex(16))
    with svc.locked_write(rt) as (s, _):
        alias = pseudonym(repo.trial_secret(s, svc.trial_id), raw_pid)
        participant_id = repo.participant_id_for(s, svc.trial_id, alias)
        if body.consent_version is not None:
            repo.insert_consent(s, {"participant_id": participant_id, "trial_id": svc.trial_id,
                                    "version": body.consent_version, "session_id": session_id,
                                    "text_digest": svc.consent_digest})
        svc.learning.sync(s, rt)
        dialogue = engine.new_dialogue(svc.domain, rt.policy, engine.turn_rng(seed, 0, 0), c.max_turns,
                                       info.config.explore, svc.parser)
        t0 = time.perf_counter()
        first = dialogue.start()
        now = utcnow()
        scenario_json = scenario.model_dump(mode="json") if scenario else None
        saved = dialogue.to_dict()
        repo.insert_session(s, dict(
            id=session_id, trial_id=svc.trial_id, condition_id=info.id, participant_id=participant_id,
            scenario_id=scenario.id if scenario else None, scenario=scenario_json, seed=seed,
            dialogue_state=saved, turns=1, started_at=now, last_activity_at=now))
        repo.insert_turn(s, turn_row(session_id, 0, None, None, first, rt.seq, t0, now, saved))
    svc.live.remember_condition(session_id, info.id)
    svc.live.keep_dialogue(session_id, 1, dialogue)
    svc.metrics.sessions.labels(name).inc()
    return {"session_id": session_id, "condition": name, "participant_id": alias,
            "scenario": scenario_json, "turn": {"index": 0, "text": first.text, "act": first.act},
            "ended": bool(first.ended)}


def appraise(svc: TrialService, session_id: str, index: int, body: AppraisalCreate) -> dict:
    """Store a thumbs up/down on system turn ``index``; on time only before the next utterance."""
    cid = svc.condition_of(session_id)
    info = svc.condition_info(cid)
    rt = svc.runtime(cid)
    try:
        with svc.locked_write(rt, session_id) as (s, _):
            sess = svc.load(s, session_id)
            done = repo.appraisal_by_feedback_id(s, session_id, body.feedback_id)
            if done is not None:
                return {"index": done.turn_index, "value": done.value, "late": done.late}
            if not repo.turn_exists(s, session_id, index):
                raise NotFound(f"session {session_id} has no system turn {index}", code="unknown_turn")
            if is_idle(svc, sess, utcnow()):
                finalize(svc, s, sess, info, rt, None, "timeout")
            late = bool(sess.finalized or index != sess.turns - 1)
            repo.insert_appraisal(s, {"session_id": session_id, "turn_index": index,
                                      "feedback_id": body.feedback_id, "value": int(body.value), "late": late})
            if not sess.finalized:
                repo.update_session(s, sess, last_activity_at=utcnow())
    except IntegrityError:  # the same feedback_id raced in from another request: answer with what it stored
        with svc.db.read.begin() as s:
            done = repo.appraisal_by_feedback_id(s, session_id, body.feedback_id)
        if done is None:
            raise
        return {"index": done.turn_index, "value": done.value, "late": done.late}
    svc.metrics.appraisals.labels(str(late).lower()).inc()
    return {"index": index, "value": int(body.value), "late": late}


def end(svc: TrialService, session_id: str, body: EndCreate) -> dict:
    """The participant's end-of-dialogue answers; ends the dialogue if it has not ended."""
    cid = svc.condition_of(session_id)
    info = svc.condition_info(cid)
    rt = svc.runtime(cid)
    with svc.locked_write(rt, session_id) as (s, _):
        sess = svc.load(s, session_id)
        if sess.answered or repo.end_answered(s, session_id):
            raise Conflict("the session's end questions were already answered", code="already_answered")
        finalize(svc, s, sess, info, rt, body.task_success, "timeout" if is_idle(svc, sess, utcnow()) else "user")
        repo.insert_end_answer(s, {"session_id": session_id, "task_success": body.task_success,
                                   "rating": body.rating, "comment": body.comment})
        repo.update_session(s, sess, answered=True, completion_code=completion_code())
        out = {"session_id": session_id, "ended": True, "success": sess.success,
               "completion_code": sess.completion_code}
    return out


def transcript(svc: TrialService, session_id: str) -> dict:
    """The dialogue so far, for a reloaded page (an idle session is expired on access)."""
    cid = svc.condition_of(session_id)
    expire_if_idle(svc, session_id, cid)
    with svc.db.read.begin() as s:
        sess = repo.get_session(s, session_id)
        if sess is None or sess.trial_id != svc.trial_id:
            raise NotFound(f"no session {session_id}", code="unknown_session")
        turns = repo.turns_of(s, session_id)
        last: dict[int, int] = {}
        for a in repo.appraisals_of(s, session_id):
            last[a.turn_index] = a.value
        return {
            "session_id": sess.id, "condition": svc.condition_info(sess.condition_id).config.name,
            "scenario": sess.scenario, "ended": sess.ended, "ended_by": sess.ended_by, "answered": sess.answered,
            "completion_code": sess.completion_code, "expired": sess.expired,
            "turns": [{"index": t.index,
                       "user": None if t.index == 0 else {"text": t.user_text,
                                                          "nbest": t.user_nbest if t.input_kind == "nbest" else None},
                       "system": {"text": t.system_text, "act": t.system_act}, "appraisal": last.get(t.index)}
                      for t in turns]}
