"""The time-optimal packaging move in closed loop on the full plant (nominal, 1 ms control): the
move is a Trajectory the benchmark runs, and at the chosen margin (1.0, with the default 20 ms
smoothing window) the compensating controller meets the paper's 0.05 mm RMS requirement on E.
The numbers are those of ``tripod optimize-time --report closed-loop`` (``docs/time_optimal.md``).
"""

from __future__ import annotations

import numpy as np
import pytest

from tripod.benchmarking import episodes, make_controller, run_spec
from tripod.trajectories import PackagingParabola, optimize_time

#: The chosen margin: the largest at which the compensating controller (full model) keeps the
#: nominal RMS error of E under 0.05 mm at the default window (docs/time_optimal.md).
CHOSEN_MARGIN = 1.0


@pytest.fixture(scope="module")
def move(full):
    res = optimize_time(full, PackagingParabola.from_params(full.params), CHOSEN_MARGIN)
    return res.trajectory


def test_compensating_controller_meets_the_requirement_at_the_chosen_margin(move):
    """compensating-full: RMS 0.0263 mm, max 0.167 mm, peak commanded 23.98 V, no saturated
    period, no rating exceeded, on the 1.411 s move (the paper's law needs 3.024 s). The
    requirement is 0.05 mm; the bound is the requirement itself."""
    _, sc = run_spec(episodes("nominal", 1)[0], make_controller("compensating-full"), move)
    assert not sc["failed"]
    assert sc["rms_mm"] < 0.05
    assert sc["voltage_saturations"] == 0
    assert sc["violations"] == 0
    assert sc["peak_voltage_V"] <= 24.0


def test_the_baseline_tracks_m_but_its_gripper_lags(move):
    """dob (the tuned disturbance observer, reduced model): the run completes, M itself is
    tracked within 0.05 mm RMS (measured 0.034 mm), but E misses the requirement (0.34 mm):
    without the full model's servo torque feed-forward the gripper, swung by M's accelerations,
    lags psi = -gamma (docs/time_optimal.md)."""
    log, sc = run_spec(episodes("nominal", 1)[0], make_controller("dob"), move)
    assert not sc["failed"]
    rms_M = 1e3 * np.sqrt(np.mean(np.sum((log.p_M - log.p_M_ref) ** 2, axis=1)))
    assert rms_M < 0.05
    assert sc["rms_mm"] > 0.05
