"""Idle expiry: a session silent for longer than the idle timeout is finalised as a failure on its next access
or by the periodic sweep."""

from __future__ import annotations

from datetime import datetime, timedelta
from typing import TYPE_CHECKING

from server import repository as repo
from server.errors import NotFound
from server.models import DialogueSession, utcnow
from server.outcomes import finalize
from server.repository import SessionRecord

if TYPE_CHECKING:
    from server.service import TrialService


def is_idle(svc: TrialService, sess: SessionRecord | DialogueSession, now: datetime) -> bool:
    """Whether a session not yet finalised has been silent longer than the idle timeout at ``now``."""
    return not sess.finalized and now - sess.last_activity_at > timedelta(seconds=svc.idle_timeout_s)


def expire_if_idle(svc: TrialService, session_id: str, cid: int | None = None) -> bool:
    """Finalise the session as a failure if it is past the idle timeout; True if this call did it."""
    cid = svc.condition_of(session_id) if cid is None else cid
    info = svc.condition_info(cid)
    with svc.db.read.begin() as s:
        sess = repo.get_session(s, session_id)
        if sess is None or not is_idle(svc, sess, utcnow()):
            return False
    rt = svc.runtime(cid)
    with svc.locked_write(rt, session_id) as (s, _):
        sess = svc.load(s, session_id)
        if not is_idle(svc, sess, utcnow()):
            return False
        finalize(svc, s, sess, info, rt, None, "timeout")
    return True


def sweep(svc: TrialService) -> int:
    """Expire every idle session of this trial; returns how many were expired."""
    before = utcnow() - timedelta(seconds=svc.idle_timeout_s)
    with svc.db.read.begin() as s:
        ids = repo.expired_session_ids(s, before, limit=1000)
    n = 0
    for sid in ids:
        try:
            n += expire_if_idle(svc, sid)
        except NotFound:
            continue
    return n
