"""The ``tripod`` command line.

Subcommands::

    tripod forces  --model {full,reduced} --tau SECONDS --samples N [--json]
                   [--route {pinocchio,paper,paper-printed}]
    tripod figures --out DIR
    tripod params  [--markdown]
    tripod control --out DIR [--controllers NAME ...]
    tripod optimize-time --model {full,reduced} --margin M [--samples N] [--json]
                   [--motion NAME] [--route {reachability,transcription}] [--grid N]
                   [--window SECONDS] [--lift METRES]
                   [--report {motions,convergence,closed-loop}] [--margins M ...]
                   [--grids N ...] [--controllers NAME ...]
    tripod export-mjcf --out FILE [--payload-mass KG] [--friction-scale X]
                   [--solref TIMECONST DAMPRATIO] [--solimp DMIN DMAX WIDTH]
                   [--timestep SECONDS] [--integrator NAME] [--servos {position,motor}]

``tripod forces`` samples the packaging move of ``docs/conventions.md`` section 4 (the paper's
example: a parabola of M in the plane y = y0, gripper orientation fixed) at N equally spaced times from 0 to
tau inclusive and prints the leg lengths l_i, the rod speeds dl_i/dt, the actuator forces F_i
and, for the ``full`` model, the gripper servo torques (psi, alpha, beta). The table is in mm,
mm/s, N and N m; ``--json`` prints one JSON object in SI units (s, m, m/s, N, N m). When a rod
speed or force exceeds the LA36 ratings (``Parameters.v_max``, ``Parameters.F_max``) a
:class:`tripod.exceptions.ActuatorLimitWarning` is printed on stderr; the exit code stays 0.

``--route pinocchio`` (the default) uses the Pinocchio model (:class:`tripod.Tripod`); ``paper``
and ``paper-printed`` use the paper's formulas, as corrected and as printed
(:func:`tripod.paper.routes.forces_along_move`).

``tripod control`` runs the controllers of ``tripod.benchmarking.CONTROLLERS`` on the packaging
move (nominal full plant, 1 kHz; ``tripod.sim``) and writes, for each, the tracking error
of E, the rod forces and the voltages against time as a PNG in DIR, plus a comparison of the
errors; it prints the benchmark row of each (``docs/tracking.md``).

``tripod optimize-time`` runs a motion's geometric path (the packaging move by default) as fast as
the rod-speed, force and voltage limits times ``--margin`` allow (:func:`tripod.trajectories.
optimize_time`, ``docs/time_optimal.md``) and prints the durations (the optimum of the grid, the
smoothed move, the smallest duration of the paper's law (7) within the same limits) and N samples
of the move (s, s', l, dl/dt, F, u); ``--json`` prints one JSON object in SI units with the keys
``duration_s``, ``paper_law_min_tau_s``, ``margin``, ``model`` and the samples ``t``, ``s``,
``sdot``, ``l``, ``ldot``, ``F``, ``u``. ``--report`` prints a study instead, as a Markdown table
(``--json``: its rows): ``motions`` (every motion of ``tripod.benchmarking.motions()``),
``convergence`` (both routes on refined grids) or ``closed-loop`` (the move tracked on the full
plant by ``--controllers`` at ``--margins``, 1 ms control, and the largest margin at which the
nominal RMS error of E stays under 0.05 mm).

``tripod export-mjcf`` writes the full mechanism as MuJoCo's MJCF (:func:`tripod.model.mjcf.
mjcf_text`, ``docs/mujoco.md``): the polar node tree with the same inertias and joint ranges as
the Pinocchio model, the three leg-to-node closures as ``connect`` equalities, the rods' LA36
characteristic F = r u - s dl/dt as ``general`` actuators with an affine bias (``ctrlrange``
+-u_max), the rod friction as joint damping and the servos as position actuators (their loop's
linear range) or plain motors. ``--payload-mass`` and ``--friction-scale`` give the plant's true
parameters as the benchmark's conditions do (:func:`tripod.sim.plant_parameters`; the servos stay
tuned to the nominal robot, as in the plant). It prints the path written.

Exit codes: 0 success (warnings included), 1 a model error (for example a point outside the
workspace, or a missing optional module), 2 bad arguments (for ``optimize-time`` also a margin
outside (0, 1] or NaN, for ``export-mjcf`` a payload, friction scale, solref, solimp or timestep
outside its range, refused by the library with a named error).

Also runnable as ``python -m tripod`` or ``python -m tripod.cli``.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import sys
import time
import warnings
from collections.abc import Iterator, Sequence
from importlib.metadata import version
from pathlib import Path
from typing import Any

import numpy as np

from tripod.benchmarking import CONTROLLERS, episodes, make_controller, markdown_table, motions, run_spec
from tripod.exceptions import ActuatorLimitWarning, NonFiniteInputError, ParameterError, TripodError
from tripod.model.mjcf import INTEGRATORS as MJCF_INTEGRATORS
from tripod.model.mjcf import SERVO_MODES, mjcf_text
from tripod.model.robot import Tripod
from tripod.model.servo import ServoModel
from tripod.paper.routes import ROUTES, forces_along_move
from tripod.parameters import PARAMETER_INFO, Parameters
from tripod.sim import plant_parameters
from tripod.trajectories import (
    PackagingParabola,
    Trajectory,
    inverse_dynamics_along,
    optimal_profile,
    optimize_time,
    path_dynamics,
    path_grid,
    transcription_profile,
)
from tripod.trajectories.time_optimal import DEFAULT_GRID, DEFAULT_WINDOW
from tripod.trajectories.time_optimal import ROUTES as TIME_OPTIMAL_ROUTES
from tripod.viz.figures import make_figures, make_time_optimal_figures

__all__ = ["main", "build_parser", "compute_forces", "limit_violations", "parameter_table",
           "compute_time_optimal", "motion_rows", "convergence_rows", "closed_loop_rows",
           "largest_margin", "RMS_REQUIREMENT_MM", "export_mjcf_text"]

MODELS = ("full", "reduced")
#: Largest accepted ``--samples`` (a guard against typos such as 1e9).
MAX_SAMPLES = 100_000
SERVO_NAMES = ("psi", "alpha", "beta")


# --------------------------------------------------------------------------------------------
# argument types
# --------------------------------------------------------------------------------------------
def _tau_arg(text: str) -> float:
    """argparse type of ``--tau``: a finite duration > 0 s inside the parameter's valid range."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a duration in seconds, got {text!r}") from None
    if not math.isfinite(value) or value <= 0.0:
        raise argparse.ArgumentTypeError(f"must be a finite duration > 0 s, got {text!r}")
    info = PARAMETER_INFO["tau"]
    if not info.low <= value <= info.high:
        raise argparse.ArgumentTypeError(
            f"must lie in [{info.low:g}, {info.high:g}] s, got {text!r}"
        )
    return value


def _samples_arg(text: str) -> int:
    """argparse type of ``--samples``: an integer in [2, MAX_SAMPLES]."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer >= 2, got {text!r}") from None
    if value < 2:
        raise argparse.ArgumentTypeError(
            f"must be at least 2 (the two ends t = 0 and t = tau), got {value}"
        )
    if value > MAX_SAMPLES:
        raise argparse.ArgumentTypeError(f"must be at most {MAX_SAMPLES}, got {value}")
    return value


# --------------------------------------------------------------------------------------------
# forces along the packaging move
# --------------------------------------------------------------------------------------------
def _forces(params: Parameters, variant: str, t: np.ndarray, route: str) -> dict[str, Any]:
    """Lengths, rates, forces and servo torques along the move by ``route``
    (:func:`tripod.paper.routes.forces_along_move`: the Pinocchio model or the paper's formulas)."""

    out = forces_along_move(params, t, route=route, variant=variant)
    missing = [key for key in ("l", "ldot", "F") if key not in out]
    if missing:
        raise TripodError(f"forces_along_move(route={route!r}) returned no {', '.join(missing)}")
    return {key: out.get(key) for key in ("l", "ldot", "F", "servo_torques")}


def compute_forces(
    model: str = "full",
    tau: float | None = None,
    samples: int = 33,
    route: str = "pinocchio",
    params: Parameters | None = None,
) -> dict[str, Any]:
    """The data printed by ``tripod forces``, as numpy arrays (SI units).

    Args:
        model: ``"full"`` or ``"reduced"`` (``docs/conventions.md`` section 3).
        tau: Duration of the move, s; ``None`` keeps ``params.tau``.
        samples: Number of equally spaced times from 0 to tau inclusive (>= 2).
        route: ``"pinocchio"``, ``"paper"`` or ``"paper-printed"``.
        params: Parameter set (default: v1).

    Returns:
        ``{"t": (N,), "l": (N, 3), "ldot": (N, 3), "F": (N, 3), "servo_torques": (N, 3) or None,
        "params": Parameters}``; servo torques are in the order psi, alpha, beta.
    """
    if model not in MODELS:
        raise ValueError(f"model must be one of {MODELS}, got {model!r}")
    if route not in ROUTES:
        raise ValueError(f"route must be one of {ROUTES}, got {route!r}")
    if samples < 2:
        raise ValueError(f"samples must be at least 2, got {samples}")
    params = params if params is not None else Parameters()
    if tau is not None:
        params = params.replace(tau=tau)
    t = np.linspace(0.0, params.tau, samples)
    out = _forces(params, model, t, route)
    result: dict[str, Any] = {"t": t}
    for key in ("l", "ldot", "F"):
        arr = np.asarray(out[key], dtype=float)
        if arr.shape != (samples, 3):
            raise TripodError(f"route {route!r} returned {key!r} of shape {arr.shape}, "
                              f"expected ({samples}, 3)")
        result[key] = arr
    torques = out.get("servo_torques")
    result["servo_torques"] = (
        np.asarray(torques, dtype=float) if (model == "full" and torques is not None) else None
    )
    result["params"] = params
    return result


def limit_violations(result: dict[str, Any], params: Parameters) -> list[str]:
    """Messages for every LA36 rating (rod speed, force) that ``result`` exceeds; empty if none."""
    t = result["t"]
    messages = []
    checks = (
        ("ldot", params.v_max, "rod speed |dl{i}/dt|", 1e3, "mm/s"),
        ("F", params.F_max, "actuator force |F{i}|", 1.0, "N"),
    )
    for key, limit, label, scale, unit in checks:
        mag = np.abs(result[key])
        k, i = np.unravel_index(int(np.argmax(mag)), mag.shape)
        peak = float(mag[k, i])
        if peak > limit:
            n_over = int(np.count_nonzero(np.any(mag > limit, axis=1)))
            messages.append(
                f"{label.format(i=i + 1)} reaches {peak * scale:.1f} {unit} at t = {t[k]:.3f} s, "
                f"above the LA36 rating of {limit * scale:g} {unit} "
                f"({n_over} of {len(t)} samples exceed it)"
            )
    return messages


def _forces_table(result: dict[str, Any], model: str, route: str) -> str:
    """A readable table (mm, mm/s, N, N m) with a header and a summary line."""
    params: Parameters = result["params"]
    torques = result["servo_torques"]
    n = len(result["t"])
    cols = ["t [s]"]
    cols += [f"l{i} [mm]" for i in (1, 2, 3)]
    cols += [f"dl{i}/dt [mm/s]" for i in (1, 2, 3)]
    cols += [f"F{i} [N]" for i in (1, 2, 3)]
    if torques is not None:
        cols += [f"T_{name} [N m]" for name in SERVO_NAMES]
    widths = [max(len(c), 9) for c in cols]
    lines = [
        f"packaging move (docs/conventions.md section 4): model {model}, route {route}, "
        f"tau = {params.tau:g} s, {n} samples",
        f"M from ({params.x0 * 1e3:g}, {params.y0 * 1e3:g}, {params.z0 * 1e3:g}) mm "
        f"to ({params.xk * 1e3:g}, {params.y0 * 1e3:g}, {params.zk * 1e3:g}) mm, z down",
        "  ".join(c.rjust(w) for c, w in zip(cols, widths, strict=True)),
    ]
    for k in range(n):
        row = [f"{result['t'][k]:.4f}"]
        row += [f"{x * 1e3:.2f}" for x in result["l"][k]]
        row += [f"{x * 1e3:.2f}" for x in result["ldot"][k]]
        row += [f"{x:.2f}" for x in result["F"][k]]
        if torques is not None:
            row += [f"{x:.4f}" for x in torques[k]]
        lines.append("  ".join(c.rjust(w) for c, w in zip(row, widths, strict=True)))
    peak_v = float(np.max(np.abs(result["ldot"])))
    peak_f = float(np.max(np.abs(result["F"])))
    lines.append(
        f"peak |dl/dt| = {peak_v * 1e3:.1f} mm/s (LA36: {params.v_max * 1e3:g}), "
        f"peak |F| = {peak_f:.1f} N (LA36: {params.F_max:g})"
    )
    return "\n".join(lines)


def _forces_json(result: dict[str, Any], model: str, route: str, messages: list[str]) -> str:
    params: Parameters = result["params"]
    obj: dict[str, Any] = {
        "model": model,
        "route": route,
        "tau": params.tau,
        "units": {"t": "s", "l": "m", "ldot": "m/s", "F": "N", "servo_torques": "N m"},
        "t": result["t"].tolist(),
        "l": result["l"].tolist(),
        "ldot": result["ldot"].tolist(),
        "F": result["F"].tolist(),
    }
    if result["servo_torques"] is not None:
        obj["servo_torques"] = result["servo_torques"].tolist()
        obj["servo_names"] = list(SERVO_NAMES)
    obj["limits"] = {"v_max": params.v_max, "F_max": params.F_max}
    obj["warnings"] = messages
    return json.dumps(obj, allow_nan=False)


@contextlib.contextmanager
def _cli_warning_format() -> Iterator[None]:
    """Print every ActuatorLimitWarning, as ``tripod: ActuatorLimitWarning: message``."""
    original = warnings.formatwarning

    def fmt(message, category, filename, lineno, line=None):
        return f"tripod: {category.__name__}: {message}\n"

    warnings.formatwarning = fmt
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("always", ActuatorLimitWarning)
            yield
    finally:
        warnings.formatwarning = original


def _cmd_forces(args: argparse.Namespace) -> int:
    with _cli_warning_format():
        result = compute_forces(args.model, args.tau, args.samples, args.route)
        messages = limit_violations(result, result["params"])
        for message in messages:
            warnings.warn(message, ActuatorLimitWarning, stacklevel=2)
    if args.json:
        text = _forces_json(result, args.model, args.route, messages)
    else:
        text = _forces_table(result, args.model, args.route)
    print(text)
    return 0


# --------------------------------------------------------------------------------------------
# figures
# --------------------------------------------------------------------------------------------
def _cmd_figures(args: argparse.Namespace) -> int:
    out_dir = Path(args.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = make_figures(out_dir)
    paths += make_time_optimal_figures(out_dir)
    for path in paths:
        print(path)
    print(f"{len(paths)} figure(s) written to {out_dir}", file=sys.stderr)
    return 0


# --------------------------------------------------------------------------------------------
# time-optimal move
# --------------------------------------------------------------------------------------------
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


def _real_arg(text: str) -> float:
    """argparse type of the real options of ``optimize-time``: any float, NaN included, so that
    the library's validation names the parameter and its range."""
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None


def _motion(name: str, params: Parameters, lift: float | None) -> Trajectory:
    """The motion ``name`` of :func:`tripod.benchmarking.motions` (the packaging move with
    ``lift`` when given)."""
    if name == "packaging":
        return PackagingParabola.from_params(params, lift=lift)
    if lift is not None:
        raise ParameterError(f"parameter 'lift' applies to the packaging move only, not to {name!r}")
    return motions(params)[name]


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
            rows[m] = _closed_loop(robot, path, m, controller, window, grid)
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
    return [_closed_loop(robot, path, m, c, window, grid) for m in margins for c in controllers]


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


def _finite_or_none(obj: Any) -> Any:
    """``obj`` with every NaN or infinite float (the scores of a failed episode) as ``None``, for
    strict JSON."""
    if isinstance(obj, dict):
        return {k: _finite_or_none(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite_or_none(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def _cmd_optimize_time(args: argparse.Namespace) -> int:
    try:
        if args.report is None:
            obj = compute_time_optimal(args.model, args.margin, args.samples, args.motion, args.route,
                                args.grid, args.window, args.lift)
            text = json.dumps(obj, allow_nan=False) if args.json else _optimize_time_table(obj)
        else:
            rows, table = _report(args)
            text = json.dumps(_finite_or_none(rows), allow_nan=False) if args.json else table
    except (ParameterError, NonFiniteInputError) as exc:  # bad arguments: exit 2
        print(f"tripod optimize-time: error: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 2
    print(text)
    return 0


# --------------------------------------------------------------------------------------------
# parameters
# --------------------------------------------------------------------------------------------
def parameter_table(markdown: bool = False, params: Parameters | None = None) -> str:
    """The parameter table: name, value, unit, source (paper/assumption), description.

    With ``markdown=True`` it is a GitHub-flavoured Markdown table, as pasted in the README.
    """
    params = params if params is not None else Parameters()
    values = params.as_dict()
    header = ("name", "value", "unit", "source", "description")
    rows = [
        (name, f"{values[name]:.6g}", info.unit, info.source, info.description)
        for name, info in PARAMETER_INFO.items()
    ]
    if markdown:
        lines = ["| " + " | ".join(header) + " |", "|---|---:|---|---|---|"]
        for name, value, unit, source, desc in rows:
            cells = (f"`{name}`", value, unit, source, desc.replace("|", "\\|"))
            lines.append("| " + " | ".join(cells) + " |")
        return "\n".join(lines)
    widths = [max(len(r[j]) for r in (header, *rows)) for j in range(4)]
    lines = []
    for row in (header, *rows):
        cells = [row[0].ljust(widths[0]), row[1].rjust(widths[1]), row[2].ljust(widths[2]),
                 row[3].ljust(widths[3]), row[4]]
        lines.append("  ".join(cells).rstrip())
    n_paper = sum(1 for r in rows if r[3] == "paper")
    lines.append(f"{n_paper} from the paper, {len(rows) - n_paper} project assumptions "
                 "(docs/conventions.md section 2)")
    return "\n".join(lines)


def _cmd_params(args: argparse.Namespace) -> int:
    print(parameter_table(markdown=args.markdown))
    return 0


# --------------------------------------------------------------------------------------------
# closed-loop control demo
# --------------------------------------------------------------------------------------------
def _cmd_control(args: argparse.Namespace) -> int:
    # lazy: pyplot costs 0.3 s of start-up that the other subcommands do not need
    from tripod.viz.control_plots import control_demo  # noqa: PLC0415

    paths, rows = control_demo(Path(args.out), args.controllers)
    print(markdown_table(rows))
    for path in paths:
        print(path)
    print(f"{len(paths)} figure(s) written to {args.out}", file=sys.stderr)
    return 0


# --------------------------------------------------------------------------------------------
# MJCF export
# --------------------------------------------------------------------------------------------
def export_mjcf_text(payload_mass: float | None = None, friction_scale: float = 1.0, *,
                     solref=None, solimp=None, timestep: float = 1e-3,
                     integrator: str = "RK4", servos: str = "position") -> str:
    """The MJCF written by ``tripod export-mjcf``: the nominal full tripod with the plant's true
    payload and rod friction (:func:`tripod.sim.plant_parameters`), the servos tuned to the
    nominal robot (as :class:`tripod.sim.Plant` does).

    Raises:
        ParameterError: a payload, friction scale, solref, solimp, timestep, integrator or
            servo mode outside its range (named).
    """
    nominal = Tripod("full")
    params = plant_parameters(nominal.params, payload_mass=payload_mass,
                              friction_scale=friction_scale)
    return mjcf_text(params, timestep=timestep, integrator=integrator, solref=solref,
                     solimp=solimp, servos=servos, servo=ServoModel.for_robot(nominal))


def _cmd_export_mjcf(args: argparse.Namespace) -> int:
    try:
        text = export_mjcf_text(args.payload_mass, args.friction_scale, solref=args.solref,
                                solimp=args.solimp, timestep=args.timestep,
                                integrator=args.integrator, servos=args.servos)
    except (ParameterError, NonFiniteInputError) as exc:  # bad arguments: exit 2
        print(f"tripod export-mjcf: error: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 2
    out = Path(args.out)
    if out.is_dir():
        print(f"tripod export-mjcf: error: --out {str(out)!r} is a directory, expected a file "
              "path such as tripod.xml", file=sys.stderr)
        return 2
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    print(out)
    return 0


# --------------------------------------------------------------------------------------------
# parser and entry point
# --------------------------------------------------------------------------------------------
def _version() -> str:
    try:
        return version("tripod")
    except Exception:  # not installed (run from a checkout)
        return "unknown"


def build_parser() -> argparse.ArgumentParser:
    """The argparse parser of the ``tripod`` command."""
    parser = argparse.ArgumentParser(
        prog="tripod",
        description="Dynamics and control of the tripod parallel-serial manipulator.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    default_tau = Parameters().tau
    p = sub.add_parser(
        "forces",
        help="actuator forces along the packaging move",
        description="Lengths, rod speeds, actuator forces (and, for the full model, servo "
        "torques) along the packaging move of docs/conventions.md section 4, at N equally spaced "
        "times from 0 to tau inclusive. Warns on stderr when a rod speed or force exceeds the LA36 ratings.",
    )
    p.add_argument("--model", choices=MODELS, default="full",
                   help="model variant of docs/conventions.md section 3 (default: %(default)s)")
    p.add_argument("--tau", type=_tau_arg, default=default_tau, metavar="SECONDS",
                   help="duration of the move, s (default: %(default)s)")
    p.add_argument("--samples", type=_samples_arg, default=33, metavar="N",
                   help="number of sample times, >= 2 (default: %(default)s)")
    p.add_argument("--route", choices=ROUTES, default="pinocchio",
                   help="pinocchio: the Pinocchio model; paper / paper-printed: the paper's "
                   "formulas, corrected / as printed (default: %(default)s)")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object in SI units instead of the table")
    p.set_defaults(func=_cmd_forces)

    p = sub.add_parser("figures", help="write the project's figures",
                       description="Write the project's figures (tripod.viz.figures.make_figures).")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory")
    p.set_defaults(func=_cmd_figures)

    p = sub.add_parser("params", help="the default parameter set v1",
                       description="The default parameters (docs/conventions.md section 2) with units "
                       "and "
                       "source: 'paper' or 'assumption' (not given by the paper).")
    p.add_argument("--markdown", action="store_true", help="a Markdown table (for the README)")
    p.set_defaults(func=_cmd_params)

    p = sub.add_parser("control", help="closed-loop runs of the controllers, with figures",
                       description="Run the controllers on the packaging move (nominal full "
                       "plant, 1 kHz) and write tracking error / force / voltage figures.")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory")
    p.add_argument("--controllers", nargs="+", choices=CONTROLLERS, default=None,
                   metavar="NAME", help=f"subset of {', '.join(CONTROLLERS)} (default: all)")
    p.set_defaults(func=_cmd_control)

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
    p.set_defaults(func=_cmd_optimize_time)

    p = sub.add_parser(
        "export-mjcf", help="the mechanism as MuJoCo's MJCF",
        description="Write the full tripod as MJCF (docs/mujoco.md): the polar node tree with the "
        "model's inertias and joint ranges, the leg-to-node closures as connect equalities, the "
        "LA36 rods as general actuators F = r u - s dl/dt with ctrlrange +-u_max, the rod "
        "friction as joint damping, the servos as position actuators or motors.")
    p.add_argument("--out", required=True, metavar="FILE", help="the MJCF file to write")
    p.add_argument("--payload-mass", type=_real_arg, default=None, metavar="KG",
                   help="true payload m_w, kg, >= 0 (its inertia scales with it; default: the "
                   "nominal 2 kg)")
    p.add_argument("--friction-scale", type=_real_arg, default=1.0, metavar="X",
                   help="factor on the rods' viscous friction xi, >= 0 (default: %(default)s)")
    p.add_argument("--solref", type=_real_arg, nargs=2, default=None,
                   metavar=("TIMECONST", "DAMPRATIO"),
                   help="the closures' softness: time constant (s, >= 2 timesteps) and damping "
                   "ratio, e.g. 0.002 1 (default: MuJoCo's 0.02 1)")
    p.add_argument("--solimp", type=_real_arg, nargs=3, default=None,
                   metavar=("DMIN", "DMAX", "WIDTH"),
                   help="the closures' impedance (default: MuJoCo's)")
    p.add_argument("--timestep", type=_real_arg, default=1e-3, metavar="SECONDS",
                   help="MuJoCo's step, s, in (0, 0.1] (default: %(default)s)")
    p.add_argument("--integrator", choices=MJCF_INTEGRATORS, default="RK4",
                   help="MuJoCo's integrator (default: %(default)s, as the plant)")
    p.add_argument("--servos", choices=SERVO_MODES, default="position",
                   help="position: the servo loop's linear range as a position actuator, the "
                   "control the target angle; motor: torque = control (default: %(default)s)")
    p.set_defaults(func=_cmd_export_mjcf)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``tripod`` with ``argv`` (default: ``sys.argv[1:]``) and return the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (TripodError, ImportError) as exc:
        print(f"tripod {args.command}: error: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1
    except BrokenPipeError:  # e.g. `tripod forces | head`
        sys.stderr.close()
        return 0


if __name__ == "__main__":
    sys.exit(main())
