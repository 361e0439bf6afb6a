import math

import numpy as np
import pytest

from dm_core.experiments.stats import block_means, cohens_d, holm, mean_ci, proportion_ci, welch


def test_mean_ci_uses_student_t():
    m, h = mean_ci([1.0, 2.0, 3.0, 4.0])
    assert m == pytest.approx(2.5)
    # t(0.975, 3) = 3.182446; sd = 1.290994
    assert h == pytest.approx(3.182446 * 1.290994 / 2, rel=1e-5)
    assert mean_ci([5.0]) == (5.0, 0.0)
    assert all(math.isnan(x) for x in mean_ci([]))


def test_welch_matches_textbook_example():
    a = [27.5, 21.0, 19.0, 23.6, 17.0, 17.9, 16.9, 20.1, 21.9, 22.6, 23.1, 19.6, 19.0, 21.7, 21.4]
    b = [27.1, 22.0, 20.8, 23.4, 23.4, 23.5, 25.8, 22.0, 24.8, 20.2, 21.9, 22.1, 22.9, 20.5, 24.4]
    t, p = welch(a, b)
    assert t == pytest.approx(-2.46, abs=0.01)
    assert p == pytest.approx(0.021, abs=0.002)


def test_holm_is_monotone_and_bounded():
    adj = holm([0.01, 0.04, 0.03, float("nan"), 0.5])
    assert adj[0] == pytest.approx(0.04)
    assert adj[2] == pytest.approx(0.09) and adj[1] == pytest.approx(0.09)
    assert adj[4] == pytest.approx(0.5)
    assert math.isnan(adj[3])


def test_cohens_d_and_blocks():
    assert cohens_d([1, 2, 3], [1, 2, 3]) == 0.0
    assert cohens_d([2, 3, 4], [1, 2, 3]) == pytest.approx(1.0)
    x = np.arange(10.0)[None, :]
    assert block_means(x, 4).tolist() == [[1.5, 5.5]]


def test_wilson_interval():
    p, h = proportion_ci(50, 100)
    assert p == 0.5 and h == pytest.approx(0.0962, abs=1e-3)


def test_the_bootstrap_interval_of_a_difference_covers_it_and_narrows_with_more_seeds():
    from dm_core.experiments.stats import bootstrap_diff_ci

    rng = np.random.default_rng(3)
    small = bootstrap_diff_ci(rng.normal(1.0, 1.0, 12), rng.normal(0.0, 1.0, 12))
    large = bootstrap_diff_ci(rng.normal(1.0, 1.0, 200), rng.normal(0.0, 1.0, 200))
    for diff, lo, hi in (small, large):
        assert lo < diff < hi
    assert large[2] - large[1] < small[2] - small[1]
    assert large[1] > 0.5 and large[2] < 1.5
    assert bootstrap_diff_ci([1.0, 1.0], [0.0, 0.0]) == (1.0, 1.0, 1.0)
