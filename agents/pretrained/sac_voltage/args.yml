algo: sac
env_id: tripod/Packaging-v0
env_kwargs:
- action_mode=voltage
hyperparams: []
timesteps: 20000
seed: 0
n_envs: null
vec_env: dummy
out: agents/pretrained/sac_voltage
tensorboard: null
no_progress: true
device: cpu
threads: 1
verbose: 0
