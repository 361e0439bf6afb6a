"""System acts -> English for trial participants: offers, requests, confirmations, answers, no-match."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from dm_core import acts
from dm_core.acts import Act
from dm_core.domain import DONTCARE, Domain, VenueDB
from dm_core.nlg.phrases import FLAG_VALUES, UNKNOWN_VALUES, Phrases, finish, join_words
from dm_core.nlg.templates import Chooser, fill, load_templates, shared_templates, usable

Pairs = Sequence[tuple[str, str]]


class Renderer:
    """Shared machinery of the system and user generators: templates, variant choice, phrases."""

    side = "system"

    def __init__(self, domain: Domain, rng: np.random.Generator | None = None,
                 templates: str | Path | Mapping[str, Any] | None = None) -> None:
        self.domain = domain
        self.spec = shared_templates(domain) if templates is None else load_templates(domain, templates)
        self.chooser = Chooser(rng)
        self.phrases = Phrases(domain, self.spec, self.chooser, side=self.side)
        self.t: Mapping[str, Any] = self.spec.get(self.side, {})

    @property
    def rng(self) -> np.random.Generator | None:
        return self.chooser.rng

    def pick(self, variants: str | Sequence[str], **fields: Any) -> str:
        """Fill one of the variants that can be filled with these fields."""
        candidates = usable(variants, **fields)
        if not candidates:
            raise KeyError(f"no template among {variants!r} fits the fields {sorted(fields)}")
        return fill(self.chooser.pick(candidates), **fields)

    def say(self, key: str, **fields: Any) -> str:
        return self.pick(self.t[key], **fields)

    def slot_templates(self, slot: str, key: str, entity: str | None = None) -> Any:
        """A slot's own variants for ``key`` (per entity type when given as a dict), or None."""
        spec = self.phrases._side(self.phrases.slot_spec(slot))
        found = spec.get(key)
        if isinstance(found, Mapping):
            found = found.get(entity or "*") or found.get("*")
        return found or None


class NLG(Renderer):
    """Renders canonical system act strings as natural, varied English (first variant when rng is None)."""

    _offered: tuple[str, ...] = ()
    _named: tuple[str, ...] = ()

    def render(self, act: str, offered: Sequence[str] = (), named: Sequence[str] = ()) -> str:
        """Words for a system turn (one or more acts joined by ``|``).

        ``offered``: the venues offered earlier in the dialogue; a no-match inform whose constraints one of
        them meets means "no other" (after a request for alternatives), and says so instead of "none".
        ``named``: the venues the user's turn just named; an inform about one of them, or about a venue offered
        earlier, answers rather than offers ("Prezzo? It is ...", not "How about Prezzo?").
        """
        self._offered = tuple(offered)
        self._named = tuple(named)
        parts = [self._act(a) for a in acts.parse(act)]
        return finish(" ".join(p for p in parts if p))

    def _act(self, act: Act) -> str:
        handler = getattr(self, f"_{act.type}", None)
        if handler is None or act.type not in acts.SYSTEM_ACT_TYPES:
            return self.say("null")
        return handler(act)

    # ---- simple acts
    def _entities(self) -> str:
        es = self.domain.entity_slot
        if es:
            return self.phrases.options(es)
        return "a " + (self.phrases.entity_noun(self.domain.entity_types[0]) or "place")

    def _hello(self, act: Act) -> str:
        return self.say("hello", entities=self._entities())

    def _bye(self, act: Act) -> str:
        return self.say("bye")

    def _reqmore(self, act: Act) -> str:
        return self.say("reqmore")

    def _repeat(self, act: Act) -> str:
        return self.say("repeat")

    def _null(self, act: Act) -> str:
        return self.say("null")

    # ---- requests and confirmations
    def ask(self, slot: str, entity: str | None) -> str:
        """A question for one slot, worded for the kind of venue when known."""
        ph = self.phrases
        options = self.slot_templates(slot, "request", entity)
        if options is None:
            options = ph.defaults["request_flag" if ph.is_flag(slot) else "request"]
        noun = ph.entity_noun(entity) or self.spec.get("words", {}).get("place", "place")
        choices = ph.options(slot) if self.domain.values(slot) else None
        return self.pick(options, label=ph.label(slot), noun=noun, options=choices)

    def _request(self, act: Act) -> str:
        entity = self.phrases.entity_of(act.pairs())
        slots = list(dict.fromkeys(act.bare_slots() + tuple(s for s, _ in act.pairs())))
        if not slots:
            return self.say("request_any")
        return " ".join(self.ask(s, entity) for s in slots)

    def claim(self, pairs: Pairs) -> str:
        """What the system believes the user wants: 'you want a Chinese restaurant'."""
        real = [(s, v) for s, v in pairs if v != DONTCARE]
        free = [s for s, v in pairs if v == DONTCARE]
        parts = []
        if real:
            np_ = self.phrases.noun_phrase(real, self.phrases.entity_of(real))
            parts.append(self.say("claim_want", np=np_))
        if free:
            parts.append(self.say("claim_dontcare", labels_and=self.phrases.labels(free, "and"),
                                  labels_or=self.phrases.labels(free, "or", the=False)))
        return " and ".join(parts)

    def _confirm(self, act: Act) -> str:
        pairs = act.pairs()
        if not pairs:
            if not act.bare_slots():
                return self.say("null")
            return self.say("confirm_slot", label=self.phrases.labels(act.bare_slots(), "and"))
        return self.say("confirm", claim=self.claim(pairs))

    def _confreq(self, act: Act) -> str:
        pairs, bare = act.pairs(), act.bare_slots()
        if not bare:
            return self._confirm(act)
        entity = self.phrases.entity_of(pairs)
        request = " ".join(self.ask(s, entity) for s in bare)
        if not pairs:
            return request
        plain = all(v != DONTCARE for _, v in pairs)
        np_ = self.phrases.noun_phrase(pairs, self.phrases.entity_of(pairs)) if plain else None
        return self.say("confreq", claim=self.claim(pairs), np=np_, request=request)

    def _select(self, act: Act) -> str:
        pairs = act.pairs()
        if len(pairs) < 2:
            return self._confirm(act) if pairs else self.say("null")
        alts = [self.phrases.say(s, v) for s, v in pairs]
        return self.say("select", a=", ".join(alts[:-1]), b=alts[-1])

    # ---- informs: offers, answers, no match
    def _inform(self, act: Act) -> str:
        name = act.value_of("name")
        pairs = [(s, v) for s, v in act.pairs() if s != "name"]
        if name == "none":
            return self._nomatch(pairs, [(s, v) for s, v in act.negated_pairs() if s != "name"])
        if name is None and not pairs:
            return self.say("null")
        venue = self.domain.db.by_name(name) if name else None
        unknown = [s for s, v in pairs if v.lower() in UNKNOWN_VALUES]
        known = [(s, v) for s, v in pairs if v.lower() not in UNKNOWN_VALUES]
        constraints = [(s, v) for s, v in known if s in self.domain.informable]
        attributes = [(s, v) for s, v in known if s not in self.domain.informable]
        subject = self.phrases.name(name) if name else None
        sentences = []
        if name and name in self._offered and venue is not None and not (attributes or unknown):
            only = self._only_match(name, constraints)
            if only is not None:
                return only
        if constraints or not (attributes or unknown):
            key = "describe"
            if not attributes and not unknown:
                key = "restate" if name in self._offered or name in self._named else "offer"
            sentences.append(self._describe(subject, constraints, venue, key))
        if attributes:
            sentences.append(self._answer(subject, attributes, named=subject is not None and not sentences))
        if unknown:
            sentences.append(self.say("unknown", labels=self.phrases.labels(unknown, "or"), name=subject or "it"))
        return " ".join(sentences)

    def _describe(self, subject: str | None, constraints: Pairs, venue: Mapping[str, str] | None,
                  key: str) -> str:
        """'X is a cheap Chinese restaurant ...' with the templates of ``key`` (``offer``, ``restate`` or
        ``describe``); a 'dontcare' reads as the venue's own value."""
        filled = []
        for s, v in constraints:
            if v == DONTCARE:
                if venue and s in venue:
                    filled.append((s, venue[s]))
                continue
            filled.append((s, v))
        entity = self.phrases.entity_of(filled)
        es = self.domain.entity_slot
        if entity is None and venue and es and venue.get(es):
            entity = venue[es]
        np_ = self.phrases.noun_phrase(filled, entity)
        if subject is None:
            return self.say("describe_it", np=np_)
        return self.say(key, name=subject, np=np_)

    def _answer(self, subject: str | None, attributes: Pairs, named: bool) -> str:
        """Requested attributes as one sentence: 'The phone number of X is ..., and its address is ...'."""
        ph = self.phrases
        clauses, sentences = [], []
        for slot, value in attributes:
            key = "answer" if named and not clauses else "answer_it"
            options = self.slot_templates(slot, key)
            if options is None and ph.is_flag(slot):
                options = ph.defaults["flag_" + key].get(FLAG_VALUES.get(value, value))
            options = options or ph.defaults[key]
            text = self.pick(options, name=subject, value=ph.attribute(slot, value), label=ph.label(slot))
            if ph.slot_spec(slot).get("sentence"):
                sentences.append(text + ".")
            else:
                clauses.append(text)
        return " ".join(([join_words(clauses, "and") + "."] if clauses else []) + sentences)

    def _only_match(self, name: str, constraints: Pairs) -> str | None:
        """A venue offered earlier, offered again because it is the only one meeting these constraints (the
        user asked for something else): 'X is ..., and the only one I know of.'; None if it is not the only one."""
        wanted = {s: v for s, v in constraints if v != DONTCARE}
        if not wanted or self.domain.db.count(wanted) != 1:
            return None
        return self.say("nomatch_other", name=self.phrases.name(name), **self._nomatch_fields(list(constraints)))

    def _nomatch_fields(self, pairs: Pairs) -> dict[str, str]:
        entity = self.phrases.entity_of(pairs)
        es = self.domain.entity_slot
        changeable = ([s for s, v in pairs if v != DONTCARE and s != es] or [s for s, v in pairs if v != DONTCARE]
                      or [s for s, _ in pairs])
        return {"np": self.phrases.noun_phrase(pairs, entity), "slots": self.phrases.labels(changeable, "or", the=False),
                "slots_the": self.phrases.labels(changeable, "or")}

    def _nomatch(self, pairs: Pairs, excluded: Pairs = ()) -> str:
        """No venue matches the constraints; ``excluded``, the values the search left out because the user ruled
        them out, are said too, so that a user misheard saying "not that" can object."""
        pairs = [(s, v) for s, v in pairs if v.lower() not in UNKNOWN_VALUES]
        entity = self.phrases.entity_of(pairs)
        if excluded:
            return self.say("nomatch_excluding", np=self.phrases.noun_phrase(pairs, entity, negative=True),
                            excluded=join_words([self.phrases.say(s, v) for s, v in excluded], "or"))
        if not pairs:
            return self.say("nomatch_empty")
        fields = self._nomatch_fields(pairs)
        slots = {"slots": fields["slots"], "slots_the": fields["slots_the"]}
        wanted = {s: v for s, v in pairs if v != DONTCARE}
        others = [n for n in dict.fromkeys(self._offered)
                  if (v := self.domain.db.by_name(n)) is not None and VenueDB.matches(v, wanted)]
        if len(others) == 1:
            return self.say("nomatch_other", name=self.phrases.name(others[0]), **fields)
        if others:
            return self.say("nomatch_others", names=join_words([self.phrases.name(n) for n in others], "and"),
                            entity=entity or "place", **fields)
        return self.say("nomatch", np=self.phrases.noun_phrase(pairs, entity, negative=True), **slots)
