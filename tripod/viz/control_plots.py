"""Figures of closed-loop runs: tracking error of E, rod forces and voltages against time (PNG).

:func:`control_demo` runs every controller of :data:`tripod.benchmarking.CONTROLLERS` on the
packaging move (nominal plant, 1 kHz) and writes one figure per controller plus a comparison of
the tracking errors; ``tripod control --out DIR`` and ``make demo`` call it. The figures are
drawn with matplotlib's object API on an Agg canvas (no global backend is touched).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from tripod import benchmarking as bm
from tripod.parameters import Parameters
from tripod.sim import SimulationLog
from tripod.trajectories import PackagingParabola

__all__ = ["plot_episode", "plot_comparison", "control_demo"]

#: Control period of the demo, s (the paper's 1 kHz; the titles say so).
_CONTROL_DT = 1e-3
_LEG_COLOURS = ("tab:blue", "tab:orange", "tab:green")


def _save(fig: Figure, path: Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    FigureCanvasAgg(fig)
    fig.savefig(path, dpi=110)
    return path


def plot_episode(log: SimulationLog, path, *, params: Parameters | None = None,
                 title: str | None = None) -> Path:
    """Three panels against time: |E - E_ref| (mm), rod forces F_i (N), voltages u_i (V).

    The force panel marks the LA36 rating +-F_max, the voltage panel the limit +-u_max (the
    commanded voltage is drawn; the drivers clip it there).

    Args:
        log: A :class:`~tripod.sim.SimulationLog`.
        path: Output PNG path (parents created).
        params: Ratings to draw (``Parameters()`` when ``None``).
        title: Figure title (default: the controller's repr).

    Returns:
        The path written.
    """
    p = params if params is not None else Parameters()
    fig = Figure(figsize=(8.0, 8.0), layout="constrained")
    ax1, ax2, ax3 = fig.subplots(3, 1, sharex=True)
    ax1.plot(log.t, 1e3 * log.error_E, color="k", lw=1.0)
    ax1.set_ylabel("|E - E_ref| [mm]")
    ax1.set_title(title or log.controller, fontsize=9)
    ax1.text(0.01, 0.95, f"RMS {log.rms_error_mm:.4g} mm, max {log.max_error_mm:.4g} mm",
             transform=ax1.transAxes, va="top", fontsize=8)
    for i in range(3):
        ax2.plot(log.t, log.F[:, i], color=_LEG_COLOURS[i], lw=1.0, label=f"F_{i + 1}")
        ax3.plot(log.t, log.u[:, i], color=_LEG_COLOURS[i], lw=1.0, label=f"u_{i + 1}")
    for ax, lim in ((ax2, p.F_max), (ax3, p.u_max)):
        top = max(float(np.nanmax(np.abs(ax.get_ylim()))), 0.0)
        if lim < 1.5 * top:
            for s in (-1, 1):
                ax.axhline(s * lim, color="tab:red", ls="--", lw=0.8)
        ax.legend(loc="upper right", fontsize=8, ncol=3)
        ax.grid(alpha=0.3)
    ax1.grid(alpha=0.3)
    ax2.set_ylabel("rod force F [N]")
    ax3.set_ylabel("voltage u [V]")
    ax3.set_xlabel("t [s]")
    if log.events:
        ax1.text(0.01, 0.80, f"stopped: {log.events[0].message}", transform=ax1.transAxes,
                 va="top", fontsize=7, color="tab:red")
    return _save(fig, path)


def plot_comparison(logs: Mapping[str, SimulationLog], path) -> Path:
    """|E - E_ref| (mm, log scale) of several runs against time, one line per name."""
    fig = Figure(figsize=(8.0, 4.0), layout="constrained")
    ax = fig.subplots()
    for name, log in logs.items():
        err = np.maximum(1e3 * log.error_E, 1e-9)
        ax.semilogy(log.t, err, lw=1.0, label=f"{name} (RMS {log.rms_error_mm:.3g} mm)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("|E - E_ref| [mm]")
    ax.set_title("Tracking error of E on the packaging move (nominal plant, 1 kHz)", fontsize=9)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    return _save(fig, path)


def control_demo(out_dir, controllers: Sequence[str] | None = None
                 ) -> tuple[list[Path], list[dict]]:
    """Run each controller on the nominal packaging move and write the figures.

    Writes ``control_<controller>.png`` for each and ``control_comparison.png``.

    Args:
        out_dir: Output directory (created).
        controllers: Names of :data:`tripod.benchmarking.CONTROLLERS` (all when ``None``).

    Returns:
        ``(paths, rows)``: the PNGs written and one benchmark row per controller.
    """
    out = Path(out_dir)
    names = list(controllers) if controllers is not None else list(bm.CONTROLLERS)
    spec = bm.episodes("nominal", 1)[0]
    move = PackagingParabola.from_params()
    logs: dict[str, SimulationLog] = {}
    rows, paths = [], []
    for name in names:
        log, sc = bm.run_spec(spec, bm.make_controller(name, control_dt=_CONTROL_DT), move,
                              control_dt=_CONTROL_DT)
        if log is None:
            raise RuntimeError(f"{name}: the episode could not run: {sc['event']}")
        logs[name] = log
        rows.append(bm.aggregate(name, "nominal", [sc], control_dt=_CONTROL_DT))
        paths.append(plot_episode(log, out / f"control_{name}.png",
                                  title=f"{name} on the packaging move (nominal plant, 1 kHz)"))
    paths.append(plot_comparison(logs, out / "control_comparison.png"))
    return paths, rows
