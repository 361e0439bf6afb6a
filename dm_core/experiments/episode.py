"""One simulated dialogue: the simulated user talks to a Dialogue; the learner sees each completed transition."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from dm_core.dialogue import Dialogue, SystemTurn
from dm_core.policy import Policy, Transition
from dm_core.simulation import SimReply, UserSimulator
from dm_core.summary.action_set import WASTED_TURN

TURN_REWARD = -1.0
SUCCESS_REWARD = 20.0


@dataclass
class EpisodeResult:
    """What one dialogue gave: objective success, task return, length and the appraisals received; ``wasted``
    counts the system turns that said ``repeat()`` (under ``scratch``, an action its rule did not allow)."""

    success: bool
    task_return: float
    turns: int
    shaped_return: float
    appraisals_pos: int
    appraisals_neg: int
    updates: int
    ended_by: str | None
    actions: list[str] = field(default_factory=list)
    wasted: int = 0

    def row(self) -> dict[str, Any]:
        return {"success": int(self.success), "task_return": self.task_return, "turns": self.turns,
                "shaped_return": round(self.shaped_return, 6), "appraisals_pos": self.appraisals_pos,
                "appraisals_neg": self.appraisals_neg, "updates": self.updates, "ended_by": self.ended_by or "",
                "wasted": self.wasted}


def run_episode(dialogue: Dialogue, user: UserSimulator, policy: Policy, shaper: Any = None, *,
                learn: bool = True,
                observe: Callable[[SystemTurn, SimReply, SystemTurn], None] | None = None) -> EpisodeResult:
    """Run one dialogue to its end; when ``learn``, feed every completed transition to ``policy.update``.

    Transition t is (state t, action t, reward, state t+1): −1 per system turn, +20 more on the terminal
    one if the dialogue succeeded; the learner sees the shaped reward (the appraisal ψ_t given with the user's
    reply to system act t enters through ``shaper``, and so does the advice a look-ahead-advice shaper adds to
    the learner's bootstrap). ψ_t is the rating the user gives on that turn: of act t, or, with the simulated
    user's ``delay``, its late rating of act t−1, which the learner and the dialogue's appraisal sum then credit
    to turn t, as a channel without turn ids would. A user who hangs up or says bye has left, whether or not the
    system heard it (as in PyDial's simulation loop and ``DialogueEnv``): transition t is terminal, the system's
    reply to that bye is spoken to no one, and success is judged on the acts the user heard (``user.success()``).
    ``observe(turn, reply, next_turn)``, if given, sees every system turn the user answered and the system's
    reply to it (a trace, as ``tools/expert_failures.py`` writes one); it must not change them.
    """
    user.reset()
    if shaper is not None:
        shaper.reset()
    turn = dialogue.start()
    system_acts = [turn.act]
    actions = [turn.action]
    tally = {"task": 0.0, "shaped": 0.0, "pos": 0, "neg": 0, "updates": 0}

    def close(t: Any, nxt: Any, psi: int, reward: float) -> None:
        """Transition t: to ``nxt``, or terminal when ``nxt`` is None; shaped, learned, tallied."""
        terminal = nxt is None
        shaped = reward if shaper is None else shaper.shape(
            reward, psi, t.features, None if terminal else nxt.features, terminal,
            t.action_index, None if terminal else nxt.action_index)
        advice = None if terminal or shaper is None else shaper.bootstrap_advice(nxt.features, nxt.action_index)
        tally["task"] += reward
        tally["shaped"] += shaped
        if learn and policy.update(Transition(
                features=t.features, action=t.action_index, reward=shaped,
                next_features=None if terminal else nxt.features, next_mask=None if terminal else nxt.mask,
                terminal=terminal, next_action=None if terminal else nxt.action_index, next_advice=advice)):
            tally["updates"] += 1

    while True:
        reply = user.reply(turn.act)
        psi = int(reply.appraisal)
        tally["pos"] += psi > 0
        tally["neg"] += psi < 0
        if turn.ended:  # the system chose bye: its own transition is the terminal one
            ended_by, success = dialogue.ended_by, user.success()
            close(turn, None, psi, TURN_REWARD + SUCCESS_REWARD * success)
            break
        if psi:
            dialogue.appraise(psi)
        nxt = dialogue.step(acts=reply.nbest)
        system_acts.append(nxt.act)
        if observe is not None:
            observe(turn, reply, nxt)
        if reply.finished or (nxt.ended and nxt.ended_by in ("user", "limit")):
            ended_by = "user" if reply.finished else nxt.ended_by
            success = ended_by != "limit" and user.success()
            close(turn, None, psi, TURN_REWARD + SUCCESS_REWARD * success)
            break
        close(turn, nxt, psi, TURN_REWARD)
        actions.append(nxt.action)
        turn = nxt
    return EpisodeResult(success=bool(success), task_return=tally["task"], turns=len(system_acts) - 1,
                         shaped_return=tally["shaped"], appraisals_pos=tally["pos"], appraisals_neg=tally["neg"],
                         updates=tally["updates"], ended_by=ended_by, actions=actions,
                         wasted=system_acts.count(WASTED_TURN))
