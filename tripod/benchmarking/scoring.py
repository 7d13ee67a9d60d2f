"""Running and scoring the benchmark's episodes: :func:`run_spec`, :func:`score`, and one table
row per (controller, condition) with the protocol's statistics (:func:`aggregate`).

A row (:data:`ROW_KEYS`) holds, over the episodes that did not fail, the mean, the interquartile
mean and its 95 % bootstrap interval (:mod:`tripod.benchmarking.statistics`) and the worst of the
per-episode RMS errors of E; maxima of the error, force and voltage; totals of limit violations
and failures. A deterministic condition is one episode (n = 1): its row has no interval (NaN).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from tripod.benchmarking.episodes import EpisodeSpec, make_plant
from tripod.benchmarking.statistics import DEFAULT_REPS, bootstrap_ci
from tripod.exceptions import ParameterError, TripodError
from tripod.parameters import Parameters
from tripod.sim import SimulationLog, run_episode
from tripod.trajectories import PackagingParabola, Trajectory

__all__ = ["ROW_KEYS", "GUARD_NOMINAL_RMS_MM", "DRIFT_BOUND_M", "run_spec", "score",
           "aggregate", "rms_matrix", "save_episode_log"]

#: Keys of every table row (JSON of ``benchmarks/tracking.py``).
ROW_KEYS = ("controller", "condition", "control_dt", "episodes", "runs", "rms_mm", "rms_mm_iqm",
            "rms_mm_ci_low", "rms_mm_ci_high", "rms_mm_worst", "max_mm", "peak_force_N",
            "peak_voltage_V", "violations", "failures")

#: Regression bound on the compensating controller's (full model) nominal RMS error of E at 1 ms, mm.
#: Measured 0.00308 mm with the programmed hold prediction (deterministic: the nominal episode has
#: no random input; it agrees to 1e-9 mm between runs and machines, docs/tracking.md); the bound
#: is 3x that, still 5x inside the 0.05 mm requirement: a regression that doubles the error (e.g.
#: losing the hold compensation: 0.052 mm) fails CI, round-off never does.
GUARD_NOMINAL_RMS_MM = 0.01

#: Stated bound on the plant's loop-constraint drift (largest |residual|_inf in any episode), m.
#: Measured over the full benchmark (364 episodes): 9.2e-13 m nominal, 5.9e-12 m with PD, up to
#: 3.9e-11 m with sensor noise (the noisy voltages jump every period, raising RK4's local
#: error); the bound leaves a factor 2.5 over the worst case.
DRIFT_BOUND_M = 1e-10



def run_spec(spec: EpisodeSpec, controller, trajectory: Trajectory | None = None, *,
             control_dt: float = 1e-3, **plant_kwargs: Any) -> tuple[SimulationLog | None, dict]:
    """Run one episode and score it; a model error of the controller counts as a failure.

    Returns:
        ``(log, score)``; ``log`` is ``None`` when the episode could not start.
    """
    plant = make_plant(spec, **plant_kwargs)
    traj = trajectory if trajectory is not None else PackagingParabola.from_params(Parameters())
    try:
        log = run_episode(plant, controller, traj, control_dt=control_dt, catch_errors=True)
    except TripodError as exc:  # e.g. a NaN command: a failure of the controller
        return None, _failed_score(f"{type(exc).__name__}: {exc}")
    return log, score(log, plant.params)


def save_episode_log(log: SimulationLog | None, log_dir, controller: str, condition: str,
                     index: int, spec: EpisodeSpec, control_dt: float):
    """Write the log of one benchmark episode as ``LOG_DIR/<controller>_<condition>_<T>ms_
    ep<index>.npz`` (:meth:`SimulationLog.save`), labelled with the controller, condition,
    episode index, control period (s) and the episode's spec (payload kg, friction factor,
    noise m, seed); the path, or ``None`` when the episode could not start (no log)."""
    if log is None:
        return None
    safe = "".join(c if c.isalnum() or c in "-._" else "-" for c in controller)
    name = f"{safe}_{condition}_{control_dt * 1e3:g}ms_ep{index:02d}.npz"
    return log.save(Path(log_dir) / name, controller_label=controller, condition=condition,
                    episode=index, control_dt=control_dt, payload_mass=spec.payload_mass,
                    friction_scale=spec.friction_scale, noise_std=spec.noise_std,
                    spec_seed=spec.seed)


def _failed_score(message: str) -> dict[str, Any]:
    nan = float("nan")
    return {"rms_mm": nan, "max_mm": nan, "peak_force_N": nan, "peak_voltage_V": nan,
            "violations": 0, "voltage_saturations": 0, "force_over_rating": 0,
            "speed_over_rating": 0, "max_constraint_violation_m": nan, "failed": True,
            "event": message}


def score(log: SimulationLog, params: Parameters) -> dict[str, Any]:
    """Per-episode scores of a log against the ratings in ``params``.

    Returns:
        ``rms_mm``, ``max_mm``: RMS and largest |p_E - p_E_ref| over the logged samples of the
        move (t = 0 .. tau every control period), mm; ``peak_force_N``: largest applied |F_i|;
        ``peak_voltage_V``: largest *commanded* |u_i| (before the drivers saturate it);
        ``violations``: control periods in which some limit was exceeded, the sum of
        ``voltage_saturations`` (|u| > u_max), ``force_over_rating`` (|F| > F_max, the LA36's
        500 N) and ``speed_over_rating`` (|dl/dt| > v_max, 160 mm/s), each counted once per
        period; ``max_constraint_violation_m``; ``failed`` (an event ended the run) and
        ``event`` (its message or ``None``).
    """
    err = log.error_E
    ok = np.isfinite(err)
    u = np.abs(log.u[np.all(np.isfinite(log.u), axis=1)])
    F = np.abs(log.F[np.all(np.isfinite(log.F), axis=1)])
    dl = np.abs(log.dl[np.all(np.isfinite(log.dl), axis=1)])
    sat = int(np.count_nonzero(np.any(u > params.u_max, axis=1)))
    fover = int(np.count_nonzero(np.any(F > params.F_max, axis=1)))
    vover = int(np.count_nonzero(np.any(dl > params.v_max, axis=1)))
    return {
        "rms_mm": float(1e3 * np.sqrt(np.mean(err[ok] ** 2))) if ok.any() else float("nan"),
        "max_mm": float(1e3 * err[ok].max()) if ok.any() else float("nan"),
        "peak_force_N": float(F.max()) if F.size else float("nan"),
        "peak_voltage_V": float(u.max()) if u.size else float("nan"),
        "violations": sat + fover + vover,
        "voltage_saturations": sat,
        "force_over_rating": fover,
        "speed_over_rating": vover,
        "max_constraint_violation_m": float(np.nanmax(log.constraint_violation)),
        "failed": log.failed,
        "event": log.events[0].message if log.events else None,
    }


def _nanmax(values: Iterable[float]) -> float:
    v = [x for x in values if math.isfinite(x)]
    return max(v) if v else float("nan")


def rms_matrix(scores: Sequence[dict[str, Any]], runs: int = 1) -> np.ndarray:
    """The per-episode RMS errors (mm) of ``scores`` as a (runs, episodes) array.

    ``scores`` lists the episodes of run 0, then those of run 1, ...; when an episode failed
    its run's row cannot be paired, so the array is then the (1, n) row of the episodes that
    did not fail.

    Raises:
        ParameterError: ``len(scores)`` not a multiple of ``runs``.
    """
    if runs < 1 or len(scores) % runs:
        raise ParameterError(f"{len(scores)} scores do not split into runs = {runs}")
    rms = np.array([s["rms_mm"] for s in scores if not s["failed"]], dtype=float)
    if rms.size == len(scores):
        return rms.reshape(runs, -1)
    return rms.reshape(1, -1)


def aggregate(controller: str, condition: str, scores: Sequence[dict[str, Any]], *,
              control_dt: float = float("nan"), runs: int = 1, reps: int = DEFAULT_REPS,
              seed: int = 0) -> dict[str, Any]:
    """One table row from per-episode scores (:data:`ROW_KEYS` and the parts of the counts).

    Args:
        controller, condition: Labels of the row.
        scores: Per-episode :func:`score` dicts, run-major (run 0's episodes first).
        control_dt: The control period of the episodes, s (a label).
        runs: Training seeds the scores come from (1 for a classical controller).
        reps, seed: The bootstrap's resamples and seed.

    ``episodes`` counts the episodes per run; ``rms_mm`` is the mean of the per-episode RMS
    errors of the episodes that did not fail (NaN when all failed), ``rms_mm_iqm`` their IQM
    with ``rms_mm_ci_low``/``rms_mm_ci_high`` its 95 % bootstrap interval over runs and
    episodes (NaN for a single score), ``rms_mm_worst`` the largest; ``max_mm``,
    ``peak_force_N``, ``peak_voltage_V`` and ``max_constraint_violation_m`` are maxima over
    those episodes; ``violations`` (and its parts ``voltage_saturations``,
    ``force_over_rating``, ``speed_over_rating``) and ``failures`` are totals over all.
    """
    good = [s for s in scores if not s["failed"]]
    rms = rms_matrix(scores, runs)
    nan = float("nan")
    mean = iqm_v = lo = hi = nan
    if rms.size:
        mean = float(rms.mean())
        iqm_v, lo, hi = bootstrap_ci(rms, reps=reps, seed=seed)
        if rms.size == 1:
            lo = hi = nan
    return {
        "controller": controller,
        "condition": condition,
        "control_dt": float(control_dt),
        "episodes": len(scores) // runs,
        "runs": int(runs),
        "rms_mm": mean,
        "rms_mm_iqm": iqm_v,
        "rms_mm_ci_low": lo,
        "rms_mm_ci_high": hi,
        "rms_mm_worst": float(rms.max()) if rms.size else nan,
        "max_mm": _nanmax(s["max_mm"] for s in good),
        "peak_force_N": _nanmax(s["peak_force_N"] for s in good),
        "peak_voltage_V": _nanmax(s["peak_voltage_V"] for s in good),
        "violations": int(sum(s["violations"] for s in scores)),
        "voltage_saturations": int(sum(s["voltage_saturations"] for s in scores)),
        "force_over_rating": int(sum(s["force_over_rating"] for s in scores)),
        "speed_over_rating": int(sum(s["speed_over_rating"] for s in scores)),
        "failures": int(sum(bool(s["failed"]) for s in scores)),
        "max_constraint_violation_m": _nanmax(s["max_constraint_violation_m"] for s in good),
        "events": [s["event"] for s in scores if s["event"]],
    }
