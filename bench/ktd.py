"""Time per KTD-Q / KTD-SARSA update against the parameter count: square-root form vs. the naive dense form.

The naive ("before") step is the textbook one: P ← (1+η)P, a fresh Cholesky of (p+λ)P, 2p+1 dense sigma
points pushed through g, the Kalman correction P − P_r K Kᵀ. Times are process CPU time, so run
with one BLAS thread: ``OMP_NUM_THREADS=1 .venv/bin/python bench/ktd.py``
(``--sizes 100 200 --repeats 50`` for a quick look; ``--covariance per-action`` times the block-diagonal
learners instead, without the naive step).
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np

from dm_core.policy.ktd import KTDQ, KTDSARSA, KTDConfig
from dm_core.policy.ktd_dense import dense_ktd_step


def transitions(n, n_actions, k, rng):
    out = []
    for _ in range(n):
        psi = (rng.random(k) < 0.15) * rng.random(k)
        psi[0] = 1.0
        nxt = (rng.random(k) < 0.15) * rng.random(k)
        nxt[0] = 1.0
        out.append((psi, int(rng.integers(n_actions)), float(rng.normal()), nxt, int(rng.integers(n_actions))))
    return out


def per_update(fn, data):
    """Process CPU seconds per call (steadier than wall time on a shared machine; one BLAS thread assumed)."""
    t0 = time.process_time()
    for d in data:
        fn(*d)
    return (time.process_time() - t0) / len(data)


def bench(p, n_actions, repeats, rng, naive=True, covariance="full"):
    k = p // n_actions
    cfg = KTDConfig(eta=1e-3, covariance=covariance)
    data = transitions(repeats, n_actions, k, rng)
    mask = np.ones(n_actions, bool)
    q, s = KTDQ(n_actions, k, cfg), KTDSARSA(n_actions, k, cfg)
    t_q = per_update(lambda x, a, r, xn, an: q.update(x, a, r, xn, mask, False), data)
    t_s = per_update(lambda x, a, r, xn, an: s.update(x, a, r, xn, None, False, next_action=an), data)
    dim = n_actions * k
    state = {"theta": np.zeros(dim), "cov": cfg.prior_var * np.eye(dim)}

    def blk(x, a):
        out = np.zeros(dim)
        out[a * k:(a + 1) * k] = x
        return out

    def nq(x, a, r, xn, an):
        h_next = np.stack([blk(xn, b) for b in range(n_actions)], axis=1)
        state["theta"], state["cov"] = dense_ktd_step(state["theta"], state["cov"], blk(x, a), h_next, r, cfg)

    def ns(x, a, r, xn, an):
        h = blk(x, a) - cfg.gamma * blk(xn, an)
        state["theta"], state["cov"] = dense_ktd_step(state["theta"], state["cov"], h, None, r, cfg)

    if not naive or covariance != "full":
        return dim, t_q, float("nan"), t_s, float("nan")
    n_naive = max(5, repeats // 4)
    t_nq = per_update(nq, data[:n_naive])
    state.update(theta=np.zeros(dim), cov=cfg.prior_var * np.eye(dim))
    t_ns = per_update(ns, data[:n_naive])
    return dim, t_q, t_nq, t_s, t_ns


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[100, 200, 370, 600, 1000])
    ap.add_argument("--actions", type=int, default=10)
    ap.add_argument("--repeats", type=int, default=200)
    ap.add_argument("--no-naive", action="store_true", help="time the square-root learners only")
    ap.add_argument("--covariance", default="full", choices=["full", "per-action"])
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cpu, "
          f"python {platform.python_version()}, numpy {np.__version__}, "
          f"OMP/BLAS threads={os.environ.get('OMP_NUM_THREADS', 'default')}")
    print(f"A = {args.actions}, {args.covariance} covariance; process CPU ms per update (square-root | naive dense with a fresh Cholesky)")
    print(f"{'p':>6} {'KTD-Q':>9} {'naive':>9} {'speedup':>8} {'KTD-SARSA':>10} {'naive':>9} {'speedup':>8}")
    for p in args.sizes:
        dim, t_q, t_nq, t_s, t_ns = bench(p, args.actions, args.repeats, rng, naive=not args.no_naive,
                                          covariance=args.covariance)
        print(f"{dim:>6} {t_q * 1e3:>9.3f} {t_nq * 1e3:>9.3f} {t_nq / t_q:>7.1f}x "
              f"{t_s * 1e3:>10.3f} {t_ns * 1e3:>9.3f} {t_ns / t_s:>7.1f}x")


if __name__ == "__main__":
    main()
