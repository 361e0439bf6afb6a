"""Named simulated users: the behaviour knobs of the agenda user, loaded from ``data/users.json``.

A profile (``profiles.py``) says how a user judges and how patient it is; a behaviour says how it talks:
how it checks an offer, whether it thanks mid-dialogue, over-answers, asks about venues, changes its mind,
which negation form it uses, what spends its patience and how it leaves. docs/simulation.md gives each
knob's source.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Mapping

from dm_core.simulation.named import load_named, resolve_named

DATA_DIR = Path(__file__).resolve().parent / "data"
USERS_FILE = DATA_DIR / "users.json"
DEFAULT_USER = "socialdm"

OFFER_CHECKS = ("database", "stated")
NEGATIONS = ("negate", "deny", "inform_not")
PATIENCE_ON = ("wasted", "repeats")


@dataclass(frozen=True)
class UserBehaviour:
    """The behaviour knobs of one named simulated user.

    ``offer_check``: an offer is judged by the venue's database attributes ("database") or only by what the
    act states ("stated"); ``p_thank_mid``: after a useful inform with requests still open, say thankyou()
    or ack() (half each); ``acts_per_turn``: probabilities of 1, 2, 3... acts a turn, replacing the
    profile's when set; ``p_confirm_venue``: after an offer that leaves a constraint unstated, ask
    ``confirm(name=X, s=v)``; ``p_overanswer``: an answer to a request also gives every untold constraint;
    ``negation``: a wrong value is corrected as ``negate(s=v)``, ``deny(s=wrong,s=v)`` or
    ``inform(s!=wrong,s=v)``; ``p_reqalts_after_offer`` / ``p_goal_change``: at the first acceptable
    offer, ask for another venue, or change one constraint to another value that has a venue and say so;
    ``patience_on``: what spends patience, every wasted system turn ("wasted") or only a system act
    repeated word for word ("repeats"); ``hangs_up``: out of patience, the user hangs up (the line drops,
    heard for certain) instead of saying bye() through the channel.
    """

    name: str
    offer_check: str = "database"
    p_thank_mid: float = 0.0
    acts_per_turn: tuple[float, ...] | None = None
    p_confirm_venue: float = 0.0
    p_overanswer: float = 0.0
    negation: str = "negate"
    p_reqalts_after_offer: float = 0.0
    p_goal_change: float = 0.0
    patience_on: str = "wasted"
    hangs_up: bool = False
    description: str = ""
    sources: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for knob, allowed in (("offer_check", OFFER_CHECKS), ("negation", NEGATIONS), ("patience_on", PATIENCE_ON)):
            if getattr(self, knob) not in allowed:
                raise ValueError(f"user {self.name!r}: {knob} must be one of {allowed}")
        for knob in ("p_thank_mid", "p_confirm_venue", "p_overanswer", "p_reqalts_after_offer", "p_goal_change"):
            if not 0.0 <= getattr(self, knob) <= 1.0:
                raise ValueError(f"user {self.name!r}: {knob} must be a probability")
        if self.p_reqalts_after_offer + self.p_goal_change > 1.0:
            raise ValueError(f"user {self.name!r}: p_reqalts_after_offer + p_goal_change must be at most 1")
        if self.acts_per_turn is not None:
            p = tuple(float(x) for x in self.acts_per_turn)
            if not p or min(p) < 0 or abs(sum(p) - 1.0) > 1e-6:
                raise ValueError(f"user {self.name!r}: acts_per_turn must be probabilities summing to 1")
            object.__setattr__(self, "acts_per_turn", p)
        object.__setattr__(self, "sources", dict(self.sources))

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["acts_per_turn"] = list(self.acts_per_turn) if self.acts_per_turn is not None else None
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], name: str | None = None) -> "UserBehaviour":
        d = dict(d)
        d["name"] = name or d["name"]
        if d.get("acts_per_turn") is not None:
            d["acts_per_turn"] = tuple(d["acts_per_turn"])
        return cls(**d)


def load_users(path: str | Path | None = None) -> dict[str, UserBehaviour]:
    """Every named user of a users file (the shipped one by default)."""
    return load_named(path or USERS_FILE, UserBehaviour)


def get_user(user: "str | UserBehaviour | Mapping[str, Any] | None") -> UserBehaviour:
    """A behaviour from its shipped name (None: today's user, ``socialdm``), a dict, or as is."""
    return resolve_named(DEFAULT_USER if user is None else user, UserBehaviour, load_users, "simulated user")
