# The paper's Fig. 2 as rl-zoo3 runs of MPQ at the task's short H on the biased model: Algorithm 1's schedule
# (M minibatches of K after every episode, from the second), an evaluation on fixed validation starts every 5
# episodes (the best model kept), a test of the final model on other starts (test.json), resumable checkpoints.
MPQ/PendulumSwingup-v0:
  n_timesteps: 4000  # 20 episodes of 200 steps
  policy: MlpPolicy
  train_freq: [1, episode]
  gradient_steps: 20
  batch_size: 64
  learning_starts: 200
  callback:
    - sb3_mpq.callbacks.FixedStartEvalCallback: {seeds: 10, eval_freq: 1000}
    - sb3_mpq.callbacks.FixedStartTest: {seeds: 10}
    - sb3_mpq.callbacks.ResumableCheckpoint: {save_freq: 1000}

MPQ/FetchPushBlock-v0:
  n_timesteps: 3000  # 30 episodes of 100 steps, the paper's target budget
  policy: MlpPolicy
  q_targets: replan  # the paper's targets, as the archived runs (results/archive/fig2_fetch_paper)
  gradient_steps: 8
  model_env_kwargs: {model_substeps: 5}  # the planner's model at 5 physics steps a control step, not 20
  monitor_kwargs: "dict(info_keywords=('is_success',))"
  callback:
    - sb3_mpq.callbacks.FixedStartEvalCallback: {seeds: 5, eval_freq: 500}
    - sb3_mpq.callbacks.FixedStartTest: {seeds: 10}
    - sb3_mpq.callbacks.ResumableCheckpoint: {save_freq: 500}
