# TD3 hyperparameters, keyed by env id (RL Baselines3 Zoo layout).
# noise_type / noise_std build the action noise (normal or ornstein-uhlenbeck), as in the Zoo.
tripod/Packaging-v0:
  n_timesteps: 30000
  policy: MlpPolicy
  n_envs: 1
  normalize: false
  env_kwargs:
    action_mode: voltage
    randomize_payload: true
    randomize_friction: true
    sensor_noise_std: 0.0001
  learning_rate: 0.001
  buffer_size: 100000
  batch_size: 256
  learning_starts: 1000
  gamma: 0.98
  train_freq: 1
  gradient_steps: 1
  noise_type: normal
  noise_std: 0.1
  policy_kwargs:
    net_arch: [64, 64]
