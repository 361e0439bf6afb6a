"""The running trial: its conditions, locks and caches, and the participant-facing calls routers make.

Each call owns its transaction and commits before returning, so an acknowledged reply is durable. The calls
live in modules by concern: ``sessions`` (opening, appraisals, endings, transcripts), ``turns``, ``outcomes``
(rewards, learning, success), ``expiry``; the policy log is ``learning``, the live-dialogue cache ``live``.
Lock order everywhere: session lock, then condition lock, then the database transaction.
"""

from __future__ import annotations

import hashlib
import logging
import random
import secrets
import threading
import weakref
from contextlib import contextmanager, nullcontext
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterator

from sqlalchemy.orm import Session

from dm_core.domain import Domain, load_domain
from server import engine, expiry, repository as repo, sessions, turns
from server.db import Database
from server.errors import AppError, NotFound
from server.jsonsafe import clean
from server.learning import Learning, Runtime
from server.live import LiveSessions
from server.metrics import Metrics
from server.models import Condition, PolicySnapshot, Trial
from server.repository import SessionRecord
from server.schemas import AppraisalCreate, EndCreate, SessionCreate, TurnCreate
from server.settings import Settings
from server.trial import ConditionConfig, TrialConfig, check_scenarios

log = logging.getLogger("socialdm.server")


class _Lock:
    """A weak-referenceable lock (plain thread locks are not)."""

    def __init__(self) -> None:
        self.lock = threading.Lock()


@dataclass
class ConditionInfo:
    id: int
    config: ConditionConfig


class TrialService:
    """One running trial on one database."""

    def __init__(self, settings: Settings, config: TrialConfig, base: Path, db: Database | None = None) -> None:
        self.settings = settings
        self.config = config
        self.base = base
        self.db = db or Database(settings.database_url, settings.sqlite_busy_timeout_ms)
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
        self.random = random.SystemRandom()
        self._parser: Any = None
        self.consent_digest = hashlib.sha256(config.consent.text.encode()).hexdigest()
        self.live = LiveSessions(self.domain, lambda: self.parser)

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

    # conditions, sessions and locks

    def condition_info(self, condition_id: int) -> ConditionInfo:
        info = self._by_id.get(condition_id)
        if info is None:
            raise NotFound(f"no condition {condition_id} in the running trial", code="unknown_condition")
        return info

    def runtime(self, condition_id: int) -> Runtime:
        return self.learning.runtime(condition_id, self.condition_info(condition_id).config)

    def condition_of(self, session_id: str) -> int:
        """The session's condition (it never changes, so it is remembered after the first look-up)."""
        cid = self.live.condition(session_id)
        if cid is not None:
            return cid
        with self.db.read.begin() as s:
            cid = repo.session_condition_id(s, session_id)
        if cid is None or cid not in self._by_id:
            raise NotFound(f"no session {session_id}", code="unknown_session")
        self.live.remember_condition(session_id, cid)
        return cid

    def load(self, s: Session, session_id: str, turn_id: str | None = None) -> SessionRecord:
        """The session for a write, locked (with a turn's ``turn_id``, also its replay index and last rating)."""
        sess = repo.lock_session(s, session_id, turn_id)
        if sess is None or sess.trial_id != self.trial_id:
            raise NotFound(f"no session {session_id}", code="unknown_session")
        return sess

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
    def locked_write(self, rt: Runtime, session_id: str | None = None) -> Iterator[tuple[Session, list[Callable[[], None]]]]:
        """One write transaction under the session's and the condition's locks, committed when the block ends.

        Callbacks put in ``after`` run once the commit has gone through, still under the locks. Any failure but a
        typed ``AppError`` drops the condition's live state (it may be ahead of the store).
        """
        after: list[Callable[[], None]] = []
        with self.session_lock(session_id) if session_id is not None else nullcontext(), rt.lock:
            try:
                with self.db.writing() as s:
                    yield s, after
            except AppError:
                raise
            except BaseException:
                rt.invalidate()
                raise
            for fn in after:
                fn()

    # the participant-facing calls

    def public(self) -> dict:
        c = self.config
        return {"trial_id": c.trial_id, "title": c.title, "domain": c.domain,
                "crowd": {"id_params": c.crowd.id_params, "completion_url": c.crowd.completion_url},
                "consent": {"text": c.consent.text, "version": c.consent.version, "required": c.consent.required},
                "instructions": c.instructions, "conditions": [x.name for x in c.conditions],
                "limits": {"max_text_chars": self.max_text_chars, "max_nbest": self.max_nbest,
                           "idle_timeout_s": self.idle_timeout_s}}

    def create_session(self, body: SessionCreate) -> dict:
        return sessions.create_session(self, body)

    def take_turn(self, session_id: str, body: TurnCreate) -> dict:
        return turns.take_turn(self, session_id, body)

    def appraise(self, session_id: str, index: int, body: AppraisalCreate) -> dict:
        return sessions.appraise(self, session_id, index, body)

    def end(self, session_id: str, body: EndCreate) -> dict:
        return sessions.end(self, session_id, body)

    def transcript(self, session_id: str) -> dict:
        return sessions.transcript(self, session_id)

    def expire_if_idle(self, session_id: str, cid: int | None = None) -> bool:
        return expiry.expire_if_idle(self, session_id, cid)

    def sweep(self) -> int:
        return expiry.sweep(self)
