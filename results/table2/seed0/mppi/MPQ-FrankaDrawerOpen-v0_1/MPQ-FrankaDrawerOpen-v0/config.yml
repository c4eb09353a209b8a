!!python/object/apply:collections.OrderedDict
- - - callback
    - - sb3_mpq.callbacks.FixedStartTest:
          seeds: 50
  - - n_timesteps
    - 0
  - - policy
    - MlpPolicy
