"""The studies behind ``docs/time_optimal.md`` that ``tripod optimize-time --report`` does not print.

Three Markdown tables on the time-optimal packaging move (full model unless stated):

* ``terms``: what the terms linear in s' are worth -- the optimal duration of route 1 with the
  problem as posed, without the back-EMF s_emf l' s' in the voltage limit, without the rod
  friction xi l' s' (c = 0 in the forces and the voltages), and with the plain TOPP-RA forward
  pass (limits at the start of each interval only), with the largest utilisation of a limit at
  the nodes by the grid's law (> 1: a limit crossed between the nodes' checks);
* ``smoothing``: the box-filter window (10, 20, 40 ms): the delivered duration, the stretch, the
  time the smoothing costs, and the compensating controller (full model) on the nominal full
  plant at 1 ms: RMS / max error of E and peak commanded voltage;
* ``active``: on the grid's optimal law (full model, margin 1), the share of the time during
  which each kind of limit is within 1 % of its bound, and how far into the path the hard
  acceleration and braking (|s''| above a fifth of its peak) reach;
* ``resampling``: the peaks of rod speed, force and voltage of the smoothed move on a fine
  resampling (``check_feasibility``, the model's inverse dynamics) over the scaled limits, per
  model and margin, and the share of the move's 1 ms instants with a limit within 1 %.

Run::

    python benchmarks/time_optimal.py [--study {terms,smoothing,active,resampling,all}]

(about 70 CPU-seconds for ``all``).
"""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np

import tripod
from tripod.benchmarking import episodes, make_controller, run_spec
from tripod.trajectories import (
    PackagingParabola,
    PathLimits,
    check_feasibility,
    inverse_dynamics_along,
    optimize_time,
    path_dynamics,
    path_grid,
    reachability_profile,
)
from tripod.trajectories.time_optimal import DEFAULT_GRID


def terms() -> str:
    robot = tripod.Tripod("full")
    move = PackagingParabola.from_params(robot.params)
    dyn = path_dynamics(robot, move, path_grid(DEFAULT_GRID))
    lim = PathLimits.from_params(robot.params, 1.0)
    cases = (
        ("as posed (friction and back-EMF)", dyn, lim, True),
        ("without the back-EMF term", dyn, dataclasses.replace(lim, s_emf=0.0), True),
        ("without the rod friction (c = 0)", dataclasses.replace(dyn, c=np.zeros_like(dyn.c)), lim,
         True),
        ("plain TOPP-RA forward pass (no end limits)", dyn, lim, False),
    )
    base = None
    lines = ["| problem | optimal duration [s] | change | largest node utilisation (true problem) |",
             "|---|---:|---:|---:|"]
    for name, d, limit, end in cases:
        p = reachability_profile(d, limit, end_limits=end).profile
        base = p.duration if base is None else base
        # utilisation judged on the true problem (dyn, lim), at both ends of every interval
        use = max(dyn.at(p.s[:-1]).utilisation(lim, p.sdot[:-1], p.sddot).max(),
                  dyn.at(p.s[1:]).utilisation(lim, p.sdot[1:], p.sddot).max())
        lines.append(f"| {name} | {p.duration:.6f} | {100 * (p.duration / base - 1):+.3f} % | "
                     f"{use:.4f} |")
    return "\n".join(lines)


def smoothing() -> str:
    robot = tripod.Tripod("full")
    move = PackagingParabola.from_params(robot.params)
    spec = episodes("nominal", 1)[0]
    lines = ["| window [ms] | optimal [s] | smoothed move [s] | stretch | smoothing cost [s] | "
             "RMS E [mm] | max E [mm] | peak abs(u) [V] |", "|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for w in (0.01, 0.02, 0.04):
        res = optimize_time(robot, move, 1.0, window=w)
        _, sc = run_spec(spec, make_controller("compensating-full"), res.trajectory)
        lines.append(f"| {1e3 * w:g} | {res.optimal_duration:.4f} | {res.duration:.3f} | "
                     f"{res.trajectory.law.stretch:.5f} | {res.smoothing_cost:.4f} | "
                     f"{sc['rms_mm']:.4f} | {sc['max_mm']:.4f} | {sc['peak_voltage_V']:.2f} |")
    return "\n".join(lines)


def active() -> str:
    res = optimize_time(tripod.Tripod("full"), None, 1.0)
    p, d, lim = res.profile, res.dynamics, res.limits
    use = np.maximum(d.at(p.s[:-1]).utilisation(lim, p.sdot[:-1], p.sddot),
                     d.at(p.s[1:]).utilisation(lim, p.sdot[1:], p.sddot))
    on = use >= 0.99
    dt = np.diff(p.times)
    lines = ["| limit | share of the optimal law's time within 1 % of it |", "|---|---:|"]
    for j, name in enumerate(("rod speed", "force", "voltage")):
        lines.append(f"| {name} | {100 * dt[on[:, j]].sum() / p.duration:.1f} % |")
    lines.append(f"| none | {100 * dt[~on.any(axis=1)].sum() / p.duration:.2f} % "
                 f"({int((~on.any(axis=1)).sum())} of {dt.size} intervals) |")
    u, s0, t0 = p.sddot, p.s[:-1], p.times[:-1]
    hard = np.abs(u) > 0.2 * np.abs(u).max()
    acc, brake = hard & (u > 0), hard & (u < 0)
    lines += ["", f"hard acceleration up to s = {s0[acc].max():.4f} (t = {1e3 * t0[acc].max():.1f} "
              f"ms); hard braking from s = {s0[brake].min():.4f} (the last "
              f"{1e3 * (p.duration - t0[brake].min()):.1f} ms)"]
    return "\n".join(lines)


def resampling(samples: int = 40001) -> str:
    lines = ["| model | margin | duration [s] | peak rod speed / limit | peak force / limit | "
             "peak voltage / limit | instants with a limit within 1 % |",
             "|---|---:|---:|---:|---:|---:|---:|"]
    for variant, margin in (("full", 1.0), ("full", 0.95), ("full", 0.9), ("full", 0.8),
                            ("reduced", 1.0)):
        robot = tripod.Tripod(variant)
        res = optimize_time(robot, None, margin)
        traj, lim = res.trajectory, res.limits
        rep = check_feasibility(robot, traj, samples=samples)
        t = traj.times(round(traj.duration / 1e-3) + 1)
        md = inverse_dynamics_along(robot, traj, t)
        u = (md.F + robot.params.s * md.ldot) / robot.params.r
        worst = np.maximum.reduce([np.abs(md.ldot).max(1) / lim.v_max,
                                   np.abs(md.F).max(1) / lim.F_max, np.abs(u).max(1) / lim.u_max])
        lines.append(f"| {variant} | {margin:g} | {res.duration:.3f} | "
                     f"{rep.rod_speed.peak / lim.v_max:.5f} | {rep.force.peak / lim.F_max:.5f} | "
                     f"{rep.voltage.peak / lim.u_max:.5f} | {100 * np.mean(worst >= 0.99):.1f} % |")
    return "\n".join(lines) + f"\n\n(check_feasibility on {samples} equally spaced times)"


STUDIES = {"terms": terms, "smoothing": smoothing, "active": active, "resampling": resampling}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--study", choices=(*STUDIES, "all"), default="all")
    args = parser.parse_args()
    for name, study in STUDIES.items():
        if args.study in (name, "all"):
            print(f"## {name}\n\n{study()}\n")


if __name__ == "__main__":
    main()
