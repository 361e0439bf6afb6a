"""KTD-Q and KTD-SARSA: Kalman temporal differences over a linear Q, in square-root form (paper §2.5, §2.13).

θ ∈ ℝ^{A·k} follows a random walk and the reward is its noisy image through a sampled Bellman equation:

    θ_t = θ_{t-1} + v_t,  v_t ~ N(0, η·P_{t-1});      r_t = g_t(θ_t) + n_t,  n_t ~ N(0, P_n)
    KTD-Q:      g(θ) = Q_θ(s,a) − γ·max_{b allowed} (Q_θ(s',b) + o_b)   (Q_θ(s,a) on a terminal transition)
    KTD-SARSA:  g(θ) = Q_θ(s,a) − γ·(Q_θ(s',a') + o_a')                (linear: the exact Kalman filter)

with o = ``next_advice`` (0 by default): what an advised policy adds to Q(s',·) when it chooses, relative to
what the shaped reward already holds (look-ahead advice, dm_core.shaping.AdviceShaper).

with Q_θ(s,·) = Θψ(s), Θ = θ.reshape(A, k), i.e. φ(s,a) = e_a ⊗ ψ(s).

The covariance is kept as its lower Cholesky factor L (P = L Lᵀ) and never refactorised:
- prediction P ← (1+η)P is L ← √(1+η)·L;
- the 2p+1 sigma points are θ and θ ± c·L[:, j] (c = √(p+λ)), so their images need only Lᵀφ(s,a) and
  Lᵀφ(s',b), and φ is block-sparse: each is ψᵀL[block], O(k·p);
- the gain is K = L b / P_r for a vector b built from the images, and the correction P − P_r K Kᵀ =
  L (I − w wᵀ) Lᵀ with w = b/√P_r is a rank-one downdate computed as L·M, M the closed-form Cholesky
  factor of I − w wᵀ (Gill, Golub, Murray & Saunders 1974), O(p²), applied by column blocks as small
  matrix products (M is semiseparable).
For KTD-SARSA (and for a terminal or one-action KTD-Q step) g is linear and the unscented transform is
exact, so the step is the Kalman filter itself: b = Lᵀh, P_r = |b|² + P_n.

With β ≥ 0 and κ ≥ 0 the scaled UT gives P_r(1 − |w|²) ≥ P_n > 0, so the downdate cannot lose definiteness
in exact arithmetic; numerically, a step whose remaining fraction 1 − |w|² falls to ``jitter`` or below, or
whose result is not finite, is refused: ``update`` returns False, logs a warning, and changes nothing.

``KTDConfig`` fields (defaults and why in docs/learning.md):
- gamma = 0.95: dialogues are episodic (terminal transitions do not bootstrap), but with γ = 1 the KTD-Q
  observation Q(s,a) − max_b Q(s,b) of a summary-state self-loop is flat wherever a is the believed argmax,
  so a wrong argmax can persist; γ < 1 keeps a (1−γ) slope. Shaping stays policy-invariant for any γ;
- prior_var = 10: P₀ = 10·I, a prior std of Q of about √(10·|ψ|²) ≈ 8 on returns in [−30, +20];
- obs_noise = 1: P_n, the variance of a reward around the sampled Bellman equation;
- eta = 0: process noise P_v = η·P (stationary); 1e-3 tracks a changing user with ε-greedy exploration but
  harms bonus-greedy learning, whose bonus it inflates (docs/results.md, E4);
- alpha = 0.1, beta = 2, kappa = 0: scaled unscented transform (the reference KTD code's values);
- jitter = 1e-12: smallest accepted 1 − |w|² in the downdate;
- covariance = "full": P over all of θ (the paper's KTD). "per-action" keeps P block-diagonal, one k×k block per
  action, as a decoupled Kalman filter does (Puskorius & Feldkamp 1991): the same sigma points, so the
  uncertainty of Q(s',·) enters the innovation variance P_r, but the correction is applied to the taken action's
  θ_a and its block only; the bootstrap target is not corrected towards the observation, as in semi-gradient TD
  (correcting the target's blocks too, without their cross-covariance, left it over-confident and KTD-Q off Q*
  on the test chain). An update costs O(A·k + k²) instead of O(p²). It is exact while an update touches only
  a's block (a terminal step, or a's own block as the only next action); for a slot-wise action set, where
  p = A·k is in the thousands (docs/learning.md).
"""

from __future__ import annotations

import json
import logging
import struct
from dataclasses import asdict, dataclass, fields
from typing import Any, ClassVar

import numpy as np

log = logging.getLogger("dm_core.policy.ktd")

_MAGIC = b"KTD\x01"
COVARIANCES = ("full", "per-action")


@dataclass
class KTDConfig:
    """Hyper-parameters of a KTD learner (see the module docstring)."""

    gamma: float = 0.95
    prior_var: float = 10.0
    obs_noise: float = 1.0
    eta: float = 0.0
    alpha: float = 0.1
    beta: float = 2.0
    kappa: float = 0.0
    jitter: float = 1e-12
    covariance: str = "full"

    def __post_init__(self) -> None:
        if self.covariance not in COVARIANCES:
            raise ValueError(f"covariance must be one of {COVARIANCES}, got {self.covariance!r}")
        for f in self._numeric():
            setattr(self, f.name, float(getattr(self, f.name)))
        if not 0.0 <= self.gamma <= 1.0:
            raise ValueError(f"gamma must be in [0, 1], got {self.gamma}")
        if self.prior_var <= 0 or self.obs_noise <= 0:
            raise ValueError("prior_var and obs_noise must be > 0")
        if self.eta < 0 or self.alpha <= 0 or self.beta < 0 or self.kappa < 0 or self.jitter < 0:
            raise ValueError("need eta >= 0, alpha > 0, beta >= 0, kappa >= 0, jitter >= 0")
        if not all(np.isfinite(getattr(self, f.name)) for f in self._numeric()):
            raise ValueError("KTDConfig values must be finite")

    @classmethod
    def _numeric(cls) -> list[Any]:
        return [f for f in fields(cls) if f.name != "covariance"]

    @property
    def per_action(self) -> bool:
        """Whether P is kept block-diagonal, one block per action."""
        return self.covariance == "per-action"

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict[str, Any] | None) -> "KTDConfig":
        d = dict(d or {})
        unknown = set(d) - {f.name for f in fields(cls)}
        if unknown:
            raise ValueError(f"unknown KTD settings: {sorted(unknown)}")
        return cls(**d)


def chol_downdate(chol: np.ndarray, w: np.ndarray, rest: float, col_block: int = 32) -> np.ndarray:
    """Cholesky factor of L(I − w wᵀ)Lᵀ, given ``rest`` = 1 − |w|² (> 0), as L·M in O(p²) (a new array)."""
    out = np.zeros_like(chol)
    _downdate_into(chol, w, rest, out, col_block=col_block)
    return out


def _downdate_into(chol: np.ndarray, w: np.ndarray, rest: float, out: np.ndarray, scale: float = 1.0,
                   col_block: int = 32) -> np.ndarray:
    """Write ``scale``·L·M (the factor of ``scale``²·L(I − w wᵀ)Lᵀ) into ``out`` and return L·w.

    ``out`` must be another p×p array whose strict upper triangle is zero (it is left as it is).
    M is lower-triangular with M_jj = d_j = √(t_j/t_{j−1}) and M_ij = −w_i e_j (i > j), e_j = w_j/√(t_{j−1} t_j),
    where t_j = 1 − Σ_{i≤j} w_i², computed from the end as ``rest`` + Σ_{i>j} w_i² to keep small t accurate.
    M is semiseparable, so on a block J of columns (L·M)[:, J] = L[:, J] M[J, J] − (Σ_{K>J} L[:, K] w_K) e_Jᵀ:
    one small matrix product per block, over the rows where L[:, J] is nonzero, with the rank-one term
    folded in as an extra column; the running sum over later blocks is a matrix-vector product per block,
    and after the first block it is L·w, which the gain needs (so the learner never forms L·b over all of L).
    """
    p = len(w)
    w2 = w * w
    t = rest + np.concatenate((np.cumsum(w2[::-1])[::-1][1:], [0.0]))
    t_prev = t + w2
    d = np.sqrt(t / t_prev)
    ne = -(w / np.sqrt(t * t_prev))
    if scale != 1.0:
        d *= scale
        ne *= scale
    n = col_block
    first = p - (p - 1) // n * n
    nb = (p - first) // n
    blocks = np.empty((nb, n + 1, n))  # M[J, J] with −e_J as an extra row, for every full block at once
    if nb:
        wb, eb = w[first:].reshape(nb, n), ne[first:].reshape(nb, n)
        np.multiply(wb[:, :, None], eb[:, None, :], out=blocks[:, :n])
        blocks[:, :n] *= _strict_lower(n)
        diag = np.arange(n)
        blocks[:, diag, diag] = d[first:].reshape(nb, n)
        blocks[:, n] = eb
    head = np.empty((first + 1, first))
    np.multiply.outer(w[:first], ne[:first], out=head[:first])
    head[:first] *= _strict_lower(first)
    head.flat[:first * (first + 1):first + 1] = d[:first]
    head[first] = ne[:first]
    acc = np.zeros(p)
    buf = np.empty((p, n + 1))
    for b in range(nb, -1, -1):
        j0, k = (0, first) if b == 0 else (first + (b - 1) * n, n)
        a = buf[:p - j0] if k == n else np.empty((p - j0, k + 1))
        a[:, :k] = chol[j0:, j0:j0 + k]
        a[:, k] = acc[j0:]
        np.matmul(a, head if b == 0 else blocks[b - 1], out=out[j0:, j0:j0 + k])
        acc[j0:] += a[:, :k] @ w[j0:j0 + k]
    return acc


def _all_finite(a: np.ndarray) -> bool:
    """Whether every entry is finite: one sum (finite only if every term is), the entry-wise test only when the sum
    is not (overflow of finite terms)."""
    return bool(np.isfinite(a.sum()) or np.isfinite(a).all())


_STRICT_LOWER: dict[int, np.ndarray] = {}
# Above this many parameters (the pydial set's 2211, not the his set's 490) the images are taken block by block.
_BLOCKWISE_DIM = 1024
# A per-action block this small is downdated as one column block (one product: 0.06 against 0.33 ms at k = 67).
_ONE_BLOCK_UP_TO = 256


def _strict_lower(n: int) -> np.ndarray:
    """The n×n strictly lower-triangular matrix of ones (cached per size)."""
    m = _STRICT_LOWER.get(n)
    if m is None:
        m = _STRICT_LOWER[n] = np.tril(np.ones((n, n)), -1)
    return m


class KalmanTD:
    """Shared state and algebra of KTD-Q and KTD-SARSA: θ, the Cholesky factor L of P, and n_updates.

    With a full covariance ``chol`` is p×p. An accepted update writes the new L into a second p×p array and makes
    it ``chol``; the array it replaces becomes the output of the next update (two buffers in turn, so a large p
    allocates and zeroes nothing per update). So ``chol`` is overwritten two updates later: copy it to keep it.
    With ``covariance = "per-action"`` it is an (A, k, k) array, block a the factor of θ_a's covariance, updated
    in place.
    """

    kind: ClassVar[str] = ""
    _kinds: ClassVar[dict[str, type["KalmanTD"]]] = {}

    def __init_subclass__(cls, **kw: Any) -> None:
        super().__init_subclass__(**kw)
        if cls.kind:
            KalmanTD._kinds[cls.kind] = cls

    def __init__(self, n_actions: int, n_features: int, config: KTDConfig | None = None) -> None:
        if n_actions < 1 or n_features < 1:
            raise ValueError("n_actions and n_features must be >= 1")
        self.n_actions = int(n_actions)
        self.n_features = int(n_features)
        self._config = config if config is not None else KTDConfig()
        self.dim = self.n_actions * self.n_features
        self.theta = np.zeros(self.dim)
        prior = np.tile(np.eye(self.n_features), (self.n_actions, 1, 1)) if self.per_action else np.eye(self.dim)
        self.chol = np.sqrt(self._config.prior_var) * prior
        self.n_updates = 0
        self._spare: np.ndarray | None = None  # the next update's output: zero above the diagonal
        self._made: np.ndarray | None = None   # the last L an update wrote (reused once it is replaced)

    @property
    def config(self) -> KTDConfig:
        return self._config

    @property
    def per_action(self) -> bool:
        """Whether ``chol`` holds one block per action (fixed when the learner is made)."""
        return self._config.per_action

    @config.setter
    def config(self, config: KTDConfig) -> None:
        """New settings for the next updates; the covariance's structure is the learner's and cannot change."""
        if config.covariance != self._config.covariance:
            raise ValueError(f"this learner keeps a {self._config.covariance} covariance; settings with "
                             f"covariance = {config.covariance!r} need a new learner")
        self._config = config

    @property
    def cov(self) -> np.ndarray:
        """P = L Lᵀ (a fresh p×p array)."""
        if not self.per_action:
            return self.chol @ self.chol.T
        k, out = self.n_features, np.zeros((self.dim, self.dim))
        for a, block in enumerate(self.chol):
            out[a * k:(a + 1) * k, a * k:(a + 1) * k] = block @ block.T
        return out

    def _psi(self, psi: Any) -> np.ndarray:
        x = np.asarray(psi, dtype=float)
        if x.shape != (self.n_features,):
            raise ValueError(f"features must have shape ({self.n_features},), got {x.shape}")
        return x

    def _action(self, a: Any) -> int:
        i = int(a)
        if not 0 <= i < self.n_actions:
            raise ValueError(f"action {a} out of range [0, {self.n_actions})")
        return i

    def _block_image(self, chol: np.ndarray, psi: np.ndarray, a: int, scale: float = 1.0) -> np.ndarray:
        """``scale``·Lᵀφ(s,a) = ``scale``·L[block a]ᵀψ, using that L is lower-triangular (columns past the block
        are zero)."""
        k = self.n_features
        out = np.zeros(self.dim)
        start, end = (a * k, (a + 1) * k) if self.per_action else (0, (a + 1) * k)
        out[start:end] = psi @ (chol[a] if self.per_action else chol[a * k:end, :end])
        if scale != 1.0:
            out[start:end] *= scale
        return out

    def _images(self, chol: np.ndarray, psi: np.ndarray, actions: np.ndarray | None = None) -> np.ndarray:
        """Lᵀφ(s,b) for every action b (or each of ``actions``), as an (A, p) array; for a per-action covariance only
        each one's own block, L_bᵀψ, as an (A, k) array (the rest is zero). Past ``_BLOCKWISE_DIM``
        parameters block by block (``_block_images``), which skips the products over L's zeros and the actions not
        asked for; below it one stacked product, which costs less than a Python loop. Both give the same values up to
        rounding (the same bits on some CPUs' BLAS kernels, not on all)."""
        if self.per_action:
            out = psi @ chol
            return out if actions is None else out[actions]
        if self.dim > _BLOCKWISE_DIM:
            return self._block_images(chol, psi, actions)
        out = psi @ chol.reshape(self.n_actions, self.n_features, self.dim)
        return out if actions is None else out[actions]

    def _block_images(self, chol: np.ndarray, psi: np.ndarray, actions: np.ndarray | None = None) -> np.ndarray:
        """``_images`` block by block as ``_block_image``: the same values as ``psi @ L.reshape(A, F, p)``."""
        rows = range(self.n_actions) if actions is None else np.asarray(actions).tolist()
        out = np.empty((len(rows), self.dim))
        for i, a in enumerate(rows):
            out[i] = self._block_image(chol, psi, a)
        return out

    def q_values(self, psi: Any) -> tuple[np.ndarray, np.ndarray]:
        """Posterior mean Θψ and variance φ(s,a)ᵀPφ(s,a) of Q(s,·) for every action."""
        x = self._psi(psi)
        u = self._images(self.chol, x)
        return self.theta.reshape(self.n_actions, self.n_features) @ x, np.einsum("ap,ap->a", u, u)

    def sample_q(self, psi: Any, rng: np.random.Generator) -> np.ndarray:
        """Q(s,·) under one draw θ̃ = θ̂ + L z, z ~ N(0, I) (Thompson sampling)."""
        x = self._psi(psi)
        z = rng.standard_normal(self.dim)
        u = self._images(self.chol, x)
        noise = np.einsum("ak,ak->a", u, z.reshape(u.shape)) if self.per_action else u @ z
        return self.theta.reshape(self.n_actions, self.n_features) @ x + noise

    def _scale(self) -> float:
        """The prediction P ← (1+η)P as a factor s of L (L ← s·L), which the images and the downdate apply."""
        eta = self.config.eta
        return float(np.sqrt(1.0 + eta)) if eta > 0 else 1.0

    def _correct(self, scale: float, reward: float, r_hat: float, p_r: float, b: np.ndarray,
                 rest: float, action: int) -> bool:
        """Apply θ += L b (r − r̂)/P_r and L ← chol(P − P_r K Kᵀ) with L the predicted factor ``scale``·``chol``,
        or refuse; ``rest`` = P_r·(1 − |w|²). L·b comes out of the downdate (√P_r·s·L w)."""
        with np.errstate(all="ignore"):
            if not (np.isfinite(p_r) and p_r > 0 and np.isfinite(r_hat) and np.isfinite(rest)):
                return self._refuse("innovation variance not finite and positive")
            frac = rest / p_r
            if not frac > self.config.jitter:
                return self._refuse(f"downdate would lose positive-definiteness (1-|w|^2 = {frac:.3g})")
            if self.per_action:
                return self._correct_block(scale, reward, r_hat, p_r, b, frac, action)
            out = self._spare
            if out is None or out is self.chol or out.shape != self.chol.shape:
                out = self._spare = np.zeros_like(self.chol)
            sqrt_pr = np.sqrt(p_r)
            lw = _downdate_into(self.chol, b / sqrt_pr, frac, out, scale)
            theta = self.theta + lw * (scale * sqrt_pr * ((reward - r_hat) / p_r))
            if not (np.isfinite(theta).all() and _all_finite(out)):
                return self._refuse("non-finite result")
        old, self.theta, self.chol = self.chol, theta, out
        self._spare, self._made = (old if old is self._made else None), out
        self.n_updates += 1
        return True

    def _correct_block(self, scale: float, reward: float, r_hat: float, p_r: float, b: np.ndarray,
                       frac: float, action: int) -> bool:
        """``_correct`` for a per-action covariance: θ_a and its block only, for the action a taken, downdated by w_a
        (1 − |w_a|² = ``frac`` + the other blocks' |w_d|², so > 0); the other blocks are only scaled."""
        sqrt_pr = np.sqrt(p_r)
        w = (b / sqrt_pr).reshape(self.n_actions, self.n_features)
        w2 = np.einsum("ak,ak->a", w, w)
        rest_a = frac + float(w2.sum() - w2[action])
        k = self.n_features
        block = np.zeros((k, k))
        lw = _downdate_into(self.chol[action], w[action], rest_a, block, scale,
                            col_block=k if k <= _ONE_BLOCK_UP_TO else 32)
        theta = self.theta.copy()
        theta[action * k:(action + 1) * k] += lw * (scale * sqrt_pr * ((reward - r_hat) / p_r))
        if not (np.isfinite(theta).all() and _all_finite(block)):
            return self._refuse("non-finite result")
        if scale != 1.0:
            self.chol *= scale
        self.chol[action] = block
        self.theta = theta
        self.n_updates += 1
        return True

    def _refuse(self, why: str) -> bool:
        log.warning("%s update %d refused: %s; state unchanged", self.kind, self.n_updates + 1, why)
        return False

    def _linear_step(self, scale: float, reward: float, r_hat: float, b: np.ndarray, action: int) -> bool:
        p_n = self.config.obs_noise
        with np.errstate(all="ignore"):
            p_r = float(b @ b) + p_n
        return self._correct(scale, reward, r_hat, p_r, b, p_n, action)

    def update(self, psi: Any, action: int, reward: float, psi_next: Any = None, mask_next: Any = None,
               terminal: bool = False, next_action: int | None = None, next_advice: Any = None) -> bool:
        raise NotImplementedError

    def _advice(self, next_advice: Any) -> np.ndarray:
        if next_advice is None:
            return np.zeros(self.n_actions)
        o = np.asarray(next_advice, dtype=float)
        if o.shape != (self.n_actions,):
            raise ValueError(f"next_advice must have shape ({self.n_actions},), got {o.shape}")
        return o

    def _tril(self) -> np.ndarray:
        """L's lower triangle as one vector (block by block for a per-action covariance)."""
        if self.per_action:
            return self.chol[(slice(None),) + np.tril_indices(self.n_features)].ravel()
        return self.chol[np.tril_indices(self.dim)]

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe state; ``from_dict`` restores it bit for bit."""
        return {"kind": self.kind, "n_actions": self.n_actions, "n_features": self.n_features,
                "config": self.config.to_dict(), "n_updates": self.n_updates,
                "theta": self.theta.tolist(), "chol": self._tril().tolist()}

    @classmethod
    def _build(cls, head: dict[str, Any], theta: np.ndarray, tril: np.ndarray) -> "KalmanTD":
        target = KalmanTD._kinds.get(head.get("kind", ""))
        if target is None:
            raise ValueError(f"unknown learner kind {head.get('kind')!r}")
        if cls is not KalmanTD and target is not cls:
            raise ValueError(f"expected a {cls.kind} state, got {head['kind']!r}")
        obj = target(int(head["n_actions"]), int(head["n_features"]), KTDConfig.from_dict(head["config"]))
        p, k = obj.dim, obj.n_features
        size = obj.n_actions * k * (k + 1) // 2 if obj.per_action else p * (p + 1) // 2
        if theta.shape != (p,) or tril.shape != (size,):
            raise ValueError("learner state has the wrong size")
        chol = np.zeros_like(obj.chol)
        if obj.per_action:
            chol[(slice(None),) + np.tril_indices(k)] = tril.reshape(obj.n_actions, -1)
        else:
            chol[np.tril_indices(p)] = tril
        obj.theta, obj.chol, obj.n_updates = theta, chol, int(head["n_updates"])
        return obj

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "KalmanTD":
        """Rebuild a learner from ``to_dict`` (on ``KalmanTD``, whichever kind it names)."""
        return cls._build(d, np.asarray(d["theta"], dtype=float), np.asarray(d["chol"], dtype=float))

    def to_bytes(self) -> bytes:
        """Compact binary state: magic, a JSON header, then float64 θ and the lower triangle of L."""
        head = json.dumps({"kind": self.kind, "n_actions": self.n_actions, "n_features": self.n_features,
                           "config": self.config.to_dict(), "n_updates": self.n_updates}).encode()
        tril = self._tril()
        return b"".join((_MAGIC, struct.pack("<I", len(head)), head,
                         self.theta.astype("<f8").tobytes(), tril.astype("<f8").tobytes()))

    @classmethod
    def from_bytes(cls, data: bytes) -> "KalmanTD":
        """Rebuild a learner from ``to_bytes``."""
        if data[:4] != _MAGIC:
            raise ValueError("not a KTD state")
        (n,) = struct.unpack("<I", data[4:8])
        head = json.loads(data[8:8 + n].decode())
        body = np.frombuffer(data, dtype="<f8", offset=8 + n).astype(float)
        p = int(head["n_actions"]) * int(head["n_features"])
        return cls._build(head, body[:p].copy(), body[p:].copy())


def ktd_class(kind: str) -> type[KalmanTD]:
    """The KTD learner class of a ``kind`` (each subclass registers itself by its ``kind``)."""
    cls = KalmanTD._kinds.get(kind)
    if cls is None:
        raise ValueError(f"unknown learner {kind!r} (expected one of {sorted(KalmanTD._kinds)})")
    return cls


def learner_from_dict(d: dict[str, Any]) -> KalmanTD:
    """A KTD-Q or KTD-SARSA learner from its dict, by ``kind``."""
    return KalmanTD.from_dict(d)


class KTDQ(KalmanTD):
    """Off-policy KTD-Q: the Bellman optimality equation through the scaled unscented transform."""

    kind = "ktdq"

    def update(self, psi: Any, action: int, reward: float, psi_next: Any = None, mask_next: Any = None,
               terminal: bool = False, next_action: int | None = None, next_advice: Any = None) -> bool:
        """One transition (``next_action`` is ignored); False if refused, leaving the state as it was."""
        x, a = self._psi(psi), self._action(action)
        bootstrap = not terminal and psi_next is not None
        xn = self._psi(psi_next) if bootstrap else None
        offset = self._advice(next_advice) if bootstrap else None
        allowed = np.arange(self.n_actions)
        if bootstrap and mask_next is not None:
            m = np.asarray(mask_next, dtype=bool)
            if m.shape != (self.n_actions,) or not m.any():
                raise ValueError("mask_next must have n_actions entries, at least one True")
            allowed = np.flatnonzero(m)
        if not (np.isfinite(reward) and np.isfinite(x).all() and (xn is None or np.isfinite(xn).all())
                and (offset is None or np.isfinite(offset).all())):
            return self._refuse("non-finite reward, features or advice")
        cfg = self.config
        s = self._scale()
        theta = self.theta.reshape(self.n_actions, self.n_features)
        u = self._block_image(self.chol, x, a, s)
        q_sa = float(theta[a] @ x)
        if xn is None:
            return self._linear_step(s, reward, q_sa, u, a)
        g = cfg.gamma
        if len(allowed) == 1:
            b = int(allowed[0])
            return self._linear_step(s, reward, q_sa - g * (float(theta[b] @ xn) + offset[b]),
                                     u - g * self._block_image(self.chol, xn, b, s), a)
        with np.errstate(all="ignore"):
            q_next = theta[allowed] @ xn
            if next_advice is not None:
                q_next = q_next + offset[allowed]
            r0 = q_sa - g * q_next.max()
            if self.per_action:
                return self._unscented_blocks(s, float(reward), x, a, xn, allowed, q_sa, q_next, r0)
            c = _sigma_spread(cfg, self.dim)
            v = self._images(self.chol, xn, allowed)
            if s != 1.0:
                v *= s
            rp = q_sa + c * u - g * (q_next[:, None] + c * v).max(axis=0)
            rm = q_sa - c * u - g * (q_next[:, None] - c * v).max(axis=0)
            r_hat, p_r, rest, b = _unscented(cfg, self.dim, r0, rp, rm)
        return self._correct(s, float(reward), r_hat, p_r, b, rest, a)

    def _unscented_blocks(self, s: float, reward: float, x: np.ndarray, a: int, xn: np.ndarray, allowed: np.ndarray,
                          q_sa: float, q_next: np.ndarray, r0: float) -> bool:
        """The unscented step of ``update`` for a per-action covariance, over the sigma points that move g: those
        of the taken action's block and of the allowed next actions' blocks (the others leave g at r0). A sigma
        point of block d moves Q(s',d) only, so the max over the others is the best or the second-best mean."""
        cfg, k, g = self.config, self.n_features, self.config.gamma
        c = _sigma_spread(cfg, self.dim)
        v = self._images(self.chol, xn, allowed)
        u = x @ self.chol[a]
        if s != 1.0:
            v *= s
            u *= s
        best = int(np.argmax(q_next))
        others = np.full(len(allowed), q_next[best])
        without_best = q_next.copy()
        without_best[best] = -np.inf
        others[best] = without_best.max()
        rp = q_sa - g * np.maximum(q_next[:, None] + c * v, others[:, None])
        rm = q_sa - g * np.maximum(q_next[:, None] - c * v, others[:, None])
        hit = np.flatnonzero(allowed == a)
        if hit.size:
            rp[hit[0]] += c * u
            rm[hit[0]] -= c * u
            blocks = allowed
        else:
            rp, rm = np.vstack((rp, r0 + c * u)), np.vstack((rm, r0 - c * u))
            blocks = np.append(allowed, a)
        r_hat, p_r, rest, b_active = _unscented(cfg, self.dim, r0, rp.ravel(), rm.ravel())
        b = np.zeros((self.n_actions, k))
        b[blocks] = b_active.reshape(len(blocks), k)
        return self._correct(s, reward, r_hat, p_r, b.ravel(), rest, a)


def _sigma_spread(cfg: KTDConfig, p: int) -> float:
    """c = √(p + λ): the sigma points are θ ± c·L[:, j]."""
    lam = cfg.alpha ** 2 * (p + cfg.kappa) - p
    return float(np.sqrt(p + lam))


def _unscented(cfg: KTDConfig, p: int, r0: float, rp: np.ndarray, rm: np.ndarray) -> tuple[float, float, float,
                                                                                                np.ndarray]:
    """The scaled unscented transform of g from its images: r0 at θ, ``rp`` and ``rm`` at θ ± c·L[:, j] for the
    sigma points given; the other p − len(rp) pairs are at r0. Returns r̂, P_r, the downdate's P_r(1 − |w|²)
    (computed so that it is ≥ P_n) and the vector b (L b the cross-covariance) over the given columns."""
    lam = cfg.alpha ** 2 * (p + cfg.kappa) - p
    c = _sigma_spread(cfg, p)
    wm0 = lam / (p + lam)
    wc0 = wm0 + 1.0 - cfg.alpha ** 2 + cfg.beta
    wi = 0.5 / (p + lam)
    n_rest = p - len(rp)
    r_hat = wm0 * r0 + wi * (rp.sum() + rm.sum() + 2 * n_rest * r0)
    ep, em, e0 = rp - r_hat, rm - r_hat, r0 - r_hat
    p_r = wc0 * e0 ** 2 + wi * (ep @ ep + em @ em + 2 * n_rest * e0 ** 2) + cfg.obs_noise
    rest = wc0 * e0 ** 2 + 0.5 * wi * (float((ep + em) @ (ep + em)) + 4 * n_rest * e0 ** 2) + cfg.obs_noise
    return float(r_hat), float(p_r), float(rest), (c * wi) * (rp - rm)


class KTDSARSA(KalmanTD):
    """On-policy KTD-SARSA: the evaluation equation is linear in θ, so this is the exact Kalman filter."""

    kind = "ktdsarsa"

    def update(self, psi: Any, action: int, reward: float, psi_next: Any = None, mask_next: Any = None,
               terminal: bool = False, next_action: int | None = None, next_advice: Any = None) -> bool:
        """One transition; ``next_action`` a' is required unless terminal. False if refused."""
        x, a = self._psi(psi), self._action(action)
        bootstrap = not terminal and psi_next is not None
        if bootstrap and next_action is None:
            raise ValueError("KTD-SARSA needs next_action on a non-terminal transition")
        xn = self._psi(psi_next) if bootstrap else None
        an = self._action(next_action) if bootstrap else 0
        offset = float(self._advice(next_advice)[an]) if bootstrap else 0.0
        if not (np.isfinite(reward) and np.isfinite(x).all() and (xn is None or np.isfinite(xn).all())
                and np.isfinite(offset)):
            return self._refuse("non-finite reward, features or advice")
        s = self._scale()
        theta = self.theta.reshape(self.n_actions, self.n_features)
        b = self._block_image(self.chol, x, a, s)
        r_hat = float(theta[a] @ x)
        if xn is not None:
            g = self.config.gamma
            b = b - g * self._block_image(self.chol, xn, an, s)
            r_hat -= g * (float(theta[an] @ xn) + offset)
        return self._linear_step(s, float(reward), r_hat, b, a)
