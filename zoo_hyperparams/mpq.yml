# MPQ (sb3_mpq.MPQ) for `python -m sb3_mpq.zoo train --algo mpq -conf zoo_hyperparams/mpq.yml`.
# Planner settings are the paper's Table 3 (Bhardwaj et al. 2020); Q-network 2 x 100 tanh, Adam 1e-3.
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
  n_target_iters: 3
  learning_rate: 0.001
  learning_starts: 100
  batch_size: 128
  train_freq: 1
  gradient_steps: 1

# The paper's Table 3 and case-study H = 4; Algorithm 1's schedule: M minibatches of K after every episode.
MPQ/BallInCupSparse-v0:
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

# Table 3 and the case study's H = 10; 100 episodes of 4 s (the paper's Fig. 2 shows MPQ above MPPI H = 64 within 30).
MPQ/FetchPushBlock-v0:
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

# Table 3, H = 10 and 1 target iteration (the paper's appendix); 200 episodes of 4 s, as Table 2.
MPQ/FrankaDrawerOpen-v0:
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
