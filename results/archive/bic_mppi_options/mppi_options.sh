#!/bin/bash
# MPPI alone on BallInCupSparse (0.05 s) with each of the authors' MPPI details: validation starts 1000-1039 only.
cd "$(dirname "$0")/../../.."
for opts in '{}' '{"clip_samples": false}' '{"noise_filter": [0.25, 0.8, 0.0]}' '{"discount_control_cost": true}'; do
  name=$(echo "$opts" | tr -dc 'a-z_'); name=${name:-paper}
  OMP_NUM_THREADS=1 nice -n 19 .venv/bin/python examples/paper_experiments.py fig3 --env MPQ/BallInCupSparse-v0 \
    --agents mppi --horizons 4 16 --seeds 0 --test-seed 1000 --test-episodes 40 --planner-kwargs "$opts" \
    --out runs/study/mppi_options/$name > runs/study/mppi_options_$name.log 2>&1
done
