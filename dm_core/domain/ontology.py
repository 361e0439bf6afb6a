"""The domain object every part of the manager works from: slots, values, requestables and the DB."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping

from dm_core.domain.database import DONTCARE, VenueDB


@dataclass
class Domain:
    """A slot-filling information domain.

    ``entity_slot`` names the slot that picks the kind of venue (``type`` in TownInfo); it is None for
    domains with one kind of entity (CamRestaurants), whose kind is ``entity_types[0]``.
    ``slots_by_type`` lists, per kind, the informable slots that apply to it (the entity slot excluded).
    """

    name: str
    informable: dict[str, tuple[str, ...]]
    requestable: tuple[str, ...]
    system_requestable: tuple[str, ...]
    db: VenueDB
    entity_slot: str | None = None
    entity_types: tuple[str, ...] = ("venue",)
    slots_by_type: dict[str, tuple[str, ...]] = field(default_factory=dict)
    slot_labels: dict[str, str] = field(default_factory=dict)
    synonyms: dict[str, Any] = field(default_factory=dict)
    description: str = ""
    source: str = ""

    @property
    def key(self) -> str:
        """The lower-case name used on the command line and in configs."""
        return self.name.lower()

    @property
    def constraint_slots(self) -> tuple[str, ...]:
        """Every informable slot, the entity slot first."""
        return tuple(self.informable)

    def slots_for(self, entity_type: str | None) -> tuple[str, ...]:
        """The informable slots (entity slot excluded) that apply to a kind of venue; all if unknown."""
        if entity_type is None or entity_type == DONTCARE or entity_type not in self.slots_by_type:
            return tuple(s for s in self.informable if s != self.entity_slot)
        return self.slots_by_type[entity_type]

    def is_value(self, slot: str, value: str) -> bool:
        return value == DONTCARE or value in self.informable.get(slot, ())

    def values(self, slot: str) -> tuple[str, ...]:
        return self.informable.get(slot, ())

    def label(self, slot: str) -> str:
        return self.slot_labels.get(slot, slot.replace("_", " "))

    def entity_type_of(self, constraints: Mapping[str, str]) -> str | None:
        """The kind of venue a set of constraints is about (the only kind for single-kind domains)."""
        if self.entity_slot is None:
            return self.entity_types[0]
        value = constraints.get(self.entity_slot)
        return None if value in (None, DONTCARE) else value

    def summary(self) -> dict[str, Any]:
        return {"name": self.name, "venues": len(self.db), "entity_slot": self.entity_slot,
                "entity_types": list(self.entity_types),
                "informable": {s: len(v) for s, v in self.informable.items()},
                "requestable": list(self.requestable)}
