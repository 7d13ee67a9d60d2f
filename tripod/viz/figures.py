"""Recomputed analogues of the paper's figures (its images are not in its text): Fig. 4 (F_i),
Fig. 5 (T_psi), voltages and lengths.

Each figure draws, on the same axes, the paper's route with the formulas as printed, the same
route corrected (:mod:`tripod.paper`) and the Pinocchio model (:class:`tripod.Tripod`), along
the packaging move (7) of the parameter set, so that any disagreement is visible. Two more
figures show the programmed Cardan angles and the numerics of Cramer's rule (15).

Example:
    >>> from pathlib import Path
    >>> from tripod.viz.figures import make_figures
    >>> paths = make_figures(Path("docs/figures"))      # doctest: +SKIP
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from tripod.model.robot import Tripod
from tripod.paper.control import along_move, voltages
from tripod.paper.cramer import cramer_study
from tripod.paper.geometry import programmed_angles
from tripod.paper.routes import forces_along_move
from tripod.parameters import Parameters
from tripod.trajectories import PackagingParabola, inverse_dynamics_along, optimize_time
from tripod.trajectories.reachability import limit_curves
from tripod.trajectories.time_scaling import law_samples

__all__ = ["FIGURES", "make_figures", "TIME_OPTIMAL_FIGURES", "make_time_optimal_figures"]

#: File names written by :func:`make_figures`, in order.
FIGURES = ("fig4_forces.png", "fig5_T_psi.png", "voltages.png", "lengths.png",
           "programmed_angles.png", "cramer.png")

#: File names written by :func:`make_time_optimal_figures`, in order.
TIME_OPTIMAL_FIGURES = ("time_optimal_phase_plane.png", "time_optimal_forces.png")

_SAMPLES = 161
_STYLE = {
    "paper-printed": {"ls": "--", "lw": 1.4, "label": "paper, as printed"},
    "paper": {"ls": "-", "lw": 2.0, "label": "paper, corrected"},
    "pinocchio": {"ls": "none", "marker": "o", "ms": 4, "mfc": "none", "markevery": 8,
                  "label": "Pinocchio"},
}
_LEG_COLORS = ("C0", "C1", "C2")


def _plot_legs(ax, data: dict[str, dict[str, Any]], key: str, symbol: str) -> None:
    for route, d in data.items():
        style = dict(_STYLE[route])
        label = style.pop("label")
        for i in range(3):
            y = d[key][:, i]
            ax.plot(d["t"], y, color=_LEG_COLORS[i], label=f"{symbol}_{i + 1}, {label}", **style)
    ax.grid(True, alpha=0.3)
    ax.set_xlabel("t, s")
    ax.legend(fontsize=7, ncol=3)


def _pinocchio_angles(params: Parameters, t: np.ndarray) -> np.ndarray:
    """delta_1..3, phi_1..3 (N, 6), rad, of the Pinocchio model's inverse kinematics along the
    move (independent of the paper's programmed-angle formulas)."""
    robot = Tripod("reduced", params=params)
    P = PackagingParabola.from_params(params).sample_many(t)[0]
    return np.array([robot.to_paper(robot.inverse_kinematics(p))[0:6] for p in P])


def _route_data(params: Parameters, t: np.ndarray) -> tuple[dict[str, dict[str, Any]],
                                                            dict[str, dict[str, Any]]]:
    """The three routes along the move, reduced and full variants, voltages (21) added."""
    red = {"paper-printed": along_move(params, t, printed=True),
           "paper": along_move(params, t, printed=False),
           "pinocchio": forces_along_move(params, t, "pinocchio", "reduced")}
    full = {"paper-printed": along_move(params, t, printed=True, variant="full"),
            "paper": along_move(params, t, printed=False, variant="full"),
            "pinocchio": forces_along_move(params, t, "pinocchio", "full")}
    for d in list(red.values()) + list(full.values()):
        d["u"] = voltages(params, d["F"], d["ldot"])
    return red, full


def _save(plt: Any, fig: Any, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _forces_figure(plt: Any, t: np.ndarray, red: dict[str, dict[str, Any]],
                   full: dict[str, dict[str, Any]]) -> Any:
    """Fig. 4: the actuator forces, reduced model (three routes) and Pinocchio's full model."""
    fig, ax = plt.subplots(figsize=(8, 5))
    _plot_legs(ax, red, "F", "F")
    for i in range(3):
        ax.plot(t, full["pinocchio"]["F"][:, i], color=_LEG_COLORS[i], ls=":", lw=1.0,
                label=f"F_{i + 1}, Pinocchio full" if i == 0 else None)
    ax.set_ylabel("F_i, N (> 0 lengthens)")
    ax.set_title("Fig. 4: actuator forces along the packaging move (reduced model)")
    ax.legend(fontsize=7, ncol=3)
    return fig


def _servo_torque_figure(plt: Any, t: np.ndarray, full: dict[str, dict[str, Any]]) -> Any:
    """Fig. 5: the servo torque T_psi of the full model, three routes."""
    fig, ax = plt.subplots(figsize=(8, 4))
    for route, d in full.items():
        style = dict(_STYLE[route])
        label = style.pop("label")
        ax.plot(t, d["servo_torques"][:, 0], color="C3", label=f"T_psi, {label}", **style)
    ax.set_xlabel("t, s")
    ax.set_ylabel("T_psi, N m")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Fig. 5: servo torque T_psi (full model, gripper held)")
    return fig


def _voltages_figure(plt: Any, params: Parameters, red: dict[str, dict[str, Any]]) -> Any:
    """The voltages (21) of the reduced model, three routes, with the supply limits."""
    fig, ax = plt.subplots(figsize=(8, 5))
    _plot_legs(ax, red, "u", "u")
    ax.axhline(params.u_max, color="k", lw=0.8)
    ax.axhline(-params.u_max, color="k", lw=0.8)
    ax.set_ylabel("u_i, V")
    ax.set_title(f"Voltages (21), r = {params.r} N/V, s = {params.s} N s/m (limit +-"
                 f"{params.u_max:g} V)")
    return fig


def _lengths_figure(plt: Any, red: dict[str, dict[str, Any]]) -> Any:
    """The leg lengths (2) and Pinocchio's."""
    fig, ax = plt.subplots(figsize=(8, 5))
    _plot_legs(ax, red, "l", "l")
    ax.set_ylabel("l_i, m")
    ax.set_title("Leg lengths: (2) (printed = corrected) and Pinocchio")
    return fig


def _programmed_angles_figure(plt: Any, params: Parameters, t: np.ndarray,
                              red: dict[str, dict[str, Any]]) -> Any:
    """delta_i and phi_i: the printed and corrected programmed angles and Pinocchio's IK."""
    ang = {"paper-printed": np.array([programmed_angles(params, li, printed=True)
                                      for li in red["paper"]["l"]]),
           "paper": np.array([programmed_angles(params, li, printed=False)
                              for li in red["paper"]["l"]]),
           "pinocchio": _pinocchio_angles(params, t)}
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    for j, (ax, name) in enumerate(zip(axes, ("delta", "phi"), strict=True)):
        for route, a in ang.items():
            style = dict(_STYLE[route])
            label = style.pop("label")
            for i in range(3):
                ax.plot(t, np.degrees(a[:, 3 * j + i]), color=_LEG_COLORS[i],
                        label=f"{name}_{i + 1}, {label}", **style)
        ax.set_xlabel("t, s")
        ax.set_ylabel(f"{name}_i, deg")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=6, ncol=3)
    axes[0].set_title("delta_i: the printed formulas have the opposite sign")
    axes[1].set_title("phi_i: the printed formulas are undefined (|arg| > 1)")
    return fig


def _cramer_figure(plt: Any, params: Parameters, t: np.ndarray,
                   red: dict[str, dict[str, Any]]) -> Any:
    """(15): cond(A) and D along the move; Cramer and LU errors towards a singularity."""
    study = cramer_study(params, heights=np.logspace(np.log10(0.9), -8, 25))
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    ax = axes[0]
    ax.plot(t, red["paper"]["cond"], color="C0", label="cond(A)")
    ax.set_xlabel("t, s")
    ax.set_ylabel("cond(A)")
    ax2 = ax.twinx()
    ax2.plot(t, red["paper"]["det"], color="C1", ls="--", label="D = det A")
    ax2.set_ylabel("D")
    ax.set_title("(15) along the move")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    ax2.legend(loc="upper right", fontsize=8)
    ax = axes[1]
    eps = np.finfo(float).eps
    ax.loglog(study["cond"], np.maximum(study["cramer"], eps / 10), "o-", label="Cramer (15)")
    ax.loglog(study["cond"], np.maximum(study["lu"], eps / 10), "s-", label="LU")
    ax.loglog(study["cond"], study["cond"] * eps, "k:", lw=1.0, label="cond(A) * eps")
    ax.set_xlabel("cond(A) (M towards the base plane, z_M from 0.9 m to 1e-8 m)")
    ax.set_ylabel("relative error vs exact")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Cramer's rule loses digits near a singularity")
    return fig


def _prepare(out_dir: Path | str, params: Parameters | None) -> tuple[Any, Parameters, Path]:
    """pyplot on the Agg backend, the parameter set (v1 when ``None``) and ``out_dir`` (created).

    matplotlib is imported here, not at the top: the file-writing Agg backend must be selected
    before pyplot is imported, and ``import tripod`` must not import matplotlib.
    """
    import matplotlib  # noqa: PLC0415 -- backend selection before pyplot (see above)

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415 -- after the backend selection

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    return plt, params if params is not None else Parameters(), out_dir


def make_figures(out_dir: Path | str, params: Parameters | None = None) -> list[Path]:
    """Write the figures as PNG into ``out_dir`` (created if missing).

    Files (:data:`FIGURES`): ``fig4_forces.png`` (F_1..3 against t, the reduced model as in the
    paper, plus Pinocchio's full model), ``fig5_T_psi.png`` (T_psi: (13) as printed, corrected,
    Pinocchio's full model), ``voltages.png`` (u_i of (21)), ``lengths.png`` (l_i of (2) and
    Pinocchio's), ``programmed_angles.png`` (delta_i, phi_i: printed, corrected, Pinocchio) and
    ``cramer.png`` (cond(A) and D along the move; Cramer vs LU errors towards a singularity).

    Args:
        out_dir: Output directory.
        params: Parameter set (v1 when ``None``).

    Returns:
        The written paths, in the order of :data:`FIGURES`.
    """
    plt, params, out_dir = _prepare(out_dir, params)
    t = np.linspace(0.0, params.tau, _SAMPLES)
    red, full = _route_data(params, t)
    figures = (
        lambda: _forces_figure(plt, t, red, full),
        lambda: _servo_torque_figure(plt, t, full),
        lambda: _voltages_figure(plt, params, red),
        lambda: _lengths_figure(plt, red),
        lambda: _programmed_angles_figure(plt, params, t, red),
        lambda: _cramer_figure(plt, params, t, red),
    )
    return [_save(plt, build(), out_dir / name)
            for name, build in zip(FIGURES, figures, strict=True)]


def _phase_plane_figure(plt: Any, res: Any, params: Parameters) -> Any:
    """The (s, s') plane (the limit curves, the controllable set, the optimal law, the smoothed
    move and the paper's law at its smallest duration and at tau), and s''(t) of the optimal law
    and of the smoothed move over the first and the last 60 ms."""
    dyn, lim = res.dynamics, res.limits
    curves = limit_curves(dyn, lim)
    fig = plt.figure(figsize=(10, 8))
    grid = fig.add_gridspec(2, 2, height_ratios=(2.2, 1.0))
    ax = fig.add_subplot(grid[0, :])
    finite = curves["all"][np.isfinite(curves["all"])]
    ymax = 1.3 * float(finite.max())
    top = np.array([K[-1][1] for K in res.reachability.controllable])
    ax.fill_between(dyn.s, 0.0, top, color="0.88", label="controllable set (route 1)")
    ax.plot(dyn.s, curves["all"], color="k", lw=3.0, alpha=0.35,
            label="every limit (maximum velocity curve)")
    for name, color in (("rod speed", "C0"), ("force", "C1"), ("voltage", "C2")):
        c = curves[name]
        shown = "" if np.any(c < ymax) else " (above the plot)"
        ax.plot(dyn.s, c, color=color, ls="--", lw=1.3,
                label=f"{name} limit alone (x {lim.margin:g}){shown}")
    ax.plot(res.profile.s, res.profile.sdot, color="C3", lw=1.6,
            label=f"time-optimal, {res.optimal_duration:.3f} s")
    t = res.trajectory.times(4001)
    sig, sd, sdd = res.trajectory.path_coordinate(t)
    ax.plot(sig, sd, color="C4", lw=1.2, ls=":",
            label=f"smoothed move, {res.duration:.3f} s ({1e3 * res.trajectory.law.window:g} ms "
            "window)")
    su, s1, _ = law_samples("cycloidal", 2001)
    for tau, ls in ((res.paper_law_min_tau, "-"), (params.tau, "-.")):
        ax.plot(su, s1 / tau, color="C5", ls=ls, lw=1.2, label=f"paper's law (7), tau = {tau:.3f} s")
    ax.set_ylim(0.0, ymax)
    ax.set_xlim(0.0, 1.0)
    ax.set_xlabel("path coordinate s")
    ax.set_ylabel("ds/dt, 1/s")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="upper right", ncol=2)
    ax.set_title(f"Packaging move in the phase plane ({res.variant} model, margin {lim.margin:g})")
    p = res.profile
    T = res.duration
    for j, (lo, hi) in enumerate(((0.0, 0.06), (T - 0.06, T))):
        ax = fig.add_subplot(grid[1, j])
        ax.stairs(p.sddot, p.times, color="C3", lw=1.2, label="time-optimal (grid)")
        ax.plot(t, sdd, color="C4", lw=1.2, label="smoothed move")
        ax.set_xlim(lo, hi)
        ax.set_xlabel("t, s")
        ax.set_ylabel("d2s/dt2, 1/s^2")
        ax.grid(True, alpha=0.3)
        ax.set_title("start" if j == 0 else "end", fontsize=9)
        ax.legend(fontsize=7)
    return fig


def _optimal_forces_figure(plt: Any, res: Any, robot: Tripod, params: Parameters) -> Any:
    """F_i and u_i against time for the smoothed time-optimal move and for the paper's law at its
    smallest duration, with the scaled limits."""
    lim = res.limits
    paper = PackagingParabola.from_params(params.replace(tau=res.paper_law_min_tau))
    fig, axes = plt.subplots(2, 2, figsize=(11, 6.5), sharey="row")
    for j, (move, title) in enumerate(
            ((res.trajectory, f"time-optimal, {res.duration:.3f} s"),
             (paper, f"paper's law (7), tau_min = {res.paper_law_min_tau:.3f} s"))):
        t = move.times(401)
        md = inverse_dynamics_along(robot, move, t)
        u = (md.F + params.s * md.ldot) / params.r
        for row, (y, limit, label) in enumerate(((md.F, lim.F_max, "F_i, N"),
                                                 (u, lim.u_max, "u_i, V"))):
            ax = axes[row, j]
            for i in range(3):
                ax.plot(t, y[:, i], color=_LEG_COLORS[i], label=f"leg {i + 1}")
            for sign in (1, -1):
                ax.axhline(sign * limit, color="k", lw=0.8)
            ax.set_ylabel(label)
            ax.grid(True, alpha=0.3)
            if row == 0:
                ax.set_title(title)
            else:
                ax.set_xlabel("t, s")
        axes[0, j].legend(fontsize=7)
    fig.suptitle(f"Forces and voltages (21), {res.variant} model, limits x {lim.margin:g}")
    return fig


def make_time_optimal_figures(out_dir: Path | str, params: Parameters | None = None, *,
                              model: str = "full", margin: float = 1.0) -> list[Path]:
    """Write the time-optimal figures as PNG into ``out_dir`` (created if missing).

    Files (:data:`TIME_OPTIMAL_FIGURES`): ``time_optimal_phase_plane.png`` (the (s, s') plane of
    the packaging move: the limit curves of the rod speed, the forces and the voltages, the
    controllable set, the optimal law, the smoothed move and the paper's law (7) at its smallest
    duration and at tau) and ``time_optimal_forces.png`` (F_i and u_i against time for the
    smoothed optimal move and for the paper's law at its smallest duration).

    Args:
        out_dir: Output directory.
        params: Parameter set (v1 when ``None``).
        model: ``"full"`` or ``"reduced"``.
        margin: Factor on the ratings, in (0, 1].

    Returns:
        The written paths, in the order of :data:`TIME_OPTIMAL_FIGURES`.
    """
    plt, params, out_dir = _prepare(out_dir, params)
    robot = Tripod(model, params=params)
    res = optimize_time(robot, PackagingParabola.from_params(params), margin)
    figures = (lambda: _phase_plane_figure(plt, res, params),
               lambda: _optimal_forces_figure(plt, res, robot, params))
    return [_save(plt, build(), out_dir / name)
            for name, build in zip(TIME_OPTIMAL_FIGURES, figures, strict=True)]
