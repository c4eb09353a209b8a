!!python/object/apply:collections.OrderedDict
- - - callback
    - - sb3_mpq.callbacks.FixedStartEvalCallback:
          eval_freq: 5000
          seeds: 1
      - sb3_mpq.callbacks.FixedStartTest:
          seeds: 10
      - sb3_mpq.callbacks.ResumableCheckpoint:
          save_freq: 1000
  - - env_wrapper
    - - gymnasium.wrappers.FilterObservation:
          filter_keys:
          - observation
      - gymnasium.wrappers.FlattenObservation
  - - learning_starts
    - 1000
  - - n_timesteps
    - 5000
  - - policy
    - MlpPolicy
