# Model calibration as rl-zoo3 runs: MPQ that refits its model's biased parameter ranges after every real episode
# (calibrate_model), on Fig. 2's schedule and evaluations; at the end the MPQ's test (test.json) and the test of MPPI
# alone on the calibrated model (test_calibrated_mppi.json), against MPPI on the prior and on the true model (mppi.yml).
MPQ/PendulumSwingup-v0:
  n_timesteps: 4000  # 20 episodes
  policy: MlpPolicy
  calibrate_model: true
  train_freq: [1, episode]
  gradient_steps: 20
  batch_size: 64
  learning_starts: 200
  callback:
    - sb3_mpq.callbacks.FixedStartEvalCallback: {seeds: 10, eval_freq: 1000}
    - sb3_mpq.callbacks.FixedStartTest: {seeds: 10}
    - sb3_mpq.callbacks.CalibratedPlannerTest: {seeds: 10}
    - sb3_mpq.callbacks.ResumableCheckpoint: {save_freq: 1000}

MPQ/BallInCupSparse-v0: &ball-in-cup
  n_timesteps: 800  # 10 episodes
  policy: MlpPolicy
  calibrate_model: true
  monitor_kwargs: "dict(info_keywords=('is_success',))"
  callback:
    - sb3_mpq.callbacks.FixedStartEvalCallback: {seeds: 10, eval_freq: 400}
    - sb3_mpq.callbacks.FixedStartTest: {seeds: 20}
    - sb3_mpq.callbacks.CalibratedPlannerTest: {seeds: 20}
    - sb3_mpq.callbacks.ResumableCheckpoint: {save_freq: 400}

# v1: the same tasks, their episodes ended by the registered max_episode_steps
MPQ/BallInCupSparse-v1: *ball-in-cup
