"""Route 2 of the time-optimal law: a direct transcription solved by IPOPT (through CasADi).

Independent of route 1 (:mod:`~tripod.trajectories.reachability`) in everything but the path and
the model: another discretisation, its own evaluation of the dynamics, another solver and another
starting point.

* Unknowns: the path speed y_k = s' at the nodes of the grid (y_0 = y_N = 0), with x = y^2
  linear in s on each interval (so s'' = (y_{k+1}^2 - y_k^2) / (2 (s_{k+1} - s_k)) there, and the
  interval takes 2 (s_{k+1} - s_k) / (y_k + y_{k+1}) s, exactly).
* Objective: the duration, the sum of those times.
* Limits: the forces and voltages (1), (2) of :mod:`~tripod.trajectories.path_coefficients` at the
  **midpoint** of each interval (midpoint rule: coefficients at (s_k + s_{k+1}) / 2, s'^2 the
  mean of x_k and x_{k+1}, s' the mean of y_k and y_{k+1}; route 1 imposes them at the nodes),
  from coefficients evaluated there by :func:`~tripod.trajectories.path_coefficients.path_dynamics`
  itself (route 1 evaluates the nodes); the rod speeds at the nodes, as bounds on y_k.
* Solver: IPOPT's interior point method with CasADi's exact derivatives, started from the
  paper's cycloidal law at the shortest duration its rod speeds allow (forces and voltages
  may exceed their limits there: IPOPT does not need a feasible start; route 1 needs no start).

CasADi (a development dependency of the project, pinned in ``pyproject.toml``) is imported on
the first call.
"""

from __future__ import annotations

import numpy as np

from tripod.exceptions import TripodError
from tripod.model import kinematics as kin
from tripod.model.robot import Tripod
from tripod.trajectories.base import Trajectory
from tripod.trajectories.path_coefficients import PathLimits, geometric_path, path_dynamics, path_grid
from tripod.trajectories.phase_profile import PhaseProfile
from tripod.trajectories.time_scaling import law_samples

__all__ = ["transcription_profile", "IPOPT_TOL"]

#: IPOPT's convergence tolerance (its scaled NLP error); the durations it returns are then
#: stable to about 1e-9 relative, far below the discretisation error.
IPOPT_TOL = 1e-10
#: Smallest path speed of an interior node, 1/s: keeps the objective's denominators positive.
_Y_FLOOR = 1e-6


def _initial_guess(s: np.ndarray, cap: np.ndarray) -> np.ndarray:
    """s' of the cycloidal law (7) at the shortest duration at which its rod speeds stay within
    the limit at the nodes (``cap``: the largest s' of the rod-speed limit at each node)."""
    su, s1, _ = law_samples("cycloidal", 20001)
    shape = np.interp(s, su, s1)
    tau = float(np.max(shape / cap))
    return shape / tau


def transcription_profile(robot: Tripod, trajectory: Trajectory, limits: PathLimits,
                          n: int = 400, *, clustering: float | None = None) -> PhaseProfile:
    """The time-optimal law by direct transcription and IPOPT.

    Args:
        robot: The model (``full`` or ``reduced``).
        trajectory: A motion with a geometric path
            (:func:`~tripod.trajectories.path_coefficients.geometric_path`).
        limits: The scaled limits.
        n: Number of grid intervals (:func:`~tripod.trajectories.path_coefficients.path_grid`).
        clustering: Grid clustering (the default of ``path_grid`` when ``None``).

    Returns:
        The :class:`~tripod.trajectories.phase_profile.PhaseProfile` (route
        ``"transcription"``).

    Raises:
        ImportError: CasADi is not installed.
        TripodError: IPOPT did not converge.
        WorkspaceError, ParameterError: as :func:`~tripod.trajectories.path_coefficients.path_dynamics`.
    """
    import casadi as ca  # noqa: PLC0415 -- optional (a dev dependency), loaded on first use

    path = geometric_path(robot, trajectory)
    s = path_grid(n) if clustering is None else path_grid(n, clustering)
    mid = 0.5 * (s[1:] + s[:-1])
    delta = np.diff(s)
    dyn = path_dynamics(robot, path, mid)
    P, P1, _ = path._geometry(s)
    dl_nodes = kin.leg_state(robot.params, P, P1, np.zeros_like(P), check=False).dl
    speed = np.abs(dl_nodes).max(axis=1)
    cap = np.where(speed > 0.0, limits.v_max / np.maximum(speed, 1e-300), 1e3)

    y = ca.SX.sym("y", s.size)
    x = y * y
    u = (x[1:] - x[:-1]) / (2.0 * delta)
    xm = 0.5 * (x[1:] + x[:-1])
    ym = 0.5 * (y[1:] + y[:-1])
    rows = []
    for i in range(3):
        F = dyn.a[:, i] * u + dyn.b[:, i] * xm + dyn.c[:, i] * ym + dyn.d[:, i]
        rows.append(F / limits.F_max)
        rows.append((F + limits.s_emf * dyn.dl_ds[:, i] * ym) / limits.voltage_force)
    g = ca.vertcat(*rows)
    f = ca.sum1(2.0 * delta / (y[1:] + y[:-1]))
    solver = ca.nlpsol("time_optimal", "ipopt", {"x": y, "f": f, "g": g},
                       {"ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": False,
                        "ipopt.tol": IPOPT_TOL, "ipopt.max_iter": 3000})
    lbx = np.full(s.size, _Y_FLOOR)
    ubx = cap.copy()
    lbx[[0, -1]] = 0.0
    ubx[[0, -1]] = 0.0
    y0 = np.clip(_initial_guess(s, cap), lbx, ubx)
    res = solver(x0=y0, lbx=lbx, ubx=ubx, lbg=-1.0, ubg=1.0)
    status = solver.stats()["return_status"]
    if not solver.stats()["success"]:
        raise TripodError(f"IPOPT did not solve the time-optimal transcription: {status}")
    ys = np.clip(np.asarray(res["x"], dtype=float).ravel(), 0.0, None)
    ys[[0, -1]] = 0.0
    return PhaseProfile(s, ys, "transcription")
