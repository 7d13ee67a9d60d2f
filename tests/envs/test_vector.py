"""Tests of :mod:`envs.vector` and :mod:`envs.sb3`: the batched env is N single envs, faster.

Sub-env i seeded with ``seed + i`` must do what ``PackagingEnv`` seeded with ``seed + i`` does:
the same draws, the same plant (both compiled), the same controller (compiled; the single env's
is the same call with one row), so observations agree exactly and rewards to round-off of the
vectorised sums (1e-12).
"""

from __future__ import annotations

import time

import numpy as np
import pytest
from stable_baselines3 import PPO

from envs.packaging import PackagingEnv
from envs.sb3 import SB3PackagingVecEnv
from envs.vector import PackagingVectorEnv
from tripod.exceptions import NonFiniteInputError
from tripod.model import compiled as cm
from tripod.sim.batch import max_threads

pytestmark = pytest.mark.skipif(cm.extension() is None,
                                reason=f"compiled plant not built: {cm.unavailable_reason()}")
NOISY = {"randomize_payload": True, "randomize_friction": True, "sensor_noise_std": 1e-4}


@pytest.mark.parametrize("mode", ["residual", "voltage"])
def test_sub_envs_equal_single_envs_through_autoresets(mode):
    """4 sub-envs against 4 single envs for 400 steps of random actions (episodes end on the
    tracking bound or the time limit and restart): identical observations, flags and
    termination reasons; rewards within 1e-12; the reset step (next_step autoreset) gives the
    single env's reset observation with reward 0."""
    n, seed = 4, 21
    kwargs = {"action_mode": mode, **NOISY}
    venv = PackagingVectorEnv(n, **kwargs)
    singles = [PackagingEnv(**kwargs) for _ in range(n)]
    obs, _ = venv.reset(seed=seed)
    sobs = [e.reset(seed=seed + i)[0] for i, e in enumerate(singles)]
    np.testing.assert_array_equal(obs, np.array(sobs))
    rng = np.random.default_rng(0)
    pending = [False] * n
    ended = 0
    for _ in range(400):
        a = rng.uniform(-1.0, 1.0, (n, 3)).astype(np.float32)
        obs, rew, term, trunc, info = venv.step(a)
        for i, e in enumerate(singles):
            if pending[i]:
                so, _ = e.reset()
                np.testing.assert_array_equal(obs[i], so)
                assert rew[i] == 0.0 and not term[i] and not trunc[i]
                pending[i] = False
                continue
            so, sr, ste, _, sinfo = e.step(a[i])
            np.testing.assert_array_equal(obs[i], so)
            assert abs(rew[i] - sr) < 1e-12
            assert term[i] == ste and info["termination"][i] == sinfo["termination"]
            assert trunc[i] == (e._k >= 320)  # the time limit (gym.make's TimeLimit)
            if ste or trunc[i]:
                pending[i] = True
                ended += 1
    assert ended >= 4  # the autoreset path was exercised


def test_same_step_autoreset_keeps_the_final_observation():
    """same_step mode: a finished sub-env's first observation of the next episode is returned,
    its last one is in infos["final_obs"] (masked by infos["_final_obs"])."""
    venv = PackagingVectorEnv(2, action_mode="voltage", autoreset_mode="same_step")
    venv.reset(seed=0)
    a = np.array([[1.0, -1.0, 1.0], [0.0, 0.0, 0.0]])
    for _ in range(100):
        obs, _, term, trunc, info = venv.step(a)
        if term[0]:
            break
    assert term[0] and info["_final_obs"][0] and not info["_final_obs"][1]
    assert obs[0][15] == -1.0  # phase of the new episode's start
    assert info["final_obs"][0][15] > -1.0


def test_truncation_at_the_time_limit():
    """Zero residual (the compensating controller) runs the whole move: truncated at step 320,
    as gymnasium's TimeLimit does for the registered single env."""
    venv = PackagingVectorEnv(3, action_mode="residual")
    venv.reset(seed=1)
    for k in range(320):
        _, _, term, trunc, _ = venv.step(np.zeros((3, 3)))
        assert not term.any()
        assert trunc.all() == (k == 319)


def test_bad_actions_name_the_sub_env():
    venv = PackagingVectorEnv(3, action_mode="voltage")
    venv.reset(seed=0)
    a = np.zeros((3, 3))
    a[1, 2] = np.nan
    with pytest.raises(NonFiniteInputError, match="sub-env 1"):
        venv.step(a)
    a[1, 2] = 1.5
    with pytest.raises(ValueError, match="sub-env 1 is outside the action space"):
        venv.step(a)
    with pytest.raises(ValueError, match=r"shape \(3, 3\)"):
        venv.step(np.zeros((2, 3)))


@pytest.mark.soak
def test_million_step_soak():
    """10^6 random-action env-steps (64 sub-envs, both modes, randomisation and noise on, two
    threads where there are two processors): no exception, every observation finite and in its
    box, and no episode ended by a non-finite state or a loop residual above 1 mm (the plant's
    constraint event); the loop residual of the final states stays below 1e-6 m."""
    threads = min(2, max_threads())
    steps = 0
    t0 = time.perf_counter()
    for mode in ("residual", "voltage"):
        venv = PackagingVectorEnv(64, action_mode=mode, threads=threads, **NOISY)
        venv.reset(seed=5)
        rng = np.random.default_rng(5)
        for _ in range(500_000 // 64 + 1):
            obs, rew, _, _, info = venv.step(rng.uniform(-1.0, 1.0, (64, 3)))
            assert np.isfinite(obs).all() and np.abs(obs).max() <= 10.0
            assert np.isfinite(rew).all()
            reasons = {r for r in info["termination"] if r is not None}
            assert not any(r.startswith(("event: constraint", "event: non_finite", "non-finite"))
                           for r in reasons), reasons
            steps += 64
        phi = np.zeros(10)
        r = venv.plant.rows
        for k in range(64):
            cm.extension().residual(venv.plant.q[k], r.p_tree_full[k], r.p_loops_full[k], phi)
            assert np.abs(phi).max() < 1e-6
    assert steps >= 1_000_000
    print(f"{steps} env-steps in {time.perf_counter() - t0:.1f} s")


def test_sb3_adapter_trains_and_reports_terminal_observations():
    """SB3 runs PPO on the adapter (a few hundred steps), and a finished sub-env's info holds
    its terminal observation and the truncation flag."""
    venv = SB3PackagingVecEnv(4, seed=0, action_mode="voltage")
    model = PPO("MlpPolicy", venv, n_steps=64, batch_size=64, n_epochs=1, seed=0, device="cpu")
    model.learn(256)
    venv.reset()
    done_info = None
    for _ in range(400):
        venv.step_async(np.ones((4, 3)))
        _, _, dones, infos = venv.step_wait()
        if dones.any():
            done_info = infos[int(np.argmax(dones))]
            break
    assert done_info is not None and done_info["terminal_observation"].shape == (19,)
    assert "TimeLimit.truncated" in done_info
