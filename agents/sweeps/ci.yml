# The CI sweep: 2 trials (SAC and TD3, seed 0, one hyperparameter sample) of 300 env steps each on
# tripod/Packaging-v0, each evaluated once on one validation episode. It checks the sweep
# machinery, not the agents: 300 steps learn nothing. Measured: see docs/rl.md.
#   .venv/bin/python -m agents.sweep --config agents/sweeps/ci.yml --storage /tmp/sweeps
name: ci
env_id: tripod/Packaging-v0
env_kwargs:
  action_mode: residual
algos: [sac, td3]
seeds: [0]
timesteps: 300
num_samples: 1
metric: best_eval_mean_reward
mode: max
search_seed: 0
train:
  n_envs: 1
  eval_freq: 300
  eval_episodes: 1
  eval_condition: combined
search_space:
  sac:
    learning_rate: {loguniform: [1.0e-4, 1.0e-3]}
    batch_size: {choice: [32, 64]}
    learning_starts: 100
    buffer_size: 10000
  td3:
    learning_rate: {loguniform: [1.0e-4, 1.0e-3]}
    batch_size: {choice: [32, 64]}
    learning_starts: 100
    buffer_size: 10000
    policy_kwargs: {net_arch: [32, 32]}
