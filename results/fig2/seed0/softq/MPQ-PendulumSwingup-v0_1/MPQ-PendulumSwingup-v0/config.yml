!!python/object/apply:collections.OrderedDict
- - - batch_size
    - 64
  - - callback
    - - sb3_mpq.callbacks.FixedStartEvalCallback:
          eval_freq: 1000
          seeds: 10
      - sb3_mpq.callbacks.FixedStartTest:
          seeds: 10
      - sb3_mpq.callbacks.ResumableCheckpoint:
          save_freq: 1000
  - - gradient_steps
    - 20
  - - learning_starts
    - 200
  - - n_timesteps
    - 4000
  - - policy
    - MlpPolicy
  - - train_freq
    - - 1
      - episode
