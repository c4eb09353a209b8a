#!/usr/bin/env bash
# The stock suite, from the repository root: results/stock_suite/run.sh ENV_ID SEED... with ENV_ID one of
# MPQ/InvertedPendulum-v5, MPQ/Reacher-v5, MPQ/Pusher-v5, MPQ/Hopper-v5, MPQ/HalfCheetah-v5 (logs in $LOGS,
# default logs/stock_suite): MPQ, MPPI and SAC at equal real steps; a run stopped midway continues (--resume).
set -euo pipefail
env_id=$1; shift
for seed in "$@"; do
  for algo in mpq mppi sac; do
    .venv/bin/python -m sb3_mpq.zoo train --algo "$algo" --env "$env_id" --seed "$seed" \
      -conf "results/stock_suite/$algo.yml" -f "${LOGS:-logs/stock_suite}" --resume
  done
done
