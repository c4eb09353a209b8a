# MPQ (sb3_mpq.MPQ) for `python -m sb3_mpq.zoo train --algo mpq` (this file is its default -conf).
# The planner's settings and the training schedule are each task's own, declared once beside it (its env's
# mpq_settings: the paper's Table 3, horizons and Algorithm 1's schedule; sb3_mpq/defaults.py), and read by
# MPQ("MlpPolicy", env_id) alike. Only what the zoo adds is here: the budget.
MPQ/PendulumSwingup-v0: &pendulum
  n_timesteps: 4000
  policy: MlpPolicy

MPQ/BallInCupSparse-v1: &ball-in-cup
  <<: *pendulum
  n_timesteps: 28000  # 350 episodes of 80 steps (4 s of 0.05 s), as Table 2

MPQ/FetchPushBlock-v0:  # 100 episodes of 4 s (the paper's Fig. 2 shows MPQ above MPPI H = 64 within 30)
  <<: *pendulum
  n_timesteps: 10000

MPQ/FrankaDrawerOpen-v1:  # 200 episodes of 4 s, as Table 2
  <<: *pendulum
  n_timesteps: 20000
