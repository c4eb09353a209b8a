# The stock suite's MPPI at MPQ's H on the same biased model, nothing learned, tested on MPQ's starts (mpq.yml).
MPQ/InvertedPendulum-v5: &test-only
  n_timesteps: 0
  policy: MlpPolicy
  callback:
    - sb3_mpq.callbacks.FixedStartTest: {seeds: 10}

MPQ/Reacher-v5: *test-only
MPQ/Pusher-v5: *test-only
MPQ/Hopper-v5: *test-only
MPQ/HalfCheetah-v5: *test-only
