"""Tracking benchmark: every controller under every condition of docs/conventions.md section 6.

    python benchmarks/tracking.py [--quick] [--json PATH] [--guard] [--jobs N] [--episodes N]
                                  [--seed S] [--control-dt T ...] [--extras-json PATH]

The packaging move (docs/conventions.md section 4) on the full plant (:class:`tripod.sim.Plant`:
RK4, 1 ms, Baumgarte), for each controller of :data:`tripod.benchmarking.CONTROLLERS` on the
same **test** episodes (:func:`tripod.benchmarking.episodes`, ``split="test"``), at each control
period of ``--control-dt`` (default 1 ms; the full run adds 10 ms, the env's period). Prints a
Markdown table per period (RMS error of E: mean, IQM with its 95 % bootstrap interval, worst
episode; max error in mm, peak |F|, peak |u|, limit violations, failures; the nominal condition
as its one episode); ``--json`` writes the rows (a list of dicts with at least the keys of
:data:`tripod.benchmarking.ROW_KEYS`).

* ``--quick`` (CI): 1 nominal episode (the nominal condition is deterministic) and 2 of each
  other condition, the condition table only; about 40 episodes, well under 2 minutes on 2
  cores.
* the full run (default): 1 nominal and ``--episodes`` (20) of each other condition, then the
  ten motion types with every controller (nominal), the integrator / stabilisation study and
  the design-choice ablations; ``--extras-json`` writes those three tables.
  ``docs/tracking.md`` holds its output.
* ``--guard``: exit with status 1 when the compensating controller (full model) has a nominal
  RMS error above :data:`tripod.benchmarking.GUARD_NOMINAL_RMS_MM` or any failure, or when
  the plant's loop-constraint drift exceeds :data:`tripod.benchmarking.DRIFT_BOUND_M` in any
  row.

Exit codes: 0 success, 1 guard failed, 2 bad arguments.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout

from tripod import benchmarking as bm  # noqa: E402
from tripod.control import CompensatingController  # noqa: E402
from tripod.sim.analysis import drift_study  # noqa: E402
from tripod.trajectories import PackagingParabola  # noqa: E402

QUICK_EPISODES = 2
FULL_EPISODES = 20
GUARD_CONTROLLER = "compensating-full"

_controllers: dict[str, Any] = {}  # per worker process: tables are tabulated once per controller
                                  # and period


def _run_cell(controller: str, condition: str, specs: list[bm.EpisodeSpec], motion: str | None,
              plant: str = "compiled", control_dt: float = 1e-3, log_dir: str | None = None
              ) -> tuple[str, str, list[dict[str, Any]], float, str | None, float]:
    """Run the episodes of one table cell on the ``plant`` backend (saving each log under
    ``log_dir`` when given); returns its scores and the CPU time, s."""
    cpu0 = time.process_time()
    traj = bm.motions()[motion] if motion else PackagingParabola.from_params()
    ctrl = _controller_at(controller, control_dt)
    scores = []
    for k, spec in enumerate(specs):
        log, s = bm.run_spec(spec, ctrl, traj, backend=plant, control_dt=control_dt)
        if log_dir is not None:
            label = condition if motion is None else f"{condition}-{motion}"
            bm.save_episode_log(log, log_dir, controller, label, k, spec, control_dt)
        scores.append(s)
    return controller, condition, scores, time.process_time() - cpu0, motion, control_dt


def _cells(quick: bool, n: int, seed: int) -> list[tuple[str, str, list, None]]:
    cells = []
    for condition in bm.ALL_CONDITIONS:
        k = 1 if condition == "nominal" else n
        specs = bm.episodes(condition, k, seed)
        for controller in bm.CONTROLLERS:
            cells.append((controller, condition, specs, None))
    return cells


def _controller_at(name: str, control_dt: float):
    key = f"{name}@{control_dt}"
    if key not in _controllers:
        _controllers[key] = bm.make_controller(name, control_dt=control_dt)
    return _controllers[key]


def _run(cells, jobs: int, plant: str = "compiled", log_dir: str | None = None):
    """Run cells ``(controller, condition, specs, motion[, control_dt])``."""
    if jobs <= 1:
        return [_run_cell(*c[:4], plant, *c[4:], log_dir=log_dir) for c in cells]
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        futures = [pool.submit(_run_cell, *c[:4], plant, *c[4:], log_dir=log_dir) for c in cells]
        return [f.result() for f in futures]


def ablations(seed: int | None = None, n_noise: int = 4, n_payload: int = 8
              ) -> list[dict[str, Any]]:
    """The design choices of docs/tracking.md, one at a time, for the compensating controller
    (full model) on the packaging move: hold compensation, control period, servo feed-forward,
    the rate-sensor noise behind the ``noise`` condition, and the hold prediction's
    discretisation at 1, 5 and 10 ms on the payload condition (tripod 0.1's "commanded" against
    the "programmed" one)."""
    move = PackagingParabola.from_params()
    nominal = bm.episodes("nominal", 1, seed)
    noise = bm.episodes("noise", n_noise, seed)
    rows = []

    def add(label, ctrl, specs, control_dt=1e-3, **plant_kwargs):
        scores = [bm.run_spec(s, ctrl, move, control_dt=control_dt, **plant_kwargs)[1]
                  for s in specs]
        cond = "noise" if specs is noise else "nominal"
        rows.append({"variant": label, **bm.aggregate("compensating-full", cond, scores,
                                                        control_dt=control_dt)})

    add("as benchmarked (hold compensation, 1 ms)", CompensatingController("full"), nominal)
    add("no hold compensation", CompensatingController("full", hold_compensation=False), nominal)
    for T in (2e-3, 5e-4):
        add(f"control period {T * 1e3:g} ms", CompensatingController("full", control_dt=T), nominal,
            control_dt=T, dt=min(T, 1e-3))
    add("servo feed-forward 'model'", CompensatingController("full", servo_feedforward="model"), nominal)
    add("servo feed-forward 'none'", CompensatingController("full", servo_feedforward="none"), nominal)
    for rate, label in ((0.0, "0"), (1.4e-3, "1.4 mm/s"), (None, "14 mm/s (benchmark)")):
        add(f"noise 0.1 mm, rate noise {label}", CompensatingController("full"), noise, rate_noise_std=rate)
    payload = bm.episodes("payload", n_payload, seed)
    for hold in ("commanded", "programmed"):
        for T in (1e-3, 5e-3, 1e-2):
            scores = [bm.run_spec(s, CompensatingController("full", control_dt=T,
                                                            hold_compensation=hold),
                                  move, control_dt=T)[1] for s in payload]
            rows.append({"variant": f"hold prediction '{hold}', control period {T * 1e3:g} ms",
                         **bm.aggregate("compensating-full", "payload", scores, control_dt=T)})
    return rows


def guard(rows: list[dict[str, Any]]) -> list[str]:
    """The guard's complaints (empty: pass)."""
    problems = []
    nominal = [r for r in rows if r["controller"] == GUARD_CONTROLLER and r["condition"] == "nominal"
               and r.get("control_dt", 1e-3) == 1e-3]
    if not nominal:
        return [f"no {GUARD_CONTROLLER} nominal row"]
    rms = nominal[0]["rms_mm"]
    if not (isinstance(rms, float) and rms <= bm.GUARD_NOMINAL_RMS_MM):
        problems.append(f"{GUARD_CONTROLLER} nominal RMS error {rms} mm exceeds the bound "
                        f"{bm.GUARD_NOMINAL_RMS_MM} mm")
    for r in rows:
        if r["controller"] == GUARD_CONTROLLER and r["failures"]:
            problems.append(f"{GUARD_CONTROLLER} failed {r['failures']} episode(s) under "
                            f"{r['condition']}: {r['events'][:1]}")
        drift = r.get("max_constraint_violation_m", 0.0)
        if not drift <= bm.DRIFT_BOUND_M:
            problems.append(f"{r['controller']} under {r['condition']}: loop-constraint drift "
                            f"{drift} m exceeds the bound {bm.DRIFT_BOUND_M} m")
    return problems


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="the CI subset (< 2 min on 2 cores)")
    parser.add_argument("--json", metavar="PATH", help="write the rows as JSON")
    parser.add_argument("--extras-json", metavar="PATH",
                        help="full run: write the motion and integrator tables as JSON")
    parser.add_argument("--guard", action="store_true",
                        help="exit 1 if the compensating controller regressed")
    parser.add_argument("--episodes", type=int, default=None, metavar="N",
                        help=f"episodes per random condition (default {QUICK_EPISODES} quick, "
                        f"{FULL_EPISODES} full)")
    parser.add_argument("--seed", type=int, default=None,
                        help=f"benchmark seed (default: the test set's, {bm.SEEDS['test']})")
    parser.add_argument("--control-dt", type=float, nargs="+", default=None, metavar="T",
                        help="control periods, s (default 0.001; the full run 0.001 0.01)")
    parser.add_argument("--plant", choices=("compiled", "python"), default="compiled",
                        help="plant backend: the compiled one (default) or the Python reference")
    parser.add_argument("--save-logs", metavar="DIR", default=None,
                        help="write every episode's simulation log to DIR "
                        "(<controller>_<condition>_<T>ms_ep<k>.npz; replay: tripod view --log)")
    parser.add_argument("--jobs", type=int, default=min(os.cpu_count() or 1, 8), metavar="N",
                        help="worker processes (default: the CPU count, at most 8)")
    return parser


def _collect(results) -> tuple[list[dict], list[dict], float, int]:
    """(condition rows, motion rows, CPU seconds, episodes) of the run cells."""
    rows, motion_rows, cpu, n_episodes = [], [], 0.0, 0
    for controller, condition, scores, cpu_s, motion, control_dt in results:
        cpu += cpu_s
        n_episodes += len(scores)
        row = bm.aggregate(controller, condition, scores, control_dt=control_dt)
        row["cpu_s_per_episode"] = cpu_s / max(len(scores), 1)
        if motion:
            row["motion"] = motion
            motion_rows.append(row)
        else:
            rows.append(row)
    order = {c: k for k, c in enumerate(bm.ALL_CONDITIONS)}
    rows.sort(key=lambda r: (r["control_dt"], order[r["condition"]],
                             bm.CONTROLLERS.index(r["controller"])))
    return rows, motion_rows, cpu, n_episodes


def _print_motions(motion_rows: list[dict]) -> None:
    print("\n## The ten motion types (nominal)\n")
    print("| motion | controller | RMS E [mm] | max E [mm] | peak abs(F) [N] | "
          "peak abs(u) [V] | violations | failures | max drift [m] |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|")
    for r in motion_rows:
        print(f"| {r['motion']} | {r['controller']} | {bm._fmt(r['rms_mm'])} | "
              f"{bm._fmt(r['max_mm'])} | {bm._fmt(r['peak_force_N'])} | "
              f"{bm._fmt(r['peak_voltage_V'])} | {r['violations']} | {r['failures']} | "
              f"{r['max_constraint_violation_m']:.1e} |")


def _print_drift_study() -> list[dict]:
    print("\n## Integrator and constraint stabilisation (compensating-full, packaging, "
          "1 ms)\n")
    drift_rows = drift_study()
    print("| integrator | stabilisation | dt [ms] | max constraint violation [m] | "
          "final abs(J v) [m/s] | RMS E [mm] | max E [mm] | ms per step |")
    print("|---|---|---:|---:|---:|---:|---:|---:|")
    for r in drift_rows:
        print(f"| {r['integrator']} | {r['stabilisation']} | {1e3 * r.get('dt', 1e-3):g} | "
              f"{r['max_violation_m']:.2e} | {r['final_velocity_violation']:.2e} | "
              f"{r['rms_mm']:.5f} | {r['max_mm']:.5f} | {r['ms_per_step']:.3f} |")
    return drift_rows


def _print_ablations(seed: int) -> list[dict]:
    print("\n## Design choices, one at a time (compensating-full, packaging)\n")
    ablation_rows = ablations(seed)
    print("| variant | condition | episodes | RMS E [mm] | max E [mm] | peak abs(u) [V] | "
          "violations |")
    print("|---|---|---:|---:|---:|---:|---:|")
    for r in ablation_rows:
        print(f"| {r['variant']} | {r['condition']} | {r['episodes']} | "
              f"{bm._fmt(r['rms_mm'])} | {bm._fmt(r['max_mm'])} | "
              f"{bm._fmt(r['peak_voltage_V'])} | {r['violations']} |")
    return ablation_rows


def _write_json(path_text: str, obj: Any) -> None:
    path = Path(path_text)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(bm.json_safe(obj), indent=1) + "\n")


def _check_guard(rows: list[dict]) -> int:
    problems = guard(rows)
    for p in problems:
        print(f"GUARD FAILED: {p}", file=sys.stderr)
    if problems:
        return 1
    print(f"guard passed: {GUARD_CONTROLLER} nominal RMS "
          f"{[r for r in rows if r['controller'] == GUARD_CONTROLLER][0]['rms_mm']:.5f} mm "
          f"<= {bm.GUARD_NOMINAL_RMS_MM} mm, no failures, drift <= {bm.DRIFT_BOUND_M} m",
          file=sys.stderr)
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    n = args.episodes if args.episodes is not None else (QUICK_EPISODES if args.quick
                                                        else FULL_EPISODES)
    if n < 1 or args.jobs < 1:
        parser.error("--episodes and --jobs must be >= 1")

    dts = args.control_dt or ([1e-3] if args.quick else [1e-3, 1e-2])
    if any(not (dt > 0 and math.isfinite(dt)) for dt in dts):
        parser.error("--control-dt must be periods > 0 s")
    wall0 = time.perf_counter()
    cells = [(*c, dt) for dt in dts for c in _cells(args.quick, n, args.seed)]
    if not args.quick:
        cells += [(controller, "nominal", bm.episodes("nominal", 1, args.seed), motion)
                  for motion in bm.motions() for controller in bm.CONTROLLERS]
    rows, motion_rows, cpu, n_episodes = _collect(_run(cells, args.jobs, args.plant,
                                                       args.save_logs))
    mode = "quick" if args.quick else "full"
    seed = bm.SEEDS["test"] if args.seed is None else args.seed
    for dt in dts:
        print(f"## Tracking benchmark ({mode}: packaging move, control period "
              f"{dt * 1e3:g} ms, test episodes, seed {seed}, {args.plant} plant)\n")
        print(bm.markdown_table([r for r in rows if r["control_dt"] == dt]))
        print()
    drift_rows, ablation_rows = [], []
    if not args.quick:
        _print_motions(motion_rows)
        drift_rows = _print_drift_study()
        ablation_rows = _print_ablations(args.seed)
    wall = time.perf_counter() - wall0
    print(f"\n{n_episodes} episodes in {wall:.1f} s wall ({args.jobs} job(s)), "
          f"{cpu / max(n_episodes, 1):.2f} s CPU per episode", file=sys.stderr)
    if args.json:
        _write_json(args.json, rows)
    if args.extras_json and not args.quick:
        _write_json(args.extras_json, {"motions": motion_rows, "integrators": drift_rows,
                                       "ablations": ablation_rows})
    return _check_guard(rows) if args.guard else 0


if __name__ == "__main__":
    sys.exit(main())
