"""Lengths, rod speeds, actuator forces and servo torques along the packaging move, by route.

The three routes of ``tripod forces --route`` and of the figures: ``"pinocchio"`` (the Pinocchio
model's inverse dynamics, :func:`tripod.trajectories.inverse_dynamics_along`), ``"paper"`` (the
paper's route, corrected) and ``"paper-printed"`` (its formulas as printed).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from tripod.model.robot import VARIANTS, Tripod
from tripod.paper.control import along_move
from tripod.parameters import Parameters
from tripod.trajectories import PackagingParabola
from tripod.trajectories.dynamics_along import inverse_dynamics_along

__all__ = ["ROUTES", "forces_along_move"]

#: The routes of :func:`forces_along_move` (and of ``tripod forces --route``).
ROUTES = ("pinocchio", "paper", "paper-printed")


def forces_along_move(params: Parameters | None, t: Any, route: str = "pinocchio",
                      variant: str = "reduced") -> dict[str, Any]:
    """Leg lengths, rod speeds, actuator forces and servo torques along the packaging move.

    Args:
        params: Parameter set (v1 when ``None``); its ``tau`` and end points define the move.
        t: Times (N,), s, within [0, tau].
        route: ``"pinocchio"`` (:class:`tripod.Tripod` inverse dynamics on
            :class:`tripod.trajectories.PackagingParabola`), ``"paper"`` (the corrected paper
            route, :func:`tripod.paper.along_move`) or ``"paper-printed"`` (the printed one).
        variant: ``"reduced"`` or ``"full"`` (``docs/conventions.md`` section 3).

    Returns:
        dict with ``t`` (N,) s, ``l`` (N, 3) m, ``ldot`` (N, 3) m/s, ``F`` (N, 3) N,
        ``servo_torques`` (N, 3) N m (psi, alpha, beta) for ``full``, ``None`` for ``reduced``.

    Raises:
        ValueError: Unknown route or variant.
        tripod.exceptions.TripodError: The move leaves the workspace.
    """
    if route not in ROUTES:
        raise ValueError(f"route must be one of {ROUTES}, got {route!r}")
    if variant not in VARIANTS:
        raise ValueError(f"variant must be 'reduced' or 'full', got {variant!r}")
    params = params if params is not None else Parameters()
    t = np.atleast_1d(np.asarray(t, dtype=float))
    if route != "pinocchio":
        out = along_move(params, t, printed=(route == "paper-printed"), variant=variant)
        torques = out["servo_torques"] if variant == "full" else None
        return {"t": t, "l": out["l"], "ldot": out["ldot"], "F": out["F"],
                "servo_torques": torques}
    robot = Tripod(variant, params=params)
    md = inverse_dynamics_along(robot, PackagingParabola.from_params(params), t)
    return {"t": t, "l": md.l, "ldot": md.ldot, "F": md.F, "servo_torques": md.servo_torques}
