algo: sac
env_id: tripod/Packaging-v0
n_timesteps: 30000
policy: MlpPolicy
n_envs: 1
normalize: false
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
  net_arch:
  - 64
  - 64
env_kwargs_resolved:
  action_mode: residual
  control_dt: 0.01
  physics_dt: 0.001
  residual_scale: 1.0
  tracking_weight: 1.0
  effort_weight: 0.1
  smoothness_weight: 0.1
  termination_penalty: 100.0
  max_tracking_error: 0.05
  randomize_payload: true
  payload_range:
  - 0.0
  - 5.0
  randomize_friction: true
  friction_range:
  - 0.5
  - 1.5
  sensor_noise_std: 0.0001
  width: 480
  height: 480
