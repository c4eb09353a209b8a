#!/bin/bash
# MPQ at H = 4 on BallInCupSparse (0.05 s) with each of the authors' MPPI details, 100 episodes, seed 0, on the
# 40 validation starts (1000-1039) only; the paper's equations are the control-step study's 0.05 s run.
cd "$(dirname "$0")/../../.."
# Run before unclipped samples became BallInCupSparse's default: the first; after it: the second (noise filter + unclipped).
for opts in '{"clip_samples": false}' '{"noise_filter": [0.25, 0.8, 0.0]}'; do
  name=$(echo "$opts" | tr -dc 'a-z_')
  OMP_NUM_THREADS=1 taskset -c 1 .venv/bin/python examples/paper_experiments.py fig3 --env MPQ/BallInCupSparse-v0 \
    --horizons 4 --agents mpq --seeds 0 --episodes 100 --eval-every 25 --eval-episodes 40 --test-seed 1000 \
    --test-episodes 40 --checkpoint-every 25 --planner-kwargs "$opts" --out runs/study/mpq_options/$name \
    > runs/study/mpq_options_$name.log 2>&1
done
