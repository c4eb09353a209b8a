algo: mpq
env: MPQ/BallInCupSparse-v0
env_kwargs:
  control_step: 0.05
