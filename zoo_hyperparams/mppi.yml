# MPPI baseline (sb3_mpq.MPPI: the planner alone, no terminal value, nothing learned), on each task's own planner
# settings (its env's mpq_settings); a longer horizon or the true model as -params, e.g.
#   -params horizon:32 "model_env_kwargs:{'dynamics': 'true'}"
MPQ/PendulumSwingup-v0: &mppi
  n_timesteps: 4000
  policy: MlpPolicy

MPQ/BallInCupSparse-v1:
  <<: *mppi

MPQ/FetchPushBlock-v0:
  <<: *mppi
  n_timesteps: 2000

MPQ/FrankaDrawerOpen-v1:
  <<: *mppi
  n_timesteps: 2000
