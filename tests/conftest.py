"""Shared fixtures, each built once per session: the two model variants and their independent
references, the controllers' runs on the packaging move, the paper's evidence samples.

The hypothesis strategies of workspace states are in ``tests/sampling.py``."""

from __future__ import annotations

import numpy as np
import pytest
from reference_models import ReferenceTripod

import tripod
from tripod.control import CompensatingController, FeedforwardController
from tripod.paper.evidence_context import EvidenceContext
from tripod.parameters import Parameters
from tripod.sim import Plant, run_episode
from tripod.trajectories import Line, PackagingParabola


@pytest.fixture(scope="session")
def full() -> tripod.Tripod:
    """The full model with the v1 parameters."""
    return tripod.Tripod("full")


@pytest.fixture(scope="session")
def reduced() -> tripod.Tripod:
    """The reduced model with the v1 parameters."""
    return tripod.Tripod("reduced")


@pytest.fixture(scope="session")
def ref() -> ReferenceTripod:
    """The independent reduced model (Lagrange's equations by sympy, no Pinocchio)."""
    return ReferenceTripod("reduced")


@pytest.fixture(scope="session")
def ref_full() -> ReferenceTripod:
    """The independent full model (Lagrange's equations by sympy, no Pinocchio)."""
    return ReferenceTripod("full")


@pytest.fixture(scope="session")
def packaging_logs():
    """The four controllers on the packaging move, nominal full plant, 1 kHz (one run each):
    ``comp_full``, ``comp_reduced``, ``feedforward``, ``comp_full_no_hold``."""
    move = PackagingParabola.from_params(Parameters())
    out = {}
    for name, ctrl in (("comp_full", CompensatingController("full")),
                       ("comp_reduced", CompensatingController("reduced")),
                       ("feedforward", FeedforwardController()),
                       ("comp_full_no_hold", CompensatingController("full",
                                                                    hold_compensation=False))):
        out[name] = run_episode(Plant(), ctrl, move)
    return out


@pytest.fixture(scope="module")
def plant() -> Plant:
    """A nominal full plant (RK4, 1 ms, Baumgarte), one per test module (tests reset it)."""
    return Plant()


@pytest.fixture(scope="module")
def short_move() -> Line:
    """A 0.5 s repositioning of 20 mm from the packaging start (well inside every limit)."""
    p = Parameters()
    start = np.array([p.x0, p.y0, p.z0])
    return Line.point_to_point(start=start, end=start + np.array([0.02, 0.0, 0.01]), duration=0.5)


@pytest.fixture(scope="session")
def evidence_context() -> EvidenceContext:
    """The samples of the errata evidence (v1; move: 161 samples, 24 random states), shared by
    every check the paper's tests run."""
    return EvidenceContext(Parameters())
