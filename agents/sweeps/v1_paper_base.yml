# The residual on the paper's law (tripod/Packaging-v1, base "paper"): SAC, 5 seeds, 2e5 env
# steps, agents/hyperparams/sac.yml otherwise, evaluated as v1_offpolicy.yml.
#   .venv/bin/python -m agents.sweep --config agents/sweeps/v1_paper_base.yml --max-concurrent 2 --cpus-per-trial 1
name: v1_paper_base
env_id: tripod/Packaging-v1
env_kwargs:
  action_mode: residual
  base: paper
algos: [sac]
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
