# The paper's Fig. 3 as rl-zoo3 runs: MPQ on BallInCupSparse at each H (run.sh), 100 episodes, an evaluation on 40
# fixed validation starts every 25 episodes (the curves), a test of the final model on 100 other starts (test.json).
MPQ/BallInCupSparse-v0: &ball-in-cup
  n_timesteps: 8000  # 100 episodes of 80 steps
  policy: MlpPolicy
  q_targets: replan  # the paper's targets, as the archived runs (results/archive/fig3_bic100)
  monitor_kwargs: "dict(info_keywords=('is_success',))"
  callback:
    - sb3_mpq.callbacks.FixedStartEvalCallback: {seeds: 40, eval_freq: 2000}
    - sb3_mpq.callbacks.FixedStartTest: {seeds: 100}
    - sb3_mpq.callbacks.ResumableCheckpoint: {save_freq: 400}

# v1: the same tasks, their episodes ended by the registered max_episode_steps
MPQ/BallInCupSparse-v1: *ball-in-cup
