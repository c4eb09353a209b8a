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
