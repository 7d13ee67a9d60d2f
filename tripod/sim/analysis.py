"""Studies of the plant's numerics: the integrator / stabilisation study of ``docs/tracking.md``.

:func:`drift_study` runs the compensating controller (full model, 1 kHz) along the packaging move
on plants with every integrator and stabilisation, and reports the loop drift, the tracking error
and the cost; ``benchmarks/tracking.py`` prints its table in the full run.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from tripod.control import CompensatingController, Controller
from tripod.sim.episode import run_episode
from tripod.sim.plant import INTEGRATORS, STABILISATIONS, Plant
from tripod.trajectories import PackagingParabola, Trajectory

__all__ = ["drift_study"]


def drift_study(configs: list[dict[str, Any]] | None = None, trajectory: Trajectory | None = None,
                controller: Controller | None = None) -> list[dict[str, Any]]:
    """Loop-constraint drift, tracking error and cost of integrator/stabilisation choices.

    Each config is a dict of :class:`Plant` keyword arguments (``integrator``, ``stabilisation``,
    ``baumgarte``, ``dt``). Each runs ``controller`` (default: the compensating controller on
    the full model, 1 kHz) along ``trajectory`` (default: the packaging move). The default
    configs are every integrator with every stabilisation at 1 ms, and RK4 + Baumgarte at
    0.1 ms as the accuracy reference.

    Returns:
        One dict per config: the config, ``max_violation_m`` (max |residual|_inf over the run),
        ``final_velocity_violation`` (|J v|_inf at the end, m/s), ``rms_mm``, ``max_mm``,
        ``ms_per_step`` (wall time per plant step, ms) and ``failed``.
    """
    if configs is None:
        configs = [{"integrator": i, "stabilisation": s} for i in INTEGRATORS
                   for s in STABILISATIONS]
        configs.append({"integrator": "rk4", "stabilisation": "baumgarte", "dt": 1e-4})
    rows = []
    for cfg in configs:
        plant = Plant(**cfg)
        traj = trajectory if trajectory is not None else PackagingParabola.from_params(plant.params)
        ctrl = controller if controller is not None else CompensatingController("full")
        log = run_episode(plant, ctrl, traj, catch_errors=True)
        rows.append({**cfg, "max_violation_m": float(np.nanmax(log.constraint_violation)),
                     "final_velocity_violation": plant.velocity_violation(),
                     "rms_mm": log.rms_error_mm, "max_mm": log.max_error_mm,
                     "ms_per_step": 1e3 * log.wall_time / max(plant.steps, 1),
                     "failed": log.failed})
    return rows

