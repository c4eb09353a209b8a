# Fig. 2's planners alone (sb3_mpq.MPPI, nothing learned): tested on MPQ's test starts (mpq.yml); run.sh sets the
# long horizon and the true model with -params.
MPQ/PendulumSwingup-v0:
  n_timesteps: 0
  policy: MlpPolicy
  callback:
    - sb3_mpq.callbacks.FixedStartTest: {seeds: 10}

MPQ/FetchPushBlock-v0:
  n_timesteps: 0
  policy: MlpPolicy
  model_env_kwargs: {model_substeps: 5}
  callback:
    - sb3_mpq.callbacks.FixedStartTest: {seeds: 10}
