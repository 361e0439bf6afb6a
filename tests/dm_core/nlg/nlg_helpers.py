"""Helpers of the NLG tests: samplers of system and user acts, and the check that a text has no leftovers.

A module of its own (not conftest), so that its name is unique whichever test folders a pytest run collects.
"""

from __future__ import annotations

import re

import numpy as np

from dm_core.acts import Act, Item, make_value_safe
from dm_core.domain import DONTCARE

LEFTOVER = re.compile(r"[{}_|=()]|\bNone\b|\bnone\b|\bdontcare\b|\bnot available\b")


def assert_clean(text: str, act: str) -> None:
    """Rendered words: non-empty, no template markers, no act syntax, no 'None', one capital start."""
    assert text and text.strip() == text, act
    assert not LEFTOVER.search(text), (act, text)
    assert text[0].isupper() or text[0].isdigit(), (act, text)
    assert text[-1] in ".?!", (act, text)
    assert "  " not in text and " ," not in text and " ." not in text, (act, text)


def _value(domain, slot, rng, dontcare=0.0):
    if rng.random() < dontcare:
        return DONTCARE
    values = domain.values(slot)
    return values[int(rng.integers(len(values)))]


def _constraints(domain, rng, k, dontcare=0.0, entity=True):
    slots = [s for s in domain.informable if s != domain.entity_slot]
    chosen = list(rng.choice(slots, size=min(k, len(slots)), replace=False))
    items = [Item(s, _value(domain, s, rng, dontcare)) for s in chosen]
    if entity and domain.entity_slot and rng.random() < 0.5:
        items.append(Item(domain.entity_slot, _value(domain, domain.entity_slot, rng, dontcare)))
    return items


def sample_system_acts(domain, rng: np.random.Generator, n: int) -> list[str]:
    """n random system acts of every type, with values from the domain (and some 'dontcare')."""
    attrs = [s for s in domain.requestable if s not in domain.informable and s != "name"]
    out = ["hello()", "bye()", "reqmore()", "repeat()", "null()"]
    for _ in range(n):
        kind = ["request", "confreq", "confirm", "select", "offer", "answer", "nomatch", "multi"][int(rng.integers(8))]
        req = list(domain.system_requestable)
        if kind == "request":
            out.append(str(Act("request", (Item(str(rng.choice(req))),))))
        elif kind == "confreq":
            out.append(str(Act("confreq", tuple(_constraints(domain, rng, 2, 0.2)) + (Item(str(rng.choice(req))),))))
        elif kind == "confirm":
            out.append(str(Act("confirm", tuple(_constraints(domain, rng, int(rng.integers(1, 3)), 0.3)))))
        elif kind == "select":
            slot = str(rng.choice([s for s in domain.informable if len(domain.values(s)) > 1]))
            a, b = rng.choice(domain.values(slot), size=2, replace=False)
            out.append(str(Act("select", (Item(slot, str(a)), Item(slot, str(b))))))
        elif kind in ("offer", "answer"):
            venue = domain.db.venues[int(rng.integers(len(domain.db)))]
            if kind == "offer":
                items = [Item(s, v) for s, v in venue.items() if s in domain.informable and rng.random() < 0.7]
            else:
                picked = rng.choice(attrs, size=int(rng.integers(1, 4)), replace=False)
                items = [Item(str(s), " ".join(make_value_safe(venue.get(str(s), "none")).split()) or "none") for s in picked]
            out.append(str(Act("inform", (Item("name", venue["name"]),) + tuple(items))))
        elif kind == "nomatch":
            out.append(str(Act("inform", (Item("name", "none"),) + tuple(_constraints(domain, rng, 2, 0.2)))))
        else:
            out.append(f"inform(name={domain.db.venues[0]['name']})|reqmore()")
    return out


def sample_user_acts(domain, rng: np.random.Generator, n: int, valued_reqalts: bool = True) -> list[str]:
    """n random user acts of every type; negate/deny/confirm/reqalts carry one slot, as the simulated user's do."""
    simple = ["hello()", "bye()", "thankyou()", "repeat()", "affirm()", "negate()", "reqalts()", "null()", "ack()",
              "reqmore()"]
    requestable = [s for s in domain.requestable if s != domain.entity_slot]
    out = []
    for _ in range(n):
        kind = ["inform", "inform", "request", "confirm", "negate", "deny", "reqalts", "simple", "multi"][int(rng.integers(9))]
        if kind == "inform":
            out.append(str(Act("inform", tuple(_constraints(domain, rng, int(rng.integers(1, 3)), 0.15)))))
        elif kind == "request":
            out.append(f"request({rng.choice(requestable)})")
        elif kind == "reqalts" and not valued_reqalts:
            out.append("reqalts()")
        elif kind in ("confirm", "negate", "deny", "reqalts"):
            out.append(str(Act(kind, tuple(_constraints(domain, rng, 1, entity=False)))))
        elif kind == "simple":
            out.append(simple[int(rng.integers(len(simple)))])
        else:
            a = str(Act("inform", tuple(_constraints(domain, rng, 1))))
            out.append(f"{a}|request({rng.choice(requestable)})")
    return out
