# The sections of docs/RESULTS.md, in order: the words around the committed result files (docs/make_results.py
# computes every number from the files). machine: a template of the machines below.
machines:
  xeon: "the Xeon box, one core per run"
  amd: "the first EPYC box"
  epyc32: "an EPYC box"
# Defaults of earlier versions, for commands that reproduce old runs today: FetchPushBlock's and FrankaDrawerOpen's
# biased ranges by Table 1's caption (until 2026-12-18), BallInCupSparse's clipped samples (until 01:00 on 2026-12-18),
# FetchPushBlock's planner model with every contact (until 07:00 on 2026-12-18).
earlier_defaults:
  caption_flags: &caption_flags {"env_kwargs": {"bias_convention": "caption"}, "model_env_kwargs": {"bias_convention": "caption"}}
  caption: &caption {"*": *caption_flags}
  clipped: &clipped {"planner_kwargs": {"clip_samples": true}}
  all_contacts: &all_contacts {"model_env_kwargs": {"model_contacts": "all"}}
sections:
  - title: "The demo: PendulumSwingup, MPQ against MPPI"
    text: >-
      `make demo`: MPQ at H = 8 on the biased model (m, l ~ U[0.9, 1.5] per rollout) trained for 4,000 steps (20
      episodes) on the real pendulum, 3 seeds, against MPPI at the same H on the same model and MPPI at H = 32 on the
      true dynamics, on 10 seeded starts: with the default warm-started Q targets and with the paper's re-planned ones,
      the same seeds and starts. MPPI at H = 8 never swings up; MPQ does.
    machine: "an EPYC box (family 23), one core beside a run on the other (warm); the Xeon box, a fresh clone, beside two runs (re-planned)"
    commands: ["make demo"]
    files: ["demo", "demo_replan"]
    file_labels: {"demo": "warm-started targets (the default)", "demo_replan": "re-planned (the paper's)"}
    table: demo
  - title: "PendulumSwingup: MPPI iterations per step, on the demo's seeds and held out"
    text: >-
      The demo (re-planned targets) at 1 MPPI iteration per step and at 2, on its seeds and on seeds and starts never
      used to choose: 2 is better held out, worse on the demo's seeds: 1 stays. `n_epochs` 2 and 4: worse
      ([runs](results/pendulum_epochs/run.log)).
    machine: "the Xeon box (seeds 500-502) and EPYC boxes (0-2), one core per run"
    commands:
      - ".venv/bin/python examples/pendulum_demo.py --timesteps 4000 --seeds 0 1 2 --config '{}' '{\"n_iters\": 2}' --eval-episodes 10 --out runs/pendulum_niters"
      - ".venv/bin/python examples/pendulum_demo.py --timesteps 4000 --seeds 500 501 502 --config '{}' '{\"n_iters\": 2}' --eval-episodes 10 --test-seed 5000 --eval-freq 800 --validation-episodes 5 --out runs/pendulum_heldout"
    files: ["pendulum_niters", "pendulum_heldout"]
    file_labels: {"pendulum_niters": "seeds 0-2, starts 1000-1009", "pendulum_heldout": "seeds 500-502, starts 5000-5009"}
    leave_out: ["MPQ H=8 (biased model), its best validation", "MPQ H=8 (biased model) {\"n_iters\": 2}, its best validation"]
    table: demo
  - title: "PendulumSwingup: Fig. 2, all six agents"
    text: >-
      20 training episodes, 3 seeds, 10 test starts each. The paper's ordering: MPQ at a short H far below MPPI at the
      same H and at H = 64 on the same biased model, near MPPI at H = 64 on the true model; soft Q (H = 1) does not
      learn. SAC's test here sampled its actions; tests now play its mean action.
    machine: "{epyc32}"
    files: ["fig2_pendulum3"]
    figure: pendulum_fig2.png
  - title: "BallInCupSparse: Table 2, MPQ-REAL, MPQ-DR, H = 1 and MPPI"
    text: >-
      MPQ at H = 4, the paper's 350 episodes, 100 test starts a seed, with the paper's re-planned Q targets and with the
      default replayed ones (the same seeds and starts; evaluated every 50 episodes, 400 s a seed against about 2 h);
      MPPI at the same H and model. MPQ-DR (parameters redrawn every step) learns it too, a little below. MPQ at H = 1
      nudges falling balls in. Figure: re-planned.
    machine: "the Xeon box; EPYC boxes for MPQ-DR seed 2 and the replayed runs; one core a run"
    files: ["q_targets/t2_bic", "t2_bic", "t2_bic_h1", "t2_bic_mppi", "bic_zero"]
    file_labels: {"q_targets/t2_bic": "replayed targets", "t2_bic": "re-planned", "t2_bic_h1": "re-planned",
                  "t2_bic_mppi": "nothing learned", "bic_zero": "nothing done"}
    paper: {"mpq H=4": "0.85 (MPQ-REAL, 350 episodes)", "mpq_dr H=4": "0.41 (MPQ-DR, 350 episodes)",
            "mpq H=1": "0.09 (MPQ-REAL, 350 episodes)"}
    figure: ballincup_t2.png
  - title: "BallInCupSparse: Fig. 3, the horizon"
    text: >-
      MPQ at H = 1, 2, 4 and 8 (re-planned targets), 100 episodes, 100 test starts a seed, against MPPI at the same H
      and model; curves: 40 validation starts. The paper: H = 4 best, worse beyond. Here H = 8 learns the swing-up
      sooner than H = 4 and catches sooner in twice the time; H = 1 and 2 keep nothing.
    machine: "an EPYC box, one core per run"
    files: ["fig3_bic100"]
    paper: {"mpq H=4": "the best H (Fig. 3)"}
    figure: ballincup_fig3.png
  - title: "BallInCupSparse: the control step"
    text: >-
      One seed, 100 episodes each, on the 40 validation starts. At 0.02 s a step nothing learns; at 0.05 s MPQ at H = 4
      learns swing-up catches while MPPI at H = 4 and soft Q (H = 1) do not: the three conditions for the default (0.05
      s).
    machine: "{xeon}"
    files: ["bic_timescale/dt0.02", "bic_timescale/dt0.04", "bic_timescale/dt0.05"]
    leave_out: ["mppi H=1"]
    file_labels:
      "bic_timescale/dt0.02": "0.02 s"
      "bic_timescale/dt0.04": "0.04 s"
      "bic_timescale/dt0.05": "0.05 s"
    then: {"*": *clipped}
  - title: "FetchPushBlock: Fig. 2 at the paper's target budget"
    text: >-
      MPQ at H = 10, 30 episodes (8 minibatches an episode), the model at 5 substeps; MPPI at H = 10 and 64, biased and
      true model; the same test starts every seed (4 of 30 begin at the goal). `n_epochs = 4` was chosen on 60
      validation starts, its 30-start test row known ([probe](results/fetch_minibatches_probe/run.log)). Last row: the
      default replayed targets.
    machine: "EPYC boxes, one core a run (30 starts, n_epochs = 4: re-planned family 26, replayed family 23)"
    files: ["fig2_fetch_paper", "fetch_minibatches_probe/ep4_10starts", "fig2_fetch30starts", "fetch_minibatches_probe/ep4_test",
            "q_targets/fetch"]
    file_labels:
      "fig2_fetch_paper": "10 starts"
      "fetch_minibatches_probe/ep4_10starts": "10, n_epochs = 4"
      "fig2_fetch30starts": "30 starts"
      "fetch_minibatches_probe/ep4_test": "30, n_epochs = 4"
      "q_targets/fetch": "30, n_epochs = 4, replayed"
    paper: {"mpq H=10": "above MPPI at H = 64"}
    wall_clock: true
    figure: fetch_fig2.png
  - title: "FetchPushBlock: a cheaper planner model (`model_substeps`, `model_contacts`)"
    text: >-
      MPPI at H = 10 on the true parameters, 10 validation starts, the model at 20, 10 and 5 physics steps per 0.04 s
      env step (the env: 20), colliding with table and block only (the default). Each wins the same starts but one.
    machine: "the Xeon box, one core beside a training run"
    files: ["fetch_contacts/s20_task", "fetch_contacts/s10_task", "fetch_contacts/s5_task"]
    file_labels:
      "fetch_contacts/s20_task": "20 substeps"
      "fetch_contacts/s10_task": "10 substeps"
      "fetch_contacts/s5_task": "5 substeps"
    wall_clock: true
  - title: "FrankaDrawerOpen: Table 2 at H = 10 against MPPI, and at H = 1"
    text: >-
      MPQ-REAL and MPQ-DR at H = 10 (re-planned targets) after the paper's 200 episodes against MPPI at H = 10 on the
      same model, 50 test starts a seed; at H = 1, 100 episodes. MPQ-DR is below MPQ-REAL, as in the paper, by 1.1
      s.e.; MPPI wins more: this drawer is easier than the paper's for a greedy planner
      ([traces](results/t2_franka200/drawer_traces.log)).
    machine: "H = 10: EPYC boxes, one core per run; H = 1: {amd}"
    files: ["t2_franka200", "franka_mppi_h10", "t2_franka_h1"]
    file_labels: {"t2_franka200": "200 episodes", "franka_mppi_h10": "no learning",
                  "t2_franka_h1": "100 episodes, caption convention"}
    paper: {"mpq H=10": "0.53 (MPQ-REAL, 200 episodes)", "mpq_dr H=10": "0.17 (MPQ-DR, 200 episodes)",
            "mpq H=1": "0.0 (MPQ-REAL, 200 episodes)", "mpq_dr H=1": "0.0 (MPQ-DR, 200 episodes)"}
    then: {"t2_franka_h1": *caption_flags}
    reached: true
  - title: "Q targets: replayed, warm-started or re-planned"
    text: >-
      `q_targets` by a rule committed before the runs ([RULE.md](results/q_targets/RULE.md)), validation starts: the
      cheapest scheme within 2 s.e. of re-planning. Replayed samples score as re-planning on BallInCupSparse in a ninth
      of the time. On the pendulum warm ran cheapest beside tests; alone (next section) replay is cheaper. At one Q,
      replayed free energies sit a little above re-planned ones, spread alike.
    machine: "an EPYC box (family 23), one core a run, tests beside"
    commands:
      - "docs/results/q_targets/run.sh pendulum"
      - "for s in replay warm; do docs/results/q_targets/run.sh bic $s 100 101 102; done; docs/results/q_targets/run.sh bic replan 100"
      - ".venv/bin/python docs/results/q_targets/variance.py runs/q_targets/bic_replay/checkpoints/mpq_seed100/model_8000_steps.zip --env MPQ/BallInCupSparse-v0 --repeats 20"
      - ".venv/bin/python docs/results/q_targets/decide.py"
    files: ["q_targets/decision.log"]
    table: log_whole
  - title: "What a real step costs"
    text: >-
      The README's "What it costs": a whole `learn()` per real step on one core, beside a training run on the other
      ([all schemes](results/learn_cost/run.log)). The pendulum and the stock envs train every step (SB3's
      schedule): re-planned targets there cost a planner run per minibatch row each step (their stock rows: 20
      steps). On InvertedPendulum acting costs 10 ms and one gradient step as much again: 2.2x. A default MPQ on
      Hopper-v5 holds 460 MB resident after 20,000 steps, 77 MB of it acting plans
      ([memory.json](results/learn_cost/memory.json), `benchmarks/bench_memory.py --steps 20000`).
    machine: "an EPYC box (family 23, 16 MiB L3), one core, beside a run on the other"
    commands: ["taskset -c 1 .venv/bin/python benchmarks/bench_learn_cost.py --cases pendulum ballincup fetch franka --out docs/results/learn_cost/learn_cost.json",
               "taskset -c 1 .venv/bin/python benchmarks/bench_learn_cost.py --cases invpend hopper --target-steps 20 --out docs/results/learn_cost/learn_cost_stock.json"]
    files: ["learn_cost/learn_cost.json", "learn_cost/learn_cost_stock.json"]
    table: learn_cost_readme
  - title: "Planner speed on MuJoCo: the planner against raw `mujoco.rollout`"
    text: >-
      `make bench`: the planner's physics steps per second against `mujoco.rollout` alone on the same batch.
      BallInCupSparse's single planning call misses the 80 % aim: its 288 physics steps cost less than the numpy around.
    machine: "{epyc32}"
    commands: ["make bench"]
    table: bench
  - title: "Your own MuJoCo model: examples/custom_mujoco_task.py"
    text: >-
      The recipe's MJCF pendulum with a biased mass and damping: the model at true parameters reproduces the env, then
      MPQ at H = 8 trains for 4,000 steps against MPPI at the same H, 3 seeds, 5 starts.
    machine: "{epyc32}"
    commands: [".venv/bin/python examples/custom_mujoco_task.py --seeds 0 1 2"]
    files: ["custom_mujoco_task/seeds012.log"]
    table: log
  - title: "The stock suite: MPQ on a biased model against SAC"
    text: >-
      Five stock v5 envs (`mpq_envs.stock_tasks`: two or three masses, dampings or frictions each, the model's drawn
      from 0.65-1.35x the truth per rollout). MPQ at the generic defaults (H = 10, 32 samples, replayed targets, a
      minibatch of 128 every step: [the schedule's rule](results/stock_suite/RULE.md)) learns on the true env; SAC
      at SB3's defaults (rl-zoo3 tunes only `learning_starts` for these envs, to 10,000 of 1e6 steps; here both
      learners start after one episode); MPPI at H = 10 on MPQ's model. Equal real steps, 3 seeds, test starts
      2000-2009; gains over SAC paired by seed and start. MPQ beats SAC on four. On Pusher the object hardly moves
      (8 cm once, by MPQ; 2 cm at most otherwise): SAC is 4.0 higher. On Hopper both lunge 1.5 m and fall, MPQ later: neither hops yet
      ([traces](results/stock_suite/traces.log)).
    machine: "an EPYC box (family 23), two runs at once, one core each, beside development work (s per seed: with a test run or a benchmark beside them)"
    commands: ["sh docs/results/stock_suite/run.sh runs/stock_suite",
               ".venv/bin/python docs/results/stock_suite/traces.py runs/stock_suite"]
    table: stock
    figure: stock_suite.png
  - title: "Calibrating the biased model online"
    text: >-
      MPQ with `calibrate_model=True` (re-planned targets) for 10 real episodes (the pendulum: 20); MPPI at the task's
      H on each model. It finds all but the string's stiffness and the block's mass and frictions (each range: the
      result files). Last table: against MPQ without (Fig. 2 or Table 2 runs), paired by seed and start.
    machine: "EPYC boxes, beside one other run (Fetch at 30: seed 2 alone on both cores)"
    files: ["cal_pendulum", "cal_bic10", "cal_fetch10", "cal_franka10"]
    file_labels: {"cal_pendulum": "PendulumSwingup", "cal_bic10": "BallInCupSparse", "cal_fetch10": "FetchPushBlock",
                  "cal_franka10": "FrankaDrawerOpen", "cal_fetch30": "FetchPushBlock", "cal_franka200": "FrankaDrawerOpen",
                  "cal_bic350": "BallInCupSparse"}
    compare: {"cal_pendulum": "cal_pendulum", "cal_fetch30": "fig2_fetch_paper", "cal_bic350": "t2_bic",
              "cal_franka200": "t2_franka200"}
    table: calibration
    parameters: false
    figure: bic_calibration.png
readme_rows:  # the README's one table: task, what, result file (or demo), row label, the paper's claim
  - ["PendulumSwingup", "MPQ, H = 8, biased model (cost)", "demo", "MPQ H=8 (biased model)", "below MPPI at the same H"]
  - ["", "MPPI, H = 8, biased model (cost)", "demo", "MPPI H=8 (biased model)", ""]
  - ["", "MPPI, H = 32, true model (cost)", "demo", "MPPI H=32 (true dynamics)", ""]
  - ["BallInCupSparse", "MPQ-REAL, H = 4 (success; 350 episodes)", "q_targets/t2_bic", "mpq H=4", "0.85"]
  - ["", "MPQ-DR, H = 4 (success; 350 episodes)", "q_targets/t2_bic", "mpq_dr H=4", "0.41"]
  - ["", "MPQ-REAL, H = 1 (success; 350 episodes; re-planned)", "t2_bic_h1", "mpq H=1", "0.09"]
  - ["", "MPPI, H = 4, biased model (success)", "t2_bic_mppi", "mppi H=4", ""]
  - ["FetchPushBlock", "MPQ, H = 10, n_epochs = 4 (success; 30 episodes, 30 starts)", "q_targets/fetch", "mpq H=10", "above MPPI at H = 64"]
  - ["", "MPPI, H = 64, biased model (success; 30 starts)", "fig2_fetch30starts", "mppi_long H=64", ""]
  - ["", "MPQ, H = 10, calibrating its model (success; 10 starts, re-planned)", "cal_fetch30", "mpq_cal H=10", "beyond the paper"]
  - ["FrankaDrawerOpen", "MPQ-REAL, H = 10 (success; 200 episodes; re-planned)", "t2_franka200", "mpq H=10", "0.53"]
  - ["", "MPQ-DR, H = 10 (success; 200 episodes; re-planned)", "t2_franka200", "mpq_dr H=10", "0.17"]
  - ["", "MPPI, H = 10, biased model (success)", "franka_mppi_h10", "mppi H=10", "under a fifth of MPQ"]
  - ["Stock suite (5 v5 envs)", "MPQ, H = 10, biased model (return; equal real steps)", "stock_suite", "", "beyond the paper"]
