batch_size: 64
env_kwargs: {}
gamma: 0.9
gradient_steps: 8
horizon: 10
learning_starts: 100
model_env: MPQ/FetchPushBlock-v0
model_env_kwargs:
  dynamics: biased
  model_substeps: 5
n_epochs: 4
n_iters: 1
n_samples: 36
n_target_iters: 3
n_timesteps: 3000
noise_cov: 3.0
noise_smoothing: 0.0
planner_kwargs: {}
policy: MlpPolicy
step_size: 0.5
temperature: 0.01
train_freq:
- 1
- episode
