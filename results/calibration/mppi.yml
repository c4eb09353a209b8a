# Calibration's planners alone, nothing learned: MPPI on the prior (biased) model and on the true one (run.sh),
# tested on MPQ's starts (mpq.yml).
MPQ/PendulumSwingup-v0:
  n_timesteps: 0
  policy: MlpPolicy
  callback:
    - sb3_mpq.callbacks.FixedStartTest: {seeds: 10}

MPQ/BallInCupSparse-v0: &ball-in-cup
  n_timesteps: 0
  policy: MlpPolicy
  callback:
    - sb3_mpq.callbacks.FixedStartTest: {seeds: 20}

# v1: the same tasks, their episodes ended by the registered max_episode_steps
MPQ/BallInCupSparse-v1: *ball-in-cup
