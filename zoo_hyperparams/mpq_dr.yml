# MPQ-DR (the paper's case study, Table 2): the Q-function is learned from simulated experience, an env whose
# biased parameters are redrawn at every step (domain randomization), and tested on the true system: rl-zoo3
# evaluates on the env's default kwargs (dynamics "true") because these env_kwargs come from the config file, not
# from --env-kwargs. Everything else is mpq.yml's. The REAL variant is mpq.yml.
#   python -m sb3_mpq.zoo train --algo mpq --env MPQ/BallInCupSparse-v0 -conf zoo_hyperparams/mpq_dr.yml

MPQ/PendulumSwingup-v0:
  env_kwargs:
    dynamics: biased
    resample: step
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
  n_target_iters: 3
  learning_rate: 0.001
  learning_starts: 100
  batch_size: 128
  train_freq: 1
  gradient_steps: 1

MPQ/BallInCupSparse-v0:
  env_kwargs:
    dynamics: biased
    resample: step
  n_timesteps: 28000  # 350 episodes of 80 steps (4 s of 0.05 s), as Table 2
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
  n_target_iters: 3
  learning_rate: 0.001
  learning_starts: 80
  batch_size: 64
  train_freq: [1, "episode"]
  gradient_steps: 20

MPQ/FetchPushBlock-v0:
  env_kwargs:
    dynamics: biased
    resample: step
  n_timesteps: 10000
  policy: MlpPolicy
  model_env_kwargs:
    dynamics: biased
  horizon: 10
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

MPQ/FrankaDrawerOpen-v0:
  env_kwargs:
    dynamics: biased
    resample: step
  n_timesteps: 20000
  policy: MlpPolicy
  model_env_kwargs:
    dynamics: biased
  horizon: 10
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
