"""The ``his`` action set: the ten HIS-style summary actions of paper §2.3 and their masks (the default set).

Mask rules (True = allowed):
- greet: only at turn 0, before the user has spoken;
- request: an applicable slot (entity slot, then the kind's slots) is unfilled in h1;
- confreq: h1 holds an ungrounded value to confirm *and* an applicable slot is unfilled;
- confirm: h1 holds an ungrounded value (anything not ``dontcare`` whose grounding is not "grounded");
- select: h1 and h2 (with mass > 0) hold different values for exactly one slot;
- offer: h1 has at least one constraint (p-status is not initial);
- offeralt: something has been offered already (a venue or a no-match);
- offer and offeralt, further: not while a venue that still suits the user is in focus (h-status offered,
  accepted or completed: the user neither asked for another one nor objected, and the venue meets h1's goal).
  Both would name another venue, and a user who takes the new venue as the one to ask about starts over
  (issue 11: a policy trained with a user who never thanks mid-dialogue answered "thank you" with another
  venue, and the act-checker user asked its questions again about each one until the turn limit). This is
  ``useful``, which ``scratch`` leaves out with the other mask rules (the act itself is unchanged);
- inform: a real venue is in focus and the user's requests are pending, or the user asks to hear it again
  (repeat: then it says again what the system last told about the venue);
- reqmore: a real venue is in focus; further (``useful``), only while it still suits the user (h-status offered,
  accepted or completed). "Anything else?" is no answer to a user who asked for another venue, objected to the one
  offered, or changed a constraint so that it no longer fits (issue 11: KTD-Q trained with a user who keeps its
  goal answered act-checker's "something else, in the centre" with reqmore in 19 of 37 failed TownInfo/dstc2
  test dialogues of one seed; the user then asked its questions about the venue it had turned down);
- bye: when the user says bye; otherwise only with no request pending, and once the user has taken up an
  offer (h-status accepted or completed) and its last act was not a thank-you or an ok alone
  (``NOT_A_GOODBYE``), or nothing matches (notfound), or from turn ``BYE_ANYWAY_TURN`` on.
  Closing an information dialogue before that makes no sense, and without the rule an untrained learner can
  settle on hanging up (an early −1 beats a long failure): with bye allowed right after any offer, 2 of 20
  TownInfo baseline seeds were still stuck on offer-then-bye at 200 dialogues; with this rule none were
  (20 seeds, 15% error). A "thank you" or "ok" is not a goodbye: users say it mid-dialogue (PyDial's
  simulated user after some answers) and then ask for more; after one, the system asks (reqmore) and bye
  opens on the answer ("no", bye). Issue 11: KTD-Q trained with a user who thanks only when done closed on
  the act-checker user's mid-dialogue thank-you, with requests still to come, in 67 of 80 failed test dialogues.
  This is ``bye_rule="strict"``; ``"offered"`` allows bye once anything has been offered, and ``"always"``
  at every turn (looser action sets, under which a learner must find out for itself when to close).
If no action is allowed, bye is. The realisations are those of ``dm_core.summary.mapping``; a masked action
realised anyway falls back to the nearest act that applies (e.g. confirm with nothing to confirm → request).
"""

from __future__ import annotations

from typing import Any

from dm_core import acts
from dm_core.summary.action_set import ActionContext, SummaryAction, check_bye_rule, register_action_set
from dm_core.summary.mapping import _confirm, _confreq, _inform, _offer, _request, _select
from dm_core.summary.state import FOCUS_STATUSES, uact_type

BYE_ANYWAY_TURN = 12
# A thank-you or an ok (summarised as affirm) alone: users say it mid-dialogue and go on asking.
NOT_A_GOODBYE = ("thankyou", "affirm")
_PAPER = "paper §2.3 (HIS summary actions, the thesis's TownInfo example and HDC table)"


def bye_allowed(ctx: ActionContext) -> bool:
    """The bye rule of ``ctx.bye_rule`` (module docstring)."""
    rule, state = ctx.bye_rule, ctx.state
    if rule == "always":
        return True
    taken = state.h_status in ("accepted", "completed") and state.last_uact not in NOT_A_GOODBYE
    strict = state.last_uact == "bye" or (not state.requests_pending and (
        taken or state.h_status == "notfound" or state.turn >= BYE_ANYWAY_TURN))
    if rule == "offered":
        return strict or ctx.anything_offered
    check_bye_rule(rule)
    return strict


class _His(SummaryAction):
    source = _PAPER

    def __init__(self) -> None:
        self.name = self.kind


class Greet(_His):
    kind = "greet"

    def allowed(self, ctx: ActionContext) -> bool:
        return ctx.state.turn == 0

    def realise(self, ctx: ActionContext) -> str:
        return "hello()"


class Request(_His):
    kind = "request"

    def allowed(self, ctx: ActionContext) -> bool:
        return bool(ctx.unfilled)

    def realise(self, ctx: ActionContext) -> str:
        return _request(ctx.h1, ctx.domain, ctx.belief)


class ConfReq(_His):
    kind = "confreq"

    def allowed(self, ctx: ActionContext) -> bool:
        return bool(ctx.unfilled) and bool(ctx.unconfirmed)

    def realise(self, ctx: ActionContext) -> str:
        return _confreq(ctx.h1, ctx.belief, ctx.domain)


class Confirm(_His):
    kind = "confirm"

    def allowed(self, ctx: ActionContext) -> bool:
        return bool(ctx.unconfirmed)

    def realise(self, ctx: ActionContext) -> str:
        return _confirm(ctx.h1, ctx.belief, ctx.domain)


class Select(_His):
    kind = "select"

    def allowed(self, ctx: ActionContext) -> bool:
        return ctx.select_slot is not None

    def realise(self, ctx: ActionContext) -> str:
        return _select(ctx.h1, ctx.h2, ctx.belief, ctx.domain)


def focus_suits(ctx: ActionContext) -> bool:
    """A venue is in focus that the user has neither rejected nor asked an alternative to, and it meets h1's goal
    (h-status offered, accepted or completed)."""
    return ctx.state.h_status in FOCUS_STATUSES


class Offer(_His):
    """Right after the user asked for something else (reqalts) it maps as offeralt."""

    kind = "offer"

    def allowed(self, ctx: ActionContext) -> bool:
        return ctx.has_constraint

    def useful(self, ctx: ActionContext) -> bool:
        return not focus_suits(ctx)

    def realise(self, ctx: ActionContext) -> str:
        h1 = ctx.h1
        asked_alternative = h1 is not None and uact_type(h1.last_user_act) == "reqalts"
        return _offer(h1, ctx.belief, ctx.domain, alternative=asked_alternative)


class OfferAlt(_His):
    kind = "offeralt"

    def allowed(self, ctx: ActionContext) -> bool:
        return ctx.anything_offered

    def useful(self, ctx: ActionContext) -> bool:
        return not focus_suits(ctx)

    def realise(self, ctx: ActionContext) -> str:
        return _offer(ctx.h1, ctx.belief, ctx.domain, alternative=True)


class Inform(_His):
    kind = "inform"

    def allowed(self, ctx: ActionContext) -> bool:
        """A venue in focus, and requests about it pending, the user asking to hear it again (repeat), or the user
        stating constraints while it still meets the goal (it is told again against them)."""
        return ctx.focus is not None and (bool(ctx.pending) or ctx.state.last_uact == "repeat"
                                          or (ctx.state.last_uact == "inform" and focus_suits(ctx)))

    def realise(self, ctx: ActionContext) -> str:
        """The requested slots of the venue in focus (none asked: its values of the goal's slots); asked to
        repeat, what the system last told about it."""
        if ctx.state.last_uact == "repeat" and _told_about(ctx.belief.last_system_act, ctx.belief.offered):
            return ctx.belief.last_system_act
        return _inform(ctx.h1, ctx.belief, ctx.domain, answer=bool(ctx.pending) or ctx.state.last_uact != "inform")


def _told_about(system_act: str | None, venue: str | None) -> bool:
    """Whether a system act is an inform about this venue (an offer of it or an answer about it)."""
    try:
        parsed = acts.parse(system_act) if system_act else ()
    except acts.ActParseError:
        return False
    return venue is not None and any(a.type == "inform" and a.value_of("name") == venue for a in parsed)


class ReqMore(_His):
    kind = "reqmore"

    def allowed(self, ctx: ActionContext) -> bool:
        return ctx.focus is not None

    def useful(self, ctx: ActionContext) -> bool:
        return focus_suits(ctx)

    def realise(self, ctx: ActionContext) -> str:
        return "reqmore()"


class Bye(_His):
    kind = "bye"

    def allowed(self, ctx: ActionContext) -> bool:
        return bye_allowed(ctx)

    def realise(self, ctx: ActionContext) -> str:
        return "bye()"


HIS_ACTIONS: tuple[SummaryAction, ...] = tuple(cls() for cls in (
    Greet, Request, ConfReq, Confirm, Select, Offer, OfferAlt, Inform, ReqMore, Bye))


@register_action_set("his")
def his_actions(domain: Any = None) -> tuple[SummaryAction, ...]:
    """The same ten actions for every domain."""
    return HIS_ACTIONS
