batch_size: 16
env_kwargs:
  control_step: 0.04
gamma: 0.9
gradient_steps: 10
horizon: 10
learning_starts: 100
model_env: MPQ/FrankaDrawerOpen-v0
model_env_kwargs:
  dynamics: biased
n_iters: 1
n_samples: 36
n_target_iters: 1
n_timesteps: 20000
noise_cov: 4.0
noise_smoothing: 0.0
planner_kwargs: {}
policy: MlpPolicy
step_size: 0.55
temperature: 0.05
train_freq:
- 1
- episode
