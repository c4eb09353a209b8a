!!python/object/apply:collections.OrderedDict
- - - callback
    - - sb3_mpq.callbacks.FixedStartTest:
          seeds: 100
  - - n_timesteps
    - 0
  - - policy
    - MlpPolicy
