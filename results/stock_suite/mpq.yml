# The stock suite as rl-zoo3 runs: MPQ on the generic defaults (SB3's per-step schedule) at equal real steps with
# SAC (sac.yml) and MPPI (mppi.yml), 10 test starts a seed (test.json); the first gradient step after one episode's
# steps, as SAC's. The envs are Gymnasium's v5 ones with their uncertain parameters (mpq_envs.stock_tasks).
MPQ/InvertedPendulum-v5:
  n_timesteps: 5000  # 5 episodes of up to 1000 steps
  policy: MlpPolicy
  learning_starts: 1000
  callback:
    - sb3_mpq.callbacks.FixedStartEvalCallback: {seeds: 1, eval_freq: 5000}
    - sb3_mpq.callbacks.FixedStartTest: {seeds: 10}
    - sb3_mpq.callbacks.ResumableCheckpoint: {save_freq: 1000}

MPQ/Reacher-v5:
  n_timesteps: 5000  # 100 episodes of up to 50 steps
  policy: MlpPolicy
  learning_starts: 50
  callback:
    - sb3_mpq.callbacks.FixedStartEvalCallback: {seeds: 1, eval_freq: 5000}
    - sb3_mpq.callbacks.FixedStartTest: {seeds: 10}
    - sb3_mpq.callbacks.ResumableCheckpoint: {save_freq: 1250}

MPQ/Pusher-v5:
  n_timesteps: 10000  # 100 episodes of up to 100 steps
  policy: MlpPolicy
  learning_starts: 100
  callback:
    - sb3_mpq.callbacks.FixedStartEvalCallback: {seeds: 1, eval_freq: 10000}
    - sb3_mpq.callbacks.FixedStartTest: {seeds: 10}
    - sb3_mpq.callbacks.ResumableCheckpoint: {save_freq: 2500}

MPQ/Hopper-v5:
  n_timesteps: 20000  # 20 episodes of up to 1000 steps
  policy: MlpPolicy
  learning_starts: 1000
  callback:
    - sb3_mpq.callbacks.FixedStartEvalCallback: {seeds: 1, eval_freq: 20000}
    - sb3_mpq.callbacks.FixedStartTest: {seeds: 10}
    - sb3_mpq.callbacks.ResumableCheckpoint: {save_freq: 5000}

MPQ/HalfCheetah-v5:
  n_timesteps: 20000  # 20 episodes of up to 1000 steps
  policy: MlpPolicy
  learning_starts: 1000
  callback:
    - sb3_mpq.callbacks.FixedStartEvalCallback: {seeds: 1, eval_freq: 20000}
    - sb3_mpq.callbacks.FixedStartTest: {seeds: 10}
    - sb3_mpq.callbacks.ResumableCheckpoint: {save_freq: 5000}
