"""What the belief needs to know about one system act or one user act, read once from its string."""

from __future__ import annotations

import functools
from dataclasses import dataclass

from dm_core import acts

NO_VENUE = "none"
_CONFIRMING = ("confirm", "confreq")


@dataclass(frozen=True)
class SystemActInfo:
    """A system act as the belief sees it: what it confirms, asks, offers, and the values it mentions."""

    text: str
    type_keys: tuple[str, ...]
    confirmed: tuple[tuple[str, str], ...]
    implicit: tuple[tuple[str, str], ...]
    asked: tuple[str, ...]
    offer: str | None
    no_match: bool
    mentions: tuple[tuple[str, str], ...]
    told: tuple[str, ...]

    @property
    def checked(self) -> tuple[tuple[str, str], ...]:
        """Items the user's affirm or negate answers (confirm and confreq values)."""
        return self.confirmed + tuple(i for i in self.implicit if i not in self.confirmed)


@functools.lru_cache(maxsize=4096)
def read_system_act(text: str | None) -> SystemActInfo:
    """Parse a system act string (empty or None: no system act yet)."""
    if not text:
        return SystemActInfo("", ("start",), (), (), (), None, False, (), ())
    parsed = acts.parse(text)
    keys, confirmed, implicit, asked, mentions, told = [], [], [], [], [], []
    offer, no_match = None, False
    for a in parsed:
        pairs = [(s, v) for s, v in a.pairs() if s != "name"]
        name = a.value_of("name")
        if a.type == "inform" and name == NO_VENUE:
            keys.append("inform_none")
            no_match = True
        else:
            keys.append(a.type)
        if a.type == "confirm":
            confirmed += pairs
        elif a.type == "confreq":
            implicit += pairs
            asked += a.bare_slots()
        elif a.type == "request":
            asked += a.bare_slots()
        elif a.type == "select":
            asked += [s for s, _ in pairs]
        elif a.type == "inform" and name and name != NO_VENUE:
            offer = name
            implicit += pairs
            told += [s for s, _ in pairs] + list(a.bare_slots())
        mentions += pairs
    return SystemActInfo(acts.format(parsed), tuple(keys), tuple(confirmed), tuple(implicit),
                         tuple(dict.fromkeys(asked)), offer, no_match, tuple(dict.fromkeys(mentions)),
                         tuple(dict.fromkeys(told)))


@dataclass(frozen=True)
class UserActInfo:
    """A user act hypothesis as the belief sees it."""

    text: str
    types: tuple[str, ...]
    informs: tuple[tuple[str, str], ...]
    denies: tuple[tuple[str, str], ...]
    names: tuple[str, ...]
    denied_names: tuple[str, ...]
    affirm: bool
    negate: bool
    requests: tuple[str, ...]
    asked_venue: str | None = None


@functools.lru_cache(maxsize=4096)
def read_user_act(text: str, focus: str | None = None) -> UserActInfo:
    """Parse one user act hypothesis; ``negate(slot=w)`` is a negate plus an inform of w, ``deny(s=a,s=b)``
    a deny of a and an inform of b, ``s!=v`` a deny of v.

    ``confirm(name=X, s=v)`` ("is X Indian?") is a question about X: it asks for X's s and says nothing
    about the user's goal. ``focus``: the venue the system has just told about; a nameless ``confirm(s=v)``
    ("does it have parking?") then asks about it, and reads as ``confirm(name=focus, s=v)``.
    """
    parsed = acts.parse(text)
    if focus is not None:
        parsed = tuple(acts.Act("confirm", (acts.Item("name", focus),) + a.items)
                       if a.type == "confirm" and a.pairs() and a.value_of("name") is None else a for a in parsed)
    informs, denies, names, denied_names, requests = [], [], [], [], []
    for a in parsed:
        if acts.asked_venue((a,)) is not None:
            requests += [s for s, _ in a.pairs() if s != "name"]
            continue
        seen: set[str] = set()
        for s, v in a.pairs():
            denied = a.type == "deny" and s not in seen  # deny(s=a,s=b): "not a, b"
            seen.add(s)
            if s == "name":
                (denied_names if denied else names).append(v)
            elif denied:
                denies.append((s, v))
            else:
                informs.append((s, v))
        for s, v in a.negated_pairs():  # inform(s!=v): "not v"
            (denied_names if s == "name" else denies).append(v if s == "name" else (s, v))
        if a.type == "request":
            requests += a.bare_slots()
    types = tuple(a.type for a in parsed)
    return UserActInfo(acts.format(parsed), types, tuple(dict.fromkeys(informs)), tuple(dict.fromkeys(denies)),
                       tuple(names), tuple(denied_names), "affirm" in types, "negate" in types,
                       tuple(dict.fromkeys(requests)), acts.asked_venue(parsed))
