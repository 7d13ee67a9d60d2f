"""Tests of :mod:`tripod.benchmarking.motions`."""

from __future__ import annotations

import tripod
from tripod import benchmarking as bm
from tripod.trajectories import Trajectory, check_feasibility


def test_motions_cover_the_ten_classes_within_the_ratings():
    """motions(): one instance of each of the paper's ten motions (five of them the kinds of
    ``Line``), feasible for the LA36 and servos."""
    ms = bm.motions()
    assert len(ms) == 10
    kinds = {(type(m), getattr(m, "kind", None)) for m in ms.values()}
    assert len(kinds) == 10 and all(issubclass(c, Trajectory) for c, _ in kinds)
    robot = tripod.Tripod("full")
    for name, m in ms.items():
        assert check_feasibility(robot, m, samples=60).ok, name


