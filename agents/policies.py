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
import yaml

from agents.runs import algo_class
from envs.packaging import PackagingEnv
from tripod.benchmarking import (
    CONTROLLERS,
    episodes,
    make_controller,
    run_spec,
    save_episode_log,
)
from tripod.benchmarking import aggregate as bench_aggregate
from tripod.control import Command

__all__ = [
    "Policy",
    "ControllerPolicy",
    "LearnedPolicy",
    "CHECKPOINTS",
    "checkpoint_files",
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


class _Acting:
    """What both policy controllers share: normalise the observation, ask the model (with its
    recurrent state and episode starts), clip the action to [-1, 1]."""

    model: Any
    obs_normalizer: Callable | None
    deterministic: bool

    def _start_episode(self) -> None:
        self._state, self._start = None, np.ones(1, dtype=bool)

    def _act(self, obs: np.ndarray) -> np.ndarray:
        if self.obs_normalizer is not None:
            obs = self.obs_normalizer(obs).astype(np.float32)
        action, self._state = self.model.predict(obs, state=self._state,
                                                 episode_start=self._start,
                                                 deterministic=self.deterministic)
        self._start = np.zeros(1, dtype=bool)
        return np.clip(np.asarray(action, float).reshape(3), -1.0, 1.0)


class PolicyController(_Acting):
    """A trained SB3 model of ``tripod/Packaging-v0`` as a ``tripod.control.Controller``.

    Args:
        model: SB3 model (``predict``; a recurrent one gets its state and episode starts).
        env: The :class:`~envs.packaging.PackagingEnv` it was trained on (never stepped; it
            provides the observation, the action scaling and the residual's base controller).
        obs_normalizer: Callable applied to the observation (VecNormalize statistics) or ``None``.
        deterministic: Use the policy's mode (default) or sample.
    """

    def __init__(self, model, env: PackagingEnv, obs_normalizer: Callable | None = None,
                 deterministic: bool = True):
        self.model = model
        self.env = env
        self.obs_normalizer = obs_normalizer
        self.deterministic = deterministic
        self._prev = np.zeros(3)
        self._start_episode()

    def reset(self, trajectory) -> None:
        """Start an episode (the env's own packaging move is the reference)."""
        self._prev = np.zeros(3)
        self._start_episode()
        if self.env.action_mode == "residual":
            self.env.compensating_controller().reset(self.env.trajectory)

    def __call__(self, t: float, l_meas, dl_meas):
        env = self.env
        k = int(round(t / env.control_dt))
        obs = env.observation_at(k, np.asarray(l_meas, float), np.asarray(dl_meas, float), self._prev)
        action = self._act(obs)
        u, servo = env.command(action, k, np.asarray(l_meas, float), np.asarray(dl_meas, float))
        self._prev = action
        return Command(voltages=u, servo_targets=servo)


class PolicyControllerV1(_Acting):
    """A trained SB3 model of ``tripod/Packaging-v1`` as a ``tripod.control.Controller``.

    It keeps what :class:`envs.packaging_v1.PackagingV1VectorEnv` keeps -- the integral of the
    length error, the error and action history, the base controller's last voltage -- and runs
    the base controller as its Python twin (``tripod.benchmarking.make_controller``:
    ``"compensating-reduced"`` for ``base="paper"``, else the base's name), so that on the same
    readings it computes the env's observation and voltages (``tests/agents/test_policies.py``
    holds the two equal along an episode).

    Args:
        model: SB3 model (``predict``; a recurrent one gets its state and episode starts).
        env_kwargs: The v1 env arguments it was trained with (``base``, ``history``,
            ``residual_scale``, ``action_mode``, ``control_dt``).
        obs_normalizer: Callable applied to the observation (VecNormalize statistics) or ``None``.
        deterministic: Use the policy's mode (default) or sample.
    """

    def __init__(self, model, env_kwargs: dict[str, Any], obs_normalizer: Callable | None = None,
                 deterministic: bool = True):
        from envs.packaging_v1 import PackagingV1VectorEnv  # noqa: PLC0415 -- optional v1

        self.model, self.obs_normalizer, self.deterministic = model, obs_normalizer, deterministic
        kw = {k: v for k, v in env_kwargs.items() if k in _V1_POLICY_KWARGS}
        self.venv = PackagingV1VectorEnv(1, **kw)  # tables, scales, names; never stepped
        cfg = self.venv.cfg
        self.control_dt, self.history = cfg.control_dt, self.venv.history
        self.base = None
        if cfg.action_mode == "residual":
            name = {"paper": "compensating-reduced"}.get(self.venv.base, self.venv.base)
            self.base = make_controller(name, control_dt=cfg.control_dt)
        self.reset(None)

    def reset(self, trajectory) -> None:
        """Start an episode (the env's own packaging move is the reference)."""
        h = self.history
        self.z, self.u_base = np.zeros(3), np.zeros(3)
        self.e_hist, self.a_hist = np.zeros((h, 3)), np.zeros((h, 3))
        self._e_prev: np.ndarray | None = None
        self._prev = np.zeros(3)
        self._start_episode()
        if self.base is not None:
            self.base.reset(self.venv.cfg.trajectory)

    def __call__(self, t: float, l_meas, dl_meas):
        v, cfg = self.venv, self.venv.cfg
        k = int(round(t / self.control_dt))
        l, dl = np.asarray(l_meas, float), np.asarray(dl_meas, float)
        e = cfg._ref["l"][min(k, cfg._ref["l"].shape[0] - 1)] - l
        if self._e_prev is not None:  # bookkeeping of the step just made
            self.z += self.control_dt * e
            if self.history:
                self.e_hist = np.roll(self.e_hist, 1, axis=0)
                self.e_hist[0] = self._e_prev
                self.a_hist = np.roll(self.a_hist, 1, axis=0)
                self.a_hist[0] = self._prev
        v.k[0], v.l_meas[0], v.dl_meas[0], v.prev_action[0] = k, l, dl, self._prev
        v.z[0], v.u_base[0], v.e_hist[0], v.a_hist[0] = self.z, self.u_base, self.e_hist, self.a_hist
        obs = v._obs()
        action = self._act(obs)
        if self.base is None:
            u, servo = cfg.u_max * action, cfg.servo_targets(k)
        else:
            cmd = self.base(t, l, dl)
            self.u_base = np.asarray(cmd.voltages, float)
            u, servo = self.u_base + cfg.residual_scale * action, cmd.servo_targets
        self._e_prev, self._prev = e, action
        return Command(voltages=u, servo_targets=servo)


#: The v1 env arguments a learned policy's controller needs.
_V1_POLICY_KWARGS = ("action_mode", "control_dt", "physics_dt", "residual_scale", "base", "history")


#: Which model of a run folder :func:`LearnedPolicy` loads.
CHECKPOINTS = ("final", "best")


def checkpoint_files(run_dir: str | Path, checkpoint: str = "final") -> tuple[Path, Path]:
    """The model and VecNormalize files of ``checkpoint`` in a run folder (the VecNormalize file
    need not exist): ``"final"``, ``model.zip`` and ``vecnormalize.pkl`` (the best model's files
    when the run has no final model); ``"best"``, ``best_model.zip`` and
    ``best_vecnormalize.pkl`` (``vecnormalize.pkl`` when the run saved no best statistics).

    Raises:
        ValueError: unknown ``checkpoint``.
        FileNotFoundError: ``checkpoint="best"`` and the run has no ``best_model.zip``.
    """
    if checkpoint not in CHECKPOINTS:
        raise ValueError(f"checkpoint must be one of {CHECKPOINTS}, got {checkpoint!r}")
    run_dir = Path(run_dir)
    final, best = run_dir / "model.zip", run_dir / "best_model.zip"
    if checkpoint == "best" and not best.exists():
        raise FileNotFoundError(f"{run_dir} has no best_model.zip (trained without "
                                f"--eval-freq?); use checkpoint='final'")
    if checkpoint == "final" and (final.exists() or not best.exists()):
        return final, run_dir / "vecnormalize.pkl"
    vn = run_dir / "best_vecnormalize.pkl"
    return best, vn if vn.exists() else run_dir / "vecnormalize.pkl"


def LearnedPolicy(run_dir: str | Path, name: str | None = None, *,
                  deterministic: bool = True, checkpoint: str = "final") -> Policy:
    """A run folder of :mod:`agents.train` as a :class:`Policy` (model, config, VecNormalize).

    Args:
        run_dir: Folder with ``model.zip`` (or ``best_model.zip``) and ``config.yml``
            (``vecnormalize.pkl`` optional).
        name: Row label (default: the folder name).
        deterministic: Evaluate the policy's mode (default) or sample its actions.
        checkpoint: ``"final"`` (default): ``model.zip`` and ``vecnormalize.pkl``, the model at
            the end of training (``best_model.zip`` when there is no final one);
            ``"best"``: ``best_model.zip`` and ``best_vecnormalize.pkl`` (when saved), the model
            of the best validation evaluation (the protocol's model selection).

    Raises:
        ValueError: unknown ``checkpoint``.
        FileNotFoundError: ``checkpoint="best"`` and the run has no ``best_model.zip``.
    """
    run_dir = Path(run_dir)
    model_path, vn = checkpoint_files(run_dir, checkpoint)
    with open(run_dir / "config.yml") as f:
        config = yaml.safe_load(f)
    algo = algo_class(config["algo"])
    model = algo.load(model_path, device="cpu")
    given = config.get("env_kwargs_resolved") or config.get("env_kwargs") or {}
    env_id = config.get("env_id", "tripod/Packaging-v0")
    normalizer = None
    if vn.exists():
        with open(vn, "rb") as f:
            stats = pickle.load(f)
        if stats.norm_obs:
            rms, eps, clip = stats.obs_rms, stats.epsilon, stats.clip_obs

            def normalizer(obs, rms=rms, eps=eps, clip=clip):
                return np.clip((obs - rms.mean) / np.sqrt(rms.var + eps), -clip, clip)
    info_path = run_dir / "train_info.yml"
    meta = {"kind": "learned", "algo": config["algo"], "env_id": env_id,
            "env_kwargs": config.get("env_kwargs"), "run_dir": str(run_dir),
            "seed": config.get("seed"), "checkpoint": checkpoint, "model_file": model_path.name}
    if info_path.exists():
        with open(info_path) as f:
            meta["train_info"] = yaml.safe_load(f)
    control_dt = float(given.get("control_dt", 0.01))
    if env_id == "tripod/Packaging-v1":
        def factory():
            return PolicyControllerV1(model, given, normalizer, deterministic)
    else:
        env_kwargs = {k: v for k, v in given.items()
                      if k in ("action_mode", "control_dt", "physics_dt", "residual_scale")}

        def factory():
            return PolicyController(model, PackagingEnv(**env_kwargs), normalizer,
                                    deterministic)

    return Policy(name or run_dir.name, control_dt, factory, meta)


def aggregate(name: str, condition: str, per_episode: Sequence[dict[str, Any]], *,
              control_dt: float = math.nan) -> dict[str, Any]:
    """One table row: ``tripod.benchmarking.aggregate`` (the keys of ``ROW_KEYS``: mean RMS and
    maxima over the episodes that did not fail, totals of violations and failures) plus the
    spreads ``<key>_std`` (population standard deviation over the non-failed episodes) and
    ``<key>_mean`` for :data:`SPREAD_KEYS`."""
    row = bench_aggregate(name, condition, per_episode, control_dt=control_dt)
    good = [s for s in per_episode if not s["failed"]]
    for key in SPREAD_KEYS:
        vals = np.array([float(s[key]) for s in good])
        row[f"{key}_mean"] = float(vals.mean()) if vals.size else math.nan
        row[f"{key}_std"] = float(vals.std()) if vals.size else math.nan
    return row


def score_policy(policy: Policy, condition: str, n_episodes: int = 20, seed: int = 0,
                 *, plant_kwargs: dict[str, Any] | None = None, log_dir=None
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
        log_dir: Folder to save each episode's simulation log in
            (``tripod.benchmarking.save_episode_log``; replayed by ``tripod view --log``).

    Returns:
        ``(row, per_episode_scores)``; see :func:`aggregate`.
    """
    per = []
    for k, spec in enumerate(episodes(condition, n_episodes, seed)):
        log, s = run_spec(spec, policy.make_controller(), control_dt=policy.control_dt,
                          **(plant_kwargs or {}))
        if log_dir is not None:
            save_episode_log(log, log_dir, policy.name, condition, k, spec, policy.control_dt)
        per.append(s)
    return aggregate(policy.name, condition, per, control_dt=policy.control_dt), per
