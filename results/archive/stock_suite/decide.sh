#!/bin/sh
# The deciding runs of RULE.md: MPQ at each schedule on Hopper-v5 and HalfCheetah-v5, one core each.
# Usage: sh docs/results/stock_suite/decide.sh OUT_DIR   (two runs at once, on cores 0 and 1)
set -e
out=${1:?give an output folder}
run() {  # env schedule core extra-args
    task=$(echo "$1" | sed 's/-v5//')
    uncertain=$(.venv/bin/python -c "import json; from mpq_envs.stock_tasks import STOCK_TASKS; print(json.dumps(STOCK_TASKS['$1'].uncertain))")
    taskset -c "$3" .venv/bin/python examples/paper_experiments.py fig2 --env MPQ/GymMujoco-v0 \
        --env-kwargs "{\"env_id\": \"$1\", \"uncertain\": $uncertain}" --agents mpq --seeds 100 --episodes 5 \
        --eval-every 5 --eval-episodes 1 --test-seed 1000 --test-episodes 3 --no-best-test \
        --out "$out/${task}_$2" $4 > "$out/${task}_$2.log" 2>&1
}
mkdir -p "$out"
(run Hopper-v5 episode 0 "" && run HalfCheetah-v5 episode 0 "") &
(run Hopper-v5 step 1 "--train-freq 1 --minibatches 1 --batch-size 128" && \
 run HalfCheetah-v5 step 1 "--train-freq 1 --minibatches 1 --batch-size 128") &
wait
