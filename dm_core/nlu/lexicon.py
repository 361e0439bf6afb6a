"""The phrase lexicon of one domain: ontology values, synonyms, slot words, request phrases, cue words.

Built once per domain (``lexicon_for``) into a dict from token tuples to tags, matched longest-first by
the parser. Generic English cues (yes/no, greetings, negation, "any", question words) live here; every
domain word comes from the ontology and the domain folder's ``synonyms.json``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable

from dm_core.domain import DONTCARE, Domain
from dm_core.nlu.normalise import tokens


@dataclass(frozen=True)
class Tag:
    """What a phrase means: ``kind`` is val, slot, req, cmp (value + reqalts), name, num or a cue."""

    kind: str
    slot: str | None = None
    value: str | None = None


CUES: dict[str, tuple[str, ...]] = {
    "hello": ("hello", "hi", "hey", "hiya", "hallo", "good morning", "good afternoon", "good evening",
              "hi there", "hello there"),
    "bye": ("bye", "good bye", "bye bye", "see you", "see ya", "see you later", "that is all",
            "that will be all", "that is everything", "i am done", "cheerio"),
    "thankyou": ("thanks", "thank you", "thank", "cheers", "ta", "many thanks", "thanks a lot",
                 "thank you very much", "thanks very much", "much appreciated"),
    "yes": ("yes", "yeah", "yep", "yup", "aye", "sure", "correct", "that is right", "that is correct",
            "exactly", "uhhuh", "mmhmm", "yes please", "of course", "absolutely", "definitely", "yes it is",
            "that is it", "indeed", "affirmative", "that is the one"),
    "no": ("no", "nope", "nah", "wrong", "that is wrong", "not right", "incorrect", "that is not right",
           "no way", "not really", "no it is not", "that is not it", "nothing else"),
    "right": ("right", "fine"),
    "ack": ("ok", "okay", "ok then", "okay then", "i see", "got it", "alright", "all right", "good",
            "great", "perfect", "lovely"),
    "repeat": ("repeat", "repeat that", "say that again", "say again", "pardon", "pardon me", "come again",
               "what did you say", "did not catch", "did not hear", "sorry what", "excuse me", "huh",
               "what was that", "once more", "one more time"),
    "reqmore": ("tell me more", "more information", "more info", "more details"),
    "alt": ("else", "anything else", "something else", "somewhere else", "another", "another one",
            "other", "any other", "other one", "the other one", "different", "a different one",
            "different one", "alternative", "alternatives", "instead", "what else", "other options",
            "any others", "others", "other places", "next one"),
    "altq": ("how about", "what about"),
    "not": ("not", "do not want", "does not want", "do not like", "rather not", "anything but",
            "but not", "except", "other than", "apart from", "do not fancy", "nothing",
            "avoid", "is not", "are not", "should not be", "must not be", "not too"),
    "dontcare": ("any", "anything", "whatever", "do not mind", "do not care", "does not matter",
                 "no preference", "not bothered", "either", "any is fine", "any will do",
                 "either is fine", "do not need", "no need for", "not needed", "not important",
                 "i do not mind", "i do not care", "it does not matter", "it is not important",
                 "not fussy", "does not bother me", "whichever", "surprise me"),
    "wh": ("what", "which", "where", "how", "how many", "tell me", "give me", "can i have",
           "could i have", "can i get", "may i have", "do you know", "i need to know", "i would to know",
           "what is", "which is", "let me know"),
    "aux": ("is", "does", "do", "are", "has", "have", "was", "can", "will", "did"),
    "det": ("it", "that", "this", "they", "the", "its", "their", "he", "she", "these", "those"),
    "exist": ("there", "you", "i", "we"),
}

NUMBER_WORDS = {"one": "1", "two": "2", "three": "3", "four": "4", "five": "5", "six": "6",
                "seven": "7", "eight": "8", "nine": "9", "ten": "10"}

# Values that are cue words are never matched literally (hasparking=yes/no is reached through synonyms).
_LITERAL_BLOCK = frozenset({"yes", "no", "none", "dontcare", "any", "not available", "other"})

# Common words one edit away from domain words; never fuzzy-matched.
FUZZY_STOP = frozenset("""
would could should about where there their these those which while other think thank thanks thing
things looking please something anything somewhere anywhere really maybe place places carry named
stack snake party worth mouth month youth start starts great right world words price prices first
three never every again after before think thick cheers wants wanted going doing being sound sorry
""".split())


@dataclass
class Lexicon:
    """Compiled phrase table of a domain, with the fuzzy vocabulary and the context helpers."""

    phrases: dict[tuple[str, ...], tuple[Tag, ...]] = field(default_factory=dict)
    max_len: int = 1
    fuzzy_vocab: dict[str, tuple[Tag, ...]] = field(default_factory=dict)
    numeric_slots: frozenset[str] = frozenset()
    yesno_slots: frozenset[str] = frozenset()

    def add(self, phrase: str | Iterable[str], tag: Tag) -> None:
        key = tokens(phrase) if isinstance(phrase, str) else tuple(phrase)
        if not key:
            return
        old = self.phrases.get(key, ())
        if tag not in old:
            self.phrases[key] = old + (tag,)
        self.max_len = max(self.max_len, len(key))


def _distinct_word(word: str) -> bool:
    """Whether a one-word venue name is no common word ("prezzo", "nandos"): four letters or more, and not a word
    kept from fuzzy matching (so "ask" is no name)."""
    return len(word) >= 4 and word.isalpha() and word not in FUZZY_STOP


def _slot_words(domain: Domain, slot: str) -> list[str]:
    syn = domain.synonyms.get("slots", {}).get(slot, [])
    return [slot.replace("_", " "), domain.label(slot), *syn]


def build_lexicon(domain: Domain) -> Lexicon:
    """Compile the lexicon of ``domain`` (ontology + synonyms.json + generic cues)."""
    lex = Lexicon()
    for kind, phrases in CUES.items():
        for p in phrases:
            lex.add(p, Tag(kind))
    syn = domain.synonyms
    numeric, yesno = set(), set()
    for slot, values in domain.informable.items():
        if values and all(v.isdigit() for v in values):
            numeric.add(slot)
        if set(values) == {"yes", "no"}:
            yesno.add(slot)
        for v in values:
            if v in _LITERAL_BLOCK or slot in numeric:
                continue
            lex.add(v, Tag("val", slot, v))
            if v.startswith("the ") and len(v.split()) > 1:
                lex.add(v[4:], Tag("val", slot, v))
        for v, phrases in syn.get("values", {}).get(slot, {}).items():
            if v == DONTCARE or v in values:
                for p in phrases:
                    lex.add(p, Tag("val", slot, v))
        for v, phrases in syn.get("comparatives", {}).get(slot, {}).items():
            if v in values:
                for p in phrases:
                    lex.add(p, Tag("cmp", slot, v))
        if slot in numeric:
            words = {w for w in _slot_words(domain, slot) if len(w.split()) == 1}
            words |= {w.rstrip("s") for w in words}
            names = {d: [d] + [w for w, n in NUMBER_WORDS.items() if n == d] for d in values}
            for v in values:
                for n in names[v]:
                    for w in words:
                        lex.add((n, w), Tag("val", slot, v))
    informable = set(domain.informable)
    for slot in set(domain.requestable) | informable:
        if slot in informable:
            for w in _slot_words(domain, slot):
                lex.add(w, Tag("slot", slot))
        else:
            for w in (slot.replace("_", " "), domain.label(slot)):
                lex.add(w, Tag("req", slot))
    for slot, phrases in syn.get("slots", {}).items():
        for p in phrases:
            lex.add(p, Tag("slot", slot))
    for slot, phrases in syn.get("requests", {}).items():
        for p in phrases:
            lex.add(p, Tag("req", slot))
    for venue in domain.db.venues:
        full = str(venue.get("name", ""))
        name = tokens(full)
        if name not in lex.phrases and (len(name) >= 2 or len(name) == 1 and _distinct_word(name[0])):
            lex.add(name, Tag("name", value=full))
            lex.add(name[:-1] + (name[-1] + "s",), Tag("name", value=full))
            if name[0] == "the" and len(name) >= 3:
                lex.add(name[1:], Tag("name", value=full))
    for key, tags in lex.phrases.items():
        if len(key) == 1 and len(key[0]) >= 5 and key[0].isalpha() and key[0] not in FUZZY_STOP:
            content = tuple(t for t in tags if t.kind in ("val", "req", "cmp"))
            if content:
                lex.fuzzy_vocab[key[0]] = content
    lex.numeric_slots, lex.yesno_slots = frozenset(numeric), frozenset(yesno)
    return lex


def edit1(a: str, b: str) -> bool:
    """True if a and b are at most one insertion, deletion, substitution or adjacent swap apart."""
    if a == b:
        return True
    la, lb = len(a), len(b)
    if abs(la - lb) > 1:
        return False
    i = 0
    while i < min(la, lb) and a[i] == b[i]:
        i += 1
    if la == lb:
        if a[i + 1:] == b[i + 1:]:
            return True
        return i + 1 < la and a[i] == b[i + 1] and a[i + 1] == b[i] and a[i + 2:] == b[i + 2:]
    return a[i + 1:] == b[i:] if la > lb else a[i:] == b[i + 1:]


_CACHE: dict[int, tuple[Domain, Lexicon]] = {}


def lexicon_for(domain: Domain) -> Lexicon:
    """The compiled lexicon of ``domain``, built on first use."""
    hit = _CACHE.get(id(domain))
    if hit is None or hit[0] is not domain:
        hit = (domain, build_lexicon(domain))
        _CACHE[id(domain)] = hit
    return hit[1]
