#!/usr/bin/env bash
# Table 2, from the repository root: results/table2/run.sh ENV_ID SEED... (logs in $LOGS, default logs/table2).
# MPQ-REAL, MPQ-DR (the biased parameters redrawn every step, tested on the true system), MPQ at H = 1, MPPI; a run
# stopped midway continues where it was (--resume).
set -euo pipefail
env_id=$1; shift
zoo() { .venv/bin/python -m sb3_mpq.zoo train --env "$env_id" -f "${LOGS:-logs/table2}" --resume "$@"; }
for seed in "$@"; do
  zoo --algo mpq --seed "$seed" -conf results/table2/mpq.yml
  zoo --algo mpq --seed "$seed" -conf results/table2/mpq.yml --env-kwargs dynamics:"'biased'" resample:"'step'" \
    --eval-env-kwargs dynamics:"'true'" -tags dr
  zoo --algo mpq --seed "$seed" -conf results/table2/mpq.yml -params horizon:1 -tags h1
  zoo --algo mppi --seed "$seed" -conf results/table2/mppi.yml
done
