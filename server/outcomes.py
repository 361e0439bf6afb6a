"""A session's outcomes: each completed transition's task and shaped reward, given to the condition's learner,
and the final judgement of success when the dialogue ends for good."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from sqlalchemy.orm import Session

from server import engine, repository as repo
from server.jsonsafe import clean
from server.learning import Runtime
from server.models import utcnow
from server.repository import LockedCondition, SessionRecord

if TYPE_CHECKING:
    from server.service import ConditionInfo, TrialService


def learn(svc: TrialService, s: Session, sess: SessionRecord, info: ConditionInfo, rt: Runtime, k: int, *,
          terminal: bool, success: bool, nxt: dict | None, appraisal: int | None | object = ...,
          cond: LockedCondition | None = None) -> float | None:
    """Complete transition k (system turn k's state and action) and give it to the condition's learner.

    Reads only the few columns of the session's earlier turns that the shaper replays (turn k alone when nothing
    is replayed: no shaping, or a fitted potential); returns the task reward given to turn k (None if it has no
    transition). A fitted potential is fitted only when the transition is logged (not frozen), so every worker
    replaying the log reaches the same potential.
    """
    if k < 0:
        return None
    # the shaper that replays the earlier transitions depends on the condition's settings alone, not on its state
    fitted = rt.shaper is not None and rt.shaper.fitted
    replaying = None if fitted else engine.make_shaper(info.config, rt.policy)
    if replaying is not None:
        rows = repo.turn_history(s, sess.id, k)
        start = rows[k] if len(rows) > k else None
    else:
        rows, start = None, repo.turn_step(s, sess.id, k)
    if start is None:
        return None
    if start.features is None or start.action_index is None:
        return None
    if appraisal is ...:
        appraisal = repo.counted_appraisal(s, sess.id, k)
    reward = engine.TURN_REWARD + (engine.SUCCESS_REWARD if terminal and success else 0.0)
    next_features = None if terminal or nxt is None else nxt["features"]
    next_action = None if terminal or nxt is None else nxt["action_index"]
    learns = info.config.learns
    if learns and cond is None:
        cond = repo.lock_condition(s, info.id)
    elif not learns:
        cond = None
    logs = cond is not None and not cond.frozen
    if logs:  # shape on the condition's learning state at the log's head, which this transition then extends
        svc.learning.sync(s, rt, cond.head_seq)
    shaped = _shape(rt, fitted, replaying, rows, start, k, reward, appraisal, next_features, terminal, next_action,
                    learn=logs)
    values: dict[str, Any] = {"reward": reward, "shaped_reward": shaped.reward if _finite(shaped.reward) else None,
                              "appraisal": appraisal}
    if shaped.potential is not None:
        values["potential"] = shaped.potential if _finite(shaped.potential) else None
    if nxt is not None and shaped.next_potential is not None:
        nxt["potential"] = shaped.next_potential if _finite(shaped.next_potential) else None
    if logs:
        payload = clean(engine.transition_payload(start.features, start.action_index, shaped.reward, next_features,
                                                  None if terminal or nxt is None else nxt["mask"], terminal,
                                                  next_action, appraisal, shaped.next_advice))
        seq, accepted = svc.learning.append_update(s, rt, payload, sess.id, k, cond=cond)
        values["update_seq"] = seq
        svc.metrics.updates.labels(info.config.name, str(accepted).lower()).inc()
    repo.set_turn_outcome(s, sess.id, k, values)
    return reward


def finalize(svc: TrialService, s: Session, sess: SessionRecord, info: ConditionInfo, rt: Runtime,
             answer: bool | None, reason: str) -> None:
    """End the dialogue for good: judge success and learn the terminal transition (idempotent)."""
    if sess.finalized:
        return
    turns = repo.turn_outcomes(s, sess.id)
    abandoned = reason == "timeout" and not sess.ended
    if sess.ended_by == "limit" or abandoned:
        success = False
    elif sess.scenario:
        success = engine.objective_success(sess.scenario, svc.domain, [t.system_act for t in turns])
    else:
        success = bool(answer)
    k = len(turns) - 2 if sess.ended_by in ("user", "limit") else len(turns) - 1
    svc.learning.sync(s, rt)
    last = learn(svc, s, sess, info, rt, k, terminal=True, success=success, nxt=None)
    values: dict[str, Any] = {
        "finalized": True, "success": success, "expired": abandoned,
        "task_return": float(sum(t.reward for t in turns[:max(k, 0)] if t.reward is not None) + (last or 0.0))}
    if not sess.ended:
        values.update(ended=True, ended_by="timeout" if reason == "timeout" else "participant", ended_at=utcnow())
    repo.update_session(s, sess, **values)
    svc.metrics.ended.labels(info.config.name, "success" if success else "failure").inc()


def _shape(rt: Runtime, fitted: bool, shaper: Any, rows: Any, start: Any, k: int, reward: float,
           appraisal: int | None, next_features: Any, terminal: bool, next_action: int | None,
           learn: bool) -> engine.Shaped:
    """Transition k's shaping (``start`` is turn k): with the condition's fitted potential (B, C; ``fitted``), the
    session resumed at the potential its turn k was entered with; otherwise with ``shaper``, a fresh one that
    replays the session's earlier transitions ``rows`` (turns 0..k; both None when the condition has no shaping)."""
    if fitted:
        return engine.shape_fitted(rt.shaper, start.potential, reward, appraisal, start.features, next_features,
                                   terminal, start.action_index, next_action, learn)
    if shaper is None:
        return engine.Shaped(float(reward))
    history = [_history(rows[j], rows[j + 1]) for j in range(k) if rows[j].features is not None
               and rows[j].action_index is not None and rows[j].reward is not None]
    return engine.Shaped(engine.shaped_reward(shaper, history, reward, appraisal, start.features, next_features,
                                              terminal, start.action_index, next_action))


def _finite(x: Any) -> bool:
    try:
        return x is not None and float(x) == float(x) and abs(float(x)) != float("inf")
    except (TypeError, ValueError):
        return False


def _history(t: Any, nxt: Any) -> dict:
    return {"reward": t.reward, "appraisal": t.appraisal, "features": t.features, "next_features": nxt.features,
            "terminal": False, "action": t.action_index, "next_action": nxt.action_index}
