algo: sac
env_id: tripod/Packaging-v1
n_timesteps: 200000
policy: MlpPolicy
n_envs: 8
normalize: false
env_kwargs:
  action_mode: residual
  base: paper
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
  net_arch:
  - 128
  - 128
env_kwargs_resolved:
  width: 480
  height: 480
  action_mode: residual
  base: paper
