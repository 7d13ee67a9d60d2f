"""Training-time pieces of :mod:`agents.train`: the validation env, its evaluation callback and the
action noise of a hyperparameter entry.

:class:`ValidationEvalCallback` is SB3's ``EvalCallback`` on an env that replays a fixed list of
validation episodes (:func:`make_eval_env`, :class:`envs.wrappers.FixedEpisodes`): it rewinds the
list before every evaluation, so that every evaluation scores the same episodes in the same
order, and it logs, besides SB3's ``evaluations.npz`` arrays, the RMS error of E over each
episode (``tracking_rms_mm``, mm; from the env's ``info["tracking_error"]``, m).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback, EvalCallback
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.noise import ActionNoise, NormalActionNoise, OrnsteinUhlenbeckActionNoise
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv, VecMonitor, VecNormalize

from envs.wrappers import FixedEpisodes

__all__ = ["ValidationEvalCallback", "make_eval_env", "make_action_noise", "NOISE_CLASSES"]

#: The action-noise class of each ``noise_type`` of a hyperparameter entry.
NOISE_CLASSES: dict[str, type] = {"normal": NormalActionNoise,
                                  "ornstein-uhlenbeck": OrnsteinUhlenbeckActionNoise}


def make_action_noise(hp: dict[str, Any], n_actions: int) -> ActionNoise | None:
    """The action noise of an entry's ``noise_type`` and ``noise_std`` (Zoo keys), or ``None``.

    Raises:
        ValueError: unknown ``noise_type``.
    """
    kind = hp.get("noise_type")
    if not kind:
        return None
    if kind not in NOISE_CLASSES:
        raise ValueError(f"noise_type must be one of {tuple(NOISE_CLASSES)}, got {kind!r}")
    sigma = float(hp.get("noise_std", 0.1)) * np.ones(n_actions)
    return NOISE_CLASSES[kind](mean=np.zeros(n_actions), sigma=sigma)


def make_eval_env(env_id: str, env_kwargs: dict[str, Any], specs: Sequence[Any],
                  train_env: VecEnv) -> VecEnv:
    """One env of ``env_id`` that replays ``specs`` in turn, wrapped as ``train_env`` is.

    The wrappers mirror the training env's, as SB3's ``EvalCallback`` wants: ``VecMonitor`` when
    the training env has one (the batched env), ``Monitor`` otherwise, and a non-training
    ``VecNormalize`` (raw rewards; the observation statistics are copied from the training env
    before each evaluation) when the training env normalises.

    Args:
        env_id: Registered gymnasium id.
        env_kwargs: Its arguments.
        specs: The validation episodes (``tripod.benchmarking.EpisodeSpec``).
        train_env: The training env.
    """
    norm = train_env if isinstance(train_env, VecNormalize) else None
    inner = norm.venv if norm is not None else train_env
    vec_monitor = isinstance(inner, VecMonitor)

    def make() -> gymnasium.Env:
        env = FixedEpisodes(gymnasium.make(env_id, **env_kwargs), specs)
        return env if vec_monitor else Monitor(env)

    venv: VecEnv = DummyVecEnv([make])
    if vec_monitor:
        venv = VecMonitor(venv)
    if norm is not None:
        venv = VecNormalize(venv, training=False, norm_obs=norm.norm_obs, norm_reward=False,
                            clip_obs=norm.clip_obs, gamma=norm.gamma, epsilon=norm.epsilon)
    return venv


class _SaveBestNormalization(BaseCallback):
    """On a new best model: save the VecNormalize statistics next to ``best_model.zip``."""

    def __init__(self, path: Path):
        super().__init__()
        self.path = path

    def _on_step(self) -> bool:
        venv = self.model.get_vec_normalize_env()
        if venv is not None:
            venv.save(str(self.path))
        return True


class _AfterEval(BaseCallback):
    """After each evaluation: call ``fn`` with the parent's :meth:`ValidationEvalCallback.metrics`."""

    def __init__(self, fn: Callable[[dict[str, Any]], None]):
        super().__init__()
        self.fn = fn

    def _on_step(self) -> bool:
        self.fn(self.parent.metrics())
        return True


class ValidationEvalCallback(EvalCallback):
    """SB3's ``EvalCallback`` on the fixed validation episodes, logging the tracking error.

    Writes ``evaluations.npz`` (``timesteps``, ``results``, ``ep_lengths`` and
    ``tracking_rms_mm``, each (evaluations, episodes)) and ``best_model.zip`` (with
    ``best_vecnormalize.pkl`` when the training env normalises) into ``run_dir``.

    Args:
        eval_env: From :func:`make_eval_env` (one env; its ``rewind`` is called before each
            evaluation).
        run_dir: The run folder.
        eval_freq: Evaluate every this many callback calls (env steps / training envs).
        n_eval_episodes: Episodes per evaluation (the number of specs).
        deterministic: Deterministic actions.
        after_eval: Called after each evaluation with :meth:`metrics`, or ``None``.
    """

    def __init__(self, eval_env: VecEnv, run_dir: str | Path, *, eval_freq: int,
                 n_eval_episodes: int, deterministic: bool = True,
                 after_eval: Callable[[dict[str, Any]], None] | None = None):
        run_dir = Path(run_dir)
        super().__init__(eval_env, callback_on_new_best=_SaveBestNormalization(
                             run_dir / "best_vecnormalize.pkl"),
                         callback_after_eval=_AfterEval(after_eval) if after_eval else None,
                         n_eval_episodes=n_eval_episodes, eval_freq=eval_freq,
                         log_path=str(run_dir), best_model_save_path=str(run_dir),
                         deterministic=deterministic, verbose=0)
        #: Per evaluation, the RMS error of E over each episode, mm.
        self.evaluations_tracking: list[list[float]] = []
        self._episode_rms: list[float] = []
        self._sq = np.zeros(eval_env.num_envs)
        self._count = np.zeros(eval_env.num_envs, dtype=int)

    def _log_success_callback(self, locals_: dict[str, Any], globals_: dict[str, Any]) -> None:
        super()._log_success_callback(locals_, globals_)
        i, info = locals_["i"], locals_["info"]
        err = info.get("tracking_error")
        if err is not None and math.isfinite(err):
            self._sq[i] += float(err) ** 2
            self._count[i] += 1
        if locals_["done"]:
            n = self._count[i]
            self._episode_rms.append(math.sqrt(self._sq[i] / n) * 1e3 if n else math.nan)
            self._sq[i], self._count[i] = 0.0, 0

    def _on_step(self) -> bool:
        evaluating = self.eval_freq > 0 and self.n_calls % self.eval_freq == 0
        if evaluating:
            self.eval_env.env_method("rewind")
            self._episode_rms = []
            self._sq[:], self._count[:] = 0.0, 0
        cont = super()._on_step()
        if evaluating:
            self.evaluations_tracking.append(list(self._episode_rms))
            np.savez(self.log_path, timesteps=self.evaluations_timesteps,
                     results=self.evaluations_results, ep_lengths=self.evaluations_length,
                     tracking_rms_mm=self.evaluations_tracking)
        return cont

    def metrics(self) -> dict[str, Any]:
        """The evaluation summary: ``evaluations`` (count), ``eval_timesteps`` (of the last),
        ``eval_mean_reward`` (last), ``best_eval_mean_reward``, ``eval_tracking_rms_mm`` (last,
        mean over the episodes); ``None`` before the first evaluation."""
        n = len(self.evaluations_timesteps)
        rms = [x for x in self._episode_rms if math.isfinite(x)]
        return {"evaluations": n,
                "eval_timesteps": int(self.evaluations_timesteps[-1]) if n else None,
                "eval_mean_reward": float(self.last_mean_reward) if n else None,
                "best_eval_mean_reward": float(self.best_mean_reward) if n else None,
                "eval_tracking_rms_mm": float(np.mean(rms)) if n and rms else None}
