"""The paper's move and controller, equations (7), (19)-(21): the packaging parabola, the
compensating law, the actuator voltages, and the paper's route along the whole move.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from tripod.paper._index import L
from tripod.paper.dynamics import route
from tripod.paper.geometry import kinematic_state
from tripod.parameters import Parameters

__all__ = ["packaging_path", "commanded_accelerations", "voltages", "along_move"]


# ----------------------------------------------------------------------------------------------
# (7), (19)-(21): the move and the controller
# ----------------------------------------------------------------------------------------------
def packaging_path(params: Parameters, t: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The packaging parabola (7) for M (``docs/conventions.md`` section 4: c = -a x0, a from
    z(tau) = zk).

    x(t) = x0 + (xk - x0)(t/tau - sin(2 pi t/tau)/(2 pi)), y = y0, z = a x^2 + c x + z0.

    Args:
        params: Parameter set (x0, y0, z0, xk, zk, tau).
        t: Times (N,) or scalar, s.

    Returns:
        (p, dp, ddp), each (N, 3): m, m/s, m/s^2.
    """
    t = np.atleast_1d(np.asarray(t, dtype=float))
    tau, x0, xk = params.tau, params.x0, params.xk
    w = 2 * math.pi / tau
    A = (params.zk - params.z0) / (xk * (xk - x0))
    C = -A * x0
    x = x0 + (xk - x0) * (t / tau - np.sin(w * t) / (2 * math.pi))
    dx = (xk - x0) * (1 - np.cos(w * t)) / tau
    ddx = (xk - x0) * w * np.sin(w * t) / tau
    z = A * x**2 + C * x + params.z0
    dz = (2 * A * x + C) * dx
    ddz = 2 * A * dx**2 + (2 * A * x + C) * ddx
    zero = np.zeros_like(t)
    return (np.column_stack([x, np.full_like(t, params.y0), z]),
            np.column_stack([dx, zero, dz]), np.column_stack([ddx, zero, ddz]))


def commanded_accelerations(params: Parameters, l_pr: Any, dl_pr: Any, ddl_pr: Any, l: Any,
                            dl: Any) -> np.ndarray:
    """The compensating law (20): l'' = l_pr'' + b1 (l_pr' - l') + b2 (l_pr - l), m/s^2.

    With it the deviation dl = l_pr - l obeys (19): dl'' + b1 dl' + b2 dl = 0.
    """
    l_pr, dl_pr, ddl_pr = (np.asarray(x, dtype=float) for x in (l_pr, dl_pr, ddl_pr))
    l, dl = np.asarray(l, dtype=float), np.asarray(dl, dtype=float)
    return ddl_pr + params.b1 * (dl_pr - dl) + params.b2 * (l_pr - l)


def voltages(params: Parameters, F: Any, dl: Any) -> np.ndarray:
    """The actuator voltages (21): u_i = (F_i + s l_i') / r, V (r, s of the parameter set,
    ``docs/conventions.md`` section 2)."""
    return (np.asarray(F, dtype=float) + params.s * np.asarray(dl, dtype=float)) / params.r


def along_move(params: Parameters, t: Any, *, printed: bool, variant: str = "reduced",
               method: str = "lu") -> dict[str, Any]:
    """The paper's route along the packaging move (7) at times ``t``.

    Args:
        params: Parameter set.
        t: Times (N,), s.
        printed: Printed or corrected formulas.
        variant: ``"reduced"`` or ``"full"`` (see :func:`tripod.paper.dynamics.route`).
        method: ``"lu"`` or ``"cramer"``.

    Returns:
        dict with ``t`` (N,), ``l``, ``ldot``, ``F``, ``u`` (N, 3) (m, m/s, N, V),
        ``servo_torques`` (N, 3) N m or ``None``, ``lambda_`` (N, 10), ``gcf`` (N, 16),
        ``det``, ``cond`` (N,), ``q``, ``v``, ``a`` (N, 16).
    """
    t = np.atleast_1d(np.asarray(t, dtype=float))
    P, dP, ddP = packaging_path(params, t)
    n = t.size
    out: dict[str, Any] = {"t": t}
    keys = {"l": 3, "ldot": 3, "F": 3, "lambda_": 10, "gcf": 16, "q": 16, "v": 16, "a": 16}
    for k, m in keys.items():
        out[k] = np.empty((n, m))
    out["det"], out["cond"] = np.empty(n), np.empty(n)
    torques = None
    for k in range(n):
        s = kinematic_state(params, P[k], dP[k], ddP[k])
        r = route(params, s.q, s.v, s.a, printed=printed, variant=variant, method=method)
        out["q"][k], out["v"][k], out["a"][k] = s.q, s.v, s.a
        out["l"][k], out["ldot"][k], out["F"][k] = s.q[L], s.v[L], r.F
        out["lambda_"][k], out["gcf"][k] = r.lambda_, r.generalized_constraint_force
        out["det"][k], out["cond"][k] = r.det, r.cond
        if r.servo_torques is not None and variant == "full":
            if torques is None:
                torques = np.empty((n, 3))
            torques[k] = r.servo_torques
    out["servo_torques"] = torques
    out["u"] = voltages(params, out["F"], out["ldot"])
    return out
