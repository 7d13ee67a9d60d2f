# PPO hyperparameters, keyed by env id (RL Baselines3 Zoo layout).
tripod/Packaging-v0:
  n_timesteps: 100000
  policy: MlpPolicy
  n_envs: 2
  normalize:
    norm_obs: true
    norm_reward: true
  env_kwargs:
    action_mode: voltage
    randomize_payload: true
    randomize_friction: true
    sensor_noise_std: 0.0001
  n_steps: 1024
  batch_size: 64
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 0.0003
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs:
    net_arch: [64, 64]
    log_std_init: -1.0

# tripod/Packaging-v1: the residual on the best classical controller (base), 16 batched
# sub-envs, 1e6 steps; the observation carries the error history, so an MLP policy has memory.
tripod/Packaging-v1:
  n_timesteps: 1000000
  policy: MlpPolicy
  n_envs: 16
  normalize:
    norm_obs: true
    norm_reward: true
  env_kwargs:
    action_mode: residual
    base: dob
  n_steps: 320
  batch_size: 256
  n_epochs: 10
  gamma: 0.98
  gae_lambda: 0.95
  learning_rate: 0.0003
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs:
    net_arch: [128, 128]
    log_std_init: -1.0
