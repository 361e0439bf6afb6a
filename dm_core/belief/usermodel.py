"""The HIS user-act model P(u | p, a_m) = P(type(u) | type(a_m)) x M(u, p, a_m), vectorised over partitions."""

from __future__ import annotations

import functools
import json
from pathlib import Path

import numpy as np

from dm_core import acts
from dm_core.acts import USER_ACT_TYPES
from dm_core.belief.acts_info import SystemActInfo, UserActInfo
from dm_core.belief.partitions import PartitionSet
from dm_core.domain import Domain

DEFAULT_TABLE = Path(__file__).resolve().parent / "data" / "act_types.json"


@functools.lru_cache(maxsize=32)
def _read_goal_change(path: str, mtime_ns: int) -> dict[str, float]:
    """The optional ``goal_change`` row of a table file: per system act type, P(the user changed the slot)."""
    return {k: float(v) for k, v in json.loads(Path(path).read_text()).get("goal_change", {}).items()}


@functools.lru_cache(maxsize=32)
def _read_table(path: str, mtime_ns: int) -> dict[str, dict[str, float]]:
    """The normalised rows of an act-type table file, read once per version of the file (shared, read-only)."""
    raw = json.loads(Path(path).read_text())
    floor = float(raw.get("floor", 0.005))
    rows: dict[str, dict[str, float]] = {}
    for sys_type, row in raw["table"].items():
        full = {t: float(row.get(t, floor)) for t in USER_ACT_TYPES}
        total = sum(full.values())
        rows[sys_type] = {t: p / total for t, p in full.items()}
    return rows


class ActTypeModel:
    """P(type(u) | type(a_m)) from a JSON table (rows: system act types; missing entries get the floor),
    and optionally the goal-change probability per system act type."""

    def __init__(self, path: str | Path | None = None) -> None:
        f = Path(path).resolve() if path else DEFAULT_TABLE  # the default is resolved already
        mtime = f.stat().st_mtime_ns
        self.rows: dict[str, dict[str, float]] = _read_table(str(f), mtime)
        self.changes: dict[str, float] = _read_goal_change(str(f), mtime)
        self.uniform = {t: 1.0 / len(USER_ACT_TYPES) for t in USER_ACT_TYPES}

    def goal_change(self, system: SystemActInfo, default: float) -> float:
        """P(a user informing a slot has just changed it) after this system act: the table's ``goal_change``
        entry for the act's types (mean), ``default`` where it has none."""
        keys = system.type_keys or ("start",)
        return sum(self.changes.get(k, default) for k in keys) / len(keys)

    def prob(self, system: SystemActInfo, user: UserActInfo) -> float:
        """Mean over the user's acts of their type probability, averaged over the system act's types."""
        rows = [self.rows.get(k, self.uniform) for k in system.type_keys] or [self.uniform]
        total = 0.0
        for row in rows:
            total += sum(row.get(t, 0.0) for t in user.types) / max(len(user.types), 1)
        return total / len(rows)


def consistency(user: UserActInfo, system: SystemActInfo, parts: PartitionSet, domain: Domain,
                eps: float, cache: dict) -> np.ndarray:
    """M(u, p, a_m) for every partition: 1 where u agrees with p and the last system act, eps per disagreement.

    An inform of slot=v that p contradicts is a slip to one of the slot's n values, so it gets eps / n: the
    likelihood of naming exactly v by mistake, not of making some mistake. A denial of slot=v that p
    contradicts (p fixes v) is the same slip, to "not v" for exactly that v, so it gets eps / n as well.
    """
    sp = parts.space
    m = np.ones(len(parts))

    def has(slot: str, value: str) -> np.ndarray | None:
        key = ("has", slot, value)
        if key not in cache:
            v = sp.index(slot, value)
            cache[key] = None if v is None else parts.has_value(sp.slot_index[slot], v)
        return cache[key]

    def matches(name: str) -> np.ndarray | None:
        key = ("venue", name)
        if key not in cache:
            venue = domain.db.by_name(name)
            cache[key] = None if venue is None else parts.matches_venue(venue)
        return cache[key]

    for slot, value in user.informs:
        h = has(slot, value)
        if h is not None:
            m *= np.where(h, 1.0, eps / len(sp.values[sp.slot_index[slot]]))
    for slot, value in user.denies:
        h = has(slot, value)
        if h is not None:
            m *= np.where(h, eps / len(sp.values[sp.slot_index[slot]]), 1.0)
    for name in user.names:
        h = matches(name)
        if h is not None:
            m *= np.where(h, 1.0, eps)
    for name in user.denied_names:
        h = matches(name)
        if h is not None:
            m *= np.where(h, eps, 1.0)
    if user.affirm or user.negate:
        agree = None
        if system.offer is not None:
            if ("answer",) not in cache:
                cache[("answer",)] = acts.is_answer(acts.parse(system.text), domain.informable)
            if not cache[("answer",)]:
                agree = matches(system.offer)
        elif system.checked:
            agree = np.ones(len(parts), dtype=bool)
            for slot, value in system.checked:
                h = has(slot, value)
                if h is not None:
                    agree = agree & h
        if agree is not None:
            if user.affirm:
                m *= np.where(agree, 1.0, eps)
            if user.negate:
                m *= np.where(agree, eps, 1.0)
    return m
