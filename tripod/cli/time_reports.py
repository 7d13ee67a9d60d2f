"""The studies of ``tripod optimize-time --report`` (motions, convergence, closed-loop) and the
largest margin meeting the paper's tracking requirement (:mod:`tripod.cli`)."""

from __future__ import annotations

import argparse
import math
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

import tripod.cli as _cli  # the package: _closed_loop is looked up there (a test seam)
from tripod.benchmarking import episodes, make_controller, motions, run_spec
from tripod.exceptions import ParameterError
from tripod.model.robot import Tripod
from tripod.parameters import Parameters
from tripod.trajectories import (
    PackagingParabola,
    Trajectory,
    optimal_profile,
    optimize_time,
    path_dynamics,
    path_grid,
    transcription_profile,
)
from tripod.trajectories.time_optimal import DEFAULT_GRID, DEFAULT_WINDOW
from tripod.trajectories.time_optimal import ROUTES as TIME_OPTIMAL_ROUTES

#: The paper's requirement on the nominal RMS error of E, mm (``docs/time_optimal.md``).
RMS_REQUIREMENT_MM = 0.05
#: The studies of ``tripod optimize-time --report``.
REPORTS = ("motions", "convergence", "closed-loop")
#: Default margins and controllers of ``--report closed-loop``.
CLOSED_LOOP_MARGINS = (1.0, 0.95, 0.9, 0.8)
CLOSED_LOOP_CONTROLLERS = ("compensating-full", "compensating-reduced", "dob")
#: Default grids of ``--report convergence``.
CONVERGENCE_GRIDS = (250, 500, 1000, 2000)
#: Resolution of the margin search of :func:`largest_margin`.
MARGIN_RESOLUTION = 0.005
_CONTROL_DT = 1e-3  # the paper's control period (docs/conventions.md section 6)


def _motion(name: str, params: Parameters, lift: float | None) -> Trajectory:
    """The motion ``name`` of :func:`tripod.benchmarking.motions` (the packaging move with
    ``lift`` when given)."""
    if name == "packaging":
        return PackagingParabola.from_params(params, lift=lift)
    if lift is not None:
        raise ParameterError(f"parameter 'lift' applies to the packaging move only, not to {name!r}")
    return motions(params)[name]


def motion_rows(model: str = "full", margin: float = 1.0, grid: int = DEFAULT_GRID,
                window: float = DEFAULT_WINDOW) -> list[dict[str, Any]]:
    """Per motion of :func:`tripod.benchmarking.motions`: its programmed duration, the smallest
    duration of the paper's law (7) within the limits, the optimal duration by both routes and
    the smoothed move's; ``None`` where the motion has no geometric path of M."""
    robot = Tripod(model)
    rows = []
    for name, move in motions(robot.params).items():
        row: dict[str, Any] = {"motion": name, "programmed_s": move.duration}
        try:
            res = optimize_time(robot, move, margin, grid=grid, window=window)
        except ParameterError as exc:
            rows.append({**row, "paper_law_min_tau_s": None, "optimal_s": None,
                         "transcription_s": None, "duration_s": None, "note": str(exc)})
            continue
        two = transcription_profile(robot, move, res.limits, grid).duration
        rows.append({**row, "paper_law_min_tau_s": res.paper_law_min_tau,
                     "optimal_s": res.optimal_duration, "transcription_s": two,
                     "duration_s": res.duration, "note": ""})
    return rows


def _motion_table(rows: list[dict[str, Any]]) -> str:
    head = ("motion", "programmed [s]", "paper law min tau [s]", "optimal, reachability [s]",
            "optimal, transcription [s]", "routes differ", "smoothed move [s]",
            "paper law / smoothed")
    lines = ["| " + " | ".join(head) + " |", "|---|" + "---:|" * (len(head) - 1)]
    for r in rows:
        if r["optimal_s"] is None:
            lines.append(f"| {r['motion']} | {r['programmed_s']:.3g} | " + " | ".join(["n/a"] * 6)
                         + " |")
            continue
        diff = r["transcription_s"] / r["optimal_s"] - 1.0
        lines.append(f"| {r['motion']} | {r['programmed_s']:.3g} | {r['paper_law_min_tau_s']:.4f} | "
                     f"{r['optimal_s']:.5f} | {r['transcription_s']:.5f} | {100 * diff:+.3f} % | "
                     f"{r['duration_s']:.3f} | {r['paper_law_min_tau_s'] / r['duration_s']:.2f} |")
    return "\n".join(lines)


def convergence_rows(model: str = "full", margin: float = 1.0, motion: str = "packaging",
                     grids: Sequence[int] = CONVERGENCE_GRIDS) -> list[dict[str, Any]]:
    """The optimal duration of both routes on each grid, with its relative change from the
    previous grid and the wall-clock time of the computation."""
    robot = Tripod(model)
    path = _motion(motion, robot.params, None)
    rows = []
    for route in TIME_OPTIMAL_ROUTES:
        last = None
        for n in grids:
            t0 = time.perf_counter()
            d = optimal_profile(robot, path, margin, route=route, grid=n).duration
            rows.append({"route": route, "grid": int(n), "duration_s": d,
                         "change": None if last is None else d / last - 1.0,
                         "wall_s": time.perf_counter() - t0})
            last = d
    return rows


def _convergence_table(rows: list[dict[str, Any]]) -> str:
    lines = ["| route | grid intervals | optimal duration [s] | change from the previous grid | "
             "wall-clock [s] |", "|---|---:|---:|---:|---:|"]
    for r in rows:
        change = "" if r["change"] is None else f"{100 * r['change']:+.4f} %"
        lines.append(f"| {r['route']} | {r['grid']} | {r['duration_s']:.6f} | {change} | "
                     f"{r['wall_s']:.2f} |")
    return "\n".join(lines)


def _closed_loop(robot: Tripod, path: Trajectory, margin: float, controller: str,
                 window: float, grid: int) -> dict[str, Any]:
    """One nominal episode of ``controller`` along the time-optimal move at ``margin``."""
    res = optimize_time(robot, path, margin, grid=grid, window=window, quantum=_CONTROL_DT)
    spec = episodes("nominal", 1)[0]
    log, sc = run_spec(spec, make_controller(controller, control_dt=_CONTROL_DT), res.trajectory,
                       control_dt=_CONTROL_DT)
    rms_M = (float("nan") if log is None else
             float(1e3 * np.sqrt(np.mean(np.sum((log.p_M - log.p_M_ref) ** 2, axis=1)))))
    return {"controller": controller, "margin": res.margin, "duration_s": res.duration,
            "rms_mm": sc["rms_mm"], "max_mm": sc["max_mm"], "rms_M_mm": rms_M,
            "peak_voltage_V": sc["peak_voltage_V"], "peak_force_N": sc["peak_force_N"],
            "saturated_periods": sc["voltage_saturations"],
            "force_over_rating": sc["force_over_rating"],
            "speed_over_rating": sc["speed_over_rating"], "failed": sc["failed"]}


def largest_margin(controller: str, known: Sequence[dict[str, Any]] = (), *,
                   model_path: tuple[Tripod, Trajectory] | None = None,
                   window: float = DEFAULT_WINDOW, grid: int = DEFAULT_GRID,
                   target_mm: float = RMS_REQUIREMENT_MM) -> dict[str, Any]:
    """The largest margin (the least headroom, hence the fastest move) at which ``controller``
    tracks the time-optimal move with a nominal RMS error of E under ``target_mm``.

    Starts from the closed-loop rows ``known`` (:func:`closed_loop_rows`): the largest passing
    margin and the smallest failing one above it bracket the answer, which a bisection narrows
    to :data:`MARGIN_RESOLUTION`. When no known margin passes, the smallest margin at which the
    path can be held at rest (rounded up to 1e-4) is tried: if it fails too, the answer is
    ``None``.

    Returns:
        ``{"controller", "margin" (or None), "duration_s", "rms_mm", "evaluations"}``; with no
        passing margin, ``duration_s`` and ``rms_mm`` are those of the smallest margin tried.
    """
    robot, path = model_path or (Tripod("full"), PackagingParabola.from_params(Parameters()))
    rows = {r["margin"]: r for r in known if r["controller"] == controller}
    evals = 0

    def run(m: float) -> dict[str, Any]:
        nonlocal evals
        if m not in rows:
            rows[m] = _cli._closed_loop(robot, path, m, controller, window, grid)
            evals += 1
        return rows[m]

    def ok(r: dict[str, Any]) -> bool:
        return not r["failed"] and r["rms_mm"] < target_mm

    passing = [m for m, r in rows.items() if ok(r)]
    lo = max(passing, default=None)
    if lo is None:
        need = path_dynamics(robot, path, path_grid(grid)).static_margin(robot.params)
        lo = math.ceil(need * 1e4) / 1e4
        if not ok(run(lo)):
            r = rows[lo]
            return {"controller": controller, "margin": None, "duration_s": r["duration_s"],
                    "rms_mm": r["rms_mm"], "smallest_margin_tried": lo, "evaluations": evals}
    failing = [m for m, r in rows.items() if m > lo and not ok(r)]
    hi = min(failing, default=None)
    if hi is None and lo < 1.0:
        hi = 1.0 if not ok(run(1.0)) else None
        lo = 1.0 if hi is None else lo
    while hi is not None and hi - lo > MARGIN_RESOLUTION:
        mid = round(0.5 * (lo + hi), 6)
        if ok(run(mid)):
            lo = mid
        else:
            hi = mid
    r = rows[lo]
    return {"controller": controller, "margin": lo, "duration_s": r["duration_s"],
            "rms_mm": r["rms_mm"], "evaluations": evals}


def closed_loop_rows(margins: Sequence[float] = CLOSED_LOOP_MARGINS,
                     controllers: Sequence[str] = CLOSED_LOOP_CONTROLLERS, *,
                     window: float = DEFAULT_WINDOW, grid: int = DEFAULT_GRID
                     ) -> list[dict[str, Any]]:
    """The time-optimal packaging move (full model, margin m) tracked on the nominal full plant
    at 1 ms by each controller (:func:`tripod.benchmarking.make_controller`, tuned gains): the
    RMS and largest error of E (mm), the RMS error of M (mm: the part of E's error that is not
    the gripper's), the peak commanded voltage (V), the peak applied force (N) and the control
    periods with the voltage saturated or a rating exceeded."""
    robot = Tripod("full")
    path = PackagingParabola.from_params(robot.params)
    return [_cli._closed_loop(robot, path, m, c, window, grid) for m in margins for c in controllers]


def _closed_loop_table(rows: list[dict[str, Any]], best: list[dict[str, Any]]) -> str:
    head = ("controller", "margin", "duration [s]", "RMS E [mm]", "max E [mm]", "RMS M [mm]",
            "peak abs(u) [V]", "peak abs(F) [N]", "saturated periods",
            "periods over F_max / v_max", "failed")
    lines = ["| " + " | ".join(head) + " |", "|---|" + "---:|" * (len(head) - 1)]
    for r in sorted(rows, key=lambda r: (r["controller"], -r["margin"])):
        lines.append(f"| {r['controller']} | {r['margin']:g} | {r['duration_s']:.3f} | "
                     f"{r['rms_mm']:.4f} | {r['max_mm']:.4f} | {r['rms_M_mm']:.4f} | "
                     f"{r['peak_voltage_V']:.2f} | "
                     f"{r['peak_force_N']:.1f} | {r['saturated_periods']} | "
                     f"{r['force_over_rating']} / {r['speed_over_rating']} | "
                     f"{'yes' if r['failed'] else 'no'} |")
    lines += ["", f"Largest margin with a nominal RMS error of E under {RMS_REQUIREMENT_MM} mm "
              f"(resolution {MARGIN_RESOLUTION}):", "",
              "| controller | margin | duration [s] | RMS E [mm] |", "|---|---:|---:|---:|"]
    for b in best:
        if b["margin"] is None:
            lines.append(f"| {b['controller']} | none >= {b['smallest_margin_tried']:g} | "
                         f"({b['duration_s']:.3f} at {b['smallest_margin_tried']:g}) | "
                         f"{b['rms_mm']:.4f} |")
        else:
            lines.append(f"| {b['controller']} | {b['margin']:g} | {b['duration_s']:.3f} | "
                         f"{b['rms_mm']:.4f} |")
    return "\n".join(lines)


def _report(args: argparse.Namespace) -> tuple[Any, str]:
    """The rows and the Markdown of ``--report``."""
    if args.report == "motions":
        rows = motion_rows(args.model, args.margin, args.grid, args.window)
        return rows, _motion_table(rows)
    if args.report == "convergence":
        rows = convergence_rows(args.model, args.margin, args.motion, args.grids)
        return rows, _convergence_table(rows)
    rows = closed_loop_rows(args.margins, args.controllers, window=args.window, grid=args.grid)
    best = [largest_margin(c, rows, window=args.window, grid=args.grid)
            for c in args.controllers]
    return {"rows": rows, "largest_margin": best}, _closed_loop_table(rows, best)
