"""User-goal partitions as arrays: per slot a fixed value or a set of excluded values, split on demand.

A partition is a set of user goals. For every informable slot it either fixes one value (``dontcare``
included) or leaves the slot open, minus a set of excluded values. Slots that do not apply to the
partition's entity type are never constrained. All partitions live in two arrays (``fixed``: P x S value
indices, -1 = open; ``excl``: P x W booleans, the excluded values of every slot side by side) so that the
belief update and the consistency checks are vectorised over partitions.
"""

from __future__ import annotations

import weakref
from typing import Any, Mapping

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
        self.column_slot = np.repeat(np.arange(len(self.slots)), sizes)
        self.column_value = tuple(v for vals in self.values for v in vals)
        self.entity = self.slot_index.get(domain.entity_slot) if domain.entity_slot else None
        self.applies: np.ndarray | None = None
        self.lacks: np.ndarray | None = None
        self.type_index: np.ndarray | None = None
        if self.entity is not None:
            types = self.values[self.entity]
            common = set(self.slots)
            self.applies = np.zeros((len(types), len(self.slots)), dtype=bool)
            for t, name in enumerate(types[:-1]):
                own = set(domain.slots_by_type.get(name, self.slots)) | {domain.entity_slot}
                common &= own
                self.applies[t] = [s in own for s in self.slots]
            self.applies[-1] = [s in common for s in self.slots]
            self.lacks = ~self.applies
            self.type_index = np.arange(len(types), dtype=np.int16)

    @classmethod
    def shared(cls, domain: Domain, prior: str = "database", smoothing: float = 1.0,
               dontcare_prior: float = 0.1) -> "SlotSpace":
        """The (read-only) slot space of a domain with these settings, built once and shared by beliefs."""
        per_db = _SPACES.setdefault(domain.db, {})
        key = (id(domain), prior, float(smoothing), float(dontcare_prior))
        found = per_db.get(key)
        if found is not None and found[0]() is domain:
            return found[1]
        space = cls(domain, prior, smoothing, dontcare_prior)
        for arr in (space.offsets, space.dontcare, space.prior, space.column_slot, space.applies, space.lacks,
                    space.type_index):
            if arr is not None:
                arr.setflags(write=False)
        per_db[key] = (weakref.ref(domain), space)
        return space

    def index(self, slot: str, value: str) -> int | None:
        """Value index of slot=value, or None if the slot is not informable or the value not in the ontology."""
        s = self.slot_index.get(slot)
        return None if s is None else self.value_index[s].get(value)

    def columns(self, s: int) -> slice:
        return slice(int(self.offsets[s]), int(self.offsets[s + 1]))


_SPACES: "weakref.WeakKeyDictionary[Any, dict[tuple, tuple[weakref.ref, SlotSpace]]]" = weakref.WeakKeyDictionary()


class PartitionSet:
    """The current partitions of the user-goal space (a proper partition: disjoint, covering every goal).

    The partitions are the leaves of the split tree: ``node[i]`` is leaf i's node and ``parent[n]`` the
    node it was split from (-1 for the root), so that recombination only merges a split's two halves.
    """

    def __init__(self, space: SlotSpace, fixed: np.ndarray | None = None, excl: np.ndarray | None = None,
                 node: np.ndarray | None = None, parent: np.ndarray | None = None) -> None:
        self.space = space
        n_slots = len(space.slots)
        self.fixed = np.full((1, n_slots), OPEN, dtype=np.int16) if fixed is None else fixed
        self.excl = np.zeros((1, space.width), dtype=bool) if excl is None else excl
        self.node = np.zeros(len(self.fixed), dtype=np.int64) if node is None else node
        self.parent = np.full(1, -1, dtype=np.int64) if parent is None else parent
        self.maybe_empty = False
        self._described: dict[int, tuple[dict[str, str], dict[str, frozenset[str]]]] = {}
        self._settled: set[tuple[int, int]] = set()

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
        return np.where(f >= 0, pri[np.maximum(f, 0)], (~self.excl[rows, cols]) @ pri)

    def slot_prior(self, s: int) -> np.ndarray:
        """Prior mass of each partition's value set on slot s."""
        return self._slot_mass(s, np.arange(len(self)))

    def groups_without(self, s: int) -> np.ndarray:
        """Group index of every partition: partitions in one group differ only in slot s."""
        # Each row without slot s (its fixed value zeroed, its excluded values cleared, the excluded bits packed) as a
        # few 64-bit words, grouped by one lexsort. Only which partitions share a group matters to the callers
        # (``bincount`` adds each group's members in partition order whatever the group's number), not the numbering.
        n = len(self)
        fixed = self.fixed.copy()
        fixed[:, s] = 0
        excl = self.excl.copy()
        excl[:, self.space.columns(s)] = False
        rows = np.concatenate([fixed.view(np.uint8).reshape(n, -1), np.packbits(excl, axis=1)], axis=1)
        pad = -rows.shape[1] % 8
        if pad:
            rows = np.concatenate([rows, np.zeros((n, pad), dtype=np.uint8)], axis=1)
        words = np.ascontiguousarray(rows).view(np.uint64)
        order = np.lexsort(words.T)
        ranked = words[order]
        new = np.ones(n, dtype=bool)
        new[1:] = (ranked[1:] != ranked[:-1]).any(axis=1)
        groups = np.empty(n, dtype=np.int64)
        groups[order] = np.cumsum(new) - 1
        return groups

    def allowed_types(self, rows: np.ndarray | slice = slice(None)) -> np.ndarray:
        """Boolean (rows x types+dontcare): the entity types each partition still allows."""
        e = self.space.entity
        f = self.fixed[rows, e]
        return np.where((f >= 0)[:, None], f[:, None] == self.space.type_index, ~self.excl[rows, self.space.columns(e)])

    def applicable(self, s: int) -> np.ndarray:
        """Whether slot s applies to every goal of each partition (every entity type it allows has s)."""
        sp = self.space
        if sp.entity is None or s == sp.entity:
            return np.ones(len(self), dtype=bool)
        lacks = sp.lacks[:, s]
        f = self.fixed[:, sp.entity]
        return ~np.where(f >= 0, lacks[f], (~self.excl[:, sp.columns(sp.entity)]) @ lacks)

    def _split_rows(self, s: int, v: int, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Split the given partitions into slot s = v (appended) and a remainder that excludes v."""
        rows = rows.nonzero()[0]
        if rows.size == 0:
            return rows, rows, np.zeros(0)
        self._described.clear()
        sp = self.space
        total = self._slot_mass(s, rows)
        frac = np.divide(sp.prior[sp.offsets[s] + v], total, out=np.zeros(rows.size), where=total > 0)
        child_fixed = self.fixed[rows].copy()
        child_fixed[:, s] = v
        child_excl = self.excl[rows].copy()
        child_excl[:, sp.columns(s)] = False
        self.excl[rows, sp.offsets[s] + v] = True
        start = len(self)
        first = len(self.parent)
        rest_nodes = np.arange(first, first + rows.size)
        child_nodes = rest_nodes + rows.size
        self.parent = np.concatenate([self.parent, self.node[rows], self.node[rows]])
        self.node[rows] = rest_nodes
        self.node = np.concatenate([self.node, child_nodes])
        self.fixed = np.concatenate([self.fixed, child_fixed])
        self.excl = np.concatenate([self.excl, child_excl])
        if np.any(frac >= 1.0 - 1e-12):
            self.maybe_empty = True
            self._settled.clear()  # an empty partition allows no entity type, so every slot applies to it
        return rows, np.arange(start, start + rows.size), np.minimum(frac, 1.0)

    def split(self, slot: str, value: str) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """Split every partition where slot is open and v not excluded into slot=v and the rest.

        Partitions that still mix entity types some of which lack the slot are first split on those types
        that have it. A split leaves nothing to split on the same value until partitions are merged, dropped or
        emptied, so a repeated one returns at once. Returns the splits made, each (parents, children, fraction
        of the parent's mass that goes to the child, which is the child's share of the parent's prior).
        """
        sp = self.space
        s = sp.slot_index.get(slot)
        v = sp.index(slot, value)
        if s is None or v is None or (s, v) in self._settled:
            return []
        self._settled.add((s, v))
        ops = []
        col = sp.offsets[s] + v
        targets = (self.fixed[:, s] == OPEN) & ~self.excl[:, col]
        if not targets.any():
            return ops
        if sp.entity is not None and s != sp.entity:
            app = self.applicable(s)
            need = targets & ~app
            if not need.any():
                targets &= app
            else:
                e = sp.entity
                for t in sp.applies[:-1, s].nonzero()[0]:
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
        """Partition i as (goal: slot -> fixed value, excluded: slot -> values ruled out); cached until a change."""
        goal, excluded = self.description(i)
        return dict(goal), dict(excluded)

    def description(self, i: int) -> tuple[Mapping[str, str], Mapping[str, frozenset[str]]]:
        """``describe`` without the copies: the cached mappings themselves, for a caller that only reads them."""
        i = int(i)
        found = self._described.get(i)
        if found is None:
            found = self._described[i] = self._describe(i)
        return found

    def _describe(self, i: int) -> tuple[dict[str, str], dict[str, frozenset[str]]]:
        sp = self.space
        fixed = self.fixed[i].tolist()
        goal = {sp.slots[s]: sp.values[s][f] for s, f in enumerate(fixed) if f >= 0}
        ruled_out: dict[int, list[str]] = {}
        cols = np.flatnonzero(self.excl[i])
        for s, c in zip(sp.column_slot[cols].tolist(), cols.tolist()):
            if fixed[s] < 0:
                ruled_out.setdefault(s, []).append(sp.column_value[c])
        return goal, {sp.slots[s]: frozenset(v) for s, v in sorted(ruled_out.items())}

    def _compact_tree(self) -> tuple[np.ndarray, np.ndarray]:
        """The split tree renumbered to the nodes still on a path from a leaf to the root."""
        live = np.zeros(len(self.parent), dtype=bool)
        frontier = np.unique(self.node)
        while frontier.size:
            live[frontier] = True
            frontier = self.parent[frontier]
            frontier = np.unique(frontier[frontier >= 0])
            frontier = frontier[~live[frontier]]
        new_id = np.cumsum(live) - 1
        parent = self.parent[live]
        return new_id[self.node], np.where(parent >= 0, new_id[np.maximum(parent, 0)], -1)

    def to_dict(self) -> dict:
        node, parent = self._compact_tree()
        leaves = [{"goal": goal, "excluded": excluded, "node": n}
                  for (goal, excluded), n in zip(self._describe_all(), node.tolist())]
        return {"leaves": leaves, "parent": parent.tolist()}

    def _describe_all(self) -> list[tuple[dict[str, str], dict[str, list[str]]]]:
        """Every partition as ``describe`` gives it, the excluded values as sorted lists, in one pass."""
        sp = self.space
        slots, values, column_value = sp.slots, sp.values, sp.column_value
        out: list[tuple[dict[str, str], dict[str, list[str]]]] = [({}, {}) for _ in range(len(self))]
        rows, cols = np.nonzero(self.fixed >= 0)  # row by row, each row's slots in order
        for i, s, f in zip(rows.tolist(), cols.tolist(), self.fixed[rows, cols].tolist()):
            out[i][0][slots[s]] = values[s][f]
        open_cols = self.excl & (self.fixed[:, sp.column_slot] < 0)
        rows, cols = np.nonzero(open_cols)
        col_slot = sp.column_slot.tolist()
        for i, c in zip(rows.tolist(), cols.tolist()):
            out[i][1].setdefault(slots[col_slot[c]], []).append(column_value[c])
        for _, excluded in out:
            for vals in excluded.values():
                vals.sort()
        return out

    @classmethod
    def from_dict(cls, space: SlotSpace, d: dict) -> "PartitionSet":
        items = list(d["leaves"])
        parent = np.array(d["parent"], dtype=np.int64)
        node = np.array([int(item["node"]) for item in items], dtype=np.int64)
        if node.size == 0 or node.min() < 0 or node.max() >= parent.size or parent.max() >= parent.size:
            raise ValueError("the partition tree does not fit its leaves")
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
        return cls(space, fixed, excl, node, parent)

    # --- recombination -------------------------------------------------------------------------------

    def drop(self, keep: np.ndarray) -> np.ndarray:
        """Remove the partitions not kept (empty ones); returns old index -> new index (-1 if dropped).

        The sibling of a dropped leaf takes its parent's place in the tree: their union is the sibling.
        """
        self._described.clear()
        self._settled.clear()
        for i in np.flatnonzero(~keep).tolist():
            n = self.node[i]
            siblings = np.flatnonzero(self.parent == self.parent[n])
            other = siblings[siblings != n]
            if other.size:
                self.parent[other] = self.parent[self.parent[n]] if self.parent[n] >= 0 else -1
        owner = np.full(len(self), -1, dtype=np.int64)
        owner[keep] = np.arange(int(keep.sum()))
        self.fixed, self.excl, self.node = self.fixed[keep], self.excl[keep], self.node[keep]
        return owner

    def sibling_pairs(self) -> tuple[np.ndarray, np.ndarray]:
        """Leaf pairs (child, rest) that are the two halves of one split."""
        par = self.parent[self.node]
        order = np.argsort(par, kind="stable")
        sp = par[order]
        same = ((sp[1:] == sp[:-1]) & (sp[1:] >= 0)).nonzero()[0]
        a, b = order[same], order[same + 1]
        differs = self.fixed[a] != self.fixed[b]
        s = differs.argmax(axis=1)
        a_child = self.fixed[a, s] >= 0
        return np.where(a_child, a, b), np.where(a_child, b, a)

    def recombine(self, mass: np.ndarray, limit: int) -> np.ndarray:
        """Merge the least probable split halves back into their parent until at most ``limit`` remain.

        Returns, for every old partition, the index of the partition that now holds it (the caller moves
        the mass and hypotheses through it, so mass is preserved).
        """
        owner = np.arange(len(self))
        mass = np.asarray(mass, dtype=float).copy()
        if len(self) > limit:
            self._described.clear()
            self._settled.clear()
        while len(self) > limit:
            child, rest = self.sibling_pairs()
            if child.size == 0:
                break
            # At most half of the mergeable pairs a round: merging a pair can make its parent's split
            # mergeable, and that older split may hold less mass than the remaining new ones. Merging all
            # that are needed at once undid a split of the top partition whenever a mention had just split
            # every partition (its new halves were then nearly the only mergeable pairs).
            take = min(len(self) - limit, max(1, (child.size + 1) // 2))
            pick = np.argsort(mass[child] + mass[rest], kind="stable")[:take]
            child, rest = child[pick], rest[pick]
            s = (self.fixed[child] != self.fixed[rest]).argmax(axis=1)
            self.excl[rest, self.space.offsets[s] + self.fixed[child, s]] = False
            self.node[rest] = self.parent[self.node[rest]]
            mass[rest] += mass[child]
            step = np.arange(len(self))
            step[child] = rest
            keep = np.ones(len(self), dtype=bool)
            keep[child] = False
            new_index = np.cumsum(keep) - 1
            owner = new_index[step[owner]]
            self.fixed, self.excl, self.node = self.fixed[keep], self.excl[keep], self.node[keep]
            mass = mass[keep]
        return owner
