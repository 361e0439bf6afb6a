"""A gymnasium environment over the summary space: the agent picks summary actions, the simulated user answers.

Observation: ψ(s) from ``dm_core.summary.FeatureMap`` (Box in [0, 1]); action: Discrete(len(SUMMARY_ACTIONS));
``info["action_mask"]`` (int8, usable as ``action_space.sample(mask=...)``) marks the allowed actions.
Reward: −1 per system turn, +20 more at the end if the dialogue succeeded (``task_success`` on the acts the user
heard). The episode terminates on a system or user bye (a user hanging up included; a user's bye ends it, heard
or not) and is truncated at ``max_turns`` (no success bonus then). A masked-out action is not spoken: it costs
the turn (−1), leaves the state as it was and sets ``info["invalid_action"]``. ``info["appraisal"]`` is the
user's rating of the act just spoken, for shaping wrappers. gymnasium is optional: without it, creating the env
raises ImportError.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from dm_core.domain import Domain, load_domain
from dm_core.simulation.rewards import TASK_REWARD
from dm_core.simulation.simulator import UserSimulator

try:
    import gymnasium as gym
    from gymnasium import spaces
except ImportError:  # pragma: no cover - exercised only without the optional dependency
    gym = None

_Base: Any = gym.Env if gym is not None else object


class DialogueEnv(_Base):
    """One simulated dialogue per episode, built on ``Dialogue.observe`` / ``Dialogue.respond``."""

    metadata = {"render_modes": ["ansi"]}

    def __init__(self, domain: "Domain | str" = "towninfo", error_rate: float = 0.15, nbest: int = 3,
                 profile: str = "average", seed: int | None = None, max_turns: int = 30,
                 render_mode: str | None = None, **user_options: Any) -> None:
        if gym is None:
            raise ImportError("DialogueEnv needs gymnasium; install it with: pip install 'socialdm[gym]'")
        from dm_core.summary import SUMMARY_ACTIONS, FeatureMap

        self.domain = load_domain(domain) if isinstance(domain, str) else domain
        self.error_rate, self.nbest, self.profile = error_rate, nbest, profile
        self.max_turns = int(max_turns)
        self.render_mode = render_mode
        self.user_options = user_options
        self.feature_map = FeatureMap()
        self.actions = SUMMARY_ACTIONS
        self.observation_space = spaces.Box(0.0, 1.0, (self.feature_map.n_features,), dtype=np.float64)
        self.action_space = spaces.Discrete(len(SUMMARY_ACTIONS))
        self._seed = seed
        self._make(seed)
        self.dialogue = None

    def _make(self, seed: int | None) -> None:
        root = np.random.default_rng(seed)
        user_rng, self._dialogue_rng = root.spawn(2)
        self.user = UserSimulator(self.domain, profile=self.profile, error_rate=self.error_rate, nbest=self.nbest,
                                  rng=user_rng, **self.user_options)

    def _info(self, reply: Any, mask: np.ndarray, **extra: Any) -> dict[str, Any]:
        return {"action_mask": mask.astype(np.int8), "appraisal": int(reply.appraisal) if reply else 0,
                "user_act": reply.true_act if reply else None, "nbest": list(reply.nbest) if reply else [],
                "system_act": self.dialogue.last_act, **extra}

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Start a dialogue (``options["goal"]`` fixes the user goal); returns ψ(s) and info."""
        from dm_core.dialogue import Dialogue
        from dm_core.policy import ExpertPolicy

        super().reset(seed=seed)
        if seed is not None:
            self._make(seed)
        self.goal = self.user.reset((options or {}).get("goal"))
        self.dialogue = Dialogue(self.domain, ExpertPolicy(), rng=self._dialogue_rng, max_turns=self.max_turns)
        self.system_acts = [self.dialogue.start().act]
        self.turns = 1
        reply = self.user.reply(self.system_acts[0])
        self._state, self._mask = self.dialogue.observe(acts=reply.nbest)
        self._obs = self.feature_map.features(self._state)
        return self._obs.copy(), self._info(reply, self._mask, goal=self.goal.to_dict())

    @property
    def summary_state(self) -> Any:
        """The current ``SummaryState`` (what ψ(s) was computed from), e.g. for a rule-based agent."""
        return self._state

    def step(self, action: int):
        if self.dialogue is None:
            raise RuntimeError("call reset() first")
        action = int(action)
        reward = float(TASK_REWARD["turn"])
        if not self._mask[action]:
            self.turns += 1
            truncated = self.turns > self.max_turns
            return self._obs.copy(), reward, False, truncated, self._info(None, self._mask, invalid_action=True)
        turn = self.dialogue.respond(action)
        self.system_acts.append(turn.act)
        self.turns += 1
        reply = self.user.reply(turn.act)
        terminated = turn.ended_by in ("system", "user") or reply.finished
        truncated = not terminated and (turn.ended_by == "limit" or self.turns > self.max_turns)
        if not (terminated or truncated):
            self._state, self._mask = self.dialogue.observe(acts=reply.nbest)
            self._obs = self.feature_map.features(self._state)
        success = terminated and self.user.success()  # on the acts the user heard, the goal as it ends
        reward += TASK_REWARD["success"] * success
        info = self._info(reply, self._mask, success=bool(success) if (terminated or truncated) else None)
        return self._obs.copy(), reward, bool(terminated), bool(truncated), info

    def render(self) -> str | None:
        if self.render_mode == "ansi" and self.dialogue is not None:
            return "\n".join(self.system_acts)
        return None
