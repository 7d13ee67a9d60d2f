"""Tests of :mod:`tripod.benchmarking.episodes`: the conditions, the episode sets, the draws."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from tripod import benchmarking as bm
from tripod.exceptions import ParameterError


def test_episodes_are_reproducible_and_prefix_stable():
    """Same arguments, same list; n episodes are the first n of n + 3; another seed differs."""
    for c in bm.ALL_CONDITIONS:
        a = bm.episodes(c, 5, seed=3)
        assert a == bm.episodes(c, 5, seed=3)
        assert a == bm.episodes(c, 8, seed=3)[:5]
    assert bm.episodes("payload", 3, seed=0) != bm.episodes("payload", 3, seed=1)


def test_episodes_draw_the_spec_section_6_conditions():
    """Each condition varies only its own quantity, within the ranges of ``docs/conventions.md`` section 6."""
    n = 200
    nominal = bm.episodes("nominal", n)
    assert all((e.payload_mass, e.friction_scale, e.noise_std) == (2.0, 1.0, 0.0) for e in nominal)
    pay = bm.episodes("payload", n)
    m = np.array([e.payload_mass for e in pay])
    assert m.min() >= 0.0 and m.max() <= 5.0 and m.max() - m.min() > 4.0  # spread over [0, 5]
    assert all(e.friction_scale == 1.0 and e.noise_std == 0.0 for e in pay)
    fr = np.array([e.friction_scale for e in bm.episodes("friction", n)])
    assert fr.min() >= 0.5 and fr.max() <= 1.5 and fr.max() - fr.min() > 0.8
    assert all(e.noise_std == 1e-4 and e.payload_mass == 2.0 for e in bm.episodes("noise", n))
    allc = bm.episodes("combined", n)
    assert all(e.noise_std == 1e-4 for e in allc)
    assert len({e.seed for e in allc}) == n  # distinct noise streams
    with pytest.raises(ParameterError, match="condition"):
        bm.episodes("windy", 1)
    with pytest.raises(ParameterError):
        bm.episodes("nominal", -1)


def test_the_three_episode_sets_are_disjoint():
    """Train, validation and test episodes come from different seeds: no payload, friction
    draw or noise seed is shared between two sets (the draws are continuous, so a shared one
    would mean a shared stream)."""
    n = 50
    sets = {s: bm.episodes("combined", n, split=s) for s in bm.SPLITS}
    for a in bm.SPLITS:
        for b in bm.SPLITS:
            if a < b:
                assert not {e.payload_mass for e in sets[a]} & {e.payload_mass for e in sets[b]}
                assert not {e.seed for e in sets[a]} & {e.seed for e in sets[b]}
    assert bm.episodes("payload", 3) == bm.episodes("payload", 3, split="test")
    assert bm.episodes("payload", 3, split="train") == bm.episodes("payload", 3,
                                                                  seed=bm.SEEDS["train"])
    with pytest.raises(ParameterError, match="split"):
        bm.episodes("payload", 1, split="holdout")


def test_combined_is_tripod_0_1s_all_condition():
    """"all" still draws the combined episodes, with a DeprecationWarning; the test seed is
    tripod 0.1's seed 0, so that its episodes are those of the earlier tables."""
    with pytest.warns(DeprecationWarning, match="combined"):
        old = bm.episodes("all", 4, 0)
    assert old == bm.episodes("combined", 4)
    assert bm.SEEDS["test"] == 0
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert bm.canonical_condition("combined") == "combined"
    assert bm.is_deterministic("nominal") and not bm.is_deterministic("noise")
    assert all(e.payload_mass != 2.0 and e.friction_scale != 1.0
               for e in bm.episodes("combined", 10))
