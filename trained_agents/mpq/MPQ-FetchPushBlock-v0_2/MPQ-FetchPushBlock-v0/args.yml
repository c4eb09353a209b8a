algo: mpq
env: MPQ/FetchPushBlock-v0
env_kwargs: {}
