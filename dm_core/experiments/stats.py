"""Statistics for the study: bootstrap intervals over seeds, Welch's and Fisher's tests with Holm correction,
effect sizes."""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np


def _t_quantile(df: int, q: float = 0.975) -> float:
    try:
        from scipy import stats
        return float(stats.t.ppf(q, df))
    except ImportError:  # normal approximation without scipy
        return 1.959963984540054


def mean_ci(values: Sequence[float] | np.ndarray) -> tuple[float, float]:
    """Mean and half-width of the 95% Student-t confidence interval (0 for a single value)."""
    a = np.asarray(values, dtype=float)
    a = a[np.isfinite(a)]
    if a.size == 0:
        return float("nan"), float("nan")
    if a.size == 1:
        return float(a[0]), 0.0
    return float(a.mean()), float(_t_quantile(a.size - 1) * a.std(ddof=1) / math.sqrt(a.size))


MIN_SEEDS = 10  # below this many seeds per condition, the report gives no interval and no test


def bootstrap_ci(values: Sequence[float] | np.ndarray, level: float = 0.95, seed: int = 0,
                 n_resamples: int = 9999) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean over seeds (axis 0) and the BCa bootstrap interval (scipy.stats.bootstrap, seeded), per column.

    Resampling seeds keeps every bound within the range of the per-seed values, so a rate's interval stays in
    [0, 1]. A column whose values are all equal has the interval [v, v]; with fewer than 2 values it is NaN.
    """
    from scipy import stats

    a = np.asarray(values, dtype=float)
    flat = a.reshape(a.shape[0], -1)
    n = flat.shape[0]
    mean = flat.mean(axis=0) if n else np.full(flat.shape[1], np.nan)
    lo, hi = mean.copy(), mean.copy()
    if n < 2:
        lo[:], hi[:] = np.nan, np.nan
    else:
        varying = np.flatnonzero(flat.max(axis=0) > flat.min(axis=0))
        if varying.size:
            res = stats.bootstrap((flat[:, varying],), np.mean, axis=0, vectorized=True, method="BCa",
                                  confidence_level=level, n_resamples=n_resamples, rng=np.random.default_rng(seed))
            lo[varying], hi[varying] = res.confidence_interval.low, res.confidence_interval.high
    return mean.reshape(a.shape[1:]), lo.reshape(a.shape[1:]), hi.reshape(a.shape[1:])


def bootstrap_diff_ci(a: Sequence[float], b: Sequence[float], level: float = 0.95, seed: int = 0,
                      n_resamples: int = 9999) -> tuple[float, float, float]:
    """mean(a) − mean(b) and its BCa bootstrap interval, the seeds of each group resampled independently."""
    from scipy import stats

    a, b = np.asarray(a, float), np.asarray(b, float)
    diff = float(a.mean() - b.mean())
    if a.size < 2 or b.size < 2:
        return diff, float("nan"), float("nan")
    if a.min() == a.max() and b.min() == b.max():
        return diff, diff, diff
    res = stats.bootstrap((a, b), lambda x, y, axis=-1: x.mean(axis=axis) - y.mean(axis=axis), vectorized=True,
                          method="BCa", confidence_level=level, n_resamples=n_resamples,
                          rng=np.random.default_rng(seed))
    return diff, float(res.confidence_interval.low), float(res.confidence_interval.high)


def fisher_exact(k_a: int, n_a: int, k_b: int, n_b: int) -> float:
    """Two-sided p of Fisher's exact test that k_a of n_a and k_b of n_b come from the same rate."""
    from scipy import stats

    return float(stats.fisher_exact([[k_a, n_a - k_a], [k_b, n_b - k_b]]).pvalue)


def proportion_ci(successes: int, n: int) -> tuple[float, float]:
    """Rate and half-width of the 95% Wilson interval, reported as (centre-free) rate ± half-width."""
    if n == 0:
        return float("nan"), float("nan")
    p = successes / n
    z = 1.959963984540054
    denom = 1 + z * z / n
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return p, half


def welch(a: Sequence[float], b: Sequence[float]) -> tuple[float, float]:
    """Welch's two-sided t-test of mean(a) != mean(b): (t, p)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if a.size < 2 or b.size < 2:
        return float("nan"), float("nan")
    va, vb = a.var(ddof=1) / a.size, b.var(ddof=1) / b.size
    if va + vb == 0:
        return (0.0, 1.0) if a.mean() == b.mean() else (math.copysign(math.inf, a.mean() - b.mean()), 0.0)
    t = (a.mean() - b.mean()) / math.sqrt(va + vb)
    df = (va + vb) ** 2 / (va * va / (a.size - 1) + vb * vb / (b.size - 1))
    try:
        from scipy import stats
        p = float(2 * stats.t.sf(abs(t), df))
    except ImportError:
        p = math.erfc(abs(t) / math.sqrt(2))
    return float(t), p


def holm(pvalues: Sequence[float]) -> list[float]:
    """Holm–Bonferroni adjusted p-values (same order as given; NaN stays NaN)."""
    idx = [i for i, p in enumerate(pvalues) if not math.isnan(p)]
    order = sorted(idx, key=lambda i: pvalues[i])
    adjusted = [float("nan")] * len(pvalues)
    running = 0.0
    m = len(order)
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * pvalues[i]))
        adjusted[i] = running
    return adjusted


def cohens_d(a: Sequence[float], b: Sequence[float]) -> float:
    """Standardised mean difference with the pooled standard deviation."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if a.size < 2 or b.size < 2:
        return float("nan")
    pooled = math.sqrt(((a.size - 1) * a.var(ddof=1) + (b.size - 1) * b.var(ddof=1)) / (a.size + b.size - 2))
    return float((a.mean() - b.mean()) / pooled) if pooled > 0 else 0.0


def block_means(values: np.ndarray, block: int) -> np.ndarray:
    """Means over consecutive blocks of ``block`` dialogues along the last axis (a partial last block dropped)."""
    n = values.shape[-1] // block
    return values[..., : n * block].reshape(*values.shape[:-1], n, block).mean(axis=-1)
