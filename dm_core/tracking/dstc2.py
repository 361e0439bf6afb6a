"""Calls in the format of the second Dialog State Tracking Challenge (DSTC2), read into our act strings.

A call is a folder with ``log.json`` (per turn the system's dialog acts and the live ASR and SLU N-best)
and ``label.json`` (per turn the transcription, the goal labels and the requested slots); a file list
names the folders, relative to the data root (Henderson, Thomson & Williams, SIGDIAL 2014).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

from dm_core.acts import Act, Item, format as format_acts, make_value_safe

GOAL_SLOTS = ("food", "area", "pricerange", "name")
_NO_VENUE = "none"
_VALUED = ("inform", "deny", "confirm")


@dataclass(frozen=True)
class Turn:
    """One exchange: the system act the user answered, what the user said, and the turn's labels
    (``user_label``: the labelled user act)."""

    system_act: str
    asr: tuple[tuple[str, float], ...]
    slu: tuple[tuple[str, float], ...]
    transcription: str
    goal: dict[str, str] = field(default_factory=dict)
    requested: tuple[str, ...] = ()
    user_label: str = "null()"


@dataclass(frozen=True)
class Call:
    session_id: str
    turns: tuple[Turn, ...]


def _value(v: object) -> str:
    return make_value_safe(str(v)) or _NO_VENUE


def system_act(dialog_acts: list[dict]) -> str:
    """DSTC2 system dialog acts as one of our system act strings (an offer and its informs become one)."""
    out: list[Act] = []
    offer = next((_value(v) for a in dialog_acts if a["act"] == "offer" for s, v in a["slots"] if s == "name"), None)
    informs = [Item(s, _value(v)) for a in dialog_acts if a["act"] == "inform" for s, v in a["slots"] if s != "name"]
    if offer is not None:
        out.append(Act("inform", (Item("name", offer),) + tuple(informs)))
    elif informs:
        out.append(Act("inform", tuple(informs)))
    selects: list[Item] = []
    for a in dialog_acts:
        kind, slots = a["act"], a["slots"]
        if kind == "welcomemsg":
            out.append(Act("hello"))
        elif kind == "request":
            out.append(Act("request", tuple(Item(_value(v)) for s, v in slots if s == "slot")))
        elif kind == "expl-conf":
            out.append(Act("confirm", tuple(Item(s, _value(v)) for s, v in slots)))
        elif kind in ("canthelp", "canthelp.exception"):
            out.append(Act("inform", (Item("name", _NO_VENUE),) + tuple(Item(s, _value(v)) for s, v in slots
                                                                          if s != "name")))
        elif kind == "select":
            selects += [Item(s, _value(v)) for s, v in slots]
        elif kind in ("reqmore", "repeat", "bye"):
            out.append(Act(kind))
    if selects:
        out.append(Act("select", tuple(selects)))
    return format_acts(out) if out else ""


def user_act(slu_hyp: list[dict], asked: tuple[str, ...] = ()) -> str:
    """One DSTC2 SLU hypothesis as a user act string; ``this=dontcare`` goes to the slot just asked."""
    out: list[Act] = []
    for a in slu_hyp:
        kind, slots = a["act"], a["slots"]
        if kind == "request":
            out.append(Act("request", tuple(Item(_value(v)) for _, v in slots)))
            continue
        items: list[Item] = []
        for s, v in slots:
            items += [Item(x, _value(v)) for x in asked[:1]] if s == "this" else [Item(s, _value(v))]
        if kind in _VALUED and not items:
            continue
        out.append(Act("null" if kind == "restart" else kind, tuple(items)))
    return format_acts(out) if out else "null()"


def _asked(dialog_acts: list[dict]) -> tuple[str, ...]:
    return tuple(_value(v) for a in dialog_acts if a["act"] == "request" for s, v in a["slots"] if s == "slot")


def read_call(folder: Path) -> Call:
    """One call folder (log.json, and label.json when present) as a Call."""
    log = json.loads((folder / "log.json").read_text())
    label_file = folder / "label.json"
    labels = json.loads(label_file.read_text())["turns"] if label_file.exists() else [{}] * len(log["turns"])
    turns = []
    for t, lab in zip(log["turns"], labels):
        acts = t["output"]["dialog-acts"]
        live = t["input"]["live"]
        asr = tuple((h["asr-hyp"], math.exp(float(h["score"]))) for h in live.get("asr-hyps", []))
        slu = tuple((user_act(h["slu-hyp"], _asked(acts)), float(h["score"])) for h in live.get("slu-hyps", []))
        goal = {s: _value(v) for s, v in lab.get("goal-labels", {}).items() if s in GOAL_SLOTS}
        semantics = lab.get("semantics", {}).get("json", [])
        turns.append(Turn(system_act(acts), asr, slu, str(lab.get("transcription", "")), goal,
                          tuple(lab.get("requested-slots", ())), user_act(semantics, _asked(acts))))
    return Call(str(log.get("session-id", folder.name)), tuple(turns))


def read_calls(root: Path, flist: Path | None = None, limit: int | None = None) -> list[Call]:
    """The calls listed in ``flist`` (default: the one ``*.flist`` in root), relative to root."""
    root = Path(root)
    if flist is None:
        found = sorted(root.glob("*.flist"))
        if len(found) != 1:
            raise ValueError(f"{root}: expected one .flist file, found {len(found)}")
        flist = found[0]
    names = [line.strip() for line in Path(flist).read_text().splitlines() if line.strip()]
    return [read_call(root / n) for n in names[:limit]]
