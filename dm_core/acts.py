"""Dialogue acts in the canonical string form of design.md.

A turn is one or more acts joined by ``|``; an act is ``type(items)``; an item is ``slot=value``,
``slot!=value`` (the slot is anything but the value), a bare ``slot`` or nothing. Items are kept in a
canonical order (valued items before bare slots; ``type`` first, then ``name``, then slot names
alphabetically) so that equal acts are equal strings; in ``deny`` the values of one slot keep their order,
as the CUED act set reads ``deny(s=a,s=b)``: "not a, b".
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass
from typing import Collection, Iterable

USER_ACT_TYPES = (
    "hello", "inform", "request", "confirm", "affirm", "negate", "deny",
    "reqalts", "repeat", "thankyou", "bye", "null", "reqmore", "ack",
)
SYSTEM_ACT_TYPES = (
    "hello", "request", "confreq", "confirm", "select", "inform", "reqmore", "bye", "repeat", "null",
)
ACT_TYPES = tuple(dict.fromkeys(USER_ACT_TYPES + SYSTEM_ACT_TYPES))

_TYPE_RE = re.compile(r"[a-z_]+")
_SLOT_RE = re.compile(r"[a-z_][a-z0-9_]*")
_FORBIDDEN_IN_VALUE = set("()|,=")
_BLANK_FORBIDDEN = str.maketrans({c: " " for c in _FORBIDDEN_IN_VALUE})


class ActParseError(ValueError):
    """A malformed act string; ``position`` is the 0-based offset where parsing failed."""

    def __init__(self, text: str, position: int, reason: str) -> None:
        self.text = text
        self.position = position
        self.reason = reason
        pointer = " " * position + "^"
        super().__init__(f"{reason} at position {position}:\n  {text}\n  {pointer}")


@dataclass(frozen=True, order=True)
class Item:
    """One ``slot=value`` (``slot!=value`` when ``negated``, or bare ``slot``) item of an act."""

    slot: str
    value: str | None = None
    negated: bool = False

    def __str__(self) -> str:
        return self.slot if self.value is None else f"{self.slot}{'!=' if self.negated else '='}{self.value}"


def _item_key(item: Item) -> tuple[int, int, str, str]:
    rank = {"type": 0, "name": 1}.get(item.slot, 2)
    return (item.value is None, rank, item.slot, item.value or "")


def _ordered_key(item: Item) -> tuple[int, int, str]:
    return _item_key(item)[:3]


@dataclass(frozen=True)
class Act:
    """One dialogue act: a type and its items in canonical order."""

    type: str
    items: tuple[Item, ...] = ()

    def __post_init__(self) -> None:
        key = _ordered_key if self.type == "deny" else _item_key
        object.__setattr__(self, "items", tuple(sorted(self.items, key=key)))

    @classmethod
    def make(cls, type_: str, *bare: str, **slots: str) -> "Act":
        """Convenience constructor: ``Act.make("confreq", "area", food="chinese")``."""
        items = [Item(s) for s in bare] + [Item(k, v) for k, v in slots.items()]
        return cls(type_, tuple(items))

    def __str__(self) -> str:
        return f"{self.type}({','.join(str(i) for i in self.items)})"

    def slots(self) -> tuple[str, ...]:
        return tuple(i.slot for i in self.items)

    def value_of(self, slot: str) -> str | None:
        for i in self.items:
            if i.slot == slot and i.value is not None:
                return i.value
        return None

    def pairs(self) -> tuple[tuple[str, str], ...]:
        """The ``(slot, value)`` items, in order (``slot!=value`` items are not among them)."""
        return tuple((i.slot, i.value) for i in self.items if i.value is not None and not i.negated)

    def negated_pairs(self) -> tuple[tuple[str, str], ...]:
        """The ``(slot, value)`` of the ``slot!=value`` items, in order."""
        return tuple((i.slot, i.value) for i in self.items if i.value is not None and i.negated)

    def bare_slots(self) -> tuple[str, ...]:
        return tuple(i.slot for i in self.items if i.value is None)


def _parse_act(text: str, start: int, end: int) -> Act:
    seg = text[start:end]
    lead = len(seg) - len(seg.lstrip())
    seg_s = seg.strip()
    pos = start + lead
    if not seg_s:
        raise ActParseError(text, pos, "empty act")
    open_i = seg_s.find("(")
    if open_i < 0:
        raise ActParseError(text, pos + len(seg_s), "expected '(' after the act type")
    type_ = seg_s[:open_i]
    if not _TYPE_RE.fullmatch(type_):
        raise ActParseError(text, pos, f"act type {type_!r} is not a lower-case word")
    if type_ not in ACT_TYPES:
        raise ActParseError(text, pos, f"unknown act type {type_!r}")
    if not seg_s.endswith(")"):
        raise ActParseError(text, pos + len(seg_s), "expected ')' at the end of the act")
    body = seg_s[open_i + 1 : -1]
    body_pos = pos + open_i + 1
    if "(" in body or ")" in body:
        bad = body.find("(") if "(" in body else body.find(")")
        raise ActParseError(text, body_pos + bad, "unbalanced parenthesis inside an act")
    items: list[Item] = []
    if body.strip():
        offset = 0
        for raw in body.split(","):
            ipos = body_pos + offset
            offset += len(raw) + 1
            if not raw.strip():
                raise ActParseError(text, ipos, "empty item")
            negated = False
            if "=" in raw:
                slot, _, value = raw.partition("=")
                negated = slot.endswith("!")
                slot, value = slot.removesuffix("!").strip(), value.strip()
                if "=" in value:
                    raise ActParseError(text, ipos + raw.index("=", raw.index("=") + 1), "second '=' in an item")
                if not value:
                    raise ActParseError(text, ipos + len(raw), f"item {slot!r} has '=' but no value")
            else:
                slot, value = raw.strip(), None
            if not _SLOT_RE.fullmatch(slot):
                raise ActParseError(text, ipos, f"slot name {slot!r} is not a lower-case identifier")
            items.append(Item(slot, value, negated))
    return Act(type_, tuple(items))


def parse(text: str) -> tuple[Act, ...]:
    """Parse a canonical act string (``a(...)|b(...)``) into acts; raises ActParseError if malformed.

    Acts are immutable, so the parse of a string is cached (the same few strings are read many times a turn).
    """
    if not isinstance(text, str):
        raise TypeError("act string must be a str")
    return _parse(text)


@functools.lru_cache(maxsize=8192)
def _parse(text: str) -> tuple[Act, ...]:
    if not text.strip():
        raise ActParseError(text, 0, "empty act string")
    acts = []
    start = 0
    depth = 0
    for i, ch in enumerate(text):
        if ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
            if depth < 0:
                raise ActParseError(text, i, "unbalanced ')'")
        elif ch == "|" and depth == 0:
            acts.append(_parse_act(text, start, i))
            start = i + 1
        elif ch == "|":
            raise ActParseError(text, i, "'|' inside an act")
    if depth != 0:
        raise ActParseError(text, len(text), "missing ')'")
    acts.append(_parse_act(text, start, len(text)))
    return tuple(acts)


def format(acts: Iterable[Act] | Act) -> str:  # noqa: A001 - the design names it format
    """Format acts as the canonical string."""
    if isinstance(acts, Act):
        return str(acts)
    return "|".join(str(a) for a in acts)


def canonical(text: str) -> str:
    """Re-format an act string into its canonical form (item order, spacing)."""
    if not isinstance(text, str):
        raise TypeError("act string must be a str")
    return _canonical(text)


@functools.lru_cache(maxsize=8192)
def _canonical(text: str) -> str:
    return format(_parse(text))


def make_value_safe(value: str) -> str:
    """Lower-case a value and strip characters the act syntax reserves."""
    return value.lower().translate(_BLANK_FORBIDDEN).strip()


def types_of(text: str) -> tuple[str, ...]:
    return tuple(a.type for a in parse(text))


def is_answer(parsed: Iterable[Act], informable: Collection[str]) -> bool:
    """Whether a system turn only answers questions about a venue: an inform that names one and states values of
    slots that are no constraints (its phone, its address). A bare affirm or negate after it says nothing about
    the goal: DSTC2's callers never negate one (0 of 2,422 answers, against 18 of about 3,700 offers)."""
    told = [s for a in parsed if a.type == "inform" and a.value_of("name") not in (None, "none")
            for s in a.slots() if s != "name"]
    return bool(told) and not any(s in informable for s in told)


def asked_venue(parsed: Iterable[Act]) -> str | None:
    """The venue a user's ``confirm(name=X, ...)`` asks about ("is X Indian?": a question, not a wish); the last
    one if several do, None if none does."""
    names = [a.value_of("name") for a in parsed if a.type == "confirm" and a.value_of("name")]
    return names[-1] if names else None
