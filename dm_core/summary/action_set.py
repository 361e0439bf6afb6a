"""Summary actions as data: an action is an object with ``allowed(ctx)`` (its mask rule) and ``realise(ctx)``
(the system act it becomes), and an action set is a named, ordered tuple of them (paper §2.3).

The sets are registered by name (``ACTION_SETS``; ``his``, the default, and ``pydial``) and built for a domain
by ``get_action_set(name, domain, scratch=False)`` (a slot-wise set has one action per slot of the domain).
Every set has a ``greet`` and a ``bye`` action: the dialogue opens with the first and closes with the second
when the user says goodbye.

``scratch=True`` takes any set's masks away but feasibility: every action may be chosen at every turn, bye
included (bye open), and an action whose own rule does not allow it in the belief wastes the turn: the system
says ``repeat()`` (issue 14's probe of learning from scratch). Without ``scratch`` a masked action is never
chosen; what a set's ``realise`` does with one anyway is the set's own business (``his`` falls back to the
nearest act that applies, as it always did; ``pydial`` refuses).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING, Any, Callable, Iterator, Sequence

import numpy as np

from dm_core.summary.belief_state import BeliefState, GoalHypothesis
from dm_core.summary.goal import (
    goal_of, has_constraint, pending_requests, select_slot, top_two, unconfirmed, unfilled_slots, venue_in_focus,
)

if TYPE_CHECKING:
    from dm_core.domain import Domain
    from dm_core.summary.state import SummaryState

BYE_RULES = ("strict", "offered", "always")
WASTED_TURN = "repeat()"
CLOSE = "bye()"  # what bye says under scratch where the set's own rule would not allow it
DEFAULT_ACTION_SET = "his"


def check_bye_rule(rule: str) -> str:
    """``rule`` if it is one of BYE_RULES, else ValueError."""
    if rule not in BYE_RULES:
        raise ValueError(f"unknown bye rule {rule!r}; expected one of {BYE_RULES}")
    return rule


class ActionContext:
    """What the actions of one turn look at: the belief, the domain, the summary state and the bye rule, with the
    questions several actions ask about the top hypotheses answered once (the belief must not change meanwhile)."""

    def __init__(self, belief: BeliefState, domain: "Domain", state: "SummaryState | None" = None,
                 bye_rule: str = "strict") -> None:
        self.belief = belief
        self.domain = domain
        self._state = state
        self.bye_rule = bye_rule
        self.extra: dict[str, Any] = {}  # what a set computes once per turn for its actions (e.g. pydial's view)

    @property
    def state(self) -> "SummaryState":
        if self._state is None:
            from dm_core.summary.state import summarise

            self._state = summarise(self.belief, self.domain)
        return self._state

    @cached_property
    def top_two(self) -> tuple[GoalHypothesis | None, GoalHypothesis | None]:
        return top_two(self.belief)

    @property
    def h1(self) -> GoalHypothesis | None:
        return self.top_two[0]

    @property
    def h2(self) -> GoalHypothesis | None:
        return self.top_two[1]

    @cached_property
    def goal(self) -> dict[str, str]:
        """The user's side of h1's goal."""
        return goal_of(self.h1, self.domain)

    @cached_property
    def unfilled(self) -> tuple[str, ...]:
        return unfilled_slots(self.goal, self.domain)

    @cached_property
    def unconfirmed(self) -> tuple[str, ...]:
        return unconfirmed(self.h1)

    @cached_property
    def select_slot(self) -> str | None:
        return select_slot(self.h1, self.h2)

    @cached_property
    def has_constraint(self) -> bool:
        return has_constraint(self.h1, self.domain)

    @cached_property
    def focus(self) -> dict[str, str] | None:
        """The venue in focus (the last offered, if a real venue)."""
        return venue_in_focus(self.belief, self.domain)

    @cached_property
    def pending(self) -> list[str]:
        return pending_requests(self.belief)

    @cached_property
    def anything_offered(self) -> bool:
        return bool(self.belief.offered) or bool(self.belief.offered_history)


class SummaryAction:
    """One summary action: ``name`` (unique in its set), ``kind`` (what it does, shared by e.g. every slot's
    request: the expert's rules propose kinds), ``source`` (where its definition comes from, for the docs)."""

    name: str = ""
    kind: str = ""
    source: str = ""

    def allowed(self, ctx: ActionContext) -> bool:
        """Whether the action applies in ``ctx`` (the set's mask lets the policy choose it, if also ``useful``)."""
        raise NotImplementedError

    def useful(self, ctx: ActionContext) -> bool:
        """A further condition of the mask on an action that applies: False where it is never what a dialogue
        needs (``scratch`` leaves it out, as it leaves out every mask rule; the act is still what ``realise``
        says)."""
        return True

    def realise(self, ctx: ActionContext) -> str:
        """The canonical system act this action is in ``ctx``."""
        raise NotImplementedError

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.name}>"


@dataclass(frozen=True, eq=False)
class ActionSet:
    """A named, ordered tuple of summary actions; index i of a mask, of Q(s,·) and of a Decision is action i."""

    name: str
    actions: tuple[SummaryAction, ...]
    scratch: bool = False
    _index: dict[str, int] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        names = [a.name for a in self.actions]
        if len(set(names)) != len(names):
            raise ValueError(f"action set {self.name!r}: action names must be unique")
        for needed in ("greet", "bye"):
            if needed not in names:
                raise ValueError(f"action set {self.name!r} has no {needed!r} action")
        object.__setattr__(self, "_index", {n: i for i, n in enumerate(names)})

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(a.name for a in self.actions)

    @property
    def slots(self) -> tuple[str, ...]:
        """The slots of the set's slot-wise actions (``action.slot``), in order; () for a set without any."""
        return tuple(dict.fromkeys(a.slot for a in self.actions if getattr(a, "slot", None)))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, ActionSet) and (self.name, self.names, self.scratch) == (
            other.name, other.names, other.scratch)

    def __hash__(self) -> int:
        return hash((self.name, self.names, self.scratch))

    def __len__(self) -> int:
        return len(self.actions)

    def __iter__(self) -> Iterator[SummaryAction]:
        return iter(self.actions)

    def index(self, action: str | int) -> int:
        """The index of an action given by name or index; ValueError if the set has no such action."""
        if isinstance(action, (int, np.integer)) and not isinstance(action, bool):
            if not 0 <= int(action) < len(self.actions):
                raise ValueError(f"summary action index {action} out of range for action set {self.name!r}")
            return int(action)
        if action not in self._index:
            raise ValueError(f"unknown summary action {action!r} in action set {self.name!r}; "
                             f"expected one of {self.names}")
        return self._index[action]

    def __getitem__(self, action: str | int) -> SummaryAction:
        return self.actions[self.index(action)]

    def mask(self, ctx: ActionContext) -> np.ndarray:
        """Boolean mask over the actions: each one's rule, ``allowed`` and ``useful`` (every action with ``scratch``);
        bye if none is allowed."""
        if self.scratch:
            return np.ones(len(self.actions), dtype=bool)
        mask = np.array([a.allowed(ctx) and a.useful(ctx) for a in self.actions], dtype=bool)
        if not mask.any():
            mask[self._index["bye"]] = True
        return mask

    def realise(self, action: str | int, ctx: ActionContext) -> str:
        """The system act of an action; with ``scratch``, for one its rule does not allow, ``repeat()`` (``bye()`` for
        bye, which is open)."""
        a = self[action]
        if self.scratch and not a.allowed(ctx):
            return CLOSE if a.name == "bye" else WASTED_TURN
        return a.realise(ctx)

    def spec(self) -> dict[str, Any]:
        """The set's name and scratch flag (what a saved policy records to rebuild it)."""
        return {"name": self.name, "scratch": self.scratch}


ActionSetBuilder = Callable[["Domain | None"], Sequence[SummaryAction]]
ACTION_SETS: dict[str, ActionSetBuilder] = {}
_BUILT: dict[tuple[str, Any, bool], ActionSet] = {}


def register_action_set(name: str) -> Callable[[ActionSetBuilder], ActionSetBuilder]:
    """Register a builder ``domain -> actions`` under ``name``."""
    def deco(fn: ActionSetBuilder) -> ActionSetBuilder:
        ACTION_SETS[name] = fn
        return fn
    return deco


def _load_builtin() -> None:
    import dm_core.summary.his_actions  # noqa: F401  (registers "his")
    import dm_core.summary.pydial_actions  # noqa: F401  (registers "pydial")


def action_set_names() -> tuple[str, ...]:
    _load_builtin()
    return tuple(ACTION_SETS)


def check_action_set(name: str) -> str:
    """``name`` if an action set is registered under it, else a ValueError naming the known ones."""
    _load_builtin()
    if name not in ACTION_SETS:
        raise ValueError(f"unknown action set {name!r}; known: {', '.join(sorted(ACTION_SETS))}")
    return name


def get_action_set(name: str = DEFAULT_ACTION_SET, domain: "Domain | None" = None, scratch: bool = False) -> ActionSet:
    """The action set ``name`` for ``domain`` (built once per domain), with or without ``scratch``."""
    check_action_set(name)
    key = (name, getattr(domain, "key", None), bool(scratch))
    got = _BUILT.get(key)
    if got is None:
        got = _BUILT[key] = ActionSet(name, tuple(ACTION_SETS[name](domain)), bool(scratch))
    return got


def action_set_from_spec(spec: dict[str, Any] | str | None, domain: "Domain | None") -> ActionSet:
    """The set a ``spec()`` (or a bare name, or None for the default) names."""
    if spec is None:
        return get_action_set(DEFAULT_ACTION_SET, domain)
    if isinstance(spec, str):
        return get_action_set(spec, domain)
    return get_action_set(spec.get("name", DEFAULT_ACTION_SET), domain, bool(spec.get("scratch", False)))
