batch_size: 64
env_kwargs:
  control_step: 0.05
gamma: 0.9
gradient_steps: 20
horizon: 4
learning_starts: 80
model_env: MPQ/BallInCupSparse-v0
model_env_kwargs:
  dynamics: biased
n_iters: 1
n_samples: 36
n_target_iters: 3
n_timesteps: 28000
noise_cov: 4.0
noise_smoothing: 0.0
planner_kwargs:
  clip_samples: false
policy: MlpPolicy
step_size: 0.55
temperature: 0.15
train_freq:
- 1
- episode
