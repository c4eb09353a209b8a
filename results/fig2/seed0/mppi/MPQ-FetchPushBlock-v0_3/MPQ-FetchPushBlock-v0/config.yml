!!python/object/apply:collections.OrderedDict
- - - callback
    - - sb3_mpq.callbacks.FixedStartTest:
          seeds: 10
  - - horizon
    - 64
  - - model_env_kwargs
    - model_substeps: 5
  - - n_timesteps
    - 0
  - - policy
    - MlpPolicy
