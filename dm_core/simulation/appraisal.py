"""Simulated appraisals: rule-based cues against the user's true goal, summed into a polarized, noisy rating.

ψ_t = Σ_k polarity_k · w_k · c_k(t) over the cue table (``data/cues.json``, weights overridable per profile);
the rating is sign(ψ_t) ∈ {−1, 0, +1}. ``cues`` keeps both polarities, or only the positive or negative cues
(the SOCIAL, SOCIAL-POS and SOCIAL-NEG configurations). The noise forms (``AppraisalConfig``; docs/simulation.md):

- ``disagree``: on that share of turns the rating judges the system's style (the user's taste for kinds of
  system move, ``Taste``), not task progress;
- ``p_flip``: the polarity is flipped;
- missing ratings: a rating is given only with probability ``coverage`` (``coverage_neg`` for replies the
  user judges bad, when set: missing not at random); unrated turns give 0;
- ``delay``: with that probability a rating is given one turn late, credited to the next system turn.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from dm_core.acts import Act
from dm_core.domain import DONTCARE, Domain, VenueDB
from dm_core.simulation.goal import NONE_VENUE, attr, norm, venue_named

CUES_FILE = Path(__file__).resolve().parent / "data" / "cues.json"
_POLARITY_SETS = {"all": (1, -1), "both": (1, -1), "positive": (1,), "pos": (1,), "negative": (-1,), "neg": (-1,)}


@dataclass(frozen=True)
class Cue:
    """One row of the cue table: a detector name, its polarity (+1/−1) and its weight."""

    name: str
    polarity: int
    weight: float
    description: str = ""


NOISE_KEYS = ("p_flip", "coverage", "coverage_neg", "delay", "disagree")  # the noise forms' knobs, all in [0, 1]


def noise_params(params: Mapping[str, Any]) -> dict[str, Any]:
    """The noise-form keys ``params`` sets (None counts as unset), as ``AppraisalConfig`` keywords."""
    return {k: params[k] for k in NOISE_KEYS if params.get(k) is not None}


def _probability(name: str, value: Any) -> None:
    """Refuse anything but a real number in [0, 1] (a bool, a string or NaN included)."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) \
            or not 0.0 <= float(value) <= 1.0:
        raise ValueError(f"appraisal {name} must be a number in [0, 1], not {value!r}")


@dataclass
class AppraisalConfig:
    """Appraisal filtering and noise (module docstring): ``cues`` ("all", "positive"/"pos", "negative"/"neg"),
    an optional cue table file, and the noise forms ``p_flip``, ``coverage`` (the share of replies rated; the
    missing ratings), ``coverage_neg`` (the share of replies judged bad that are rated; None: ``coverage``),
    ``delay`` (the probability a rating comes one turn late) and ``disagree`` (the share of ratings that judge
    the system's style instead of the task). The defaults are the noiseless oracle."""

    p_flip: float = 0.0
    coverage: float = 1.0
    cues: str = "all"
    cue_file: str | None = None
    delay: float = 0.0
    disagree: float = 0.0
    coverage_neg: float | None = None

    def __post_init__(self) -> None:
        if self.cues not in _POLARITY_SETS:
            raise ValueError(f"cues must be one of {sorted(_POLARITY_SETS)}, not {self.cues!r}")
        for name in NOISE_KEYS:
            if name != "coverage_neg" or self.coverage_neg is not None:
                _probability(name, getattr(self, name))


@dataclass(frozen=True)
class CueContext:
    """What the cues are computed against: the user's state just before the system act is taken in."""

    domain: Domain
    constraints: Mapping[str, str]
    requests: Sequence[str]
    answered: Mapping[str, str] = field(default_factory=dict)
    told: frozenset[str] = frozenset()
    grounded: frozenset[str] = frozenset()
    focus: str | None = None
    rejected: frozenset[str] = frozenset()
    done: bool = False
    heard_correctly: bool = True
    last_system_act: str | None = None
    turn: int = 1
    long_after: int = 6

    def true_value(self, slot: str) -> str:
        return self.constraints.get(slot, DONTCARE)

    def meets(self, venue: Mapping[str, str] | None) -> bool:
        return venue is not None and VenueDB.matches(venue, self.constraints)


def _offers(acts: Sequence[Act]) -> list[tuple[Act, str]]:
    out = []
    for a in acts:
        name = a.value_of("name") if a.type == "inform" else None
        if name is not None and norm(name) != NONE_VENUE:
            out.append((a, norm(name)))
    return out


def _about(acts: Sequence[Act], ctx: CueContext) -> list[tuple[Act, str, dict | None]]:
    """Informs about a venue (named, or the one in focus), with the venue."""
    out = []
    for a in acts:
        if a.type != "inform":
            continue
        name = a.value_of("name")
        if name is None:
            if ctx.focus is not None:
                out.append((a, ctx.focus, venue_named(ctx.domain, ctx.focus)))
        elif norm(name) != NONE_VENUE:
            out.append((a, norm(name), venue_named(ctx.domain, name)))
    return out


def _confirmed(acts: Sequence[Act]) -> list[tuple[str, str]]:
    return [(s, v) for a in acts if a.type in ("confirm", "confreq") for s, v in a.pairs() if s != "name"]


def cue_redundant_request(acts: Sequence[Act], text: str, ctx: CueContext) -> float:
    asked = [s for a in acts if a.type in ("request", "confreq") for s in a.bare_slots()]
    asked += [s for a in acts if a.type == "confirm" for s, _ in a.pairs()]
    return float(any(s in ctx.told and s in ctx.grounded for s in asked))


def cue_wrong_info(acts: Sequence[Act], text: str, ctx: CueContext) -> float:
    for a, _, venue in _about(acts, ctx):
        if a.value_of("name") is not None and not ctx.meets(venue):
            return 1.0
        if venue is not None and any(attr(venue, s) not in (None, norm(v)) for s, v in a.pairs() if s != "name"):
            return 1.0
    for a in acts:
        name = a.value_of("name") if a.type == "inform" else None
        if name is not None and norm(name) == NONE_VENUE:
            agrees = all(norm(v) == ctx.true_value(s) for s, v in a.pairs() if s != "name")
            if agrees and any(norm(v["name"]) not in ctx.rejected for v in ctx.domain.db.query(ctx.constraints)):
                return 1.0
    return 0.0


def cue_repetition(acts: Sequence[Act], text: str, ctx: CueContext) -> float:
    repeated = text == ctx.last_system_act or any(a.type == "repeat" for a in acts)
    return float(repeated and ctx.heard_correctly)


def cue_early_bye(acts: Sequence[Act], text: str, ctx: CueContext) -> float:
    return float(any(a.type == "bye" for a in acts) and not ctx.done)


def cue_good_offer(acts: Sequence[Act], text: str, ctx: CueContext) -> float:
    return float(any(name != ctx.focus and ctx.meets(venue_named(ctx.domain, name)) for _, name in _offers(acts)))


def cue_gave_requested(acts: Sequence[Act], text: str, ctx: CueContext) -> float:
    for a, name, venue in _about(acts, ctx):
        if not ctx.meets(venue):
            continue
        pending = [r for r in ctx.requests if name != ctx.focus or r not in ctx.answered]
        if any(s in pending and attr(venue, s) == norm(v) for s, v in a.pairs()):
            return 1.0
    return 0.0


def cue_caught_error(acts: Sequence[Act], text: str, ctx: CueContext) -> float:
    return float(any(s in ctx.told and norm(v) != ctx.true_value(s) for s, v in _confirmed(acts)))


def cue_explicit_confirm(acts: Sequence[Act], text: str, ctx: CueContext) -> float:
    confirms = any(a.type in ("confirm", "confreq") for a in acts)
    return float(confirms and not cue_caught_error(acts, text, ctx))


def cue_confirm_told(acts: Sequence[Act], text: str, ctx: CueContext) -> float:
    return float(any(s in ctx.told for s, _ in _confirmed(acts)))


def cue_unchecked_offer(acts: Sequence[Act], text: str, ctx: CueContext) -> float:
    return float(bool(_offers(acts)) and any(s not in ctx.grounded for s in ctx.told if s in ctx.constraints))


def cue_long_dialogue(acts: Sequence[Act], text: str, ctx: CueContext) -> float:
    return float(ctx.turn > ctx.long_after)


Detector = Callable[[Sequence[Act], str, CueContext], float]
DETECTORS: dict[str, Detector] = {
    "redundant_request": cue_redundant_request,
    "wrong_info": cue_wrong_info,
    "repetition": cue_repetition,
    "early_bye": cue_early_bye,
    "good_offer": cue_good_offer,
    "gave_requested": cue_gave_requested,
    "caught_error": cue_caught_error,
    "explicit_confirm": cue_explicit_confirm,
    "long_dialogue": cue_long_dialogue,
    "confirm_told": cue_confirm_told,
    "unchecked_offer": cue_unchecked_offer,
}


def load_cues(path: str | Path | None = None) -> tuple[Cue, ...]:
    """The cue table of a cues file (the shipped default when None); every cue must have a detector."""
    raw = json.loads(Path(path or CUES_FILE).read_text())
    cues = []
    for row in raw["cues"]:
        if row["name"] not in DETECTORS:
            raise ValueError(f"cue {row['name']!r} has no detector; known: {sorted(DETECTORS)}")
        pol = {"+": 1, "-": -1, "1": 1, "-1": -1}[str(row["polarity"])]
        cues.append(Cue(row["name"], pol, float(row["weight"]), row.get("description", "")))
    return tuple(cues)


def detect(acts: Sequence[Act], text: str, ctx: CueContext, cues: Sequence[Cue]) -> dict[str, float]:
    """The value c_k of every cue in the table for one system act."""
    return {c.name: float(DETECTORS[c.name](acts, text, ctx)) for c in cues}


def psi(values: Mapping[str, float], cues: Sequence[Cue], weights: Mapping[str, float] | None = None,
        polarity: str = "all") -> float:
    """ψ = Σ polarity·weight·value over the cues kept by ``polarity``; ``weights`` override the table."""
    keep = _POLARITY_SETS[polarity]
    weights = weights or {}
    return float(sum(c.polarity * weights.get(c.name, c.weight) * values.get(c.name, 0.0)
                     for c in cues if c.polarity in keep))


def polarize(x: float, eps: float = 1e-9) -> int:
    return 1 if x > eps else (-1 if x < -eps else 0)


def add_noise(sign: int, config: AppraisalConfig, rng: np.random.Generator) -> int:
    """Flip the polarity with ``p_flip``; keep the rating only with probability ``coverage`` (``coverage_neg``
    when the user judged the reply bad, before any flip, and it is set). Always draws two numbers, so the
    stream does not depend on the ratings."""
    u_flip, u_cover = rng.random(2)
    keep = config.coverage if sign >= 0 or config.coverage_neg is None else config.coverage_neg
    if sign and u_flip < config.p_flip:
        sign = -sign
    return sign if u_cover < keep else 0


# -- partly task-disagreeing ratings: the user's taste for kinds of system move -----------------------------------

MOVES = ("hello", "request", "confreq", "confirm", "select", "offer", "inform", "reqmore", "bye", "repeat", "null")


def move_of(act: Act) -> str:
    """The kind of system move an act is: its act type, with an inform that names a venue called an offer."""
    return "offer" if act.type == "inform" and act.value_of("name") is not None else act.type


@dataclass(frozen=True)
class Taste:
    """One simulated user's liking (−1, 0 or +1) for each kind of system move, whatever it does for the task:
    e.g. a user who dislikes being asked to confirm, or likes being greeted. Best guess at the style part of
    real users' judgements (docs/simulation.md, "Partly task-disagreeing ratings")."""

    liking: Mapping[str, int]

    @classmethod
    def draw(cls, rng: np.random.Generator) -> "Taste":
        """A taste at random: each kind of move liked or disliked with probability 1/4 each, else indifferent (so
        that a taste rates about as many replies as the task cues do; docs/simulation.md)."""
        return cls({m: (-1, 0, 0, 1)[int(x)] for m, x in zip(MOVES, rng.integers(0, 4, size=len(MOVES)))})

    def rate(self, acts: Sequence[Act]) -> int:
        """The sign of the summed liking of the act's kinds of move (each counted once; unknown kinds 0)."""
        return polarize(sum(self.liking.get(m, 0) for m in dict.fromkeys(move_of(a) for a in acts)))


def keep_polarity(sign: int, polarity: str) -> int:
    """The rating when the user gives only the polarities ``polarity`` keeps (``cues``), else 0."""
    return sign if sign in _POLARITY_SETS[polarity] else 0
