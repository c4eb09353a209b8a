#!/bin/bash
# BallInCupSparse control-step study: validation starts only (seeds 1000-1039), never the test starts (2000+).
cd "$(dirname "$0")/../../.."
core=$1; shift
for dt in "$@"; do
  OMP_NUM_THREADS=1 taskset -c $core .venv/bin/python examples/paper_experiments.py fig3 --env MPQ/BallInCupSparse-v0 \
    --env-kwargs "{\"control_step\": $dt}" --model-env-kwargs "{\"control_step\": $dt}" \
    --horizons 4 1 --agents mpq mppi --seeds 0 --episodes 100 --eval-every 25 --eval-episodes 40 \
    --test-seed 1000 --test-episodes 40 --checkpoint-every 25 --out runs/study/dt$dt > runs/study/dt$dt.log 2>&1
done
