!!python/object/apply:collections.OrderedDict
- - - callback
    - - sb3_mpq.callbacks.FixedStartEvalCallback:
          eval_freq: 500
          seeds: 5
      - sb3_mpq.callbacks.FixedStartTest:
          seeds: 10
      - sb3_mpq.callbacks.ResumableCheckpoint:
          save_freq: 500
  - - gradient_steps
    - 8
  - - model_env_kwargs
    - model_substeps: 5
  - - monitor_kwargs
    - dict(info_keywords=('is_success',))
  - - n_timesteps
    - 3000
  - - policy
    - MlpPolicy
  - - q_targets
    - replan
