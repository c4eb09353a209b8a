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
