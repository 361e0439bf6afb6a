"""The Hidden Information State: a belief over (user-goal partition, last user act, grounding history).

One turn: the system act splits the partitions on the values it mentions (``observe_system_act``); the
user-act N-best splits them on the values it mentions; then every hypothesis h = (p, d) and user act u
gives b'(p, u, d') proportional to conf(u) P(type(u) | type(a_m)) M(u, p, a_m) b(p, d), with d' the
deterministic grounding update. Hypotheses with the same partition and history are merged, a partition
keeps its few best histories, and the least probable partitions are recombined into their siblings.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from dm_core.belief import grounding
from dm_core.belief.acts_info import NO_VENUE, SystemActInfo, UserActInfo, read_system_act, read_user_act
from dm_core.belief.config import BeliefConfig
from dm_core.belief.partitions import OPEN, PartitionSet, SlotSpace
from dm_core.belief.usermodel import ActTypeModel, consistency
from dm_core.domain import DONTCARE, Domain

NULL_ACT = "null()"
_HARD_CAP = 4
_SPOKEN = np.isin(np.arange(len(grounding.STATES)), grounding.SPOKEN_STATES)  # grounding state -> user spoke


def _run_starts(sorted_keys: np.ndarray) -> np.ndarray:
    """Start index of every run of equal values in a sorted array."""
    change = np.empty(sorted_keys.size, dtype=bool)
    change[:1] = True
    np.not_equal(sorted_keys[1:], sorted_keys[:-1], out=change[1:])
    return change.nonzero()[0]


@dataclass(frozen=True)
class Hypothesis:
    """One hypothesis: its probability, partition (goal and excluded values), last user act and grounding."""

    prob: float
    goal: dict[str, str] = field(default_factory=dict)
    excluded: dict[str, frozenset[str]] = field(default_factory=dict)
    last_user_act: str = NULL_ACT
    grounding: dict[str, str] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {"prob": self.prob, "goal": dict(self.goal),
                "excluded": {s: sorted(v) for s, v in self.excluded.items()},
                "last_user_act": self.last_user_act, "grounding": dict(self.grounding)}


class HISBelief:
    """HIS belief state of one dialogue (see the module docstring); JSON-safe through to_dict/from_dict."""

    def __init__(self, domain: Domain, config: BeliefConfig | None = None) -> None:
        self.domain = domain
        self.config = config or BeliefConfig()
        self.space = SlotSpace.shared(domain, self.config.prior, self.config.smoothing, self.config.dontcare_prior)
        self.act_model = ActTypeModel(self.config.act_types)
        self.parts = PartitionSet(self.space)
        n_slots = len(self.space.slots)
        self._part = np.zeros(1, dtype=np.int64)
        self._hist = np.zeros((1, n_slots), dtype=np.int8)
        self._mass = np.ones(1)
        self._uact = np.array([NULL_ACT], dtype=object)
        self.requested: dict[str, float] = {}
        self.offered: str | None = None
        self.offered_history: list[str] = []
        self.informed: set[str] = set()
        self.turn = 0
        self.last_system_act = ""
        self.user_act_types: dict[str, float] = {}
        self.turn_requests: dict[str, float] = {}
        self._sys: SystemActInfo = read_system_act("")
        self._fresh = False
        self._described: list[tuple[float, dict, dict, str, dict]] = []
        self._masses: dict[str, dict[str, float]] | None = None
        n_states = len(grounding.STATES)
        if n_states ** n_slots > 2 ** 40:
            raise ValueError("too many slots for the grounding-history key")
        self._hist_weights = n_states ** np.arange(n_slots, dtype=np.int64)
        self._hist_base = int(n_states ** n_slots)

    # --- the turn -----------------------------------------------------------------------------------

    def observe_system_act(self, system_act: str) -> None:
        """Record what the system said: split on the values it mentions, track offers and informed slots."""
        info = read_system_act(system_act)
        for slot, value in info.mentions:
            self._split(slot, value)
        if info.offer is not None and self.config.split_on_offer:
            self._split_on_venue(info.offer)
        if info.offer is not None:
            new_focus = info.offer != self.offered
            if new_focus:
                self.offered = info.offer
                self.informed = set()
                if not self.offered_history or self.offered_history[-1] != info.offer:
                    self.offered_history.append(info.offer)
            for slot in info.told:
                if not new_focus or slot not in self.space.slot_index or self.requested.get(slot, 0.0) > 0.0:
                    self.informed.add(slot)
                    self.requested.pop(slot, None)
        elif info.no_match:
            self.offered = NO_VENUE
            self.informed = set()
        self.last_system_act = info.text
        self._sys = info
        self._fresh = True
        if len(self.parts) > _HARD_CAP * self.config.max_partitions:
            self._finish(self._part, self._hist, self._mass, np.arange(len(self._uact)), self._uact)

    def update(self, system_act: str | None, user_nbest: Sequence[tuple[str, float]]) -> None:
        """One turn: the system act the user answered (None: the last observed one), then the user N-best."""
        nbest = self._read_nbest(user_nbest, self._focus_after(system_act))
        if system_act is not None and not (self._fresh and read_system_act(system_act).text == self.last_system_act):
            self.observe_system_act(system_act)
        sys_info = self._sys
        for user, _ in nbest:
            for slot, value in user.informs + user.denies:
                self._split(slot, value)
            for name in user.names + user.denied_names:
                self._split_on_venue(name)
        tau = self.act_model.goal_change(sys_info, self.config.goal_change)
        if tau > 0.0:
            self._split_for_changes(nbest)
        n_parts, n = len(self.parts), len(nbest)
        lik = np.empty((n_parts, n))
        cache: dict = {}
        for j, (user, score) in enumerate(nbest):
            m = consistency(user, sys_info, self.parts, self.domain, self.config.inconsistency, cache)
            lik[:, j] = score * self.act_model.prob(sys_info, user) * m * self._scale(user)
        joint = self._mass[:, None] * lik[self._part]
        if tau > 0.0:
            joint *= self._changed_goal(nbest, tau)[self._part]
        total = float(joint.sum())
        if not math.isfinite(total) or total <= 0.0:
            raise ValueError("the user N-best gives no evidence (all scores zero)")
        joint /= total
        u_post = joint.sum(axis=0)
        slots = self.space.slots
        tables = np.stack([grounding.transition(slots, sys_info, user) for user, _ in nbest])
        s_idx = np.arange(len(slots))
        new_hist = tables[np.arange(n)[None, :, None], s_idx[None, None, :], self._hist[:, None, :]]
        uacts = np.array([user.text for user, _ in nbest], dtype=object)
        self._finish(np.repeat(self._part, n), new_hist.reshape(-1, len(slots)), joint.ravel(),
                     np.tile(np.arange(n), len(self._part)), uacts)
        self._track_user(nbest, u_post)
        self.turn += 1
        self._fresh = False

    def _scale(self, user: UserActInfo) -> float:
        """conf(u) / q(u)^alpha: the recogniser's confidence is a posterior under its own prior over values,
        taken here as uniform (q = 1/n per value the act names, informed or denied), so the value prior is
        not counted twice."""
        alpha = self.config.value_prior_correction
        if alpha == 0.0:
            return 1.0
        n = 1.0
        for slot, _ in user.informs + user.denies:
            s = self.space.slot_index.get(slot)
            if s is not None:
                n *= len(self.space.values[s])
        return n ** alpha

    def _changed_goal(self, nbest: list[tuple[UserActInfo, float]], tau: float) -> np.ndarray:
        """Per partition and user act u, b_u(p) / b(p): with probability tau the user has redrawn each slot
        u informs from its prior (the rest of the goal kept) before saying u. Acts that inform the same slots
        share one column."""
        pm = self.partition_masses()
        out = np.ones((len(self.parts), len(nbest)))
        slot_ops: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        done: dict[tuple[int, ...], int] = {}
        for j, (user, _) in enumerate(nbest):
            slots = tuple(sorted({self.space.slot_index[s] for s, _ in user.informs if s in self.space.slot_index}))
            if not slots:
                continue
            if slots in done:
                out[:, j] = out[:, done[slots]]
                continue
            done[slots] = j
            b = pm
            for s in slots:
                if s not in slot_ops:
                    group, prior = self.parts.groups_without(s), self.parts.slot_prior(s)
                    g_prior = np.bincount(group, weights=prior)[group]
                    slot_ops[s] = (group, np.divide(prior, g_prior, out=np.zeros_like(prior), where=g_prior > 0))
                group, share = slot_ops[s]
                g_mass = np.bincount(group, weights=b)
                b = (1.0 - tau) * b + tau * g_mass[group] * share
            out[:, j] = np.divide(b, pm, out=np.ones_like(b), where=pm > 0)
        return out

    def _split_for_changes(self, nbest: list[tuple[UserActInfo, float]]) -> None:
        """Where an inform contradicts the top partition, split on the rest of its goal (its values and exclusions
        on the other slots), so that the goal-change redraw of the informed slot, which keeps the rest of the goal,
        finds a partition with the new value: one split off earlier and recombined away from the goal's other
        values would otherwise leave the change nowhere to go."""
        top = int(self.partition_masses().argmax())
        goal, excluded = self.parts.description(top)
        changed = {slot for user, _ in nbest for slot, value in user.informs
                   if (slot in goal and goal[slot] != value) or value in excluded.get(slot, ())}
        if not changed:
            return
        for slot in self.space.slots:
            if slot in changed:
                continue
            for value in ([goal[slot]] if slot in goal else []) + sorted(excluded.get(slot, ())):
                self._split(slot, value)

    def _focus_after(self, system_act: str | None) -> str | None:
        """The venue a nameless user confirm asks about after this system act: the one it tells about, or after
        "anything else?" the one in focus; None after a question, a no-match or before any venue."""
        info = read_system_act(system_act) if system_act is not None else self._sys
        if info.offer is not None:
            return info.offer
        if info.type_keys == ("reqmore",) and self.offered not in (None, NO_VENUE):
            return self.offered
        return None

    def _read_nbest(self, user_nbest: Sequence[tuple[str, float]],
                    focus: str | None = None) -> list[tuple[UserActInfo, float]]:
        merged: dict[str, tuple[UserActInfo, float]] = {}
        for text, score in user_nbest:
            score = float(score)
            if not math.isfinite(score) or score < 0.0:
                raise ValueError(f"bad confidence {score!r} for {text!r}")
            info = read_user_act(text, focus)
            if score > 0.0:
                prev = merged.get(info.text)
                merged[info.text] = (info, score + (prev[1] if prev else 0.0))
        total = sum(s for _, s in merged.values())
        if total > 1.0:
            merged = {k: (u, s / total) for k, (u, s) in merged.items()}
            total = 1.0
        residual = (1.0 - total) * self.config.residual_weight
        if residual > 1e-9:
            prev = merged.get(NULL_ACT)
            merged[NULL_ACT] = (prev[0] if prev else read_user_act(NULL_ACT), residual + (prev[1] if prev else 0.0))
        return list(merged.values())

    def _track_user(self, nbest: list[tuple[UserActInfo, float]], u_post: np.ndarray) -> None:
        types: dict[str, float] = {}
        asked: dict[str, float] = {}
        venues: dict[str, float] = {}
        for (user, _), p in zip(nbest, u_post.tolist()):
            for t in dict.fromkeys(user.types):
                types[t] = types.get(t, 0.0) + p
            for slot in user.requests:
                asked[slot] = asked.get(slot, 0.0) + p
            if user.asked_venue is not None:
                venues[user.asked_venue] = venues.get(user.asked_venue, 0.0) + p
        self.user_act_types = types
        self.turn_requests = asked
        venue = max(venues, key=venues.__getitem__, default=None)
        if venue is not None and venues[venue] > 0.5 and venue != self.offered and self.domain.db.by_name(venue):
            self.offered = venue
            self.informed = set()
        for slot, p in asked.items():
            prev = self.requested.get(slot, 0.0)
            self.requested[slot] = min(1.0, prev + (1.0 - prev) * p)

    # --- partitions and hypotheses ------------------------------------------------------------------

    def _changed(self) -> None:
        """Forget what was computed from the hypotheses (their descriptions, the slot masses): they change."""
        self._described = []
        self._masses = None

    def _split(self, slot: str, value: str) -> None:
        for parents, children, frac in self.parts.split(slot, value):
            self._changed()
            child_of = np.full(len(self.parts), -1, dtype=np.int64)
            child_of[parents] = children
            share = np.zeros(len(self.parts))
            share[parents] = frac
            idx = (child_of[self._part] >= 0).nonzero()[0]
            if idx.size == 0:
                continue
            f = share[self._part[idx]]
            self._part = np.concatenate([self._part, child_of[self._part[idx]]])
            self._hist = np.concatenate([self._hist, self._hist[idx]])
            self._mass = np.concatenate([self._mass, self._mass[idx] * f])
            self._mass[idx] *= 1.0 - f
            self._uact = np.concatenate([self._uact, self._uact[idx]])

    def _split_on_venue(self, name: str) -> None:
        """Split on the venue's values and on dontcare, the two values of a slot that the venue meets."""
        venue = self.domain.db.by_name(name)
        if venue is None:
            return
        for slot in self.space.slots:
            if slot in venue:
                self._split(slot, venue[slot])
                self._split(slot, DONTCARE)

    def _finish(self, part: np.ndarray, hist: np.ndarray, mass: np.ndarray, uact: np.ndarray,
                labels: np.ndarray) -> None:
        """Merge, cap and recombine the hypotheses (part, hist, mass, uact) and keep them, best first; uact holds
        indices into ``labels``, the act strings (cheaper to move than the strings)."""
        self._changed()
        pmass = np.bincount(part, weights=mass, minlength=len(self.parts))
        if self.parts.maybe_empty:
            empty = self.parts.prior() <= 0.0
            self.parts.maybe_empty = False
            if empty.any():
                owner = self.parts.drop(~empty)
                part, pmass = owner[part], pmass[~empty]
                keep = part >= 0
                part, hist, mass, uact = part[keep], hist[keep], mass[keep], uact[keep]
        if len(self.parts) > self.config.max_partitions:
            part = self.parts.recombine(pmass, self.config.max_partitions)[part]
        key = part * self._hist_base + hist.astype(np.int64) @ self._hist_weights
        order = np.lexsort((-mass, key))
        starts = _run_starts(key[order])
        first = order[starts]
        g_mass = np.add.reduceat(mass[order], starts)
        g_part = part[first]
        by_part = np.lexsort((-g_mass, g_part))
        runs = _run_starts(g_part[by_part])
        sizes = np.empty_like(runs)
        np.subtract(runs[1:], runs[:-1], out=sizes[:-1])
        sizes[-1:] = by_part.size - runs[-1:]
        head = np.repeat(by_part[runs], sizes)
        rank = np.arange(by_part.size) - np.repeat(runs, sizes)
        over = rank >= self.config.max_histories
        if over.any():
            np.add.at(g_mass, head[over], g_mass[by_part[over]])
        kept = by_part[~over]
        kept = kept[np.argsort(-g_mass[kept], kind="stable")]
        self._part = g_part[kept]
        self._hist = hist[first[kept]]
        self._mass = g_mass[kept] / g_mass[kept].sum()
        self._uact = labels[uact[first[kept]]]

    # --- queries ------------------------------------------------------------------------------------

    def hypotheses(self, k: int | None = None) -> list[Hypothesis]:
        """The hypotheses, best first, with probabilities summing to 1 (the first k of them if k is given)."""
        n = len(self._mass) if k is None else min(k, len(self._mass))
        done = self._described
        if len(done) < n:
            slots, states = self.space.slots, grounding.STATES
            for i in range(len(done), n):
                goal, excluded = self.parts.description(int(self._part[i]))
                done.append((float(self._mass[i]), goal, excluded, str(self._uact[i]),
                             {s: states[x] for s, x in zip(slots, self._hist[i].tolist())}))
        return [Hypothesis(prob=p, goal=dict(g), excluded=dict(e), last_user_act=u, grounding=dict(h))
                for p, g, e, u, h in done[:n]]

    def slot_masses(self) -> dict[str, dict[str, float]]:
        """Each informable slot's belief: the mass of each of its values (``dontcare`` included) over the hypotheses
        in which the user spoke about the slot (``grounding.SPOKEN_STATES``), values in the order the hypotheses,
        best first, first give them. The sums are those of adding the hypotheses' masses one by one, in order.
        Computed once per belief state (until the next split or update); a fresh copy each call."""
        if self._masses is None:
            self._masses = self._slot_masses()
        return {s: dict(m) for s, m in self._masses.items()}

    def _slot_masses(self) -> dict[str, dict[str, float]]:
        sp = self.space
        fixed = self.parts.fixed[self._part]
        rows, slots = np.nonzero((fixed >= 0) & _SPOKEN[self._hist])  # hypothesis by hypothesis, best first
        out: dict[str, dict[str, float]] = {s: {} for s in sp.slots}
        if rows.size == 0:
            return out
        cols = (sp.offsets[slots] + fixed[rows, slots]).tolist()
        # bincount adds each column's weights one by one in input order: the hypotheses' order
        mass = np.bincount(cols, weights=self._mass[rows], minlength=sp.width).tolist()
        col_slot, names, values = sp.column_slot, sp.slots, sp.column_value
        for c in dict.fromkeys(cols):  # the columns in the order the hypotheses first give them
            out[names[col_slot[c]]][values[c]] = mass[c]
        return out

    def partition_masses(self) -> np.ndarray:
        """Belief of every partition, in partition order."""
        return np.bincount(self._part, weights=self._mass, minlength=len(self.parts))

    def partitions(self) -> list[tuple[dict, dict, float]]:
        """(goal, excluded, prob) for every partition, most probable first."""
        pm = self.partition_masses()
        out = []
        for i in np.argsort(-pm, kind="stable").tolist():
            goal, excluded = self.parts.describe(i)
            out.append((goal, excluded, float(pm[i])))
        return out

    def probability(self, constraints: Mapping[str, str]) -> float:
        """Belief that the user's goal meets the constraints (slot -> value, ``dontcare`` as a value)."""
        sp, parts = self.space, self.parts
        pm = self.partition_masses()
        if sp.entity is None:
            return float(pm @ self._ratio(constraints, None))
        e = sp.entity
        allowed = parts.allowed_types()
        tprior = sp.prior[sp.columns(e)]
        weight = allowed * tprior
        weight /= weight.sum(axis=1, keepdims=True)
        total = np.zeros(len(parts))
        for t in range(allowed.shape[1]):
            if weight[:, t].any():
                total += weight[:, t] * self._ratio(constraints, t)
        return float(pm @ total)

    def _ratio(self, constraints: Mapping[str, str], etype: int | None) -> np.ndarray:
        sp, parts = self.space, self.parts
        r = np.ones(len(parts))
        for slot, value in constraints.items():
            s = sp.slot_index.get(slot)
            v = sp.index(slot, value)
            if s is None or v is None:
                return np.zeros(len(parts))
            if sp.entity is not None and s == sp.entity:
                if v != etype:
                    return np.zeros(len(parts))
                continue
            if etype is not None and not sp.applies[etype, s]:
                return np.zeros(len(parts))
            f = parts.fixed[:, s]
            cols = sp.columns(s)
            pri = sp.prior[cols]
            open_mass = (~parts.excl[:, cols]) @ pri
            excluded = parts.excl[:, sp.offsets[s] + v]
            share = np.divide(pri[v], open_mass, out=np.zeros(len(parts)), where=open_mass > 0)
            r *= np.where(f >= 0, (f == v).astype(float), np.where(excluded, 0.0, share))
        return r

    # --- serialisation ------------------------------------------------------------------------------

    def to_dict(self) -> dict[str, Any]:
        """A JSON-safe dict of the whole state."""
        slots, states = self.space.slots, grounding.STATES
        grounded: list[dict[str, str]] = [{} for _ in range(len(self._part))]
        rows, cols = np.nonzero(self._hist)  # row by row, each row's slots in order; state 0 is left out
        for i, c, x in zip(rows.tolist(), cols.tolist(), self._hist[rows, cols].tolist()):
            grounded[i][slots[c]] = states[x]
        return {
            "version": 1, "domain": self.domain.name, "config": self.config.to_dict(),
            "partitions": self.parts.to_dict(),
            "hypotheses": [{"partition": p, "mass": m, "last_user_act": str(u), "grounding": g}
                           for p, m, u, g in zip(self._part.tolist(), self._mass.tolist(), self._uact.tolist(),
                                                 grounded)],
            "requested": dict(self.requested), "offered": self.offered,
            "offered_history": list(self.offered_history), "informed": sorted(self.informed),
            "turn": self.turn, "last_system_act": self.last_system_act,
            "user_act_types": dict(self.user_act_types), "turn_requests": dict(self.turn_requests),
            "fresh": self._fresh,
        }

    @classmethod
    def from_dict(cls, domain: Domain, d: Mapping[str, Any]) -> "HISBelief":
        """Rebuild a belief from to_dict(); the restored belief gives the same hypotheses."""
        b = cls(domain, BeliefConfig.from_dict(d.get("config")))
        b.parts = PartitionSet.from_dict(b.space, d["partitions"])
        hyps = list(d["hypotheses"])
        if not hyps:
            raise ValueError("a belief needs at least one hypothesis")
        n_slots = len(b.space.slots)
        b._part = np.array([int(h["partition"]) for h in hyps], dtype=np.int64)
        if b._part.min() < 0 or b._part.max() >= len(b.parts):
            raise ValueError("a hypothesis refers to a partition that does not exist")
        b._mass = np.array([float(h["mass"]) for h in hyps])
        b._uact = np.array([str(h["last_user_act"]) for h in hyps], dtype=object)
        b._hist = np.zeros((len(hyps), n_slots), dtype=np.int8)
        for i, h in enumerate(hyps):
            for slot, state in h.get("grounding", {}).items():
                b._hist[i, b.space.slot_index[slot]] = grounding.STATE_INDEX[state]
        b.requested = {str(k): float(v) for k, v in d.get("requested", {}).items()}
        b.offered = d.get("offered")
        b.offered_history = [str(x) for x in d.get("offered_history", [])]
        b.informed = set(d.get("informed", []))
        b.turn = int(d.get("turn", 0))
        b.last_system_act = str(d.get("last_system_act", ""))
        b.user_act_types = {str(k): float(v) for k, v in d.get("user_act_types", {}).items()}
        b.turn_requests = {str(k): float(v) for k, v in d.get("turn_requests", {}).items()}
        b._sys = read_system_act(b.last_system_act)
        b._fresh = bool(d.get("fresh", False))
        return b
