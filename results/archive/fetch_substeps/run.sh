#!/bin/bash
# FetchPushBlock: planning quality of MPPI at H = 10 on the TRUE parameters with the planner's model at 20 (the env's),
# 10 and 5 physics substeps per 0.04 s env step, on 10 validation starts (seeds 1000-1009; a setting is being chosen).
cd "$(dirname "$0")/../../.."
for substeps in 20 10 5; do
  OMP_NUM_THREADS=1 taskset -c ${CORE:-1} .venv/bin/python examples/paper_experiments.py fig3 --env MPQ/FetchPushBlock-v0 \
    --horizons 10 --agents mppi --seeds 0 --test-seed 1000 --test-episodes 10 \
    --model-env-kwargs "{\"dynamics\": \"true\", \"model_substeps\": $substeps}" \
    --out runs/fetch_substeps/s$substeps > runs/fetch_substeps_s$substeps.log 2>&1
done
