"""The server's use of dm_core: starting policies, dialogues, shapers and transitions in JSON-safe form."""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from dm_core.domain import Domain
from server.trial import ConditionConfig

log = logging.getLogger("socialdm.server")

TURN_REWARD = -1.0
SUCCESS_REWARD = 20.0


def agent_condition(cond: ConditionConfig) -> Any:
    """The trial arm as a dm_core condition, for ``dm_core.agent.build_agent``."""
    from dm_core.experiments.conditions import Condition

    return Condition(cond.name, learner=cond.learner, shaping=cond.shaping, shaping_params=dict(cond.shaping_params),
                     exploration=dict(cond.exploration), ktd=dict(cond.ktd), action_set=cond.action_set,
                     scratch=cond.scratch)


def start_policy(cond: ConditionConfig, domain: Domain, base: Path) -> Any:
    """The condition's policy at version 0: its starting file, or the fresh one ``build_agent`` makes (a learner
    of a cumulative-shaping condition carries the appraisal sum in its state, as in the simulation)."""
    from dm_core.agent import build_agent, learner_kind
    from dm_core.policy import load_policy

    path = cond.start_policy_path(base) if learner_kind(cond.learner).learns else None
    if path is not None and path.is_file():
        return _with_condition_settings(_on_the_arms_actions(load_policy(path, domain), cond, domain, path), cond)
    if path is not None:
        log.warning("condition %s: starting policy %s not found; starting from a fresh %s learner",
                    cond.name, path, cond.learner)
    return build_agent(agent_condition(cond), domain).policy


def start_agent(cond: ConditionConfig, domain: Domain, base: Path) -> Any:
    """The condition's agent at version 0 (``build_agent`` on its starting policy): policy and shaper."""
    from dm_core.agent import build_agent

    return build_agent(agent_condition(cond), domain, start_policy(cond, domain, base))


def restore_agent(state: dict, cond: ConditionConfig, domain: Domain) -> Any:
    """The condition's agent from a stored learning state (``Agent.to_dict``, or a bare policy dict)."""
    from dm_core.agent import agent_from_dict

    return agent_from_dict(state, agent_condition(cond), domain)


def _on_the_arms_actions(policy: Any, cond: ConditionConfig, domain: Domain, path: Path) -> Any:
    """``policy`` if it was trained on the arm's action set; a file of another set is refused (its θ has one block
    per action of that set, so it cannot act on this one)."""
    from dm_core.summary import get_action_set

    if policy.action_set != get_action_set(cond.action_set, domain, cond.scratch):
        raise ValueError(f"condition {cond.name}: starting policy {path.name} was trained on the action set "
                         f"{policy.action_set.spec()}, not the arm's {{'name': {cond.action_set!r}, "
                         f"'scratch': {cond.scratch}}}")
    return policy


def _with_condition_settings(policy: Any, cond: ConditionConfig) -> Any:
    """A starting policy file under the condition's exploration rule and KTD settings: the trial config, not the
    file, says how the condition explores and learns (θ and P stay the file's)."""
    from dm_core.policy.exploration import make_exploration
    from dm_core.policy.ktd import KTDConfig

    if getattr(policy, "learner", None) is None:
        return policy
    policy.exploration = make_exploration(dict(cond.exploration))
    if cond.ktd:
        try:
            policy.learner.config = KTDConfig.from_dict({**policy.learner.config.to_dict(), **cond.ktd})
        except ValueError as err:
            raise ValueError(f"condition {cond.name}: its starting policy cannot take its KTD settings: {err}") from None
    return policy


def make_shaper(cond: ConditionConfig, policy: Any) -> Any | None:
    """The condition's shaper for ``policy`` (None for no shaping), as ``build_agent`` makes it. A shaper without a
    fitted potential is rebuilt for each transition from the session's history (``shaped_reward``); a fitted one
    (B, C) is the condition's own, part of its learning state (``shape_fitted``)."""
    from dm_core.agent import build_shaper

    return build_shaper(agent_condition(cond), policy)


def make_parser(domain: Domain) -> Any:
    """The domain's NLU parser, built once and shared by every dialogue."""
    from dm_core.nlu import Parser

    return Parser(domain)


def new_dialogue(domain: Domain, policy: Any, rng: np.random.Generator, max_turns: int, explore: bool,
                 parser: Any = None) -> Any:
    from dm_core.dialogue import Dialogue

    return Dialogue(domain, policy, parser=parser, max_turns=max_turns, rng=rng, explore=explore)


def restore_dialogue(state: dict, domain: Domain, policy: Any, parser: Any = None) -> Any:
    """A stored session's dialogue (its own generator state travels with it)."""
    from dm_core.dialogue import Dialogue

    return Dialogue.from_dict(state, domain, policy, parser=parser)


def turn_rng(seed: int, index: int, stream: int) -> np.random.Generator:
    """The generator of one turn of one session: reproducible, independent of other sessions and workers."""
    return np.random.default_rng([seed, index, stream])


def as_list(a: Any) -> list | None:
    if a is None:
        return None
    return np.asarray(a).tolist()


def transition_payload(features: Any, action: int, reward: float, next_features: Any, next_mask: Any,
                       terminal: bool, next_action: int | None, appraisal: int | None = None,
                       next_advice: Any = None) -> dict:
    """A policy-log entry: the transition the policy learns (``reward`` is the shaped one, ``next_advice`` what
    an advising shaper adds to its bootstrap) and the appraisal a fitted potential is fitted to."""
    return {"features": as_list(features), "action": int(action), "reward": float(reward),
            "next_features": as_list(next_features), "next_mask": as_list(next_mask), "terminal": bool(terminal),
            "next_action": None if next_action is None else int(next_action),
            "appraisal": int(appraisal or 0), "next_advice": as_list(next_advice)}


def transition_from_payload(p: dict) -> Any:
    from dm_core.policy import Transition

    nf = p.get("next_features")
    nm = p.get("next_mask")
    return Transition(features=np.asarray(p["features"], dtype=float), action=int(p["action"]),
                      reward=float(p["reward"]),
                      next_features=None if nf is None else np.asarray(nf, dtype=float),
                      next_mask=None if nm is None else np.asarray(nm, dtype=bool),
                      terminal=bool(p["terminal"]), next_action=p.get("next_action"),
                      next_advice=_arr(p.get("next_advice")))


def observe_payload(shaper: Any | None, p: dict) -> None:
    """Apply a logged transition's fit to the condition's fitted potential (what ``shape_fitted`` did live)."""
    if shaper is not None and shaper.fitted:
        shaper.observe(p.get("appraisal") or 0, _arr(p["features"]), int(p["action"]))


@dataclass
class Shaped:
    """A transition's shaping: the learner's reward, the potential of its state as used and of the next state as
    entered (fitted potentials only; None otherwise or at the end) and the advice added to the bootstrap."""

    reward: float
    potential: float | None = None
    next_potential: float | None = None
    next_advice: list | None = None


def shape_fitted(shaper: Any, entered: float | None, reward: float, appraisal: int | None, features: Any,
                 next_features: Any, terminal: bool, action: int, next_action: int | None, learn: bool) -> Shaped:
    """Shape one transition with the condition's fitted potential, the session's dialogue resumed at the potential
    its current state was entered with (``learn``: fit it, as the policy log then records). The shaper is left
    between dialogues (``reset``), so its stored state is the fit alone, the same in every worker."""
    x, xn = _arr(features), _arr(next_features)
    shaper.resume(entered, action)
    try:
        phi = shaper.current(x, action)
        shaped = shaper.shape(reward, appraisal or 0, x, xn, terminal, action, next_action, learn=learn)
        nxt = None if terminal or xn is None else shaper.entered
        advice = None if terminal or xn is None else as_list(shaper.bootstrap_advice(xn, next_action))
    finally:
        shaper.reset()
    return Shaped(float(shaped), float(phi), None if nxt is None else float(nxt), advice)


def shaped_reward(shaper: Any | None, history: list[dict], reward: float, appraisal: int | None,
                  features: Any, next_features: Any, terminal: bool, action: int, next_action: int | None) -> float:
    """The learner's reward for one transition: the session's shaper is rebuilt by replaying its history."""
    if shaper is None:
        return float(reward)
    shaper.reset()
    for h in history:
        shaper.shape(h["reward"], h["appraisal"] or 0, _arr(h["features"]), _arr(h["next_features"]), h["terminal"],
                     h["action"], h["next_action"])
    return float(shaper.shape(reward, appraisal or 0, _arr(features), _arr(next_features), terminal, action, next_action))


def _arr(x: Any) -> np.ndarray | None:
    return None if x is None else np.asarray(x, dtype=float)


def objective_success(scenario: dict, domain: Domain, system_acts: list[str]) -> bool:
    from dm_core.simulation import Goal, task_success

    goal = Goal(constraints=dict(scenario["constraints"]), requests=list(scenario.get("requests", [])))
    return bool(task_success(goal, domain, system_acts))
