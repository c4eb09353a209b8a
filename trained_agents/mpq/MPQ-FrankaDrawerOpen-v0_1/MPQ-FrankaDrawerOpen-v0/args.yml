algo: mpq
env: MPQ/FrankaDrawerOpen-v0
env_kwargs:
  control_step: 0.04
