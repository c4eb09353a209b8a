# Fig. 2's SAC (SB3's, its own per-step schedule) on the Q-features, with MPQ's evaluation and test (mpq.yml).
MPQ/PendulumSwingup-v0:
  n_timesteps: 4000
  policy: MlpPolicy
  learning_starts: 200
  env_wrapper:
    - gymnasium.wrappers.FilterObservation:
        filter_keys: [observation]
    - gymnasium.wrappers.FlattenObservation
  callback:
    - sb3_mpq.callbacks.FixedStartEvalCallback: {seeds: 10, eval_freq: 1000}
    - sb3_mpq.callbacks.FixedStartTest: {seeds: 10}
    - sb3_mpq.callbacks.ResumableCheckpoint: {save_freq: 1000}
