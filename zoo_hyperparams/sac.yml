# SB3 SAC on the same tasks. It observes the Q-features ("observation": 3, 12, 33 and 39 entries), not the
# simulator state, as MPQ's Q-function does; the same episode budgets.
MPQ/PendulumSwingup-v0:
  n_timesteps: 20000
  policy: MlpPolicy
  learning_starts: 100
  env_wrapper: &q-features
    - gymnasium.wrappers.FilterObservation:
        filter_keys: [observation]
    - gymnasium.wrappers.FlattenObservation

MPQ/BallInCupSparse-v1: &mujoco
  n_timesteps: 28000  # 350 episodes of 80 steps
  policy: MlpPolicy
  learning_starts: 1000
  env_wrapper: *q-features

MPQ/FetchPushBlock-v0:
  <<: *mujoco
  n_timesteps: 10000

MPQ/FrankaDrawerOpen-v1:
  <<: *mujoco
  n_timesteps: 20000
