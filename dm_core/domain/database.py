"""The venue database with bitset indexes, so that a query by constraints costs a few AND operations."""

from __future__ import annotations

from typing import Iterable, Mapping, Sequence

DONTCARE = "dontcare"


class VenueDB:
    """Venues (dicts of attribute -> value; a missing attribute is absent) indexed per (slot, value).

    A query is a conjunction: ``constraints`` maps slot -> value (``dontcare`` matches anything) and
    ``excluded`` maps slot -> values the venue must not have. Results keep database order.
    """

    def __init__(self, venues: Sequence[Mapping[str, str]], index_slots: Iterable[str]) -> None:
        self.venues: list[dict[str, str]] = [dict(v) for v in venues]
        self._all = (1 << len(self.venues)) - 1
        self._index: dict[str, dict[str, int]] = {}
        for slot in index_slots:
            table: dict[str, int] = {}
            for i, v in enumerate(self.venues):
                if slot in v:
                    table[v[slot]] = table.get(v[slot], 0) | (1 << i)
            self._index[slot] = table
        self._by_name = {v["name"]: i for i, v in enumerate(self.venues) if "name" in v}

    def __len__(self) -> int:
        return len(self.venues)

    def mask(self, constraints: Mapping[str, str] = {}, excluded: Mapping[str, Iterable[str]] = {}) -> int:
        """Bitset of the venues that meet every constraint and have none of the excluded values."""
        m = self._all
        for slot, value in constraints.items():
            if value == DONTCARE or value is None:
                continue
            m &= self._index.get(slot, {}).get(value, 0)
            if not m:
                return 0
        for slot, values in excluded.items():
            table = self._index.get(slot, {})
            for value in values:
                if value != DONTCARE:
                    m &= ~table.get(value, 0)
        return m

    def count(self, constraints: Mapping[str, str] = {}, excluded: Mapping[str, Iterable[str]] = {}) -> int:
        return self.mask(constraints, excluded).bit_count()

    def indices(self, mask: int) -> list[int]:
        out = []
        while mask:
            low = mask & -mask
            out.append(low.bit_length() - 1)
            mask ^= low
        return out

    def query(self, constraints: Mapping[str, str] = {}, excluded: Mapping[str, Iterable[str]] = {}) -> list[dict[str, str]]:
        """The matching venues, in database order."""
        return [self.venues[i] for i in self.indices(self.mask(constraints, excluded))]

    def by_name(self, name: str) -> dict[str, str] | None:
        i = self._by_name.get(name)
        return None if i is None else self.venues[i]

    def value_counts(self, slot: str, mask: int | None = None) -> dict[str, int]:
        """How many venues (within ``mask``) have each value of ``slot``."""
        mask = self._all if mask is None else mask
        return {v: (m & mask).bit_count() for v, m in self._index.get(slot, {}).items() if m & mask}

    @staticmethod
    def matches(venue: Mapping[str, str], constraints: Mapping[str, str]) -> bool:
        """Whether one venue meets the constraints (``dontcare`` matches anything)."""
        return all(v == DONTCARE or venue.get(s) == v for s, v in constraints.items())
