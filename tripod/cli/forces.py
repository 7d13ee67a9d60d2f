"""``tripod forces``: lengths, rod speeds, actuator forces and servo torques along the packaging
move (:mod:`tripod.cli`)."""

from __future__ import annotations

import argparse
import contextlib
import json
import warnings
from collections.abc import Iterator
from typing import Any

import numpy as np

import tripod.cli as _cli  # the package: forces_along_move is looked up there (a test seam)
from tripod.cli._args import MODELS, _samples_arg, _tau_arg
from tripod.exceptions import ActuatorLimitWarning, TripodError
from tripod.paper.routes import ROUTES
from tripod.parameters import Parameters

SERVO_NAMES = ("psi", "alpha", "beta")


def _forces(params: Parameters, variant: str, t: np.ndarray, route: str) -> dict[str, Any]:
    """Lengths, rates, forces and servo torques along the move by ``route``
    (:func:`tripod.paper.routes.forces_along_move`: the Pinocchio model or the paper's formulas)."""

    out = _cli.forces_along_move(params, t, route=route, variant=variant)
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


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``forces`` subcommand to ``sub`` (the subparsers of :func:`tripod.cli.build_parser`)."""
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
