algo: ppo
env_id: tripod/Packaging-v1
n_timesteps: 1000000
policy: MlpPolicy
n_envs: 16
normalize:
  norm_obs: true
  norm_reward: true
env_kwargs:
  action_mode: residual
  base: dob
n_steps: 320
batch_size: 256
n_epochs: 10
gamma: 0.98
gae_lambda: 0.95
learning_rate: 0.0003
clip_range: 0.2
ent_coef: 0.0
policy_kwargs:
  net_arch:
  - 128
  - 128
  log_std_init: -1.0
env_kwargs_resolved:
  width: 480
  height: 480
  action_mode: residual
  base: dob
