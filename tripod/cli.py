"""The ``tripod`` command line.

Subcommands::

    tripod forces  --model {full,reduced} --tau SECONDS --samples N [--json]
                   [--route {pinocchio,paper,paper-printed}]
    tripod figures --out DIR
    tripod params  [--markdown]
    tripod control --out DIR [--controllers NAME ...]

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

Exit codes: 0 success (warnings included), 1 a model error (for example a point outside the
workspace, or a missing optional module), 2 bad arguments.

Also runnable as ``python -m tripod`` or ``python -m tripod.cli``.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import sys
import warnings
from collections.abc import Iterator, Sequence
from importlib.metadata import version
from pathlib import Path
from typing import Any

import numpy as np

from tripod.benchmarking import CONTROLLERS, markdown_table
from tripod.exceptions import ActuatorLimitWarning, TripodError
from tripod.paper.routes import ROUTES, forces_along_move
from tripod.parameters import PARAMETER_INFO, Parameters
from tripod.viz.figures import make_figures

__all__ = ["main", "build_parser", "compute_forces", "limit_violations", "parameter_table"]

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
    for path in paths:
        print(path)
    print(f"{len(paths)} figure(s) written to {out_dir}", file=sys.stderr)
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
