"""Statistics of the benchmark protocol: the interquartile mean, bootstrap confidence intervals
and paired comparisons (``docs/benchmark_protocol.md``).

A controller's scores on one condition are a (runs, episodes) array: one row per training seed
of a learned policy (one row for a classical controller), one column per test episode. Two
sources of randomness make the spread: which episodes the condition drew, and which seeds
trained the policy. :func:`bootstrap_ci` resamples both: the episodes with replacement (the
same resampled columns for every row, so that a row stays paired with the others) and the runs
with replacement, and takes the percentile interval of the statistic over the resamples. With
one run (a classical controller) or one episode (a deterministic condition) it reduces to the
percentile bootstrap over the other factor, which is what rliable's ``StratifiedBootstrap``
computes for one task (Agarwal et al., "Deep Reinforcement Learning at the Edge of the
Statistical Precipice", NeurIPS 2021); ``tests/benchmarking/test_statistics.py`` checks both
reductions against ``rliable``. :func:`stratified_bootstrap_ci` aggregates several conditions,
resampling within each (the strata), as rliable does over tasks.

Only numpy here; :func:`paired_comparison` takes the Wilcoxon signed-rank p-value from SciPy
when it is installed (``scipy.stats.wilcoxon``), NaN otherwise.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from tripod.exceptions import ParameterError

__all__ = ["iqm", "bootstrap_ci", "stratified_bootstrap_ci", "paired_comparison",
           "DEFAULT_REPS", "DEFAULT_CI"]

#: Bootstrap resamples of the tables.
DEFAULT_REPS = 2000
#: Confidence level of the tables' intervals.
DEFAULT_CI = 0.95


def iqm(x: np.ndarray | Sequence[float], axis: int | None = None) -> np.ndarray | float:
    """The interquartile mean: the mean of the values left after removing the lowest and the
    highest ``floor(n / 4)`` (``scipy.stats.trim_mean(x, 0.25)``, rliable's IQM).

    Args:
        x: Scores; flattened when ``axis`` is ``None``.
        axis: Axis along which to take it.
    """
    a = np.asarray(x, dtype=float)
    if axis is None:
        a, axis = a.reshape(-1), 0
    a = np.sort(np.moveaxis(a, axis, -1), axis=-1)
    n = a.shape[-1]
    if n == 0:
        raise ParameterError("iqm of an empty set of scores")
    k = n // 4
    return a[..., k:n - k].mean(axis=-1)


def _matrix(scores) -> np.ndarray:
    a = np.asarray(scores, dtype=float)
    if a.ndim == 1:
        a = a[None, :]
    if a.ndim != 2 or a.size == 0:
        raise ParameterError(f"scores must be a non-empty (runs, episodes) array, got shape "
                             f"{np.shape(scores)}")
    if not np.isfinite(a).all():
        raise ParameterError("scores contain NaN or infinity (drop failed episodes first and "
                             "count them as failures)")
    return a


def _check(reps: int, ci: float) -> None:
    if isinstance(reps, bool) or not isinstance(reps, (int, np.integer)) or reps < 1:
        raise ParameterError(f"reps must be an integer >= 1, got {reps!r}")
    if not (isinstance(ci, float) and 0.0 < ci < 1.0):
        raise ParameterError(f"ci must be a float in (0, 1), got {ci!r}")


def _resample(a: np.ndarray, rng: np.random.Generator, reps: int) -> np.ndarray:
    """(reps, runs, episodes) resamples of a (runs, episodes) array: runs and episodes drawn
    with replacement, the episode draw shared by the runs of a resample."""
    r, e = a.shape
    rows = rng.integers(r, size=(reps, r)) if r > 1 else np.zeros((reps, 1), dtype=np.intp)
    cols = rng.integers(e, size=(reps, e)) if e > 1 else np.zeros((reps, 1), dtype=np.intp)
    return a[rows[:, :, None], cols[:, None, :]]


def bootstrap_ci(scores, statistic: Callable[[np.ndarray], np.ndarray] | None = None, *,
                 reps: int = DEFAULT_REPS, ci: float = DEFAULT_CI, seed: int = 0
                 ) -> tuple[float, float, float]:
    """The statistic of a (runs, episodes) score array and its percentile bootstrap interval.

    Args:
        scores: (runs, episodes) array, or (episodes,) for one run; finite.
        statistic: Maps a (reps, runs * episodes) array to (reps,) values (default: the
            interquartile mean along the last axis).
        reps: Bootstrap resamples (>= 1).
        ci: Confidence level in (0, 1).
        seed: Seed of the resampling.

    Returns:
        ``(value, low, high)``: the statistic of ``scores`` and the interval. With a single
        score the interval is that score.

    Raises:
        ParameterError: empty or non-finite scores, bad ``reps`` or ``ci``.
    """
    a = _matrix(scores)
    _check(reps, ci)
    stat = statistic if statistic is not None else (lambda x: iqm(x, axis=-1))
    value = float(np.asarray(stat(a.reshape(1, -1))).reshape(-1)[0])
    boot = np.asarray(stat(_resample(a, np.random.default_rng(seed), reps).reshape(reps, -1)))
    lo, hi = np.quantile(boot, [(1 - ci) / 2, (1 + ci) / 2])
    return value, float(lo), float(hi)


def stratified_bootstrap_ci(strata: Sequence[Any], *, reps: int = DEFAULT_REPS,
                            ci: float = DEFAULT_CI, seed: int = 0
                            ) -> tuple[float, float, float]:
    """The IQM over several conditions (strata) pooled, with its interval: each stratum's
    (runs, episodes) array is resampled on its own (:func:`bootstrap_ci`'s scheme) and the
    IQM is taken over the pooled resample.

    Raises:
        ParameterError: no strata, or a bad stratum.
    """
    if len(strata) == 0:
        raise ParameterError("stratified_bootstrap_ci needs at least one stratum")
    mats = [_matrix(s) for s in strata]
    _check(reps, ci)
    rng = np.random.default_rng(seed)
    value = float(iqm(np.concatenate([m.reshape(-1) for m in mats])))
    pooled = np.concatenate([_resample(m, rng, reps).reshape(reps, -1) for m in mats], axis=1)
    lo, hi = np.quantile(iqm(pooled, axis=-1), [(1 - ci) / 2, (1 + ci) / 2])
    return value, float(lo), float(hi)


def paired_comparison(a, b, *, reps: int = DEFAULT_REPS, ci: float = DEFAULT_CI,
                      seed: int = 0) -> dict[str, Any]:
    """Paired per-episode comparison of controller ``a`` against controller ``b``.

    Args:
        a: Scores of ``a``, (episodes,) or (runs, episodes): several runs are averaged per
            episode first (the episode is the unit of pairing).
        b: Scores of ``b`` on the same episodes, same layout.

    Returns:
        ``episodes``; ``mean_diff`` (mean over the episodes of a - b) with its percentile
        bootstrap interval ``diff_ci_low``, ``diff_ci_high``; ``ratio_iqm`` (IQM of a over IQM
        of b); ``a_better`` (episodes where a < b, i.e. a smaller error); ``wilcoxon_p`` (the
        two-sided Wilcoxon signed-rank p-value, SciPy; NaN without SciPy or with fewer than 2
        non-zero differences).

    Raises:
        ParameterError: different numbers of episodes, non-finite scores.
    """
    ma = _matrix(a).mean(axis=0)
    mb = _matrix(b).mean(axis=0)
    if ma.size != mb.size:
        raise ParameterError(f"paired scores need the same episodes, got {ma.size} and {mb.size}")
    d = ma - mb
    mean, lo, hi = bootstrap_ci(d, lambda x: x.mean(axis=-1), reps=reps, ci=ci, seed=seed)
    p = float("nan")
    if np.count_nonzero(d) >= 2:
        try:
            from scipy.stats import wilcoxon  # noqa: PLC0415 -- optional dependency
        except ImportError:  # pragma: no cover - scipy is in the rl and dev extras
            pass
        else:
            p = float(wilcoxon(ma, mb).pvalue)
    ib = float(iqm(mb))
    return {"episodes": int(d.size), "mean_diff": mean, "diff_ci_low": lo, "diff_ci_high": hi,
            "ratio_iqm": float(iqm(ma)) / ib if ib > 0 else math.inf,
            "a_better": int(np.count_nonzero(d < 0)), "wilcoxon_p": p}
