!!python/object/apply:collections.OrderedDict
- - - batch_size
    - 16
  - - callback
    - - sb3_mpq.callbacks.FixedStartEvalCallback:
          eval_freq: 2500
          seeds: 5
      - sb3_mpq.callbacks.FixedStartTest:
          seeds: 50
      - sb3_mpq.callbacks.ResumableCheckpoint:
          save_freq: 500
  - - gradient_steps
    - 10
  - - monitor_kwargs
    - dict(info_keywords=('is_success',))
  - - n_timesteps
    - 20000
  - - policy
    - MlpPolicy
  - - q_targets
    - replan
