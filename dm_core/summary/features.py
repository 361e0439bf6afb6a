"""The linear basis ψ(s) over summary states and the per-action block form φ(s,a) = e_a ⊗ ψ(s) (paper §2.7).

ψ(s), in this order (49 features with the defaults):
- 1 bias;
- 9 Gaussian RBFs on (b(h1), b(h2)), centres on the grid ``rbf_centres`` × ``rbf_centres`` (default
  {0, 0.5, 1}²), width ``rbf_sigma`` (default 0.3);
- 14 one-hot last-uact (``UACT_TYPES``), 4 one-hot p-status, 7 one-hot h-status;
- 1 requests pending;
- 6 one-hot turn buckets, split at ``turn_edges`` (default turns 0–1, 2–3, 4–5, 6–8, 9–12, 13+);
- 4 one-hot counts of the distinct venues offered, split at ``offer_edges`` (default 0, 1, 2, 3+), and
  3 one-hot counts of the system's repeated acts in a row, split at ``repeat_edges`` (default 0, 1, 2+):
  without them a learner cannot tell a first offer from the fifth, nor a question from the same question
  asked again, and cycles through offers (issue 11); empty edges leave a group out;
- with ``slots`` (the slots of a slot-wise action set, e.g. ``pydial``), 2 per slot: the masses of the slot's two
  top values (``SummaryState.slots``): slot-wise actions differ only by slot, so a learner must see each one;
- with ``score_feature=True``, 1 more: the dialogue's appraisal sum times ``score_scale``. Shaping with the
  cumulative potential Φ(x) = λ·Σψ (paper §2.12 A) is policy-invariant only when the learner's state x
  includes that score; the shaped optimum is Q*(s,a) − λ·score, which a scaled feature represents exactly
  too. The default scale 0.2 brings a dialogue's typical score (within ±5) to the [−1, 1] range of the other
  features; unscaled, its prior variance dominates and some seeds linger on poor policies (docs/results.md).

``to_dict`` writes ``version`` 2. A dict without ``version`` is a version-1 map (before the offer and repeat
groups, turns split at 3 and 8 unless it says otherwise) and loads with that layout, so policies saved
before keep their meaning; an unknown version is refused.
"""

from __future__ import annotations

from bisect import bisect_right

from typing import Any, Sequence

import numpy as np

from dm_core.summary.actions import SUMMARY_ACTIONS
from dm_core.summary.state import H_STATUSES, P_STATUSES, UACT_TYPES, SummaryState

FEATURE_MAP_VERSION = 2


class FeatureMap:
    """ψ(s) of dimension ``n_features``; Q(s,·) = Θ ψ(s) with Θ = θ.reshape(n_actions, n_features)."""

    def __init__(self, actions: Sequence[str] = SUMMARY_ACTIONS, rbf_centres: Sequence[float] = (0.0, 0.5, 1.0),
                 rbf_sigma: float = 0.3, turn_edges: Sequence[int] = (2, 4, 6, 9, 13),
                 offer_edges: Sequence[int] = (1, 2, 3), repeat_edges: Sequence[int] = (1, 2),
                 score_feature: bool = False, score_scale: float = 0.2, slots: Sequence[str] = ()) -> None:
        self.actions = tuple(actions)
        self.slots = tuple(slots)
        self.score_feature = bool(score_feature)
        self.score_scale = float(score_scale)
        self.rbf_centres = tuple(float(c) for c in rbf_centres)
        self.rbf_sigma = float(rbf_sigma)
        self.turn_edges = tuple(int(t) for t in turn_edges)
        self.offer_edges = tuple(int(t) for t in offer_edges)
        self.repeat_edges = tuple(int(t) for t in repeat_edges)
        for group, edges in (("turn", self.turn_edges), ("offer", self.offer_edges), ("repeat", self.repeat_edges)):
            if any(b <= a for a, b in zip(edges, edges[1:])):
                raise ValueError(f"{group}_edges must be increasing, got {list(edges)}")
        c = np.array(self.rbf_centres)
        self._cx, self._cy = (g.ravel() for g in np.meshgrid(c, c, indexing="ij"))
        self._uact = {t: i for i, t in enumerate(UACT_TYPES)}
        self._p = {t: i for i, t in enumerate(P_STATUSES)}
        self._h = {t: i for i, t in enumerate(H_STATUSES)}
        n_rbf = len(self._cx)
        self._o_rbf = 1
        self._o_uact = self._o_rbf + n_rbf
        self._o_p = self._o_uact + len(UACT_TYPES)
        self._o_h = self._o_p + len(P_STATUSES)
        self._o_req = self._o_h + len(H_STATUSES)
        self._o_turn = self._o_req + 1
        self._o_offers = self._o_turn + len(self.turn_edges) + 1
        self._o_repeats = self._o_offers + _group_size(self.offer_edges)
        self._o_slots = self._o_repeats + _group_size(self.repeat_edges)
        self._o_score = self._o_slots + 2 * len(self.slots)
        self.n_features = self._o_score + int(self.score_feature)
        self.n_actions = len(self.actions)
        self.dim = self.n_actions * self.n_features
        self._last: tuple[SummaryState, np.ndarray] | None = None

    @property
    def feature_names(self) -> list[str]:
        names = ["bias"] + [f"rbf({x:g},{y:g})" for x, y in zip(self._cx, self._cy)]
        names += [f"uact={t}" for t in UACT_TYPES] + [f"p={t}" for t in P_STATUSES]
        names += [f"h={t}" for t in H_STATUSES] + ["requests_pending"]
        for group, edges in (("turn", self.turn_edges), ("offers", self.offer_edges), ("repeats", self.repeat_edges)):
            if group == "turn" or edges:
                names += [f"{group}>={b}" for b in (0,) + edges]
        names += [f"{s}:{rank}" for s in self.slots for rank in ("top", "second")]
        if self.score_feature:
            names.append("appraisal_sum")
        return names

    def features(self, state: SummaryState) -> np.ndarray:
        """ψ(s) as a float64 vector of length n_features (a fresh array; the last state's ψ is remembered)."""
        last = self._last
        if last is not None and last[0] == state:
            return last[1].copy()
        psi = self._features(state)
        self._last = (state, psi.copy())
        return psi

    def _features(self, state: SummaryState) -> np.ndarray:
        psi = np.zeros(self.n_features)
        psi[0] = 1.0
        d2 = (self._cx - state.top) ** 2 + (self._cy - state.second) ** 2
        psi[self._o_rbf:self._o_uact] = np.exp(-d2 / (2.0 * self.rbf_sigma ** 2))
        psi[self._o_uact + self._uact.get(state.last_uact, self._uact["null"])] = 1.0
        psi[self._o_p + self._p[state.p_status]] = 1.0
        psi[self._o_h + self._h[state.h_status]] = 1.0
        psi[self._o_req] = 1.0 if state.requests_pending else 0.0
        psi[self._o_turn + bisect_right(self.turn_edges, state.turn)] = 1.0
        if self.offer_edges:
            psi[self._o_offers + bisect_right(self.offer_edges, state.offers)] = 1.0
        if self.repeat_edges:
            psi[self._o_repeats + bisect_right(self.repeat_edges, state.repeats)] = 1.0
        if self.slots:
            if len(state.slots) != 2 * len(self.slots):
                raise ValueError(f"the feature map needs the top two masses of {len(self.slots)} slots, "
                                 f"the state has {len(state.slots)} values")
            psi[self._o_slots:self._o_score] = state.slots
        if self.score_feature:
            psi[self._o_score] = state.appraisal_sum * self.score_scale
        return psi

    def phi(self, state: SummaryState, action: int | str) -> np.ndarray:
        """φ(s,a) = e_a ⊗ ψ(s), of length dim."""
        a = self.actions.index(action) if isinstance(action, str) else int(action)
        out = np.zeros(self.dim)
        out[a * self.n_features:(a + 1) * self.n_features] = self.features(state)
        return out

    def to_dict(self) -> dict[str, Any]:
        d = {"version": FEATURE_MAP_VERSION, "actions": list(self.actions), "rbf_centres": list(self.rbf_centres),
             "rbf_sigma": self.rbf_sigma, "turn_edges": list(self.turn_edges), "offer_edges": list(self.offer_edges),
             "repeat_edges": list(self.repeat_edges), "score_feature": self.score_feature,
             "score_scale": self.score_scale}
        if self.slots:
            d["slots"] = list(self.slots)
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "FeatureMap":
        """The map ``to_dict`` wrote; a dict without ``version`` is a version-1 map (module docstring)."""
        version = d.get("version", 1)
        if version not in (1, FEATURE_MAP_VERSION):
            raise ValueError(f"feature map version {version!r} is not known to this code "
                             f"(it reads versions 1 and {FEATURE_MAP_VERSION})")
        keys = ("actions", "rbf_centres", "rbf_sigma", "turn_edges", "offer_edges", "repeat_edges", "score_feature",
                "slots")
        kwargs: dict[str, Any] = {k: d[k] for k in keys if k in d}
        if version == 1:
            kwargs.setdefault("turn_edges", (3, 8))
            kwargs.update(offer_edges=(), repeat_edges=())
        return cls(**kwargs, score_scale=float(d.get("score_scale", 1.0)))

def _group_size(edges: Sequence[int]) -> int:
    return len(edges) + 1 if edges else 0
