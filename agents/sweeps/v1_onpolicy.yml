# The on-policy learner of docs/rl.md's comparison: PPO (an MLP on the v1 observation, whose error
# and action history is its memory), 5 seeds, 1e6 env steps, the residual on the tuned
# disturbance-observer law, agents/hyperparams/ppo.yml, evaluated every 100 000 steps on 10
# validation episodes of the combined condition.
#   .venv/bin/python -m agents.sweep --config agents/sweeps/v1_onpolicy.yml --max-concurrent 2 --cpus-per-trial 1
name: v1_onpolicy
env_id: tripod/Packaging-v1
env_kwargs:
  action_mode: residual
  base: dob
algos: [ppo]
seeds: [0, 1, 2, 3, 4]
timesteps: 1000000
num_samples: 1
metric: best_eval_mean_reward
mode: max
search_seed: 0
train:
  eval_freq: 100000
  eval_episodes: 10
  eval_condition: combined
search_space: {}
