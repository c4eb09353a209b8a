#!/bin/bash
# FrankaDrawerOpen's control step: MPPI at H = 10 on the biased model (nothing learned) at 0.04 s (the default), 0.02 s
# and 0.008 s a step, 4 s episodes, on 10 validation starts (seeds 1000-1009; a setting is being chosen).
cd "$(dirname "$0")/../../.."
for dt in 0.04 0.02 0.008; do
  OMP_NUM_THREADS=1 .venv/bin/python examples/paper_experiments.py fig3 --env MPQ/FrankaDrawerOpen-v0 \
    --horizons 10 --agents mppi --seeds 0 --test-seed 1000 --test-episodes 10 \
    --env-kwargs "{\"control_step\": $dt}" --model-env-kwargs "{\"control_step\": $dt}" \
    --out runs/franka_timescale/dt$dt > runs/franka_timescale_dt$dt.log 2>&1
done
