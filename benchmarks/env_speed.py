"""Environment throughput: steps per second with random actions.

Measures ``tripod/Packaging-v0`` (both action modes) as a single env and in SB3's
``SubprocVecEnv`` with 2 workers; when ``mujoco`` is installed, gymnasium's ``Reacher-v5`` in the
same run, and the ratio tripod / Reacher (single env). ``--profile`` prints the top functions of
a cProfile of the single-env loop (where the time of one step goes).

Example:
    .venv/bin/python benchmarks/env_speed.py --steps 1000
    .venv/bin/python benchmarks/env_speed.py --steps 500 --profile
"""

from __future__ import annotations

import argparse
import cProfile
import importlib
import io
import pstats
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env import SubprocVecEnv

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))   # run as a script from anywhere
importlib.import_module("envs")                                 # registers tripod/Packaging-v0

__all__ = ["single_env_speed", "subproc_speed", "main"]


def single_env_speed(env_id: str, steps: int, seed: int = 0, **kwargs) -> float:
    """Steps per second of one env with random actions (resets included)."""
    env = gym.make(env_id, **kwargs)
    env.action_space.seed(seed)
    env.reset(seed=seed)
    actions = [env.action_space.sample() for _ in range(steps)]
    t0 = time.perf_counter()
    for a in actions:
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    dt = time.perf_counter() - t0
    env.close()
    return steps / dt


def _make(env_id: str, kwargs: dict, rank: int):
    def thunk():
        importlib.import_module("envs")   # the worker process registers the id too
        e = gym.make(env_id, **kwargs)
        e.reset(seed=rank)
        return e
    return thunk


def subproc_speed(env_id: str, steps: int, n_workers: int = 2, **kwargs) -> float:
    """Env steps per second (summed over the workers) of SB3's ``SubprocVecEnv``."""
    venv = SubprocVecEnv([_make(env_id, kwargs, i) for i in range(n_workers)])
    venv.reset()
    rng = np.random.default_rng(0)
    n_iter = max(1, steps // n_workers)
    t0 = time.perf_counter()
    for _ in range(n_iter):
        venv.step(rng.uniform(-1, 1, (n_workers,) + venv.action_space.shape).astype(np.float32))
    dt = time.perf_counter() - t0
    venv.close()
    return n_iter * n_workers / dt


def main(argv: list[str] | None = None) -> int:
    """Print the table (and the profile with ``--profile``)."""
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--steps", type=int, default=1000, help="steps per measurement")
    p.add_argument("--workers", type=int, default=2, help="SubprocVecEnv workers")
    p.add_argument("--profile", action="store_true", help="cProfile the single-env loop")
    p.add_argument("--no-subproc", action="store_true", help="skip the SubprocVecEnv rows")
    args = p.parse_args(argv)

    rows = []
    for mode in ("residual", "voltage"):
        kw = {"action_mode": mode}
        rows.append((f"tripod/Packaging-v0 {mode}", "1 env",
                     single_env_speed("tripod/Packaging-v0", args.steps, **kw)))
        if not args.no_subproc:
            rows.append((f"tripod/Packaging-v0 {mode}", f"SubprocVecEnv x{args.workers}",
                         subproc_speed("tripod/Packaging-v0", args.steps, args.workers, **kw)))
    reacher = None
    try:
        import mujoco  # noqa: F401, PLC0415 -- optional dependency: Reacher-v5 only when installed

        reacher = single_env_speed("Reacher-v5", max(args.steps, 5000))
        rows.append(("Reacher-v5", "1 env", reacher))
        if not args.no_subproc:
            rows.append(("Reacher-v5", f"SubprocVecEnv x{args.workers}",
                         subproc_speed("Reacher-v5", max(args.steps, 5000), args.workers)))
    except ImportError:
        pass
    print(f"{'env':<32s} {'runner':<18s} {'steps/s':>10s}")
    for name, runner, sps in rows:
        print(f"{name:<32s} {runner:<18s} {sps:10.1f}")
    if reacher is not None:
        for name, runner, sps in rows:
            if name.startswith("tripod") and runner == "1 env":
                print(f"ratio {name} / Reacher-v5 (1 env): {sps / reacher:.4f}")
    else:
        print("mujoco is not installed: Reacher-v5 not measured, no ratio")
    if args.profile:
        env = gym.make("tripod/Packaging-v0", action_mode="residual")
        env.reset(seed=0)
        env.action_space.seed(0)
        prof = cProfile.Profile()
        prof.enable()
        for _ in range(args.steps):
            _, _, term, trunc, _ = env.step(env.action_space.sample())
            if term or trunc:
                env.reset()
        prof.disable()
        s = io.StringIO()
        pstats.Stats(prof, stream=s).sort_stats("tottime").print_stats(20)
        print(s.getvalue())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
