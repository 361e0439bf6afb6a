"""User profiles: patience, verbosity and appraisal weights, loaded from ``data/profiles.json``."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from dm_core.simulation.named import load_named, resolve_named

DATA_DIR = Path(__file__).resolve().parent / "data"
PROFILES_FILE = DATA_DIR / "profiles.json"


@dataclass(frozen=True)
class UserProfile:
    """How one kind of user behaves and judges.

    ``patience``: useless system acts tolerated before hanging up; ``acts_per_turn``: probabilities of
    popping 1, 2, 3... acts from the agenda; ``cue_weights``: cue name -> weight overriding ``cues.json``;
    ``long_dialogue_after``: turns after which the ``long_dialogue`` cue fires.
    """

    name: str
    patience: int = 5
    acts_per_turn: tuple[float, ...] = (0.6, 0.3, 0.1)
    cue_weights: Mapping[str, float] = field(default_factory=dict)
    long_dialogue_after: int = 6
    description: str = ""

    def __post_init__(self) -> None:
        p = tuple(float(x) for x in self.acts_per_turn)
        if not p or min(p) < 0 or abs(sum(p) - 1.0) > 1e-6:
            raise ValueError(f"profile {self.name!r}: acts_per_turn must be probabilities summing to 1")
        if self.patience < 0:
            raise ValueError(f"profile {self.name!r}: patience must be >= 0")
        object.__setattr__(self, "acts_per_turn", p)
        object.__setattr__(self, "cue_weights", dict(self.cue_weights))

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "patience": self.patience, "acts_per_turn": list(self.acts_per_turn),
                "cue_weights": dict(self.cue_weights), "long_dialogue_after": self.long_dialogue_after,
                "description": self.description}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], name: str | None = None) -> "UserProfile":
        return cls(name=name or d["name"], patience=int(d.get("patience", 5)),
                   acts_per_turn=tuple(d.get("acts_per_turn", (0.6, 0.3, 0.1))),
                   cue_weights=dict(d.get("cue_weights", {})),
                   long_dialogue_after=int(d.get("long_dialogue_after", 6)), description=d.get("description", ""))


def load_profiles(path: str | Path | None = None) -> dict[str, UserProfile]:
    """All profiles of a profiles file (the shipped one by default), by name."""
    return load_named(path or PROFILES_FILE, UserProfile)


def get_profile(profile: "str | UserProfile | Mapping[str, Any]") -> UserProfile:
    """A profile from its shipped name, a dict, or as is."""
    return resolve_named(profile, UserProfile, load_profiles, "user profile")
