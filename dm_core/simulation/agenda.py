"""The agenda-based simulated user (Schatzmann et al. 2007): a goal plus a stack of pending user acts.

Each system act pushes the user's responses onto the agenda; the user then pops 1–3 acts (profile
``acts_per_turn``, or the behaviour's) and says them as one turn (informs merged into one act). The user
gives up (bye, a failure) once the system has wasted more turns than the profile's ``patience``: a
repeated act or a request to repeat while the user was understood, null, a second hello, asking again
for a grounded slot, or offering a venue already rejected (with ``patience_on="repeats"`` only the
repeated act counts). How it talks otherwise is its behaviour (``behaviour.py``, named users).

Appraisals: ``respond(act)`` also computes the cues of that act against the user's state just before it;
call ``appraise(act)`` afterwards (same act) for the noisy polarized rating the user gives on this turn
(with ``delay``, that may be its late rating of the previous act; ``appraisal.py`` lists the noise forms).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from dm_core.acts import Act, ActParseError, Item, format as format_acts, parse
from dm_core.domain import DONTCARE, Domain, VenueDB
from dm_core.simulation.appraisal import (
    AppraisalConfig, CueContext, Taste, add_noise, cue_redundant_request, detect, keep_polarity, load_cues, polarize,
    psi,
)
from dm_core.simulation.behaviour import UserBehaviour, get_user
from dm_core.simulation.goal import NONE_VENUE, Goal, GoalConfig, attr, norm, sample_goal, task_success, venue_named
from dm_core.simulation.profiles import UserProfile, get_profile

_TELLING = ("inform", "negate", "deny", "reqalts")


@dataclass
class UserConfig:
    """Goal sampling, appraisal noise, and an optional hard cap on system turns (``max_turns``)."""

    goal: GoalConfig = field(default_factory=GoalConfig)
    appraisal: AppraisalConfig = field(default_factory=AppraisalConfig)
    max_turns: int | None = None


def _merge(acts: Sequence[Act]) -> list[Act]:
    """One inform act for the turn (first value per slot wins), no slot both negated and informed, no duplicates."""
    out: list[Act] = []
    at = None
    for a in acts:
        if a.type == "inform" and at is not None:
            have = set(out[at].slots())
            out[at] = Act("inform", out[at].items + tuple(i for i in a.items if i.slot not in have))
        elif a.type == "inform":
            at = len(out)
            out.append(a)
        elif a not in out:
            out.append(a)
    if at is not None:
        said = {s for a in out if a.type in ("negate", "reqalts") for s in a.slots()}
        items = tuple(i for i in out[at].items if i.slot not in said)
        out[at] = Act("inform", items)
        if not items:
            del out[at]
    return out


def _spell_reqalts(acts: Sequence[Act]) -> list[Act]:
    """Say a restated constraint with ``reqalts`` the way the parser and NLG write it: ``inform(...)|reqalts()``."""
    out: list[Act] = []
    for a in acts:
        if a.type == "reqalts" and a.items:
            out += [Act("inform", a.items), Act("reqalts")]
        else:
            out.append(a)
    return out


class AgendaUser:
    """A simulated user with state (agenda, goal); ``reset`` then ``respond`` to each system act."""

    def __init__(self, domain: Domain, profile: "str | UserProfile" = "average", rng: np.random.Generator | None = None,
                 config: UserConfig | None = None, behaviour: "str | UserBehaviour | None" = None) -> None:
        if rng is None:
            raise TypeError("AgendaUser needs an injected numpy Generator (rng)")
        self.domain = domain
        self.profile = get_profile(profile)
        self.behaviour = get_user(behaviour)
        self.config = config or UserConfig()
        self._rng_goal, self._rng_act, self._rng_app = rng.spawn(3)
        # spawning leaves _rng_app's own draws as they were; these two streams are drawn from only when
        # delay / disagree are on, so the default appraisals are those of before the noise forms existed
        self._rng_delay, self._rng_taste = self._rng_app.spawn(2)
        self.cues = load_cues(self.config.appraisal.cue_file)
        self.taste = Taste.draw(self._rng_taste) if self.config.appraisal.disagree > 0 else None
        self.goal: Goal | None = None
        self.finished = True

    def set_profile(self, profile: "str | UserProfile") -> None:
        """Switch the user's profile (patience, verbosity, appraisal weights), also in mid-run."""
        self.profile = get_profile(profile)

    def reset(self, goal: "Goal | Mapping[str, Any] | None" = None) -> Goal:
        """Start a new dialogue with ``goal`` (sampled when None)."""
        if goal is None:
            goal = sample_goal(self.domain, self._rng_goal, self.config.goal)
        elif isinstance(goal, Mapping):
            goal = Goal.from_dict(goal)
        self.goal = goal
        self.constraints = dict(goal.constraints)
        self.step = 0
        self.focus: str | None = None
        self.rejected: set[str] = set()
        self.answered: dict[str, str] = {}
        self.told: set[str] = set()
        self.grounded: set[str] = set()
        self.turn = 0
        self.useless = 0
        self.finished = False
        self.gave_up = False
        self.hung_up = False
        self.offered = False
        self.declined: set[str] = set()
        self.heard_correctly = True
        self.last_act: str | None = None
        self.last_system_act: str | None = None
        self.system_acts: list[str] = []
        self.last_cues: dict[str, float] = {}
        self.last_psi = 0.0
        self.last_late = False
        self.last_source = "task"
        self._held = 0
        self._left = False
        self._cue_act: str | None = None
        self.agenda = self._initial_agenda()
        return goal

    def _initial_agenda(self) -> list[Act]:
        agenda = [Act("bye")]
        agenda += [Act.make("request", r) for r in reversed(self.goal.requests)]
        ent = self.domain.entity_slot
        concrete = [(s, v) for s, v in self.constraints.items() if s != ent and v != DONTCARE]
        agenda += [Act("inform", (Item(*concrete[i]),)) for i in self._rng_act.permutation(len(concrete))]
        if ent and ent in self.constraints:
            agenda.append(Act("inform", (Item(ent, self.constraints[ent]),)))
        return agenda

    # -- state ---------------------------------------------------------------------------------------------------

    def true_value(self, slot: str) -> str:
        return self.constraints.get(slot, DONTCARE)

    def pending(self) -> list[str]:
        """Requested slots not yet given for the venue in focus."""
        return [r for r in self.goal.requests if r != "name" and r not in self.answered]

    def done(self) -> bool:
        """A venue meeting the current constraints is in focus and every request is answered."""
        venue = venue_named(self.domain, self.focus) if self.focus else None
        return venue is not None and self._accepts(venue) and not self.pending()

    def _accepts(self, venue: Mapping[str, str]) -> bool:
        """Whether the venue in focus still suits the user: by its database entry, or (a user who checks only
        what it is told) as long as nothing said about it contradicted the constraints."""
        return self.behaviour.offer_check == "stated" or VenueDB.matches(venue, self.constraints)

    def _violated(self, a: Act, venue: Mapping[str, str]) -> list[str]:
        """The constraints the offered venue breaks, as the user can tell: from the database, or from the act."""
        if self.behaviour.offer_check == "stated":
            return [s for s, v in a.pairs() if self.true_value(s) != DONTCARE and norm(v) != self.true_value(s)]
        return [s for s, v in self.constraints.items() if v != DONTCARE and venue.get(s) != v]

    def success(self) -> bool:
        """Objective task success of the dialogue so far (``task_success`` on the system acts seen)."""
        return task_success(self.goal, self.domain, self.system_acts)

    def note_recognition(self, correct: bool) -> None:
        """Tell the user whether its last act was understood (the top hypothesis was right); it holds for the
        next system act only (the user assumes it was understood otherwise)."""
        self.heard_correctly = bool(correct)

    def context(self) -> CueContext:
        return CueContext(
            domain=self.domain, constraints=dict(self.constraints), requests=tuple(self.goal.requests),
            answered=dict(self.answered), told=frozenset(self.told), grounded=frozenset(self.grounded),
            focus=self.focus, rejected=frozenset(self.rejected), done=self.done(),
            heard_correctly=self.heard_correctly, last_system_act=self.last_system_act, turn=self.turn,
            long_after=self.profile.long_dialogue_after)

    def state(self) -> dict[str, Any]:
        """A JSON-safe snapshot for logs and debugging."""
        return {"goal": self.goal.to_dict() if self.goal else None, "constraints": dict(self.constraints),
                "agenda": [str(a) for a in reversed(self.agenda)], "focus": self.focus,
                "answered": dict(self.answered), "rejected": sorted(self.rejected), "turn": self.turn,
                "useless": self.useless, "finished": self.finished, "gave_up": self.gave_up,
                "hung_up": self.hung_up, "profile": self.profile.name, "user": self.behaviour.name}

    # -- one turn ------------------------------------------------------------------------------------------------

    def respond(self, system_act: str) -> str:
        """The user's true act string (canonical, acts joined by ``|``) in answer to ``system_act``."""
        if self.goal is None:
            raise RuntimeError("call reset() before respond()")
        try:
            acts = parse(system_act)
        except ActParseError:
            acts = (Act("null"),)
        text = format_acts(acts)
        self._left = self.finished
        if self.finished:
            self.last_cues, self._cue_act = {}, text
            return "bye()"
        self.turn += 1
        ctx = self.context()
        self.last_cues = detect(acts, text, ctx, self.cues)
        self._cue_act = text
        if self.behaviour.patience_on == "repeats":
            self.useless += text == ctx.last_system_act
        elif self._useless(acts, text, ctx):
            self.useless += 1
        self.system_acts.append(text)
        self._observe_grounding(acts)
        cap = self.config.max_turns
        types = {a.type for a in acts}
        if self.useless > self.profile.patience or (cap is not None and self.turn > cap):
            self.gave_up = self.finished = True
            self.hung_up = self.behaviour.hangs_up
            out = "bye()"
        elif "bye" in types:
            self.finished = True
            out = "bye()"
        elif types == {"repeat"} and self.last_act is not None:
            out = self.last_act
        else:
            for a in acts:
                self._handle(a)
            out = self._pop()
        self.last_system_act = text
        self.last_act = out
        self.heard_correctly = True
        return out

    def appraise(self, system_act: str) -> int:
        """The rating (+1/−1/0, after the noise forms) the user gives on this turn; call it after
        ``respond(system_act)`` (the cues are those of the user's state before it took the act in).

        It judges ``system_act`` (its task cues, or with probability ``disagree`` the user's taste), flipped and
        thinned by ``add_noise``; with probability ``delay`` it is held back and given on the next turn instead
        (``last_late`` tells when the rating given is such a late one). One rating a turn: an on-time rating of
        this act wins over a late one of the previous act, which is then lost, and so is a rating still held back
        when the user leaves (says bye or hangs up); a user who has left rates 0. ``last_psi`` is ψ of
        ``system_act``'s task cues, ``last_source`` what its rating judged ("task" or "taste")."""
        try:
            acts = parse(system_act)
        except ActParseError:
            acts = (Act("null"),)
        text = format_acts(acts)
        if text != self._cue_act:
            self.last_cues, self._cue_act = detect(acts, text, self.context(), self.cues), text
        noise = self.config.appraisal
        values = self.last_cues
        self.last_psi = psi(values, self.cues, self.profile.cue_weights, noise.cues)
        sign, self.last_source = polarize(self.last_psi), "task"
        if self.taste is not None and self._rng_taste.random() < noise.disagree and not self._left:
            sign, self.last_source = keep_polarity(self.taste.rate(acts), noise.cues), "taste"
        rating = add_noise(sign, noise, self._rng_app)
        self.last_late = False
        if noise.delay > 0:
            late, self._held = self._held, 0
            if self._rng_delay.random() < noise.delay and rating:
                self._held = 0 if self.finished else rating  # no later turn: the late rating is lost
                rating = 0
            if not rating and late:
                rating, self.last_late = late, True
        return rating

    def _useless(self, acts: Sequence[Act], text: str, ctx: CueContext) -> bool:
        if text == ctx.last_system_act and ctx.heard_correctly:
            return True
        for a in acts:
            if a.type == "null" or (a.type == "repeat" and ctx.heard_correctly) or (a.type == "hello" and self.turn > 1):
                return True
            name = a.value_of("name") if a.type == "inform" else None
            if name is not None and norm(name) in self.rejected:
                return True
        return bool(cue_redundant_request(acts, text, ctx))

    def _observe_grounding(self, acts: Sequence[Act]) -> None:
        for a in acts:
            if a.type in ("confirm", "confreq", "inform"):
                for s, v in a.pairs():
                    if s in self.domain.informable:
                        (self.grounded.add if norm(v) == self.true_value(s) else self.grounded.discard)(s)

    # -- agenda updates ------------------------------------------------------------------------------------------

    def _push(self, act: Act) -> None:
        """Put an act on top; an act that states values replaces the pending informs of those slots."""
        if act.type in _TELLING and act.items:
            slots = set(act.slots())
            self._remove(lambda b: b.type == "inform" and bool(set(b.slots()) & slots))
        self.agenda.append(act)

    def _remove(self, pred: Callable[[Act], bool]) -> None:
        self.agenda = [b for b in self.agenda if b.type == "bye" or not pred(b)]

    def _wrong(self, pairs: Sequence[tuple[str, str]]) -> list[tuple[str, str]]:
        """The ``(slot, value said)`` pairs whose value is not the user's."""
        return [(s, v) for s, v in pairs if s in self.domain.informable and norm(v) != self.true_value(s)]

    def _ruled_out_wrongly(self, a: Act) -> list[str]:
        """The slots of a system act's ``slot!=value`` items that conflict with the goal: they rule out the user's
        own value, or a value of a slot the user does not mind about (PyDial's user, too, corrects any stated item
        of a no-match that conflicts with its goal, ``!=`` items included)."""
        return list(dict.fromkeys(s for s, v in a.negated_pairs()
                                  if s in self.domain.informable and self.true_value(s) in (DONTCARE, norm(v))))

    def _correction(self, wrong: Sequence[tuple[str, str]]) -> Act:
        """The act correcting wrongly heard values, in the behaviour's negation form."""
        form = self.behaviour.negation
        if form == "negate":
            return Act("negate", tuple(Item(s, self.true_value(s)) for s, _ in wrong))
        items = [i for s, v in wrong for i in (Item(s, norm(v), form == "inform_not"), Item(s, self.true_value(s)))]
        return Act("deny" if form == "deny" else "inform", tuple(items))

    def _chance(self, p: float) -> bool:
        """A behaviour's coin; never drawn when ``p`` is 0, so a knob that is off leaves the stream as it was."""
        return p > 0.0 and self._rng_act.random() < p

    def _handle(self, a: Act) -> None:
        if a.type == "request":
            self._answer(a.bare_slots())
        elif a.type == "confirm":
            wrong = self._wrong(a.pairs())
            self._push(self._correction(wrong) if wrong else Act("affirm"))
        elif a.type == "confreq":
            self._answer(a.bare_slots())
            wrong = self._wrong(a.pairs())
            if wrong:
                self._push(self._correction(wrong))
        elif a.type == "select":
            self._answer(tuple(dict.fromkeys(s for s, _ in a.pairs())))
        elif a.type == "inform":
            self._handle_inform(a)
        elif a.type == "reqmore" and self.done():
            self.agenda = [Act("bye")]

    def _answer(self, slots: Sequence[str]) -> None:
        asked = [s for s in slots if s in self.domain.informable]
        for s in reversed(asked):
            self._push(Act("inform", (Item(s, self.true_value(s)),)))
        if asked and self._chance(self.behaviour.p_overanswer):
            top = self.agenda.pop()
            extra = [i for b in self.agenda if b.type == "inform" for i in b.items if i.slot not in top.slots()]
            self._remove(lambda b: b.type == "inform")
            self.agenda.append(Act("inform", top.items + tuple(dict.fromkeys(extra))))

    def _handle_inform(self, a: Act) -> None:
        name = a.value_of("name")
        if name is None:
            venue = venue_named(self.domain, self.focus) if self.focus is not None else None
            violated = self._violated(a, venue) if venue is not None and self.behaviour.offer_check == "stated" else []
            if violated:
                self._reject(a, self.focus, venue, violated)
            elif venue is not None:
                self._take_attributes(a, venue)
            return
        name = norm(name)
        if name == NONE_VENUE:
            self._no_match(a)
            return
        venue = venue_named(self.domain, name)
        violated = self._violated(a, venue) if venue is not None else []
        if venue is None or violated:
            self._reject(a, name, venue, violated)
            return
        if name != self.focus:
            self.focus, self.answered = name, {}
        if self._first_offer(name):
            return
        self._remove(lambda b: b.type == "inform")
        self._take_attributes(a, venue)
        unstated = [s for s, v in self.constraints.items() if s != self.domain.entity_slot and v != DONTCARE
                    and s not in a.slots()]
        if unstated and self._chance(self.behaviour.p_confirm_venue):
            s = unstated[int(self._rng_act.integers(len(unstated)))]
            self.agenda.append(Act("confirm", (Item("name", name), Item(s, norm(self.constraints[s])))))

    def _first_offer(self, name: str) -> bool:
        """At the first acceptable offer the user may ask for another venue, or change a constraint and say so;
        True when it did (the offer is then not taken)."""
        if self.offered:
            return False
        self.offered = True
        b = self.behaviour
        if b.p_reqalts_after_offer + b.p_goal_change <= 0.0:
            return False
        u = self._rng_act.random()
        if u < b.p_reqalts_after_offer:
            self.declined.add(name)
            self.focus, self.answered = None, {}
            self._push(Act("reqalts"))
            return True
        return u < b.p_reqalts_after_offer + b.p_goal_change and self._change_goal()

    def _change_goal(self) -> bool:
        """Change one concrete constraint to another value some venue has; the goal (and success) follow."""
        if self.goal.alternatives:
            return False
        slots = [s for s, v in self.constraints.items() if s != self.domain.entity_slot and v != DONTCARE]
        for i in self._rng_act.permutation(len(slots)):
            slot = slots[i]
            values = [v for v in self.domain.values(slot)
                      if v != self.constraints[slot] and self.domain.db.count({**self.constraints, slot: v})]
            if not values:
                continue
            value = values[int(self._rng_act.integers(len(values)))]
            self.constraints[slot] = value
            self.goal = Goal(dict(self.constraints), list(self.goal.requests), [])
            self.told.discard(slot)
            self.grounded.discard(slot)
            self.focus, self.answered = None, {}
            self._push(Act("reqalts", (Item(slot, value),)))
            return True
        return False

    def _take_attributes(self, a: Act, venue: Mapping[str, str] | None) -> None:
        if venue is None:
            return
        for s, v in a.pairs():
            if s in self.goal.requests and s != "name":
                true = attr(venue, s)
                if true is None or norm(v) == true:
                    self.answered[s] = norm(v)
                else:
                    self.answered.pop(s, None)
        if not self._accepts(venue):
            return
        pending = self.pending()
        self._remove(lambda b: b.type == "request")
        if not pending:
            self.agenda = [Act("bye"), Act("thankyou")]
            return
        for s in reversed(pending):
            self._push(Act.make("request", s))
        if self._chance(self.behaviour.p_thank_mid):
            self._push(Act("thankyou" if self._rng_act.random() < 0.5 else "ack"))

    def _reject(self, a: Act, name: str, venue: Mapping[str, str] | None, violated: Sequence[str]) -> None:
        self.rejected.add(name)
        if self.focus == name:
            self.focus, self.answered = None, {}
        self._remove(lambda b: b.type == "thankyou")
        if venue is None:
            self._push(Act("reqalts"))
            return
        said = dict(a.pairs())
        claimed = [s for s in violated if s in said]
        if not claimed:
            self._push(Act("reqalts", tuple(Item(s, self.constraints[s]) for s in violated)))
        elif self.behaviour.negation == "negate":
            self._push(Act("negate", tuple(Item(s, self.constraints[s]) for s in violated)))
        else:
            rest = [s for s in violated if s not in said]
            if rest:
                self._push(Act("inform", tuple(Item(s, self.constraints[s]) for s in rest)))
            self._push(self._correction([(s, said[s]) for s in claimed]))

    def _no_match(self, a: Act) -> None:
        wrong = self._wrong([(s, v) for s, v in a.pairs() if s != "name"])
        ruled_out = self._ruled_out_wrongly(a)
        if wrong or ruled_out:
            if ruled_out:
                self._push(Act("inform", tuple(Item(s, self.true_value(s)) for s in ruled_out)))
            if wrong:
                self._push(self._correction(wrong))
        elif self.declined:  # asked for another venue, there is none: the first one, then
            self._push(Act("inform", (Item("name", self.declined.pop()),)))
        elif self.step < len(self.goal.alternatives):
            relax = self.goal.alternatives[self.step]
            self.step += 1
            self.constraints.update(relax)
            self.told.difference_update(relax)
            self.grounded.difference_update(relax)
            self.focus, self.answered = None, {}
            self._push(Act("inform", tuple(Item(s, v) for s, v in relax.items())))
        else:
            self.gave_up = True
            self.agenda = [Act("bye")]

    def _refill(self) -> None:
        """Nothing left but bye and the goal is not met: ask again for the requests, or restate the constraints."""
        venue = venue_named(self.domain, self.focus) if self.focus else None
        if venue is not None and self._accepts(venue) and self.pending():
            for s in reversed(self.pending()):
                self._push(Act.make("request", s))
            return
        items = [Item(s, v) for s, v in self.constraints.items() if v != DONTCARE] or \
            [Item(s, v) for s, v in self.constraints.items()]
        self._push(Act("inform", tuple(items)))

    def _pop(self) -> str:
        weights = self.behaviour.acts_per_turn or self.profile.acts_per_turn
        n = 1 + int(self._rng_act.choice(len(weights), p=weights))
        out: list[Act] = []
        refills = 0
        while len(out) < n and self.agenda:
            top = self.agenda[-1]
            if top.type == "bye" and not (self.done() or self.gave_up):
                if out or refills:
                    break
                self._refill()
                refills += 1
                continue
            self.agenda.pop()
            out.append(top)
            if top.type == "bye":
                break
            self._remove(lambda b: b.type == top.type and b.slots() == top.slots())
        acts = _merge(_spell_reqalts(out)) or [Act("null")]
        for a in acts:
            if a.type in _TELLING:
                self.told.update(s for s, _ in a.pairs())
            if a.type == "bye":
                self.finished = True
        return format_acts(acts)
