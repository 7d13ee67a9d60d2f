"""Gymnasium environments of the tripod manipulator.

Importing this package registers:

=========================  ====================================  ==================
Id                         Entry point                           max_episode_steps
=========================  ====================================  ==================
``tripod/Packaging-v0``    :class:`envs.packaging.PackagingEnv`  320 (3.2 s at 10 ms)
``tripod/Packaging-v1``    :class:`envs.packaging_v1.            320
                           PackagingEnvV1`
=========================  ====================================  ==================

v1 (``docs/rl.md``) observes the integral and a short history of the errors and actions,
charges the effort on the policy's action, rides on a selectable base controller and needs the
compiled plant; v0 is kept unchanged for its shipped policies.

``max_episode_steps`` covers the packaging move of the v1 parameters (tau = 3.2 s) at the default
control period of 10 ms. A different ``control_dt`` or ``tau`` needs
``gymnasium.make(..., max_episode_steps=round(tau / control_dt))``.

Example:
    >>> import gymnasium as gym, envs
    >>> env = gym.make("tripod/Packaging-v0", action_mode="residual")
"""

from __future__ import annotations

from gymnasium.envs.registration import register, registry

from envs.packaging import DEFAULT_MAX_EPISODE_STEPS, PackagingEnv
from envs.packaging_v1 import PackagingEnvV1, PackagingV1VectorEnv

__all__ = ["PackagingEnv", "PackagingEnvV1", "PackagingV1VectorEnv", "ENV_IDS",
           "DEFAULT_MAX_EPISODE_STEPS"]

#: Ids registered on import.
ENV_IDS = ("tripod/Packaging-v0", "tripod/Packaging-v1")

if "tripod/Packaging-v0" not in registry:
    register(id="tripod/Packaging-v0", entry_point="envs.packaging:PackagingEnv",
             max_episode_steps=DEFAULT_MAX_EPISODE_STEPS)
if "tripod/Packaging-v1" not in registry:
    register(id="tripod/Packaging-v1", entry_point="envs.packaging_v1:PackagingEnvV1",
             max_episode_steps=DEFAULT_MAX_EPISODE_STEPS)
