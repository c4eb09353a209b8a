# The paper's Table 2 as rl-zoo3 runs of MPQ (MPQ-REAL; MPQ-DR with the env kwargs, run.sh): the paper's episodes,
# an evaluation on 40 fixed validation starts every 50 episodes (the best model kept), a test of the final model on
# 100 other starts (test.json), resumable checkpoints. The planner and Algorithm 1's schedule are the task's own.
MPQ/BallInCupSparse-v0: &ball-in-cup
  n_timesteps: 28000  # 350 episodes of 80 steps
  policy: MlpPolicy
  monitor_kwargs: "dict(info_keywords=('is_success',))"  # each training episode's success, in its monitor file
  callback:
    - sb3_mpq.callbacks.FixedStartEvalCallback: {seeds: 40, eval_freq: 4000}
    - sb3_mpq.callbacks.FixedStartTest: {seeds: 100}
    - sb3_mpq.callbacks.ResumableCheckpoint: {save_freq: 400}

MPQ/FrankaDrawerOpen-v0: &drawer
  n_timesteps: 20000  # 200 episodes of 100 steps
  policy: MlpPolicy
  q_targets: replan  # the paper's targets, as the archived runs (results/archive/t2_franka200)
  gradient_steps: 10
  batch_size: 16
  monitor_kwargs: "dict(info_keywords=('is_success',))"  # each training episode's success, in its monitor file
  callback:
    - sb3_mpq.callbacks.FixedStartEvalCallback: {seeds: 5, eval_freq: 2500}
    - sb3_mpq.callbacks.FixedStartTest: {seeds: 50}
    - sb3_mpq.callbacks.ResumableCheckpoint: {save_freq: 500}

# v1: the same tasks, their episodes ended by the registered max_episode_steps
MPQ/BallInCupSparse-v1: *ball-in-cup
MPQ/FrankaDrawerOpen-v1: *drawer
