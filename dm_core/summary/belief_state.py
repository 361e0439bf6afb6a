"""The typed belief interface: what the summary state, the masks and the mappings read of a belief tracker.

``HISBelief`` satisfies it as it is; another tracker stands in by offering the same members (a test drives the
summary and both action sets with a small non-HIS belief). Only this interface is read, never a tracker's
internals.

- ``turn``: user turns so far; ``last_system_act``: the canonical act the system said last ("" before any);
- ``hypotheses(k)``: the joint goal hypotheses, best first, probabilities summing to 1 over all of them
  (the first k if k is given), each a ``GoalHypothesis``;
- ``partitions()``: the goal distribution as ``(goal, excluded, prob)`` triples, most probable first (the
  masses summed over last user acts and grounding: a slot's marginal is a sum over them);
- ``requested``: slot → probability that the user asked for it and has not been told it yet;
- ``offered``: the name of the venue in focus (the last one offered), ``"none"`` after a no-match offer,
  None before any; ``offered_history``: every venue offered, in order; ``informed``: the slots the system has
  told about the venue in focus.

Optional (not part of the protocol): ``slot_masses()``, slot → {value: mass} over the hypotheses in which the
user spoke about the slot, exactly as ``goal.slot_beliefs`` sums them from ``hypotheses()``; a tracker that can
compute it once per belief state (``HISBelief`` does) saves the summary and the ``pydial`` masks the sums.
"""

from __future__ import annotations

from typing import Collection, Iterable, Mapping, Protocol, Sequence, runtime_checkable


@runtime_checkable
class GoalHypothesis(Protocol):
    """One joint hypothesis: its mass, the goal it holds (slot → value, ``dontcare`` a value), the values it
    rules out, the last user act in it, and each slot's grounding (``informed``, ``grounded``, ``denied``, or
    another state for values only the system mentioned)."""

    @property
    def prob(self) -> float: ...

    @property
    def goal(self) -> Mapping[str, str]: ...

    @property
    def excluded(self) -> Mapping[str, Collection[str]]: ...

    @property
    def last_user_act(self) -> str: ...

    @property
    def grounding(self) -> Mapping[str, str]: ...


@runtime_checkable
class BeliefState(Protocol):
    """The belief as the summary space sees it (module docstring)."""

    @property
    def turn(self) -> int: ...

    @property
    def last_system_act(self) -> str: ...

    @property
    def requested(self) -> Mapping[str, float]: ...

    @property
    def offered(self) -> str | None: ...

    @property
    def offered_history(self) -> Sequence[str]: ...

    @property
    def informed(self) -> Collection[str]: ...

    def hypotheses(self, k: int | None = None) -> Sequence[GoalHypothesis]: ...

    def partitions(self) -> Iterable[tuple[Mapping[str, str], Mapping[str, Collection[str]], float]]: ...
