"""Controllers and learned policies behind one interface, scored by one function.

Every entry of the benchmark table is a :class:`Policy`: something that makes a fresh
``tripod.control.Controller`` (``reset(trajectory)``, ``__call__(t, l_meas, dl_meas) ->
Command``) and states its control period. :func:`score_policy` runs it on the episodes of
``tripod.benchmarking.episodes`` (`docs/conventions.md` section 6) with ``tripod.sim.run_episode``
and scores each episode with ``tripod.benchmarking.score``: exactly the simulation and the scoring of
``benchmarks/tracking.py``. A learned policy is wrapped as a controller that builds the env's
observation from the same readings (:meth:`envs.packaging.PackagingEnv.observation_at`) and maps
its action to voltages with the env's own :meth:`~envs.packaging.PackagingEnv.command`.

Example:
    >>> from agents.policies import baseline_policies, score_policy
    >>> row, _ = score_policy(baseline_policies()[0], "nominal", n_episodes=2, seed=0)
"""

from __future__ import annotations

import math
import pickle
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import stable_baselines3 as sb3
import yaml

from envs.packaging import PackagingEnv
from tripod.benchmarking import CONTROLLERS, episodes, make_controller, run_spec
from tripod.benchmarking import aggregate as bench_aggregate
from tripod.control import Command

__all__ = [
    "Policy",
    "ControllerPolicy",
    "LearnedPolicy",
    "PolicyController",
    "baseline_policies",
    "score_policy",
    "aggregate",
    "SPREAD_KEYS",
]

#: Per-episode scores that get mean and spread columns (``<key>_mean``, ``<key>_std``).
SPREAD_KEYS = ("rms_mm", "max_mm", "peak_force_N", "peak_voltage_V")


@dataclass
class Policy:
    """A named controller factory with its control period.

    Attributes:
        name: Row label (``controller`` column).
        control_dt: Control period, s.
        factory: Makes a fresh controller (``reset``/``__call__`` of ``tripod.control.Controller``).
        meta: Free-form description (training cost of a learned policy, ...).
    """

    name: str
    control_dt: float
    factory: Callable[[], Any]
    meta: dict[str, Any] = field(default_factory=dict)

    def make_controller(self):
        """A fresh controller."""
        return self.factory()


def ControllerPolicy(name: str, control_dt: float = 1e-3, label: str | None = None) -> Policy:
    """A controller of ``tripod.benchmarking.make_controller`` (``"compensating-reduced"``,
    ``"compensating-full"``, ``"pd"``, ``"feedforward"``) at period ``control_dt`` (s)."""
    dt = float(control_dt)
    return Policy(label or f"{name}@{dt * 1e3:g}ms", dt,
                  lambda: make_controller(name, control_dt=dt), {"kind": "controller"})


def baseline_policies(control_dts: Sequence[float] = (0.01,), names: Sequence[str] | None = None
                      ) -> list[Policy]:
    """The classical controllers (``tripod.benchmarking.CONTROLLERS``) at each period.

    Args:
        control_dts: Control periods, s (10 ms: the env's period, the fair comparison; 1 ms:
            that of ``benchmarks/tracking.py``).
        names: Controller names (default: all of ``tripod.benchmarking.CONTROLLERS``).
    """
    return [ControllerPolicy(n, dt) for dt in control_dts for n in (names or CONTROLLERS)]


class PolicyController:
    """A trained SB3 model as a ``tripod.control.Controller``.

    Args:
        model: SB3 model (``predict(obs, deterministic=True)``).
        env: The :class:`~envs.packaging.PackagingEnv` it was trained on (never stepped; it
            provides the observation, the action scaling and the residual's base controller).
        obs_normalizer: Callable applied to the observation (VecNormalize statistics) or ``None``.
    """

    def __init__(self, model, env: PackagingEnv, obs_normalizer: Callable | None = None):
        self.model = model
        self.env = env
        self.obs_normalizer = obs_normalizer
        self._prev = np.zeros(3)

    def reset(self, trajectory) -> None:
        """Start an episode (the env's own packaging move is the reference)."""
        self._prev = np.zeros(3)
        if self.env.action_mode == "residual":
            self.env.compensating_controller().reset(self.env.trajectory)

    def __call__(self, t: float, l_meas, dl_meas):
        env = self.env
        k = int(round(t / env.control_dt))
        obs = env.observation_at(k, np.asarray(l_meas, float), np.asarray(dl_meas, float), self._prev)
        if self.obs_normalizer is not None:
            obs = self.obs_normalizer(obs).astype(np.float32)
        action, _ = self.model.predict(obs, deterministic=True)
        action = np.clip(np.asarray(action, float).reshape(3), -1.0, 1.0)
        u, servo = env.command(action, k, np.asarray(l_meas, float), np.asarray(dl_meas, float))
        self._prev = action
        return Command(voltages=u, servo_targets=servo)


def LearnedPolicy(run_dir: str | Path, name: str | None = None) -> Policy:
    """A run folder of :mod:`agents.train` as a :class:`Policy` (model, config, VecNormalize).

    Args:
        run_dir: Folder with ``model.zip`` and ``config.yml`` (``vecnormalize.pkl`` optional).
        name: Row label (default: the folder name).
    """
    run_dir = Path(run_dir)
    with open(run_dir / "config.yml") as f:
        config = yaml.safe_load(f)
    algo = {"ppo": sb3.PPO, "sac": sb3.SAC, "td3": sb3.TD3}[config["algo"]]
    model = algo.load(run_dir / "model.zip", device="cpu")
    given = config.get("env_kwargs_resolved") or config.get("env_kwargs") or {}
    env_kwargs = {k: v for k, v in given.items()
                  if k in ("action_mode", "control_dt", "physics_dt", "residual_scale")}
    normalizer = None
    vn = run_dir / "vecnormalize.pkl"
    if vn.exists():
        with open(vn, "rb") as f:
            stats = pickle.load(f)
        if stats.norm_obs:
            rms, eps, clip = stats.obs_rms, stats.epsilon, stats.clip_obs

            def normalizer(obs, rms=rms, eps=eps, clip=clip):
                return np.clip((obs - rms.mean) / np.sqrt(rms.var + eps), -clip, clip)
    info_path = run_dir / "train_info.yml"
    meta = {"kind": "learned", "algo": config["algo"], "env_kwargs": config.get("env_kwargs"),
            "run_dir": str(run_dir)}
    if info_path.exists():
        with open(info_path) as f:
            meta["train_info"] = yaml.safe_load(f)
    control_dt = float(env_kwargs.get("control_dt", 0.01))

    def factory():
        return PolicyController(model, PackagingEnv(**env_kwargs), normalizer)

    return Policy(name or run_dir.name, control_dt, factory, meta)


def aggregate(name: str, condition: str, per_episode: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """One table row: ``tripod.benchmarking.aggregate`` (the keys of ``ROW_KEYS``: mean RMS and
    maxima over the episodes that did not fail, totals of violations and failures) plus the
    spreads ``<key>_std`` (population standard deviation over the non-failed episodes) and
    ``<key>_mean`` for :data:`SPREAD_KEYS`."""
    row = bench_aggregate(name, condition, per_episode)
    good = [s for s in per_episode if not s["failed"]]
    for key in SPREAD_KEYS:
        vals = np.array([float(s[key]) for s in good])
        row[f"{key}_mean"] = float(vals.mean()) if vals.size else math.nan
        row[f"{key}_std"] = float(vals.std()) if vals.size else math.nan
    return row


def score_policy(policy: Policy, condition: str, n_episodes: int = 20, seed: int = 0,
                 *, plant_kwargs: dict[str, Any] | None = None
                 ) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """Run ``policy`` on the episodes of ``condition`` (`docs/conventions.md` section 6) and score
    them.

    Each episode is ``tripod.benchmarking.run_spec`` (the plant of the spec, ``run_episode``,
    ``score``), exactly as ``benchmarks/tracking.py`` runs its controllers.

    Args:
        policy: The policy (controller or learned).
        condition: One of ``tripod.benchmarking.ALL_CONDITIONS``.
        n_episodes: Episodes (the same specs for every policy, given the seed).
        seed: Seed of ``tripod.benchmarking.episodes``.
        plant_kwargs: Extra :class:`tripod.sim.Plant` arguments (``dt``, ...).

    Returns:
        ``(row, per_episode_scores)``; see :func:`aggregate`.
    """
    per = []
    for spec in episodes(condition, n_episodes, seed):
        _, s = run_spec(spec, policy.make_controller(), control_dt=policy.control_dt,
                        **(plant_kwargs or {}))
        per.append(s)
    return aggregate(policy.name, condition, per), per
