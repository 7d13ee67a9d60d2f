"""Tests of :mod:`envs.packaging_v1` (``tripod/Packaging-v1``): spaces, the base controllers
replay the benchmark's, the v1 observation entries and reward, the noise draws, the single env
equals the vector env it wraps."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import envs
from envs.packaging import PackagingEnv
from envs.packaging_v1 import PackagingEnvV1, PackagingV1VectorEnv, v1_observation_names
from tripod import benchmarking as bm
from tripod.exceptions import ParameterError
from tripod.model import compiled as cm

pytestmark = pytest.mark.skipif(cm.extension() is None,
                                reason=f"compiled plant not built: {cm.unavailable_reason()}")


def test_registered_and_passes_gymnasiums_checker():
    env = gym.make("tripod/Packaging-v1")
    assert env.spec.max_episode_steps == 320
    assert env.observation_space.shape == (46,)
    assert len(v1_observation_names()) == 46 and len(v1_observation_names(0)) == 22
    check_env(env.unwrapped, skip_render_check=True)
    assert "tripod/Packaging-v1" in envs.ENV_IDS


@pytest.mark.parametrize("base,controller", [("integral", "integral"),
                                             ("paper", "compensating-reduced"),
                                             ("adaptive", "adaptive"), ("dob", "dob")])
def test_zero_residual_replays_the_benchmark_controller(base, controller):
    """A zero action is the base controller: the error of E after every step equals that of
    ``run_spec`` with the named benchmark controller on the same (combined, test) episode,
    within 1e-12 m (the batch law equals the Python one to ~1e-14 V; the plants are the same
    compiled physics)."""
    spec = bm.episodes("combined", 1)[0]
    log, _ = bm.run_spec(spec, bm.make_controller(controller, control_dt=0.01), control_dt=0.01,
                         backend="compiled")
    env = PackagingV1VectorEnv(1, base=base)
    env.reset(options={"episodes": [spec]})
    errs = []
    for _ in range(320):
        _, _, term, _, info = env.step(np.zeros((1, 3)))
        errs.append(info["tracking_error"][0])
        assert not term[0]
    np.testing.assert_allclose(errs, log.error_E[1:], rtol=0, atol=1e-12)


def test_observation_carries_integral_history_and_base_voltage():
    """After a few steps of known actions: the history entries are the earlier length errors
    and actions (newest first), the integral is the sum of T e over the steps, the base
    voltage is that of the last step; the effort term is the action's, not the voltage's."""
    env = PackagingV1VectorEnv(1, history=3, randomize_noise=False)
    names = env.observation_names
    obs, _ = env.reset(seed=3)
    e_seen, z = [], np.zeros(3)
    actions = [np.array([[0.5, -0.2, 0.1]]), np.array([[0.0, 0.3, -0.4]]),
               np.array([[0.2, 0.2, 0.2]]), np.array([[-0.1, 0.0, 0.6]])]
    for a in actions:
        e_seen.append(env._e_l()[0].copy())
        obs, _, _, _, info = env.step(a)
        z += 0.01 * env._e_l()[0]
        assert info["reward_effort"][0] == pytest.approx(-0.1 * np.mean(a ** 2))
        assert info["reward_tracking"][0] == pytest.approx(-info["tracking_error"][0] / 1e-3)
    o = obs[0].astype(float)
    col = {n: i for i, n in enumerate(names)}
    for j in (1, 2, 3):
        e = [o[col[f"e_l{i}_k-{j}"]] * 0.005 for i in (1, 2, 3)]
        np.testing.assert_allclose(e, e_seen[-j], rtol=2e-6, atol=1e-9)  # float32
        a = [o[col[f"action{i}_k-{j}"]] for i in (1, 2, 3)]
        np.testing.assert_allclose(a, actions[-j][0], rtol=1e-6)
    np.testing.assert_allclose([o[col[f"z_l{i}"]] * 0.005 for i in (1, 2, 3)], z, rtol=2e-6,
                               atol=1e-12)
    np.testing.assert_allclose([o[col[f"u_base{i}"]] * 24 for i in (1, 2, 3)],
                               env.u_base[0], rtol=2e-6, atol=1e-6)
    assert np.any(env.u_base != 0)


def test_noise_is_randomised_including_zero():
    """400 draws: about a quarter noise-free (binomial 100 +- 8.7: accept 70..130), the others
    spread over (0, 0.1] mm; an explicit episode keeps its noise."""
    env = PackagingV1VectorEnv(400)
    env.reset(seed=0)
    noise = np.array([e.noise_std for e in env.episodes])
    assert 70 <= np.count_nonzero(noise == 0.0) <= 130
    nz = noise[noise > 0]
    assert nz.max() <= 1e-4 and nz.min() < 2e-5 and nz.max() > 9e-5
    spec = bm.episodes("noise", 1)[0]
    env1 = PackagingV1VectorEnv(1)
    env1.reset(options={"episodes": [spec]})
    assert env1.episodes[0].noise_std == spec.noise_std


def test_single_env_is_the_vector_env_with_one_sub_env():
    single = PackagingEnvV1()
    vec = PackagingV1VectorEnv(1)
    o1, _ = single.reset(seed=5)
    o2, _ = vec.reset(seed=5)
    np.testing.assert_array_equal(o1, o2[0])
    rng = np.random.default_rng(0)
    for _ in range(50):
        a = rng.uniform(-1, 1, 3)
        o1, r1, t1, _, _ = single.step(a)
        o2, r2, t2, _, _ = vec.step(a[None])
        np.testing.assert_array_equal(o1, o2[0])
        assert r1 == r2[0] and t1 == t2[0]


def test_bad_arguments_are_refused():
    for kw, match in (({"base": "pid"}, "base"), ({"history": -1}, "history"),
                      ({"noise_range": (0.0, -1.0)}, "noise_range"),
                      ({"zero_noise_probability": 1.5}, "zero_noise_probability"),
                      ({"tracking_scale": 0.0}, "tracking_scale")):
        with pytest.raises(ParameterError, match=match):
            PackagingV1VectorEnv(1, **kw)
    env = PackagingEnvV1()
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(3))


def test_render_rgb_array():
    """The single env draws a frame of the configured size after reset and after a step."""
    env = PackagingEnvV1(render_mode="rgb_array", width=160, height=120)
    env.reset(seed=0)
    f0 = env.render()
    env.step(np.zeros(3))
    f1 = env.render()
    assert f0.shape == f1.shape == (120, 160, 3) and f0.dtype == np.uint8
    assert f0.std() > 0  # not a blank frame
    env.close()


def test_random_residual_soak():
    """64 sub-envs x 640 steps of random full-scale residuals on the compiled integral base
    (autoresets included): every observation finite and in its box, every reward finite, no
    episode ended by a non-finite state or a loop residual above 1 mm."""
    env = PackagingV1VectorEnv(64, base="integral", residual_scale=5.0)
    env.reset(seed=1)
    rng = np.random.default_rng(1)
    ended = 0
    for _ in range(640):
        obs, rew, term, trunc, info = env.step(rng.uniform(-1, 1, (64, 3)))
        assert np.isfinite(obs).all() and np.abs(obs).max() <= 10.0
        assert np.isfinite(rew).all()
        reasons = {r for r in info["termination"] if r is not None}
        assert not any(r.startswith(("event: constraint", "event: non_finite", "non-finite"))
                       for r in reasons), reasons
        ended += int((term | trunc).sum())
    assert ended >= 64  # every sub-env finished at least one episode


@pytest.mark.parametrize("env_id", ["tripod/Packaging-v0", "tripod/Packaging-v1"])
def test_default_kwargs_are_the_defaults(env_id):
    """``default_kwargs()`` (what a run record stores) names every argument through the env's
    chain of constructors with the default each one takes: the env built with them runs the
    same episodes as the env built without (v1: payload and friction drawn; a wrong default of
    either changes the observations)."""
    entry = {"tripod/Packaging-v0": PackagingEnv, "tripod/Packaging-v1": PackagingEnvV1}[env_id]
    kw = entry.default_kwargs()
    if env_id.endswith("v1"):
        assert kw["randomize_payload"] is True and kw["randomize_friction"] is True
        assert {"history", "base", "noise_range", "threads", "control_dt"} <= set(kw)
        assert "max_episode_steps" not in kw and "plant_backend" not in kw
    else:
        assert {"plant_backend", "control_dt", "randomize_payload", "width"} <= set(kw)
    runs = []
    for kwargs in ({}, kw):
        env = gym.make(env_id, **kwargs)
        obs, _ = env.reset(seed=11)
        out = [obs]
        for _ in range(5):
            out.append(env.step(np.full(3, 0.2, dtype=np.float32))[0])
        runs.append(np.array(out))
        env.close()
    np.testing.assert_array_equal(runs[0], runs[1])
