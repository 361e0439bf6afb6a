"""Replay recorded calls through our NLU and the HIS belief; one tracker output per user turn.

The user's N-best is the live ASR N-best parsed by our NLU (``source="asr"``), the human transcription
parsed by it (``"transcription"``), or the call's own SLU N-best (``"slu"``). An output holds the
marginal of every goal slot (an open slot is "no value yet"), the joint goals best first, and the
probability that each slot was requested in this turn.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable

from dm_core.belief import BeliefConfig, HISBelief
from dm_core.belief.acts_info import read_user_act
from dm_core.domain import Domain
from dm_core.nlu import Parser
from dm_core.tracking.dstc2 import Call, Turn

SOURCES = ("asr", "transcription", "slu")
TRACKED = ("food", "area", "pricerange")


@dataclass(frozen=True)
class TurnOutput:
    """What the tracker believes after one user turn."""

    slots: dict[str, dict[str, float]]
    joint: list[tuple[dict[str, str], float]]
    requested: dict[str, float]


def user_nbest(turn: Turn, source: str, parser: Parser, asr_power: float = 1.0) -> list[tuple[str, float]]:
    """The user-act N-best of one turn from the chosen source (ASR scores raised to ``asr_power``)."""
    if source == "slu":
        return [(a, s) for a, s in turn.slu if s > 0] or [("null()", 1.0)]
    context = turn.system_act or None
    if source == "transcription":
        return parser.parse(turn.transcription, context=context)
    if source != "asr":
        raise ValueError(f"unknown source {source!r}: one of {SOURCES}")
    hyps = [(text, score ** asr_power) for text, score in turn.asr]
    return parser.parse_nbest(hyps, context=context) if hyps else [("null()", 1.0)]


def describe(belief: HISBelief, slots: Iterable[str] = TRACKED, top: int = 10) -> TurnOutput:
    """The belief as a tracker output: per-slot marginals, the best joint goals, this turn's requests."""
    slots = tuple(slots)
    marg: dict[str, dict[str, float]] = {s: {} for s in slots}
    joint: dict[tuple[tuple[str, str], ...], float] = {}
    for goal, _, p in belief.partitions():
        key = tuple((s, goal[s]) for s in slots if s in goal)
        joint[key] = joint.get(key, 0.0) + p
        for s, v in key:
            marg[s][v] = marg[s].get(v, 0.0) + p
    best = sorted(joint.items(), key=lambda kv: -kv[1])[:top]
    return TurnOutput(marg, [(dict(k), p) for k, p in best], dict(belief.turn_requests))


def track_call(call: Call, domain: Domain, parser: Parser, source: str = "asr",
               config: BeliefConfig | None = None, asr_power: float = 1.0) -> list[TurnOutput]:
    """Replay one call turn by turn; one output per turn."""
    belief = HISBelief(domain, config)
    out = []
    for turn in call.turns:
        nbest = user_nbest(turn, source, parser, asr_power)
        belief.update(turn.system_act or None, nbest)
        out.append(describe(belief))
    return out


def track_focus(call: Call) -> list[TurnOutput]:
    """DSTC2's rule-based "focus" baseline on the call's own SLU N-best: per slot, the turn's mass q(v) of
    hypotheses informing slot=v moves the belief as b'(v) = (1 - sum q) b(v) + q(v); the joint goal is the
    most probable value (or no value) of every slot, scored by the product of their probabilities."""
    belief: dict[str, dict[str, float]] = {s: {} for s in TRACKED}
    out = []
    for turn in call.turns:
        mass: dict[str, dict[str, float]] = {s: {} for s in TRACKED}
        requested: dict[str, float] = {}
        for act, score in turn.slu:
            user = read_user_act(act)
            for slot, value in dict(user.informs).items():
                if slot in mass:
                    mass[slot][value] = mass[slot].get(value, 0.0) + score
            for slot in user.requests:
                requested[slot] = requested.get(slot, 0.0) + score
        joint, p_joint = {}, 1.0
        for s in TRACKED:
            q = mass[s]
            keep = max(0.0, 1.0 - sum(q.values()))
            b = {v: keep * p for v, p in belief[s].items()}
            for v, p in q.items():
                b[v] = b.get(v, 0.0) + p
            belief[s] = b
            best = max(b, key=b.__getitem__, default=None)
            none = max(0.0, 1.0 - sum(b.values()))
            if best is not None and b[best] > none:
                joint[s] = best
                p_joint *= b[best]
            else:
                p_joint *= none
        out.append(TurnOutput({s: dict(b) for s, b in belief.items()}, [(joint, p_joint)], requested))
    return out
