"""Train a stable-baselines3 agent (PPO, SAC or TD3) on a tripod environment, Zoo style.

Hyperparameters come from ``agents/hyperparams/<algo>.yml``, keyed by env id. The run folder
(``--out``) receives everything needed to reproduce and evaluate the run:

============================  =================================================================
File                          Content
============================  =================================================================
``model.zip``                 the trained SB3 model
``config.yml``                the hyperparameters actually used (YAML entry + overrides), the env
                              id and the env kwargs
``args.yml``                  the parsed command-line arguments
``command.txt``               the command line, re-runnable as is
``vecnormalize.pkl``          the VecNormalize statistics (only when ``normalize`` is on)
``train_info.yml``            wall-clock time (s), timesteps, steps/s, library versions
============================  =================================================================

Example:
    .venv/bin/python -m agents.train --algo sac --timesteps 20000 --seed 0 \\
        --env-kwargs action_mode=residual randomize_payload=true --out runs/sac_residual
"""

from __future__ import annotations

import argparse
import copy
import importlib
import inspect
import platform
import shlex
import sys
import time
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np
import stable_baselines3
import torch
import yaml
from stable_baselines3 import PPO, SAC, TD3
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.noise import NormalActionNoise, OrnsteinUhlenbeckActionNoise
from stable_baselines3.common.vec_env import (
    DummyVecEnv,
    SubprocVecEnv,
    VecEnv,
    VecMonitor,
    VecNormalize,
)

import envs  # noqa: F401  (registers the tripod ids)
from envs.sb3 import SB3PackagingVecEnv
from tripod.model import compiled

__all__ = ["ALGOS", "HYPERPARAMS_DIR", "load_hyperparams", "parse_kv", "build_parser", "train", "main"]

#: Directory of the per-algorithm hyperparameter files.
HYPERPARAMS_DIR = Path(__file__).resolve().parent / "hyperparams"
#: Keys of a hyperparameter entry that are not SB3 constructor arguments.
#: Vectorised-env choices of ``--vec-env``.
VEC_ENVS = ("auto", "batched", "dummy", "subproc")
PACKAGING_ID = "tripod/Packaging-v0"
_META_KEYS = ("n_timesteps", "policy", "n_envs", "normalize", "env_kwargs", "noise_type", "noise_std",
              "env_wrapper")


#: Supported algorithm names.
ALGOS = ("ppo", "sac", "td3")
#: The SB3 class of each algorithm name.
_ALGO_CLASSES: dict[str, type] = {"ppo": PPO, "sac": SAC, "td3": TD3}
#: The action-noise class of each ``noise_type`` of a hyperparameter entry.
_NOISE_CLASSES: dict[str, type] = {"normal": NormalActionNoise,
                                   "ornstein-uhlenbeck": OrnsteinUhlenbeckActionNoise}


def parse_kv(items: list[str] | None) -> dict[str, Any]:
    """Parse ``key=value`` (or Zoo's ``key:value``) pairs; each value is read as YAML.

    Args:
        items: Strings such as ``"action_mode=residual"`` or ``"residual_scale:3.0"``.

    Returns:
        The mapping, values typed by YAML (``true`` -> bool, ``3`` -> int, ``[0, 5]`` -> list).

    Raises:
        ValueError: An item has no ``=`` or ``:`` separator.
    """
    out: dict[str, Any] = {}
    for item in items or []:
        sep = "=" if "=" in item else ":"
        if sep not in item:
            raise ValueError(f"expected key=value, got {item!r}")
        key, value = item.split(sep, 1)
        out[key.strip()] = yaml.safe_load(value)
    return out


def load_hyperparams(algo: str, env_id: str, path: Path | None = None) -> dict[str, Any]:
    """The hyperparameter entry of ``env_id`` in ``<algo>.yml``.

    Raises:
        KeyError: The file has no entry for the env id (the message lists those it has).
    """
    path = path or HYPERPARAMS_DIR / f"{algo}.yml"
    with open(path) as f:
        table = yaml.safe_load(f)
    if env_id not in table:
        raise KeyError(f"no hyperparameters for {env_id!r} in {path}; it has {sorted(table)}")
    return copy.deepcopy(table[env_id])


def _policy_kwargs(raw: dict[str, Any] | None) -> dict[str, Any]:
    kwargs = dict(raw or {})
    if isinstance(kwargs.get("activation_fn"), str):
        kwargs["activation_fn"] = getattr(torch.nn, kwargs["activation_fn"])
    return kwargs


def _resolved_env_kwargs(env_id: str, env_kwargs: dict[str, Any]) -> dict[str, Any]:
    """The env's constructor defaults updated with ``env_kwargs`` (plain YAML types), so that a
    run folder stays exact when a default changes later."""
    spec = gymnasium.spec(env_id)
    entry = spec.entry_point
    if isinstance(entry, str):
        mod, _, name = entry.partition(":")
        entry = getattr(importlib.import_module(mod), name)
    out: dict[str, Any] = {}
    for k, p in inspect.signature(entry).parameters.items():
        if p.default is not inspect.Parameter.empty and k != "render_mode":
            v = p.default
            out[k] = list(v) if isinstance(v, tuple) else v
    out.update(spec.kwargs or {})
    out.update(env_kwargs)
    return out


def build_parser() -> argparse.ArgumentParser:
    """The command-line parser of :func:`main`."""
    p = argparse.ArgumentParser(prog="python -m agents.train", description=__doc__.split("\n")[0])
    p.add_argument("--algo", choices=ALGOS, required=True, help="RL algorithm")
    p.add_argument("--env-id", default="tripod/Packaging-v0", help="registered gymnasium id")
    p.add_argument("--env-kwargs", nargs="*", default=[], metavar="KEY=VALUE",
                   help="env keyword arguments (override the YAML env_kwargs; values are YAML)")
    p.add_argument("--hyperparams", nargs="*", default=[], metavar="KEY=VALUE",
                   help="hyperparameter overrides (values are YAML)")
    p.add_argument("--timesteps", type=int, default=None, help="total env steps (default: YAML)")
    p.add_argument("--seed", type=int, default=0, help="seed of the model and of the envs")
    p.add_argument("--n-envs", type=int, default=None, help="parallel envs (default: YAML)")
    p.add_argument("--vec-env", choices=VEC_ENVS, default="auto",
                   help="vectorised env: 'batched' (envs.sb3, all envs in one compiled call; "
                   "tripod/Packaging-v0 only), 'dummy', 'subproc'; 'auto' (default): batched "
                   "when the compiled plant is available")
    p.add_argument("--sim-threads", type=int, default=1,
                   help="threads of the batched env's compiled plant")
    p.add_argument("--out", type=Path, required=True, help="run folder (created)")
    p.add_argument("--tensorboard", type=Path, default=None, help="TensorBoard log dir (optional)")
    p.add_argument("--no-progress", action="store_true", help="hide SB3's progress bar")
    p.add_argument("--device", default="cpu", help="torch device")
    p.add_argument("--threads", type=int, default=1, help="torch intra-op threads")
    p.add_argument("--verbose", type=int, default=0, help="SB3 verbosity")
    return p


def _hyperparams(args: argparse.Namespace) -> dict[str, Any]:
    """The YAML entry of ``args.algo`` and ``args.env_id`` with the command-line overrides; its
    ``env_kwargs`` are the YAML ones updated with ``--env-kwargs``."""
    hp = load_hyperparams(args.algo, args.env_id)
    hp.update(parse_kv(args.hyperparams))
    if args.timesteps is not None:
        hp["n_timesteps"] = int(args.timesteps)
    if args.n_envs is not None:
        hp["n_envs"] = int(args.n_envs)
    env_kwargs = dict(hp.get("env_kwargs") or {})
    env_kwargs.update(parse_kv(args.env_kwargs))
    hp["env_kwargs"] = env_kwargs
    return hp


def _batched(args: argparse.Namespace) -> bool:
    """Whether the run uses the batched env (``--vec-env``)."""
    if args.vec_env == "batched":
        if args.env_id != PACKAGING_ID:
            raise SystemExit(f"--vec-env batched is the env {PACKAGING_ID!r} only")
        if compiled.extension() is None:
            raise SystemExit(f"--vec-env batched: {compiled.unavailable_reason()}")
        return True
    return (args.vec_env == "auto" and args.env_id == PACKAGING_ID
            and compiled.extension() is not None)


def _make_venv(args: argparse.Namespace, hp: dict[str, Any], n_envs: int) -> VecEnv:
    """The seeded vectorised envs, wrapped in ``VecNormalize`` when ``hp["normalize"]`` is on."""
    if _batched(args):
        venv = VecMonitor(SB3PackagingVecEnv(n_envs, seed=args.seed, threads=args.sim_threads,
                                             **hp["env_kwargs"]))
    else:
        vec_cls = SubprocVecEnv if args.vec_env == "subproc" and n_envs > 1 else DummyVecEnv
        venv = make_vec_env(args.env_id, n_envs=n_envs, seed=args.seed,
                            env_kwargs=hp["env_kwargs"], vec_env_cls=vec_cls)
    normalize = hp.get("normalize", False)
    if normalize:
        norm_kwargs = normalize if isinstance(normalize, dict) else {}
        venv = VecNormalize(venv, gamma=float(hp.get("gamma", 0.99)), **norm_kwargs)
    return venv


def _make_model(args: argparse.Namespace, hp: dict[str, Any], venv: VecEnv):
    """The SB3 model of ``args.algo`` on ``venv``: the entry's constructor arguments (the keys
    that are not :data:`_META_KEYS`), its policy kwargs and its action noise."""
    kwargs = {k: v for k, v in hp.items() if k not in _META_KEYS}
    kwargs["policy_kwargs"] = _policy_kwargs(kwargs.get("policy_kwargs"))
    if hp.get("noise_type"):
        n_act = venv.action_space.shape[0]
        sigma = float(hp.get("noise_std", 0.1)) * np.ones(n_act)
        noise_cls = _NOISE_CLASSES[hp["noise_type"]]
        kwargs["action_noise"] = noise_cls(mean=np.zeros(n_act), sigma=sigma)
    algo_cls = _ALGO_CLASSES[args.algo]
    return algo_cls(hp.get("policy", "MlpPolicy"), venv, seed=args.seed, device=args.device,
                    verbose=args.verbose,
                    tensorboard_log=str(args.tensorboard) if args.tensorboard else None, **kwargs)


def _save_run_description(out: Path, args: argparse.Namespace, hp: dict[str, Any],
                          argv: list[str] | None) -> None:
    """Write ``config.yml``, ``args.yml`` and ``command.txt`` into the run folder ``out``."""
    config = {"algo": args.algo, "env_id": args.env_id, **hp,
              "env_kwargs_resolved": _resolved_env_kwargs(args.env_id, hp["env_kwargs"])}
    with open(out / "config.yml", "w") as f:
        yaml.safe_dump(config, f, sort_keys=False)
    with open(out / "args.yml", "w") as f:
        yaml.safe_dump({k: (str(v) if isinstance(v, Path) else v) for k, v in vars(args).items()},
                       f, sort_keys=False)
    argv = sys.argv[1:] if argv is None else argv
    (out / "command.txt").write_text(
        shlex.join([".venv/bin/python", "-m", "agents.train", *argv]) + "\n")


def _train_info(model, wall: float, n_envs: int) -> dict[str, Any]:
    """The content of ``train_info.yml``: cost of the run and library versions."""
    return {"wall_clock_s": round(wall, 2), "timesteps": int(model.num_timesteps),
            "steps_per_s": round(model.num_timesteps / wall, 1), "n_envs": n_envs,
            "torch_threads": torch.get_num_threads(), "python": platform.python_version(),
            "torch": str(torch.__version__), "stable_baselines3": str(stable_baselines3.__version__),
            "gymnasium": str(gymnasium.__version__), "machine": platform.machine(),
            "processor": platform.processor() or platform.machine()}


def train(args: argparse.Namespace, argv: list[str] | None = None) -> Path:
    """Train per ``args`` and save the run folder; returns its path."""
    torch.set_num_threads(max(1, args.threads))
    hp = _hyperparams(args)
    n_envs = int(hp.get("n_envs", 1))
    n_timesteps = int(hp["n_timesteps"])

    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    venv = _make_venv(args, hp, n_envs)
    model = _make_model(args, hp, venv)
    # What ran, saved before training so that a crashed run still documents itself.
    _save_run_description(out, args, hp, argv)

    t0 = time.perf_counter()
    model.learn(total_timesteps=n_timesteps, progress_bar=not args.no_progress,
                tb_log_name=f"{args.algo}_{out.name}")
    wall = time.perf_counter() - t0
    model.save(out / "model.zip")
    if isinstance(venv, VecNormalize):
        venv.save(str(out / "vecnormalize.pkl"))
    with open(out / "train_info.yml", "w") as f:
        yaml.safe_dump(_train_info(model, wall, n_envs), f, sort_keys=False)
    venv.close()
    return out


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point (``python -m agents.train``)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    args = build_parser().parse_args(argv)
    out = train(args, argv)
    print(f"saved run to {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
