# TQC hyperparameters (sb3-contrib), keyed by env id (RL Baselines3 Zoo layout).
# Those of sac.yml plus TQC's quantile critics (Zoo defaults: 2 critics x 25 quantiles, the 2 top
# quantiles of each dropped). A starting point, not tuned on this task.
tripod/Packaging-v0:
  n_timesteps: 30000
  policy: MlpPolicy
  n_envs: 1
  normalize: false            # the observation is normalised by the env itself
  env_kwargs:
    action_mode: residual
    randomize_payload: true
    randomize_friction: true
    sensor_noise_std: 0.0001
  learning_rate: 0.0003
  buffer_size: 100000
  batch_size: 256
  learning_starts: 1000
  gamma: 0.98
  tau: 0.02
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  top_quantiles_to_drop_per_net: 2
  policy_kwargs:
    net_arch: [64, 64]
    n_critics: 2
    n_quantiles: 25

# tripod/Packaging-v1: as sac.yml's v1 entry, with TQC's quantile critics.
tripod/Packaging-v1:
  n_timesteps: 200000
  policy: MlpPolicy
  n_envs: 8
  normalize: false
  env_kwargs:
    action_mode: residual
    base: dob
  learning_rate: 0.0003
  buffer_size: 200000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.98
  tau: 0.02
  train_freq: 1
  gradient_steps: 2
  ent_coef: auto
  top_quantiles_to_drop_per_net: 2
  policy_kwargs:
    net_arch: [128, 128]
    n_critics: 2
    n_quantiles: 25
