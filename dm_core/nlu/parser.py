"""Rule-based semantic parser: text (or an ASR N-best list) to an N-best list of canonical user acts.

Each clause is segmented longest-match-first against the domain lexicon (``lexicon.py``); unknown words
one edit from a domain word are matched with lower confidence. Rules then decide what each value is:
an inform, a ``deny`` (after "not"), a ``confirm`` (in "is it ... ?" questions), a ``dontcare`` (a slot
word next to "any", "don't mind", ...), part of a ``negate`` ("no, Indian") or of a ``reqalts``
("anything cheaper?"). Several acts are output in ``ACT_ORDER``.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Sequence

from dm_core import acts as act_strings
from dm_core.acts import Act, Item
from dm_core.domain import DONTCARE, Domain
from dm_core.nlu.lexicon import FUZZY_STOP, NUMBER_WORDS, Lexicon, Tag, edit1, lexicon_for
from dm_core.nlu.normalise import clauses

ACT_ORDER = ("hello", "inform", "negate", "deny", "confirm", "affirm", "request", "reqalts", "reqmore",
             "repeat", "ack", "thankyou", "bye", "null")
FUZZY_CONFIDENCE = 0.8
MAX_READINGS = 8
WINDOW = 4
NULL = "null()"
_LEAD_SKIP = frozenset({"and", "so", "well", "then", "oh", "also", "but", "now"})
_LEAD_CUES = frozenset({"ack", "right", "yes", "thankyou"})
_DETERMINERS = frozenset({"any", "either", "anything"})
_REPEAT_ALONE = frozenset({"what", "sorry", "eh", "huh"})
# Words that may stand beside slot names in a bare question ("and the price range?", "its type of food")
_BARE_QUESTION_WORDS = frozenset({"and", "the", "its", "their", "that", "this", "also", "please", "then", "so"})


@dataclass(frozen=True)
class Span:
    """A matched stretch of one clause: its first token index, length, words and tags."""

    start: int
    length: int
    words: tuple[str, ...]
    tags: tuple[Tag, ...]

    def kinds(self) -> frozenset[str]:
        return frozenset(t.kind for t in self.tags)

    def has(self, kind: str) -> bool:
        return any(t.kind == kind for t in self.tags)

    def of(self, *kinds: str) -> list[Tag]:
        return [t for t in self.tags if t.kind in kinds]


class Parser:
    """Parse user utterances of one domain into canonical act strings with confidences."""

    def __init__(self, domain: Domain) -> None:
        self.domain = domain
        self.lex: Lexicon = lexicon_for(domain)
        self._fuzzy_cache: dict[str, list[tuple[Tag, ...]]] = {}
        self._by_initial: dict[str, list[str]] = {}
        for word in self.lex.fuzzy_vocab:
            self._by_initial.setdefault(word[0], []).append(word)

    def parse(self, text: str, context: str | None = None) -> list[tuple[str, float]]:
        """The N-best list of act strings for one utterance (best first, scores summing to at most 1)."""
        cls = clauses(text or "")
        if not cls:
            return [(NULL, 1.0)]
        readings = self._readings([self._segment(c) for c in cls])
        asked = _asked_slots(context)
        scores: dict[str, float] = {}
        for spans, weight in readings:
            for string, share in self._interpret(spans, asked, [w for c in cls for w in c]):
                scores[string] = scores.get(string, 0.0) + weight * share
        return _ranked(scores)

    def parse_nbest(self, hyps: Sequence[tuple[str, float]],
                    context: str | None = None) -> list[tuple[str, float]]:
        """Merge the parses of an ASR N-best list ``[(transcript, confidence)]`` into one act N-best."""
        hyps = [(t, max(0.0, float(c))) for t, c in hyps]
        total = sum(c for _, c in hyps)
        if total <= 0:
            return [(NULL, 1.0)]
        norm = max(1.0, total)
        scores: dict[str, float] = {}
        for text, conf in hyps:
            for string, score in self.parse(text, context=context):
                scores[string] = scores.get(string, 0.0) + conf / norm * score
        return _ranked(scores)

    # segmentation ---------------------------------------------------------------------------------

    def _segment(self, words: list[str]) -> list[list[tuple[Span, float]]]:
        """Longest-match segmentation of a clause; each position holds its alternative readings."""
        out: list[list[tuple[Span, float]]] = []
        i, n = 0, len(words)
        phrases = self.lex.phrases
        while i < n:
            for length in range(min(self.lex.max_len, n - i), 0, -1):
                key = tuple(words[i:i + length])
                tags = phrases.get(key)
                if tags:
                    out.append([(Span(i, length, key, tags), 1.0)])
                    i += length
                    break
            else:
                w = words[i]
                num = w if w.isdigit() else NUMBER_WORDS.get(w)
                if num is not None:
                    out.append([(Span(i, 1, (w,), (Tag("num", value=num),)), 1.0)])
                else:
                    options = self._fuzzy(w)
                    conf = FUZZY_CONFIDENCE / max(1, len(options))
                    out.append([(Span(i, 1, (w,), t), conf) for t in options] or [(Span(i, 1, (w,), ()), 1.0)])
                i += 1
        return out

    def _fuzzy(self, word: str) -> list[tuple[Tag, ...]]:
        hit = self._fuzzy_cache.get(word)
        if hit is None:
            hit = []
            if len(word) >= 5 and word.isalpha() and word not in FUZZY_STOP:
                for cand in self._by_initial.get(word[0], ()):
                    if abs(len(cand) - len(word)) <= 1 and edit1(word, cand):
                        tags = self.lex.fuzzy_vocab[cand]
                        if tags not in hit:
                            hit.append(tags)
            if len(self._fuzzy_cache) > 20000:
                self._fuzzy_cache.clear()
            self._fuzzy_cache[word] = hit
        return hit

    @staticmethod
    def _readings(segmented: list[list[list[tuple[Span, float]]]]) -> list[tuple[list[list[Span]], float]]:
        """Every combination of the alternative readings (capped), with its weight.

        A word with alternatives is read the same way wherever it recurs, and its confidence counts once:
        a misspelling repeated twenty times is no less certain than said once.
        """
        flat = [(ci, opts) for ci, clause in enumerate(segmented) for opts in clause]
        groups: dict[tuple[str, ...], int] = {}
        group_of = []
        for _, opts in flat:
            uncertain = len(opts) > 1 or opts[0][1] < 1.0
            group_of.append(groups.setdefault(opts[0][0].words, len(groups)) if uncertain else -1)
        sizes = [0] * len(groups)
        for (_, opts), g in zip(flat, group_of):
            if g >= 0:
                sizes[g] = len(opts)
        out = []
        for choice in itertools.islice(itertools.product(*(range(n) for n in sizes)), MAX_READINGS):
            spans: list[list[Span]] = [[] for _ in segmented]
            weights = [1.0] * len(groups)
            for (ci, opts), g in zip(flat, group_of):
                span, conf = opts[choice[g]] if g >= 0 else opts[0]
                spans[ci].append(span)
                if g >= 0:
                    weights[g] = conf
            out.append((spans, math.prod(weights)))
        return out

    # interpretation -------------------------------------------------------------------------------

    def _interpret(self, spans: list[list[Span]], asked: list[str], words: list[str]) -> list[tuple[str, float]]:
        inform: list[tuple[str, str]] = []
        deny: list[tuple[str, str]] = []
        confirm: list[tuple[str, str]] = []
        request: list[str] = []
        flags: set[str] = set()
        unbound_dontcare = False
        numbers: list[str] = []
        for clause in spans:
            confirm_mode = _is_confirm_question(clause)
            has_wh = any(s.has("wh") for s in clause)
            denied, consumed = set(), set()
            for k, span in enumerate(clause):
                if span.has("not"):
                    for m in range(k + 1, len(clause)):
                        if clause[m].start - (span.start + span.length) >= WINDOW:
                            break
                        if clause[m].of("val"):
                            denied.add(m)
                            break
            for k, span in enumerate(clause):
                if span.has("dontcare"):
                    slot_idx = _bind_dontcare(clause, k)
                    if slot_idx is None:
                        unbound_dontcare = unbound_dontcare or not _is_determiner(clause, k)
                    else:
                        consumed.add(slot_idx)
                        slot = clause[slot_idx].of("slot")[0].slot
                        inform.append((slot, DONTCARE))
            clause_vals = [t for m, s in enumerate(clause) if m not in consumed for t in s.of("val", "cmp")]
            asks = has_wh or _is_bare_question(clause, clause_vals, confirm_mode)
            for k, span in enumerate(clause):
                if k in consumed:
                    continue
                vals = span.of("val", "cmp")
                for t in vals:
                    pair = (t.slot, t.value)
                    if k in denied:
                        deny.append(pair)
                    elif t.kind == "cmp":
                        inform.append(pair)
                        flags.add("reqalts")
                    elif confirm_mode:
                        confirm.append(pair)
                    else:
                        inform.append(pair)
                if confirm_mode:
                    confirm.extend(("name", t.value) for t in span.of("name")
                                   if t.value == act_strings.make_value_safe(t.value))
                reqs = span.of("req")
                if reqs:
                    request.extend(t.slot for t in reqs)
                elif not vals and asks:
                    for t in span.of("slot"):
                        if not any(v.slot == t.slot for v in clause_vals):
                            request.append(t.slot)
                for kind in ("hello", "bye", "thankyou", "yes", "no", "right", "ack", "repeat",
                             "reqmore"):
                    if span.has(kind):
                        flags.add(kind)
                if span.has("alt"):
                    flags.add("reqalts")
                if span.has("altq") and clause_vals:
                    flags.add("reqalts")
                numbers.extend(t.value for t in span.of("num"))
        return self._assemble(inform, deny, confirm, request, flags, unbound_dontcare, numbers, asked, words)

    def _assemble(self, inform, deny, confirm, request, flags, unbound_dontcare, numbers, asked,
                  words) -> list[tuple[str, float]]:
        acts: dict[str, list[Act]] = {}
        yesno = next((s for s in asked if s in self.lex.yesno_slots), None)
        if yesno and ("yes" in flags or "no" in flags):
            inform.append((yesno, "yes" if "yes" in flags else "no"))
            flags -= {"yes", "no"}
        content = inform or deny or confirm or request or "reqalts" in flags
        if asked and not flags & {"yes", "no"}:
            slot = asked[0]
            if unbound_dontcare and all(s != slot for s, _ in inform + deny):
                inform.append((slot, DONTCARE))  # "don't care, expensive" after "what part of town?"
            elif not content and numbers and slot in self.lex.numeric_slots and numbers[0] in self.domain.values(slot):
                inform.append((slot, numbers[0]))
        for kind in ("hello", "reqmore", "repeat", "thankyou", "bye"):
            if kind in flags:
                acts[kind] = [Act(kind)]
        if "yes" in flags:
            acts["affirm"] = [Act("affirm")]
        if deny:
            acts["deny"] = [Act("deny", (Item(s, v),)) for s, v in dict.fromkeys(deny)]
        if confirm:
            first = {s: v for s, v in reversed(confirm)}
            acts["confirm"] = [Act("confirm", tuple(Item(s, v) for s, v in first.items()))]
        if request:
            acts["request"] = [Act("request", (Item(s),)) for s in sorted(set(request))]
        if "reqalts" in flags:
            acts["reqalts"] = [Act("reqalts")]
        if not acts and not inform and "no" not in flags:
            if "right" in flags:
                acts["affirm"] = [Act("affirm")]
            elif "ack" in flags:
                acts["ack"] = [Act("ack")]
            elif set(words) <= _REPEAT_ALONE:
                acts["repeat"] = [Act("repeat")]
        readings = _value_readings(inform)
        out = []
        for pairs, share in readings:
            items = tuple(Item(s, v) for s, v in pairs)
            these = dict(acts)
            if "no" in flags:
                these["negate"] = [Act("negate", items)]
            elif items:
                these["inform"] = [Act("inform", items)]
            ordered = [a for kind in ACT_ORDER for a in these.get(kind, ())]
            out.append((act_strings.format(ordered) if ordered else NULL, share))
        return out


def _is_bare_question(clause: list[Span], clause_vals: list[Tag], confirm_mode: bool) -> bool:
    """A clause of slot names and requests alone ("price range", "and the area", "address phone number and area"):
    how real callers ask for a venue's attributes (DSTC2's transcriptions), a question without a question word."""
    return (not clause_vals and not confirm_mode and any(s.has("slot") for s in clause)
            and all(s.has("slot") or s.has("req") or (s.kinds() <= {"det"} and set(s.words) <= _BARE_QUESTION_WORDS)
                    or (s.tags and s.kinds() <= _LEAD_CUES) for s in clause))


def _is_confirm_question(clause: list[Span]) -> bool:
    """A clause like "is it ...", "does that ...", "do they ...": a question about the offered venue."""
    i = 0
    while i < len(clause) and (clause[i].words[0] in _LEAD_SKIP and not clause[i].tags
                               or clause[i].kinds() and clause[i].kinds() <= _LEAD_CUES):
        i += 1
    if i + 1 >= len(clause) or not clause[i].has("aux"):
        return False
    nxt = clause[i + 1]
    return (nxt.has("det") or nxt.has("name")) and not nxt.has("exist")


def _is_determiner(clause: list[Span], k: int) -> bool:
    """'any' / 'either' right before a value ("any chinese restaurant") is not a don't-care."""
    return clause[k].words[-1] in _DETERMINERS and k + 1 < len(clause) and bool(clause[k + 1].of("val"))


def _bind_dontcare(clause: list[Span], k: int) -> int | None:
    """Index of the slot-word span a don't-care cue refers to (nearest within the window), if any."""
    if _is_determiner(clause, k):
        return None
    cue = clause[k]
    best, best_d = None, WINDOW + 1
    for m, span in enumerate(clause):
        if m == k or not span.has("slot"):
            continue
        slot = span.of("slot")[0].slot
        if any(t.slot == slot for j, s in enumerate(clause) if j != m for t in s.of("val")):
            continue
        d = span.start - (cue.start + cue.length) if m > k else cue.start - (span.start + span.length)
        if d < best_d or (d == best_d and m > k):
            best, best_d = m, d
    if best is not None and best + 2 < len(clause) and clause[best + 1].words == ("of",) \
            and clause[best + 2].has("slot"):
        best = best + 2
    return best if best_d <= WINDOW else None


def _value_readings(pairs: list[tuple[str, str]]) -> list[tuple[list[tuple[str, str]], float]]:
    """Readings of the informed values: one per choice where a slot got several values."""
    by_slot: dict[str, list[str]] = {}
    for s, v in pairs:
        vals = by_slot.setdefault(s, [])
        if v not in vals:
            vals.append(v)
    if not by_slot:
        return [([], 1.0)]
    choices = [[(s, v) for v in vals] for s, vals in by_slot.items()]
    combos = list(itertools.islice(itertools.product(*choices), MAX_READINGS))
    return [(list(c), 1.0 / len(combos)) for c in combos]


def _asked_slots(context: str | None) -> list[str]:
    """Slots the last system act asked for: request(s), the bare slots of confreq, or select's slot."""
    if not context:
        return []
    try:
        parsed = act_strings.parse(context)
    except act_strings.ActParseError:
        return []
    out: list[str] = []
    for act in parsed:
        if act.type in ("request", "confreq"):
            out.extend(act.bare_slots())
        elif act.type == "select":
            out.extend(s for s, _ in act.pairs())
    return list(dict.fromkeys(out))


def _ranked(scores: dict[str, float]) -> list[tuple[str, float]]:
    total = sum(scores.values())
    scale = 1.0 / total if total > 1.0 else 1.0
    ranked = sorted(((s, v * scale) for s, v in scores.items() if v > 0), key=lambda x: (-x[1], x[0]))
    return ranked or [(NULL, 1.0)]

