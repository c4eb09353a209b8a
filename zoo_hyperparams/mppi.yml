# MPPI baseline (sb3_mpq.MPPI: the planner alone, no terminal value, nothing learned). Table 3 settings.
MPQ/PendulumSwingup-v0:
  n_timesteps: 4000
  policy: MlpPolicy
  model_env_kwargs:
    dynamics: biased
  horizon: 8
  n_samples: 24
  noise_cov: 4.0
  temperature: 0.15
  step_size: 0.5
  gamma: 0.9
  n_iters: 1

MPQ/BallInCupSparse-v0:
  n_timesteps: 4000
  policy: MlpPolicy
  model_env_kwargs:
    dynamics: biased
  horizon: 4
  n_samples: 36
  noise_cov: 4.0
  temperature: 0.15
  step_size: 0.55
  planner_kwargs:  # unclipped samples, as the authors' MPPI (docs/RESULTS.md)
    clip_samples: false
  gamma: 0.9

MPQ/FetchPushBlock-v0:
  n_timesteps: 2000
  policy: MlpPolicy
  model_env_kwargs:
    dynamics: biased
  horizon: 10
  n_samples: 36
  noise_cov: 3.0
  temperature: 0.01
  step_size: 0.5
  gamma: 0.9

MPQ/FrankaDrawerOpen-v0:
  n_timesteps: 2000
  policy: MlpPolicy
  model_env_kwargs:
    dynamics: biased
  horizon: 10
  n_samples: 36
  noise_cov: 4.0
  temperature: 0.05
  step_size: 0.55
  gamma: 0.9
