"""User-goal partitions as arrays: per slot a fixed value or a set of excluded values, split on demand.

A partition is a set of user goals. For every informable slot it either fixes one value (``dontcare``
included) or leaves the slot open, minus a set of excluded values. Slots that do not apply to the
partition's entity type are never constrained. All partitions live in two arrays (``fixed``: P x S value
indices, -1 = open; ``excl``: P x W booleans, the excluded values of every slot side by side) so that the
belief update and the consistency checks are vectorised over partitions.
"""

from __future__ import annotations

from typing import Mapping

import numpy as np

from dm_core.domain import DONTCARE, Domain

OPEN = -1


class SlotSpace:
    """The slots and values of a domain as indices, with each slot's prior over its values and dontcare.

    Value ``i`` of slot ``s`` sits at column ``offsets[s] + i`` of the excluded-values array; the last
    index of every slot is ``dontcare``.
    """

    def __init__(self, domain: Domain, prior: str = "database", smoothing: float = 1.0,
                 dontcare_prior: float = 0.1) -> None:
        self.slots: tuple[str, ...] = tuple(domain.informable)
        self.slot_index = {s: i for i, s in enumerate(self.slots)}
        self.values: tuple[tuple[str, ...], ...] = tuple(tuple(domain.values(s)) + (DONTCARE,) for s in self.slots)
        self.value_index = [{v: i for i, v in enumerate(vals)} for vals in self.values]
        sizes = np.array([len(v) for v in self.values])
        self.offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
        self.width = int(self.offsets[-1])
        self.dontcare = sizes - 1
        self.prior = np.zeros(self.width)
        for s, slot in enumerate(self.slots):
            vals = self.values[s][:-1]
            if prior == "database":
                counts = domain.db.value_counts(slot)
                w = np.array([counts.get(v, 0) + smoothing for v in vals], dtype=float)
            else:
                w = np.ones(len(vals))
            lo = self.offsets[s]
            self.prior[lo:lo + len(vals)] = (1.0 - dontcare_prior) * w / w.sum()
            self.prior[lo + len(vals)] = dontcare_prior
        self.entity = self.slot_index.get(domain.entity_slot) if domain.entity_slot else None
        self.applies: np.ndarray | None = None
        if self.entity is not None:
            types = self.values[self.entity]
            common = set(self.slots)
            self.applies = np.zeros((len(types), len(self.slots)), dtype=bool)
            for t, name in enumerate(types[:-1]):
                own = set(domain.slots_by_type.get(name, self.slots)) | {domain.entity_slot}
                common &= own
                self.applies[t] = [s in own for s in self.slots]
            self.applies[-1] = [s in common for s in self.slots]

    def index(self, slot: str, value: str) -> int | None:
        """Value index of slot=value, or None if the slot is not informable or the value not in the ontology."""
        s = self.slot_index.get(slot)
        return None if s is None else self.value_index[s].get(value)

    def columns(self, s: int) -> slice:
        return slice(int(self.offsets[s]), int(self.offsets[s + 1]))


class PartitionSet:
    """The current partitions of the user-goal space (a proper partition: disjoint, covering every goal)."""

    def __init__(self, space: SlotSpace, fixed: np.ndarray | None = None, excl: np.ndarray | None = None) -> None:
        self.space = space
        n_slots = len(space.slots)
        self.fixed = np.full((1, n_slots), OPEN, dtype=np.int16) if fixed is None else fixed
        self.excl = np.zeros((1, space.width), dtype=bool) if excl is None else excl

    def __len__(self) -> int:
        return self.fixed.shape[0]

    def prior(self) -> np.ndarray:
        """Prior mass of every partition: the product over slots of the prior mass of its value set."""
        sp = self.space
        out = np.ones(len(self))
        for s in range(len(sp.slots)):
            f = self.fixed[:, s]
            cols = sp.columns(s)
            pri = sp.prior[cols]
            open_mass = (~self.excl[:, cols]) @ pri
            out *= np.where(f >= 0, pri[np.maximum(f, 0)], open_mass)
        return out

    def _slot_mass(self, s: int, rows: np.ndarray) -> np.ndarray:
        sp = self.space
        cols = sp.columns(s)
        pri = sp.prior[cols]
        f = self.fixed[rows, s]
        return np.where(f >= 0, pri[np.maximum(f, 0)], (~self.excl[rows][:, cols]) @ pri)

    def allowed_types(self, rows: np.ndarray | slice = slice(None)) -> np.ndarray:
        """Boolean (rows x types+dontcare): the entity types each partition still allows."""
        e = self.space.entity
        cols = self.space.columns(e)
        f = self.fixed[rows, e]
        allowed = ~self.excl[rows][:, cols]
        fixed_rows = f >= 0
        if fixed_rows.any():
            one_hot = np.zeros((int(fixed_rows.sum()), allowed.shape[1]), dtype=bool)
            one_hot[np.arange(one_hot.shape[0]), f[fixed_rows]] = True
            allowed[fixed_rows] = one_hot
        return allowed

    def applicable(self, s: int) -> np.ndarray:
        """Whether slot s applies to every goal of each partition (every entity type it allows has s)."""
        sp = self.space
        if sp.entity is None or s == sp.entity:
            return np.ones(len(self), dtype=bool)
        return ~np.any(self.allowed_types() & ~sp.applies[:, s], axis=1)

    def _split_rows(self, s: int, v: int, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Split the given partitions into slot s = v (appended) and a remainder that excludes v."""
        rows = np.flatnonzero(rows)
        if rows.size == 0:
            return rows, rows, np.zeros(0)
        sp = self.space
        total = self._slot_mass(s, rows)
        frac = np.divide(sp.prior[sp.offsets[s] + v], total, out=np.zeros(rows.size), where=total > 0)
        child_fixed = self.fixed[rows].copy()
        child_fixed[:, s] = v
        child_excl = self.excl[rows].copy()
        child_excl[:, sp.columns(s)] = False
        self.excl[rows, sp.offsets[s] + v] = True
        start = len(self)
        self.fixed = np.concatenate([self.fixed, child_fixed])
        self.excl = np.concatenate([self.excl, child_excl])
        return rows, np.arange(start, start + rows.size), np.minimum(frac, 1.0)

    def split(self, slot: str, value: str) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """Split every partition where slot is open and v not excluded into slot=v and the rest.

        Partitions that still mix entity types some of which lack the slot are first split on those types
        that have it. Returns the splits made, each (parents, children, fraction of the parent's mass that
        goes to the child, which is the child's share of the parent's prior).
        """
        sp = self.space
        s = sp.slot_index.get(slot)
        v = sp.index(slot, value)
        if s is None or v is None:
            return []
        ops = []
        col = sp.offsets[s] + v
        targets = (self.fixed[:, s] == OPEN) & ~self.excl[:, col]
        if not targets.any():
            return ops
        if sp.entity is not None and s != sp.entity:
            app = self.applicable(s)
            need = targets & ~app
            if need.any():
                e = sp.entity
                for t in np.flatnonzero(sp.applies[:-1, s]):
                    rows = need & (self.fixed[:, e] == OPEN) & ~self.excl[:, sp.offsets[e] + t]
                    need_len = len(self)
                    op = self._split_rows(e, int(t), rows)
                    if op[0].size:
                        ops.append(op)
                        need = np.concatenate([need, np.zeros(len(self) - need_len, dtype=bool)])
                targets = (self.fixed[:, s] == OPEN) & ~self.excl[:, col]
            targets &= self.applicable(s)
        op = self._split_rows(s, v, targets)
        if op[0].size:
            ops.append(op)
        return ops

    def has_value(self, s: int, v: int) -> np.ndarray:
        """Whether each partition fixes slot s to value v."""
        return self.fixed[:, s] == v

    def matches_venue(self, venue: Mapping[str, str]) -> np.ndarray:
        """Whether venue X meets every goal of each partition (dontcare and unconstrained slots agree)."""
        sp = self.space
        ok = np.ones(len(self), dtype=bool)
        for s, slot in enumerate(sp.slots):
            f = self.fixed[:, s]
            x = sp.value_index[s].get(venue.get(slot, ""))
            if x is None:
                ok &= (f == OPEN) | (f == sp.dontcare[s])
            else:
                ok &= (f == x) | (f == sp.dontcare[s]) | ((f == OPEN) & ~self.excl[:, sp.offsets[s] + x])
        return ok

    def describe(self, i: int) -> tuple[dict[str, str], dict[str, frozenset[str]]]:
        """Partition i as (goal: slot -> fixed value, excluded: slot -> values ruled out)."""
        sp = self.space
        goal: dict[str, str] = {}
        excluded: dict[str, frozenset[str]] = {}
        for s, slot in enumerate(sp.slots):
            f = int(self.fixed[i, s])
            if f >= 0:
                goal[slot] = sp.values[s][f]
            else:
                ex = np.flatnonzero(self.excl[i, sp.columns(s)])
                if ex.size:
                    excluded[slot] = frozenset(sp.values[s][j] for j in ex)
        return goal, excluded

    def to_list(self) -> list[dict]:
        out = []
        for i in range(len(self)):
            goal, excluded = self.describe(i)
            out.append({"goal": goal, "excluded": {s: sorted(v) for s, v in excluded.items()}})
        return out

    @classmethod
    def from_list(cls, space: SlotSpace, items: list[dict]) -> "PartitionSet":
        fixed = np.full((len(items), len(space.slots)), OPEN, dtype=np.int16)
        excl = np.zeros((len(items), space.width), dtype=bool)
        for i, item in enumerate(items):
            for slot, value in item.get("goal", {}).items():
                v = space.index(slot, value)
                if v is None:
                    raise ValueError(f"partition {i}: {slot}={value} is not in the domain")
                fixed[i, space.slot_index[slot]] = v
            for slot, values in item.get("excluded", {}).items():
                for value in values:
                    v = space.index(slot, value)
                    if v is None:
                        raise ValueError(f"partition {i}: excluded {slot}={value} is not in the domain")
                    excl[i, space.offsets[space.slot_index[slot]] + v] = True
        return cls(space, fixed, excl)

    # --- recombination -------------------------------------------------------------------------------

    def _slot_codes(self) -> np.ndarray:
        """Integer code per (partition, slot): equal codes mean the same value set on that slot."""
        sp = self.space
        codes = np.empty(self.fixed.shape, dtype=np.int64)
        for s in range(len(sp.slots)):
            packed = np.packbits(self.excl[:, sp.columns(s)], axis=1)
            _, inv = np.unique(packed, axis=0, return_inverse=True)
            f = self.fixed[:, s].astype(np.int64)
            codes[:, s] = np.where(f >= 0, f, len(sp.values[s]) + inv.reshape(-1))
        return codes

    def _merge_pairs(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Pairs (child, rest, slot) whose union is a partition: equal except on one slot, where the child
        fixes a value v and the rest is open and excludes v (its parent before the split)."""
        codes = self._slot_codes()
        diff = codes[:, None, :] != codes[None, :, :]
        ci, ri = np.nonzero(diff.sum(axis=2) == 1)
        s = diff[ci, ri].argmax(axis=1)
        fc = self.fixed[ci, s].astype(np.int64)
        ok = (fc >= 0) & (self.fixed[ri, s] == OPEN)
        ok[ok] &= self.excl[ri[ok], self.space.offsets[s[ok]] + fc[ok]]
        return ci[ok], ri[ok], s[ok]

    def recombine(self, mass: np.ndarray, limit: int) -> np.ndarray:
        """Merge the least probable partitions back into their siblings until at most ``limit`` remain.

        Returns, for every old partition, the index of the partition that now holds it. Mass is preserved
        (the caller moves it through the returned map). Stops early if no pair can be merged.
        """
        owner = np.arange(len(self))
        mass = np.asarray(mass, dtype=float).copy()
        while len(self) > limit:
            ci, ri, si = self._merge_pairs()
            if ci.size == 0:
                break
            order = np.lexsort((np.minimum(ci, ri), mass[ci] + mass[ri]))
            used = np.zeros(len(self), dtype=bool)
            step = np.arange(len(self))
            excess = len(self) - limit
            dropped = 0
            for k in order.tolist():
                c, r, s = int(ci[k]), int(ri[k]), int(si[k])
                if used[c] or used[r]:
                    continue
                used[c] = used[r] = True
                self.excl[r, self.space.offsets[s] + self.fixed[c, s]] = False
                mass[r] += mass[c]
                step[c] = r
                dropped += 1
                if dropped >= excess:
                    break
            keep = step == np.arange(len(self))
            new_index = np.cumsum(keep) - 1
            owner = new_index[step[owner]]
            self.fixed = self.fixed[keep]
            self.excl = self.excl[keep]
            mass = mass[keep]
        return owner
