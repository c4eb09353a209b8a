# SB3 SAC on the same task. It observes the Q-features ("observation": [cos, sin, theta_dot]), not the simulator
# state, as MPQ's Q-function does.
MPQ/PendulumSwingup-v0:
  n_timesteps: 20000
  policy: MlpPolicy
  learning_starts: 100
  env_wrapper:
    - gymnasium.wrappers.FilterObservation:
        filter_keys: [observation]
    - gymnasium.wrappers.FlattenObservation

# The MuJoCo tasks: SAC sees the same Q-features as MPQ (12, 33 and 39 entries), the same episode budgets.
MPQ/BallInCupSparse-v0:
  n_timesteps: 28000  # 350 episodes of 80 steps
  policy: MlpPolicy
  learning_starts: 1000
  env_wrapper:
    - gymnasium.wrappers.FilterObservation:
        filter_keys: [observation]
    - gymnasium.wrappers.FlattenObservation

MPQ/FetchPushBlock-v0:
  n_timesteps: 10000
  policy: MlpPolicy
  learning_starts: 1000
  env_wrapper:
    - gymnasium.wrappers.FilterObservation:
        filter_keys: [observation]
    - gymnasium.wrappers.FlattenObservation

MPQ/FrankaDrawerOpen-v0:
  n_timesteps: 20000
  policy: MlpPolicy
  learning_starts: 1000
  env_wrapper:
    - gymnasium.wrappers.FilterObservation:
        filter_keys: [observation]
    - gymnasium.wrappers.FlattenObservation
