# Table 2's "nothing learned" row: MPPI at the task's H on the same biased model, tested on the same 100 (50) starts.
MPQ/BallInCupSparse-v0: &test-only
  n_timesteps: 0
  policy: MlpPolicy
  callback:
    - sb3_mpq.callbacks.FixedStartTest: {seeds: 100}

MPQ/FrankaDrawerOpen-v0: &drawer
  <<: *test-only
  callback:
    - sb3_mpq.callbacks.FixedStartTest: {seeds: 50}

# v1: the same tasks, their episodes ended by the registered max_episode_steps
MPQ/BallInCupSparse-v1: *test-only
MPQ/FrankaDrawerOpen-v1: *drawer
