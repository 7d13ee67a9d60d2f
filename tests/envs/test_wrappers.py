"""The wrappers of :mod:`envs.wrappers`.

* :class:`~envs.wrappers.FixedEpisodes` resets the wrapped env on exactly the given specs, in
  order, cycling; ``rewind`` restarts the cycle; other reset options pass through; the
  caller's ``"episode"`` and an empty list are refused;
* on ``tripod/Packaging-v0`` every reset replays its spec (payload, friction, noise, noise seed).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401  (registers the ids)
from envs.wrappers import FixedEpisodes
from tripod.benchmarking import episodes


class _RecordingEnv(gym.Env):
    """Records the options of every reset."""

    observation_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)

    def __init__(self):
        self.resets: list[dict] = []

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.resets.append(dict(options or {}))
        return np.zeros(1, np.float32), {"inner": True}

    def step(self, action):
        return np.zeros(1, np.float32), 0.0, True, False, {}


def test_fixed_episodes_cycles_through_exactly_the_specs():
    """Reset i passes options={"episode": specs[i % n]}: every spec once per cycle, in order;
    info gets the spec, spec_index its index, and the wrapped env's info is kept."""
    specs = ["a", "b", "c"]
    inner = _RecordingEnv()
    env = FixedEpisodes(inner, specs)
    assert env.spec_index is None
    seen, idx = [], []
    for _ in range(7):
        _, info = env.reset()
        seen.append(info["episode_spec"])
        idx.append(env.spec_index)
        assert info["inner"] is True
    assert seen == ["a", "b", "c", "a", "b", "c", "a"]
    assert idx == [0, 1, 2, 0, 1, 2, 0]
    assert [o["episode"] for o in inner.resets] == seen


def test_fixed_episodes_rewind_options_and_refusals():
    """rewind() makes the next reset use specs[0]; other option keys reach the wrapped env;
    an "episode" option of the caller and an empty spec list raise ValueError."""
    inner = _RecordingEnv()
    env = FixedEpisodes(inner, [1, 2])
    env.reset()
    env.rewind()
    env.reset(seed=3, options={"noise_std": 0.0})
    assert inner.resets[-1] == {"noise_std": 0.0, "episode": 1}
    with pytest.raises(ValueError, match="episode"):
        env.reset(options={"episode": 2})
    with pytest.raises(ValueError, match="at least one"):
        FixedEpisodes(_RecordingEnv(), [])


def test_fixed_episodes_replays_specs_on_packaging_env():
    """On tripod/Packaging-v0 (randomisation on) each reset takes its payload, friction, noise
    and noise seed from the next validation spec, whatever the env would have drawn."""
    specs = episodes("combined", 2, split="validation")
    env = FixedEpisodes(gym.make("tripod/Packaging-v0", randomize_payload=True,
                                 randomize_friction=True), specs)
    for spec in (*specs, specs[0]):
        _, info = env.reset()
        ep = info["episode_options"]
        assert (ep.payload_mass, ep.friction_scale, ep.noise_std, ep.seed) == (
            spec.payload_mass, spec.friction_scale, spec.noise_std, spec.seed)
    env.close()
