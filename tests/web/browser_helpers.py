"""Helpers for the browser tests: screenshots at two widths and a scripted participant for TownInfo scenarios."""

from __future__ import annotations

from pathlib import Path

from dm_core.acts import parse

PHONE = {"width": 375, "height": 740}
LAPTOP = {"width": 1280, "height": 800}

REQUEST_WORDS = {"phone": "phone number", "addr": "address", "postcode": "postcode", "price": "price",
                 "area": "area", "food": "type of food", "pricerange": "price range", "name": "name"}


def screenshots(page, folder: Path, name: str) -> list[Path]:
    """Save the page at phone (375 px) and laptop (1280 px) widths; leave it at laptop width."""
    paths = []
    for label, size in (("375", PHONE), ("1280", LAPTOP)):
        page.set_viewport_size(size)
        page.wait_for_timeout(200)
        path = folder / f"{name}-{label}.png"
        page.screenshot(path=str(path), full_page=True)
        paths.append(path)
    return paths


def phrase(slot: str, value: str) -> str:
    """A plain-English phrase for one constraint, as a participant would say it."""
    if slot == "area":
        return "in the centre" if value == "central" else f"in the {value}"
    if slot == "near":
        return f"near the {value}"
    if slot == "music":
        return f"that plays {value} music"
    if slot == "drinks":
        return f"that serves {value}"
    if slot == "stars":
        return f"with {value} stars"
    if slot == "hasparking":
        return "with parking" if value == "yes" else "without parking"
    if slot == "pricerange":
        return "moderately priced" if value == "moderate" else value
    return value


def describe(constraints: dict[str, str]) -> str:
    """The whole goal in one sentence: 'I'm looking for a cheap chinese restaurant in the north'."""
    front = [phrase(s, constraints[s]) for s in ("pricerange", "food") if s in constraints]
    noun = constraints.get("type", "place")
    back = [phrase(s, v) for s, v in constraints.items() if s not in ("pricerange", "food", "type")]
    return " ".join(["I'm looking for a", *front, noun, *back])


class ScriptedUser:
    """Answers the system's acts sensibly for one scenario: gives constraints, asks for the requested slots."""

    def __init__(self, constraints: dict[str, str], requests: list[str]):
        self.constraints = dict(constraints)
        self.requests = list(requests)
        self.offered: str | None = None
        self.told: set[str] = set()
        self.said_bye = False

    def first(self) -> str:
        return describe(self.constraints)

    def reply(self, system_act: str) -> str:
        acts = parse(system_act)
        for act in acts:
            if act.type == "inform":
                name = act.value_of("name")
                if name and name != "none":
                    if name != self.offered:
                        self.told = set()
                    self.offered = name
                    self.told |= {slot for slot, _ in act.pairs()}
        for act in acts:
            if act.type == "confirm":
                for slot, value in act.pairs():
                    want = self.constraints.get(slot)
                    if want is None:
                        return "I don't mind"
                    return "yes" if want == value else f"no, {phrase(slot, want)}"
            if act.type in ("request", "confreq"):
                for slot in act.bare_slots():
                    if slot in self.constraints:
                        return phrase(slot, self.constraints[slot])
                    return "I don't mind"
            if act.type == "select":
                slot = act.pairs()[0][0] if act.pairs() else None
                if slot in self.constraints:
                    return phrase(slot, self.constraints[slot])
                return "I don't mind"
        if self.offered:
            missing = [r for r in self.requests if r not in self.told]
            if missing:
                return f"what is the {REQUEST_WORDS.get(missing[0], missing[0])}?"
            self.said_bye = True
            return "thank you, goodbye"
        return describe(self.constraints)
