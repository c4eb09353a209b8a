# Fig. 2's soft Q-learning: MPQ at H = 1 (sb3_mpq.SoftQ), with MPQ's protocol (mpq.yml).
MPQ/PendulumSwingup-v0:
  n_timesteps: 4000
  policy: MlpPolicy
  train_freq: [1, episode]
  gradient_steps: 20
  batch_size: 64
  learning_starts: 200
  callback:
    - sb3_mpq.callbacks.FixedStartEvalCallback: {seeds: 10, eval_freq: 1000}
    - sb3_mpq.callbacks.FixedStartTest: {seeds: 10}
    - sb3_mpq.callbacks.ResumableCheckpoint: {save_freq: 1000}
