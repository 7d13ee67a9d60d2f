"""The checks of (7) and (19)-(21): the move, the time law, the compensating law and the
voltages (a part of :data:`tripod.paper.checks.CHECKS`; see :mod:`tripod.paper.checks` for what
a check measures).

Re-exported by :mod:`tripod.paper.checks`, whose table runs them; tested through it
(``tests/paper/test_paper_control.py``, ``tests/paper/test_checks.py``).
"""

from __future__ import annotations

import math

import numpy as np

from tripod.paper.checks_geometry import _tag
from tripod.paper.control import commanded_accelerations, packaging_path, voltages
from tripod.paper.evidence_context import EvidenceContext, MaxErrors


def check_packaging_path(ctx: EvidenceContext) -> dict[str, float]:
    """(7) against the project's :class:`tripod.trajectories.PackagingParabola`."""
    P7, dP7, ddP7 = packaging_path(ctx.params, ctx.t)
    err = MaxErrors()
    for k, s in enumerate(ctx.move_samples):
        err.add("(7)", "move", np.concatenate([P7[k] - s.p, dP7[k] - s.dp, ddP7[k] - s.ddp]))
    return err


#: Time step of the central differences of the time-law check (7), s: the second difference's
#: cancellation eps |p| / h^2 ~ 2e-8 m/s^2 dominates its truncation h^2 |d^4 p/dt^4| / 12 ~ 1e-9.
TIME_STEP = 1e-4


def check_time_law(ctx: EvidenceContext) -> dict[str, float]:
    """(7) against what defines it, independently of any other reading of it: the paper's end
    points of M at t = 0 and t = tau (``Parameters`` x0, y0, z0, xk, zk, source ``paper``), rest
    and zero acceleration at both ends, and its stated derivatives against central differences
    of its positions (step :data:`TIME_STEP`)."""
    p = ctx.params
    P, dP, ddP = packaging_path(p, [0.0, p.tau])
    err = MaxErrors()
    err.add("(7) boundary", "move", np.concatenate([P[0] - [p.x0, p.y0, p.z0],
                                                    P[1] - [p.xk, p.y0, p.zk]]))
    err.add("(7) end rates", "move", np.concatenate([dP.ravel(), ddP.ravel()]))
    h = TIME_STEP
    t = ctx.t[1:-1]
    Pt, dPt, ddPt = packaging_path(p, t)
    Pp, Pm = packaging_path(p, t + h)[0], packaging_path(p, t - h)[0]
    err.add("(7) derivatives", "move", np.concatenate([((Pp - Pm) / (2 * h) - dPt).ravel(),
                                                       ((Pp - 2 * Pt + Pm) / h**2 - ddPt).ravel()]))
    return err


def check_compensating_law(ctx: EvidenceContext) -> dict[str, float]:
    """(19)-(20): a 1 mm deviation under (20) on a perfect plant (RK4, 0.1 ms, 0.5 s) against the
    solution (1 + w t) e^(-w t) of (19)."""
    params = ctx.params
    dt = 1e-4
    tt = np.arange(0.0, 0.5 + dt / 2, dt)

    def rhs(yy):  # perfect plant l'' = (20) with l_pr = 0, deviation = -l
        return np.array([yy[1], commanded_accelerations(params, 0.0, 0.0, 0.0, yy[0], yy[1])])

    y = np.array([-1e-3, 0.0])
    dev = []
    for _ in tt:
        dev.append(-y[0])
        k1 = rhs(y)
        k2 = rhs(y + dt / 2 * k1)
        k3 = rhs(y + dt / 2 * k2)
        k4 = rhs(y + dt * k3)
        y = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    w0 = math.sqrt(params.b2)
    err = MaxErrors()
    err.add("(19)-(20)", "move", np.array(dev) - 1e-3 * (1 + w0 * tt) * np.exp(-w0 * tt))
    return err


def _pinocchio_voltages(ctx: EvidenceContext) -> np.ndarray:
    """(21) with the reduced model's forces and rod speeds along the move, (N, 3) V."""
    md = ctx.move_dynamics
    return voltages(ctx.params, md.F, md.ldot)


def check_voltages(ctx: EvidenceContext) -> dict[str, float]:
    """(21) of the paper's route along the move against (21) with Pinocchio's forces."""
    u_pin = _pinocchio_voltages(ctx)
    err = MaxErrors()
    for pr in (True, False):
        err.add(f"(21) {_tag(pr)}", "move", ctx.paper_moves[pr]["u"] - u_pin)
    return err
