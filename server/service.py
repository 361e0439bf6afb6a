"""The participant-facing trial service: sessions, turns, appraisals, endings, idle expiry.

Each public method owns its transaction and commits before returning, so an acknowledged reply is durable.
Lock order everywhere: session lock, then condition lock, then the database transaction.
"""

from __future__ import annotations

import hashlib
import hmac
import logging
import random
import secrets
import threading
import time
import weakref
from collections import OrderedDict
from contextlib import contextmanager, nullcontext
from dataclasses import dataclass
from datetime import datetime, timedelta
from pathlib import Path
from typing import Any, Callable, Iterator

from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from dm_core.domain import Domain, load_domain
from server import engine, repository as repo
from server.db import Database
from server.errors import AppError, Conflict, Gone, Invalid, NotFound, TooLarge
from server.jsonsafe import clean
from server.learning import Learning, Runtime
from server.metrics import Metrics
from server.models import Condition, DialogueSession, PolicySnapshot, Trial, utcnow
from server.repository import LockedCondition, SessionRecord
from server.schemas import AppraisalCreate, EndCreate, SessionCreate, TurnCreate
from server.settings import Settings
from server.trial import ConditionConfig, TrialConfig, check_scenarios

log = logging.getLogger("socialdm.server")
CODE_ALPHABET = "ABCDEFGHJKLMNPQRSTUVWXYZ23456789"
DIALOGUE_CACHE = 2048
SESSION_INDEX_LIMIT = 200_000


class _Lock:
    """A weak-referenceable lock (plain thread locks are not)."""

    def __init__(self) -> None:
        self.lock = threading.Lock()


@dataclass
class ConditionInfo:
    id: int
    config: ConditionConfig


def completion_code() -> str:
    pick = lambda n: "".join(secrets.choice(CODE_ALPHABET) for _ in range(n))  # noqa: E731
    return f"SDM-{pick(4)}-{pick(4)}"


class TrialService:
    """One running trial on one database."""

    def __init__(self, settings: Settings, config: TrialConfig, base: Path, db: Database | None = None) -> None:
        self.settings = settings
        self.config = config
        self.base = base
        self.db = db or Database(settings.database_url, settings.sqlite_busy_timeout_ms, settings.commit_delay_ms)
        self.domain: Domain = load_domain(config.domain if "/" not in config.domain else str(base / config.domain))
        problems = check_scenarios(config, self.domain)
        if problems:
            raise ValueError("trial scenarios do not fit the domain: " + "; ".join(problems))
        self.learning = Learning(self.domain, base, settings.checkpoint_every)
        self.metrics = Metrics()
        self.conditions: dict[str, ConditionInfo] = {}
        self._by_id: dict[int, ConditionInfo] = {}
        self._session_locks: "weakref.WeakValueDictionary[str, _Lock]" = weakref.WeakValueDictionary()
        self._guard = threading.Lock()
        self._random = random.SystemRandom()
        self._parser: Any = None
        self._consent_digest = hashlib.sha256(config.consent.text.encode()).hexdigest()
        self._session_conditions: dict[str, int] = {}
        self._dialogues: "OrderedDict[str, tuple[int, Any]]" = OrderedDict()
        self.db.on_failed_commit.append(self._forget_live_state)

    @property
    def parser(self) -> Any:
        with self._guard:
            if self._parser is None:
                self._parser = engine.make_parser(self.domain)
            return self._parser

    # limits

    @property
    def trial_id(self) -> str:
        return self.config.trial_id

    @property
    def idle_timeout_s(self) -> int:
        return int(self.settings.idle_timeout_s or self.config.idle_timeout_s)

    @property
    def max_text_chars(self) -> int:
        return int(self.config.limits.max_text_chars or self.settings.max_text_chars)

    @property
    def max_nbest(self) -> int:
        return int(self.config.limits.max_nbest or self.settings.max_nbest)

    # start-up

    def register(self) -> None:
        """Create the trial's rows (trial, conditions, each condition's version-0 policy) if missing."""
        with self.db.writing() as s:
            trial = repo.get_trial(s, self.trial_id)
            if trial is None:
                trial = repo.add(s, Trial(id=self.trial_id, name=self.config.name, domain=self.config.domain,
                                          config=self.config.model_dump(mode="json"), config_digest=self.config.digest(),
                                          secret=secrets.token_hex(32)))
            elif trial.config_digest != self.config.digest():
                log.warning("trial %s: the config file differs from the stored one; existing conditions keep their "
                            "policies and new conditions are added", self.trial_id)
                trial.config = self.config.model_dump(mode="json")
                trial.config_digest = self.config.digest()
                trial.name = self.config.name
            existing = {c.name: c for c in repo.conditions_of(s, self.trial_id)}
            for cc in self.config.conditions:
                row = existing.get(cc.name)
                if row is None:
                    row = repo.add(s, Condition(trial_id=self.trial_id, name=cc.name, learner=cc.learner,
                                                shaping=cc.shaping, config=cc.model_dump(mode="json"),
                                                frozen=not cc.learning, head_seq=0))
                    repo.add(s, PolicySnapshot(condition_id=row.id, kind="checkpoint", label="start", seq=0,
                                               state=clean(self.learning.initial_state(cc))))
                info = ConditionInfo(row.id, cc)
                self.conditions[cc.name] = info
                self._by_id[row.id] = info

    def condition_info(self, condition_id: int) -> ConditionInfo:
        info = self._by_id.get(condition_id)
        if info is None:
            raise NotFound(f"no condition {condition_id} in the running trial", code="unknown_condition")
        return info

    def runtime(self, condition_id: int) -> Runtime:
        return self.learning.runtime(condition_id, self.condition_info(condition_id).config)

    @contextmanager
    def session_lock(self, session_id: str) -> Iterator[None]:
        with self._guard:
            lk = self._session_locks.get(session_id)
            if lk is None:
                lk = _Lock()
                self._session_locks[session_id] = lk
        with lk.lock:
            yield

    @contextmanager
    def _locked_write(self, rt: Runtime, session_id: str | None = None) -> Iterator[tuple[Session, list[Callable[[], None]]]]:
        """One write under the session's and the condition's locks.

        Callbacks put in ``after`` run once the write has gone through, still under the locks. Any failure but a
        typed ``AppError`` drops the condition's live state (it may be ahead of the store). The caller goes on
        only once the write is durable.
        """
        after: list[Callable[[], None]] = []
        try:
            with self.session_lock(session_id) if session_id is not None else nullcontext(), rt.lock:
                try:
                    with self.db.writing(wait=False) as s:
                        yield s, after
                except AppError:
                    raise
                except BaseException:
                    rt.invalidate()
                    raise
                for fn in after:
                    fn()
        finally:
            self.db.durable()

    def pseudonym(self, secret: str, participant_id: str) -> str:
        return "p-" + hmac.new(secret.encode(), participant_id.encode(), hashlib.sha256).hexdigest()[:20]

    # public face

    def public(self) -> dict:
        c = self.config
        return {"trial_id": c.trial_id, "name": c.name, "domain": c.domain,
                "consent": {"text": c.consent.text, "version": c.consent.version, "required": c.consent.required},
                "instructions": c.instructions, "conditions": [x.name for x in c.conditions],
                "limits": {"max_text_chars": self.max_text_chars, "max_nbest": self.max_nbest,
                           "idle_timeout_s": self.idle_timeout_s}}

    # sessions

    def create_session(self, body: SessionCreate) -> dict:
        c = self.config
        if c.consent.required and body.consent_version != c.consent.version:
            raise Invalid(f"consent to version {c.consent.version!r} of the consent text is required",
                          {"consent_version": body.consent_version, "current": c.consent.version}, code="consent_required")
        if body.condition is not None and body.condition not in self.conditions:
            raise Invalid(f"unknown condition {body.condition!r}", {"conditions": list(self.conditions)},
                          code="unknown_condition")
        if body.scenario_id is not None and c.scenario(body.scenario_id) is None:
            raise Invalid(f"unknown scenario {body.scenario_id!r}", {"scenarios": [x.id for x in c.scenarios]},
                          code="unknown_scenario")
        with self.db.read.begin() as s:
            if body.condition is None:
                counts = repo.session_counts(s, self.trial_id)
                least = min(counts.get(i.id, 0) for i in self.conditions.values())
                name = self._random.choice([n for n, i in self.conditions.items() if counts.get(i.id, 0) == least])
            else:
                name = body.condition
            info = self.conditions[name]
            scenario = None
            if body.scenario_id is not None:
                scenario = c.scenario(body.scenario_id)
            elif c.scenarios:
                sc = repo.scenario_counts(s, info.id)
                least = min(sc.get(x.id, 0) for x in c.scenarios)
                scenario = self._random.choice([x for x in c.scenarios if sc.get(x.id, 0) == least])
        rt = self.runtime(info.id)
        session_id = secrets.token_hex(16)
        seed = secrets.randbits(31)
        raw_pid = body.participant_id or ("anon-" + secrets.token_hex(16))
        with self._locked_write(rt) as (s, _):
            pseudonym = self.pseudonym(repo.trial_secret(s, self.trial_id), raw_pid)
            participant_id = repo.participant_id_for(s, self.trial_id, pseudonym)
            if body.consent_version is not None:
                repo.insert_consent(s, {"participant_id": participant_id, "trial_id": self.trial_id,
                                        "version": body.consent_version, "session_id": session_id,
                                        "text_digest": self._consent_digest})
            self.learning.sync(s, rt)
            dialogue = engine.new_dialogue(self.domain, rt.policy, engine.turn_rng(seed, 0, 0), c.max_turns,
                                           info.config.explore, self.parser)
            t0 = time.perf_counter()
            first = dialogue.start()
            now = utcnow()
            scenario_json = scenario.model_dump(mode="json") if scenario else None
            saved = dialogue.to_dict()
            repo.insert_session(s, dict(
                id=session_id, trial_id=self.trial_id, condition_id=info.id, participant_id=participant_id,
                scenario_id=scenario.id if scenario else None, scenario=scenario_json, seed=seed,
                dialogue_state=saved, turns=1, started_at=now, last_activity_at=now))
            repo.insert_turn(s, self._turn_row(session_id, 0, None, None, first, rt.seq, t0, now, saved))
        self._remember_condition(session_id, info.id)
        self._keep_dialogue(session_id, 1, dialogue)
        self.metrics.sessions.labels(name).inc()
        return {"session_id": session_id, "condition": name, "participant_id": pseudonym,
                "scenario": scenario_json, "turn": {"index": 0, "text": first.text, "act": first.act},
                "ended": bool(first.ended)}

    def _turn_row(self, session_id: str, index: int, body: TurnCreate | None, decision: Any, st: Any, version: int,
                  t0: float, received: datetime, saved: dict) -> dict[str, Any]:
        """The values of a new turn row; its JSON columns come from ``saved``, the dialogue state (plain values, as
        dm_core's states are; ``jsonsafe.dumps`` stores non-finite floats as null), whose ``last_turn`` is this
        system turn."""
        last = saved["last_turn"]
        user_nbest = None
        if body is not None and body.nbest is not None:
            user_nbest = [h.model_dump() for h in body.nbest]
        elif body is not None and body.acts is not None:
            user_nbest = [h.model_dump() for h in body.acts]
        explored = decision.explored if decision is not None else None
        return dict(
            session_id=session_id, index=index, turn_id=body.turn_id if body else None,
            input_kind=body.kind if body else None, user_text=body.text if body else None,
            user_nbest=clean(user_nbest), parsed_acts=last["user_nbest"], belief=last["belief"],
            summary_state=last["state"], features=last["features"], mask=last["mask"],
            action=getattr(st, "action", None), action_index=getattr(st, "action_index", None),
            explored=explored, candidates=last["candidates"], system_act=st.act, system_text=st.text,
            ended=bool(st.ended), policy_version=int(version), latency_ms=(time.perf_counter() - t0) * 1000.0,
            received_at=received, created_at=utcnow())

    def _load(self, s: Session, session_id: str, turn_id: str | None = None) -> SessionRecord:
        """The session for a write, locked (with a turn's ``turn_id``, also its replay index and last rating)."""
        sess = repo.lock_session(s, session_id, turn_id)
        if sess is None or sess.trial_id != self.trial_id:
            raise NotFound(f"no session {session_id}", code="unknown_session")
        return sess

    def _condition_of(self, session_id: str) -> int:
        """The session's condition (it never changes, so it is remembered after the first look-up)."""
        cid = self._session_conditions.get(session_id)
        if cid is not None:
            return cid
        with self.db.read.begin() as s:
            cid = repo.session_condition_id(s, session_id)
        if cid is None or cid not in self._by_id:
            raise NotFound(f"no session {session_id}", code="unknown_session")
        self._remember_condition(session_id, cid)
        return cid

    def _forget_live_state(self) -> None:
        self.learning.invalidate_all()
        with self._guard:
            self._dialogues.clear()

    def _remember_condition(self, session_id: str, cid: int) -> None:
        with self._guard:
            if len(self._session_conditions) >= SESSION_INDEX_LIMIT:
                self._session_conditions.clear()
            self._session_conditions[session_id] = cid

    def _take_dialogue(self, s: Session, sess: SessionRecord, rt: Runtime) -> Any:
        """The session's dialogue: this process's live copy if it is at the stored turn, else restored from SQL.

        The copy is taken out of the cache while a turn uses it and put back only after the commit.
        """
        with self._guard:
            hit = self._dialogues.pop(sess.id, None)
        if hit is not None and hit[0] == sess.turns and hit[1].policy is rt.policy:
            return hit[1]
        return engine.restore_dialogue(repo.dialogue_state(s, sess.id), self.domain, rt.policy, self.parser)

    def _keep_dialogue(self, session_id: str, turns: int, dialogue: Any) -> None:
        if dialogue is None or dialogue.ended:
            return
        with self._guard:
            self._dialogues[session_id] = (turns, dialogue)
            self._dialogues.move_to_end(session_id)
            while len(self._dialogues) > DIALOGUE_CACHE:
                self._dialogues.popitem(last=False)

    def _idle(self, sess: SessionRecord | DialogueSession, now: datetime) -> bool:
        return not sess.finalized and now - sess.last_activity_at > timedelta(seconds=self.idle_timeout_s)

    def _check_turn_input(self, body: TurnCreate) -> None:
        limit = self.max_text_chars
        texts = [body.text] if body.text is not None else [h.transcript for h in body.nbest or []]
        if any(len(t) > limit for t in texts):
            raise TooLarge(f"text longer than {limit} characters", {"max_text_chars": limit}, code="text_too_long")
        n = len(body.nbest or body.acts or [])
        if n > self.max_nbest:
            raise TooLarge(f"N-best list longer than {self.max_nbest}", {"max_nbest": self.max_nbest},
                           code="nbest_too_long")
        if body.acts is not None:
            from dm_core.acts import ActParseError, parse

            for i, h in enumerate(body.acts):
                try:
                    parse(h.acts)
                except ActParseError as e:
                    raise Invalid(f"acts[{i}]: {e}", {"index": i, "position": getattr(e, "position", None),
                                                       "reason": getattr(e, "reason", None)}, code="bad_acts")

    def take_turn(self, session_id: str, body: TurnCreate) -> dict:
        """Process one user utterance: belief update, action, reply; learn the transition it completes."""
        received = utcnow()
        t0 = time.perf_counter()
        self._check_turn_input(body)
        cid = self._condition_of(session_id)
        info = self.condition_info(cid)
        rt = self.runtime(cid)
        expired = False
        with self._locked_write(rt, session_id) as (s, after):
            sess = self._load(s, session_id, body.turn_id)
            if sess.done_index is not None:
                return _reply(repo.turn_reply_by_client_id(s, session_id, body.turn_id))
            if sess.expired:
                raise Gone("the session expired after being idle", {"idle_timeout_s": self.idle_timeout_s})
            if sess.ended or sess.finalized:
                raise Conflict("the session has ended", code="session_ended")
            if self._idle(sess, received):
                self._finalize(s, sess, info, rt, None, "timeout")
                expired = True
            else:
                reply, dialogue = self._step(s, sess, info, rt, body, t0, received)
                turns = sess.turns
                after.append(lambda: self._keep_dialogue(session_id, turns, dialogue))
        if expired:
            raise Gone("the session expired after being idle", {"idle_timeout_s": self.idle_timeout_s})
        self.metrics.turns.labels(info.config.name).inc()
        self.metrics.latency.labels(info.config.name).observe(time.perf_counter() - t0)
        return reply

    def _step(self, s: Session, sess: SessionRecord, info: ConditionInfo, rt: Runtime, body: TurnCreate, t0: float,
              received: datetime) -> tuple[dict, Any]:
        """One turn inside the caller's transaction: the closed appraisal window, observe, choose, respond, learn."""
        index = sess.turns
        cfg = info.config
        cond = None
        if self.db.sqlite and cfg.learner != "expert" and cfg.learning:
            # One locked condition read serves both the catch-up and the update (on SQLite the write
            # transaction already excludes other writers, so taking it before the dialogue work costs nothing).
            cond = repo.lock_condition(s, info.id)
            self.learning.sync(s, rt, cond.head_seq)
        else:
            self.learning.sync(s, rt)
        dialogue = self._take_dialogue(s, sess, rt)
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
        row = self._turn_row(sess.id, index, body, decision, st, version, t0, received, saved)
        if not (st.ended and st.ended_by in ("user", "limit")):
            self._learn(s, sess, info, rt, index - 1, terminal=False, success=False, nxt=row, appraisal=appraisal,
                        cond=cond)
        repo.insert_turn(s, row)
        now = utcnow()
        values: dict[str, Any] = {"dialogue_state": saved, "turns": index + 1, "last_activity_at": now}
        if st.ended:
            values.update(ended=True, ended_by=st.ended_by or "system", ended_at=now)
        repo.update_session(s, sess, **values)
        return _reply(row), dialogue

    def _learn(self, s: Session, sess: SessionRecord, info: ConditionInfo, rt: Runtime, k: int, *, terminal: bool,
               success: bool, nxt: dict | None, appraisal: int | None | object = ...,
               cond: LockedCondition | None = None) -> float | None:
        """Complete transition k (system turn k's state and action) and give it to the condition's learner.

        Reads only the few columns of the session's earlier turns that the shaper replays; returns the task
        reward given to turn k (None if it has no transition).
        """
        if k < 0:
            return None
        rows = repo.turn_history(s, sess.id, k)
        if len(rows) <= k:
            return None
        start = rows[k]
        if start.features is None or start.action_index is None:
            return None
        if appraisal is ...:
            appraisal = repo.counted_appraisal(s, sess.id, k)
        reward = engine.TURN_REWARD + (engine.SUCCESS_REWARD if terminal and success else 0.0)
        next_features = None if terminal or nxt is None else nxt["features"]
        next_action = None if terminal or nxt is None else nxt["action_index"]
        shaper = engine.make_shaper(info.config, rt.policy)
        shaped = reward
        if shaper is not None:
            history = [_history(rows[j], rows[j + 1]) for j in range(k) if rows[j].features is not None
                       and rows[j].action_index is not None and rows[j].reward is not None]
            shaped = engine.shaped_reward(shaper, history, reward, appraisal, start.features, next_features, terminal,
                                          start.action_index, next_action)
        values: dict[str, Any] = {"reward": reward, "shaped_reward": shaped if _finite(shaped) else None,
                                  "appraisal": appraisal}
        learns = info.config.learner != "expert" and info.config.learning
        if learns and cond is None:
            cond = repo.lock_condition(s, info.id)
        elif not learns:
            cond = None
        if cond is not None and not cond.frozen:
            payload = clean(engine.transition_payload(start.features, start.action_index, shaped, next_features,
                                                      None if terminal or nxt is None else nxt["mask"], terminal,
                                                      next_action))
            seq, accepted = self.learning.append_update(s, rt, payload, sess.id, k, cond=cond)
            values["update_seq"] = seq
            self.metrics.updates.labels(info.config.name, str(accepted).lower()).inc()
        repo.set_turn_outcome(s, sess.id, k, values)
        return reward

    def _finalize(self, s: Session, sess: SessionRecord, info: ConditionInfo, rt: Runtime, answer: bool | None,
                  reason: str) -> None:
        """End the dialogue for good: judge success and learn the terminal transition (idempotent)."""
        if sess.finalized:
            return
        turns = repo.turn_outcomes(s, sess.id)
        abandoned = reason == "timeout" and not sess.ended
        if sess.ended_by == "limit" or abandoned:
            success = False
        elif sess.scenario:
            success = engine.objective_success(sess.scenario, self.domain, [t.system_act for t in turns])
        else:
            success = bool(answer)
        k = len(turns) - 2 if sess.ended_by in ("user", "limit") else len(turns) - 1
        self.learning.sync(s, rt)
        last = self._learn(s, sess, info, rt, k, terminal=True, success=success, nxt=None)
        values: dict[str, Any] = {
            "finalized": True, "success": success, "expired": abandoned,
            "task_return": float(sum(t.reward for t in turns[:max(k, 0)] if t.reward is not None) + (last or 0.0))}
        if not sess.ended:
            values.update(ended=True, ended_by="timeout" if reason == "timeout" else "participant", ended_at=utcnow())
        repo.update_session(s, sess, **values)
        self.metrics.ended.labels(info.config.name, "success" if success else "failure").inc()

    def appraise(self, session_id: str, index: int, body: AppraisalCreate) -> dict:
        """Store a thumbs up/down on system turn ``index``; on time only before the next utterance."""
        cid = self._condition_of(session_id)
        info = self.condition_info(cid)
        rt = self.runtime(cid)
        try:
            with self._locked_write(rt, session_id) as (s, _):
                sess = self._load(s, session_id)
                done = repo.appraisal_by_feedback_id(s, session_id, body.feedback_id)
                if done is not None:
                    return {"index": done.turn_index, "value": done.value, "late": done.late}
                if not repo.turn_exists(s, session_id, index):
                    raise NotFound(f"session {session_id} has no system turn {index}", code="unknown_turn")
                if self._idle(sess, utcnow()):
                    self._finalize(s, sess, info, rt, None, "timeout")
                late = bool(sess.finalized or index != sess.turns - 1)
                repo.insert_appraisal(s, {"session_id": session_id, "turn_index": index,
                                          "feedback_id": body.feedback_id, "value": int(body.value), "late": late})
                if not sess.finalized:
                    repo.update_session(s, sess, last_activity_at=utcnow())
        except IntegrityError:  # the same feedback_id raced in from another request: answer with what it stored
            with self.db.read.begin() as s:
                done = repo.appraisal_by_feedback_id(s, session_id, body.feedback_id)
            if done is None:
                raise
            return {"index": done.turn_index, "value": done.value, "late": done.late}
        self.metrics.appraisals.labels(str(late).lower()).inc()
        return {"index": index, "value": int(body.value), "late": late}

    def end(self, session_id: str, body: EndCreate) -> dict:
        """The participant's end-of-dialogue answers; ends the dialogue if it has not ended."""
        cid = self._condition_of(session_id)
        info = self.condition_info(cid)
        rt = self.runtime(cid)
        with self._locked_write(rt, session_id) as (s, _):
            sess = self._load(s, session_id)
            if sess.answered or repo.end_answered(s, session_id):
                raise Conflict("the session's end questions were already answered", code="already_answered")
            self._finalize(s, sess, info, rt, body.task_success, "timeout" if self._idle(sess, utcnow()) else "user")
            repo.insert_end_answer(s, {"session_id": session_id, "task_success": body.task_success,
                                       "rating": body.rating, "comment": body.comment})
            repo.update_session(s, sess, answered=True, completion_code=completion_code())
            out = {"session_id": session_id, "ended": True, "success": sess.success,
                   "completion_code": sess.completion_code}
        return out

    def transcript(self, session_id: str) -> dict:
        """The dialogue so far, for a reloaded page (an idle session is expired on access)."""
        cid = self._condition_of(session_id)
        self.expire_if_idle(session_id, cid)
        with self.db.read.begin() as s:
            sess = repo.get_session(s, session_id)
            if sess is None or sess.trial_id != self.trial_id:
                raise NotFound(f"no session {session_id}", code="unknown_session")
            turns = repo.turns_of(s, session_id)
            last: dict[int, int] = {}
            for a in repo.appraisals_of(s, session_id):
                last[a.turn_index] = a.value
            return {
                "session_id": sess.id, "condition": self._by_id[sess.condition_id].config.name,
                "scenario": sess.scenario, "ended": sess.ended, "ended_by": sess.ended_by, "answered": sess.answered,
                "completion_code": sess.completion_code, "expired": sess.expired,
                "turns": [{"index": t.index,
                           "user": None if t.index == 0 else {"text": t.user_text,
                                                              "nbest": t.user_nbest if t.input_kind == "nbest" else None},
                           "system": {"text": t.system_text, "act": t.system_act}, "appraisal": last.get(t.index)}
                          for t in turns]}

    def expire_if_idle(self, session_id: str, cid: int | None = None) -> bool:
        """Finalise the session as a failure if it is past the idle timeout; True if this call did it."""
        cid = self._condition_of(session_id) if cid is None else cid
        info = self.condition_info(cid)
        with self.db.read.begin() as s:
            sess = repo.get_session(s, session_id)
            if sess is None or not self._idle(sess, utcnow()):
                return False
        rt = self.runtime(cid)
        with self._locked_write(rt, session_id) as (s, _):
            sess = self._load(s, session_id)
            if not self._idle(sess, utcnow()):
                return False
            self._finalize(s, sess, info, rt, None, "timeout")
        return True

    def sweep(self) -> int:
        """Expire every idle session of this trial; returns how many were expired."""
        before = utcnow() - timedelta(seconds=self.idle_timeout_s)
        with self.db.read.begin() as s:
            ids = repo.expired_session_ids(s, before, limit=1000)
        n = 0
        for sid in ids:
            try:
                n += self.expire_if_idle(sid)
            except NotFound:
                continue
        return n


def _finite(x: Any) -> bool:
    try:
        return x is not None and float(x) == float(x) and abs(float(x)) != float("inf")
    except (TypeError, ValueError):
        return False


def _reply(t: Any) -> dict:
    """The reply to a turn, from a stored row (or a row's values)."""
    if type(t) is dict:
        return {"index": t["index"], "text": t["system_text"], "act": t["system_act"], "ended": bool(t["ended"])}
    return {"index": t.index, "text": t.system_text, "act": t.system_act, "ended": bool(t.ended)}


def _history(t: Any, nxt: Any) -> dict:
    return {"reward": t.reward, "appraisal": t.appraisal, "features": t.features, "next_features": nxt.features,
            "terminal": False, "action": t.action_index, "next_action": nxt.action_index}
