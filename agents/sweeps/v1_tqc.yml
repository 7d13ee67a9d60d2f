# The TQC learner of docs/rl.md's comparison (sb3-contrib): 5 seeds, 2e5 env steps, the residual
# on the tuned disturbance-observer law (tripod/Packaging-v1, base "dob"), agents/hyperparams/tqc.yml
# (no search: one sample), evaluated every 20 000 steps on 10 validation episodes of the combined
# condition (best model kept). About 1.8x SAC's cost per step (docs/rl.md).
#   .venv/bin/python -m agents.sweep --config agents/sweeps/v1_tqc.yml --max-concurrent 2 --cpus-per-trial 1
name: v1_tqc
env_id: tripod/Packaging-v1
env_kwargs:
  action_mode: residual
  base: dob
algos: [tqc]
seeds: [0, 1, 2, 3, 4]
timesteps: 200000
num_samples: 1
metric: best_eval_mean_reward
mode: max
search_seed: 0
train:
  eval_freq: 20000
  eval_episodes: 10
  eval_condition: combined
search_space: {}
