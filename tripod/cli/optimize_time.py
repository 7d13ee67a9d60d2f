"""``tripod optimize-time``: a path run as fast as the actuator limits allow, or a study of it
(``--report``: :mod:`tripod.cli.time_reports`) (:mod:`tripod.cli`)."""

from __future__ import annotations

import argparse
import json
from typing import Any

import numpy as np

from tripod.benchmarking import CONTROLLERS, motions
from tripod.benchmarking.tables import json_safe
from tripod.cli._args import MODELS, _real_arg, _samples_arg
from tripod.cli.time_reports import (
    CLOSED_LOOP_CONTROLLERS,
    CLOSED_LOOP_MARGINS,
    CONVERGENCE_GRIDS,
    REPORTS,
    _motion,
    _report,
)
from tripod.exceptions import ParameterError
from tripod.model.robot import Tripod
from tripod.parameters import Parameters
from tripod.trajectories import inverse_dynamics_along, optimize_time
from tripod.trajectories.time_optimal import DEFAULT_GRID, DEFAULT_WINDOW
from tripod.trajectories.time_optimal import ROUTES as TIME_OPTIMAL_ROUTES


def compute_time_optimal(model: str = "full", margin: float = 1.0, samples: int = 101,
                  motion: str = "packaging", route: str = "reachability",
                  grid: int = DEFAULT_GRID, window: float = DEFAULT_WINDOW,
                  lift: float | None = None, params: Parameters | None = None) -> dict[str, Any]:
    """The data printed by ``tripod optimize-time`` (SI units, JSON-ready).

    Args:
        model: ``"full"`` or ``"reduced"``.
        margin: Factor on the three ratings, in (0, 1].
        samples: Number of equally spaced sample times of the smoothed move, >= 2.
        motion: A name of :func:`tripod.benchmarking.motions`.
        route: ``"reachability"`` or ``"transcription"``.
        grid: Grid intervals.
        window: Smoothing window, s.
        lift: Chord clearance of the packaging parabola, m (``None``: the literal (7)).
        params: Parameter set (v1 when ``None``).

    Returns:
        A dict with ``duration_s`` (the smoothed move), ``optimal_duration_s`` (the optimum of
        the grid), ``paper_law_min_tau_s``, ``margin``, ``model`` and the samples ``t``, ``s``,
        ``sdot``, ``sddot``, ``l``, ``ldot``, ``F``, ``u`` (the forces from the model's inverse
        dynamics along the smoothed move, the voltages by (21)), and the peaks.

    Raises:
        ParameterError, NonFiniteInputError: bad margin, lift, grid, window or motion.
        WorkspaceError: the path leaves the workspace.
    """
    if motion not in motions():
        raise ParameterError(f"parameter 'motion' must be one of {tuple(motions())}, got {motion!r}")
    robot = Tripod(model, params=params)
    p = robot.params
    res = optimize_time(robot, _motion(motion, p, lift), margin, route=route, grid=grid,
                       window=window)
    traj = res.trajectory
    t = traj.times(samples)
    md = inverse_dynamics_along(robot, traj, t)
    sig, sd, sdd = traj.path_coordinate(t)
    u = (md.F + p.s * md.ldot) / p.r
    lim = res.limits
    return {
        "model": model, "motion": motion, "route": route, "margin": lim.margin, "grid": grid,
        "duration_s": traj.duration, "optimal_duration_s": res.optimal_duration,
        "smoothing_window_s": traj.law.window, "stretch": traj.law.stretch,
        "paper_law_min_tau_s": res.paper_law_min_tau,
        "limits": {"v_max": lim.v_max, "F_max": lim.F_max, "u_max": lim.u_max},
        "peaks": {"ldot": float(np.abs(md.ldot).max()), "F": float(np.abs(md.F).max()),
                  "u": float(np.abs(u).max())},
        "units": {"t": "s", "s": "1", "sdot": "1/s", "sddot": "1/s^2", "l": "m", "ldot": "m/s",
                  "F": "N", "u": "V"},
        "t": t.tolist(), "s": sig.tolist(), "sdot": sd.tolist(), "sddot": sdd.tolist(),
        "l": md.l.tolist(), "ldot": md.ldot.tolist(), "F": md.F.tolist(), "u": u.tolist(),
    }


def _optimize_time_table(obj: dict[str, Any]) -> str:
    """A readable table (mm, mm/s, N, V) with the durations and the peaks."""
    lim, peaks = obj["limits"], obj["peaks"]
    lines = [
        f"time-optimal {obj['motion']} move (docs/time_optimal.md): model {obj['model']}, "
        f"margin {obj['margin']:g}, route {obj['route']}, {obj['grid']} grid intervals",
        f"optimal duration {obj['optimal_duration_s']:.4f} s; smoothed move "
        f"{obj['duration_s']:.4f} s (window {1e3 * obj['smoothing_window_s']:g} ms, stretch "
        f"{obj['stretch']:.5f}); the paper's law (7) needs tau >= "
        f"{obj['paper_law_min_tau_s']:.4f} s within the same limits",
    ]
    cols = (["t [s]", "s", "ds/dt [1/s]"] + [f"l{i} [mm]" for i in (1, 2, 3)]
            + [f"dl{i}/dt [mm/s]" for i in (1, 2, 3)] + [f"F{i} [N]" for i in (1, 2, 3)]
            + [f"u{i} [V]" for i in (1, 2, 3)])
    widths = [max(len(c), 8) for c in cols]
    lines.append("  ".join(c.rjust(w) for c, w in zip(cols, widths, strict=True)))
    for k in range(len(obj["t"])):
        row = [f"{obj['t'][k]:.4f}", f"{obj['s'][k]:.5f}", f"{obj['sdot'][k]:.4f}"]
        row += [f"{1e3 * x:.2f}" for x in obj["l"][k]]
        row += [f"{1e3 * x:.2f}" for x in obj["ldot"][k]]
        row += [f"{x:.2f}" for x in obj["F"][k]]
        row += [f"{x:.3f}" for x in obj["u"][k]]
        lines.append("  ".join(c.rjust(w) for c, w in zip(row, widths, strict=True)))
    lines.append(
        f"peak |dl/dt| = {1e3 * peaks['ldot']:.2f} mm/s (limit {1e3 * lim['v_max']:.4g}), "
        f"peak |F| = {peaks['F']:.1f} N (limit {lim['F_max']:.4g}), "
        f"peak |u| = {peaks['u']:.3f} V (limit {lim['u_max']:.4g})")
    return "\n".join(lines)


def _cmd_optimize_time(args: argparse.Namespace) -> int:
    # a ParameterError or NonFiniteInputError exits 2 (bad_input_exit, tripod.cli.main)
    if args.report is None:
        obj = compute_time_optimal(args.model, args.margin, args.samples, args.motion, args.route,
                                   args.grid, args.window, args.lift)
        text = json.dumps(obj, allow_nan=False) if args.json else _optimize_time_table(obj)
    else:
        rows, table = _report(args)
        text = json.dumps(json_safe(rows), allow_nan=False) if args.json else table
    print(text)
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``optimize-time`` subcommand to ``sub`` (the subparsers of :func:`tripod.cli.build_parser`)."""
    p = sub.add_parser(
        "optimize-time", help="the fastest run of a path within the actuator limits",
        description="The time-optimal law of a geometric path (the packaging move by default) "
        "under |dl/dt| <= m v_max, |F| <= m F_max, |u| <= m u_max per leg (docs/time_optimal.md): "
        "the durations and N samples of the smoothed move, or a study (--report).")
    p.add_argument("--model", choices=MODELS, default="full",
                   help="model variant of docs/conventions.md section 3 (default: %(default)s)")
    p.add_argument("--margin", type=_real_arg, default=1.0, metavar="M",
                   help="factor on the three ratings, in (0, 1] (default: %(default)s)")
    p.add_argument("--samples", type=_samples_arg, default=101, metavar="N",
                   help="number of sample times of the move, >= 2 (default: %(default)s)")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object in SI units instead of the table")
    p.add_argument("--motion", choices=tuple(motions()), default="packaging", metavar="NAME",
                   help="a motion of tripod.benchmarking.motions(): "
                   f"{', '.join(motions())} (default: %(default)s)")
    p.add_argument("--route", choices=TIME_OPTIMAL_ROUTES, default="reachability",
                   help="reachability (controllable sets) or transcription (IPOPT) "
                   "(default: %(default)s)")
    p.add_argument("--grid", type=_samples_arg, default=DEFAULT_GRID, metavar="N",
                   help="number of grid intervals in s (default: %(default)s)")
    p.add_argument("--window", type=_real_arg, default=DEFAULT_WINDOW, metavar="SECONDS",
                   help="width of the smoothing window, s (default: %(default)s)")
    p.add_argument("--lift", type=_real_arg, default=None, metavar="METRES",
                   help="packaging move only: the parabola's clearance above the chord, m "
                   "(default: the literal (7))")
    p.add_argument("--report", choices=REPORTS, default=None,
                   help="print a study as a Markdown table instead: motions, convergence or "
                   "closed-loop")
    p.add_argument("--margins", type=_real_arg, nargs="+", default=list(CLOSED_LOOP_MARGINS),
                   metavar="M", help="--report closed-loop: the margins (default: %(default)s)")
    p.add_argument("--grids", type=_samples_arg, nargs="+", default=list(CONVERGENCE_GRIDS),
                   metavar="N", help="--report convergence: the grids (default: %(default)s)")
    p.add_argument("--controllers", nargs="+", choices=CONTROLLERS,
                   default=list(CLOSED_LOOP_CONTROLLERS), metavar="NAME",
                   help=f"--report closed-loop: a subset of {', '.join(CONTROLLERS)} "
                   "(default: %(default)s)")
    p.set_defaults(func=_cmd_optimize_time, bad_input_exit=2)
