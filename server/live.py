"""What this process remembers of live sessions: their dialogues between turns and their conditions.

Both are caches of the store: a miss, or a dialogue that is not at the stored turn, is read back from SQL.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from typing import Any, Callable

from sqlalchemy.orm import Session

from dm_core.domain import Domain
from server import engine, repository as repo
from server.learning import Runtime
from server.repository import SessionRecord

DIALOGUE_CACHE = 2048
SESSION_INDEX_LIMIT = 200_000


class LiveSessions:
    """A bounded LRU of live dialogues and an index of session → condition, both guarded by one lock."""

    def __init__(self, domain: Domain, parser: Callable[[], Any]) -> None:
        self.domain = domain
        self._parser = parser
        self._guard = threading.Lock()
        self._dialogues: "OrderedDict[str, tuple[int, Any]]" = OrderedDict()
        self._conditions: dict[str, int] = {}

    def condition(self, session_id: str) -> int | None:
        """The remembered condition of a session (it never changes), or None."""
        return self._conditions.get(session_id)

    def remember_condition(self, session_id: str, cid: int) -> None:
        with self._guard:
            if len(self._conditions) >= SESSION_INDEX_LIMIT:
                self._conditions.clear()
            self._conditions[session_id] = cid

    def take_dialogue(self, s: Session, sess: SessionRecord, rt: Runtime) -> Any:
        """The session's dialogue: this process's live copy if it is at the stored turn, else restored from SQL.

        The copy is taken out of the cache while a turn uses it and put back only after the commit.
        """
        with self._guard:
            hit = self._dialogues.pop(sess.id, None)
        if hit is not None and hit[0] == sess.turns and hit[1].policy is rt.policy:
            return hit[1]
        return engine.restore_dialogue(repo.dialogue_state(s, sess.id), self.domain, rt.policy, self._parser())

    def keep_dialogue(self, session_id: str, turns: int, dialogue: Any) -> None:
        """Keep a dialogue that is at stored turn count ``turns`` (an ended one is not kept)."""
        if dialogue is None or dialogue.ended:
            return
        with self._guard:
            self._dialogues[session_id] = (turns, dialogue)
            self._dialogues.move_to_end(session_id)
            while len(self._dialogues) > DIALOGUE_CACHE:
                self._dialogues.popitem(last=False)
