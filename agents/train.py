"""Train a stable-baselines3 agent (PPO, SAC, TD3; TQC, RecurrentPPO) on a tripod env, Zoo style.

Hyperparameters come from ``agents/hyperparams/<algo>.yml``, keyed by env id. ``--out DIR`` names
the run folder (refused when it exists and is not empty, unless ``--overwrite``); without it the
run goes to ``<--log-folder>/<algo>/<env id with / replaced by _>_<n>``, ``n`` one more than the
largest there, as RL Baselines3 Zoo numbers its runs. The folder receives everything needed to
reproduce and evaluate the run:

=========================  ======================================================================
File                       Content
=========================  ======================================================================
``model.zip``              the trained SB3 model (at the end of training)
``config.yml``             the hyperparameters actually used (YAML entry + overrides), the algo,
                           the env id, the env kwargs and the env's resolved constructor arguments
``args.yml``               the :class:`TrainConfig` of the run (the parsed arguments)
``command.txt``            an equivalent command line, re-runnable as is
``vecnormalize.pkl``       the VecNormalize statistics (only when ``normalize`` is on)
``evaluations.npz``        with ``--eval-freq N``: SB3's ``EvalCallback`` file (``timesteps``,
                           ``results``, ``ep_lengths``) plus ``tracking_rms_mm``, the RMS error of
                           E over each validation episode, mm
``best_model.zip``         with ``--eval-freq N``: the model of the best mean validation return
``best_vecnormalize.pkl``  the VecNormalize statistics of ``best_model.zip`` (with ``normalize``)
``train_info.yml``         wall-clock time (s), timesteps, gradient updates, steps/s, the git
                           commit and dirty flag of the code (``null`` outside a git checkout),
                           the evaluation summary, library versions
=========================  ======================================================================

The evaluation env is the training env id and env kwargs, wrapped in
:class:`envs.wrappers.FixedEpisodes` on the ``--eval-episodes`` episodes of
``tripod.benchmarking.episodes(--eval-condition, K, split="validation")``: every evaluation scores
the same validation episodes, disjoint from the test episodes of :mod:`agents.evaluate`.

:func:`train` does the whole run from a :class:`TrainConfig`; :mod:`agents.sweep` calls it in
each Ray Tune trial.

Example:
    .venv/bin/python -m agents.train --algo sac --timesteps 20000 --seed 0 --eval-freq 5000 \\
        --env-kwargs action_mode=residual randomize_payload=true --out runs/sac_residual
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
import importlib
import inspect
import platform
import shlex
import sys
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium
import stable_baselines3
import torch
import yaml
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecEnv, VecMonitor, VecNormalize

import envs  # noqa: F401  (registers the tripod ids)
from agents.callbacks import ValidationEvalCallback, make_action_noise, make_eval_env
from agents.runs import (
    ALGO_CLASSES,
    DEFAULT_LOG_FOLDER,
    RunFolderExistsError,
    algo_class,
    git_state,
    next_run_dir,
    prepare_run_dir,
)
from envs.packaging import signature_defaults
from envs.sb3 import VECTOR_ENVS, SB3PackagingVecEnv
from tripod.benchmarking import CONDITIONS, episodes
from tripod.model import compiled

__all__ = ["ALGOS", "HYPERPARAMS_DIR", "TrainConfig", "TrainResult", "load_hyperparams", "parse_kv",
           "build_parser", "train", "main"]

#: Directory of the per-algorithm hyperparameter files.
HYPERPARAMS_DIR = Path(__file__).resolve().parent / "hyperparams"
#: Vectorised-env choices of ``--vec-env``.
VEC_ENVS = ("auto", "batched", "dummy", "subproc")
PACKAGING_ID = "tripod/Packaging-v0"
#: Keys of a hyperparameter entry that are not SB3 constructor arguments.
_META_KEYS = ("n_timesteps", "policy", "n_envs", "normalize", "env_kwargs", "noise_type", "noise_std",
              "env_wrapper")
#: Supported algorithm names (``tqc`` and ``recurrentppo`` need ``sb3-contrib``).
ALGOS = tuple(ALGO_CLASSES)
#: The policy of an algorithm when its entry names none.
_DEFAULT_POLICY = {"recurrentppo": "MlpLstmPolicy"}


@dataclass
class TrainConfig:
    """Everything a training run depends on besides its folder (the command-line options).

    Attributes:
        algo: One of :data:`ALGOS`.
        env_id: Registered gymnasium id.
        env_kwargs: Env arguments, over the YAML entry's ``env_kwargs``.
        hyperparams: Overrides of the YAML entry; a dotted key (``policy_kwargs.net_arch``) sets
            one item of a nested mapping.
        timesteps: Total env steps (``None``: the entry's ``n_timesteps``).
        seed: Seed of the model and of the training envs.
        n_envs: Parallel training envs (``None``: the entry's).
        vec_env: One of :data:`VEC_ENVS`.
        sim_threads: Threads of the batched env's compiled plant.
        device: Torch device.
        threads: Torch intra-op threads.
        verbose: SB3 verbosity.
        tensorboard: TensorBoard log folder or ``None``.
        eval_freq: Evaluate every this many env steps (0: no evaluation).
        eval_episodes: Validation episodes per evaluation, >= 1.
        eval_condition: Condition of the validation episodes (one of
            ``tripod.benchmarking.CONDITIONS``).
        deterministic: Deterministic actions in the evaluations.
    """

    algo: str
    env_id: str = PACKAGING_ID
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    hyperparams: dict[str, Any] = field(default_factory=dict)
    timesteps: int | None = None
    seed: int = 0
    n_envs: int | None = None
    vec_env: str = "auto"
    sim_threads: int = 1
    device: str = "cpu"
    threads: int = 1
    verbose: int = 0
    tensorboard: str | None = None
    eval_freq: int = 0
    eval_episodes: int = 5
    eval_condition: str = "combined"
    deterministic: bool = True

    def validate(self) -> None:
        """Check the fields.

        Raises:
            ValueError: a field out of its range (the message names it and the valid values).
        """
        checks = (
            (self.algo in ALGOS, "algo", f"one of {ALGOS}"),
            (self.vec_env in VEC_ENVS, "vec_env", f"one of {VEC_ENVS}"),
            (self.eval_condition in CONDITIONS, "eval_condition", f"one of {CONDITIONS}"),
            (self.timesteps is None or int(self.timesteps) >= 1, "timesteps", ">= 1 (or None)"),
            (self.n_envs is None or int(self.n_envs) >= 1, "n_envs", ">= 1 (or None)"),
            (int(self.eval_freq) >= 0, "eval_freq", ">= 0 env steps (0: no evaluation)"),
            (int(self.eval_episodes) >= 1, "eval_episodes", ">= 1"),
            (int(self.threads) >= 1 and int(self.sim_threads) >= 1, "threads/sim_threads", ">= 1"),
        )
        for ok, name, valid in checks:
            if not ok:
                raise ValueError(f"{name} must be {valid}, got {getattr(self, name, None)!r}")

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> TrainConfig:
        """A config from a mapping of its fields.

        Raises:
            ValueError: an unknown key (the message lists the fields).
        """
        names = [f.name for f in dataclasses.fields(cls)]
        unknown = sorted(set(data) - set(names))
        if unknown:
            raise ValueError(f"unknown TrainConfig key(s) {unknown}; valid: {names}")
        return cls(**copy.deepcopy(dict(data)))

    def to_argv(self) -> list[str]:
        """The ``agents.train`` options that give this config (without ``--out``)."""
        argv = ["--algo", self.algo, "--env-id", self.env_id, "--seed", str(self.seed)]
        for key in ("timesteps", "n_envs"):
            if getattr(self, key) is not None:
                argv += [f"--{key.replace('_', '-')}", str(getattr(self, key))]
        for key in ("env_kwargs", "hyperparams"):
            if getattr(self, key):
                argv += [f"--{key.replace('_', '-')}",
                         *(f"{k}={_yaml_inline(v)}" for k, v in getattr(self, key).items())]
        argv += ["--vec-env", self.vec_env, "--sim-threads", str(self.sim_threads),
                 "--device", self.device, "--threads", str(self.threads)]
        if self.eval_freq:
            argv += ["--eval-freq", str(self.eval_freq), "--eval-episodes", str(self.eval_episodes),
                     "--eval-condition", self.eval_condition]
        argv.append("--deterministic" if self.deterministic else "--stochastic")
        if self.tensorboard:
            argv += ["--tensorboard", str(self.tensorboard)]
        return argv


@dataclass
class TrainResult:
    """What :func:`train` returns.

    Attributes:
        run_dir: The run folder.
        timesteps: Env steps done.
        wall_clock_s: Training time, s.
        metrics: ``eval_mean_reward`` (last evaluation), ``best_eval_mean_reward``,
            ``eval_tracking_rms_mm`` (last evaluation, mean over its episodes), ``evaluations``
            (count), ``train_mean_reward`` (mean return of the last 100 training episodes);
            ``None`` where there is nothing to measure.
    """

    run_dir: Path
    timesteps: int
    wall_clock_s: float
    metrics: dict[str, Any]


def _yaml_inline(value: Any) -> str:
    """A value as one line of YAML (``parse_kv`` reads it back)."""
    text = yaml.safe_dump(value, default_flow_style=True, width=10**6).strip()
    return text.removesuffix("...").strip()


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


def _apply_overrides(hp: dict[str, Any], overrides: dict[str, Any]) -> None:
    """Set ``overrides`` in ``hp``; a dotted key sets an item of a nested mapping."""
    for key, value in overrides.items():
        *parents, leaf = key.split(".")
        node = hp
        for p in parents:
            if not isinstance(node.get(p), dict):
                node[p] = {}
            node = node[p]
        node[leaf] = copy.deepcopy(value)


def _hyperparams(config: TrainConfig) -> dict[str, Any]:
    """The YAML entry of the algo and env id with the overrides of ``config``; its
    ``env_kwargs`` are the YAML ones updated with ``config.env_kwargs``."""
    hp = load_hyperparams(config.algo, config.env_id)
    _apply_overrides(hp, config.hyperparams)
    if config.timesteps is not None:
        hp["n_timesteps"] = int(config.timesteps)
    if config.n_envs is not None:
        hp["n_envs"] = int(config.n_envs)
    env_kwargs = dict(hp.get("env_kwargs") or {})
    env_kwargs.update(config.env_kwargs)
    hp["env_kwargs"] = env_kwargs
    hp.setdefault("policy", _DEFAULT_POLICY.get(config.algo, "MlpPolicy"))
    return hp


def _resolved_env_kwargs(env_id: str, env_kwargs: dict[str, Any]) -> dict[str, Any]:
    """The env's constructor defaults updated with ``env_kwargs`` (plain YAML types), so that a
    run folder stays exact when a default changes later."""
    spec = gymnasium.spec(env_id)
    entry = spec.entry_point
    if isinstance(entry, str):
        mod, _, name = entry.partition(":")
        entry = getattr(importlib.import_module(mod), name)
    if hasattr(entry, "default_kwargs"):  # the envs of this project: their whole chain
        out = dict(entry.default_kwargs())
    else:
        out = signature_defaults(entry, skip=("render_mode",))
    out.update(spec.kwargs or {})
    out.update(env_kwargs)
    return out


def _batched(config: TrainConfig) -> bool:
    """Whether the run uses the batched env (``--vec-env``; the ids of ``envs.sb3.VECTOR_ENVS``)."""
    if config.vec_env == "batched":
        if config.env_id not in VECTOR_ENVS:
            raise SystemExit(f"--vec-env batched is for the envs {sorted(VECTOR_ENVS)} only")
        if compiled.extension() is None:
            raise SystemExit(f"--vec-env batched: {compiled.unavailable_reason()}")
        return True
    return (config.vec_env == "auto" and config.env_id in VECTOR_ENVS
            and compiled.extension() is not None)


def _make_venv(config: TrainConfig, hp: dict[str, Any], n_envs: int) -> VecEnv:
    """The seeded vectorised envs, wrapped in ``VecNormalize`` when ``hp["normalize"]`` is on."""
    if _batched(config):
        venv = VecMonitor(SB3PackagingVecEnv(n_envs, env_id=config.env_id, seed=config.seed,
                                             threads=config.sim_threads, **hp["env_kwargs"]))
    else:
        vec_cls = SubprocVecEnv if config.vec_env == "subproc" and n_envs > 1 else DummyVecEnv
        venv = make_vec_env(config.env_id, n_envs=n_envs, seed=config.seed,
                            env_kwargs=hp["env_kwargs"], vec_env_cls=vec_cls)
    normalize = hp.get("normalize", False)
    if normalize:
        norm_kwargs = normalize if isinstance(normalize, dict) else {}
        venv = VecNormalize(venv, gamma=float(hp.get("gamma", 0.99)), **norm_kwargs)
    return venv


def _policy_kwargs(raw: dict[str, Any] | None) -> dict[str, Any]:
    kwargs = dict(raw or {})
    if isinstance(kwargs.get("activation_fn"), str):
        kwargs["activation_fn"] = getattr(torch.nn, kwargs["activation_fn"])
    return kwargs


def _make_model(config: TrainConfig, hp: dict[str, Any], venv: VecEnv):
    """The SB3 model of ``config.algo`` on ``venv``: the entry's constructor arguments (the keys
    that are not :data:`_META_KEYS`), its policy kwargs and its action noise."""
    kwargs = {k: v for k, v in hp.items() if k not in _META_KEYS}
    kwargs["policy_kwargs"] = _policy_kwargs(kwargs.get("policy_kwargs"))
    noise = make_action_noise(hp, venv.action_space.shape[0])
    if noise is not None:
        kwargs["action_noise"] = noise
    algo_cls = algo_class(config.algo)
    return algo_cls(hp["policy"], venv, seed=config.seed, device=config.device,
                    verbose=config.verbose, tensorboard_log=config.tensorboard, **kwargs)


def _check_budget(config: TrainConfig, hp: dict[str, Any]) -> None:
    """Warn when the run would make no gradient update or no evaluation."""
    n = int(hp["n_timesteps"])
    params = inspect.signature(algo_class(config.algo).__init__).parameters
    if "learning_starts" in params:
        starts = int(hp.get("learning_starts", params["learning_starts"].default))
        if n < starts:
            warnings.warn(f"--timesteps {n} is below learning_starts = {starts} of {config.algo}: "
                          "no gradient update will happen", UserWarning, stacklevel=3)
    if config.eval_freq > n:
        warnings.warn(f"--eval-freq {config.eval_freq} is above --timesteps {n}: no evaluation "
                      "will happen", UserWarning, stacklevel=3)


def _save_run_description(out: Path, config: TrainConfig, hp: dict[str, Any]) -> None:
    """Write ``config.yml``, ``args.yml`` and ``command.txt`` into the run folder ``out``."""
    resolved = {"algo": config.algo, "env_id": config.env_id, **hp,
                "env_kwargs_resolved": _resolved_env_kwargs(config.env_id, hp["env_kwargs"])}
    with open(out / "config.yml", "w") as f:
        yaml.safe_dump(resolved, f, sort_keys=False)
    with open(out / "args.yml", "w") as f:
        yaml.safe_dump(dataclasses.asdict(config), f, sort_keys=False)
    (out / "command.txt").write_text(shlex.join(
        [".venv/bin/python", "-m", "agents.train", *config.to_argv(), "--out", str(out)]) + "\n")


def _train_info(model, wall: float, n_envs: int, metrics: dict[str, Any]) -> dict[str, Any]:
    """The content of ``train_info.yml``: cost of the run, code and library versions."""
    return {"wall_clock_s": round(wall, 2), "timesteps": int(model.num_timesteps),
            "gradient_updates": int(getattr(model, "_n_updates", 0)),
            "steps_per_s": round(model.num_timesteps / max(wall, 1e-9), 1), "n_envs": n_envs,
            **git_state(), **metrics,
            "torch_threads": torch.get_num_threads(), "python": platform.python_version(),
            "torch": str(torch.__version__), "stable_baselines3": str(stable_baselines3.__version__),
            "gymnasium": str(gymnasium.__version__), "machine": platform.machine(),
            "processor": platform.processor() or platform.machine()}


def _eval_callback(config: TrainConfig, hp: dict[str, Any], venv: VecEnv, out: Path,
                   after_eval: Callable[[dict[str, Any]], None] | None
                   ) -> ValidationEvalCallback | None:
    """The evaluation callback on the validation episodes (``None`` when ``eval_freq`` is 0)."""
    if not config.eval_freq:
        return None
    specs = episodes(config.eval_condition, int(config.eval_episodes), split="validation")
    eval_env = make_eval_env(config.env_id, hp["env_kwargs"], specs, venv)
    n_envs = venv.num_envs
    return ValidationEvalCallback(eval_env, out, eval_freq=max(int(config.eval_freq) // n_envs, 1),
                                  n_eval_episodes=len(specs), deterministic=config.deterministic,
                                  after_eval=after_eval)


def _train_mean_reward(model) -> float | None:
    buf = getattr(model, "ep_info_buffer", None)
    if not buf:
        return None
    return float(sum(ep["r"] for ep in buf) / len(buf))


def train(config: TrainConfig | dict[str, Any], run_dir: str | Path, *, overwrite: bool = False,
          progress: bool = False, after_eval: Callable[[dict[str, Any]], None] | None = None
          ) -> TrainResult:
    """Train per ``config`` and write the run folder ``run_dir`` (see the module docstring).

    Args:
        config: The run (a :class:`TrainConfig` or a mapping of its fields).
        run_dir: The run folder (created; an existing non-empty one is refused).
        overwrite: Replace the run files of an existing folder.
        progress: Show SB3's progress bar.
        after_eval: Called after each evaluation with the metrics so far
            (:meth:`agents.callbacks.ValidationEvalCallback.metrics`).

    Returns:
        The :class:`TrainResult`.

    Raises:
        ValueError: a bad config field.
        KeyError: no hyperparameters for the algo and env id.
        agents.runs.RunFolderExistsError: ``run_dir`` is not empty and ``overwrite`` is false.
        ImportError: ``tqc`` or ``recurrentppo`` without ``sb3-contrib``.
    """
    if isinstance(config, dict):
        config = TrainConfig.from_dict(config)
    config.validate()
    algo_class(config.algo)                     # fail early without sb3-contrib
    out = prepare_run_dir(run_dir, overwrite)
    torch.set_num_threads(max(1, int(config.threads)))
    hp = _hyperparams(config)
    _check_budget(config, hp)
    n_envs = int(hp.get("n_envs", 1))
    venv = _make_venv(config, hp, n_envs)
    model = _make_model(config, hp, venv)
    callback = _eval_callback(config, hp, venv, out, after_eval)
    # What ran, saved before training so that a crashed run still documents itself.
    _save_run_description(out, config, hp)

    t0 = time.perf_counter()
    model.learn(total_timesteps=int(hp["n_timesteps"]), progress_bar=progress, callback=callback,
                tb_log_name=f"{config.algo}_{out.name}")
    wall = time.perf_counter() - t0
    model.save(out / "model.zip")
    if isinstance(venv, VecNormalize):
        venv.save(str(out / "vecnormalize.pkl"))
    metrics = callback.metrics() if callback is not None else {
        "evaluations": 0, "eval_mean_reward": None, "best_eval_mean_reward": None,
        "eval_tracking_rms_mm": None}
    metrics["train_mean_reward"] = _train_mean_reward(model)
    with open(out / "train_info.yml", "w") as f:
        yaml.safe_dump(_train_info(model, wall, n_envs, metrics), f, sort_keys=False)
    venv.close()
    if callback is not None:
        callback.eval_env.close()
    return TrainResult(out, int(model.num_timesteps), wall, metrics)


def build_parser() -> argparse.ArgumentParser:
    """The command-line parser of :func:`main`."""
    p = argparse.ArgumentParser(prog="python -m agents.train", description=__doc__.split("\n")[0])
    p.add_argument("--algo", choices=ALGOS, required=True,
                   help="RL algorithm (tqc, recurrentppo: sb3-contrib)")
    p.add_argument("--env-id", default=PACKAGING_ID, help="registered gymnasium id")
    p.add_argument("--env-kwargs", nargs="*", default=[], metavar="KEY=VALUE",
                   help="env keyword arguments (override the YAML env_kwargs; values are YAML)")
    p.add_argument("--hyperparams", nargs="*", default=[], metavar="KEY=VALUE",
                   help="hyperparameter overrides (values are YAML; a dotted key such as "
                        "policy_kwargs.net_arch sets one nested item)")
    p.add_argument("--timesteps", type=int, default=None, help="total env steps (default: YAML)")
    p.add_argument("--seed", type=int, default=0, help="seed of the model and of the envs")
    p.add_argument("--n-envs", type=int, default=None, help="parallel envs (default: YAML)")
    p.add_argument("--vec-env", choices=VEC_ENVS, default="auto",
                   help="vectorised env: 'batched' (envs.sb3, all envs in one compiled call; "
                   "the ids of envs.sb3.VECTOR_ENVS), 'dummy', 'subproc'; 'auto' (default): "
                   "batched when the env has one and the compiled plant is available")
    p.add_argument("--sim-threads", type=int, default=1,
                   help="threads of the batched env's compiled plant")
    p.add_argument("--out", type=Path, default=None,
                   help="run folder (default: <log-folder>/<algo>/<env id>_<n>, auto-numbered); "
                        "refused when it exists and is not empty, unless --overwrite")
    p.add_argument("--log-folder", type=Path, default=DEFAULT_LOG_FOLDER,
                   help="parent of the auto-numbered run folders (default: runs)")
    p.add_argument("--overwrite", action="store_true",
                   help="reuse a non-empty --out folder (its run files are replaced)")
    p.add_argument("--eval-freq", type=int, default=0,
                   help="evaluate on the validation episodes every N env steps (0: never)")
    p.add_argument("--eval-episodes", type=int, default=5, help="validation episodes per evaluation")
    p.add_argument("--eval-condition", choices=CONDITIONS, default="combined",
                   help="condition of the validation episodes")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--deterministic", dest="deterministic", action="store_true", default=True,
                      help="deterministic actions in the evaluations (default)")
    mode.add_argument("--stochastic", dest="deterministic", action="store_false",
                      help="sampled actions in the evaluations")
    p.add_argument("--tensorboard", type=Path, default=None, help="TensorBoard log dir (optional)")
    p.add_argument("--no-progress", action="store_true", help="hide SB3's progress bar")
    p.add_argument("--device", default="cpu", help="torch device")
    p.add_argument("--threads", type=int, default=1, help="torch intra-op threads")
    p.add_argument("--verbose", type=int, default=0, help="SB3 verbosity")
    return p


def config_from_args(args: argparse.Namespace) -> TrainConfig:
    """The :class:`TrainConfig` of parsed command-line arguments."""
    return TrainConfig(
        algo=args.algo, env_id=args.env_id, env_kwargs=parse_kv(args.env_kwargs),
        hyperparams=parse_kv(args.hyperparams), timesteps=args.timesteps, seed=args.seed,
        n_envs=args.n_envs, vec_env=args.vec_env, sim_threads=args.sim_threads, device=args.device,
        threads=args.threads, verbose=args.verbose,
        tensorboard=str(args.tensorboard) if args.tensorboard else None, eval_freq=args.eval_freq,
        eval_episodes=args.eval_episodes, eval_condition=args.eval_condition,
        deterministic=args.deterministic)


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point (``python -m agents.train``).

    Returns:
        0 on success; 2 (with a message on stderr) for a bad argument, a non-empty ``--out``
        without ``--overwrite`` or a missing ``sb3-contrib``.
    """
    argv = sys.argv[1:] if argv is None else list(argv)
    args = build_parser().parse_args(argv)
    try:
        config = config_from_args(args)
        config.validate()
        algo_class(config.algo)
        if args.out is not None:
            prepare_run_dir(args.out, args.overwrite)  # refuse before building anything
    except (ValueError, RunFolderExistsError, NotADirectoryError, ImportError) as exc:
        print(f"agents.train: error: {exc}", file=sys.stderr)
        return 2
    out = args.out or next_run_dir(args.log_folder, config.algo, config.env_id)
    result = train(config, out, overwrite=args.overwrite, progress=not args.no_progress)
    print(f"saved run to {result.run_dir}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
