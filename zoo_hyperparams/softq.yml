# Soft Q-learning baseline (sb3_mpq.SoftQ: MPQ with horizon 1 and a Polyak target network).
MPQ/PendulumSwingup-v0:
  n_timesteps: 4000
  policy: MlpPolicy
  model_env_kwargs:
    dynamics: biased
  n_samples: 24
  noise_cov: 4.0
  temperature: 0.15
  step_size: 0.5
  gamma: 0.9
  n_target_iters: 3
  learning_rate: 0.001
  learning_starts: 100
  batch_size: 128
  tau: 0.005

# The MuJoCo tasks: Table 3's samples and temperature at H = 1, the MPQ schedule (M minibatches after each episode).
MPQ/BallInCupSparse-v0:
  n_timesteps: 28000  # 350 episodes of 80 steps
  policy: MlpPolicy
  model_env_kwargs:
    dynamics: biased
  n_samples: 36
  noise_cov: 4.0
  temperature: 0.15
  step_size: 0.55
  planner_kwargs:  # unclipped samples, as the authors' MPPI (docs/RESULTS.md)
    clip_samples: false
  gamma: 0.9
  n_target_iters: 3
  learning_rate: 0.001
  learning_starts: 80
  batch_size: 64
  train_freq: [1, "episode"]
  gradient_steps: 20
  tau: 0.005

MPQ/FetchPushBlock-v0:
  n_timesteps: 10000
  policy: MlpPolicy
  model_env_kwargs:
    dynamics: biased
  n_samples: 36
  noise_cov: 3.0
  temperature: 0.01
  step_size: 0.5
  gamma: 0.9
  n_target_iters: 3
  learning_rate: 0.001
  learning_starts: 100
  batch_size: 64
  train_freq: [1, "episode"]
  gradient_steps: 20
  tau: 0.005

MPQ/FrankaDrawerOpen-v0:
  n_timesteps: 20000
  policy: MlpPolicy
  model_env_kwargs:
    dynamics: biased
  n_samples: 36
  noise_cov: 4.0
  temperature: 0.05
  step_size: 0.55
  gamma: 0.9
  n_target_iters: 1
  learning_rate: 0.001
  learning_starts: 100
  batch_size: 64
  train_freq: [1, "episode"]
  gradient_steps: 20
  tau: 0.005
