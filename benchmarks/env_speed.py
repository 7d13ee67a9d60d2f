"""Environment and plant throughput, every runner measured in the same run, as ratios.

    python benchmarks/env_speed.py [--seconds S] [--json PATH] [--no-subproc] [--profile]

Rows (``--json`` writes them as a list of dicts with the keys ``runner``, ``mode``, ``n_envs``,
``threads``, ``steps_per_s``, ``ratio_to_python``, ``ratio_to_reacher``):

* ``single``: ``tripod/Packaging-v0`` (``gym.make``, random actions, resets included) on the
  Python plant (``plant_backend="python"``, the reference the ratios divide by) and on the
  compiled one (the default), both action modes; the two are measured in alternating turns
  (:func:`single_env_speeds`), so that a change of the machine's load falls on both alike;
* ``vector``: :class:`envs.vector.PackagingVectorEnv` with 16, 64 and 256 sub-envs on 1 and 2
  threads (observations, rewards and the residual mode's controller included);
* ``subproc``: SB3's ``SubprocVecEnv`` of the compiled single env, 2 workers;
* ``reacher``: gymnasium's ``Reacher-v5`` (MuJoCo), when ``mujoco`` is installed (the
  ``[mujoco]`` extra);
* ``plant`` and ``mujoco_same_mechanism``: physics steps per second of the tripod's compiled
  plant (one plant, with each build of the generated code this machine runs, the row's
  ``code``: :func:`tripod.model.compiled.available_codes`; a batch of 64 on one thread,
  MuJoCo's thread count; the batch on every thread, both with the default build) against
  MuJoCo stepping the same mechanism (:func:`tripod.model.mjcf.mjcf_text`: three ``connect``
  equalities, RK4, 1 ms) with its default ``solref`` and a stiff one (0.002 s), random
  voltages held 10 steps
  (:func:`physics_speeds`: the runners in alternating turns, as the single envs); the
  largest loop gap |p_rod - p_M| over the run is printed beside each.

  The timed loops carry no monitoring. Each runner's loop gap comes from a second, untimed run
  that repeats the timed one call for call (:class:`PlantRun`, :class:`MujocoRun`: the same
  seed, voltages, reset rule and number of calls, hence the same states; :func:`physics_speeds`
  checks that it ends in the timed run's state) and measures the gap after every call. Inside
  the timed loop the monitors would cost each engine microseconds of Python and numpy per call
  (the plant: its row's arrays and a residual call; MuJoCo: three norms of site positions) that
  are no engine's physics; they cannot be made exactly as cheap as each other (different
  quantities, different calls), and a monitor cost on both pulls the ratio towards 1, so the
  timing leaves them out.

The machine's speed varies from run to run; read the ratios, measured side by side.
"""

from __future__ import annotations

import argparse
import cProfile
import importlib
import io
import json
import pstats
import sys
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env import SubprocVecEnv

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))   # run as a script from anywhere
importlib.import_module("envs")                                 # registers tripod/Packaging-v0

from envs.vector import PackagingVectorEnv  # noqa: E402
from tripod.model import compiled  # noqa: E402
from tripod.sim.batch import max_threads  # noqa: E402

try:  # optional: the [mujoco] extra
    import mujoco
except ImportError:
    mujoco = None

__all__ = ["single_env_speed", "single_env_speeds", "vector_speed", "subproc_speed",
           "PlantRun", "MujocoRun", "physics_speeds", "main"]

ENV_ID = "tripod/Packaging-v0"


def _timed(step, seconds: float, per_call: int) -> float:
    """Calls of ``step`` per second over about ``seconds`` (after 3 warm-up calls) times
    ``per_call``."""
    for _ in range(3):
        step()
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        step()
        n += 1
    return n * per_call / (time.perf_counter() - t0)


def single_env_speed(env_id: str, seconds: float, seed: int = 0, **kwargs) -> float:
    """Steps per second of one env with random actions (resets included)."""
    env = gym.make(env_id, **kwargs)
    env.action_space.seed(seed)
    env.reset(seed=seed)

    def step():
        _, _, term, trunc, _ = env.step(env.action_space.sample())
        if term or trunc:
            env.reset()

    out = _timed(step, seconds, 1)
    env.close()
    return out


def single_env_speeds(env_id: str, seconds: float, configs: list[dict], seed: int = 0,
                      turns: int = 6) -> list[float]:
    """Steps per second of one env per entry of ``configs`` (``gym.make`` keyword arguments),
    random actions, resets included, measured in ``turns`` alternating turns of
    ``seconds / turns`` each (``seconds`` per env in all, after 3 warm-up steps each)."""
    runs = []
    for kwargs in configs:
        env = gym.make(env_id, **kwargs)
        env.action_space.seed(seed)
        env.reset(seed=seed)
        runs.append(env)

    def step(env):
        _, _, term, trunc, _ = env.step(env.action_space.sample())
        if term or trunc:
            env.reset()

    for env in runs:
        for _ in range(3):
            step(env)
    counts, times = [0] * len(runs), [0.0] * len(runs)
    for _ in range(turns):
        for i, env in enumerate(runs):
            t0 = time.perf_counter()
            while time.perf_counter() - t0 < seconds / turns:
                step(env)
                counts[i] += 1
            times[i] += time.perf_counter() - t0
    for env in runs:
        env.close()
    return [n / t for n, t in zip(counts, times, strict=True)]


def vector_speed(n_envs: int, threads: int, seconds: float, **kwargs) -> float:
    """Env steps per second of :class:`PackagingVectorEnv` with random actions."""
    venv = PackagingVectorEnv(n_envs, threads=threads, **kwargs)
    venv.reset(seed=0)
    rng = np.random.default_rng(0)
    return _timed(lambda: venv.step(rng.uniform(-1.0, 1.0, (n_envs, 3))), seconds, n_envs)


def _make(env_id: str, kwargs: dict, rank: int):
    def thunk():
        importlib.import_module("envs")   # the worker process registers the id too
        e = gym.make(env_id, **kwargs)
        e.reset(seed=rank)
        return e
    return thunk


def subproc_speed(env_id: str, seconds: float, n_workers: int = 2, **kwargs) -> float:
    """Env steps per second (summed over the workers) of SB3's ``SubprocVecEnv``."""
    venv = SubprocVecEnv([_make(env_id, kwargs, i) for i in range(n_workers)])
    venv.reset()
    rng = np.random.default_rng(0)
    shape = (n_workers,) + venv.action_space.shape
    out = _timed(lambda: venv.step(rng.uniform(-1, 1, shape).astype(np.float32)), seconds,
                 n_workers)
    venv.close()
    return out


def _loop_gap(q: np.ndarray, rows) -> float:
    """Largest |p_rod_i - p_M| (m) of a plant's state (the closure rows of the full model)."""
    phi = np.zeros(10)
    compiled.extension().residual(q, rows.p_tree_full, rows.p_loops_full, phi)
    return float(np.abs(phi[:9]).reshape(3, 3).max())


#: Commands of a voltage table (cycled).
N_VOLTAGES = 4096


def _voltage_table(n_plants: int) -> np.ndarray:
    """:data:`N_VOLTAGES` random voltage commands (n_plants, 3) in [-10, 10] V (seeded), drawn
    before the timing and taken in turn by :class:`PlantRun` and :class:`MujocoRun`, so that
    neither runner's time includes drawing them."""
    return np.random.default_rng(0).uniform(-10.0, 10.0, (N_VOLTAGES, n_plants, 3))


class PlantRun:
    """The compiled plant's run of the ``plant`` rows: ``n_plants`` plants from the start of the
    move, random voltages (:func:`_voltage_table`) held for 10 steps of 1 ms per call, one
    control period; a plant at a rod's end-stop starts again. With ``monitor`` every call also
    measures the loop gap of plant 0 (the largest so far in :attr:`gap`, m); without it, the
    call is the physics and its bookkeeping only (the timed run)."""

    def __init__(self, n_plants: int, threads: int, monitor: bool = False,
                 code: str | None = None):
        self.code = code if code is not None else compiled.code()
        venv = PackagingVectorEnv(n_plants, threads=threads, action_mode="voltage")
        venv.reset(seed=0)
        self.plant, self.n = venv.plant, n_plants
        self.steps_per_call = 10 * n_plants   # physics steps of one call
        self._q0, self._v0 = self.plant.q.copy(), self.plant.v.copy()
        self._u, self._k = _voltage_table(n_plants), 0
        self._rows0 = compiled.PlantRow(*(getattr(self.plant.rows, f)[0]
                                          for f in compiled.PlantRow.__dataclass_fields__))
        self.monitor, self.gap = monitor, 0.0

    def enter(self) -> None:
        """Before a turn of calls: use this run's build of the generated code."""
        compiled.set_code(self.code)

    def __call__(self) -> None:
        b = self.plant
        self._k = (self._k + 1) % N_VOLTAGES
        b.step(self._u[self._k], None, 10, check_stopped=False)
        if self.monitor:
            self.gap = max(self.gap, _loop_gap(b.q[0], self._rows0))
        if b.event.any():  # a rod at its end-stop: start that plant again
            stopped = np.flatnonzero(b.event)
            b.reset(stopped, self._q0[stopped], self._v0[stopped])

    def state(self) -> np.ndarray:
        """The plants' (q, v), flat."""
        return np.concatenate([self.plant.q.ravel(), self.plant.v.ravel()])


class MujocoRun:
    """MuJoCo's run of the ``mujoco_same_mechanism`` rows, the counterpart of
    :class:`PlantRun`: the same mechanism (:func:`tripod.model.mjcf.mjcf_text` with ``solref``)
    from the start of the move, the random voltages of :class:`PlantRun` held for 10
    ``mj_step`` of 1 ms per call; near a rod's stroke end it starts again. With ``monitor``
    every call also measures the largest distance of the three loop sites (:attr:`gap`, m)."""

    steps_per_call = 10   # physics steps of one call

    def __init__(self, solref: tuple[float, float] | None, monitor: bool = False):
        from tripod.model.mjcf import initial_state, mjcf_text  # noqa: PLC0415 -- needs mujoco
        from tripod.model.robot import Tripod  # noqa: PLC0415

        self.m = mujoco.MjModel.from_xml_string(mjcf_text(solref=solref))
        self.d = mujoco.MjData(self.m)
        robot = Tripod("full")
        q0, v0, _ = robot.state_from_point([0.0347, 0.0696, 0.868], np.zeros(3), np.zeros(3))
        self._qp, self._vp = initial_state(robot, q0, v0)
        self._restart()
        self._sites = [(self.m.site(f"leg{i}_at_M_pred").id, self.m.site(f"leg{i}_at_M_succ").id)
                       for i in (1, 2, 3)]
        self._u, self._k = _voltage_table(1), 0
        self.monitor, self.gap = monitor, 0.0

    def enter(self) -> None:
        """Before a turn of calls (nothing to choose)."""

    def _restart(self) -> None:
        self.d.qpos[:], self.d.qvel[:] = self._qp, self._vp
        mujoco.mj_forward(self.m, self.d)

    def __call__(self) -> None:
        m, d = self.m, self.d
        self._k = (self._k + 1) % N_VOLTAGES
        d.ctrl[:3] = self._u[self._k, 0]
        for _ in range(10):
            mujoco.mj_step(m, d)
        if self.monitor:
            x = d.site_xpos
            self.gap = max(self.gap, max(float(np.linalg.norm(x[a] - x[b])) for a, b in self._sites))
        if abs(d.qpos[2] - 1.025) > 0.17:  # a rod near its stroke end: start again
            self._restart()

    def state(self) -> np.ndarray:
        """MuJoCo's (qpos, qvel)."""
        return np.concatenate([self.d.qpos, self.d.qvel])


def physics_speeds(runs: list, monitors: list, seconds: float, turns: int = 20
                   ) -> list[tuple[float, float]]:
    """(physics steps per second, largest loop gap m) of each of ``runs`` (unmonitored
    :class:`PlantRun` or :class:`MujocoRun`), timed in ``turns`` alternating turns of
    ``seconds / turns`` each (after 3 warm-up calls each); then each run's twin in ``monitors``
    (the same run with ``monitor=True``) repeats as many calls untimed and gives the gap.
    The turns are shorter than :func:`single_env_speeds`' (0.1 s at ``seconds=2``): a busy
    machine's load changes within a second, and a runner's call takes tens of microseconds.

    Raises:
        RuntimeError: a twin did not end in its run's state (then its gap is not the run's).
    """
    for run in runs:
        run.enter()
        for _ in range(3):
            run()
    counts, times = [3] * len(runs), [0.0] * len(runs)
    for _ in range(turns):
        for i, run in enumerate(runs):
            run.enter()
            n, t0 = 0, time.perf_counter()
            while time.perf_counter() - t0 < seconds / turns:
                run()
                n += 1
            times[i] += time.perf_counter() - t0
            counts[i] += n
    out = []
    for run, twin, n, t in zip(runs, monitors, counts, times, strict=True):
        twin.enter()
        for _ in range(n):
            twin()
        if not np.array_equal(twin.state(), run.state()):
            raise RuntimeError(f"the monitored replay of {type(run).__name__} left the timed "
                               "run's states")
        out.append(((n - 3) * run.steps_per_call / t, twin.gap))
    return out


def _row(runner: str, mode: str | None, n_envs: int, threads: int, sps: float) -> dict[str, Any]:
    return {"runner": runner, "mode": mode, "n_envs": n_envs, "threads": threads,
            "steps_per_s": round(sps, 1), "ratio_to_python": None, "ratio_to_reacher": None}


def _measure(args) -> list[dict[str, Any]]:
    threads = [1] + ([2] if max_threads() >= 2 else [])
    rows = []
    for mode in ("residual", "voltage"):
        kw = {"action_mode": mode}
        python, compiled_ = single_env_speeds(ENV_ID, args.seconds,
                                              [{"plant_backend": "python", **kw}, kw])
        rows.append({**_row("single", mode, 1, 1, python), "backend": "python"})
        rows.append({**_row("single", mode, 1, 1, compiled_), "backend": "compiled"})
        for n in (16, 64, 256):
            for th in threads:
                rows.append(_row("vector", mode, n, th, vector_speed(n, th, args.seconds, **kw)))
        if not args.no_subproc:
            rows.append(_row("subproc", mode, 2, 1, subproc_speed(ENV_ID, args.seconds, 2, **kw)))
    if mujoco is not None:
        rows.append(_row("reacher", None, 1, 1, single_env_speed("Reacher-v5", args.seconds)))
    # one plant per call with each build of the generated code (the default first); a batch on
    # one thread (MuJoCo's thread count: the per-core rate); the batch on every thread
    default = compiled.code()
    codes = [default] + [c for c in compiled.available_codes() if c != default]
    plants = tuple(dict.fromkeys([(1, 1, c) for c in codes]
                                 + [(64, 1, default), (64, threads[-1], default)]))
    solrefs = (("default solref", None), ("solref 0.002 1", (0.002, 1.0))) if mujoco else ()

    def runs(monitor: bool) -> list:
        return ([PlantRun(n, th, monitor, code) for n, th, code in plants]
                + [MujocoRun(solref, monitor) for _, solref in solrefs])

    speeds = physics_speeds(runs(False), runs(True), args.seconds)
    compiled.set_code(default)
    for (n, th, code), (sps, gap) in zip(plants, speeds[:len(plants)], strict=True):
        rows.append({**_row("plant", None, n, th, sps), "loop_gap_m": gap, "code": code})
    for (label, _), (sps, gap) in zip(solrefs, speeds[len(plants):], strict=True):
        rows.append({**_row("mujoco_same_mechanism", label, 1, 1, sps), "loop_gap_m": gap})
    return rows


def _ratios(rows: list[dict[str, Any]]) -> None:
    python = {r["mode"]: r["steps_per_s"] for r in rows
              if r["runner"] == "single" and r.get("backend") == "python"}
    reacher = next((r["steps_per_s"] for r in rows if r["runner"] == "reacher"), None)
    for r in rows:
        if r["mode"] in python:
            r["ratio_to_python"] = round(r["steps_per_s"] / python[r["mode"]], 2)
        if reacher and r["runner"] in ("single", "vector", "subproc"):
            r["ratio_to_reacher"] = round(r["steps_per_s"] / reacher, 3)
    mj = [r for r in rows if r["runner"] == "mujoco_same_mechanism"]
    for r in rows:
        if r["runner"] == "plant" and mj:
            r["ratio_to_mujoco_default"] = round(r["steps_per_s"] / mj[0]["steps_per_s"], 2)


def _profile(steps: int) -> None:
    """cProfile of ``steps`` steps of the compiled single env in each action mode."""
    for mode in ("voltage", "residual"):
        env = gym.make(ENV_ID, action_mode=mode)
        env.reset(seed=0)
        env.action_space.seed(0)
        prof = cProfile.Profile()
        prof.enable()
        for _ in range(steps):
            _, _, term, trunc, _ = env.step(env.action_space.sample())
            if term or trunc:
                env.reset()
        prof.disable()
        s = io.StringIO()
        pstats.Stats(prof, stream=s).sort_stats("tottime").print_stats(20)
        print(f"--- {ENV_ID}, action_mode={mode!r}, {steps} steps\n{s.getvalue()}")


def main(argv: list[str] | None = None) -> int:
    """Print the table (and write the rows with ``--json``)."""
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--seconds", type=float, default=2.0, help="seconds per measurement")
    p.add_argument("--json", type=Path, default=None, help="write the rows to this JSON file")
    p.add_argument("--profile", action="store_true",
                   help="cProfile the single-env loop (both action modes)")
    p.add_argument("--no-subproc", action="store_true", help="skip the SubprocVecEnv rows")
    args = p.parse_args(argv)
    if compiled.extension() is None:
        print(f"the compiled plant is not available: {compiled.unavailable_reason()}",
              file=sys.stderr)
        return 1
    rows = _measure(args)
    _ratios(rows)
    print("| runner | mode | n_envs | threads | steps/s | x python env | x Reacher-v5 | note |")
    print("|---|---|---:|---:|---:|---:|---:|---|")
    for r in rows:
        note = r.get("backend", "")
        if "loop_gap_m" in r:
            note = f"loop gap {r['loop_gap_m']:.1e} m"
        if "code" in r:
            note += f", {r['code']} build"
        if "ratio_to_mujoco_default" in r:
            note += f", x MuJoCo (default) {r['ratio_to_mujoco_default']}"
        print(f"| {r['runner']} | {r['mode'] or ''} | {r['n_envs']} | {r['threads']} | "
              f"{r['steps_per_s']:.0f} | {r['ratio_to_python'] or ''} | "
              f"{r['ratio_to_reacher'] or ''} | {note} |")
    if mujoco is None:
        print("mujoco is not installed (pip install -e '.[mujoco]'): no Reacher-v5 or MuJoCo rows")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(rows, indent=1) + "\n")
    if args.profile:
        _profile(500)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
