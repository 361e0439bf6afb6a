"""Words for slots, values, venue names and noun phrases, from the template data of one domain.

Each slot value has up to four forms: ``pre`` (an adjective before the noun: "moderately priced"),
``post`` (a modifier after it: "in the centre of town"), ``noun`` (the kind of venue: "restaurant") and
``say`` (a stand-alone mention: "Chinese food"). A value's own entry overrides its slot's patterns, which
override the generic defaults; a list of strings is a set of variants chosen with the rng.
"""

from __future__ import annotations

import functools
import re
from typing import Any, Iterable, Mapping, Sequence

from dm_core.domain import DONTCARE, Domain
from dm_core.nlg.templates import Chooser, fill

FLAG_VALUES = {"yes": "yes", "no": "no", "1": "yes", "0": "no", "true": "yes", "false": "no"}
UNKNOWN_VALUES = {"none", "not available", "unknown", ""}
POSITIONAL = ("pre", "post", "noun")
_SENTENCE_START = re.compile(r"(^|[.?!]\s+)([a-z])")
_A_BEFORE_VOWEL = re.compile(r"\b([Aa]) (?=(?:[aeiouAEIOU](?!ni|se|ro|ur|ne\b)|8|11\b|18\b|hour|honest))")


_PLANS: dict[tuple[int, int, str], tuple[Any, Any, dict[tuple[str, str], Any]]] = {}


def join_words(items: Sequence[str], conj: str = "and") -> str:
    """'a', 'a and b', 'a, b and c'."""
    items = [i for i in items if i]
    if len(items) <= 1:
        return "".join(items)
    return f"{', '.join(items[:-1])} {conj} {items[-1]}"


def finish(text: str) -> str:
    """Tidy a rendered turn: spacing, punctuation, 'a'/'an', a capital at the start of each sentence."""
    text = " ".join(text.split())
    text = re.sub(r"\s+([,.?!:;])", r"\1", text)
    text = re.sub(r"([.?!])\.+", r"\1", text)
    text = re.sub(r",([.?!])", r"\1", text)
    text = _A_BEFORE_VOWEL.sub(lambda m: m.group(1) + "n ", text)
    return _SENTENCE_START.sub(lambda m: m.group(1) + m.group(2).upper(), text)


@functools.lru_cache(maxsize=64)
def _proper_pattern(words: tuple[str, ...]) -> re.Pattern[str] | None:
    """One regex for a list of proper words, longest first (compiled once per list)."""
    proper = sorted(words, key=len, reverse=True)
    return re.compile(r"\b(" + "|".join(map(re.escape, proper)) + r")\b") if proper else None


class Phrases:
    """Slot and value wording for one domain, on one side of the dialogue (``system`` or ``user``)."""

    def __init__(self, domain: Domain, spec: Mapping[str, Any], chooser: Chooser, side: str = "system") -> None:
        self.domain = domain
        self.spec = spec
        self.c = chooser
        self.side = side
        self.slots: Mapping[str, Any] = spec.get("slots", {})
        self.defaults: Mapping[str, Any] = spec.get("defaults", {})
        self._small = set(spec.get("name_small_words", ()))
        self._proper = _proper_pattern(tuple(spec.get("proper_words", ())))

    # ---- casing and value formats
    def name(self, raw: str) -> str:
        """A venue name with capitals: 'the cow pizza kitchen and bar' -> 'The Cow Pizza Kitchen and Bar'."""
        return self._title(raw, first=True)

    def _title(self, raw: str, first: bool) -> str:
        words = []
        for i, w in enumerate(raw.split()):
            if (i > 0 or not first) and w in self._small:
                words.append(w)
            elif len(w) == 2 and w.isalpha() and not set(w) & set("aeiouy") and w not in ("st", "dr", "mr", "ms"):
                words.append(w.upper())
            else:
                words.append("-".join(p[:1].upper() + p[1:] for p in w.split("-")))
        return " ".join(words)

    def proper_case(self, text: str) -> str:
        if self._proper is None:
            return text
        return self._proper.sub(lambda m: " ".join(w.capitalize() for w in m.group(1).split()), text)

    def attribute(self, slot: str, value: str) -> str:
        """A requested attribute as it should read: addresses in title case, postcodes in capitals."""
        fmt = self.slot_spec(slot).get("format", "raw")
        value = value.strip()
        if fmt == "title":
            return self._title(value, first=True)
        if fmt == "upper":
            return value.upper()
        if fmt == "sentence":
            value = value.rstrip(".")
        return self.proper_case(value)

    # ---- slots
    def slot_spec(self, slot: str) -> Mapping[str, Any]:
        return self.slots.get(slot, {})

    def _side(self, entry: Mapping[str, Any]) -> Mapping[str, Any]:
        """An entry with its ``user`` overrides applied when speaking for the user."""
        if self.side == "user" and isinstance(entry.get("user"), Mapping):
            return {**entry, **entry["user"]}
        return entry

    def label(self, slot: str) -> str:
        spec = self.slot_spec(slot)
        if "label" in spec:
            return spec["label"]
        if slot in self.domain.slot_labels:
            return self.domain.slot_labels[slot]
        labels = self.spec.get("labels", {})
        if slot in labels:
            return labels[slot]
        if self.is_flag(slot) and slot.startswith("has"):
            return slot[3:].replace("_", " ")
        return slot.replace("_", " ")

    def is_flag(self, slot: str) -> bool:
        """A yes/no slot: its values are all yes/no-like, or (without values) its name starts with 'has'."""
        values = self.domain.values(slot)
        if values:
            return all(v in FLAG_VALUES for v in values)
        return slot.startswith("has")

    def order(self, slot: str) -> float:
        return float(self.slot_spec(slot).get("order", self.defaults.get("order", 50)))

    def display(self, slot: str, value: str) -> str:
        return self.c.pick(self._form_plan(slot, value)[0])

    # ---- value forms
    def forms(self, slot: str, value: str) -> dict[str, str]:
        """The forms (pre/post/noun/say) of one slot value, variants chosen, fields filled."""
        shown_options, label, templates = self._form_plan(slot, value)
        shown = self.c.pick(shown_options)
        out = {form: fill(self.c.pick(t), value=shown, label=label) for form, t in templates}
        if "say" not in out:
            out["say"] = out.get("pre") or out.get("post") or out.get("noun") or shown
        return out

    def _form_plan(self, slot: str, value: str) -> tuple[Any, str, tuple[tuple[str, Any], ...]]:
        """What ``forms`` chooses from for one value: the displayed value's variants (proper-cased), the slot's label
        and each form's template variants, in the order they are drawn. Read once per template data, domain and side."""
        plans = _PLANS.get((id(self.spec), id(self.domain), self.side))
        if plans is None or plans[0] is not self.spec or plans[1] is not self.domain:
            if len(_PLANS) >= 64:
                _PLANS.clear()
            plans = _PLANS[(id(self.spec), id(self.domain), self.side)] = (self.spec, self.domain, {})
        plan = plans[2].get((slot, value))
        if plan is None:
            plan = plans[2][(slot, value)] = self._make_form_plan(slot, value)
        return plan

    def _make_form_plan(self, slot: str, value: str) -> tuple[Any, str, tuple[tuple[str, Any], ...]]:
        spec = self._side(self.slot_spec(slot))
        key = FLAG_VALUES.get(value, value) if self.is_flag(slot) else value
        entry = self._side(spec.get("values", {}).get(key, {}))
        if key == DONTCARE:
            base = self._side(self.defaults.get("dontcare", {}))
        elif self.is_flag(slot):
            base = self._side(self.defaults.get("flag", {}).get(key, {}))
        elif slot == self.domain.entity_slot:
            base = self._side(self.defaults.get("entity_slot", {}))
        else:
            base = self._side(self.defaults.get("slot", {}))
        slot_level = {} if key == DONTCARE else {f: spec[f] for f in POSITIONAL + ("say",) if f in spec}
        if any(f in entry for f in POSITIONAL):
            positional = {f: entry[f] for f in POSITIONAL if f in entry}
        elif any(f in slot_level for f in POSITIONAL):
            positional = {f: slot_level[f] for f in POSITIONAL if f in slot_level}
        else:
            positional = {f: base[f] for f in POSITIONAL if f in base}
        say = entry.get("say", slot_level.get("say", base.get("say")))
        shown = spec.get("display", {}).get(value, value)
        shown = self.proper_case(shown) if isinstance(shown, str) else tuple(self.proper_case(v) for v in shown)
        templates = tuple((form, t) for form, t in list(positional.items()) + [("say", say)] if t is not None)
        return shown, self.label(slot), templates

    def say(self, slot: str, value: str) -> str:
        return self.forms(slot, value)["say"]

    def entity_noun(self, entity: str | None) -> str | None:
        if entity is None:
            return None
        if self.domain.entity_slot:
            return self.forms(self.domain.entity_slot, entity).get("noun", entity)
        nouns = self.spec.get("entities", {})
        return self.c.pick(nouns[entity]) if entity in nouns else self.spec.get("labels", {}).get(entity, entity)

    def entity_of(self, pairs: Iterable[tuple[str, str]], infer: bool = True) -> str | None:
        """The kind of venue some constraints are about: given, single-kind domain, or implied by a slot."""
        pairs = list(pairs)
        es = self.domain.entity_slot
        if es is None:
            return self.domain.entity_types[0]
        for s, v in pairs:
            if s == es:
                return None if v == DONTCARE else v
        if infer:
            for s, _ in pairs:
                kinds = [t for t, slots in self.domain.slots_by_type.items() if s in slots]
                if len(kinds) == 1:
                    return kinds[0]
        return None

    def options(self, slot: str) -> str:
        """Every value of a slot, as one might offer them: 'a restaurant, a bar or a hotel'."""
        return join_words([self.say(slot, v) for v in self.domain.values(slot)], "or")

    # ---- noun phrases
    def parts(self, pairs: Iterable[tuple[str, str]]) -> tuple[list[str], list[str], str | None]:
        """Pre-modifiers, post-modifiers and the noun (if a slot gives one) of some constraints."""
        pre: list[tuple[float, str]] = []
        post: list[tuple[float, str]] = []
        noun = None
        for slot, value in pairs:
            if value.lower() in UNKNOWN_VALUES:
                continue
            f = self.forms(slot, value)
            o = self.order(slot) + (1000 if value == DONTCARE else 0)
            if "noun" in f:
                noun = f["noun"]
            if "pre" in f:
                pre.append((o, f["pre"]))
            if "post" in f:
                post.append((o, f["post"]))
        return [p for _, p in sorted(pre, key=lambda x: x[0])], [p for _, p in sorted(post, key=lambda x: x[0])], noun

    def noun_phrase(self, pairs: Iterable[tuple[str, str]], entity: str | None = None,
                    negative: bool = False) -> str:
        """An indefinite description: 'a cheap Chinese restaurant in the north of town, near the castle'.

        Without a noun or an adjective it is 'somewhere in the north' ('anywhere ...' when ``negative``).
        """
        pairs = list(pairs)
        name = next((v for s, v in pairs if s == "name"), None)
        rest = [(s, v) for s, v in pairs if s != "name"]
        if name is not None and name not in UNKNOWN_VALUES:
            tail = self.noun_phrase(rest, entity, negative) if rest else ""
            return self.name(name) + (f", {tail}" if tail else "")
        pre, post, noun = self.parts(rest)
        noun = noun or self.entity_noun(entity)
        post_text = post[0] if len(post) == 1 else (join_words(post, "and") if len(post) > 2 else ", ".join(post))
        if noun is None and not pre:
            head = self.spec.get("words", {}).get("anywhere" if negative else "somewhere",
                                                  "anywhere" if negative else "somewhere")
            if not post:
                return self.spec.get("words", {}).get("anything" if negative else "something",
                                                      "anything" if negative else "something")
            return f"{head} {post_text}"
        noun = noun or self.spec.get("words", {}).get("place", "place")
        return " ".join(["a", *pre, noun] + ([post_text] if post else []))

    def predicate(self, pairs: Iterable[tuple[str, str]], entity: str | None = None) -> str:
        """What follows 'it is': the post-modifiers alone if that is all there is, else a noun phrase."""
        pairs = list(pairs)
        pre, post, noun = self.parts(pairs)
        if not pre and noun is None and entity is None and post:
            return post[0] if len(post) == 1 else join_words(post, "and")
        return self.noun_phrase(pairs, entity)

    def labels(self, slots: Sequence[str], conj: str = "and", the: bool = True) -> str:
        words = [("the " if the else "") + self.label(s) for s in dict.fromkeys(slots)]
        return join_words(words, conj)
