"""A stable-baselines3 ``VecEnv`` over :class:`envs.vector.PackagingVectorEnv`.

SB3 steps its ``VecEnv`` with an automatic reset in the same step (the observation returned for
a finished sub-env is the first one of its next episode, the last one in
``infos[i]["terminal_observation"]``) and reads ``infos[i]["TimeLimit.truncated"]``: this adapter
runs the vector env in ``autoreset_mode="same_step"`` and translates its array infos into SB3's
per-env dicts (only the finished sub-envs carry entries). Everything else (observations,
rewards, the plant and the controller) stays batched.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

from envs.packaging_v1 import PackagingV1VectorEnv
from envs.vector import PackagingVectorEnv

__all__ = ["SB3PackagingVecEnv", "VECTOR_ENVS"]

#: The vector env of each env id.
VECTOR_ENVS = {"tripod/Packaging-v0": PackagingVectorEnv,
               "tripod/Packaging-v1": PackagingV1VectorEnv}


class SB3PackagingVecEnv(VecEnv):
    """``tripod/Packaging-v0`` or ``-v1`` x ``num_envs`` as an SB3 ``VecEnv`` (one compiled call
    per step).

    Args:
        num_envs: Number of sub-envs.
        env_id: One of :data:`VECTOR_ENVS`.
        seed: Seed of the first reset (sub-env i gets ``seed + i``); ``None`` for entropy.
        threads: Threads of the compiled plant and controller.
        **env_kwargs: The arguments of the env (:class:`envs.packaging.PackagingEnv`,
            :class:`envs.packaging_v1.PackagingV1VectorEnv`).

    Raises:
        ValueError: an env id without a vector env.
    """

    def __init__(self, num_envs: int, *, env_id: str = "tripod/Packaging-v0",
                 seed: int | None = None, threads: int = 1, **env_kwargs: Any):
        if env_id not in VECTOR_ENVS:
            raise ValueError(f"env_id must be one of {sorted(VECTOR_ENVS)}, got {env_id!r}")
        self.venv = VECTOR_ENVS[env_id](num_envs, autoreset_mode="same_step", threads=threads,
                                        **env_kwargs)
        super().__init__(num_envs, self.venv.single_observation_space,
                         self.venv.single_action_space)
        self._seed = seed
        self._actions: np.ndarray | None = None

    def reset(self) -> np.ndarray:
        seed, self._seed = self._seed, None
        obs, _ = self.venv.reset(seed=seed)
        return obs

    def seed(self, seed: int | None = None) -> Sequence[None | int]:
        self._seed = seed
        return [None if seed is None else seed + i for i in range(self.num_envs)]

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions, dtype=float).reshape(self.num_envs, 3)

    def step_wait(self):
        obs, rewards, terminated, truncated, info = self.venv.step(self._actions)
        dones = terminated | truncated
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        for i in np.flatnonzero(dones):
            infos[i] = {"terminal_observation": info["final_obs"][i],
                        "TimeLimit.truncated": bool(truncated[i] and not terminated[i]),
                        "termination": info["termination"][i],
                        "tracking_error": float(info["tracking_error"][i])}
        return obs, rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self.venv.close()

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        return [getattr(self.venv.cfg, attr_name) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        raise AttributeError("the batched env has one configuration for all sub-envs; "
                             f"build a new one to change {attr_name!r}")

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs):
        raise AttributeError(f"the batched env has no per-env method {method_name!r}")

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]
