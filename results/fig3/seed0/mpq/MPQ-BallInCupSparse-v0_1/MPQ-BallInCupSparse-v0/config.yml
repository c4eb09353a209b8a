!!python/object/apply:collections.OrderedDict
- - - callback
    - - sb3_mpq.callbacks.FixedStartEvalCallback:
          eval_freq: 2000
          seeds: 40
      - sb3_mpq.callbacks.FixedStartTest:
          seeds: 100
      - sb3_mpq.callbacks.ResumableCheckpoint:
          save_freq: 400
  - - horizon
    - 4
  - - monitor_kwargs
    - dict(info_keywords=('is_success',))
  - - n_timesteps
    - 8000
  - - policy
    - MlpPolicy
  - - q_targets
    - replan
