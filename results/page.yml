# The benchmark page (docs/RESULTS.md) and the README's two tables: their words, and which archived runs each table
# shows (results/make_page.py computes every number from the files). A row: its label, the archived folder
# (results/archive/<file>, or the section's), the agent as its results.json names it ("mpq H=4"), the zoo agent of
# results/<zoo>/seed0/ that re-ran its seed 0 (as `python -m sb3_mpq.zoo plot` names it) and its test file if not
# test.json, and the paper's number.
intro: >-
  One table per claim, each from committed result files (`results/make_page.py`, from `results/page.yml`). The runs
  are archived in `results/archive/` with the command that made each; the experiment's zoo command
  (`results/<experiment>/run.sh`) re-runs them, and seed 0 of each was re-run that way: its column counts the test
  starts that end with the same outcome and cost as the archived seed 0 (where the archived file was made by older
  code, in brackets the same count against the earlier runner re-run at the zoo's code). Test starts (seeds 2000 and
  up) are fixed and chose no setting, except where a section says so. Success: the share of all test episodes of all seeds, ± its
  standard error. Machines: 2-core x86_64 VMs (an Intel Xeon, 480 MiB L3; AMD EPYC, CPU family 23, 25 or 26), 23-24
  GiB, no GPU, Python 3.11.7, torch 2.13.0+cpu, one core a run.
sections:
  - title: "The demo: PendulumSwingup, MPQ against MPPI"
    text: >-
      MPQ at H = 8 on the biased model (m, l ~ U[0.9, 1.5] per rollout) trained for 4,000 steps (20 episodes) on the
      real pendulum, 3 seeds, against MPPI at the same H on the same model and at H = 32 on the true dynamics, on 10
      starts (seeds 1000-1009, the demo's own). MPPI at H = 8 never swings up; MPQ does. The MPPI iterations per step
      and `n_epochs` were chosen on these same starts (results/archive/pendulum_niters, pendulum_epochs), so the MPQ
      row is not held out.
    machine: "an EPYC box (family 23), one core beside a run on the other"
    commands: ["make demo"]
    file: demo
    rows:
      - {label: "MPQ, H = 8, biased model", agent: "MPQ H=8 (biased model)"}
      - {label: "MPPI, H = 8, biased model", agent: "MPPI H=8 (biased model)"}
      - {label: "MPPI, H = 32, true model", agent: "MPPI H=32 (true dynamics)"}
  - title: "PendulumSwingup: Fig. 2, all six agents"
    text: >-
      20 training episodes, 3 seeds, 10 test starts each. The paper's ordering: MPQ at a short H far below MPPI at the
      same H and at H = 64 on the same biased model, near MPPI at H = 64 on the true model; soft Q (H = 1) does not
      learn. The archived SAC test sampled its actions, the zoo's plays the mean action.
    machine: "an EPYC box"
    commands: ["results/fig2/run.sh MPQ/PendulumSwingup-v0 0 1 2"]
    file: fig2_pendulum3
    zoo: fig2
    env: MPQ/PendulumSwingup-v0
    rows:
      - {label: "MPQ, H = 8", agent: "mpq H=8", zoo: mpq}
      - {label: "MPPI, H = 8", agent: "mppi H=8", zoo: mppi}
      - {label: "MPPI, H = 64", agent: "mppi_long H=64", zoo: "mppi horizon=64"}
      - {label: "MPPI, H = 64, true model", agent: "mppi_long_true H=64", zoo: "mppi horizon=64 model_env_kwargs={'dynamics': 'true'}"}
      - {label: "soft Q, H = 1", agent: "softq H=1", zoo: softq}
      - {label: "SAC", agent: "sac H=None", zoo: sac}
    figure: pendulum_fig2.png
  - title: "FetchPushBlock: Fig. 2 at the paper's target budget"
    text: >-
      MPQ at H = 10 (re-planned targets), 30 episodes of 8 minibatches, the planner's model at 5 substeps; MPPI at
      H = 10 and 64, on the biased and the true model; 10 test starts, the same every seed, and 30 (4 of them begin at
      the goal). MPQ pushes the block where MPPI at H = 10 does nothing; with `n_epochs = 4` (chosen on validation
      starts, its 30-start row seen first) it wins as often as MPPI at H = 64.
    machine: "EPYC boxes, one core a run"
    commands: ["results/fig2/run.sh MPQ/FetchPushBlock-v0 0 1 2"]
    file: fig2_fetch_paper
    zoo: fig2
    env: MPQ/FetchPushBlock-v0
    wall_clock: true
    rows:
      - {label: "MPQ, H = 10", agent: "mpq H=10", zoo: mpq, paper: "above MPPI at H = 64"}
      - {label: "MPPI, H = 10", agent: "mppi H=10", zoo: mppi}
      - {label: "MPPI, H = 64", agent: "mppi_long H=64", zoo: "mppi horizon=64"}
      - {label: "MPPI, H = 10, true model", agent: "mppi_true H=10", zoo: "mppi model_env_kwargs={'dynamics': 'true', 'model_substeps': 5}"}
      - {label: "MPPI, H = 64, true model", agent: "mppi_long_true H=64", zoo: "mppi horizon=64 model_env_kwargs={'dynamics': 'true', 'model_substeps': 5}"}
      - {label: "30 starts: MPQ, H = 10", file: fig2_fetch30starts, agent: "mpq H=10"}
      - {label: "MPQ, H = 10, n_epochs = 4", file: fetch_minibatches_probe/ep4_test, agent: "mpq H=10"}
      - {label: "MPQ, H = 10, n_epochs = 4, replayed targets", file: q_targets/fetch, agent: "mpq H=10"}
      - {label: "MPPI, H = 10", file: fig2_fetch30starts, agent: "mppi H=10"}
      - {label: "MPPI, H = 64", file: fig2_fetch30starts, agent: "mppi_long H=64"}
      - {label: "MPPI, H = 10, true model", file: fig2_fetch30starts, agent: "mppi_true H=10"}
      - {label: "MPPI, H = 64, true model", file: fig2_fetch30starts, agent: "mppi_long_true H=64"}
    figure: fetch_fig2.png
  - title: "BallInCupSparse: Table 2, MPQ-REAL, MPQ-DR, H = 1 and MPPI"
    text: >-
      MPQ at H = 4 after the paper's 350 episodes, 100 test starts a seed, with the default replayed Q targets and
      the paper's re-planned ones (the same seeds and starts); MPQ-DR redraws the model's parameters every step; MPPI
      at the same H and model; the zero action for scale. MPQ-DR learns it too, a little below MPQ-REAL; at H = 1 it
      only nudges falling balls in.
    machine: "the Xeon box and EPYC boxes, one core a run"
    commands: ["results/table2/run.sh MPQ/BallInCupSparse-v0 0 1 2"]
    zoo: table2
    env: MPQ/BallInCupSparse-v0
    rows:
      - {label: "MPQ, H = 4", file: q_targets/t2_bic, agent: "mpq H=4", zoo: mpq, paper: "0.85 (MPQ-REAL)"}
      - {label: "MPQ-DR, H = 4", file: q_targets/t2_bic, agent: "mpq_dr H=4", paper: "0.41 (MPQ-DR)"}
      - {label: "MPQ, H = 4, re-planned", file: t2_bic, agent: "mpq H=4", paper: "0.85 (MPQ-REAL)"}
      - {label: "MPQ-DR, H = 4, re-planned", file: t2_bic, agent: "mpq_dr H=4", paper: "0.41 (MPQ-DR)"}
      - {label: "MPQ, H = 1, re-planned", file: t2_bic_h1, agent: "mpq H=1", paper: "0.09 (MPQ-REAL)"}
      - {label: "MPPI, H = 4", file: t2_bic_mppi, agent: "mppi H=4", zoo: mppi}
      - {label: "the zero action", file: bic_zero, agent: "zero H=None"}
    figure: ballincup_t2.png
  - title: "FrankaDrawerOpen: Table 2 at H = 10 against MPPI"
    text: >-
      MPQ-REAL and MPQ-DR at H = 10 (re-planned targets) after the paper's 200 episodes against MPPI at H = 10 on the
      same model, 50 test starts a seed. MPQ-DR is below MPQ-REAL, as in the paper; MPPI wins more: this drawer is
      easier than the paper's for a greedy planner ([traces](../results/archive/t2_franka200/drawer_traces.log)).
      The archived runs are older than the code: the zoo's seed 0 plays other episodes, MPQ's success within about
      one standard error of 50 starts of the archived seed 0's, and MPPI's equal the earlier runner's at today's code.
    machine: "EPYC boxes, one core a run"
    commands: ["results/table2/run.sh MPQ/FrankaDrawerOpen-v0 0 1 2"]
    zoo: table2
    env: MPQ/FrankaDrawerOpen-v0
    rows:
      - {label: "MPQ, H = 10", file: t2_franka200, agent: "mpq H=10", zoo: mpq, paper: "0.53 (MPQ-REAL)"}
      - {label: "MPQ-DR, H = 10", file: t2_franka200, agent: "mpq_dr H=10", paper: "0.17 (MPQ-DR)"}
      - {label: "MPPI, H = 10", file: franka_mppi_h10, agent: "mppi H=10", zoo: mppi}
  - title: "BallInCupSparse: Fig. 3, the horizon"
    text: >-
      MPQ at H = 1, 2, 4 and 8 (re-planned targets), 100 episodes, 100 test starts a seed, against MPPI at the same H
      and model. The paper: H = 4 best, worse beyond. Here H = 8 learns as well as H = 4 in twice the time; H = 1 and
      2 learn nothing that MPPI alone does not do.
    machine: "an EPYC box, one core a run"
    commands: ["results/fig3/run.sh 0 1 2"]
    file: fig3_bic100
    zoo: fig3
    env: MPQ/BallInCupSparse-v0
    rows:
      - {label: "MPQ, H = 1", agent: "mpq H=1"}
      - {label: "MPPI, H = 1", agent: "mppi H=1"}
      - {label: "MPQ, H = 2", agent: "mpq H=2"}
      - {label: "MPPI, H = 2", agent: "mppi H=2"}
      - {label: "MPQ, H = 4", agent: "mpq H=4", zoo: "mpq horizon=4 q_targets=replan", paper: "the best H"}
      - {label: "MPPI, H = 4", agent: "mppi H=4", zoo: "mppi horizon=4"}
      - {label: "MPQ, H = 8", agent: "mpq H=8"}
      - {label: "MPPI, H = 8", agent: "mppi H=8"}
    figure: ballincup_fig3.png
  - title: "The stock suite: MPQ on a biased model against SAC"
    text: >-
      Five stock v5 envs (`MPQ/<env>-v5`: two or three masses, dampings or frictions each, the model's drawn from
      0.65-1.35x the truth per rollout). MPQ at the generic defaults (H = 10, 32 samples, replayed targets, a minibatch
      of 128 every step) learns on the true env; SAC at SB3's defaults, both learning from the end of the first
      episode; MPPI at H = 10 on MPQ's model. Equal real steps (InvertedPendulum and Reacher 5,000, Pusher 10,000,
      Hopper and HalfCheetah 20,000), 3 seeds, 10 test starts; gains over SAC paired by seed and start. On Pusher the
      object hardly moves; on Hopper both lunge and fall, MPQ later
      ([traces](../results/archive/stock_suite/traces.log)).
    machine: "an EPYC box (family 23), two runs at once"
    commands: ["for env in InvertedPendulum Reacher Pusher Hopper HalfCheetah; do results/stock_suite/run.sh MPQ/$env-v5 0 1 2; done"]
    zoo: stock_suite
    env: MPQ/InvertedPendulum-v5
    returns: true
    versus: "sac H=None"
    versus_name: SAC
    rows:
      - {label: "InvertedPendulum: MPQ", file: stock_suite/InvertedPendulum, agent: "mpq H=10", zoo: mpq}
      - {label: "SAC", file: stock_suite/InvertedPendulum, agent: "sac H=None", zoo: sac}
      - {label: "MPPI", file: stock_suite/InvertedPendulum, agent: "mppi H=10", zoo: mppi}
      - {label: "Reacher: MPQ", file: stock_suite/Reacher, agent: "mpq H=10"}
      - {label: "SAC", file: stock_suite/Reacher, agent: "sac H=None"}
      - {label: "MPPI", file: stock_suite/Reacher, agent: "mppi H=10"}
      - {label: "Pusher: MPQ", file: stock_suite/Pusher, agent: "mpq H=10"}
      - {label: "SAC", file: stock_suite/Pusher, agent: "sac H=None"}
      - {label: "MPPI", file: stock_suite/Pusher, agent: "mppi H=10"}
      - {label: "Hopper: MPQ", file: stock_suite/Hopper, agent: "mpq H=10"}
      - {label: "SAC", file: stock_suite/Hopper, agent: "sac H=None"}
      - {label: "MPPI", file: stock_suite/Hopper, agent: "mppi H=10"}
      - {label: "HalfCheetah: MPQ", file: stock_suite/HalfCheetah, agent: "mpq H=10"}
      - {label: "SAC", file: stock_suite/HalfCheetah, agent: "sac H=None"}
      - {label: "MPPI", file: stock_suite/HalfCheetah, agent: "mppi H=10"}
    figure: stock_suite.png
  - title: "Calibrating the biased model online"
    text: >-
      MPQ with `calibrate_model=True` (re-planned targets) for 10 real episodes (the pendulum: 20), then MPPI at the
      task's H alone on the calibrated model, on the prior biased model and on the true one. The calibrated model
      brings MPPI near the true model's results except on FetchPushBlock, where the block's mass and frictions stay
      unfound (each parameter's calibrated range: the result files).
    machine: "EPYC boxes, beside one other run"
    commands: ["results/calibration/run.sh MPQ/PendulumSwingup-v0 0 1 2"]
    zoo: calibration
    env: MPQ/PendulumSwingup-v0
    rows:
      - {label: "PendulumSwingup: MPQ, calibrating", file: cal_pendulum, agent: "mpq_cal H=8", zoo: mpq}
      - {label: "MPQ, not calibrating", file: cal_pendulum, agent: "mpq H=8", zoo: "mpq calibrate_model=False"}
      - {label: "MPPI, calibrated model", file: cal_pendulum, agent: "mppi on mpq_cal H=8", zoo: mpq, zoo_test: test_calibrated_mppi.json}
      - {label: "MPPI, prior model", file: cal_pendulum, agent: "mppi H=8", zoo: mppi}
      - {label: "MPPI, true model", file: cal_pendulum, agent: "mppi_true H=8", zoo: "mppi model_env_kwargs={'dynamics': 'true'}"}
      - {label: "BallInCupSparse: MPQ, calibrating", file: cal_bic10, agent: "mpq_cal H=4"}
      - {label: "MPPI, calibrated model", file: cal_bic10, agent: "mppi on mpq_cal H=4"}
      - {label: "MPPI, prior model", file: cal_bic10, agent: "mppi H=4"}
      - {label: "MPPI, true model", file: cal_bic10, agent: "mppi_true H=4"}
      - {label: "FetchPushBlock: MPQ, calibrating", file: cal_fetch10, agent: "mpq_cal H=10"}
      - {label: "MPPI, calibrated model", file: cal_fetch10, agent: "mppi on mpq_cal H=10"}
      - {label: "MPPI, prior model", file: cal_fetch10, agent: "mppi H=10"}
      - {label: "MPPI, true model", file: cal_fetch10, agent: "mppi_true H=10"}
      - {label: "FetchPushBlock, 30 episodes: MPQ, calibrating", file: cal_fetch30, agent: "mpq_cal H=10"}
      - {label: "FrankaDrawerOpen: MPQ, calibrating", file: cal_franka10, agent: "mpq_cal H=10"}
      - {label: "MPPI, calibrated model", file: cal_franka10, agent: "mppi on mpq_cal H=10"}
      - {label: "MPPI, prior model", file: cal_franka10, agent: "mppi H=10"}
      - {label: "MPPI, true model", file: cal_franka10, agent: "mppi_true H=10"}
    figure: bic_calibration.png
  - title: "What a real step costs"
    text: >-
      A whole `learn()` per real step on one core, the README's "What it costs". The pendulum and the stock envs train
      every step (SB3's schedule), so re-planned targets there cost a planner run per minibatch row each step.
    machine: "an EPYC box (family 23, 16 MiB L3), one core, beside a run on the other"
    commands:
      - "taskset -c 1 .venv/bin/python benchmarks/bench_learn_cost.py --cases pendulum ballincup fetch franka --out results/archive/learn_cost/learn_cost.json"
      - "taskset -c 1 .venv/bin/python benchmarks/bench_learn_cost.py --cases invpend hopper --target-steps 20 --out results/archive/learn_cost/learn_cost_stock.json"
  - title: "Planner speed on MuJoCo: the planner against raw `mujoco.rollout`"
    text: >-
      The planner's physics steps per second against `mujoco.rollout` alone on the same batch. BallInCupSparse's
      single planning call misses the 80 % aim: its 288 physics steps cost less than the numpy around them.
    machine: "an EPYC box (family 25, 32 MiB L3)"
    commands: ["make bench"]
    bench: bench_epyc32/bench_table.log
  - title: "Your own MuJoCo model: examples/custom_mujoco_task.py"
    text: >-
      The recipe's MJCF pendulum with a biased mass and damping: MPQ at H = 8 trains for 4,000 steps against MPPI at
      the same H, 3 seeds, 5 starts.
    machine: "an EPYC box (family 25)"
    commands: [".venv/bin/python examples/custom_mujoco_task.py --seeds 0 1 2"]
    include: custom_mujoco_task/seeds012.log
readme_rows:  # task, what, archived file, agent, the paper's claim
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
  - ["Stock suite (5 v5 envs)", "MPQ, H = 10, biased model (return; equal real steps)", "stock_suite", "mpq H=10", "beyond the paper"]
cost_table:
  files: ["learn_cost/learn_cost.json", "learn_cost/learn_cost_stock.json"]
  agents: {"replay": "MPQ, replayed targets", "replan": "MPQ, re-planned (the paper's)", "mppi": "MPPI", "sac": "SAC"}
  over_acting: ["replay", "replan"]  # MPQ's learn() over its acting alone, in brackets
  cases: {"pendulum": "PendulumSwingup", "ballincup": "BallInCupSparse", "fetch": "FetchPushBlock",
          "franka": "FrankaDrawerOpen", "invpend": "InvertedPendulum-v5", "hopper": "Hopper-v5"}
