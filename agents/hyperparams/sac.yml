# SAC hyperparameters, keyed by env id (RL Baselines3 Zoo layout).
# Keys other than n_timesteps, policy, n_envs, normalize, env_kwargs go to the SB3 constructor.
# policy_kwargs.activation_fn is a torch.nn class name.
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
  policy_kwargs:
    net_arch: [64, 64]

# tripod/Packaging-v1: the residual on the best classical controller of the tuning (base), the
# env's own randomisation (payload, friction, noise including zero). 8 batched sub-envs, two
# gradient steps per 8 transitions (replay ratio 1/4), evaluated on validation episodes. Networks
# of 128 x 128: a 256 x 256 update costs about 16 ms on one core, which put 2e5 steps x 5 seeds
# beyond the 2-core budget (docs/rl.md).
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
  policy_kwargs:
    net_arch: [128, 128]
