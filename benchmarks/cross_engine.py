"""Cross-engine check: the packaging move in MuJoCo (the exported MJCF) and in this project's plant.

    python benchmarks/cross_engine.py [--json PATH] [--repeats N] [--python-plant]

The same two runs in every engine, 1 ms steps, the command held over each step:

* ``feedforward``: the open-loop voltages of (21) from the full model's inverse dynamics along
  the programme (:func:`tripod.benchmarking.make_controller` ``("feedforward")``, the
  measurements ignored) and its servo targets;
* ``compensating-full``: the paper's compensating law on the full model, closed on the measured
  lengths and rod speeds of the engine it runs in, 1 ms control period.

Engines:

* ``tripod plant``: :class:`tripod.sim.Plant` (compiled, RK4 1 ms, Baumgarte, the closures held
  to round-off), run by :func:`tripod.sim.run_episode`; ``--python-plant`` adds the Python
  reference plant;
* ``MuJoCo``: ``mujoco.mj_step`` on the file ``tripod export-mjcf`` writes (the polar tree,
  ``connect`` closures, the LA36 rods as affine ``general`` actuators, the servos as position
  actuators), RK4 at 1 ms to match, MuJoCo's default solver; once with MuJoCo's default
  ``solref`` (0.02 s, 1) and once with a stiff one (0.002 s, 1: the smallest time constant
  MuJoCo accepts at a 1 ms step, 2 steps). The start state is the plant's (the programmed start
  at rest, mapped to the polar tree by :func:`tripod.model.mjcf.initial_state`).

Reported per run (``--json`` writes them with the set-up: commit, command, wall-clock, MuJoCo's
version and options): the deviation of M (the node's point) from the programme, RMS and max over
the control samples, mm; the same for E and for the rod lengths (|l - l_ref|, the
controller's measurement); the largest loop gap |p_rod_i - p_M| over the run and the gap at its end (the
move ends at rest: a gap that only grew, a drift, would be largest there; a soft constraint's
deflection under the load is not), m; for MuJoCo also the gap after the controller held
the programme's end for :data:`HOLD_S` more (``hold_loop_gap_m``);
physics steps per second (the stepping calls only, best of ``--repeats``; the controller's time
excluded, the same for every engine); and for MuJoCo the largest servo duty |d| (the servo
actuator is the servo loop's linear range: exact while |d| <= 1). The runs are deterministic;
the repeats only time them.

Exit codes: 0 success, 1 MuJoCo is not installed (the ``[mujoco]`` extra), 2 bad arguments.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import shlex
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # run as a script from anywhere

from tripod.benchmarking import make_controller  # noqa: E402
from tripod.cli import main as tripod_main  # noqa: E402
from tripod.model.mjcf import ROD_JOINTS, SERVO_JOINTS, initial_state  # noqa: E402
from tripod.model.robot import Tripod  # noqa: E402
from tripod.model.servo import ServoModel  # noqa: E402
from tripod.parameters import Parameters  # noqa: E402
from tripod.sim import Plant, run_episode  # noqa: E402
from tripod.trajectories import PackagingParabola  # noqa: E402
from tripod.trajectories.reference import reference_samples  # noqa: E402

try:  # optional: the [mujoco] extra
    import mujoco
except ImportError:
    mujoco = None

__all__ = ["CONTROLLERS", "SOLREFS", "plant_run", "mujoco_run", "main"]

#: The two runs: open loop and the compensating closed loop.
CONTROLLERS = ("feedforward", "compensating-full")
#: MuJoCo's closure softness: its default and a stiff one (time constant s, damping ratio).
SOLREFS = {"default solref (0.02 1)": None, "solref 0.002 1": (0.002, 1.0)}
CONTROL_DT = 1e-3
LOOPS = ("leg1_at_M", "leg2_at_M", "leg3_at_M")


def _git() -> dict[str, Any]:
    """The commit and whether the code that runs (tripod/, benchmarks/) differs from it."""
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True,
                              text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--",
                                "tripod", "benchmarks"], cwd=ROOT, capture_output=True,
                               text=True, check=True).stdout.split("\n")
    except (OSError, subprocess.CalledProcessError):
        return {"commit": None, "code_dirty": None}
    return {"commit": head, "code_dirty": [line[3:] for line in dirty if line.strip()]}


def _deviation(p: np.ndarray, p_ref: np.ndarray) -> tuple[float, float]:
    """(RMS, max) of |p - p_ref| over the samples, mm."""
    e = np.linalg.norm(p - p_ref, axis=1)
    return float(1e3 * np.sqrt(np.mean(e**2))), float(1e3 * e.max())


def _row(engine: str, controller: str, M, E, L, gap: float, end_gap: float, sps: float,
         steps: int, failed: str | None, duty: float | None = None) -> dict[str, Any]:
    return {"engine": engine, "controller": controller, "rms_M_mm": M[0], "max_M_mm": M[1],
            "rms_E_mm": E[0], "max_E_mm": E[1], "rms_l_mm": L[0], "max_loop_gap_m": gap,
            "end_loop_gap_m": end_gap,
            "steps_per_s": round(sps, 1), "steps": steps, "failed": failed,
            "max_servo_duty": duty}


def _timed_plant_episode(controller: str, backend: str, traj):
    """(log, plant, seconds spent stepping, loop gap after each step) of one plant run."""
    plant = Plant(backend=backend)
    step, spent, gaps = plant.step_period, [0.0], []

    def timed(u, targets=None, n=1):
        t0 = time.perf_counter()
        ev = step(u, targets, n)
        spent[0] += time.perf_counter() - t0
        gaps.append(float(np.linalg.norm(plant.residual()[:9].reshape(3, 3), axis=1).max()))
        return ev

    plant.step_period = timed
    log = run_episode(plant, make_controller(controller, control_dt=CONTROL_DT), traj,
                      control_dt=CONTROL_DT)
    return log, plant, spent[0], gaps


def plant_run(controller: str, repeats: int, backend: str = "auto") -> dict[str, Any]:
    """One run on this project's plant (:func:`run_episode`), the stepping timed."""
    traj = PackagingParabola.from_params(Parameters())
    best = 0.0
    for _ in range(repeats):
        log, plant, spent, gaps = _timed_plant_episode(controller, backend, traj)
        best = max(best, len(gaps) / spent)
    engine = f"tripod plant ({'Python' if plant.backend == 'python' else plant.backend})"
    return _row(engine, controller, _deviation(log.p_M, log.p_M_ref),
                _deviation(log.p_E, log.p_E_ref), _deviation(log.l, log.l_ref), max(gaps), gaps[-1],
                best, len(gaps), log.events[0].message if log.events else None)


def _mujoco_model(solref, workdir: Path):
    """The model of ``tripod export-mjcf`` (written by the command, loaded from the file)."""
    path = workdir / "tripod.xml"
    argv = ["export-mjcf", "--out", str(path)]
    if solref is not None:
        argv += ["--solref", *map(str, solref)]
    with open(os.devnull, "w") as null:  # the command prints the path
        stdout, sys.stdout = sys.stdout, null
        try:
            code = tripod_main(argv)
        finally:
            sys.stdout = stdout
    if code != 0:
        raise SystemExit(f"tripod export-mjcf failed with exit code {code}")
    return mujoco.MjModel.from_xml_path(str(path))


#: After the move, the controller holds the programme's end this long (s), in MuJoCo: a gap that
#: keeps growing at rest is a drift, one that stays is the soft closures' deflection under load.
HOLD_S = 1.0


def _mujoco_setup(solref, workdir: Path) -> SimpleNamespace:
    """The exported model, its data, the programme sampled at the control times (the move, then
    the hold), the start state and the indices the run reads."""
    m = _mujoco_model(solref, workdir)
    robot = Tripod("full")
    traj = PackagingParabola.from_params(robot.params)
    n = round(traj.duration / CONTROL_DT)
    times = np.arange(n + 1) * CONTROL_DT
    times[-1] = traj.duration
    ref = reference_samples(robot.params, traj, times)
    grip = None if traj.gripper_many(np.zeros(1)) is None else ref.gripper[0]
    q0, v0, _ = robot.state_from_point(ref.p[0], np.zeros(3), np.zeros(3), grip)
    qpos = lambda names: [m.jnt_qposadr[m.joint(j).id] for j in names]  # noqa: E731
    dofs = lambda names: [m.jnt_dofadr[m.joint(j).id] for j in names]  # noqa: E731
    return SimpleNamespace(
        m=m, d=mujoco.MjData(m), servo=ServoModel.for_robot(robot), traj=traj, n=n,
        n_hold=round(HOLD_S / CONTROL_DT),
        times=np.concatenate([times, traj.duration + CONTROL_DT * np.arange(1, round(
            HOLD_S / CONTROL_DT) + 1)]), ref=ref, start=initial_state(robot, q0, np.zeros_like(v0)),
        rq=qpos(ROD_JOINTS), rv=dofs(ROD_JOINTS), sq=qpos(SERVO_JOINTS), sv=dofs(SERVO_JOINTS),
        M=m.site("M").id, E=m.site("E").id,
        pairs=[(m.site(f"{lp}_pred").id, m.site(f"{lp}_succ").id) for lp in LOOPS],
        stroke=m.jnt_range[[m.joint(j).id for j in ROD_JOINTS]].T)


def _mujoco_episode(s: SimpleNamespace, controller: str) -> dict[str, Any]:
    """One run (the move and the hold): the recorded arrays, the stepping time, the end."""
    m, d = s.m, s.d
    mujoco.mj_resetData(m, d)
    d.qpos[:], d.qvel[:] = s.start
    mujoco.mj_forward(m, d)
    ctrl = make_controller(controller, control_dt=CONTROL_DT)
    ctrl.reset(s.traj)
    targets = d.qpos[s.sq].copy()
    total = s.n + s.n_hold
    rec = {key: np.full((total + 1, 3), np.nan) for key in ("M", "E", "l")}
    rec["gap"] = np.full(total + 1, np.nan)
    duty, spent, failed, last = 0.0, 0.0, None, total
    for k in range(total + 1):
        rec["M"][k], rec["E"][k], rec["l"][k] = d.site_xpos[s.M], d.site_xpos[s.E], d.qpos[s.rq]
        rec["gap"][k] = max(float(np.linalg.norm(d.site_xpos[a] - d.site_xpos[b]))
                            for a, b in s.pairs)
        duty = max(duty, float(np.max(np.abs((targets - d.qpos[s.sq]) / s.servo.band
                                             - np.asarray(s.servo.kd) * d.qvel[s.sv]))))
        if not np.all(np.isfinite(d.qpos)) or np.any(d.qpos[s.rq] < s.stroke[0]) \
                or np.any(d.qpos[s.rq] > s.stroke[1]):
            failed, last = (f"a rod left its stroke or the state is not finite at t = "
                            f"{s.times[k]:.3f} s"), k
            break
        cmd = ctrl(float(s.times[k]), d.qpos[s.rq].copy(), d.qvel[s.rv].copy())
        if cmd.servo_targets is not None:
            targets = np.asarray(cmd.servo_targets, dtype=float)
        if k == total:
            break
        d.ctrl[:3] = cmd.voltages
        d.ctrl[3:] = targets
        t0 = time.perf_counter()
        mujoco.mj_step(m, d)
        spent += time.perf_counter() - t0
        mujoco.mj_kinematics(m, d)  # the sites of the new state (outside the timing)
    return {**rec, "spent": spent, "failed": failed, "last": last, "duty": duty}


def mujoco_run(controller: str, solref, label: str, repeats: int, workdir: Path
               ) -> dict[str, Any]:
    """One run in MuJoCo on the exported model, mirroring :func:`run_episode` (at each control
    time measure the rods' qpos and qvel, command, record, then step with the command held), then
    :data:`HOLD_S` of the controller holding the end. The deviations and the largest gap are
    those of the move (t = 0 .. tau), as for the plant; ``hold_loop_gap_m`` is the gap after the
    hold."""
    s = _mujoco_setup(solref, workdir)
    best = 0.0
    for _ in range(repeats):
        r = _mujoco_episode(s, controller)
        best = max(best, r["last"] / r["spent"] if r["spent"] > 0 else 0.0)
    k = min(r["last"], s.n) + 1
    row = _row(f"MuJoCo {mujoco.__version__}, {label}", controller,
               _deviation(r["M"][:k], s.ref.p[:k]), _deviation(r["E"][:k], s.ref.p_E[:k]),
               _deviation(r["l"][:k], s.ref.l[:k]), float(np.max(r["gap"][:k])),
               float(r["gap"][k - 1]), best, r["last"], r["failed"], r["duty"])
    row["hold_loop_gap_m"] = float(r["gap"][r["last"]]) if r["failed"] is None else None
    return row


def _mujoco_options() -> dict[str, Any]:
    m = mujoco.MjModel.from_xml_string("<mujoco/>")
    names = {int(v): k for k, v in vars(mujoco.mjtSolver).items() if k.startswith("mjSOL_")}
    o = m.opt
    return {"mujoco": mujoco.__version__, "integrator": "RK4", "timestep_s": 1e-3,
            "solver": names.get(int(o.solver), str(o.solver)), "iterations": int(o.iterations),
            "tolerance": float(o.tolerance), "solimp": "MuJoCo's default (0.9 0.95 0.001 0.5 2)"}


def _fmt_gap(x: float) -> str:
    return f"{x:.1e}"


def markdown(rows: list[dict[str, Any]]) -> str:
    head = ("controller", "engine", "RMS M [mm]", "max M [mm]", "RMS E [mm]", "RMS l [mm]",
            "max loop gap [m]", "loop gap at the end [m]",
            "physics steps/s", "max servo duty", "ended early")
    lines = ["| " + " | ".join(head) + " |", "|---|---|" + "---:|" * (len(head) - 3) + "---|"]
    for r in rows:
        duty = "" if r["max_servo_duty"] is None else f"{r['max_servo_duty']:.2f}"
        lines.append(f"| {r['controller']} | {r['engine']} | {r['rms_M_mm']:.3g} | "
                     f"{r['max_M_mm']:.3g} | {r['rms_E_mm']:.3g} | {r['rms_l_mm']:.3g} | "
                     f"{_fmt_gap(r['max_loop_gap_m'])} | {_fmt_gap(r['end_loop_gap_m'])} | "
                     f"{r['steps_per_s']:.0f} | {duty} | {r['failed'] or 'no'} |")
    return "\n".join(lines)


def verdict(rows: list[dict[str, Any]]) -> list[str]:
    """Plain statements on the loop gaps (MuJoCo's soft closures against the plant's)."""
    out = []
    plant_gap = max(r["max_loop_gap_m"] for r in rows if r["engine"].startswith("tripod"))
    for r in rows:
        if r["engine"].startswith("MuJoCo"):
            ratio = r["max_loop_gap_m"] / plant_gap if plant_gap > 0 else math.inf
            hold = r["hold_loop_gap_m"]
            kind = ("ran to the end" if hold is None else
                    f"{hold * 1e3:.3g} mm after {HOLD_S:g} s at rest: "
                    + ("the closures' deflection under the load, not a growing drift"
                       if hold <= 1.1 * r["end_loop_gap_m"] else "it keeps growing: a drift"))
            out.append(f"{r['controller']}, {r['engine']}: the closures open by up to "
                       f"{r['max_loop_gap_m'] * 1e3:.3g} mm ({ratio:.2g} x the plant's "
                       f"largest gap of {plant_gap:.1e} m), {r['end_loop_gap_m'] * 1e3:.3g} mm "
                       f"at the end of the move, {kind}; M deviates {r['rms_M_mm']:.3g} mm RMS")
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--json", type=Path, default=None, metavar="PATH",
                        help="write the rows and the set-up as JSON")
    parser.add_argument("--repeats", type=int, default=3, metavar="N",
                        help="runs per row for the timing, 1..20 (default: %(default)s)")
    parser.add_argument("--python-plant", action="store_true",
                        help="also run the Python reference plant (about 10 s per run)")
    args = parser.parse_args(argv)
    if not 1 <= args.repeats <= 20:
        parser.error(f"--repeats must be in 1..20, got {args.repeats}")
    if mujoco is None:
        print("cross_engine: MuJoCo is not installed (pip install -e '.[mujoco]')",
              file=sys.stderr)
        return 1
    wall0 = time.perf_counter()
    git = _git()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for c in CONTROLLERS:
            rows.append(plant_run(c, args.repeats))
            if args.python_plant:
                rows.append(plant_run(c, 1, backend="python"))
            for label, solref in SOLREFS.items():
                rows.append(mujoco_run(c, solref, label, args.repeats, Path(tmp)))
    wall = time.perf_counter() - wall0
    meta = {"command": shlex.join(["python", "benchmarks/cross_engine.py",
                                   *(argv if argv is not None else sys.argv[1:])]),
            **git, "wall_clock_s": round(wall, 1), "load_average": os.getloadavg(),
            "machine": f"{platform.machine()}, {os.cpu_count()} cores",
            "mujoco_options": _mujoco_options(), "control_dt_s": CONTROL_DT,
            "move": "packaging parabola (docs/conventions.md section 4), 3.2 s, nominal plant"}
    print(markdown(rows))
    print()
    for line in verdict(rows):
        print(f"- {line}")
    print(f"\nMuJoCo {mujoco.__version__}: RK4, timestep 1 ms, solver "
          f"{meta['mujoco_options']['solver']}, {meta['mujoco_options']['iterations']} iterations, "
          f"tolerance {meta['mujoco_options']['tolerance']:g}")
    print(f"commit {git['commit']}" + (f" (code modified: {', '.join(git['code_dirty'])})"
                                       if git["code_dirty"] else "")
          + f", wall-clock {wall:.1f} s, load average "
          + ", ".join(f"{x:.1f}" for x in meta["load_average"]))
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({"meta": meta, "rows": rows}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
