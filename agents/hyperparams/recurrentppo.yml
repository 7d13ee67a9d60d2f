# RecurrentPPO hyperparameters (sb3-contrib), keyed by env id (RL Baselines3 Zoo layout).
# PPO with an LSTM in the actor and the critic: the memory can estimate the payload and friction
# of the episode from the tracking errors seen so far. Residual on the compensating controller,
# as sac.yml. A starting point, not tuned on this task.
tripod/Packaging-v0:
  n_timesteps: 100000
  policy: MlpLstmPolicy
  n_envs: 2
  normalize:
    norm_obs: true
    norm_reward: true
  env_kwargs:
    action_mode: residual
    randomize_payload: true
    randomize_friction: true
    sensor_noise_std: 0.0001
  n_steps: 1024
  batch_size: 128
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 0.0003
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs:
    net_arch: [64, 64]
    log_std_init: -1.0
    lstm_hidden_size: 64
    n_lstm_layers: 1
    enable_critic_lstm: true
