"""The ``pydial`` action set: PyDial's slot-wise summary actions and masks, written here from PyDial's definitions
(``policy/SummaryAction.py`` and ``policy/SummaryUtils.py`` of PyDial, Ultes et al. 2017; its belief-tracker
``method`` labels from ``belieftracking/baseline.py``), over the typed belief interface.

The actions, in PyDial's order (one request, confirm and select per system-requestable slot of the domain):

| action | allowed when (PyDial's mask) | system act |
|---|---|---|
| greet | turn 0 (PyDial's agent opens with ``hello()`` outside the policy) | ``hello()`` |
| request_s | always | ``request(s)`` |
| confirm_s | s's top value has mass > 0 | ``confirm(s=top)`` |
| select_s | s's two top values both have mass > 0 | ``select(s=top,s=second)`` |
| inform | the method is by constraints, and not (fewer than 4 slots accepted while the matching venues can still be told apart) | ``inform(name=X, <accepted slots with X's values>)``: X the last venue offered if it matches, else the first match; ``inform(name=none, <constraints>)`` when nothing matches |
| inform_byname | the method is by name and a venue has been offered | ``inform(name=X, <requested slots with X's values>)`` (``slot=none`` where X lacks one; X's type when nothing is requested) |
| inform_alternatives | the method is by alternatives and a venue has been offered | the first matching venue not offered yet, as ``inform``; ``inform(name=none, name!=…, <constraints>)`` when all were |
| reqmore | a venue has been offered | ``reqmore()`` |
| bye | the method is finished (the user said bye) | ``bye()`` |

The notions, as PyDial computes them, from the belief:
- a slot's belief: the mass of each value (``dontcare`` included) over the hypotheses in which the user spoke
  about the slot; the rest is PyDial's ``**NONE**``. Its top values exclude ``**NONE**``;
- accepted: the slots whose top value beats ``**NONE**`` and has mass > 1/(number of values − 0.1); the
  constraints are the accepted values; "can be told apart": at least two venues match the non-dontcare
  constraints and some informable slot (not ``name``, not accepted as dontcare) takes two values among them;
- the method, from the last user act of the top hypothesis: reqalts → by alternatives, bye → finished, an
  inform naming a venue → by name, another inform → by constraints, a request or confirm alone after an offer
  → by name, otherwise none (which PyDial's global summary counts as by constraints); requests are those
  with probability > 0.5.
Where this differs from PyDial, and why: PyDial's ``repeat`` and ``restart`` are left out (PyDial masks both
always); its baseline tracker carries the method over turns that have none, and it remembers that
alternatives were asked for until ``inform_alternatives`` is said: here both are read from the current
turn, because the set keeps no state between turns; where PyDial picks five of more than five slots to
state at random, the first five in the ontology's order are stated; the venues ``inform_alternatives`` avoids
are all those offered (PyDial's: those since the last no-match, which the belief interface does not keep). There is no fallback: ``realise`` of
an action its mask forbids raises ``ValueError`` (under ``scratch`` the dialogue says ``repeat()`` instead).
"""

from __future__ import annotations

import functools

from typing import Any, Iterable

from dm_core import acts
from dm_core.acts import Act, Item
from dm_core.domain import DONTCARE, Domain
from dm_core.summary.action_set import ActionContext, SummaryAction, register_action_set
from dm_core.summary.goal import slot_beliefs, top_values

SOURCE = "PyDial policy/SummaryAction.py, policy/SummaryUtils.py"
INFORM_COUNT_ACCEPTED = 4  # PyDial's default ``informcountaccepted``
MAX_INFORM_SLOTS = 5  # PyDial's default ``maxinformslots``
REQUESTING_THRESHOLD = 0.5  # PyDial's SummaryUtils.REQUESTING_THRESHOLD


def _safe(value: Any) -> str:
    text = " ".join(acts.make_value_safe(str(value)).split())
    return text or "none"


class PyDialView:
    """The PyDial notions of one turn's belief (module docstring), computed once and kept in the context."""

    def __init__(self, ctx: ActionContext) -> None:
        self.ctx = ctx
        domain = ctx.domain
        self.slots = tuple(domain.system_requestable)
        belief = ctx.belief
        marg = slot_beliefs(belief, self.slots)
        self.marginals = marg
        self.top = {s: top_values(m) for s, m in marg.items()}
        accepted: dict[str, tuple[str, float]] = {}
        for s in self.slots:
            if not self.top[s]:
                continue
            value, mass = self.top[s][0]
            none = max(0.0, 1.0 - sum(marg[s].values()))
            n = len(domain.values(s))
            if mass > none and n > 1 and mass > 1.0 / (n - 0.1):
                accepted[s] = (value, mass)
        self.accepted = accepted
        self.constraints = {s: v for s, (v, _) in accepted.items()}
        self.last_venue = _last_real_venue(belief.offered_history, domain)
        self.method = _method(ctx.h1.last_user_act if ctx.h1 is not None and belief.turn > 0 else "",
                              self.last_venue is not None)

    def matches(self) -> list[dict[str, str]]:
        return self.ctx.domain.db.query({s: v for s, v in self.constraints.items() if v != DONTCARE})

    def discriminable(self) -> bool:
        entries = self.matches()
        if len(entries) < 2:
            return False
        dontcare = {s for s, v in self.constraints.items() if v == DONTCARE}
        return any(len({e.get(s) for e in entries}) > 1 for s in self.ctx.domain.informable
                   if s != "name" and s not in dontcare)

    def requested(self) -> list[str]:
        req = self.ctx.belief.requested or {}
        return [s for s in sorted(req) if req[s] > REQUESTING_THRESHOLD]


def _last_real_venue(history: Iterable[str], domain: Domain) -> str | None:
    for name in reversed(list(history or ())):
        if name and name != "none" and domain.db.by_name(name) is not None:
            return name
    return None


@functools.lru_cache(maxsize=4096)
def _method(user_act: str, offered: bool) -> str:
    """PyDial's method label of a user turn (belieftracking/baseline.py ``labels``)."""
    try:
        parsed = acts.parse(user_act) if user_act else []
    except acts.ActParseError:
        parsed = []
    types = {a.type for a in parsed}
    if "reqalts" in types:
        return "byalternatives"
    if "bye" in types:
        return "finished"
    if "inform" in types:
        named = any(a.type == "inform" and a.value_of("name") for a in parsed)
        return "byname" if named else "byconstraints"
    if "deny" not in types and types & {"request", "confirm"} and offered:
        return "byname"
    return "none"


def _view(ctx: ActionContext) -> PyDialView:
    view = ctx.extra.get("pydial")
    if view is None:
        view = ctx.extra["pydial"] = PyDialView(ctx)
    return view


def _stated(slots: Iterable[str], domain: Domain) -> list[str]:
    order = {s: i for i, s in enumerate(domain.informable)}
    return sorted(slots, key=lambda s: (order.get(s, len(order)), s))[:MAX_INFORM_SLOTS]


def _entity_act(view: PyDialView, venue: dict[str, str]) -> str:
    items = [Item("name", _safe(venue["name"]))]
    for s in _stated(view.accepted, view.ctx.domain):
        if s != "name" and s in venue:
            items.append(Item(s, _safe(venue[s])))
    return str(Act("inform", tuple(items)))


def _none_act(view: PyDialView, others: Iterable[str] = ()) -> str:
    items = [Item("name", "none")] + [Item("name", _safe(n), negated=True) for n in others]
    items += [Item(s, _safe(view.constraints[s])) for s in _stated(view.constraints, view.ctx.domain)
              if view.constraints[s] != DONTCARE]
    return str(Act("inform", tuple(items)))


class _PyDial(SummaryAction):
    source = SOURCE

    def realise(self, ctx: ActionContext) -> str:
        if not self.allowed(ctx):
            raise ValueError(f"pydial action {self.name!r} is masked in this belief; it has no fallback")
        return self._realise(ctx, _view(ctx))

    def _realise(self, ctx: ActionContext, view: PyDialView) -> str:
        raise NotImplementedError


class Greet(_PyDial):
    name = kind = "greet"
    source = "PyDial's agent: every dialogue opens with hello(), outside the policy"

    def allowed(self, ctx: ActionContext) -> bool:
        return ctx.state.turn == 0

    def _realise(self, ctx: ActionContext, view: PyDialView) -> str:
        return "hello()"


class _SlotAction(_PyDial):
    def __init__(self, slot: str) -> None:
        self.slot = slot
        self.name = f"{self.kind}_{slot}"


class RequestSlot(_SlotAction):
    kind = "request"

    def allowed(self, ctx: ActionContext) -> bool:
        return True

    def _realise(self, ctx: ActionContext, view: PyDialView) -> str:
        return str(Act("request", (Item(self.slot),)))


class ConfirmSlot(_SlotAction):
    kind = "confirm"

    def allowed(self, ctx: ActionContext) -> bool:
        top = _view(ctx).top[self.slot]
        return bool(top) and top[0][1] > 0

    def _realise(self, ctx: ActionContext, view: PyDialView) -> str:
        return str(Act("confirm", (Item(self.slot, _safe(view.top[self.slot][0][0])),)))


class SelectSlot(_SlotAction):
    kind = "select"

    def allowed(self, ctx: ActionContext) -> bool:
        top = _view(ctx).top[self.slot]
        return len(top) > 1 and top[0][1] > 0 and top[1][1] > 0

    def _realise(self, ctx: ActionContext, view: PyDialView) -> str:
        (v1, _), (v2, _) = view.top[self.slot][:2]
        return str(Act("select", (Item(self.slot, _safe(v1)), Item(self.slot, _safe(v2)))))


class InformByConstraints(_PyDial):
    name, kind = "inform", "offer"

    def allowed(self, ctx: ActionContext) -> bool:
        view = _view(ctx)
        if view.method not in ("byconstraints", "none"):
            return False
        return not (len(view.accepted) < INFORM_COUNT_ACCEPTED and view.discriminable())

    def _realise(self, ctx: ActionContext, view: PyDialView) -> str:
        entries = view.matches()
        if not entries:
            return _none_act(view)
        pick = next((e for e in entries if _safe(e["name"]) == view.last_venue), entries[0])
        return _entity_act(view, pick)


class InformByName(_PyDial):
    name, kind = "inform_byname", "inform"

    def allowed(self, ctx: ActionContext) -> bool:
        view = _view(ctx)
        return view.method == "byname" and view.last_venue is not None

    def _realise(self, ctx: ActionContext, view: PyDialView) -> str:
        venue = ctx.domain.db.by_name(view.last_venue)
        items = [Item("name", _safe(venue["name"]))]
        requested = [s for s in view.requested() if s not in ("name", "location")][:MAX_INFORM_SLOTS]
        if requested:
            items += [Item(s, _safe(venue[s]) if s in venue else "none") for s in requested]
        elif ctx.domain.entity_slot and ctx.domain.entity_slot in venue:
            items.append(Item(ctx.domain.entity_slot, _safe(venue[ctx.domain.entity_slot])))
        else:
            slot = next(s for s in ctx.domain.requestable if s != "name" and s in venue)
            items.append(Item(slot, _safe(venue[slot])))
        return str(Act("inform", tuple(items)))


class InformAlternatives(_PyDial):
    name, kind = "inform_alternatives", "offeralt"

    def allowed(self, ctx: ActionContext) -> bool:
        view = _view(ctx)
        return view.method == "byalternatives" and view.last_venue is not None

    def _realise(self, ctx: ActionContext, view: PyDialView) -> str:
        entries = view.matches()
        if not entries:
            return _none_act(view)
        offered = set(ctx.belief.offered_history or ())
        fresh = [e for e in entries if _safe(e["name"]) not in offered]
        if fresh:
            return _entity_act(view, fresh[0])
        return _none_act(view, [e["name"] for e in entries])


class ReqMore(_PyDial):
    name = kind = "reqmore"

    def allowed(self, ctx: ActionContext) -> bool:
        return _view(ctx).last_venue is not None

    def _realise(self, ctx: ActionContext, view: PyDialView) -> str:
        return "reqmore()"


class Bye(_PyDial):
    name = kind = "bye"

    def allowed(self, ctx: ActionContext) -> bool:
        return _view(ctx).method == "finished"

    def _realise(self, ctx: ActionContext, view: PyDialView) -> str:
        return "bye()"


@register_action_set("pydial")
def pydial_actions(domain: Domain | None) -> tuple[SummaryAction, ...]:
    """Greet, then request/confirm/select per system-requestable slot, then the global actions (PyDial's order)."""
    if domain is None:
        raise ValueError("the pydial action set has one action per slot: it needs a domain")
    slot_actions = [cls(s) for s in domain.system_requestable for cls in (RequestSlot, ConfirmSlot, SelectSlot)]
    return (Greet(), *slot_actions, InformByConstraints(), InformByName(), InformAlternatives(), Bye(), ReqMore())
