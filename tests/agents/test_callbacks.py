"""The validation evaluation of :mod:`agents.callbacks`.

* every evaluation scores exactly the validation episodes, in order (its returns and tracking
  errors equal a direct replay of the model on each spec), and ``after_eval`` sees the metrics;
* the eval env mirrors the training env's wrappers (Monitor / VecMonitor / a frozen VecNormalize);
* the action noise of a hyperparameter entry.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3 import SAC
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.noise import NormalActionNoise
from stable_baselines3.common.vec_env import DummyVecEnv, VecMonitor, VecNormalize

import envs  # noqa: F401  (registers the ids)
from agents.callbacks import ValidationEvalCallback, make_action_noise, make_eval_env
from envs.wrappers import FixedEpisodes
from tripod.benchmarking import episodes

_ID = "tripod/Packaging-v0"
_KW = {"action_mode": "residual"}


def _replay(model, spec) -> tuple[float, float]:
    """Return and RMS error of E (mm) of the model's deterministic actions on one episode."""
    env = gym.make(_ID, **_KW)
    obs, _ = env.reset(options={"episode": spec})
    ret, sq, n, done = 0.0, 0.0, 0, False
    while not done:
        action, _ = model.predict(obs, deterministic=True)
        obs, r, term, trunc, info = env.step(action)
        ret += float(r)
        if math.isfinite(info["tracking_error"]):
            sq, n = sq + info["tracking_error"] ** 2, n + 1
        done = term or trunc
    env.close()
    return ret, math.sqrt(sq / n) * 1e3


def test_evaluations_score_exactly_the_validation_episodes(tmp_path):
    """Two evaluations of an unchanging policy (no update before learning_starts) give the same
    per-episode returns and RMS errors of E, equal to a replay of the model on each validation
    spec in order; evaluations.npz has SB3's arrays plus tracking_rms_mm, best_model.zip is
    saved, and after_eval gets the running metrics."""
    specs = episodes("combined", 2, split="validation")
    train_env = DummyVecEnv([lambda: Monitor(gym.make(_ID, **_KW))])
    model = SAC("MlpPolicy", train_env, learning_starts=10_000, policy_kwargs={"net_arch": [8]},
                seed=0, device="cpu")
    seen = []
    cb = ValidationEvalCallback(make_eval_env(_ID, _KW, specs, train_env), tmp_path, eval_freq=50,
                                n_eval_episodes=2, after_eval=seen.append)
    model.learn(100, callback=cb)
    ev = np.load(tmp_path / "evaluations.npz")
    assert ev["timesteps"].tolist() == [50, 100]
    assert ev["results"].shape == ev["ep_lengths"].shape == ev["tracking_rms_mm"].shape == (2, 2)
    replay = [_replay(model, s) for s in specs]
    for k in range(2):
        np.testing.assert_allclose(ev["results"][k], [r for r, _ in replay], rtol=1e-5)
        np.testing.assert_allclose(ev["tracking_rms_mm"][k], [e for _, e in replay], rtol=1e-9)
    assert (tmp_path / "best_model.zip").exists()
    assert [m["evaluations"] for m in seen] == [1, 2]
    assert seen[-1]["eval_timesteps"] == 100
    assert seen[-1]["best_eval_mean_reward"] == pytest.approx(np.mean(ev["results"][0]))
    assert seen[-1]["eval_tracking_rms_mm"] == pytest.approx(np.mean(ev["tracking_rms_mm"][1]))
    assert cb.metrics() == seen[-1]


def _inner(venv):
    """The FixedEpisodes and Monitor status of the single env of an eval VecEnv."""
    while not isinstance(venv, DummyVecEnv):
        venv = venv.venv
    env = venv.envs[0]
    return isinstance(env, Monitor), (env.env if isinstance(env, Monitor) else env)


def test_eval_env_mirrors_training_wrappers():
    """Plain training env -> Monitor inside a DummyVecEnv; VecMonitor -> VecMonitor (no
    Monitor); VecNormalize -> a VecNormalize that does not update and returns raw rewards."""
    specs = episodes("payload", 1, split="validation")

    def plain():
        return DummyVecEnv([lambda: Monitor(gym.make(_ID))])

    ev = make_eval_env(_ID, {}, specs, plain())
    monitored, inner = _inner(ev)
    assert isinstance(ev, DummyVecEnv) and monitored and isinstance(inner, FixedEpisodes)
    assert inner.specs == specs
    ev = make_eval_env(_ID, {}, specs, VecMonitor(DummyVecEnv([lambda: gym.make(_ID)])))
    assert isinstance(ev, VecMonitor) and not _inner(ev)[0]
    norm = VecNormalize(plain(), gamma=0.9, clip_obs=5.0)
    ev = make_eval_env(_ID, {}, specs, norm)
    assert isinstance(ev, VecNormalize) and not ev.training and not ev.norm_reward
    assert ev.norm_obs and ev.clip_obs == 5.0 and ev.gamma == 0.9


def test_make_action_noise():
    """normal -> NormalActionNoise of sigma noise_std per action; none -> None; an unknown type
    raises naming the valid ones."""
    noise = make_action_noise({"noise_type": "normal", "noise_std": 0.3}, 3)
    assert isinstance(noise, NormalActionNoise) and np.allclose(noise._sigma, 0.3)
    assert make_action_noise({}, 3) is None
    with pytest.raises(ValueError, match="ornstein-uhlenbeck"):
        make_action_noise({"noise_type": "pink"}, 3)
