"""User acts -> English, for the simulated user when it speaks through text (load tests, demos)."""

from __future__ import annotations

from typing import Sequence

from dm_core import acts
from dm_core.acts import Act
from dm_core.domain import DONTCARE
from dm_core.nlg.phrases import FLAG_VALUES, finish, join_words
from dm_core.nlg.system import Pairs, Renderer
from dm_core.nlg.templates import usable

_SIMPLE = ("hello", "bye", "thankyou", "repeat", "reqmore", "ack", "null")


class UserNLG(Renderer):
    """Renders canonical user act strings as what a user might type; varied with the injected rng."""

    side = "user"

    def render(self, user_act: str) -> str:
        """Words for a user turn (one or more acts joined by ``|``); consecutive requests become one question."""
        groups: list[list[Act]] = []
        for a in acts.parse(user_act):
            if a.type == "request" and groups and groups[-1][0].type == "request":
                groups[-1].append(a)
            else:
                groups.append([a])
        return finish(" ".join(self._group(g) for g in groups))

    def _group(self, group: list[Act]) -> str:
        act = group[0]
        if act.type == "request":
            return self._request([s for a in group for s in a.bare_slots() + tuple(x for x, _ in a.pairs())])
        if act.type in _SIMPLE:
            text = self.say(act.type)
            return f"{text} {self.inform(act.pairs())}" if act.pairs() else text
        handler = getattr(self, f"_{act.type}", None)
        return handler(act) if handler else self.say("null")

    # ---- informs
    def inform(self, pairs: Pairs) -> str:
        """'I'd like a cheap restaurant.', 'Somewhere in the north, please.', 'I don't mind the area.'"""
        pairs = list(pairs)
        name = next((v for s, v in pairs if s == "name"), None)
        real = [(s, v) for s, v in pairs if v != DONTCARE and s != "name"]
        free = [s for s, v in pairs if v == DONTCARE]
        out = []
        if name is not None:
            out.append(self.say("inform_name", name=self.phrases.name(name)))
        if real:
            if len(real) == 1 and real[0][0] != self.domain.entity_slot:
                out.append(self.say("inform_say", say=self.phrases.say(*real[0])))
            else:
                out.append(self.say("inform_np", np=self.phrases.noun_phrase(real)))
        for slot in free:
            options = self.slot_templates(slot, "dontcare") or self.t["dontcare"]
            out.append(self.pick(options, labels_and=self.phrases.labels([slot], "and"),
                                 labels_or=self.phrases.labels([slot], "or", the=False)))
        return " ".join(out)

    def _says(self, pairs: Pairs, conj: str = "and") -> str:
        return join_words([self.phrases.say(s, v) for s, v in pairs], conj)

    def _inform(self, act: Act) -> str:
        return self.inform(act.pairs()) if act.pairs() else self.say("null")

    def _affirm(self, act: Act) -> str:
        return self._with("affirm", act)

    def _negate(self, act: Act) -> str:
        return self._with("negate", act)

    def _with(self, key: str, act: Act) -> str:
        """'Yes.' / 'No.', or with a correction: 'No, I'd like Indian food.'"""
        pairs = act.pairs()
        if not pairs:
            return self.say(key)
        real = [(s, v) for s, v in pairs if v != DONTCARE and s != "name"]
        says = self._says(real) if real and len(real) == len(pairs) else None
        return self.say(f"{key}_with", inform=self.inform(pairs), says=says)

    def _deny(self, act: Act) -> str:
        pairs = [(s, v) for s, v in act.pairs() if v != DONTCARE]
        if not pairs:
            return self.say("negate")
        return self.say("deny", says=self._says(pairs, "or"))

    def _reqalts(self, act: Act) -> str:
        pairs = [(s, v) for s, v in act.pairs() if v != DONTCARE]
        if not pairs:
            return self.say("reqalts")
        return self.say("reqalts_with", says=self._says(pairs))

    # ---- questions
    def _request(self, slots: Sequence[str]) -> str:
        slots = list(dict.fromkeys(slots))
        if not slots:
            return self.say("null")
        if len(slots) == 1:
            options = self.slot_templates(slots[0], "request") or self.t["request"]
            return self.pick(options, label=self.phrases.label(slots[0]))
        return self.say("request_multi", labels=self.phrases.labels(slots, "and"))

    def _confirm(self, act: Act) -> str:
        """'Is it in the north?', 'Does it serve Chinese food?'"""
        pairs = act.pairs()
        if not pairs:
            return self._request(act.bare_slots()) if act.bare_slots() else self.say("null")
        free = [s for s, v in pairs if v == DONTCARE]
        if free:
            return self.say("confirm_dontcare", label=self.phrases.labels(free, "and", the=False))
        if len(pairs) == 1:
            slot, value = pairs[0]
            own = self._value_templates(slot, value, "confirm") or self.slot_templates(slot, "confirm")
            f = self.phrases.forms(slot, value)
            fields = dict(say=f.get("say"), pre=f.get("pre"), post=f.get("post"),
                          value=self.phrases.display(slot, value), label=self.phrases.label(slot))
            if own and usable(own, **fields):
                return self.pick(own, **fields)
        return self.say("confirm", pred=self.phrases.predicate(pairs))

    def _value_templates(self, slot: str, value: str, key: str) -> Sequence[str] | None:
        ph = self.phrases
        spec = ph._side(ph.slot_spec(slot))
        v = FLAG_VALUES.get(value, value) if ph.is_flag(slot) else value
        return ph._side(spec.get("values", {}).get(v, {})).get(key) or None
