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
