"""Gymnasium environments of the tripod manipulator.

Importing this package registers:

=========================  ====================================  ==================
Id                         Entry point                           max_episode_steps
=========================  ====================================  ==================
``tripod/Packaging-v0``    :class:`envs.packaging.PackagingEnv`  320 (3.2 s at 10 ms)
=========================  ====================================  ==================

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

__all__ = ["PackagingEnv", "ENV_IDS", "DEFAULT_MAX_EPISODE_STEPS"]

#: Ids registered on import.
ENV_IDS = ("tripod/Packaging-v0",)

if "tripod/Packaging-v0" not in registry:
    register(id="tripod/Packaging-v0", entry_point="envs.packaging:PackagingEnv",
             max_episode_steps=DEFAULT_MAX_EPISODE_STEPS)
