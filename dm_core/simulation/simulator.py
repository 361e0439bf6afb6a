"""The simulated user as training loops and load tests see it: an agenda user behind an error model."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Mapping

import numpy as np

from dm_core.domain import Domain, load_domain
from dm_core.simulation.agenda import AgendaUser, UserConfig
from dm_core.simulation.appraisal import AppraisalConfig
from dm_core.simulation.behaviour import UserBehaviour
from dm_core.simulation.errors import make_error_model
from dm_core.simulation.goal import Goal
from dm_core.simulation.profiles import UserProfile


@dataclass
class SimReply:
    """One user turn: the true act, what the system hears (scored N-best), the rating the user gives on this turn
    (+1/−1/0: of the system's act, or when ``late`` of the act before it), and whether the user has ended the
    dialogue; ``psi`` is ψ of the system's act before noise."""

    true_act: str
    nbest: list[tuple[str, float]]
    appraisal: int
    finished: bool
    psi: float = 0.0
    cues: dict[str, float] = field(default_factory=dict)
    late: bool = False


class UserSimulator:
    """``reset(goal=None) -> Goal`` then ``reply(system_act) -> SimReply`` per system turn.

    ``rng`` is required (a Generator or an int seed); it is split into independent streams for goals,
    user behaviour, appraisal noise and recognition errors, so changing the error rate or the appraisal
    settings leaves the sequence of goals unchanged. Appraisal options come as ``appraisal=AppraisalConfig``
    or as its fields as keywords (``p_flip``, ``coverage``, ``coverage_neg``, ``delay``, ``disagree``, ``cues``).
    ``user`` names the simulated user (its behaviour, ``behaviour.py``), ``error_model`` the channel
    (``errors.ERROR_MODELS``). A user who hangs up is heard for certain (the line drops): its ``bye()`` bypasses
    the channel.
    """

    def __init__(self, domain: "Domain | str" = "towninfo", profile: "str | UserProfile" = "average",
                 error_rate: float = 0.15, nbest: int = 3, rng: "np.random.Generator | int | None" = None,
                 appraisal: "AppraisalConfig | Mapping[str, Any] | None" = None, config: UserConfig | None = None,
                 user: "str | UserBehaviour | None" = None, error_model: str | None = None,
                 **appraisal_options: Any) -> None:
        if rng is None:
            raise TypeError("UserSimulator needs rng (a numpy Generator or an int seed)")
        rng = np.random.default_rng(rng) if isinstance(rng, (int, np.integer)) else rng
        self.domain = load_domain(domain) if isinstance(domain, str) else domain
        if isinstance(appraisal, Mapping):
            appraisal = AppraisalConfig(**appraisal)
        appraisal = appraisal or (config.appraisal if config else AppraisalConfig())
        if appraisal_options:
            appraisal = replace(appraisal, **appraisal_options)
        config = replace(config or UserConfig(), appraisal=appraisal)
        user_rng, error_rng = rng.spawn(2)
        self.user = AgendaUser(self.domain, profile, user_rng, config, behaviour=user)
        self.errors = make_error_model(error_model, self.domain, error_rate, nbest, error_rng)

    @property
    def goal(self) -> Goal | None:
        return self.user.goal

    @property
    def finished(self) -> bool:
        return self.user.finished

    @property
    def profile(self) -> UserProfile:
        return self.user.profile

    def set_profile(self, profile: "str | UserProfile") -> None:
        self.user.set_profile(profile)

    def reset(self, goal: "Goal | Mapping[str, Any] | None" = None) -> Goal:
        return self.user.reset(goal)

    def reply(self, system_act: str) -> SimReply:
        """The user's answer to ``system_act``, corrupted by the error model, with the user's rating of it."""
        true = self.user.respond(system_act)
        nbest = [(true, 1.0)] if self.user.hung_up else self.errors.corrupt(true)
        appraisal = self.user.appraise(system_act)
        self.user.note_recognition(nbest[0][0] == true)
        return SimReply(true, nbest, appraisal, self.user.finished, self.user.last_psi, dict(self.user.last_cues),
                        self.user.last_late)

    def success(self) -> bool:
        """Objective success of the current dialogue from the system acts the user has seen."""
        return self.user.success()
