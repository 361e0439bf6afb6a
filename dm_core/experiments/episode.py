"""One simulated dialogue: the simulated user talks to a Dialogue; the learner sees each completed transition."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from dm_core.dialogue import Dialogue
from dm_core.policy import Policy, Transition
from dm_core.simulation import UserSimulator, task_success

TURN_REWARD = -1.0
SUCCESS_REWARD = 20.0


@dataclass
class EpisodeResult:
    """What one dialogue gave: objective success, task return, length and the appraisals received."""

    success: bool
    task_return: float
    turns: int
    shaped_return: float
    appraisals_pos: int
    appraisals_neg: int
    updates: int
    ended_by: str | None
    actions: list[str] = field(default_factory=list)

    def row(self) -> dict[str, Any]:
        return {"success": int(self.success), "task_return": self.task_return, "turns": self.turns,
                "shaped_return": round(self.shaped_return, 6), "appraisals_pos": self.appraisals_pos,
                "appraisals_neg": self.appraisals_neg, "updates": self.updates, "ended_by": self.ended_by or ""}


def run_episode(dialogue: Dialogue, user: UserSimulator, policy: Policy, shaper: Any = None, *,
                learn: bool = True) -> EpisodeResult:
    """Run one dialogue to its end; when ``learn``, feed every completed transition to ``policy.update``.

    Transition t is (state t, action t, reward, state t+1): −1 per system turn, +20 more on the terminal
    one if the dialogue succeeded; the learner sees the shaped reward (the appraisal ψ_t of system act t
    enters through ``shaper``). A user who hangs up or says bye makes transition t terminal.
    """
    user.reset()
    if shaper is not None:
        shaper.reset()
    turn = dialogue.start()
    system_acts = [turn.act]
    task_return = shaped_return = 0.0
    pos = neg = updates = 0
    actions = [turn.action]
    while True:
        reply = user.reply(turn.act)
        psi = int(reply.appraisal)
        pos += psi > 0
        neg += psi < 0
        if psi:
            dialogue.appraise(psi)
        nxt = dialogue.step(acts=reply.nbest)
        system_acts.append(nxt.act)
        user_ended = nxt.ended and nxt.ended_by in ("user", "limit")
        terminal = user_ended
        reward = TURN_REWARD
        if terminal:
            success = nxt.ended_by != "limit" and task_success(user.goal, dialogue.domain, system_acts)
            reward += SUCCESS_REWARD * success
        task_return += reward
        shaped = reward if shaper is None else shaper.shape(
            reward, psi, turn.features, None if terminal else nxt.features, terminal,
            turn.action_index, None if terminal else nxt.action_index)
        shaped_return += shaped
        if learn and policy.update(Transition(
                features=turn.features, action=turn.action_index, reward=shaped,
                next_features=None if terminal else nxt.features, next_mask=None if terminal else nxt.mask,
                terminal=terminal, next_action=None if terminal else nxt.action_index)):
            updates += 1
        if terminal:
            break
        actions.append(nxt.action)
        turn = nxt
        if nxt.ended:
            # The system chose bye: its own transition is the terminal one.
            reply = user.reply(nxt.act)
            psi = int(reply.appraisal)
            pos += psi > 0
            neg += psi < 0
            success = task_success(user.goal, dialogue.domain, system_acts)
            reward = TURN_REWARD + SUCCESS_REWARD * success
            task_return += reward
            shaped = reward if shaper is None else shaper.shape(
                reward, psi, nxt.features, None, True, nxt.action_index, None)
            shaped_return += shaped
            if learn and policy.update(Transition(
                    features=nxt.features, action=nxt.action_index, reward=shaped, next_features=None,
                    next_mask=None, terminal=True, next_action=None)):
                updates += 1
            break
    return EpisodeResult(success=bool(success), task_return=task_return, turns=len(system_acts) - 1,
                         shaped_return=shaped_return, appraisals_pos=pos, appraisals_neg=neg, updates=updates,
                         ended_by=dialogue_ended_by(nxt), actions=actions)


def dialogue_ended_by(turn: Any) -> str | None:
    return getattr(turn, "ended_by", None)

