# SAC against TQC on the residual packaging task, payload, friction and noise randomised (the
# hyperparameter files' env_kwargs): 8 hyperparameter samples x 2 algorithms x 3 seeds = 48
# trials of 30 000 env steps, each evaluated every 5 000 steps on 10 validation episodes of the
# combined condition. At about 6 min per trial on one core (docs/rl.md) that is about 5 h of one
# core: run it on a cluster (--address) or with --max-concurrent on a larger machine.
#   .venv/bin/python -m agents.sweep --config agents/sweeps/packaging_sac_tqc.yml --max-concurrent 8
#   .venv/bin/python -m agents.curves runs/sweeps/packaging_sac_tqc/runs --group-by learning_rate --out sac_tqc.png
name: packaging_sac_tqc
env_id: tripod/Packaging-v0
env_kwargs:
  action_mode: residual
algos: [sac, tqc]
seeds: [0, 1, 2]
timesteps: 30000
num_samples: 8
metric: best_eval_mean_reward
mode: max
search_seed: 0
train:
  n_envs: 1
  eval_freq: 5000
  eval_episodes: 10
  eval_condition: combined
search_space:
  sac:
    learning_rate: {loguniform: [1.0e-4, 1.0e-3]}
    batch_size: {choice: [64, 256]}
    gamma: {choice: [0.98, 0.99]}
    tau: {choice: [0.005, 0.02]}
    policy_kwargs.net_arch: {choice: [[64, 64], [256, 256]]}
    learning_starts: 1000
  tqc:
    learning_rate: {loguniform: [1.0e-4, 1.0e-3]}
    batch_size: {choice: [64, 256]}
    gamma: {choice: [0.98, 0.99]}
    tau: {choice: [0.005, 0.02]}
    policy_kwargs.net_arch: {choice: [[64, 64], [256, 256]]}
    top_quantiles_to_drop_per_net: {choice: [0, 2, 5]}
    learning_starts: 1000
