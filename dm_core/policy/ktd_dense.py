"""Textbook dense KTD step (fresh Cholesky, 2p+1 sigma points): the reference the square-root filter is
checked against in the tests and timed against in bench/ktd.py. Not used by the learner itself."""

from __future__ import annotations

import numpy as np


def dense_ktd_step(theta: np.ndarray, cov: np.ndarray, h_now: np.ndarray, h_next: np.ndarray | None,
                   reward: float, cfg, only: slice | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Textbook KTD: P ← (1+η)P, Cholesky, 2p+1 sigma points, images through g, Kalman correction (of the
    parameters in ``only`` and their block of P alone, if given: the per-action covariance's step)."""
    p = len(theta)
    cov = (1.0 + cfg.eta) * cov
    lam = cfg.alpha ** 2 * (p + cfg.kappa) - p
    s = np.linalg.cholesky((p + lam) * cov)
    x = np.vstack([theta, theta + s.T, theta - s.T])
    wm = np.full(2 * p + 1, 0.5 / (p + lam))
    wc = wm.copy()
    wm[0] = lam / (p + lam)
    wc[0] = wm[0] + 1 - cfg.alpha ** 2 + cfg.beta
    images = x @ h_now
    if h_next is not None:
        images = images - cfg.gamma * (x @ h_next).max(axis=1)
    r_hat = wm @ images
    p_r = wc @ (images - r_hat) ** 2 + cfg.obs_noise
    gain = ((x - theta) * (wc * (images - r_hat))[:, None]).sum(axis=0) / p_r
    if only is not None:
        kept = np.zeros_like(gain)
        kept[only] = gain[only]
        gain = kept
    return theta + gain * (reward - r_hat), cov - p_r * np.outer(gain, gain)
