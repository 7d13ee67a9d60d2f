"""The paper's move and controller (:mod:`tripod.paper.control`), equations (7), (19)-(21):
consistency checks against the project's own readings of them, and independent checks -- (7)
against its end conditions and the paper's end points, (19)-(21) in closed loop on the plant.
Tolerances: ``paper_support``.
"""

from __future__ import annotations

import numpy as np
import pytest
from paper_support import PARAMS, ROOT_DIR, ROUND, closed_loop_holds, closed_loop_quoted, measured, row

from tripod import paper
from tripod.paper.checks import TIME_STEP, peaks, voltage_checks

ERRATA = ROOT_DIR / "docs" / "errata.md"


def test_eq7_packaging_path(evidence_context):
    """Consistency: (7) with c = -a x0 equals the project's PackagingParabola (the same formula
    read twice)."""
    assert row(measured(evidence_context, "packaging_path"), "(7)",
               "consistency: (p, p', p'')")["printed_move"] < ROUND


def test_eq7_against_its_end_conditions(evidence_context):
    """Independent of any other reading of (7): it starts and ends at the paper's points of M
    (34.7, 69.6, 868) mm and (250, 69.6, 1010) mm, at rest with zero acceleration, and its
    velocities and accelerations are the derivatives of its positions (central differences,
    step 1e-4 s: the second difference's cancellation eps |p| / h^2 ~ 2e-8 m/s^2 dominates, so
    1e-6 is a factor 50 above it; a wrong derivative is off by O(0.1 m/s^2))."""
    ev = measured(evidence_context, "time_law")
    assert (PARAMS.x0, PARAMS.y0, PARAMS.z0, PARAMS.xk, PARAMS.zk) == (0.0347, 0.0696, 0.868,
                                                                       0.250, 1.010)
    assert row(ev, "(7)", "end points")["printed_move"] < ROUND
    assert row(ev, "(7)", "velocity and acceleration")["printed_move"] < ROUND
    assert row(ev, "(7)", "p', p''")["printed_move"] < 1e-6
    assert TIME_STEP == 1e-4
    # the check can fail: the same differences on a law with the wrong sign of the sine term
    t = np.linspace(0.05, PARAMS.tau - 0.05, 9)
    p, dp, ddp = paper.packaging_path(PARAMS, t)
    assert np.all(dp[:, 0] > 0)                               # x_M monotone on (0, tau)
    h = TIME_STEP
    x_wrong = [PARAMS.x0 + (PARAMS.xk - PARAMS.x0) * (u / PARAMS.tau + np.sin(
        2 * np.pi * u / PARAMS.tau) / (2 * np.pi)) for u in (t - h, t + h)]
    assert np.abs((x_wrong[1] - x_wrong[0]) / (2 * h) - dp[:, 0]).max() > 0.01


def test_eq19_20_compensating_law(evidence_context):
    """Consistency: (20) makes the deviation obey (19) on a perfect plant l'' = (20), with the
    gains of the v1 parameters (critically damped, b1^2 = 4 b2): a 1 mm offset decays as
    (1 + w t) e^(-w t), w = 20 rad/s, to RK4 accuracy (step 0.1 ms: ~1e-12 of the offset)."""
    assert PARAMS.b1**2 == pytest.approx(4 * PARAMS.b2)
    assert row(measured(evidence_context, "compensating_law"), "(19)-(20)",
               "consistency")["printed_move"] < 1e-9


def test_eq21_voltages(evidence_context):
    """Consistency: (21) with the r, s of the v1 parameters gives 24 V at stall (500 N) and at no
    load (0.16 m/s) -- r and s were chosen so, to the rounding of r = 20.83 N/V (0.016 %, 0.004
    V); along the move the corrected route's voltages equal (21) of Pinocchio's forces and peak
    near 22 V."""
    vc = voltage_checks(PARAMS)
    assert vc["stall (V)"] == pytest.approx(24.0, abs=0.01)
    assert vc["no-load (V)"] == pytest.approx(24.0, abs=0.01)
    r = row(measured(evidence_context, "voltages"), "(21)", "consistency")
    assert r["corrected"] < 1e-10 and r["printed_move"] > 0.1
    pk = peaks(evidence_context)
    assert 21.0 < pk["|u| (V)"] < PARAMS.u_max
    assert 0.150 < pk["|l'| (m/s)"] < PARAMS.v_max


def test_eq19_21_closed_loop_on_the_plant(closed_loop):
    """Independent of the perfect plant: the compensating controller (full model) drives the
    plant -- full constrained dynamics, rods through the actuator physics F = r sat(u) - s l' --
    from rest, with M 1 mm off the programme in x, y and z. The length deviations follow the
    solution (1 + w t) e^(-w t) dl(0) of (19) to 2.0 % of the offset at T = 1 ms and 1.0 % at
    0.5 ms (first order in T, :func:`closed_loop_holds`), so F^pr of (16)-(18) with (20)
    substituted, turned into volts by (21), is the force the actuator delivers. Negative
    control: with the sign of s l' flipped in (21) the deviations depart from (19) by several
    times the offset. The numbers are those quoted in ``docs/errata.md``."""
    assert closed_loop_holds(closed_loop)
    assert closed_loop["flipped"] > 1.0
    broken = {**closed_loop, closed_loop["periods"][1]: closed_loop["flipped"]}
    assert not closed_loop_holds(broken)
    text = ERRATA.read_text(encoding="utf-8")
    section = text[text.index("## Consistency checks and independent checks"):]
    section = section[:section.index("\n## ", 4)]
    for name, value in closed_loop_quoted(closed_loop).items():
        assert value in section, (name, value)
