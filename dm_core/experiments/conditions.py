"""Named training conditions: which learner, exploration and shaping a policy is trained with."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace
from typing import Any


@dataclass(frozen=True)
class Condition:
    """A learning condition of the paper's study (BASELINE, SOCIAL, ...), or a fixed reference policy.

    ``cues`` filters the simulated appraisals ("all", "pos", "neg"); ``shaping`` names a shaper variant of
    ``dm_core.shaping`` and ``shaping_params`` its parameters (e.g. the scale ``lam``); ``features`` are
    keyword options of the feature map (e.g. ``score_scale``); ``action_set`` names the summary actions the
    policy chooses among (``dm_core.summary.ACTION_SETS``) and ``scratch`` takes their masks away (an
    inapplicable choice wastes the turn, bye is open).
    """

    name: str
    learner: str = "ktdq"
    shaping: str = "none"
    shaping_params: dict[str, Any] = field(default_factory=dict)
    cues: str = "all"
    exploration: dict[str, Any] = field(default_factory=lambda: {"kind": "bonus", "beta": 10.0, "beta0": 1.0})
    ktd: dict[str, Any] = field(default_factory=dict)
    features: dict[str, Any] = field(default_factory=dict)
    action_set: str = "his"
    scratch: bool = False

    def __post_init__(self) -> None:
        from dm_core.summary import check_action_set

        check_action_set(self.action_set)
        if not isinstance(self.scratch, bool):
            raise ValueError(f"condition {self.name}: scratch must be true or false, not {self.scratch!r}")

    @property
    def learns(self) -> bool:
        """Whether the condition's learner updates from transitions (``dm_core.agent.LEARNERS``)."""
        from dm_core.agent import learner_kind

        return learner_kind(self.learner).learns

    @property
    def policy_invariant(self) -> bool:
        """Whether the condition's shaping keeps the task reward's optimal policy (``Shaper.policy_invariant``)."""
        from dm_core.shaping import shaper_class

        return shaper_class(self.shaping).policy_invariant(self.shaping_params)

    def with_overrides(self, **changes: Any) -> "Condition":
        """A copy with some fields replaced; dict fields are merged rather than replaced, except a dict that
        names another ``kind`` (an exploration rule of another kind keeps none of the old one's parameters)."""
        merged = {}
        for k, v in changes.items():
            cur = getattr(self, k)
            if isinstance(cur, dict) and isinstance(v, dict) and v.get("kind", cur.get("kind")) == cur.get("kind"):
                merged[k] = {**cur, **v}
            else:
                merged[k] = v
        return replace(self, **merged)

    def to_dict(self) -> dict[str, Any]:
        """The fields; ``action_set`` and ``scratch`` only when they are not the defaults, so that the records of
        runs made before they existed still match (and resume)."""
        d = asdict(self)
        if d["action_set"] == "his":
            del d["action_set"]
        if not d["scratch"]:
            del d["scratch"]
        return d


CONDITIONS: dict[str, Condition] = {c.name: c for c in [
    Condition("baseline"),
    Condition("social", shaping="cumulative", shaping_params={"lam": 1.0}),
    Condition("social-pos", shaping="cumulative", shaping_params={"lam": 1.0}, cues="pos"),
    Condition("social-neg", shaping="cumulative", shaping_params={"lam": 1.0}, cues="neg"),
    Condition("social-learned", shaping="learned", shaping_params={"lam": 1.0}),
    Condition("social-advice", shaping="advice", shaping_params={"lam": 1.0}),
    Condition("social-naive", shaping="naive", shaping_params={"lam": 1.0}),
    Condition("social-keep", shaping="cumulative", shaping_params={"lam": 1.0, "keep_terminal": True}),
    Condition("sarsa", learner="ktdsarsa"),
    Condition("expert", learner="expert"),
    Condition("random", learner="random"),
]}


def get_condition(name: str, **overrides: Any) -> Condition:
    """A named condition, optionally with overridden fields."""
    try:
        base = CONDITIONS[name]
    except KeyError:
        raise ValueError(f"unknown condition {name!r}; known: {', '.join(CONDITIONS)}") from None
    return base.with_overrides(**overrides) if overrides else base
