# Table 2's "nothing learned" row: MPPI at the task's H on the same biased model, tested on the same 100 (50) starts.
MPQ/BallInCupSparse-v0: &test-only
  n_timesteps: 0
  policy: MlpPolicy
  callback:
    - sb3_mpq.callbacks.FixedStartTest: {seeds: 100}

MPQ/FrankaDrawerOpen-v0:
  <<: *test-only
  callback:
    - sb3_mpq.callbacks.FixedStartTest: {seeds: 50}
