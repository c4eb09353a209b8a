# The stock suite's SAC (SB3's defaults) on the Q-features, MPQ's protocol (mpq.yml).
MPQ/InvertedPendulum-v5:
  n_timesteps: 5000
  policy: MlpPolicy
  learning_starts: 1000
  env_wrapper: &q-features
    - gymnasium.wrappers.FilterObservation:
        filter_keys: [observation]
    - gymnasium.wrappers.FlattenObservation
  callback:
    - sb3_mpq.callbacks.FixedStartEvalCallback: {seeds: 1, eval_freq: 5000}
    - sb3_mpq.callbacks.FixedStartTest: {seeds: 10}
    - sb3_mpq.callbacks.ResumableCheckpoint: {save_freq: 1000}

MPQ/Reacher-v5:
  n_timesteps: 5000
  policy: MlpPolicy
  learning_starts: 50
  env_wrapper: *q-features
  callback:
    - sb3_mpq.callbacks.FixedStartEvalCallback: {seeds: 1, eval_freq: 5000}
    - sb3_mpq.callbacks.FixedStartTest: {seeds: 10}
    - sb3_mpq.callbacks.ResumableCheckpoint: {save_freq: 1250}

MPQ/Pusher-v5:
  n_timesteps: 10000
  policy: MlpPolicy
  learning_starts: 100
  env_wrapper: *q-features
  callback:
    - sb3_mpq.callbacks.FixedStartEvalCallback: {seeds: 1, eval_freq: 10000}
    - sb3_mpq.callbacks.FixedStartTest: {seeds: 10}
    - sb3_mpq.callbacks.ResumableCheckpoint: {save_freq: 2500}

MPQ/Hopper-v5:
  n_timesteps: 20000
  policy: MlpPolicy
  learning_starts: 1000
  env_wrapper: *q-features
  callback:
    - sb3_mpq.callbacks.FixedStartEvalCallback: {seeds: 1, eval_freq: 20000}
    - sb3_mpq.callbacks.FixedStartTest: {seeds: 10}
    - sb3_mpq.callbacks.ResumableCheckpoint: {save_freq: 5000}

MPQ/HalfCheetah-v5:
  n_timesteps: 20000
  policy: MlpPolicy
  learning_starts: 1000
  env_wrapper: *q-features
  callback:
    - sb3_mpq.callbacks.FixedStartEvalCallback: {seeds: 1, eval_freq: 20000}
    - sb3_mpq.callbacks.FixedStartTest: {seeds: 10}
    - sb3_mpq.callbacks.ResumableCheckpoint: {save_freq: 5000}
