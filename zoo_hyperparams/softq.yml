# Soft Q-learning baseline (sb3_mpq.SoftQ: MPQ with horizon 1 and a Polyak target network), on each task's own
# samples, temperature and schedule (its env's mpq_settings). Budgets as mpq.yml.
MPQ/PendulumSwingup-v0: &softq
  n_timesteps: 4000
  policy: MlpPolicy

MPQ/BallInCupSparse-v1:
  <<: *softq
  n_timesteps: 28000  # 350 episodes of 80 steps

MPQ/FetchPushBlock-v0:
  <<: *softq
  n_timesteps: 10000

MPQ/FrankaDrawerOpen-v1:
  <<: *softq
  n_timesteps: 20000
