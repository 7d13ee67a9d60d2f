"""Tests of :mod:`tripod.benchmarking.statistics`: the IQM against SciPy, the bootstrap against
rliable (the reference implementation of Agarwal et al. 2021), the paired test against SciPy's
Wilcoxon, and the coverage of the interval."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from tripod import benchmarking as bm
from tripod.exceptions import ParameterError

REPS = 20_000


def test_iqm_is_scipy_trim_mean():
    rng = np.random.default_rng(0)
    for n in (1, 2, 3, 4, 5, 7, 8, 20, 101):
        x = rng.lognormal(size=n)
        assert bm.iqm(x) == pytest.approx(stats.trim_mean(x, 0.25), rel=1e-14)
    m = rng.normal(size=(4, 9))
    assert np.allclose(bm.iqm(m, axis=1), stats.trim_mean(m, 0.25, axis=1))
    with pytest.raises(ParameterError, match="empty"):
        bm.iqm([])


def _rliable_ci(x: np.ndarray) -> tuple[float, float, float]:
    rly = pytest.importorskip("rliable.library")
    metrics = pytest.importorskip("rliable.metrics")
    est, ci = rly.get_interval_estimates(
        {"a": x}, lambda s: np.array([metrics.aggregate_iqm(s)]), reps=REPS)
    return float(est["a"][0]), float(ci["a"][0, 0]), float(ci["a"][1, 0])


@pytest.mark.parametrize("layout", ["episodes", "runs"])
def test_bootstrap_reduces_to_rliables_stratified_bootstrap(layout):
    """One run x 30 episodes (a classical controller) and 5 runs x 1 episode (seeds on a
    deterministic condition): the interval is rliable's for one task. The endpoints are Monte
    Carlo estimates; at 20k resamples their spread between seeds is about 0.5 % of the interval
    width, so they must agree within 5 % of it."""
    rng = np.random.default_rng(1)
    if layout == "episodes":
        x = rng.lognormal(size=30)
        ours = bm.bootstrap_ci(x, reps=REPS, seed=3)
    else:
        x = rng.lognormal(size=5)
        ours = bm.bootstrap_ci(x[:, None], reps=REPS, seed=3)
    ref = _rliable_ci(x[:, None])
    width = ref[2] - ref[1]
    assert ours[0] == pytest.approx(ref[0], rel=1e-12)
    assert ours[1] == pytest.approx(ref[1], abs=0.05 * width)
    assert ours[2] == pytest.approx(ref[2], abs=0.05 * width)


def test_bootstrap_interval_covers_the_true_iqm():
    """The 95 % interval of 20 draws from a known distribution covers its true IQM in
    about 95 % of 200 repetitions (binomial: between 85 % and 99.5 % with probability > 0.999
    for a correct method; the percentile bootstrap of a small sample under-covers a little)."""
    rng = np.random.default_rng(7)
    q = stats.norm.ppf([0.25, 0.75])
    true = stats.norm.expect(lambda v: v, lb=q[0], ub=q[1]) / 0.5  # IQM of N(0, 1) = 0
    hits = 0
    for k in range(200):
        _, lo, hi = bm.bootstrap_ci(rng.normal(size=20), reps=500, seed=k)
        hits += lo <= true <= hi
    assert 170 <= hits <= 199


def test_two_factor_bootstrap_widens_with_seed_spread():
    """Runs x episodes: when the runs differ, the interval is wider than the episodes alone
    give; the stratified version over two conditions pools them."""
    rng = np.random.default_rng(2)
    base = 1.0 + 0.05 * rng.normal(size=20)   # episodes alike, runs 0.5x .. 1.5x apart
    same = np.tile(base, (5, 1))
    spread = same * rng.uniform(0.5, 1.5, size=(5, 1))
    w_same = np.subtract(*bm.bootstrap_ci(same)[2:0:-1])
    w_spread = np.subtract(*bm.bootstrap_ci(spread)[2:0:-1])
    assert w_spread > 3 * w_same
    v, lo, hi = bm.stratified_bootstrap_ci([same, 2 * same])
    assert v == pytest.approx(bm.iqm(np.concatenate([same.ravel(), 2 * same.ravel()])))
    assert lo < v < hi
    with pytest.raises(ParameterError, match="NaN"):
        bm.bootstrap_ci([1.0, np.nan])
    with pytest.raises(ParameterError, match="reps"):
        bm.bootstrap_ci([1.0, 2.0], reps=0)


def test_paired_comparison_matches_scipy_and_the_sign():
    """a is b minus a small improvement on most episodes: the mean difference is negative, its
    interval excludes 0, the Wilcoxon p-value is SciPy's; several runs are averaged per episode."""
    rng = np.random.default_rng(4)
    b = rng.lognormal(size=25)
    a = b - 0.1 + rng.normal(scale=0.05, size=25)
    r = bm.paired_comparison(a, b)
    assert r["mean_diff"] == pytest.approx(np.mean(a - b))
    assert r["diff_ci_high"] < 0 and r["a_better"] >= 22
    assert r["wilcoxon_p"] == pytest.approx(stats.wilcoxon(a, b).pvalue)
    runs = np.stack([a - 0.01, a + 0.01])
    assert bm.paired_comparison(runs, b)["mean_diff"] == pytest.approx(r["mean_diff"])
    same = bm.paired_comparison(b, b)
    assert same["mean_diff"] == 0.0 and np.isnan(same["wilcoxon_p"])
    with pytest.raises(ParameterError, match="same episodes"):
        bm.paired_comparison(a[:3], b)
