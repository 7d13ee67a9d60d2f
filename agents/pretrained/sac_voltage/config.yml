algo: sac
env_id: tripod/Packaging-v0
n_timesteps: 20000
policy: MlpPolicy
n_envs: 1
normalize: false
env_kwargs:
  action_mode: voltage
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
  net_arch:
  - 64
  - 64
