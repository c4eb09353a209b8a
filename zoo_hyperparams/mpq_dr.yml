# MPQ-DR (the paper's case study, Table 2): the Q-function is learned from simulated experience, an env whose
# biased parameters are redrawn at every step (domain randomization), and tested on the true system: rl-zoo3
# evaluates on the env's default kwargs (dynamics "true") because these env_kwargs come from the config file, not
# from --env-kwargs. Budgets as mpq.yml; the rest is the task's own, as for MPQ-REAL (mpq.yml).
#   python -m sb3_mpq.zoo train --algo mpq --env MPQ/BallInCupSparse-v1 -conf zoo_hyperparams/mpq_dr.yml
MPQ/PendulumSwingup-v0: &domain-randomization
  n_timesteps: 4000
  policy: MlpPolicy
  env_kwargs:
    dynamics: biased
    resample: step

MPQ/BallInCupSparse-v1:
  <<: *domain-randomization
  n_timesteps: 28000  # 350 episodes of 80 steps

MPQ/FetchPushBlock-v0:
  <<: *domain-randomization
  n_timesteps: 10000

MPQ/FrankaDrawerOpen-v1:
  <<: *domain-randomization
  n_timesteps: 20000
